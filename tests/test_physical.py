"""The certificate's second part (wholebody.physical): what physics needs between the knots.
Each row is fed a plan that breaks it (a force one knot early, a sphere that turns in place,
a residual held at a bound on each entry, bodies inside each other, a bounce, a joint too
fast) and the same plan without the fault; the values are checked against computations that
share no code with the rows (finite differences, cross products of the kinematics, DART's
forward dynamics)."""

import numpy as np
import pytest

from wholebody import kinematics as K
from wholebody import physical, testing
from wholebody.constraints import MinDistance
from wholebody.dynamics import base_wrench
from wholebody.scenarios import littledog_gaits as gaits
from wholebody.surfaces import Plane
from wholebody.trajectory import Trajectory
from wholebody.verify import verify_trajectory

FEET = ["front_left_foot", "front_right_foot", "back_left_foot", "back_right_foot"]


def make(robot, t, qs, vs, forces=None):
    pairs = list(zip(qs, vs, strict=True))
    return Trajectory(robot.name, robot.dof_names, t, qs, vs, [K.com(robot, q) for q in qs],
                      [K.com_jacobian(robot, q) @ v for q, v in pairs],
                      [K.centroidal_momentum(robot, q, v) for q, v in pairs], forces or {})


def _radius(robot, name):
    return next(p.radius for p in robot.all_contact_points() if p.name == name)


def heights(robot, q) -> list[float]:
    """The feet spheres' heights above z = 0 [m]."""
    return [K.point_position(robot, q, *robot.point_on_body(f))[2] - _radius(robot, f) for f in FEET]


def standing(robot):
    """LittleDog's home posture lowered until its lowest foot sphere touches z = 0."""
    q = robot.nominal_posture()
    q[robot.dof_index("floating_base_pos_z")] -= min(heights(robot, q))
    return q


def quarter_weight(robot, n, first):
    """Each foot carrying a quarter of the weight from knot ``first`` on."""
    f = np.zeros((n, 3))
    f[first:, 2] = robot.mass * 9.81 / 4
    return {foot: f.copy() for foot in FEET}


def test_a_force_one_knot_early_acts_while_its_foot_is_in_the_air(littledog):
    """Knot 0 five centimetres up, knots 1 and 2 standing, every foot in stance from knot 1:
    a force stored at knot 1 acts over [t0, t1], which begins with the feet 5 cm above the
    ground; stored from knot 2 on, it acts only over an interval that is all on the ground."""
    q = standing(littledog)
    up = q.copy()
    up[littledog.dof_index("floating_base_pos_z")] += 0.05
    qs, vs = [up, q, q], [np.zeros(littledog.nv)] * 3
    stance = {f: np.array([False, True, True]) for f in FEET}
    early = make(littledog, [0, 0.1, 0.2], qs, vs, quarter_weight(littledog, 3, 1))
    early.stance = stance
    row = verify_trajectory(littledog, early).row("force over an interval with its point off its surface")
    assert row.value == pytest.approx(max(heights(littledog, up)), abs=1e-12) and row.passed is False, row
    assert 0.05 <= row.value < 0.051
    assert "over knots 0-1, at knot 0" in row.note
    on_time = make(littledog, [0, 0.1, 0.2], qs, vs, quarter_weight(littledog, 3, 2))
    on_time.stance = stance
    row = verify_trajectory(littledog, on_time).row("force over an interval with its point off its surface")
    assert row.value == pytest.approx(max(heights(littledog, q)), abs=1e-12) and row.passed  # back feet up
    assert row.value < physical.ON_SURFACE


def test_a_sphere_that_turns_in_place_slides_where_its_force_acts(littledog):
    """Standing, loaded, the front-left knee turning at 2 rad/s: the sphere's centre is held,
    its lowest point (where the force acts) slides; its speed by finite differences of that
    material point's position. Standing still, nothing slides."""
    q, n = standing(littledog), 3
    v = np.zeros(littledog.nv)
    v[littledog.dof_index("front_left_knee")] = 2.0
    stance = {f: np.ones(n, bool) for f in FEET}
    turning = make(littledog, [0, 0.1, 0.2], [q] * n, [v] * n, quarter_weight(littledog, n, 0))
    turning.stance = stance
    row = verify_trajectory(littledog, turning).row("slip where a force acts")
    body, centre = littledog.point_on_body("front_left_foot")
    pose = K.frame_pose(littledog, q, body)
    lowest = pose[:3, :3] @ centre + pose[:3, 3] - [0, 0, _radius(littledog, "front_left_foot")]
    material = pose[:3, :3].T @ (lowest - pose[:3, 3])
    eps = 1e-6
    ahead = K.point_position(littledog, K.integrate(littledog, q, eps * v), body, material)
    behind = K.point_position(littledog, K.integrate(littledog, q, -eps * v), body, material)
    assert row.value == pytest.approx(np.linalg.norm(((ahead - behind) / (2 * eps))[:2]), rel=1e-6)
    assert row.value > 0.05 and row.passed is False and "front_left_foot" in row.note
    rest = [np.zeros(littledog.nv)] * n
    still = make(littledog, [0, 0.1, 0.2], [q] * n, rest, quarter_weight(littledog, n, 0))
    still.stance = stance
    assert verify_trajectory(littledog, still).row("slip where a force acts").value == 0.0


