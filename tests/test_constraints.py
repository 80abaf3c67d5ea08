"""Every constraint type: analytic Jacobians against central finite differences in the raw
coordinates q (and auxiliary variables), at random configurations; and bad parameters."""

import numpy as np
import pytest

from wholebody import constraints as C
from wholebody import kinematics as K
from wholebody.collision import CollisionModel, WorldBox
from wholebody.constraints import ConstraintError
from wholebody.errors import DimensionError, NonFiniteError, UnknownNameError
from wholebody.testing import random_states


def fd_check(constraint, qs, aux=None, eps=1e-6, atol=1e-6):
    g, jacs, jac_aux = constraint.evaluate(qs, aux)
    assert g.shape == (constraint.size,)
    for k, q in enumerate(qs):
        fd = np.zeros_like(jacs[k])
        for i in range(q.size):
            plus, minus = [x.copy() for x in qs], [x.copy() for x in qs]
            plus[k][i] += eps
            minus[k][i] -= eps
            fd[:, i] = (constraint.values(plus, aux) - constraint.values(minus, aux)) / (2 * eps)
        np.testing.assert_allclose(jacs[k], fd, atol=atol * max(1, np.abs(fd).max()),
                                   err_msg=f"{constraint.name}, knot {k}")
    if constraint.num_aux:
        fd = np.column_stack([(constraint.values(qs, aux + eps * e) - constraint.values(qs, aux - eps * e))
                              / (2 * eps) for e in np.eye(constraint.num_aux)])
        np.testing.assert_allclose(jac_aux, fd, atol=atol)


def atlas_constraints(atlas):
    rot = K.frame_pose(atlas, atlas.nominal_posture(), "l_hand_palm")[:3, :3]
    polytope_a = np.vstack([np.eye(3), -np.eye(3), [[1, 1, 0]]])
    return [
        C.PointInBox(atlas, "r_hand_grasp", [0.2, -0.6, 0.8], [0.6, -0.2, 1.2]),
        C.PointInBox(atlas, "l_foot_toe", [-1, -1, 0], [1, 1, 0], point=[0.01, 0.02, 0.0]),
        C.PointInBox(atlas, "r_hand_grasp", [-1, -1, -1], [1, 1, 1], relative_to="utorso"),
        C.PointInPolytope(atlas, "l_foot_sole", polytope_a, np.r_[np.ones(3), np.ones(3), 1.5]),
        C.PointInPolytope(atlas, "r_foot_sole", polytope_a, np.r_[np.ones(6), 1.0], relative_to="pelvis"),
        C.Orientation(atlas, "l_hand_palm", rot, tolerance=0.0),
        C.Orientation(atlas, "l_hand_palm", rot, tolerance=0.1),
        C.Gaze(atlas, "head_camera", [0, 0, 1], [1.0, -0.3, 1.0], np.radians(15)),
        C.Gaze(atlas, "head_camera", [0, 0, 1], [0, 0, 0], np.radians(15), target_frame="r_hand_grasp"),
        C.GazeDirection(atlas, "head_camera", [0, 0, 1], [1.0, 0.2, 0.0], np.radians(15)),
        C.ComBounds(atlas, [-0.1, -0.1, 0.9], [0.1, 0.1, np.inf]),
        C.PostureBounds(atlas, ["l_leg_kny", "r_leg_kny"], 0.3, 2.0),
    ]


def test_single_knot_jacobians(atlas):
    for q, _ in random_states(atlas, n=20, seed=30):
        for c in atlas_constraints(atlas):
            fd_check(c, [q])


def test_quasi_static_balance_jacobian(atlas, littledog):
    for robot, sets in [(atlas, ["l_foot", "r_foot"]), (littledog, list(littledog.contact_points))]:
        c = C.QuasiStaticBalance(robot, sets, shrink=0.8)
        rng = np.random.default_rng(3)
        for q, _ in random_states(robot, n=20, seed=31):
            fd_check(c, [q], aux=rng.dirichlet(np.ones(c.num_aux)))


