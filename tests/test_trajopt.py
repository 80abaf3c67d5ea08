"""Trajectory optimization (work in progress): the transcription's Jacobian against finite
differences, a small contact problem solved by SCP and checked by the verification table,
and bad input."""

import numpy as np
import pytest
import scipy.sparse as sp

from wholebody import kinematics as K
from wholebody import physical, trajopt
from wholebody.contact import ContactModelError
from wholebody.errors import DimensionError
from wholebody.testing import assert_jacobian_matches_finite_differences
from wholebody.trajopt import SolverError, costs
from wholebody.trajopt.scp import RESTARTS, solve_scp
from wholebody.trajopt.transcription import ContactSchedule, Transcription, TranscriptionError
from wholebody.verify import verify_trajectory

FEET = ["front_left_foot", "front_right_foot", "back_left_foot", "back_right_foot"]


def lift_one_foot(robot, n=6, **options):
    """LittleDog lifts its front left foot for two knots and puts it back down (``options``:
    further or other Transcription arguments)."""
    stance = np.ones((4, n), bool)
    stance[0, 2:4] = False
    options = {"Q": 1.0, "Qv": 0.1, "Q_comddot": 0.1, "Q_force": 1e-3, "clearance": 0.01} | options
    tr = Transcription(robot, n, ContactSchedule(FEET, stance), (0.02, 0.08), (0.1, 0.4), **options)
    L, home = tr.layout, robot.nominal_posture()
    x0 = np.zeros(tr.n)
    for k in range(n):
        tr.lower[L.idx["q"][k, :3]] = tr.upper[L.idx["q"][k, :3]] = 0.0   # body level
        x0[L.idx["q"][k]] = home
        x0[L.idx["r"][k]] = K.com(robot, home)
        down = np.flatnonzero(stance[:, k])
        x0[L.idx["F"][k, 3 * down + 2]] = 1.0 / down.size
    x0[L.idx["h"]] = 0.05
    return tr, x0


def test_transcription_jacobian(littledog):
    tr, _ = lift_one_foot(littledog, n=4)
    assert_jacobian_matches_finite_differences(tr)


def test_transcription_jacobian_on_atlas(atlas):
    """Nothing in the transcription is LittleDog's: Atlas with four sole points per foot
    and a grasping hand that pushes a torque (the monkey-bar contact), the left foot lifted
    at the middle knot."""
    points = [p.name for p in atlas.all_contact_points()]
    stance = np.ones((len(points), 3), bool)
    stance[:4, 1] = False                                 # the left sole's four points
    tr = Transcription(atlas, 3, ContactSchedule(points, stance), (0.02, 0.08), (0.04, 0.16), mu=0.8,
                       Q=1.0, Qv=0.1, torque_points=["r_hand_grasp"], torque_limit=20.0)
    assert tr.P == 10 and tr.layout.idx["tau"].shape == (3, 3)
    assert_jacobian_matches_finite_differences(tr, rotation_scale=0.3)


def test_contact_torques(littledog):
    """A contact that allows a torque (a grasp, as Atlas's hands will): its torque enters
    Euler's equation with the right Jacobian, is zero out of stance, stays within its limit,
    and reaches the trajectory and the verification table in N m."""
    options = {"torque_points": ["front_left_foot", "back_right_foot"], "torque_limit": 0.05}
    tr, x0 = lift_one_foot(littledog, n=4, **options)
    assert_jacobian_matches_finite_differences(tr)
    tau = tr.layout.idx["tau"]
    assert tau.shape == (4, 6)
    assert np.all(tr.upper[tau[2:4, :3]] == 0) and np.all(tr.lower[tau[2:4, :3]] == 0), "swing: no torque"
    np.testing.assert_allclose(tr.upper[tau[0]], 0.05 / tr.mg)
    result = trajopt.solve(tr, x0)
    assert result.success, (result.message, result.violation)
    traj = tr.trajectory(result.x)
    assert sorted(traj.torques) == ["back_right_foot", "front_left_foot"]
    assert 0.025 <= np.abs(traj.torques["back_right_foot"]).max() <= 0.05 + 1e-9, "used, within its limit"
    assert np.abs(traj.torques["front_left_foot"][2:4]).max() <= 1e-9      # fixed at 0 in swing
    report = verify_trajectory(littledog, traj, mu=1.0, stance=tr.stance_table())
    print(report.table())
    assert report.value("integration angular momentum (Euler)") <= 1e-6 * tr.mg   # N m s (rows over m g)
    with pytest.raises(TranscriptionError, match=r"torque point 'left_hand' is not in the contact schedule"):
        lift_one_foot(littledog, torque_points=["left_hand"])
    with pytest.raises(TranscriptionError, match="torque_limit must be a finite number >= 0"):
        lift_one_foot(littledog, torque_points=["back_right_foot"], torque_limit=-1.0)
    with pytest.raises(DimensionError, match=rf"x0 has shape \(255,\), expected \({tr.n},\)"):
        trajopt.solve(tr, x0[:255])


def test_progress_display_and_callback(littledog, capsys):
    """solve() reports every iteration to a progress callable, draws a live line on stderr
    when asked outside a notebook (none by default there), and refuses unknown settings."""
    tr, x0 = lift_one_foot(littledog, n=4)
    seen = []
    result = trajopt.solve(tr, x0, progress=seen.append)
    assert seen == result.history and len(seen) == result.iterations
    capsys.readouterr()
    quiet = trajopt.solve(tr, x0, method="ipopt")      # "auto" on a captured stderr: a start and an end line
    lines = capsys.readouterr().err.splitlines()
    assert lines[0] == f"IPOPT: starting ({tr.N} knots, {tr.n} variables)", lines
    assert lines[1].startswith(f"IPOPT: converged (feasible and optimal) after {quiet.iterations} iterations")
    assert len(lines) == 2
    shown = trajopt.solve(tr, x0, method="ipopt", progress=True)
    err = capsys.readouterr().err
    assert err.startswith("\rIPOPT: iteration 0, cost") and err.endswith("\n")
    assert f"IPOPT: converged (feasible and optimal) after {shown.iterations} iterations" in err
    silent = trajopt.solve(tr, x0, method="ipopt", progress=False)
    assert capsys.readouterr().err == "" and silent.converged
    with pytest.raises(SolverError, match="unknown progress setting 'loud'; settings: 'auto', True"):
        trajopt.solve(tr, x0, progress="loud")


def test_scp_lifts_a_foot(littledog):
    tr, x0 = lift_one_foot(littledog)
    result = solve_scp(tr, x0, max_iterations=100)
    assert result.success, (result.message, result.violation)
    assert result.max_violation <= 1e-6
    assert result.history and all("violation" in h for h in result.history)
    traj = tr.trajectory(result.x)
    report = verify_trajectory(littledog, traj, mu=1.0, stance=dict(zip(FEET, tr.stance, strict=True)))
    print(report.table())
    assert report.value("integration q (backward Euler)") <= 1e-6
    assert report.value("|com(q) - r|") <= 1e-6
    assert report.value("friction cones (mu = 1)") <= 1e-6
    assert report.value("force out of stance") <= 1e-9
    assert report.value("stance point sliding per step") <= 1e-6
    assert report.value("stance point on its surface") <= 1e-6
    lifted = K.contact_positions(littledog, traj.q[2], ["front_left"])[0]
    assert lifted[2] - 0.0103 >= 0.01 - 1e-6, "the swing foot clears the ground"