def free_flight(robot, steps=400, fine=1e-4):
    """LittleDog tumbling (no contact) from 30 cm above its standing posture: (qs, vs, t)."""
    q = standing(robot)
    q[robot.dof_index("floating_base_pos_z")] += 0.3
    qs, vs = testing.free_flight(robot, q, steps, fine, seed=1)
    return qs, vs, np.arange(steps + 1) * fine


@pytest.mark.parametrize("claimed", [(0.2, 0.2, 0.2), (0.0, 0.0, 0.3)])
def test_the_residual_is_the_length_of_the_force_and_the_torque_nothing_supplies(littledog, claimed):
    """A free flight that claims a force F at a foot: nothing supplies it, so the floating-base
    residual is -F at the foot, a force of length |F| and a torque |(p - c) x F| about the COM
    (from the kinematics, not from inverse dynamics). F = 0.2 m g on each axis is the residual
    a solve holds at a bound of 0.2 m g per entry: 0.346 m g long."""
    qs, vs, t = free_flight(littledog)
    mg = littledog.mass * 9.81
    force = np.array(claimed) * mg
    forces = {"front_left_foot": np.tile(force, (len(t), 1))}
    report = verify_trajectory(littledog, make(littledog, t, qs, vs, forces))
    foot = littledog.point_on_body("front_left_foot")
    arms = [K.point_position(littledog, q, *foot) - K.com(littledog, q) for q in qs[1:]]
    moments = [np.linalg.norm(np.cross(arm, force)) / mg for arm in arms]
    residual = report.row("floating-base residual force")
    assert residual.value == pytest.approx(np.linalg.norm(claimed), rel=2e-3) and residual.passed is False
    torque = report.value("floating-base residual torque about the COM")
    assert torque == pytest.approx(max(moments), rel=2e-2)
    bare = verify_trajectory(littledog, make(littledog, t, qs, vs)).row("floating-base residual force")
    assert bare.value < 2e-3 and bare.passed
    if claimed[0]:      # held at 0.2 m g per entry: the largest entry passes, the length does not
        assert report.value("inverse dynamics floating-base residual") == pytest.approx(0.2, rel=2e-2)
        assert report.row("inverse dynamics floating-base residual").passed


def test_base_wrench_turns_a_generalized_force_back_into_the_wrench_that_made_it(atlas):
    """J_bᵀ w = τ_b for a wrench w applied at the COM, at a pose with the base turned."""
    q = atlas.nominal_posture()
    q[:3] = [0.3, -0.2, 0.5]
    sk = atlas.skeleton
    sk.setPositions(q)
    body = sk.getRootBodyNode()
    jac = np.asarray(sk.getWorldJacobian(body, np.zeros(3)))[:, :6]
    origin, com = np.asarray(body.getWorldTransform().translation()), K.com(atlas, q)
    torque, force = np.array([5.0, -3.0, 2.0]), np.array([10.0, 20.0, -30.0])
    tau = jac.T @ np.r_[torque + np.cross(com - origin, force), force]
    assert np.allclose(base_wrench(atlas, q, tau), np.r_[torque, force], atol=1e-9)


def test_legs_inside_each_other_are_found_at_the_knots_and_between(littledog):
    """LittleDog's left legs swung towards each other until the front and back lower legs
    cross (hip pitches 0.4 rad in from the home posture's) and back: the self-collision row
    finds them at the knot and between the knots, and a plan of the standing posture has
    none."""
    home = littledog.nominal_posture()
    crossed = home.copy()
    crossed[littledog.dof_index("front_left_hip_pitch")] += 0.4
    crossed[littledog.dof_index("back_left_hip_pitch")] -= 0.4
    qs = [home, crossed, home]
    plan = make(littledog, [0, 0.1, 0.2], qs, [np.zeros(littledog.nv)] * 3)
    self_collision = MinDistance.self_collision(littledog)
    depths = [-self_collision.min_distance(q) for q in plan.q]
    (row,) = physical.penetration_rows(plan, [self_collision])
    assert row.value >= max(depths) > 0.02 and row.passed is False
    assert f"of {plan.num_knots + physical.BETWEEN * (plan.num_knots - 1)} configurations" in row.note
    assert "at or after knots [0, 1]" in row.note, row.note       # between knots 0 and 1, and at 1
    q = standing(littledog)
    still = make(littledog, [0, 0.1], [q, q], [np.zeros(littledog.nv)] * 2)
    (row,) = physical.penetration_rows(still, [self_collision])
    assert row.value == 0.0 and row.passed