def test_quasi_static_balance_is_zero_for_a_balanced_stance(atlas):
    q = atlas.nominal_posture()
    c = C.QuasiStaticBalance(atlas, ["l_foot", "r_foot"])
    pts = K.contact_positions(atlas, q, ["l_foot", "r_foot"])[:, :2]
    com = K.com(atlas, q)[:2]
    # weights reproducing the COM from the points (least-norm, non-negative here)
    w = np.linalg.lstsq(np.vstack([pts.T, np.ones(len(pts))]), np.r_[com, 1], rcond=None)[0]
    assert np.all(w >= 0)
    assert c.violation(c.values([q], w)) < 1e-12


def test_multi_knot_jacobians(atlas):
    states = random_states(atlas, n=20, seed=32)
    fixed = C.FixedPoint(atlas, "r_foot_toe", num_knots=3)
    change = C.PostureChange(atlas, 0.1)
    for i in range(0, 18, 3):
        fd_check(fixed, [states[i][0], states[i + 1][0], states[i + 2][0]])
        fd_check(change, [states[i][0], states[i + 1][0]])
    q = atlas.nominal_posture()
    assert fixed.violation(fixed.values([q, q, q])) == 0.0


EXACT_WHEN_PENETRATING = {frozenset(["SphereShape"]), frozenset(["SphereShape", "BoxShape"]),
                          frozenset(["SphereShape", "CapsuleShape"]), frozenset(["CapsuleShape"])}


def test_collision_penalty_jacobian_including_penetration(littledog):
    """Feet (spheres) pushed into the ground, legs (capsules) crossing each other."""
    model = CollisionModel(littledog, world=[WorldBox.ground()])
    c = C.MinDistance(model, d_min=0.02)
    q = littledog.nominal_posture()
    checked = {"penetrating": 0, "clear": 0}
    rng = np.random.default_rng(5)
    for _ in range(200):
        x = q.copy()
        x[6:] += rng.normal(scale=0.6, size=12)
        x[5] += rng.uniform(-0.04, 0.02)
        active = [p for p in model.distances(x, within=0.02) if p.distance < 0.02]
        if not active or any(p.distance < 0 and frozenset(p.kinds) not in EXACT_WHEN_PENETRATING
                             for p in active):
            continue  # see wholebody.collision: DART is not exact for those penetrations
        fd_check(c, [x], eps=1e-7, atol=1e-5)
        checked["penetrating" if min(p.distance for p in active) < 0 else "clear"] += 1
    assert checked["penetrating"] >= 5 and checked["clear"] >= 2, checked


def test_collision_at_many_knots_equals_one_at_a_time(littledog):
    """MinDistance.evaluate_many (bounding volumes of all knots at once, DART only where a
    pair comes near) gives what evaluate gives knot by knot; CollisionModel.near agrees with
    the pairs distances() finds: the left vs right lower legs (the gallop's set) and the feet
    against the ground."""
    legs = (["front_left_lower_leg", "back_left_lower_leg"],
            ["front_right_lower_leg", "back_right_lower_leg"])
    rng = np.random.default_rng(8)
    qs = np.tile(littledog.nominal_posture(), (60, 1))
    qs[:, 6:] += rng.normal(scale=0.6, size=(60, 12))
    qs[:, 5] += rng.uniform(-0.01, 0.1, size=60)
    upper = [b for b in littledog.body_names if "lower_leg" not in b]
    for model in (CollisionModel(littledog, only_between=legs),
                  CollisionModel(littledog, world=[WorldBox.ground()], touching={"ground": upper},
                                 only_between=(legs[0][:1], legs[1][:1]))):
        check_near_and_many(model, qs)


