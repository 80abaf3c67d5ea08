"""The salmon ladder (Fig. 6): the geometry of the bar at rest, the bar's ends carried by the
hands, the hanging fixed point with its torques within the limits, the new constraints, and
the bad input."""

import numpy as np
import pytest

from wholebody import kinematics as K
from wholebody import statics
from wholebody.constraints import PointDistance
from wholebody.errors import WholeBodyError
from wholebody.robot import load_robot
from wholebody.scenarios import atlas_salmon_ladder as SL


@pytest.fixture(scope="module")
def bar_robot():
    return SL.bar_robot(load_robot("atlas"))


def test_bar_at_rest_touches_the_pole_and_the_rung():
    """The original's numbers: the bar's centre at x = -0.05, z = 2.5462 on rung 1 (2.9462 on
    rung 2), a bar's radius from the pole's face and from the rung's tilted face."""
    for rung, z in ((0, 2.5462), (1, 2.9462)):
        x, zc = SL.bar_rest(rung)
        assert x == pytest.approx(-0.05) and zc == pytest.approx(z, abs=1e-4)
        for face in SL.surfaces(rung).values():
            assert face.gap(np.array([x, 0.7, zc])) == pytest.approx(SL.BAR_RADIUS, abs=1e-12)
    rung = SL.surfaces(0)["rung"]
    assert np.degrees(np.arccos(rung.normal[2])) == pytest.approx(30.0)


def test_fixed_point_on_rung_1(bar_robot):
    fp = SL.hanging(bar_robot)
    assert fp.success, fp.table()
    assert fp.base_residual_mg <= statics.RESIDUAL_TOLERANCE
    assert fp.torque_ratio <= 1.0                      # the torque rows of StaticEquilibrium
    mg = bar_robot.mass * 9.81
    np.testing.assert_allclose(sum(fp.forces.values()), [0, 0, mg], atol=1e-9 * mg)
    points = {p.name: p for p in bar_robot.all_contact_points()}
    x, z = SL.bar_rest(0)
    for name in SL.BAR_POINTS:
        p = K.contact_positions(bar_robot, fp.q, [points[name]])[0]
        assert abs(p[0] - x) < 1e-6 and abs(p[2] - z) < 1e-6 and abs(abs(p[1]) - SL.POLE_Y) < 1e-3, name
    hands = [K.point_position(bar_robot, fp.q, h) for h in ("l_hand_grasp", "r_hand_grasp")]
    assert np.linalg.norm(hands[0] - hands[1]) == pytest.approx(2 * SL.HAND_HALF_SPAN, abs=1e-6)
    assert K.com(bar_robot, fp.q)[2] <= 2.0 + 1e-6


def test_point_distance_jacobian(bar_robot):
    c = PointDistance(bar_robot, "l_hand_grasp", "r_foot", 0.5, 2.0)
    q = K.random_configuration(bar_robot, np.random.default_rng(3))
    _, (jac,), _ = c.evaluate([q])
    eps = 1e-6
    fd = np.column_stack([(c.values([q + eps * e]) - c.values([q - eps * e])) / (2 * eps)
                          for e in np.eye(bar_robot.nq)])
    np.testing.assert_allclose(jac, fd, atol=1e-7)


def test_bad_input(bar_robot):
    with pytest.raises(SL.SalmonLadderError, match="the ladder has rungs 0 and 1, got 2"):
        SL.bar_rest(2)
    with pytest.raises(WholeBodyError, match="contact set 'salmon bar' exists already"):
        bar_robot.add_contact_set("salmon bar", {})
    with pytest.raises(WholeBodyError, match="contact point 'l_bar_pole' exists already"):
        bar_robot.add_contact_set("another", {"l_bar_pole": ("l_hand", (0, 0, 0), 0.0)})
    with pytest.raises(WholeBodyError, match="the radius must be >= 0"):
        bar_robot.add_contact_set("bad", {"p": ("l_hand", (0, 0, 0), -1.0)})
    with pytest.raises(Exception, match="0 <= lower <= upper"):
        PointDistance(bar_robot, "l_hand_grasp", "r_hand_grasp", 2.0, 1.0)
    with pytest.raises(statics.StaticsError, match="no finite effort limits"):
        statics.StaticEquilibrium(load_robot("littledog"), {"front_left_foot": SL.surfaces(0)["pole"]},
                                  torque_limits=True)


def test_plan_ends_within_the_model_s_limits(bar_robot, monkeypatch):
    """The hop's stages (a stand-in solver returns each start as it is): the paper's problem,
    then within the limits: the joints' velocity limits as bounds, rows
    that keep bodies out of each other at and between the knots, the torque rows choosing the
    bar's internal wrench, and the residual within LIMITS_RESIDUAL_BOUND."""
    from types import SimpleNamespace

    from wholebody.constraints import NearestDistances
    from wholebody.trajopt import solvers
    from wholebody.trajopt.torques import FloatingBaseResidual, JointTorqueLimits

    monkeypatch.setattr(solvers, "solve", lambda problem, x, **options: SimpleNamespace(
        x=np.array(x, float), success=True, converged=True, interrupted=False))
    log = SL.plan(robot=bar_robot)
    assert [r.name for r in log] == ["the paper's problem", "within the torque limits"]
    tr = log.problem
    v = tr.layout.idx["v"][:, 6:]
    np.testing.assert_array_equal(tr.upper[v], np.broadcast_to(bar_robot.velocity_limits[6:], v.shape))
    np.testing.assert_array_equal(tr.lower[v], -tr.upper[v])
    apart = [c for c in tr.sets if isinstance(getattr(c, "constraint", None), NearestDistances)]
    assert len(apart) == 2 and all(c.constraint.d_min == 0.0 for c in apart)
    limits = [c for c in tr.sets if isinstance(c, JointTorqueLimits)]
    assert len(limits) == 1 and limits[0].loop_weights is not None
    residual = [c for c in tr.sets if isinstance(c, FloatingBaseResidual)]
    assert [c.bound for c in residual] == [SL.LIMITS_RESIDUAL_BOUND]
    assert [r.name for r in SL.plan(robot=bar_robot, torque_limits=False)] == [
        "the paper's problem", "the residual within 0.2 m g"]
