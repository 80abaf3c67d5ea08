"""Contact surfaces (planes at any height and tilt, bars with a grasp wrench) in the
transcription, the solvers and the plan certificate; constraint sets and their handles; world
capsules and collision between knots."""

import numpy as np
import pytest
import scipy.sparse as sp

from wholebody import kinematics as K
from wholebody.collision import CollisionModel, WorldCapsule
from wholebody.constraints import MinDistance, NearestDistances
from wholebody.errors import WholeBodyError
from wholebody.surfaces import Bar, GraspWrench, Plane, SurfaceError
from wholebody.testing import assert_jacobian_matches_finite_differences
from wholebody.trajectory import Trajectory
from wholebody.trajopt import solve
from wholebody.trajopt.sets import ConstraintSet
from wholebody.trajopt.transcription import ContactSchedule, Transcription, TranscriptionError
from wholebody.verify import airborne_knots, verify_trajectory

SLAB_TOP = -0.10


def _point(robot, name, q):
    point = next(p for p in robot.all_contact_points() if p.name == name)
    return K.contact_positions(robot, q, [point])[0]


def three_contacts(atlas, n=3, solve_it=True):
    """Atlas standing on a slab (top at z = -0.10), its left hand pushing on a plane tilted 30
    degrees about y, its right hand pulling up on a bar with torque bounds."""
    q = atlas.nominal_posture().copy()
    q[atlas.dof_index("floating_base_pos_z")] += SLAB_TOP
    mg = atlas.mass * 9.81
    slab = Plane.ground(SLAB_TOP, mu=0.8, name="slab")
    below_hand = _point(atlas, "l_hand_grasp", q) + [0.0, 0.0, -0.02]
    slope = Plane.tilted(below_hand, "y", 30.0, mu=0.5, name="slope")
    r_hand = _point(atlas, "r_hand_grasp", q)
    bar = Bar(r_hand + [0.03, -0.3, 0.0], r_hand + [0.03, 0.3, 0.0], 0.02, GraspWrench(0.3 * mg, 5.0, 2.0))
    points = [p.name for p in atlas.all_contact_points()]
    surfaces = {p: slab for p in points if "foot" in p} | {"l_hand_grasp": slope, "r_hand_grasp": bar}
    tr = Transcription(atlas, n, ContactSchedule(points, np.ones((len(points), n), bool), surfaces),
                       (0.05, 0.2), (0.1, 0.4), terrain_height=SLAB_TOP, q_nominal=q, Q=1.0, Qv=0.1,
                       Q_force=1e-3)
    f = tr.layout.idx["F"]
    left, right = points.index("l_hand_grasp"), points.index("r_hand_grasp")
    for k in range(n):      # the hands carry load: push 0.05 m g into the slope, pull 0.05 m g up
        tr.add_linear(f[k, 3 * left:3 * left + 3], slope.normal, 0.05, np.inf, "left hand pushes")
        tr.add_linear([f[k, 3 * right + 2]], [1.0], 0.05, np.inf, "right hand pulls")
    x0 = np.zeros(tr.n)
    x0[tr.layout.idx["q"]] = q
    x0[tr.layout.idx["r"]] = K.com(atlas, q)
    x0[tr.layout.idx["F"][:, 2:24:3]] = 1 / 8
    x0[tr.layout.idx["h"]] = 0.1
    result = solve(tr, x0, progress=False) if solve_it else None
    return tr, x0, result, (slab, slope, bar)


@pytest.fixture(scope="module")
def solved(request):
    atlas = request.getfixturevalue("atlas")
    return three_contacts(atlas)


def test_three_contacts_converge(solved):
    tr, _, result, _ = solved
    assert result.success, result.message
    assert max(tr.violation(result.x).values()) <= 1e-6


def test_three_contacts_points_lie_on_their_surfaces(atlas, solved):
    """Measured on DART's kinematics of the plan, with each surface's geometry written out."""
    tr, _, result, (slab, slope, bar) = solved
    traj = tr.trajectory(result.x)
    for q in traj.q:
        for name in [p.name for p in atlas.all_contact_points() if "foot" in p.name]:
            assert abs(_point(atlas, name, q)[2] - SLAB_TOP) <= 1e-6
        p = _point(atlas, "l_hand_grasp", q)
        assert abs((p - slope.point) @ np.array([0.5, 0.0, np.sqrt(3) / 2])) <= 1e-6
        p = _point(atlas, "r_hand_grasp", q)
        axis = (bar.end - bar.start) / np.linalg.norm(bar.end - bar.start)
        assert np.linalg.norm(np.cross(p - bar.start, axis)) <= 1e-6          # on the axis
        assert 0 <= (p - bar.start) @ axis <= bar.length