def test_broadphase_bounds_never_exceed_the_distances(atlas):
    """CollisionModel's lower bounds (shape supports along the centres' line, bounding boxes
    against world boxes, supports against a capsule's segment) are at most DART's distance for
    every pair, and against the capsule within the shape's bounding radius of it, at random
    configurations of Atlas among walls, a tilted beam and the ground, penetrating ones too;
    and distances(q, within) finds every pair closer than within, after near() too (which
    keeps its bounds for them)."""
    from wholebody.collision import WorldCapsule

    world = [WorldBox.ground(), WorldBox("wall", [0.3, 0.0, 1.0], [0.2, 2.0, 2.0]),
             WorldCapsule("beam", [0.0, 1.0, 1.8], [0.0, -1.0, 0.6], 0.1)]
    model = CollisionModel(atlas, world=world)
    rng = np.random.default_rng(5)
    near, qs = 0, []
    for _ in range(15):
        q = K.random_configuration(atlas, rng)
        q[3:6] = [rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(0.6, 1.2)]
        atlas.skeleton.setPositions(q)
        poses = np.array([atlas.skeleton.getBodyNode(i).getWorldTransform().matrix()
                          for i in range(len(atlas.body_names))])
        bounds = np.concatenate(model._bounds(model._shape_frames(poses)))
        every = model.distances(q)
        distance = np.array([p.distance for p in every])
        assert np.all(bounds <= distance + 1e-12)
        # against a capsule the bound is within the shape's bounding radius R of the distance
        # (the distance is at most its centre's): the tilted beam's bounding box is no bound
        beam = len(model.self_pairs) + np.flatnonzero(model.world_pairs[:, 1] == 2)
        radius = model.node_radius[model.world_pairs[model.world_pairs[:, 1] == 2, 0]]
        far = distance[beam] > radius
        assert far.sum() > 10 and np.all(bounds[beam][far] >= distance[beam][far] - radius[far] - 1e-12)
        close = {(p.shape1, p.shape2) for p in every if p.distance < 0.05}
        assert close <= {(p.shape1, p.shape2) for p in model.distances(q, within=0.05)}
        near += len(close)
        qs.append(q)
    assert near > 15          # the configurations have close and penetrating pairs to find
    # distances() after near() reuses near()'s bounds: the same pairs as a fresh model finds
    reused, fresh = CollisionModel(atlas, world=world), CollisionModel(atlas, world=world)
    assert reused.near(np.array(qs), 0.04).sum() >= 5
    for q in qs:
        found, fresh_found = ({(p.shape1, p.shape2, p.distance) for p in m.distances(q, within=0.04)}
                              for m in (reused, fresh))
        assert found == fresh_found


def check_near_and_many(model, qs):
    c = C.MinDistance(model, d_min=0.02)
    near = model.near(qs, within=0.02)
    assert near.sum() >= 5 and (~near).sum() >= 5, near.sum()
    assert [len(model.distances(q, within=0.02)) > 0 for q in qs] == near.tolist()
    g, jac = c.evaluate_many(qs)
    for k, q in enumerate(qs):
        gk, jk, _ = c.evaluate(q)
        np.testing.assert_array_equal(g[k], gk)
        np.testing.assert_array_equal(jac[k], jk[0])
    assert np.all(g[~near] == 0) and np.any(g[near] > 0)


def test_gamma_hinge():
    from wholebody.collision import gamma, gamma_derivative
    x = np.linspace(-50, 5, 2001)
    g = gamma(x)
    assert np.all(g[x >= 0] == 0) and np.all(g[x < 0] > 0)
    assert abs(gamma(np.array([-1e6]))[0] / 1e6 - 1) < 1e-5, "asymptote -x"
    xs = x[(x < -1e-2) | (x > 1e-2)]
    fd = (gamma(xs + 1e-7) - gamma(xs - 1e-7)) / 2e-7
    np.testing.assert_allclose(gamma_derivative(xs), fd, atol=1e-6)