@pytest.mark.parametrize("sphere_contact", ["rolling", "held"])
def test_sphere_feet_roll_or_are_held(littledog, sphere_contact):
    """A rolling foot's sphere turns about the point where it touches: that point does not
    slide (the certificate measures it at the middle configuration of each stance interval,
    with a computation of its own), while its centre moves by the radius times the turn; a
    held foot's centre stays put. Either way the certificate's Euler and inverse-dynamics rows,
    which apply a rolling sphere's force where it touches, agree with the planner's."""
    tr, x0 = lift_one_foot(littledog, n=8, sphere_contact=sphere_contact)
    for k in range(tr.N):            # the body pitches: the stance legs turn under it
        tr.lower[tr.layout.idx["q"][k, 1]] = tr.upper[tr.layout.idx["q"][k, 1]] = 0.1 * np.sin(k)
    result = solve_scp(tr, x0)
    assert result.success, (result.message, result.violation)
    traj = tr.trajectory(result.x)
    assert traj.sphere_contact == sphere_contact
    report = verify_trajectory(littledog, traj)
    assert report.passed, report.table()
    centre = K.contact_positions(littledog, traj.q[0], ["back_left"])[0] - \
        K.contact_positions(littledog, traj.q[-1], ["back_left"])[0]
    slip = report.value("slip where a force acts")
    if sphere_contact == "rolling":
        assert slip <= 5e-3, report.table()
        assert np.linalg.norm(centre[:2]) > 1e-3     # the radius times the pitch
    else:
        assert slip > 5e-3 and np.linalg.norm(centre[:2]) <= 1e-6


def test_subproblem_built_once_resolves_with_new_values(littledog):
    """SCP's convex subproblem is compiled once: re-solved at a second linearization point
    (new Jacobian, constants, trust region, penalty) it gives what a subproblem built at that
    point gives."""
    from wholebody.trajopt.scp import SCP, trust_scale

    tr, x0 = lift_one_foot(littledog, n=4)
    x0 = np.clip(x0, tr.lower, tr.upper)
    reused = SCP(tr, x0)
    x1 = reused.project(x0 + 0.01 * np.random.default_rng(1).standard_normal(tr.n))
    radius = 0.05 * trust_scale(tr)
    nl0 = tr.nonlinear(x0)
    reused.step(x0, nl0[0], reused.jacobian(nl0), 2 * radius, 10.0)
    nl1 = tr.nonlinear(x1)
    again = reused.step(x1, nl1[0], reused.jacobian(nl1), radius, 30.0)
    fresh_scp = SCP(tr, x1)
    fresh = fresh_scp.step(x1, nl1[0], fresh_scp.jacobian(nl1), radius, 30.0)
    assert again is not None and fresh is not None
    np.testing.assert_allclose(again[1], fresh[1], rtol=1e-6)          # model merit
    np.testing.assert_allclose(again[0], fresh[0], atol=1e-5)
    np.testing.assert_allclose(reused.jacobian(nl1).toarray(),
                               sp.coo_matrix((nl1[3], (nl1[1], nl1[2])), shape=(nl1[0].size, tr.n)).toarray())


def test_both_solvers_find_the_same_optimum(littledog):
    """The small problem solved by SCP, IPOPT and SLSQP through the same solve() entry."""
    results = {}
    for method in ("scp", "ipopt", "slsqp"):
        tr, x0 = lift_one_foot(littledog, n=4)
        # SCP's default stop (merit change below 1e-4) left this problem 3 % above SLSQP's
        # optimum (measured: cost 0.11692 vs 0.11344); 1e-6 reaches it within 1e-4
        options = {"optimality": 1e-6} if method in ("scp", "ipopt") else {}
        results[method] = trajopt.solve(tr, x0, method=method, **options)
        assert results[method].success, (method, results[method].message, results[method].violation)
        assert results[method].history, method
    assert results["scp"].cost == pytest.approx(results["slsqp"].cost, rel=1e-4)
    assert results["ipopt"].cost == pytest.approx(results["slsqp"].cost, rel=1e-4)
    unknown = r"unknown solver 'snopt'; solvers: scp \(sequential convex programming.*\), ipopt \(.*slsqp"
    with pytest.raises(SolverError, match=unknown):
        trajopt.solve(tr, x0, method="snopt")


def test_friction_pyramid_warm_start_and_determinism(littledog):
    """The pyramid option turns each friction cone into linear facets that the plan meets;
    the same solve twice gives the same plan bit for bit; a warm start from a solution stops
    at once."""
    tr, x0 = lift_one_foot(littledog, n=4)
    pyr, _ = lift_one_foot(littledog, n=4, friction="pyramid", pyramid_edges=4)
    assert len(pyr.cones()[0]) == 0 and len(tr.cones()[0]) == 14
    assert pyr.linear_constraints()[0].shape[0] == tr.linear_constraints()[0].shape[0] + 4 * 14
    first = trajopt.solve(pyr, x0)
    assert first.success, (first.message, first.violation)
    forces = tr.layout.get(first.x, "F").reshape(-1, 3)
    # the 4-facet pyramid: |F_x| + ... each facet d . F_xy <= mu cos(pi/4) F_z
    assert np.all(np.abs(forces[:, :2]).max(axis=1) <= np.cos(np.pi / 4) * forces[:, 2] + 1e-7)
    second = trajopt.solve(pyr, x0)
    assert np.array_equal(first.x, second.x) and first.iterations == second.iterations
    assert sorted(first.cost_terms) == ["COM acceleration", "contact force", "posture", "velocity"]
    assert sum(first.cost_terms.values()) == pytest.approx(first.cost, rel=1e-12)
    assert all(value >= 0 for value in first.cost_terms.values())
    warm = trajopt.solve(pyr, first.x)
    assert warm.success and warm.iterations <= 3
    # SCP stops once an accepted step changes the merit by < 1e-4 of it, so a warm start may
    # still gain about that much (measured 1.0e-4: 0.113452 -> 0.113441); it must not lose.
    assert first.cost * (1 - 3e-4) <= warm.cost <= first.cost * (1 + 1e-6)
    unknown = "unknown friction model 'polygon'; models: \\['cone', 'pyramid'\\]"
    with pytest.raises(ContactModelError, match=unknown):
        lift_one_foot(littledog, n=4, friction="polygon")
    with pytest.raises(ContactModelError, match="integer number of edges >= 3, got 2"):
        lift_one_foot(littledog, n=4, friction="pyramid", pyramid_edges=2)


def test_infeasible_problem_names_the_violated_sets(littledog):
    """The COM held 0.5 m high while all four feet stand on the ground: no solver can meet
    it, and the result says which sets are left violated."""
    tr, x0 = lift_one_foot(littledog, n=4)
    tr.lower[tr.layout.idx["r"][:, 2]] = 0.5
    for method in ("ipopt", "scp"):
        result = trajopt.solve(tr, x0, method=method)
        assert not result.success and not result.converged, method
        violated = [name for name, value in result.violation.items() if value > 1e-6]
        assert violated, method
        assert "violated (tolerance 1e-06): " in result.message, result.message
        assert violated[0] in result.message, result.message