def test_three_contacts_forces_lie_in_the_cones_of_their_surfaces(atlas, solved):
    tr, _, result, (slab, slope, bar) = solved
    traj, mg = tr.trajectory(result.x), atlas.mass * 9.81
    tol = 1e-6 * mg
    for name, f in traj.forces.items():
        if "foot" in name:
            assert np.all(np.linalg.norm(f[:, :2], axis=1) <= 0.8 * f[:, 2] + tol)
    n = np.array([0.5, 0.0, np.sqrt(3) / 2])
    f = traj.forces["l_hand_grasp"]
    push = f @ n
    assert np.all(push >= 0.05 * mg - tol)
    assert np.all(np.linalg.norm(f - push[:, None] * n, axis=1) <= 0.5 * push + tol)
    # the vertical cone with the slope's mu is not what holds: the tilt matters
    assert np.any(np.linalg.norm(f[:, :2], axis=1) > 0.5 * f[:, 2] + 1e-3 * mg)
    assert np.all(np.linalg.norm(traj.forces["r_hand_grasp"], axis=1) <= bar.wrench.force_max + tol)


def test_three_contacts_grasp_torques_within_their_bounds_in_the_bar_frame(atlas, solved):
    tr, _, result, (_, _, bar) = solved
    tau = tr.trajectory(result.x).torques["r_hand_grasp"]
    tol = 1e-6 * atlas.mass * 9.81
    axis = (bar.end - bar.start) / np.linalg.norm(bar.end - bar.start)
    along = tau @ axis
    across = tau - along[:, None] * axis
    assert np.all(np.abs(along) <= bar.wrench.torque_axis + tol)
    assert np.all(np.linalg.norm(across, axis=1) <= np.sqrt(2) * bar.wrench.torque_perp + tol)
    assert np.all(np.abs(across @ bar.frame[1:].T) <= bar.wrench.torque_perp + tol)
    assert np.abs(tau).max() > 0.5            # the hand does use a torque


def test_three_contacts_certificate_reads_the_surfaces(atlas, solved, tmp_path):
    """verify_trajectory passes with the plan's surfaces, also after a save and a load; moved
    off its bar, the hand fails it."""
    tr, _, result, _ = solved
    traj = tr.trajectory(result.x)
    report = verify_trajectory(atlas, traj)
    assert report.passed, report.table()
    assert report.value("stance point on its surface") <= 1e-6
    assert report.value("grasp torques in their bars' bounds") <= 1e-6
    loaded = Trajectory.load(traj.save(tmp_path / "three.npz"))
    assert [s.name for s in loaded.surfaces["r_hand_grasp"]] == ["bar"] * 3
    assert verify_trajectory(atlas, loaded).passed
    bar = loaded.surfaces["r_hand_grasp"][0]
    moved = Bar(bar.start + [0, 0, 0.01], bar.end + [0, 0, 0.01], bar.radius, bar.wrench, "bar")
    loaded.surfaces["r_hand_grasp"] = [moved] * 3
    off = verify_trajectory(atlas, loaded).value("stance point on its surface")
    assert off == pytest.approx(0.01, abs=1e-5)
    assert not airborne_knots(atlas, traj).any()


def test_surface_sets_jacobian(atlas):
    """Placement on a slab, a tilted plane and a bar (with its length rows), no sliding, and
    clearance of the lifted left foot, against central differences."""
    tr, _, _, _ = three_contacts(atlas, solve_it=False)
    stance = tr.stance.copy()
    stance[:4, 1] = False
    hands = {"l_hand_grasp": tr.surfaces[2], "r_hand_grasp": tr.surfaces[3]}
    tr2 = Transcription(atlas, 3, ContactSchedule([p.name for p in tr.points], stance, hands),
                        (0.02, 0.08), (0.04, 0.16), terrain_height=SLAB_TOP)
    groups = {"stance: on the surface", "stance: within the bar", "stance: no sliding", "swing: clearance"}
    assert groups <= set(tr2.violation(np.zeros(tr2.n)))
    assert_jacobian_matches_finite_differences(tr2, rotation_scale=0.3)