def test_penalty_zero_iff_all_pairs_beyond_d_min(littledog):
    model = CollisionModel(littledog, world=[WorldBox.ground()],
                           touching={"ground": [b for b in littledog.body_names if "lower_leg" in b]})
    q = littledog.nominal_posture()
    dmin_all = model.min_distance(q)
    assert dmin_all > 0.005
    assert model.penalty(q, d_min=0.9 * dmin_all) == 0.0
    assert model.penalty(q, d_min=1.1 * dmin_all) > 0.0
    crossed = q.copy()
    crossed[littledog.dof_index("front_left_hip_roll")] = -0.6
    crossed[littledog.dof_index("front_right_hip_roll")] = 0.6
    crossed[littledog.dof_index("front_left_knee")] = -0.4
    crossed[littledog.dof_index("front_right_knee")] = -0.4
    assert model.min_distance(crossed) < 0, "the front legs cross"
    assert model.penalty(crossed, d_min=0.0) > 0.0


def test_the_smallest_distance_is_the_smallest_over_every_pair(atlas):
    """min_distance measures pairs in the order of their bounds and stops where a bound passes
    the smallest distance found: the same minimum as every pair's distance, measured one by one."""
    wall = WorldBox("wall", (0.45, 0.0, 1.0), (0.1, 2.0, 2.0))
    model = CollisionModel(atlas, world=[WorldBox.ground(), wall])
    rng = np.random.default_rng(3)
    nominal = atlas.nominal_posture()
    for scale in (0.0, 0.3, 0.8, 1.5):          # from apart to crossed limbs and a body in the wall
        q = nominal + scale * rng.uniform(-1, 1, nominal.size) * (np.arange(nominal.size) >= 6)
        q = np.clip(q, atlas.position_lower, atlas.position_upper)
        fresh = CollisionModel(atlas, world=model.world)
        every = min(p.distance for p in fresh.distances(q))
        assert model.min_distance(q) == every
        for within in (0.05, 0.2):
            near = [p.distance for p in fresh.distances(q, within)]
            smallest = CollisionModel(atlas, world=model.world).min_distance(q, within)
            assert smallest == min(near, default=np.inf)


def test_bad_constraint_parameters(atlas):
    with pytest.raises(UnknownNameError, match="unknown frame 'l_hnd'"):
        C.PointInBox(atlas, "l_hnd", [0, 0, 0], [1, 1, 1])
    with pytest.raises(UnknownNameError, match="unknown frame 'torso'"):
        C.PointInBox(atlas, "l_hand_palm", [0, 0, 0], [1, 1, 1], relative_to="torso")
    for bad in (0.0, -0.1, np.pi / 2 + 0.01, np.nan):
        with pytest.raises(ConstraintError, match=r"half-angle must be in \(0, pi/2\]"):
            C.Gaze(atlas, "head_camera", [0, 0, 1], [1, 0, 1], bad)
    with pytest.raises(ConstraintError, match="empty box.*lower > upper on axes \\[0\\]"):
        C.PointInBox(atlas, "l_foot_sole", [1, 0, 0], [0, 1, 1])
    with pytest.raises(ConstraintError, match="empty polytope"):
        C.PointInPolytope(atlas, "l_foot_sole", [[1, 0, 0], [-1, 0, 0]], [0, -1])
    with pytest.raises(ConstraintError, match="degenerate polytope.*no interior"):
        C.PointInPolytope(atlas, "l_foot_sole", [[0, 0, 1], [0, 0, -1]], [0, 0])
    with pytest.raises(ConstraintError, match=r"minimum distance d_min must be .* >= 0 m, got -0.01"):
        C.MinDistance(CollisionModel(atlas), d_min=-0.01)
    with pytest.raises(NonFiniteError, match="box lower bound contains NaN"):
        C.PointInBox(atlas, "l_foot_sole", [np.nan, 0, 0], [1, 1, 1])
    with pytest.raises(NonFiniteError, match="gaze target contains NaN"):
        C.Gaze(atlas, "head_camera", [0, 0, 1], [np.nan, 0, 1], 0.2)
    with pytest.raises(ConstraintError, match=r"gaze direction must be a finite non-zero vector, got \[0.0"):
        C.GazeDirection(atlas, "head_camera", [0, 0, 1], [0, 0, 0], 0.2)
    with pytest.raises(ConstraintError, match=r"half-angle must be in \(0, pi\] rad, got 0.0"):
        C.GazeDirection(atlas, "head_camera", [0, 0, 1], [1, 0, 0], 0.0)
    with pytest.raises(ConstraintError, match="not a rotation matrix"):
        C.Orientation(atlas, "l_hand_palm", 2 * np.eye(3))
    with pytest.raises(ConstraintError, match=r"tolerance must be in \[0, pi\]"):
        C.Orientation(atlas, "l_hand_palm", np.eye(3), tolerance=-1)
    with pytest.raises(ConstraintError, match="at least 2 knots"):
        C.FixedPoint(atlas, "l_foot_sole", num_knots=1)


