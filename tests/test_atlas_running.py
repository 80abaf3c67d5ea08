"""Atlas running (Fig. 3): the scene's schedule, its bad input, and the plan's physics.

The plan is solved once per test session by SCP from the kinematic guess, with collision
avoidance at the knots and at 3 configurations between them (about 2 minutes on 2 cores,
``docs/scenes/atlas_running.md``)."""

import numpy as np
import pytest

from wholebody import kinematics as K
from wholebody.scenarios import atlas_running as AR
from wholebody.verify import airborne_knots, longest_run


def test_schedule_of_the_paper_and_scaled():
    """N = 20: toe 7..15, heel 7..12 (1-based), forces from the knot after touch-down; the
    spans scale with N."""
    table = AR.Running().table()
    assert table.spans["l_foot_toe_in"] == (7, 15) and table.spans["l_foot_heel_out"] == (7, 12)
    fine = AR.Running(num_knots=39).table()
    assert fine.spans["l_foot_toe_in"] == (13, 29) and fine.spans["l_foot_heel_in"] == (13, 23)
    assert AR.Running().period == pytest.approx(0.5)
    # 0-based: start, touch-down, heel-off, toe-off, end
    assert AR.schedule_knots(AR.Running()) == [0, 6, 11, 14, 19]
    assert AR.schedule_knots(AR.Running(num_knots=40)) == [0, 12, 23, 29, 39]


@pytest.mark.parametrize("kwargs, message", [
    ({"speed": 0.0}, "speed must be > 0, got 0.0"),
    ({"speed": -2.0}, "speed must be > 0, got -2.0"),
    ({"stride": 0.0}, "stride must be > 0, got 0.0"),
    ({"stride": float("nan")}, "stride must be > 0, got nan"),
    ({"num_knots": 6}, r"num_knots = 6 is too small for the schedule"),
    ({"num_knots": 20.5}, "num_knots must be an integer, got 20.5"),
    ({"between": -1}, "between must be an integer >= 0 or None, got -1"),
    ({"joint_acceleration": -1e-4}, "joint_acceleration must be a finite weight >= 0, got -0.0001"),
    ({"joint_acceleration": float("inf")}, "joint_acceleration must be a finite weight >= 0, got inf"),
    ({"acceleration_energy": -1.0}, "acceleration_energy must be a finite weight >= 0, got -1.0"),
    ({"acceleration_limit": 0.0}, r"acceleration_limit must be > 0 rad/s\^2 or None, got 0.0"),
    ({"acceleration_limit": float("nan")}, r"acceleration_limit must be > 0 rad/s\^2 or None, got nan"),
    ({"base_acceleration_limit": -20.0},
     r"base_acceleration_limit must be > 0 rad/s\^2 and m/s\^2 or None, got -20.0"),
    ({"effort_acceleration": True}, "effort_acceleration caps acceleration_limit joint by joint"),
    ({"posture": "crouch"}, r"unknown posture 'crouch'; postures: \['arms_forward', 'standing'\]"),
])
def test_bad_running_settings(kwargs, message):
    with pytest.raises(AR.RunningError, match=message):
        AR.Running(**kwargs)


def test_unknown_scene_lists_the_scenes(atlas):
    with pytest.raises(AR.RunningError, match=r"unknown scene 'door2' for atlas; scenes: \['running'\]"):
        AR.build("door2", atlas)


def test_problem_has_the_facts_of_the_scene(atlas):
    """Built without collision (fast): neck frozen, gaze set, half-periodic ties on q (not the
    forward position) and v, forces zero at the touch-down knot, the COM's start and end, no
    joint acceleration limit but with acceleration_limit, the base's with base_acceleration_limit."""
    tr, x0 = AR.build(AR.Running(between=None), atlas)
    neck = tr.layout.idx["q"][:, atlas.dof_index("neck_ay")]
    assert np.all(tr.lower[neck] == 0) and np.all(tr.upper[neck] == 0)
    f = tr.layout.idx["F"]
    assert np.all(tr.upper[f[6]] == 0) and np.all(tr.upper[f[5]] == 0) and np.any(tr.upper[f[7]] > 0)
    assert tr.set_handle("head gaze").knots.tolist() == list(range(20))
    ties = tr.linear_set("periodicity")
    assert ties.rows(x0).size == 2 * atlas.nq - 1
    assert tr.linear_set("half a stride ahead").rows(x0).size == 1
    assert tr.acc_factor.shape[0] == 0            # the paper's costs: no joint-acceleration term
    assert "joint acceleration limits" not in tr.linear_names()     # the paper's: accelerations free
    bounded, x0 = AR.build(AR.Running(between=None, acceleration_limit=AR.ACCELERATION_LIMIT), atlas)
    joints = atlas.nv - atlas.base_dofs
    assert bounded.linear_set("joint acceleration limits").rows(x0).size == 2 * (tr.N - 1) * joints
    assert "base acceleration limits" not in bounded.linear_names()
    fidelity, x0 = AR.build(AR.Running(between=None, **AR.FIDELITY), atlas)
    assert fidelity.linear_set("base acceleration limits").rows(x0).size == 2 * (tr.N - 1) * atlas.base_dofs
    assert fidelity.linear_set("joint acceleration limits").rows(x0).size == 2 * (tr.N - 1) * joints


