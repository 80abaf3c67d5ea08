"""Replay of plans in DART under the whole-body QP controller (wholebody.replay)."""

import re

import numpy as np
import pytest

from wholebody import cli, replay
from wholebody.errors import WholeBodyError
from wholebody.paths import committed_figures_dir
from wholebody.scenarios import atlas_running as running
from wholebody.scenarios import littledog_gaits as gaits
from wholebody.trajectory import Trajectory

COMMITTED = committed_figures_dir()    # the plans notebook 04 saved


@pytest.fixture(scope="module")
def walking_plan():
    return Trajectory.load(COMMITTED / "04_walking_trot.npz")


def standing_reference(robot, plan, seconds=0.5, knots=6):
    """Knot 9 of the walking trot (all four feet down) held still, the weight shared."""
    k, t = 9, np.linspace(0.0, seconds, knots)

    def held(a):
        return np.repeat(a[k][None], knots, 0)

    weight = {name: np.tile([0.0, 0.0, robot.mass * 9.81 / 4], (knots, 1)) for name in plan.forces}
    return Trajectory(plan.robot, plan.dof_names, t, held(plan.q), 0 * held(plan.v), held(plan.r),
                      0 * held(plan.rdot), 0 * held(plan.H), weight,
                      stance={name: np.ones(knots, bool) for name in plan.stance}, mu=1.0)


def test_qp_controller_holds_a_standing_posture(littledog, walking_plan):
    out = replay.simulate(littledog, standing_reference(littledog, walking_plan))
    assert not out.stopped
    assert out.base_position_error.max() < 1e-3          # m
    assert out.base_orientation_error.max() < 0.2        # deg
    # the torques carry the weight: the knees and hips are loaded
    assert np.abs(out.torques[-1]).max() > 0.1


def test_walking_trot_replays_three_strides_within_2_cm_and_5_degrees(littledog, walking_plan):
    reference = gaits.stride_cycles(walking_plan, "walking_trot", 3)
    period = (reference.t[-1] - reference.t[0]) / 3
    out = replay.simulate(littledog, reference, period=period)
    assert not out.stopped
    assert out.t[-1] == pytest.approx(reference.t[-1], abs=1e-3)     # to the control step
    cycles = out.cycle_errors()
    assert len(cycles) == 3
    position, orientation = cycles[-1]
    assert position <= 0.02 and orientation <= 5.0, out.summary()
    # the simulated robot walks: it covers the three strides' distance within the error
    assert abs(out.q[-1, 3] - reference.q[-1, 3]) <= 0.02


def test_a_replay_that_falls_stops_and_says_when(littledog):
    # the running trot falls under the QP at its first touchdown (docs/replay.md): the result
    # must say so, and its errors cover only the time that ran
    plan = Trajectory.load(COMMITTED / "04_running_trot.npz")
    reference = gaits.stride_cycles(plan, "running_trot", 1)
    out = replay.simulate(littledog, reference)
    assert out.stopped.startswith("at t = ") and "fell" in out.stopped
    assert out.t[-1] < reference.t[-1]
    assert "STOPPED" in out.summary()


def test_replay_trajectory_and_summary(littledog, walking_plan):
    out = replay.simulate(littledog, walking_plan, controller="pd")
    traj = out.trajectory()
    assert traj.num_knots == out.t.size and traj.robot == "littledog"
    assert "the model has no effort limits" in out.summary()


def test_cli_replay_writes_the_simulation_with_the_plan_as_ghost(tmp_path, capsys, walking_plan):
    plan = tmp_path / "walk.npz"
    walking_plan.save(plan)
    html = tmp_path / "walk.html"
    assert cli.main(["replay", str(plan), "--html", str(html)]) == 0
    out = capsys.readouterr().out
    assert "up to cycle 1: base position error" in out and f"wrote {html}" in out
    assert html.stat().st_size > 500_000


def test_animation_with_a_ghost_animates_both_robots(littledog, walking_plan):
    import umsgpack
    from meshcat.servers.tree import walk

    from wholebody.viz.meshcat_view import animation_viewer

    moved = gaits.stride_cycles(walking_plan, "walking_trot", 1)
    with animation_viewer(littledog, walking_plan, ghost=moved) as view:
        assert set(view.window.tree["meshcat"]) >= {"littledog", "littledog_ghost", "environment"}
        clips = [node.animation for node in walk(view.window.tree) if node.animation is not None]
        assert len(clips) == 1
        paths = {track["path"].split("/")[2] for track in umsgpack.unpackb(clips[0])["animations"]}
        assert paths == {"littledog", "littledog_ghost"}
        # the clip lasts as long as the longer motion (the ghost's full stride)
        assert view.frames == len(np.arange(0.0, moved.t[-1] + 1e-9, 1 / 30))