def test_constraint_given_wrong_sizes(atlas):
    c = C.PointInBox(atlas, "l_foot_sole", [0, 0, 0], [1, 1, 1])
    message = r"q \(constraint 'l_foot_sole in box'\) has shape \(30,\), expected \(36,\)"
    with pytest.raises(DimensionError, match=message):
        c.evaluate([np.zeros(30)])
    with pytest.raises(DimensionError, match="takes the configurations of 1 knot"):
        c.evaluate([np.zeros(36), np.zeros(36)])
    balance = C.QuasiStaticBalance(atlas, ["l_foot"])
    with pytest.raises(DimensionError, match="has 4 auxiliary variables"):
        balance.evaluate([atlas.nominal_posture()], np.zeros(3))


def test_nearest_distances_rows_and_jacobian(atlas):
    """NearestDistances: its rows are the smallest pair distances in increasing order, capped
    at d_min + reach, the first the model's minimum distance; their Jacobian matches central
    differences where no two pairs are within the finite-difference step of swapping rank."""
    model = CollisionModel(atlas, world=[WorldBox.ground()], touching={"ground": ["l_foot", "r_foot"]})
    c = C.NearestDistances(model, 0.03, slots=6, reach=0.03)
    assert c.size == c.slots and np.all(c.lower == 0.03) and c.units == "m" and c.blind_band() == 0.0
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(30):
        q = atlas.nominal_posture().copy()
        q[6:] += rng.normal(scale=0.15, size=atlas.nq - 6)
        g = c.values([q])
        assert np.all(np.diff(g) >= 0) and np.all(g <= c.cap)
        assert g[0] == pytest.approx(min(model.min_distance(q), c.cap), abs=1e-12)
        found = np.sort([p.distance for p in model.distances(q, within=c.cap) if p.distance < c.cap])
        if found.size == 0 or found.size > c.slots or np.min(np.diff(np.r_[found, c.cap])) < 1e-4 \
                or found.min() < 0:
            continue
        fd_check(c, [q], eps=1e-7, atol=1e-5)
        checked += 1
    assert checked >= 3, checked
    g, jac = c.evaluate_many(np.tile(atlas.nominal_posture(), (2, 1)))
    np.testing.assert_array_equal(g[0], c.values([atlas.nominal_posture()]))


def _slab_under_the_hand(atlas, q, gap: float):
    """A world slab whose top face is parallel to a face of the left hand's collision box,
    ``gap`` [m] from it: a collision model of the hand with it alone, and the hand's shape name."""
    probe = CollisionModel(atlas)
    node = next(n for n in probe.nodes if n.getName().startswith("l_hand"))
    probe.distances(q)
    pose = node.getWorldTransform().matrix()
    half = 0.5 * np.asarray(node.getShape().getSize())
    axis = pose[:3, 2]                                   # the slab below the hand's local -z face
    thickness = 0.2
    center = pose[:3, 3] - (half[2] + gap + thickness / 2) * axis
    slab = WorldBox("slab", tuple(center), (0.3, 0.3, thickness), pose[:3, :3].copy())
    others = [(body, "slab") for body in atlas.body_names if body != "l_hand"]
    return CollisionModel(atlas, world=[slab], ignore_pairs=others, only_between=([], [])), node.getName()