def test_transcription_bad_input(littledog):
    with pytest.raises(TranscriptionError, match="unknown sphere_contact 'slide'.*rolling.*held"):
        lift_one_foot(littledog, sphere_contact="slide")
    sched = ContactSchedule(FEET, np.ones((4, 5), bool))
    message = r"contact schedule has shape \(4, 5\), expected \(4 points, 6 knots\)"
    with pytest.raises(DimensionError, match=message):
        Transcription(littledog, 6, sched, (0.01, 0.05), (0.1, 0.2))
    with pytest.raises(TranscriptionError, match="h_min <= h_max"):
        Transcription(littledog, 5, sched, (0.05, 0.01), (0.1, 0.2))
    with pytest.raises(TranscriptionError, match=r"cannot be reached with 4 steps"):
        Transcription(littledog, 5, sched, (0.01, 0.02), (1.0, 2.0))
    with pytest.raises(ContactModelError, match="mu must be a finite number > 0"):
        Transcription(littledog, 5, sched, (0.01, 0.05), (0.1, 0.2), mu=0.0)
    with pytest.raises(TranscriptionError, match="unknown contact point 'paw'"):
        Transcription(littledog, 5, ContactSchedule(["paw"] + FEET[1:], np.ones((4, 5), bool)),
                      (0.01, 0.05), (0.1, 0.2))


def test_walking_trot_converges(littledog):
    """LittleDog's walking trot by SCP at the fact sheet's 21 knots (about 10 s): the plan
    certificate passes, the seam with its mirror image included (q, v and H continuous)."""
    from wholebody.scenarios import littledog_gaits as gaits

    gait = gaits.GAITS["walking_trot"]
    tr, x0 = gaits.build(gait, littledog)
    result = trajopt.solve(tr, x0)
    assert result.success and result.converged, (result.message, result.violation)
    traj = tr.trajectory(result.x)
    report = gaits.certificate(tr, traj, gait)
    print(f"{result.iterations} iterations, {result.time_s:.1f} s")
    print(report.table())
    assert report.passed, report.failed()
    for jump in ("q", "v", "H"):
        assert report.value(f"periodic seam: jump in {jump}") <= 1e-6
    assert 0.9 * gait.period <= traj.t[-1] <= 1.1 * gait.period
    assert traj.r[-1, 0] - traj.r[0, 0] == pytest.approx(gait.stride / 2, abs=1e-6)


def test_a_problems_trust_scale_sets_the_trust_box_of_its_blocks(littledog):
    """SCP's trust region per block is scp.TRUST_SCALE's where the problem's trust_scale does not
    say otherwise; a step stays in that box and reaches it in v; a block the problem does not
    have, or a scale that is not a number > 0, is refused by name."""
    from wholebody.scenarios import littledog_gaits as gaits
    from wholebody.trajopt import scp

    tr, x0 = gaits.build("walking_trot", littledog)
    assert tr.trust_scale == {}
    assert np.all(scp.trust_scale(tr)[tr.layout.idx["v"]] == scp.TRUST_SCALE["v"])
    tr.trust_scale = {"v": 2 * scp.TRUST_SCALE["v"]}
    scale, ix = scp.trust_scale(tr), tr.layout.idx
    assert np.all(scale[ix["v"]] == 2 * scp.TRUST_SCALE["v"])
    for name in ("q", "r", "rd", "F", "h"):
        assert np.all(scale[ix[name]] == scp.TRUST_SCALE[name])
    program = scp.SCP(tr, x0)
    x = program.project(x0)
    nl = tr.nonlinear(x)
    box = 1e-3 * scale
    x_new = program.step(x, nl[0], program.jacobian(nl), box, 10.0)[0]
    share = np.abs(x_new - x) / box
    assert share.max() <= 1 + 1e-6 and share[ix["v"]].max() > 0.99
    refused = "the trust scale of block 'v' must be a finite number > 0, got"
    for given, message in (({"w": 1.0}, r"names \['w'\], which are not its blocks; blocks: \['q', "),
                           ({"v": 0.0}, f"{refused} 0.0"), ({"v": True}, f"{refused} True")):
        tr.trust_scale = given
        with pytest.raises(SolverError, match=message):
            solve_scp(tr, x0, max_iterations=1)


def test_a_stride_ten_times_too_long_fails_early_and_names_the_sets(littledog):
    """The walking trot asked to cover ten strides in one stride's time: SCP stops once the
    violation has stopped falling over 15 accepted steps, starts again from there RESTARTS
    times, and stops after the last run stalls too (measured: 44 iterations to the first stall,
    92 in all; it ran 147 and 850 s on a loaded machine before the stall rule), not converged,
    naming the violated sets."""
    import dataclasses

    from wholebody.scenarios import littledog_gaits as gaits

    gait = gaits.GAITS["walking_trot"]
    tr, x0 = gaits.build(dataclasses.replace(gait, stride=10 * gait.stride, speed=10 * gait.speed), littledog)
    result = trajopt.solve(tr, x0)
    print(result.iterations, result.message)
    assert not result.success and not result.converged
    assert result.iterations <= 100
    assert sum(h["restarted"] for h in result.history) == RESTARTS
    assert "likely infeasible" in result.message and "violated (tolerance 1e-06): " in result.message
    violated = [name for name, value in result.violation.items() if value > 1e-6]
    assert violated and all(name in result.message for name in violated)


def test_whole_body_residual_stays_small_with_n_under_the_joint_acceleration_cost(littledog):
    """The running trot planned at 21 and at 41 knots (``refine``; IPOPT, about 25 s each)
    with the optional joint-acceleration cost: the certificate passes at both, and the length
    of the whole-body floating-base residual's force stays within the physics threshold (0.05
    m g) and does not grow when N doubles (measured 0.022 and 0.020 m g).
    Without that cost it grows (finer knots let the optimizer sharpen the landings,
    docs/scenes/littledog.md)."""
    from wholebody.scenarios import littledog_gaits as gaits

    residual = {}
    for factor in (1, 2):
        gait = gaits.refine(gaits.GAITS["running_trot"], factor)
        tr, x0 = gaits.build(gait, littledog, joint_acceleration=gaits.JOINT_ACCELERATION_WEIGHT)
        result = trajopt.solve(tr, x0, method="ipopt")
        assert result.success and result.converged, (tr.N, result.message, result.violation)
        report = gaits.certificate(tr, tr.trajectory(result.x), gait)
        assert report.passed, (tr.N, report.failed())
        row = report.row("floating-base residual force")
        assert row.passed, (tr.N, row)
        residual[tr.N] = row.value
    print(residual)
    assert residual[41] <= residual[21]