def test_effort_acceleration_limits_each_joint_by_its_own_inertia(atlas):
    """Running(effort_acceleration=True): each joint's acceleration limit is its effort limit
    over its diagonal entry of the mass matrix at the nominal posture (computed here from DART's
    mass matrix directly), capped by acceleration_limit; the rows hold a plan at those limits
    and fail one a hair beyond."""
    run = AR.Running(between=None, acceleration_limit=500.0, effort_acceleration=True)
    tr, x0 = AR.build(run, atlas)
    nb = atlas.base_dofs
    sk = atlas.skeleton
    sk.setPositions(run.nominal(atlas))
    own = atlas.effort_limits[nb:] / np.diag(np.asarray(sk.getMassMatrix()))[nb:]
    expected = np.minimum(500.0, own)
    back = [atlas.dof_index(n) - nb for n in ("back_bkz", "back_bky", "back_bkx")]
    assert np.all(expected[back] < 30.0)                # the torso's joints: its inertia is large
    rows = tr.linear_set("joint acceleration limits")
    v, h = tr.layout.idx["v"], tr.layout.idx["h"][:, 0]
    x = x0.copy()
    x[v] = 0.0
    x[h] = 0.02
    x[v[1, nb:]] = expected * 0.02
    assert rows.violation(x) <= 1e-9
    x[v[1, nb + back[1]]] += 1e-3
    assert rows.violation(x) == pytest.approx(1e-3, rel=1e-6)


def test_within_torque_limits_starts_with_the_torques_near_their_limits(atlas, monkeypatch):
    """within_torque_limits adds the joint-torque set (within TORQUE_FRACTION of the limits) and
    the floating-base residual set (within RESIDUAL_BOUND) with rows, from the start, for the
    (knot, quantity) pairs at least TORQUE_THRESHOLD of their bound, and hands the problem to
    the solver (a stand-in here that returns the plan as it is: nothing is over its bound
    outside the rows, so there is one solve)."""
    from types import SimpleNamespace

    from wholebody.trajopt import solvers
    from wholebody.trajopt.torques import FloatingBaseResidual, JointTorqueLimits

    tr, x0 = AR.build(AR.Running(between=None, **AR.FIDELITY), atlas)
    calls = []

    def stand_in(problem, x, **options):
        calls.append(options)
        return SimpleNamespace(x=np.array(x, float), success=True, converged=True, interrupted=False)

    monkeypatch.setattr(solvers, "solve", stand_in)
    log = AR.within_torque_limits(tr, x0, max_iterations=7)
    torques = [c for c in tr.sets if isinstance(c, JointTorqueLimits)]
    residual = [c for c in tr.sets if isinstance(c, FloatingBaseResidual)]
    assert len(torques) == 1 and len(residual) == 1 and len(log) == 1 and log.results == [log.result]
    assert torques[0].fraction == AR.TORQUE_FRACTION < 1
    assert log[0].name == "within the torque limits"
    assert log[0].notes["pairs"] == torques[0].pairs.sum() + residual[0].pairs.sum()
    near = np.abs(torques[0].ratios(tr, x0)) >= AR.TORQUE_THRESHOLD
    np.testing.assert_array_equal(torques[0].pairs, near)
    assert 0 < near.sum() < near.size                   # some pairs near their bounds, not all
    held = np.abs(residual[0].ratios(tr, x0)) >= AR.TORQUE_THRESHOLD
    np.testing.assert_array_equal(residual[0].pairs, held)
    assert calls == [{"method": AR.METHOD, "max_iterations": 7}]


def test_joint_acceleration_cost_is_passed_on(atlas):
    """Running(joint_acceleration=w) adds sum_k h0 w |(v_{k+1} - v_k) / h0|^2 over the joints."""
    w = 1e-4
    tr, x0 = AR.build(AR.Running(between=None, joint_acceleration=w), atlas)
    joints = atlas.nv - 6
    assert tr.acc_factor.shape[0] == (tr.N - 1) * joints
    v = tr.layout.idx["v"]
    x = np.zeros(tr.n)
    x[v[3, 6 + 2]] = 1.0                  # one joint's velocity at one knot: two differences of 1
    h0 = AR.Running().period / (tr.N - 1)
    assert 0.5 * np.sum((tr.acc_factor @ x) ** 2) == pytest.approx(2 * h0 * w / h0**2)


