"""Static equilibrium (wholebody.statics) and Atlas's hanging fixed point on the monkey bars:
the statics rows and the torque cost against finite differences, the torques against DART's
gravity terms, and the fixed point's physics checked by DART's inverse dynamics."""

import numpy as np
import pytest

from wholebody import kinematics as K
from wholebody import statics
from wholebody.collision import CollisionModel
from wholebody.constraints import LinearPosture
from wholebody.errors import UnknownNameError
from wholebody.scenarios import atlas_monkey_bars as MB
from wholebody.surfaces import Plane
from wholebody.testing import reference_inverse_dynamics
from wholebody.trajopt.gait import Mirror


@pytest.fixture(scope="module")
def hanging():
    return MB.hanging(0)


def _fd(fun, x, eps=1e-6):
    return np.column_stack([(fun(x + eps * e) - fun(x - eps * e)) / (2 * eps) for e in np.eye(x.size)])


def test_statics_rows_and_torque_cost_match_finite_differences(atlas):
    equilibrium = statics.StaticEquilibrium(atlas, {h: MB.bar(0, atlas) for h in MB.HANDS})
    rng = np.random.default_rng(3)
    q = MB.hanging_seed(atlas) + rng.normal(scale=0.05, size=atlas.nq)
    f = equilibrium.aux_initial() + rng.normal(scale=0.1, size=equilibrium.num_aux)
    _, (jq,), jf = equilibrium.evaluate([q], f)
    np.testing.assert_allclose(jq, _fd(lambda x: equilibrium.evaluate([x], f)[0], q), atol=1e-7)
    np.testing.assert_allclose(jf, _fd(lambda x: equilibrium.evaluate([q], x)[0], f), atol=1e-7)
    cost = statics.TorqueCost(equilibrium, MB.torque_weights(atlas))
    _, grad_q, grad_f = cost.gradient(q, f)
    np.testing.assert_allclose(grad_q, _fd(lambda x: np.atleast_1d(cost.value(x, f)), q).ravel(), atol=1e-6)
    np.testing.assert_allclose(grad_f, _fd(lambda x: np.atleast_1d(cost.value(q, x)), f).ravel(), atol=1e-6)


def test_joint_torques_are_the_gravity_terms_minus_the_hand_forces(atlas):
    """At rest tau = g(q) - sum J^T f: against DART's gravity vector and world Jacobians
    (testing.reference_inverse_dynamics, none of inverse_dynamics' code)."""
    equilibrium = statics.StaticEquilibrium(atlas, {h: MB.bar(0, atlas) for h in MB.HANDS})
    q = K.random_configuration(atlas, np.random.default_rng(5))
    f = np.random.default_rng(6).normal(size=equilibrium.num_aux)
    reference = reference_inverse_dynamics(atlas, q, np.zeros(atlas.nv), np.zeros(atlas.nv),
                                           equilibrium.wrenches(f))
    np.testing.assert_allclose(equilibrium.joint_torques(q, f), reference[6:], atol=1e-8)