def test_joint_acceleration_cost_gradient_and_solvers(littledog):
    """The joint-acceleration term: its gradient against central differences, the terms sum
    to the cost, and SCP, IPOPT and SLSQP find the same optimum with it."""
    tr, x0 = lift_one_foot(littledog, n=4, Q_joint_acc=0.5)
    x = x0 + 0.1 * np.random.default_rng(4).standard_normal(tr.n)
    eps = 1e-6
    fd = np.array([(tr.cost(x + eps * e) - tr.cost(x - eps * e)) / (2 * eps) for e in np.eye(tr.n)])
    np.testing.assert_allclose(tr.cost_gradient(x), fd, rtol=1e-6, atol=1e-6)
    terms = tr.cost_terms(x)
    assert terms["joint acceleration"] > 0 and sum(terms.values()) == pytest.approx(tr.cost(x))
    costs = {}
    for method in ("scp", "ipopt", "slsqp"):
        tr, x0 = lift_one_foot(littledog, n=4, Q_joint_acc=1e-3)
        options = {"optimality": 1e-6} if method in ("scp", "ipopt") else {}
        result = trajopt.solve(tr, x0, method=method, progress=False, **options)
        assert result.success, (method, result.message)
        costs[method] = result.cost
    assert costs["scp"] == pytest.approx(costs["slsqp"], rel=1e-4)
    assert costs["ipopt"] == pytest.approx(costs["slsqp"], rel=1e-4)
    with pytest.raises(TranscriptionError, match="Q_joint_acc must be a finite weight >= 0"):
        lift_one_foot(littledog, Q_joint_acc=-1.0)


def test_distance_constraints_list_a_check_once(littledog):
    """A collision constraint held at the knots and between them is one certificate row: the
    rows between knots check the same pairs against the same d_min (judged there by
    violation()); a constraint of another name, or of the same name on another collision
    model, is a row of its own."""
    from wholebody.collision import CollisionModel
    from wholebody.constraints import NearestDistances

    tr, x0 = lift_one_foot(littledog, n=4)
    legs = CollisionModel(littledog, only_between=(["front_left_lower_leg"], ["back_left_lower_leg"]))
    at_knots = NearestDistances(legs, 0.01, slots=2, name="legs apart")
    tr.add_constraint(at_knots, range(tr.N))
    tr.add_interpolated_collision(NearestDistances(legs, 0.01, slots=1, name="legs apart"), per_interval=2)
    other = NearestDistances(legs, 0.02, slots=1, name="legs far apart")
    tr.add_constraint(other, range(tr.N))
    elsewhere = NearestDistances(CollisionModel(littledog, only_between=(["front_right_lower_leg"],
                                                                         ["back_right_lower_leg"])),
                                 0.01, slots=1, name="legs apart")      # same name, other pairs
    tr.add_constraint(elsewhere, range(tr.N))
    assert tr.distance_constraints() == [at_knots, other, elsewhere]
    assert {"legs apart", "legs apart (between knots)", "legs far apart"} <= set(tr.violation(x0))


def test_joint_acceleration_limits_bound_the_backward_differences(littledog):
    """add_joint_acceleration_limits: |v_{k+1,j} - v_{k,j}| <= a_j h_k for every joint and
    interval (2 rows each), the base free; a plan at the limit passes, one a hair beyond fails;
    SCP's plan keeps them; a bad limit names itself."""
    tr, x0 = lift_one_foot(littledog, n=4)
    joints = littledog.nv - littledog.base_dofs
    limits = np.linspace(50.0, 80.0, joints)
    rows = tr.add_joint_acceleration_limits(limits)
    assert rows.rows(x0).size == 2 * (tr.N - 1) * joints
    v, h = tr.layout.idx["v"], tr.layout.idx["h"][:, 0]
    x = x0.copy()
    x[h] = 0.05
    x[v[2, littledog.base_dofs:]] = limits * 0.05           # knot 2 at the limit after knot 1 (at rest)
    x[v[2, :littledog.base_dofs]] = 1e3                     # the base's own rates are not bounded
    assert rows.violation(x) <= 1e-12
    x[v[2, littledog.base_dofs + 3]] += 1e-3
    assert rows.violation(x) == pytest.approx(1e-3)
    result = trajopt.solve(tr, x0, method="scp", progress=False)
    assert result.success and rows.violation(result.x) <= 1e-6
    dv = np.diff(tr.layout.get(result.x, "v")[:, littledog.base_dofs:], axis=0)
    assert np.all(np.abs(dv) <= limits * tr.layout.get(result.x, "h") + 1e-6)
    for bad in (0.0, -1.0, np.inf, np.ones(joints + 1)):
        with pytest.raises(TranscriptionError, match=f"one value or {joints} values"):
            tr.add_joint_acceleration_limits(bad)


def test_base_acceleration_limits_bound_the_floating_bases_differences(littledog):
    """add_base_acceleration_limits: the same two rows per interval on the floating base's six
    velocities only (the joints free); a plan at the limit passes, one a hair beyond fails by
    that hair; a bad limit names itself and the count it wants."""
    tr, x0 = lift_one_foot(littledog, n=4)
    nb = littledog.base_dofs
    limits = np.array([10.0, 20.0, 30.0, 5.0, 6.0, 7.0])
    rows = tr.add_base_acceleration_limits(limits)
    assert rows.rows(x0).size == 2 * (tr.N - 1) * nb
    v, h = tr.layout.idx["v"], tr.layout.idx["h"][:, 0]
    x = x0.copy()
    x[v] = 0.0
    x[h] = 0.05
    x[v[2, :nb]] = -limits * 0.05                           # knot 2 at the limit after knot 1 (at rest)
    x[v[2, nb:]] = 1e3                                      # the joints' rates are not bounded
    assert rows.violation(x) <= 1e-12
    x[v[3, :nb]] = x[v[2, :nb]]
    x[v[3, 1]] += 20.0 * 0.05 + 1e-3                        # one hair beyond, in the next interval
    assert rows.violation(x) == pytest.approx(1e-3)
    for bad in (0.0, -1.0, np.nan, np.ones(nb - 1)):
        with pytest.raises(TranscriptionError, match=f"base acceleration limit is one value or {nb} values"):
            tr.add_base_acceleration_limits(bad)


def test_base_acceleration_cost_is_the_floating_bases_term(littledog):
    """Q_base_acc adds sum_k h0 w |(v_{k+1} - v_k) / h0|^2 over the floating base's six
    velocities only, as a term of its own beside the joints' (its gradient against central
    differences); Q_joint_acc takes one weight per joint; a bad weight names itself."""
    tr, x0 = lift_one_foot(littledog, n=4, Q_base_acc=0.3, Q_joint_acc=0.0)
    assert "base acceleration" in tr.cost_terms(x0) and "joint acceleration" not in tr.cost_terms(x0)
    v, h0 = tr.layout.idx["v"], 0.5 * (0.1 + 0.4) / 3          # h0: total time's middle / (N - 1)
    x = np.zeros(tr.n)
    x[v[1, 4]] = 1.0                          # one base rate at one knot: two differences of 1
    assert tr.cost_terms(x)["base acceleration"] == pytest.approx(2 * h0 * 0.3 / h0**2)
    x = np.zeros(tr.n)
    x[v[1, littledog.base_dofs + 2]] = 1.0    # a joint's: not in the base term
    assert tr.cost_terms(x)["base acceleration"] == 0.0
    x = x0 + 0.1 * np.random.default_rng(5).standard_normal(tr.n)
    eps = 1e-6
    fd = np.array([(tr.cost(x + eps * e) - tr.cost(x - eps * e)) / (2 * eps) for e in np.eye(tr.n)])
    np.testing.assert_allclose(tr.cost_gradient(x), fd, rtol=1e-6, atol=1e-6)
    joints = littledog.nv - littledog.base_dofs
    weights = np.zeros(joints)
    weights[2] = 0.7                          # one weight per joint: only that joint's term
    tr, _ = lift_one_foot(littledog, n=4, Q_joint_acc=weights)
    x = np.zeros(tr.n)
    x[v[1, littledog.base_dofs + 2]] = 1.0
    assert tr.cost_terms(x)["joint acceleration"] == pytest.approx(2 * h0 * 0.7 / h0**2)
    x[v[1, littledog.base_dofs + 2]], x[v[1, littledog.base_dofs + 3]] = 0.0, 1.0
    assert tr.cost_terms(x)["joint acceleration"] == 0.0
    for bad in (-1.0, np.inf, np.ones(5)):
        with pytest.raises(TranscriptionError, match=r"Q_base_acc must be a finite weight >= 0 \(one, or 6"):
            lift_one_foot(littledog, Q_base_acc=bad)
    with pytest.raises(TranscriptionError, match=rf"Q_joint_acc must be .* or {joints}: one per velocity"):
        lift_one_foot(littledog, Q_joint_acc=np.ones(joints + 1))