def test_corner_rows_smooth_where_a_face_is_parallel_to_the_ground(atlas):
    """A box face parallel to a world face: four corners tie for the distance, and the pair's
    distance has a kink there (its one-sided slopes differ along a wrist joint), where each
    corner's distance is smooth (its gradient matches central differences) and the lowest of
    them is the pair's distance on both sides."""
    q = atlas.nominal_posture()
    model, hand = _slab_under_the_hand(atlas, q, 0.02)

    def pair(qq):
        return next(p for p in model.distances(qq) if p.shape1 == hand)

    p0 = pair(q)
    corners = model.corner_distances(p0)
    lows = sorted(c.distance for c in corners)
    assert len(corners) == 8 and p0.distance == pytest.approx(0.02, abs=1e-9)
    assert lows[0] == pytest.approx(0.02, abs=1e-9) and lows[3] - lows[0] < 1e-9 and lows[4] - lows[0] > 0.01
    eps = 1e-5
    kinked = 0
    for joint in ("l_arm_uwy", "l_arm_mwx", "l_arm_lwy"):
        step = np.zeros(atlas.nv)
        step[atlas.dof_index(joint)] = 1.0
        up = (pair(K.integrate(atlas, q, step, eps)).distance - p0.distance) / eps
        down = (p0.distance - pair(K.integrate(atlas, q, step, -eps)).distance) / eps
        kinked += abs(up - down) > 1e-3
        for sign in (1, -1):
            p = pair(K.integrate(atlas, q, step, sign * eps))
            assert p.distance == pytest.approx(min(c.distance for c in model.corner_distances(p)), abs=1e-9)
    assert kinked >= 1
    # each corner's gradient against central differences along every coordinate
    model.distances(q)
    grads = [model.distance_gradient(c) for c in model.corner_distances(pair(q))]
    for j in range(atlas.nv):
        step = np.zeros(atlas.nv)
        step[j] = 1e-7
        plus = model.corner_distances(pair(K.integrate(atlas, q, step)))
        minus = model.corner_distances(pair(K.integrate(atlas, q, -step)))
        for i, grad in enumerate(grads):
            assert grad[j] == pytest.approx((plus[i].distance - minus[i].distance) / 2e-7, abs=1e-6), (i, j)
    rows = C.NearestDistances(model, 0.03, slots=12, reach=0.03, corners=True).values([q])
    plain = C.NearestDistances(model, 0.03, slots=12, reach=0.03).values([q])
    assert rows[0] == pytest.approx(plain[0], abs=1e-12)
    assert np.sum(rows < 0.06 - 1e-9) == 5 and np.sum(plain < 0.06 - 1e-9) == 1    # + its 4 corners