@pytest.mark.parametrize("form", [MinDistance, NearestDistances])
def test_interpolated_collision_catches_what_the_knots_miss(littledog, form):
    """LittleDog's body passes under a beam between two knots: at the knots every pair is
    far apart, between them the body comes within 3 cm. The set between knots sees it, in
    metres at the interpolated configurations, and its Jacobian matches central differences:
    for the hinge penalty (one row per interval) and for the nearest pairs' distances (rows at
    every interpolated configuration)."""
    feet = ["front_left_foot", "front_right_foot", "back_left_foot", "back_right_foot"]
    tr = Transcription(littledog, 3, ContactSchedule(feet, np.ones((4, 3), bool)), (0.02, 0.08), (0.04, 0.16))
    beam = WorldCapsule("beam", (0.0, -1.0, 0.225), (0.0, 1.0, 0.225), 0.02)
    model = CollisionModel(littledog, world=[beam], only_between=([], []))     # robot-world pairs only
    at_knots = tr.add_constraint(form(model, 0.05, name="beam"), range(3))
    handle = tr.add_interpolated_collision(form(model, 0.05, name="beam"), per_interval=3)
    assert handle.name == "beam (between knots)" and list(handle.knots) == [0, 1, 2]
    rng = np.random.default_rng(1)
    x = np.zeros(tr.n)
    for k, base_x in enumerate((-0.4, 0.4, 0.45)):
        q = littledog.nominal_posture()
        q[3] = base_x
        x[tr.layout.idx["q"][k]] = q + rng.normal(scale=0.005, size=q.size)
    between = [(1 - s) * x[tr.layout.idx["q"][k]] + s * x[tr.layout.idx["q"][k + 1]]
               for k in range(2) for s in (0.25, 0.5, 0.75)]
    closest = min(model.min_distance(q) for q in between)
    assert 0 < closest < 0.04
    assert at_knots.measured(x) == 0.0 and at_knots.violation(x) == 0.0
    assert handle.measured(x) == pytest.approx(0.05 - closest, abs=1e-9)
    assert tr.violation(x)["beam (between knots)"] >= handle.measured(x)
    c, rows, cols, data, _ = tr.nonlinear(x)
    mask = tr.row_owner == tr.sets.index(handle.set)
    jac = sp.coo_matrix((data, (rows, cols)), shape=(c.size, tr.n)).toarray()[mask]
    eps = 1e-6
    qcols = tr.layout.idx["q"].ravel()
    fd = np.column_stack([tr.nonlinear(x + eps * e)[0][mask] - tr.nonlinear(x - eps * e)[0][mask]
                          for e in np.eye(tr.n)[qcols]]) / (2 * eps)
    assert np.abs(fd).max() > 0
    np.testing.assert_allclose(jac[:, qcols], fd, atol=1e-6 * max(1, np.abs(fd).max()))


def test_world_capsule_distance_is_exact(atlas):
    """A capsule across the head's box (upright at the nominal posture), 0.3 m above its top
    face: DART's distance is 0.3 m minus the radius, from the capsule's transform and shape."""
    q = atlas.nominal_posture()
    K.com(atlas, q)                                   # sets the pose
    node = atlas.skeleton.getBodyNode("head").getShapeNode(0)
    pose, size = node.getWorldTransform().matrix(), node.getShape().getSize()
    assert np.allclose(pose[:3, :3], np.eye(3))
    top = pose[2, 3] + size[2] / 2
    beam = WorldCapsule("beam", (pose[0, 3], -2.0, top + 0.3), (pose[0, 3], 2.0, top + 0.3), 0.05)
    head = [p for p in CollisionModel(atlas, world=[beam]).distances(q) if p.body1 == "head"]
    assert head and min(p.distance for p in head) == pytest.approx(0.25, abs=1e-6)
    with pytest.raises(WholeBodyError, match="zero length"):
        WorldCapsule("bad", (0, 0, 1), (0, 0, 1), 0.1)
    with pytest.raises(WholeBodyError, match="radius must be > 0"):
        WorldCapsule("bad", (0, 0, 1), (0, 0, 2), 0.0)


class _HeightFloor(ConstraintSet):
    """Test set: the COM at least ``floor`` high, r_z - floor >= 0 at every knot."""

    name = "COM floor"
    blocks = ("r",)

    def __init__(self, floor):
        self.floor = floor

    def add_rows(self, problem, rows, s):
        rows.block(self.name, s["r"][:, 2:] - self.floor,
                   lambda: [(problem.layout.idx["r"][:, 2:], 1.0)], inequality=True)