def test_resampled_matches_knots_and_interpolates_between(littledog):
    """initial_guess.resampled: the target's matched knots take the source's values, the knots
    between them values on the line between their neighbours, the time steps add up to the
    source's total time, in the source's proportions; bad knot lists name themselves."""
    from wholebody.trajopt.initial_guess import resampled

    source, x0 = lift_one_foot(littledog, n=6)
    x = x0 + 0.01 * np.random.default_rng(6).standard_normal(source.n)
    x[source.layout.idx["h"][:, 0]] = [0.02, 0.03, 0.04, 0.05, 0.06]
    target, _ = lift_one_foot(littledog, n=11)
    src, dst = [0, 2, 4, 5], [0, 4, 8, 10]
    y = resampled(source, x, target, src, dst)
    q_s, q_t = source.layout.get(x, "q"), target.layout.get(y, "q")
    for i, j in zip(src, dst, strict=True):
        np.testing.assert_array_equal(q_t[j], q_s[i])
    np.testing.assert_allclose(q_t[1], 0.5 * q_s[0] + 0.5 * q_s[1])      # half way to the source's knot 1
    np.testing.assert_array_equal(q_t[2], q_s[1])
    np.testing.assert_allclose(q_t[9], 0.5 * q_s[4] + 0.5 * q_s[5])
    np.testing.assert_allclose(target.layout.get(y, "F")[6], source.layout.get(x, "F")[3])
    h = target.layout.get(y, "h")[:, 0]
    np.testing.assert_allclose(h, [0.01, 0.01, 0.015, 0.015, 0.02, 0.02, 0.025, 0.025, 0.03, 0.03])
    for bad, message in (([1, 2, 4, 5], "source_knots must rise strictly from 0 to 5"),
                         ([0, 2, 2, 5], "source_knots must rise strictly from 0 to 5"),
                         ([0, 5], "pair up, got 2 and 4")):
        with pytest.raises(TranscriptionError, match=message):
            resampled(source, x, target, bad, dst)
    with pytest.raises(TranscriptionError, match="target_knots must rise strictly from 0 to 10"):
        resampled(source, x, target, src, [0, 4, 8, 9])


def test_swing_clearance_per_knot_and_its_bad_input(littledog):
    """A (points x knots) clearance array sets the swing rows knot by knot; the gaits' profile
    ramps from 0 next to a stance to the full height (the same profile in time at 2N knots)."""
    from wholebody.scenarios import littledog_gaits as gaits

    tr, x0 = lift_one_foot(littledog)
    ramp = np.zeros((4, 6))
    ramp[0, 2:4] = [0.004, 0.02]
    tr2, _ = lift_one_foot(littledog, clearance=ramp)
    c, c2 = tr.nonlinear(x0)[0], tr2.nonlinear(x0)[0]
    swing = tr.row_sets == "swing: clearance"
    np.testing.assert_allclose(c2[swing] - c[swing], [0.01 - 0.004, 0.01 - 0.02], atol=1e-15)
    with pytest.raises(DimensionError, match=r"clearance must be one height or an array of shape \(4, 6\)"):
        lift_one_foot(littledog, clearance=np.zeros((4, 5)))
    with pytest.raises(TranscriptionError, match="clearance must be finite"):
        lift_one_foot(littledog, clearance=np.nan)
    gait = gaits.GAITS["walking_trot"]
    coarse, fine = gaits.clearance_profile(gait), gaits.clearance_profile(gaits.refine(gait, 2))
    stance = gaits.schedule(gait).stance
    assert np.all(coarse[stance] == 0) and np.all(coarse[~stance] > 0)
    assert coarse.max() == gaits.CLEARANCE
    np.testing.assert_allclose(fine[:, ::2], coarse, atol=1e-12)     # the same heights at the same times


def test_knot_constraints_and_their_bad_input(littledog):
    """A wholebody.constraints constraint imposed at knots: its rows form a named set whose
    Jacobian matches finite differences; wrong knots or robots are refused."""
    from wholebody.constraints import PointInBox

    tr, _ = lift_one_foot(littledog, n=4)
    box = PointInBox(littledog, "body", [-1, -1, 0.12], [1, 1, 0.2], name="body height")
    tr.add_constraint(box, [1, 2])
    rng = np.random.default_rng(1)
    x = rng.normal(scale=0.3, size=tr.n)
    x[tr.layout.idx["h"]] = 0.03
    c, rows, cols, data, ineq = tr.nonlinear(x)
    mask = tr.row_sets == "body height"
    assert mask.sum() == 2 * 2 * 3 and ineq[mask].all()    # two bounds x two knots x three axes
    jac = sp.coo_matrix((data, (rows, cols)), shape=(c.size, tr.n)).toarray()[mask]
    eps = 1e-6
    fd = np.column_stack([(tr.nonlinear(x + eps * e)[0] - tr.nonlinear(x - eps * e)[0])[mask] / (2 * eps)
                          for e in np.eye(tr.n)])
    np.testing.assert_allclose(jac, fd, atol=1e-7)
    assert "body height" in tr.violation(x)
    with pytest.raises(TranscriptionError, match=r"knot 7 of constraint 'body height' is outside 0..3"):
        tr.add_constraint(box, [7])
    with pytest.raises(TranscriptionError, match=r"takes 1 knot\(s\), got \(0, 1\)"):
        tr.add_constraint(box, [(0, 1)])


