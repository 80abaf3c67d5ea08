"""Trajectory optimization (work in progress): the transcription's Jacobian against finite
differences, a small contact problem solved by SCP and checked by the verification table,
and bad input."""

import numpy as np
import pytest
import scipy.sparse as sp

from wholebody import kinematics as K
from wholebody import trajopt
from wholebody.contact import ContactModelError
from wholebody.errors import DimensionError
from wholebody.trajopt.scp import solve_scp
from wholebody.trajopt.transcription import ContactSchedule, Transcription, TranscriptionError
from wholebody.verify import verify_trajectory

FEET = ["front_left_foot", "front_right_foot", "back_left_foot", "back_right_foot"]


def lift_one_foot(robot, n=6):
    """LittleDog lifts its front left foot for two knots and puts it back down."""
    stance = np.ones((4, n), bool)
    stance[0, 2:4] = False
    tr = Transcription(robot, n, ContactSchedule(FEET, stance), (0.02, 0.08), (0.1, 0.4), Q=1.0, Qv=0.1,
                       Q_comddot=0.1, Q_force=1e-3, clearance=0.01)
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
    rng = np.random.default_rng(0)
    x = rng.normal(scale=0.3, size=tr.n)
    x[tr.layout.idx["q"][:, :3]] = rng.normal(scale=0.5, size=(4, 3))   # the base rotation too
    x[tr.layout.idx["h"]] = 0.03
    c, rows, cols, data, _ = tr.nonlinear(x)
    jac = sp.coo_matrix((data, (rows, cols)), shape=(c.size, tr.n)).toarray()
    eps = 1e-6
    fd = np.column_stack([(tr.nonlinear(x + eps * e)[0] - tr.nonlinear(x - eps * e)[0]) / (2 * eps)
                          for e in np.eye(tr.n)])
    np.testing.assert_allclose(jac, fd, atol=1e-7 * max(1, np.abs(fd).max()))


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
    assert report.value("friction cones (mu = 1.0)") <= 1e-6
    assert report.value("force out of stance") <= 1e-9
    assert report.value("stance point motion") <= 1e-6
    lifted = K.contact_positions(littledog, traj.q[2], ["front_left"])[0]
    assert lifted[2] - 0.0103 >= 0.01 - 1e-6, "the swing foot clears the ground"


def test_both_solvers_find_the_same_optimum(littledog):
    """The small problem solved by SCP and by SLSQP through the same solve() entry."""
    results = {}
    for method in ("scp", "slsqp"):
        tr, x0 = lift_one_foot(littledog, n=4)
        # SCP's default stop (merit change below 1e-4) left this problem 3 % above SLSQP's
        # optimum (measured: cost 0.11692 vs 0.11344); 1e-6 reaches it within 1e-4
        options = {"optimality": 1e-6} if method == "scp" else {}
        results[method] = trajopt.solve(tr, x0, method=method, **options)
        assert results[method].success, (method, results[method].message, results[method].violation)
    assert results["scp"].cost == pytest.approx(results["slsqp"].cost, rel=1e-4)
    with pytest.raises(TranscriptionError, match="unknown solver 'ipopt'"):
        trajopt.solve(tr, x0, method="ipopt")


def test_transcription_bad_input(littledog):
    sched = ContactSchedule(FEET, np.ones((4, 5), bool))
    message = r"contact schedule has shape \(4, 5\), expected \(4 points, 6 knots\)"
    with pytest.raises(DimensionError, match=message):
        Transcription(littledog, 6, sched, (0.01, 0.05), (0.1, 0.2))
    with pytest.raises(TranscriptionError, match="h_min <= h_max"):
        Transcription(littledog, 5, sched, (0.05, 0.01), (0.1, 0.2))
    with pytest.raises(TranscriptionError, match=r"cannot be reached with 4 steps"):
        Transcription(littledog, 5, sched, (0.01, 0.02), (1.0, 2.0))
    with pytest.raises(ContactModelError, match="mu must be > 0"):
        Transcription(littledog, 5, sched, (0.01, 0.05), (0.1, 0.2), mu=0.0)
    with pytest.raises(TranscriptionError, match="unknown contact point 'paw'"):
        Transcription(littledog, 5, ContactSchedule(["paw"] + FEET[1:], np.ones((4, 5), bool)),
                      (0.01, 0.05), (0.1, 0.2))


def test_walking_trot_converges(littledog):
    """LittleDog's walking trot by SCP at the fact sheet's 21 knots (about 20 s): every check
    of the verification table within tolerance. (At 41 knots it converges too, 294 iterations,
    140 s, but the DART floating-base residual does not shrink: 0.132 m g at 21 knots, 0.171 at
    41, so there is no N-versus-2N test on a planned gait yet.)"""
    from wholebody.scenarios import littledog_gaits as gaits

    gait = gaits.GAITS["walking_trot"]
    tr, x0 = gaits.build(gait, littledog)
    result = trajopt.solve(tr, x0)
    assert result.success, (result.message, result.violation)
    traj = tr.trajectory(result.x)
    report = verify_trajectory(littledog, traj, mu=tr.mu, stance=tr.stance_table())
    print(f"{result.iterations} iterations, {result.time_s:.1f} s")
    print(report.table())
    for row in ("integration q (backward Euler)", "integration COM velocity (Newton)",
                "integration angular momentum (Euler)", "|com(q) - r|", "|A(q) v - H|", "|m rdot - l|",
                "friction cones (mu = 1.0)", "force out of stance", "stance point motion"):
        assert report.value(row) <= 1e-6, (row, report.value(row))
    assert 0.9 * gait.period <= traj.t[-1] <= 1.1 * gait.period
    assert traj.r[-1, 0] - traj.r[0, 0] == pytest.approx(gait.stride / 2, abs=1e-6)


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
    """All four gaits of the fact sheet build; the gallop and bound carry the lower-leg
    self-collision set and full periodicity (every coordinate but the forward one)."""
    from wholebody.scenarios import littledog_gaits as gaits

    assert sorted(gaits.GAITS) == ["bound", "rotary_gallop", "running_trot", "walking_trot"]
    tr, x0 = gaits.build("bound", littledog)
    assert tr.N == 41
    assert "self-collision (lower legs)" in tr.violation(x0)
    legs = tr._knot_constraints[0][0].model
    assert legs.num_pairs == 4 * 4       # 2 x 2 lower legs, a capsule and a foot sphere each
    a, lo, hi = tr.linear_constraints()
    L = tr.layout
    q0, qn = L.idx["q"][0], L.idx["q"][-1]
    periodic = [i for i in range(littledog.nq)
                if any(set(a[r].indices) == {q0[i], qn[i]} for r in range(a.shape[0]))]
    free = [littledog.dof_names[i] for i in set(range(littledog.nq)) - set(periodic)]
    assert free == ["floating_base_pos_x"]
    fine = gaits.refine(gaits.GAITS["walking_trot"], 2)
    assert fine.num_knots == 41 and fine.stance["front_left_foot"] == (1, 21)
    with pytest.raises(TranscriptionError, match="positive integer"):
        gaits.refine(fine, 0)
