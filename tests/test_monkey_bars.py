"""The monkey-bar stages' solves: the paper's problem, then the same problem within the v5
robot's limits (a stand-in solver returns each start as it is, so only the stages and their
sets are under test here; the plans themselves are notebook 07's)."""

from types import SimpleNamespace

import numpy as np
import pytest

from wholebody import physical
from wholebody.constraints import NearestDistances
from wholebody.scenarios import atlas_monkey_bars as MB
from wholebody.trajopt import solvers
from wholebody.trajopt.torques import (
    LIMITS_RESIDUAL_BOUND,
    WITHIN_LIMITS,
    FloatingBaseResidual,
    JointTorqueLimits,
)


@pytest.fixture
def stand_in(monkeypatch):
    monkeypatch.setattr(solvers, "solve", lambda problem, x, **options: SimpleNamespace(
        x=np.array(x, float), success=True, converged=True, interrupted=False))


def test_a_swing_ends_within_the_model_s_limits(atlas, stand_in):
    """Within the limits: rows that keep the bodies out of each other at the knots and at
    the certificate's configurations between them (physical.BETWEEN), the torque rows, and the residual
    within LIMITS_RESIDUAL_BOUND."""
    log = MB.plan_stage("swing 2", robot=atlas)
    assert [r.name for r in log] == ["the paper's problem", WITHIN_LIMITS]
    tr = log.problem
    apart = [c.constraint for c in tr.sets if isinstance(getattr(c, "constraint", None), NearestDistances)]
    assert len(apart) == 2 and all(c.d_min == 0.0 for c in apart)
    between = [c for c in tr.sets if hasattr(c, "fractions") and isinstance(c.constraint, NearestDistances)]
    assert [c.fractions.size for c in between] == [physical.BETWEEN]
    assert len([c for c in tr.sets if isinstance(c, JointTorqueLimits)]) == 1
    assert [c.bound for c in tr.sets if isinstance(c, FloatingBaseResidual)] == [LIMITS_RESIDUAL_BOUND]


def test_the_paper_s_stage_keeps_its_problem(atlas, stand_in):
    log = MB.plan_stage("swing 2", robot=atlas, torque_limits=False)
    assert [r.name for r in log] == ["the paper's problem"]
    assert not any(isinstance(getattr(c, "constraint", None), NearestDistances) for c in log.problem.sets)