def test_gait_tables_and_periodicity(littledog):
    """All four gaits of the fact sheet build; every gait keeps the legs apart, at the knots
    and between them (the robot's whole self-collision model: the left and right lower legs,
    as the original did on the gallop and the bound, and a side's front and back legs); the
    gallop and bound are periodic in every coordinate but the forward one."""
    from wholebody.scenarios import littledog_gaits as gaits

    assert sorted(gaits.GAITS) == ["bound", "rotary_gallop", "running_trot", "walking_trot"]
    tr, x0 = gaits.build("bound", littledog)
    assert tr.N == 41
    assert {"self-collision", "self-collision (between knots)"} <= set(tr.violation(x0))
    legs = tr.distance_constraints()[0].model
    assert legs.num_pairs == 62
    body = [legs.nodes[i].getBodyNodePtr().getName() for i in range(len(legs.nodes))]
    bodies = {frozenset((body[a], body[b])) for a, b in legs.self_pairs}
    assert frozenset(("front_left_lower_leg", "front_right_lower_leg")) in bodies
    assert frozenset(("front_left_lower_leg", "back_left_lower_leg")) in bodies
    a, lo, hi = tr.linear_constraints()
    L = tr.layout
    q0, qn = L.idx["q"][0], L.idx["q"][-1]
    periodic = [i for i in range(littledog.nq)
                if any(set(a[r].indices) == {q0[i], qn[i]} for r in range(a.shape[0]))]
    free = [littledog.dof_names[i] for i in set(range(littledog.nq)) - set(periodic)]
    assert free == ["floating_base_pos_x"]
    # a mirrored gait ties every velocity, the joints' too, to its mirror partner at the end
    tr, _ = gaits.build("walking_trot", littledog)
    a = tr.linear_constraints()[0].tocsr()
    v0, vn = tr.layout.idx["v"][0], tr.layout.idx["v"][-1]
    tied = {next(iter(set(a[r].indices) & set(v0))) for r in range(a.shape[0])
            if len(a[r].indices) == 2 and set(a[r].indices) & set(v0) and set(a[r].indices) & set(vn)}
    assert tied == set(int(i) for i in v0), "every velocity of the first knot is tied to the last"
    fine = gaits.refine(gaits.GAITS["walking_trot"], 2)
    assert fine.num_knots == 41 and fine.stance["front_left_foot"] == (1, 21)
    with pytest.raises(TranscriptionError, match="positive integer"):
        gaits.refine(fine, 0)


def test_mirror_map_and_full_strides(littledog):
    """LittleDog's mirror is an involution that swaps the legs; the mirror image of a standing
    posture stands on the mirrored footholds; two strides of a planned-looking half stride are
    four pieces joined at three seams."""
    from wholebody.scenarios import littledog_gaits as gaits
    from wholebody.trajectory import seam_jumps
    from wholebody.trajopt.gait import GaitError, Mirror

    mirror = gaits.gait_mirror(littledog)
    rng = np.random.default_rng(3)
    q = K.random_configuration(littledog, rng)
    np.testing.assert_array_equal(mirror.coordinates(mirror.coordinates(q)), q)
    home = littledog.nominal_posture()
    points = {p.name: p for p in littledog.all_contact_points()}
    feet = K.contact_positions(littledog, home, [points[f] for f in FEET])
    mirrored = K.contact_positions(littledog, mirror.coordinates(home),
                                   [points[mirror.points[f]] for f in FEET])
    np.testing.assert_allclose(mirrored * [1, -1, 1], feet, atol=5e-3)   # the model's 2.9 mm asymmetry
    with pytest.raises(GaitError, match="misses coordinates"):
        Mirror.from_pairs(3, [(0, 0, 1.0), (1, 1, 1.0)], {})
    with pytest.raises(GaitError, match="not an involution"):
        Mirror.from_pairs(2, [(0, 1, 1.0), (1, 0, -1.0)], {})
    tr, x0 = lift_one_foot(littledog, n=4)
    half = tr.trajectory(x0)
    half.t = np.linspace(0, 0.3, 4)
    gait = gaits.Gait("test", 4, 1.0, 0.6, True, {f: (1, 4) for f in FEET})
    two = gaits.stride_cycles(half, gait, 2)
    assert two.num_knots == 4 * 3 + 1 and two.t[-1] == pytest.approx(1.2)
    assert two.mu == half.mu and set(two.stance) == set(half.stance)     # the schedule comes along
    np.testing.assert_array_equal(two.stance["front_right_foot"][4:7], half.stance["front_left_foot"][1:])
    assert two.q[-1, 3] - two.q[0, 3] == pytest.approx(3 * 0.3 + half.q[-1, 3] - half.q[0, 3])   # three moves
    following = gaits.next_period(half, gait)
    assert seam_jumps(half, following)["q"] > 0, "the guess is not periodic: the seam shows it"
    with pytest.raises(GaitError, match="integer >= 1"):
        gaits.stride_cycles(half, gait, 0)


def test_trajectory_collision_sets_are_judged_in_metres(littledog):
    """A knot collision constraint whose pairs are 0.04 mm inside d_min: the hinge penalty is
    within 1e-6, yet violation() reports the shortfall in metres, and the transcription solves
    the penalty with d_min raised by its blind band."""
    from wholebody.collision import CollisionModel
    from wholebody.constraints import MinDistance

    tr, x0 = lift_one_foot(littledog, n=4)
    legs = CollisionModel(littledog, only_between=(["front_left_lower_leg"], ["back_left_lower_leg"]))
    home = littledog.nominal_posture()
    d_min = legs.min_distance(home) + 4e-5
    asked = MinDistance(legs, d_min, name="legs apart")
    assert asked.violation(asked.values([home])) <= 1e-6, "the penalty alone would pass it"
    tr.add_constraint(asked, range(tr.N))
    assert tr.distance_constraints() == [asked]
    violation = tr.violation(x0)["legs apart"]
    assert violation == pytest.approx(4e-5, rel=1e-3)
    c = tr.nonlinear(x0)[0][tr.row_sets == "legs apart"]         # rows -P(q) >= 0 of the solved penalty
    raised = asked.with_margin(asked.blind_band(1e-6))
    np.testing.assert_allclose(-c, raised.values([home])[0], rtol=1e-9)
    assert -c.min() > 10 * asked.values([home])[0]


@pytest.mark.parametrize("change,message", [
    ({"num_knots": 1}, "num_knots must be >= 3"),
    ({"num_knots": 0}, "num_knots must be >= 3"),
    ({"num_knots": 21.5}, "num_knots must be an integer"),
    ({"speed": 0.0}, "speed must be a number > 0"),
    ({"stride": float("nan")}, "stride must be a number > 0"),
    ({"stance": {"front_left_foot": (1, 11)}}, r"missing \['front_right_foot'"),
    ({"stance": {**{f: None for f in FEET}, "paw": (1, 2)}}, r"unknown \['paw'\]"),
    ({"stance": {**{f: None for f in FEET}, "front_left_foot": (11, 1)}}, "1 <= first <= last <= 21"),
    ({"stance": {**{f: None for f in FEET}, "front_left_foot": (0, 11)}}, "1-based"),
    ({"stance": {**{f: None for f in FEET}, "front_left_foot": (1, 40)}}, "last <= 21"),
])
def test_bad_gaits_are_refused_where_they_are_made(change, message):
    import dataclasses

    from wholebody.scenarios import littledog_gaits as gaits

    with pytest.raises(TranscriptionError, match=message):
        dataclasses.replace(gaits.GAITS["walking_trot"], **change)


def test_bad_start_and_friction_after_the_build(littledog):
    from wholebody.errors import NonFiniteError

    tr, x0 = lift_one_foot(littledog, n=4)
    bad = x0.copy()
    bad[tr.layout.idx["F"][1, 2]] = np.nan
    bad[tr.layout.idx["h"][0]] = np.inf
    with pytest.raises(NonFiniteError, match=r"x0 contains NaN or inf in the blocks \['F', 'h'\]"):
        trajopt.solve(tr, bad, method="ipopt")
    with pytest.raises(ContactModelError, match="mu must be a finite number > 0, got -1.0"):
        tr.mu = -1.0
    with pytest.raises(SolverError, match="max_iterations must be an integer >= 0"):
        trajopt.solve(tr, x0, max_iterations=-3)