def test_set_handles_read_remove_and_relax(littledog):
    feet = ["front_left_foot", "front_right_foot", "back_left_foot", "back_right_foot"]
    tr = Transcription(littledog, 3, ContactSchedule(feet, np.ones((4, 3), bool)), (0.02, 0.08), (0.04, 0.16))
    x = np.zeros(tr.n)
    x[tr.layout.idx["r"][:, 2]] = [0.10, 0.20, 0.30]
    handle = tr.add_set(_HeightFloor(0.25))
    np.testing.assert_allclose(handle.rows(x), [-0.15, -0.05, 0.05])
    assert handle.violation(x) == pytest.approx(0.15)
    assert tr.violation(x)["COM floor"] == pytest.approx(0.15)
    handle.relax(0.2)
    assert handle.violation(x) == 0.0 and tr.violation(x)["COM floor"] == 0.0
    assert handle.inequalities(x).all()
    handle.remove()
    assert "COM floor" not in tr.violation(x) and handle.set not in tr.sets
    with pytest.raises(TranscriptionError, match="constraint set 'COM floor' was removed from the problem"):
        handle.violation(x)
    coupling = tr.set_handle("coupling")
    assert coupling.blocks == ("q", "v", "r", "rd", "k") and coupling.violation(x) > 0
    euler = tr.set_handle("Euler")
    euler.relax(1.0)                    # an equality becomes |c| <= 1
    assert euler.violation(x) == 0.0
    newton = tr.linear_set("Newton: m rdd = sum F + m g")
    assert newton.violation(x) == pytest.approx(1.0)          # rdd = 0, F = 0: 1 g short
    newton.relax(1.0)
    assert newton.violation(x) == 0.0
    with pytest.raises(TranscriptionError, match=r"no constraint set 'gaze'; sets: \['coupling'"):
        tr.set_handle("gaze")
    with pytest.raises(TranscriptionError, match=r"no linear set 'ties'; linear sets: \['Newton"):
        tr.linear_set("ties")
    with pytest.raises(TranscriptionError, match="touches unknown blocks \\['lambda'\\]"):
        bad = _HeightFloor(0.0)
        bad.blocks = ("lambda",)
        tr.add_set(bad)
    with pytest.raises(TranscriptionError, match="relaxed by a finite tolerance >= 0"):
        euler.relax(-1.0)


@pytest.mark.parametrize("make, message", [
    (lambda: Plane((0, 0, 0), (0, 0, 0)), r"normal of plane 'plane' must be non-zero"),
    (lambda: Plane((0, 0, 0), (0, np.nan, 1)), r"normal of plane 'plane' must be a finite 3-vector"),
    (lambda: Plane((0, 0, 0), (0, 0, 1), mu=0.0),
     r"friction coefficient mu of plane 'plane' must be a finite number > 0, got 0.0"),
    (lambda: Plane.ground(0.0, mu=-1.0), r"mu of plane 'ground' must be a finite number > 0, got -1.0"),
    (lambda: Plane.tilted((0, 0, 0), "z", 30), r"a tilt is about 'x' or 'y', got 'z'"),
    (lambda: Bar((0, 0, 1), (0, 0, 1), 0.02, GraspWrench(100, 5, 1)), r"bar 'bar' has zero length"),
    (lambda: Bar((0, 0, 1), (0, 1, 1), 0.02, (100, 5, 1)), r"the wrench of bar 'bar' must be a GraspWrench"),
    (lambda: GraspWrench(100, -1, 1), r"grasp torque bound torque_axis \[N m\] must be a finite number >= 0, "
                                      r"got -1.0"),
    (lambda: GraspWrench(100, 1, -0.5), r"torque_perp \[N m\] must be a finite number >= 0"),
    (lambda: GraspWrench(0, 1, 1), r"grasp force bound force_max \[N\] must be a finite number > 0"),
])
def test_bad_surfaces(make, message):
    with pytest.raises(SurfaceError, match=message):
        make()


def test_bad_surface_schedules(littledog):
    feet = ["front_left_foot", "front_right_foot", "back_left_foot", "back_right_foot"]
    stance = np.ones((4, 4), bool)
    stance[0, 3] = False
    a, b = Plane.ground(0.0, name="floor"), Plane.ground(0.1, name="stage")

    def build(surfaces):
        schedule = ContactSchedule(feet, stance, surfaces)
        return Transcription(littledog, 4, schedule, (0.02, 0.08), (0.06, 0.24))

    with pytest.raises(TranscriptionError, match="'front_left_foot' is scheduled on two surfaces at knot 1: "
                                                 "'floor' and 'stage'"):
        build({"front_left_foot": [(a, [0, 1]), (b, [1, 2])]})
    with pytest.raises(TranscriptionError, match=r"put on 'stage' at knots \[3\], where the schedule has it "
                                                 r"in swing"):
        build({"front_left_foot": [(b, [2, 3])]})
    with pytest.raises(TranscriptionError, match=r"surfaces given for \['nose'\], which are not in the sch"):
        build({"nose": a})
    with pytest.raises(TranscriptionError, match=r"knots \[5\] of 'front_left_foot' on 'stage' must be "
                                                 r"integers in 0..3"):
        build({"front_left_foot": [(b, [5])]})
    with pytest.raises(SurfaceError, match="the surface of 'front_left_foot' must be a surface"):
        build({"front_left_foot": 0.1})
    tr = build({"front_left_foot": [(a, [0]), (b, [1, 2])]})
    assert [s.name for s in tr.surfaces] == ["ground", "floor", "stage"]
    assert tr.surface_index[0].tolist() == [1, 2, 2, -1]
    # no sliding row between knots 0 and 1 for the front left foot: it changes surface there
    held = {(int(k), int(j)) for _, ks, js in tr.stance_groups(held=True)
            for k, j in zip(ks, js, strict=True)}
    assert (0, 0) not in held and (1, 0) in held