def test_corner_distance_gradients_against_finite_differences(atlas):
    """Each corner's distance (robot pairs, where both bodies move, and pairs with the ground)
    has the gradient n^T (J_1(p1) - J_2(p2)) that central differences give, along every
    coordinate; the smallest corner distance of a pair is never below the pair's distance."""
    model = CollisionModel(atlas, world=[WorldBox.ground()], touching={"ground": ["l_foot", "r_foot"]})
    rng = np.random.default_rng(5)
    kinds, checked = set(), 0
    for _ in range(3):
        q = atlas.nominal_posture().copy()
        q[6:] += rng.normal(scale=0.15, size=atlas.nq - 6)

        def pieces(qq):
            return {(c.shape1, c.shape2): c for p in model.distances(qq, within=0.05)
                    for c in model.corner_distances(p)}

        for p in model.distances(q, within=0.05):
            found = model.corner_distances(p)
            if found:
                assert min(c.distance for c in found) >= p.distance - 1e-9
        model.distances(q, within=0.05)
        chosen = [c for c in pieces(q).values() if 0.005 < c.distance < 0.05][:6]
        grads = {(c.shape1, c.shape2): model.distance_gradient(c) for c in chosen}
        for j in range(atlas.nv):
            step = np.zeros(atlas.nv)
            step[j] = 1e-7
            plus, minus = pieces(K.integrate(atlas, q, step)), pieces(K.integrate(atlas, q, -step))
            for key, grad in grads.items():
                fd = (plus[key].distance - minus[key].distance) / 2e-7
                assert grad[j] == pytest.approx(fd, abs=1e-5), (key, j)
        checked += len(chosen)
        kinds |= {"world" if c.body2 is None else "robot" for c in chosen}
    assert checked >= 6 and kinds == {"world", "robot"}, (checked, kinds)


def test_distance_from_shapes():
    from wholebody.collision import WorldCapsule, _nearest_on_shape

    box = WorldBox("b", (0.0, 0.0, 0.0), (2.0, 2.0, 2.0))

    def from_box(point):
        return _nearest_on_shape(box.dart_shape(), box.transform(), point)

    d, surface, normal = from_box([0.0, 0.0, 1.5])
    assert d == pytest.approx(0.5) and np.allclose(surface, [0, 0, 1]) and np.allclose(normal, [0, 0, 1])
    d, surface, normal = from_box([2.0, 2.0, 0.0])
    assert d == pytest.approx(np.sqrt(2)) and np.allclose(surface, [1, 1, 0])
    d, surface, normal = from_box([0.0, 0.9, 0.2])                       # inside: the nearest face
    assert d == pytest.approx(-0.1) and np.allclose(surface, [0, 1, 0.2]) and np.allclose(normal, [0, 1, 0])
    beam = WorldCapsule("c", (0.0, 0.0, 0.0), (1.0, 0.0, 0.0), 0.1)
    d, surface, normal = _nearest_on_shape(beam.dart_shape(), beam.transform(), [0.5, 0.0, 0.5])
    assert d == pytest.approx(0.4) and np.allclose(surface, [0.5, 0, 0.1]) and np.allclose(normal, [0, 0, 1])
    d, _, normal = _nearest_on_shape(beam.dart_shape(), beam.transform(), [1.5, 0.0, 0.0])   # its cap
    assert d == pytest.approx(0.4) and np.allclose(normal, [1, 0, 0])
    # many points at once (a shape's corners): each as alone, inside the box and out
    points = np.array([[0.0, 0.0, 1.5], [2.0, 2.0, 0.0], [0.0, 0.9, 0.2], [-0.5, 0.1, -0.95]])
    for shape in (box, beam):
        many = _nearest_on_shape(shape.dart_shape(), shape.transform(), points)
        for i, point in enumerate(points):
            one = _nearest_on_shape(shape.dart_shape(), shape.transform(), point)
            assert [np.allclose(a[i], b, atol=1e-15) for a, b in zip(many, one, strict=True)] == [True] * 3


def test_bad_nearest_distances_parameters(atlas):
    model = CollisionModel(atlas)
    for bad in (0, 2.5, True):
        with pytest.raises(ConstraintError, match="slots must be an integer >= 1"):
            C.NearestDistances(model, 0.03, slots=bad)
    for bad in (0.0, -0.01, np.inf):
        with pytest.raises(ConstraintError, match="reach must be a finite distance > 0 m"):
            C.NearestDistances(model, 0.03, reach=bad)
    with pytest.raises(ConstraintError, match=r"minimum distance d_min must be .* >= 0 m"):
        C.NearestDistances(model, -0.03)