@pytest.mark.parametrize("gait", ["lift_one_foot", "walking_trot"])
def test_clarabel_form_and_cvxpy_statement_give_the_same_step(littledog, gait):
    """The subproblem in Clarabel's standard form (the default) and as CVXPY states it: same
    minimizer, model merit and linearized violation, at two linearization points and penalty
    weights, the second one reached by updating the first solver in place."""
    from wholebody.scenarios import littledog_gaits as gaits
    from wholebody.trajopt.scp import SCP, trust_scale

    if gait == "lift_one_foot":
        tr, x0 = lift_one_foot(littledog, n=4)
    else:
        tr, x0 = gaits.build(gait, littledog)
    x0 = np.clip(x0, tr.lower, tr.upper)
    direct, stated = SCP(tr, x0, "clarabel"), SCP(tr, x0, "cvxpy")
    x1 = direct.project(x0 + 0.01 * np.random.default_rng(2).standard_normal(tr.n))
    for x, radius, mu in ((x0, 0.2, 10.0), (x1, 0.05, 30.0)):
        nl = tr.nonlinear(x)
        a = direct.step(x, nl[0], direct.jacobian(nl), radius * trust_scale(tr), mu)
        b = stated.step(x, nl[0], stated.jacobian(nl), radius * trust_scale(tr), mu)
        assert a is not None and b is not None
        np.testing.assert_allclose(a[1], b[1], rtol=1e-6)       # model merit
        np.testing.assert_allclose(a[2], b[2], rtol=1e-5, atol=1e-8)
        np.testing.assert_allclose(a[0], b[0], atol=1e-4 * max(1.0, np.abs(b[0]).max()))


def test_scp_starts_again_where_its_trust_region_collapses(littledog):
    """A trust region that collapses makes SCP start again from the same point with the
    initial radius and penalty weight, ``restarts`` times, and then stop; a radius of 1e-9
    collapses at once, so each run is one iteration. Bad counts are refused."""
    tr, x0 = lift_one_foot(littledog, n=4)
    for restarts in (0, 2):
        result = solve_scp(tr, x0, trust_radius=1e-9, restarts=restarts)
        assert result.iterations == restarts + 1 and result.message.startswith("trust region collapsed")
        assert [h["restarted"] for h in result.history] == [True] * restarts + [False]
        assert all(h["penalty"] == 10.0 for h in result.history)
    with pytest.raises(SolverError, match="restarts must be an integer >= 0, got -1"):
        solve_scp(tr, x0, restarts=-1)


def test_unknown_subproblem_statement_names_the_choices(littledog):
    from wholebody.trajopt.scp import SCP

    tr, x0 = lift_one_foot(littledog, n=4)
    with pytest.raises(SolverError, match="unknown subproblem statement 'osqp'; available: clarabel, cvxpy"):
        SCP(tr, x0, "osqp")


def test_add_bound_by_block_knot_and_name(littledog):
    tr, _ = lift_one_foot(littledog, n=4)
    idx = tr.layout.idx
    tr.add_bound("q", "all", "floating_base_pos_z", lower=0.1)
    assert np.all(tr.lower[idx["q"][:, 5]] == 0.1) and np.all(np.isinf(tr.upper[idx["q"][:, 5]]))
    tr.add_bound("r", [0, 3], [0, 1], 0.0, 0.0)
    assert np.all(tr.lower[idx["r"][[0, 3], :2]] == 0.0) and np.all(tr.upper[idx["r"][[0, 3], :2]] == 0.0)
    tr.add_bound("r", 3, 0, upper=np.inf, lower=-np.inf)           # relaxed again
    assert np.isinf(tr.lower[idx["r"][3, 0]]) and tr.lower[idx["r"][3, 1]] == 0.0


@pytest.mark.parametrize("args, kwargs, message", [
    (("w", 0), {}, r"unknown variable block 'w'; blocks: \["),
    (("q", 4), {}, r"knots \[4\] of block 'q' must be integers in 0..3"),
    (("q", -1), {}, r"knots \[-1\] of block 'q' must be integers in 0..3"),
    (("q", 1.5), {}, r"knots \[1.5\] of block 'q' must be integers"),
    (("q", "first"), {}, "knots must be knot indices or 'all'"),
    (("q", 0, "knee"), {}, r"index \['knee'\] of block 'q' must be column numbers in 0..17 or DOF names"),
    (("r", 0, 3), {}, r"index \[3\] of block 'r' must be column numbers in 0..2"),
    (("r", 0, 0), {"lower": 1.0, "upper": 0.0}, "lower > upper"),
    (("r", 0, 0), {"lower": float("nan")}, "lower bound on block 'r' is NaN"),
])
def test_bad_bounds_name_the_problem(littledog, args, kwargs, message):
    tr, _ = lift_one_foot(littledog, n=4)
    with pytest.raises(TranscriptionError, match=message):
        tr.add_bound(*args, **kwargs)


def test_cost_terms_by_name_and_their_gradients(littledog):
    """Every term is reported by name and the terms sum to the cost; a terminal posture and
    per-knot weights through QuadraticCost.tracking; each gradient against central finite
    differences."""
    from wholebody.trajopt.costs import FactorCost, FunctionCost, QuadraticCost

    tr, x0 = lift_one_foot(littledog, n=4)
    rng = np.random.default_rng(5)
    x = x0 + 0.01 * rng.standard_normal(tr.n)
    target = littledog.nominal_posture() + 0.05
    tr.add_cost(QuadraticCost.tracking("terminal posture", tr.layout, "q", [tr.N - 1], 3.0, target))
    weights = np.linspace(1.0, 2.0, tr.N)[:, None] * np.ones(3)
    tr.add_cost(QuadraticCost.tracking("COM height", tr.layout, "r", range(tr.N), weights, scale=0.5))
    tr.add_cost(FactorCost("joint speed", sp.csr_matrix(np.eye(tr.n)[tr.layout.idx["v"][1]])))
    scale = np.linspace(0.5, 2.0, tr.n)
    tr.add_cost(QuadraticCost.distance("distance from x0", x0, scale, 0.7))
    z = tr.layout.idx["r"][:, 2]
    tr.add_cost(FunctionCost("soft height", lambda y: float(np.sum(np.cosh(y[z]))),
                             lambda y: np.bincount(z, np.sinh(y[z]), tr.n)))
    terms = tr.cost_terms(x)
    assert list(terms)[:4] == ["posture", "velocity", "COM acceleration", "contact force"]
    assert sum(terms.values()) == pytest.approx(tr.cost(x), rel=1e-12)
    q_last = x[tr.layout.idx["q"][-1]]
    assert terms["terminal posture"] == pytest.approx(3.0 * np.sum((q_last - target) ** 2), rel=1e-12)
    r = x[tr.layout.idx["r"]]
    assert terms["COM height"] == pytest.approx(0.5 * np.sum(weights * r**2), rel=1e-12)
    assert terms["distance from x0"] == pytest.approx(0.7 * np.sum(((x - x0) / scale) ** 2), rel=1e-9)
    assert tr.costs.terms["distance from x0"].value(x0) == pytest.approx(0.0, abs=1e-9)
    for name, term in tr.costs.terms.items():
        e = np.zeros(tr.n)
        fd = np.empty(tr.n)
        for i in range(tr.n):
            e[i] = 1e-6
            fd[i] = (term.value(x + e) - term.value(x - e)) / 2e-6
            e[i] = 0.0
        np.testing.assert_allclose(term.gradient(x), fd, atol=1e-4, err_msg=name)
    tr.remove_cost("soft height")
    assert "soft height" not in tr.cost_terms(x)