def test_hanging_fixed_point(atlas, hanging):
    """Both hands on bar 1, at rest: DART's floating-base residual at rounding level, the
    torques within the effort limits, every constraint in its own units."""
    fp = hanging
    assert fp.success, fp.table()
    mg = atlas.mass * 9.81
    assert fp.base_residual_mg <= statics.RESIDUAL_TOLERANCE
    assert fp.torque_ratio < 1.0
    np.testing.assert_allclose(sum(fp.forces.values()), [0.0, 0.0, mg], atol=1e-9 * mg)
    closest = min(CollisionModel(atlas).distances(fp.q), key=lambda p: p.distance)   # DART's, not a penalty
    assert closest.distance >= MB.HANGING_APART - 1e-6, closest
    bar = MB.bar(0, atlas)
    for hand in MB.HANDS:
        p = K.point_position(atlas, fp.q, hand)
        assert abs(p[0] - bar.start[0]) < 1e-6 and abs(p[2] - bar.start[2]) < 1e-6      # on the axis [m]
        assert abs(p[1]) <= MB.GRASP_HALF_SPAN
        axis = K.frame_pose(atlas, fp.q, hand)[:3, :3] @ MB.GRASP_AXES[hand]
        assert np.degrees(np.arccos(axis @ MB.BAR_AXIS)) <= 15.0 + 1e-4
        assert np.linalg.norm(fp.forces[hand]) <= MB.FORCE_MAX * mg
    assert K.com(atlas, fp.q)[2] <= bar.start[2] - MB.COM_BELOW_BAR + 1e-6
    left, right = (K.point_position(atlas, fp.q, h) for h in MB.HANDS)
    gap = np.linalg.norm(left - right)
    assert MB.HAND_DISTANCE_SQUARED[0] - 1e-6 <= gap ** 2 <= MB.HAND_DISTANCE_SQUARED[1] + 1e-6
    mirror = Mirror.from_robot(atlas)
    assert np.abs(fp.q - mirror.coordinates(fp.q)).max() <= 2 * (MB.SYMMETRY_TOLERANCE + 1e-6)
    assert fp.q[atlas.dof_index("l_arm_elx")] >= MB.ELBOW_MARGIN - 1e-6
    # a second bar: the same posture, moved with the bar
    fp2 = MB.hanging(3, atlas)
    assert fp2.success and fp2.base_residual_mg <= statics.RESIDUAL_TOLERANCE
    np.testing.assert_allclose(fp2.q[6:], fp.q[6:], atol=1e-4)
    np.testing.assert_allclose(fp2.q[3:6] - fp.q[3:6], MB.BAR_CENTERS[3] - MB.BAR_CENTERS[0], atol=1e-4)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_hanging_fixed_point_from_perturbed_seeds(atlas, seed):
    """The fixed point does not hang on its seed: with every joint of the seed moved by up to
    1e-3 rad, it is found again (before the variables were boxed and the cost scaled, SLSQP
    diverged from four perturbed seeds in four, see statics.BASE_REACH)."""
    q0 = MB.hanging_seed(atlas, 0)
    q0[6:] += np.random.default_rng(seed).uniform(-1e-3, 1e-3, q0.size - 6)
    mg = atlas.mass * 9.81
    fp = statics.solve(atlas, {h: MB.bar(0, atlas) for h in MB.HANDS}, MB.hanging_constraints(atlas, 0),
                       MB.torque_weights(atlas), q_seed=q0,
                       forces_seed={h: (0.0, 0.0, mg / 2) for h in MB.HANDS})
    assert fp.success, fp.table()
    assert fp.base_residual_mg <= statics.RESIDUAL_TOLERANCE
    assert fp.torque_ratio < 1.0


def test_a_fixed_point_beyond_the_solvers_box_is_an_error(littledog):
    """A seed 3 m above the ground cannot reach it within the base's box: the error says so
    instead of returning a fixed point held up by the box."""
    ground = Plane.ground(0.0, mu=0.5)
    feet = {p.name: ground for p in littledog.all_contact_points()}
    q0 = littledog.nominal_posture()
    q0[5] += 3.0
    with pytest.raises(statics.StaticsError, match=r"ended on the solver's box .* give a seed nearer"):
        statics.solve(littledog, feet, q_seed=q0, posture_weight=1.0)


def test_littledog_stands_still_on_four_feet(littledog):
    """A second robot on planes with friction cones: its fixed point at the nominal height."""
    ground = Plane.ground(0.0, mu=0.5)
    feet = {p.name: ground for p in littledog.all_contact_points()}
    fp = statics.solve(littledog, feet, q_seed=littledog.nominal_posture(), posture_weight=1.0)
    assert fp.success, fp.table()
    assert fp.base_residual_mg <= statics.RESIDUAL_TOLERANCE
    mg = littledog.mass * 9.81
    for name, f in fp.forces.items():
        assert f[2] >= -1e-9 and np.hypot(f[0], f[1]) <= 0.5 * f[2] + 1e-6 * mg, name
    np.testing.assert_allclose(K.contact_positions(littledog, fp.q)[:, 2] - [p.radius for p in
                               littledog.all_contact_points()], 0.0, atol=1e-6)


def test_symmetry_rows_of_a_mirror(atlas):
    mirror = Mirror.from_robot(atlas)
    sym = LinearPosture.symmetric(atlas, mirror)
    q = K.random_configuration(atlas, np.random.default_rng(2))
    symmetric = 0.5 * (q + mirror.coordinates(q))
    assert np.abs(sym.values([symmetric])).max() < 1e-12
    assert np.abs(sym.values([q])).max() > 0.1
    _, (jac,), _ = sym.evaluate([q])
    np.testing.assert_allclose(jac, sym.matrix, atol=1e-12)     # the raw coordinates