def test_a_plan_resampled_at_twice_the_knots_keeps_its_stance(atlas):
    """resampled_guess: the N = 20 guess carried to N = 40, the schedule's knots matched: at
    every stance knot of the N = 40 guess the toe is within 5 mm of where the N = 20 guess
    plants it, the total time is T, and the joint and base acceleration weights reach the
    transcription as terms of their own."""
    coarse = AR.Running(between=None)
    fine = AR.Running(num_knots=40, between=None, acceleration_energy=1e-3)
    source, x = AR.build(coarse, atlas)
    tr = AR.problem(fine, atlas)
    y = AR.resampled_guess(tr, fine, source, x, coarse)
    assert {"joint acceleration", "base acceleration"} <= set(tr.cost_terms(y))
    assert tr.layout.get(y, "h").sum() == pytest.approx(coarse.period)
    q_s, q_t = source.layout.get(x, "q"), tr.layout.get(y, "q")
    for i, j in zip(AR.schedule_knots(coarse), AR.schedule_knots(fine), strict=True):
        np.testing.assert_array_equal(q_t[j], q_s[i])
    toe = "l_foot_toe_in"
    body, offset = atlas.point_on_body(toe)
    planted = K.point_position(atlas, q_s[6], body, offset)
    for k in range(12, 30):                                   # the toe's stance knots at N = 40
        assert np.linalg.norm(K.point_position(atlas, q_t[k], body, offset) - planted) < 0.005


def test_arms_forward_posture_is_symmetric_clear_and_narrow(atlas):
    """The doorway's nominal posture: its own mirror image, only the arms moved from standing,
    every body pair at least 0.05 m apart, and at most 0.33 m to either side of the base
    (standing: 0.55 m), measured by DART against a wall on each side."""
    from wholebody.collision import CollisionModel, WorldBox
    from wholebody.trajopt.gait import Mirror

    standing = AR.Running().nominal(atlas)
    assert np.array_equal(standing, atlas.nominal_posture())
    q = AR.Running(posture="arms_forward").nominal(atlas)
    assert np.allclose(Mirror.from_robot(atlas).coordinates(q)[6:], q[6:], atol=1e-12)
    moved = [atlas.dof_names[i] for i in np.flatnonzero(q != standing)]
    assert moved and all("_arm_" in name for name in moved)
    assert CollisionModel(atlas).min_distance(q) >= 0.05

    def reach(posture, side):       # how far the posture reaches to one side of its base [m]
        wall = WorldBox("wall", (posture[3], posture[4] + side * 2.0, 1.0), (4.0, 1.0, 4.0))
        return 1.5 - CollisionModel(atlas, world=[wall], only_between=([], [])).min_distance(posture)

    assert max(reach(q, 1), reach(q, -1)) <= 0.33
    assert min(reach(standing, 1), reach(standing, -1)) >= 0.5


@pytest.fixture(scope="module")
def plan(request):
    atlas = request.getfixturevalue("atlas")
    tr, result = AR.plan(AR.Running(), atlas)
    return tr, result, tr.trajectory(result.x)


def test_running_converges_with_flight(atlas, plan):
    tr, result, traj = plan
    assert result.success, result.message
    assert max(result.violation.values()) <= 1e-6
    flying = airborne_knots(atlas, traj)
    assert longest_run(flying) >= 2 and flying[0] and flying[-1]
    speed = (traj.r[-1, 0] - traj.r[0, 0]) / traj.t[-1]
    assert speed == pytest.approx(2.0, rel=0.01)


def test_running_plan_is_physical(atlas, plan):
    """The certificate (DART's inverse dynamics, the seam with the mirrored half stride, the
    collision pairs in metres at the knots), the head within 15 degrees of +x, the neck still.
    Every row passes but the joint-torque limits, which the centroidal planner does not model:
    the back's roll joint needs more than its 300 N m at the seam."""
    tr, result, traj = plan
    report = AR.certificate(tr, traj)
    assert set(report.failed()) <= {"joint torque / effort limit"}, report.table()
    assert report.value("inverse dynamics floating-base residual") < 0.25
    assert report.value("periodic seam: jump in q") <= 1e-6
    assert report.value("collision: short of d_min = 0.03 m") <= 1e-6
    assert tr.set_handle("collision (between knots)").measured(result.x) <= 1e-6
    for q in traj.q:
        axis = K.frame_pose(atlas, q, "head_camera")[:3, 2]
        assert axis[0] >= np.cos(np.radians(15)) - 1e-6
    assert np.abs(traj.q[:, atlas.dof_index("neck_ay")]).max() <= 1e-9