def test_a_contact_that_lifts_and_touches_again_is_a_bounce(littledog):
    """An unscheduled contact (complementarity, no stance) on the ground: the front-left foot
    touches, lifts 2 cm, touches again: one bounce; resting throughout: none."""
    q, n = standing(littledog), 5
    lifted = q.copy()
    lifted[littledog.dof_index("floating_base_pos_z")] += 0.02
    ground = Plane.ground()

    def plan(qs):
        traj = make(littledog, np.arange(n) * 0.1, qs, [np.zeros(littledog.nv)] * n)
        traj.surfaces = {"front_left_foot": [ground] * n}
        return traj

    name = "bounces: a contact that lifts and touches again"
    row = verify_trajectory(littledog, plan([q, lifted, q, q, q])).row(name)
    assert row.value == 1 and row.passed is False
    assert "front_left_foot lifts after knot 0, touches at 2" in row.note
    assert verify_trajectory(littledog, plan([q] * n)).row(name).value == 0


def test_a_joint_faster_than_its_limit(atlas):
    """A knee at 1.5 times its velocity limit: the speed row's ratio is 1.5 and it fails."""
    q = atlas.nominal_posture()
    v = np.zeros(atlas.nv)
    knee = atlas.dof_index("l_leg_kny")
    v[knee] = 1.5 * atlas.velocity_limits[knee]
    row = physical.speed_row(atlas, make(atlas, [0, 0.1], [q, q], [v, v]))
    assert row.value == pytest.approx(1.5) and row.passed is False and "l_leg_kny" in row.note


def test_the_report_keeps_two_verdicts(littledog):
    """The plan solves its problem (passed) and is not physical (physical), each in the table."""
    q = standing(littledog)
    up = q.copy()
    up[littledog.dof_index("floating_base_pos_z")] += 0.05
    rest = [np.zeros(littledog.nv)] * 3
    traj = make(littledog, [0, 0.1, 0.2], [up, q, q], rest, quarter_weight(littledog, 3, 1))
    traj.stance = {f: np.array([False, True, True]) for f in FEET}
    report = verify_trajectory(littledog, traj)
    assert not report.physical
    assert "force over an interval with its point off its surface" in report.unphysical()
    assert "physics between the knots" in report.table() and "NOT PHYSICAL" in report.table()


@pytest.mark.parametrize("gait", [g for g, bound in gaits.RESIDUAL_BOUNDS.items() if bound > 0])
def test_every_committed_gait_with_its_residual_held_needs_no_force_on_its_floating_base(littledog, gait):
    """The committed plan (figures/04_*.npz) of each gait planned with its residual held (the
    bound's is not, gaits.RESIDUAL_BOUNDS) under rigid-body dynamics assembled here from DART's
    mass matrix, Coriolis and gravity terms and Jacobians (none of the certificate's code):
    M vdot + C + g - sum J^T F, vdot the backward difference, each foot's force where its sphere
    touches the ground; the force the unactuated base would still need, its world wrench from
    the root's world Jacobian, is within 0.05 m g at every knot."""
    from wholebody.paths import committed_figures_dir

    plan = Trajectory.load(committed_figures_dir() / f"04_{gait}.npz")
    assert plan.sphere_contact == "rolling"
    mg = littledog.mass * 9.81
    sk = littledog.skeleton
    worst = 0.0
    for k in range(1, plan.num_knots):
        vdot = (plan.v[k] - plan.v[k - 1]) / plan.h[k - 1]
        forces = {f: plan.forces[f][k] for f in FEET}
        at = {f: np.array([0.0, 0.0, -_radius(littledog, f)]) for f in FEET}
        tau = testing.reference_inverse_dynamics(littledog, plan.q[k], plan.v[k], vdot, forces, at)
        sk.setPositions(plan.q[k])
        jac = np.asarray(sk.getWorldJacobian(sk.getRootBodyNode(), np.zeros(3)))[:, :6]   # [angular; linear]
        worst = max(worst, float(np.linalg.norm(np.linalg.solve(jac.T, tau[:6])[3:])) / mg)
    assert worst <= 0.05, worst