@pytest.mark.parametrize("call, error, message", [
    (lambda a: MB.bar(5, a), MB.MonkeyBarsError,
     r"bar index must be an integer in 0..4 \(five bars\), got 5"),
    (lambda a: MB.bar(-1, a), MB.MonkeyBarsError, "got -1"),
    (lambda a: MB.hanging(0, a, hands=("l_hand_grasp", "l_foot_sole")), MB.MonkeyBarsError,
     r"a grasp is made by a hand frame, got \['l_foot_sole'\]; "
     r"hand frames: \['l_hand_grasp', 'r_hand_grasp'\]"),
    (lambda a: statics.StaticEquilibrium(a, {}), statics.StaticsError,
     "a static equilibrium needs at least one support"),
    (lambda a: statics.StaticEquilibrium(a, {"l_toe_nail": Plane()}), UnknownNameError,
     "unknown contact point or frame 'l_toe_nail'"),
    (lambda a: statics.TorqueCost(statics.StaticEquilibrium(a, {"l_hand_grasp": MB.bar(0, a)}),
                                  {"l_knee": 1.0}),
     statics.StaticsError, r"torque weights for unknown joints \['l_knee'\]"),
    (lambda a: LinearPosture.symmetric(a, Mirror.from_robot(a), tolerance=-1.0), Exception,
     "symmetry tolerance must be a finite number >= 0, got -1.0"),
])
def test_bad_input(atlas, call, error, message):
    with pytest.raises(error, match=message):
        call(atlas)


def _planned(name, fixed_point, robot, limits=True, success=True, shift=0.0, scheduled=False):
    """A StageLog of stage ``name`` whose solves (stand-ins, no solver run) ended at its initial
    guess, which starts at the fixed point (``shift`` moves every q)."""
    from types import SimpleNamespace

    from wholebody.trajopt.stages import StageLog, StageRecord
    from wholebody.trajopt.torques import WITHIN_LIMITS

    tr, x0 = MB.stage(name, fixed_point, robot, scheduled=scheduled)
    x = np.array(x0, float)
    x[tr.layout.idx["q"].ravel()] += shift
    result = SimpleNamespace(x=x, success=success, converged=success, interrupted=False, iterations=1,
                             time_s=0.0, max_violation=0.0, status=lambda: "stand-in")
    names = ["the paper's problem"] + [WITHIN_LIMITS] * limits
    return StageLog([StageRecord(n, tr, result) for n in names], name=name)


def test_a_sequence_uses_the_stages_planned_before(atlas, hanging, monkeypatch):
    swing = _planned("swing 2", hanging, atlas)
    monkeypatch.setattr(MB, "plan_stage", lambda *a, **k: pytest.fail("a planned stage was planned again"))
    lines = []
    plans, motion, jumps = MB.plan_sequence(("swing 2",), atlas, report=lines.append, planned=[swing])
    assert plans == [swing] and plans[0] is swing and jumps == []
    np.testing.assert_array_equal(motion.q, swing.trajectory().q)
    assert lines == ["  swing 2: stand-in, 2 iterations, 0 s (planned before), largest violation 0.0e+00"]


@pytest.mark.parametrize("change, message", [
    ({"name": "swing 3"}, r"a planned stage is a StageLog of plan_stage called by a stage of the sequence "
                          r"\['swing 2'\], got 'swing 3'"),
    ({"success": False},
     "planned stage 'swing 2' cannot stand in the sequence: its last solve ended stand-in"),
    ({"limits": False}, r"the torque rounds missing \(torque_limits=True\)"),
    ({"shift": 2e-6}, r"planned from another fixed point"),
    ({"twice": True}, "given twice"),
])
def test_a_planned_stage_that_is_not_the_sequences_is_an_error(atlas, hanging, change, message):
    change = dict(change)
    name, twice = change.pop("name", "swing 2"), change.pop("twice", False)
    log = _planned(name, hanging, atlas, **change)
    with pytest.raises(MB.MonkeyBarsError, match=message):
        MB.plan_sequence(("swing 2",), atlas, planned=[log, log] if twice else [log])


def test_the_scheduled_landing_cannot_stand_in_the_sequence(atlas, hanging):
    log = _planned("landing", hanging, atlas, scheduled=True)
    with pytest.raises(MB.MonkeyBarsError, match="it is the scheduled landing"):
        MB.plan_sequence(("landing",), atlas, planned=[log])