@pytest.mark.parametrize("kwargs, message", [
    ({"controller": "lqr"}, "unknown controller 'lqr'; available: qp, pd"),
    ({"dt": 0.0}, "control step dt must be in (0, 0.01] s"),
    ({"dt": 0.05}, "control step dt must be in (0, 0.01] s"),
    ({"mu": -1.0}, "friction coefficient mu must be a finite number > 0"),
    ({"substeps": 0}, "substeps must be an integer >= 1"),
])
def test_bad_replay_options(littledog, walking_plan, kwargs, message):
    with pytest.raises(replay.ReplayError, match=re.escape(message)):
        replay.simulate(littledog, walking_plan, **kwargs)


def test_qp_replay_needs_a_stance_schedule(littledog, walking_plan):
    bare = Trajectory(walking_plan.robot, walking_plan.dof_names, walking_plan.t, walking_plan.q,
                      walking_plan.v, walking_plan.r, walking_plan.rdot, walking_plan.H, walking_plan.forces,
                      mu=1.0)
    with pytest.raises(replay.ReplayError, match="no stance schedule"):
        replay.simulate(littledog, bare)


def test_replay_of_another_robots_plan_is_refused(atlas, walking_plan):
    with pytest.raises(WholeBodyError, match="trajectory is for robot 'littledog'"):
        replay.simulate(atlas, walking_plan)


def test_independent_rows_keep_full_rank_rows_and_reduce_dependent_ones():
    rng = np.random.default_rng(0)
    jac, rhs = rng.normal(size=(4, 7)), rng.normal(size=4)
    same_jac, same_rhs = replay.independent_rows(jac, rhs)
    assert same_jac is jac and same_rhs is rhs                   # independent rows as given
    # a rigid body's point rows repeated with right-hand sides that disagree: rank 4 of 8 rows
    stacked, wanted = np.vstack([jac, 2.0 * jac]), np.r_[rhs, rhs + 1.0]
    rows, right = replay.independent_rows(stacked, wanted)
    assert rows.shape == (4, 7)
    x = np.linalg.lstsq(rows, right, rcond=None)[0]              # a solution of the reduced rows ...
    best = np.linalg.lstsq(stacked, wanted, rcond=None)[0]       # ... is a least-squares one of the given
    assert np.linalg.norm(stacked @ x - wanted) == pytest.approx(np.linalg.norm(stacked @ best - wanted))
    assert replay.independent_rows(np.zeros((0, 7)), np.zeros(0))[0].shape == (0, 7)


def test_atlas_stride_replays_on_its_soles_four_corners(atlas):
    # each stance sole is four corner points of one body: dependent rows whose right-hand sides
    # disagree while the foot turns; the QP keeps their independent part and solves every step
    # (it had no solution at the first touchdown, 0.076 s, when it took the rows as given)
    plan = Trajectory.load(COMMITTED / "05_atlas_running.npz")
    reference = running.stride_cycles(plan, None, 1)
    out = replay.simulate(atlas, reference, period=reference.t[-1] / 2)
    assert not out.stopped, out.summary()
    assert out.t[-1] == pytest.approx(reference.t[-1], abs=1e-3)
    assert len(out.cycle_errors()) == 2
    # with a base-position task and the effort limits left out, the replay follows the plan:
    # the base within 3 cm and 5 deg over the stride, the COM within 3 cm
    gains = replay.Gains()
    gains.weights["base"] = 30.0
    free = replay.simulate(atlas, reference, period=reference.t[-1] / 2, gains=gains, effort_limits=False)
    position, orientation = free.cycle_errors()[-1]
    assert position <= 0.03 and orientation <= 5.0 and free.com_error.max() <= 0.03, free.summary()
    assert free.com.shape == (free.t.size, 3)
    assert "COM within" in free.summary() and "largest joint error" in free.summary()


def test_replay_refuses_an_effort_limits_flag_that_is_not_a_bool(littledog, walking_plan):
    with pytest.raises(replay.ReplayError, match="effort_limits must be True or False"):
        replay.simulate(littledog, walking_plan, effort_limits="no")