def test_a_function_cost_solves_like_its_quadratic_form(littledog):
    """The same cost on the last COM height, once as a QuadraticCost and once as a
    FunctionCost (value and gradient): SCP (which linearizes function terms) and IPOPT reach
    the same plan either way."""
    from wholebody.trajopt.costs import FunctionCost, QuadraticCost

    plans = {}
    for kind in ("quadratic", "function"):
        tr, x0 = lift_one_foot(littledog, n=4)
        i = tr.layout.idx["r"][-1, 2]
        if kind == "quadratic":
            tr.add_cost(QuadraticCost.tracking("last height", tr.layout, "r", [tr.N - 1], [0, 0, 50.0],
                                               [0, 0, 0.2]))
        else:
            grad = np.zeros(tr.n)

            def gradient(y):
                out = grad.copy()
                out[i] = 100.0 * (y[i] - 0.2)
                return out

            tr.add_cost(FunctionCost("last height", lambda y: 50.0 * (y[i] - 0.2) ** 2, gradient))
        for method in ("scp", "ipopt"):
            # SCP stops by default where a step changes its merit by less than 1e-4 of it, and
            # the two forms then stopped 2.9e-4 apart in cost: here it solves to 1e-6
            options = {"optimality": 1e-6} if method == "scp" else {}
            result = trajopt.solve(tr, x0, method=method, progress=False, **options)
            assert result.success, (kind, method, result.message)
            plans[kind, method] = (result.x[i], result.cost)
    for method in ("scp", "ipopt"):
        assert plans["function", method][0] == pytest.approx(plans["quadratic", method][0], abs=1e-4)
        assert plans["function", method][1] == pytest.approx(plans["quadratic", method][1], rel=1e-4)


@pytest.mark.parametrize("make, message", [
    (lambda tr: costs.FunctionCost("bad gradient", lambda y: 0.0, lambda y: np.zeros(3)),
     r"cost term 'bad gradient': its gradient has shape \(3,\), expected \("),
    (lambda tr: costs.QuadraticCost("short", np.zeros(2), np.zeros(2)),
     r"cost term 'short': diag has shape \(2,\)"),
    (lambda tr: costs.QuadraticCost("concave", -np.ones(tr.n), np.zeros(tr.n)), "negative entries"),
    (lambda tr: costs.QuadraticCost("posture", np.zeros(tr.n), np.zeros(tr.n)),
     "a cost term named 'posture' exists already"),
    (lambda tr: costs.QuadraticCost.tracking("far", tr.layout, "q", [9], 1.0),
     r"knots \[9\] must be integers"),
    (lambda tr: "not a term", "a cost term is one of"),
    (lambda tr: costs.QuadraticCost.distance("near", np.zeros(tr.n), np.ones(tr.n), 0.0),
     "cost term 'near': the weight and every scale must be finite and > 0"),
    (lambda tr: costs.QuadraticCost.distance("near", np.zeros(tr.n), np.r_[0.0, np.ones(tr.n - 1)]),
     "cost term 'near': the weight and every scale must be finite and > 0"),
])
def test_bad_cost_terms_name_the_problem(littledog, make, message):
    tr, x0 = lift_one_foot(littledog, n=4)
    with pytest.raises(costs.CostError, match=message):
        tr.add_cost(make(tr))
        tr.cost_gradient(x0)          # a function term's gradient is checked when it is evaluated


def test_contact_between_knots_rows(littledog):
    """The rows that keep a held point on its surface between the knots: their Jacobian
    against finite differences, and a plan with them has every loaded foot on the ground at
    the certificate's configurations between knots, within the rows' band."""
    tr, x0 = lift_one_foot(littledog, n=4)
    tr.add_contact_between_knots(3)
    assert_jacobian_matches_finite_differences(tr)
    for between in (False, True):
        tr, x0 = lift_one_foot(littledog, n=8)
        for k in range(tr.N):            # the body pitches: the stance legs turn under it
            tr.lower[tr.layout.idx["q"][k, 1]] = tr.upper[tr.layout.idx["q"][k, 1]] = 0.1 * np.sin(k)
        if between:
            tr.add_contact_between_knots(3, within=5e-5)
        result = solve_scp(tr, x0)
        assert result.success, (result.message, result.violation)
        row = verify_trajectory(littledog, tr.trajectory(result.x)).row(
            "force over an interval with its point off its surface")
        assert (row.value <= 5e-5 + 1e-7) if between else (row.value > 1.5e-4), row     # 0.17 mm without
        # the certificate says which rows held it there
        bounded = ("bounded in the solve: within 0.05 mm at 3 configurations between knots "
                   "(contact between knots)")
        assert (bounded in row.note) == between, row.note
    with pytest.raises(TranscriptionError, match="between must be an integer >= 1"):
        tr.add_contact_between_knots(0)


def test_slip_between_knots_rows(littledog):
    """The rows that keep the point where a held force acts (a rolling sphere's lowest point)
    from sliding in the middle of its interval: their Jacobian against finite differences, their
    values the velocity of that point by the certificate's computation (DART's Jacobian at the
    middle configuration, none of the rows' code), and the certificate naming them."""
    tr, x0 = lift_one_foot(littledog, n=4)
    tr.add_contact_between_knots(3, slip=2e-3)
    assert_jacobian_matches_finite_differences(tr)
    rng = np.random.default_rng(1)
    x = x0 + 0.05 * rng.normal(size=tr.n)
    c = tr.nonlinear(x, jacobian=False)[0][tr.row_sets == "slip between knots"].reshape(-1, 4)
    q, v = tr.layout.get(x, "q"), tr.layout.get(x, "v")
    (surface, ks, js), = tr.stance_groups(held=True)
    for (k, j), row in zip(zip(ks, js, strict=True), c, strict=True):
        along = physical.sliding_velocity(littledog, 0.5 * (q[k] + q[k + 1]), v[k + 1], tr.points[j].name,
                                          surface, tr.radius[j])
        np.testing.assert_allclose(0.5 * (row[2:] - row[:2]), along, atol=1e-9)
        np.testing.assert_allclose(0.5 * (row[2:] + row[:2]), 2e-3)
    note = verify_trajectory(littledog, tr.trajectory(x)).row("slip where a force acts").note
    assert ("bounded in the solve: along each sliding direction within 2 mm/s in the middle of each "
            "interval (contact between knots)") in note
    with pytest.raises(TranscriptionError, match="slip must be a speed > 0 m/s or None"):
        tr.add_contact_between_knots(3, slip=0.0)
