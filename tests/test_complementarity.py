"""Unscheduled contact through complementarity (wholebody.trajopt.complementarity): the rows
and their Jacobian, the homotopy eps -> 0 on LittleDog dropped onto the ground, the plan
certificate's complementarity rows, and the bad input."""

import numpy as np
import pytest

from wholebody.scenarios import littledog_drop as drop
from wholebody.surfaces import Bar, GraspWrench, Plane
from wholebody.testing import assert_jacobian_matches_finite_differences
from wholebody.trajopt import complementarity as C
from wholebody.trajopt.transcription import ContactSchedule, Transcription, TranscriptionError
from wholebody.verify import airborne_knots, verify_trajectory


@pytest.fixture(scope="module")
def landing(littledog):
    tr, x0 = drop.build(robot=littledog)
    return tr, C.solve_homotopy(tr, x0)


def test_rows_and_jacobian_match_finite_differences(littledog):
    tr, _ = drop.build(num_knots=5, robot=littledog)
    C.complementarity_set(tr).epsilon = 0.01
    tr.nonlinear(np.zeros(tr.n), jacobian=False)
    names = set(tr.row_sets)
    assert {"complementarity: gap", "complementarity: gap x force",
            "complementarity: sliding x force"} <= names
    assert_jacobian_matches_finite_differences(tr)


def test_rows_value_the_gap_the_product_and_the_sliding(littledog):
    """The set's rows at the initial guess (forces from knot 5 on, the feet lowered over four
    steps) against the gaps, normal forces and steps computed here from the positions."""
    from wholebody import kinematics as K

    tr, x0 = drop.build(num_knots=7, robot=littledog)
    C.complementarity_set(tr).epsilon = 0.01
    rows = tr.set_handle("complementarity").rows(x0)
    q, F = tr.layout.get(x0, "q"), tr.layout.get(x0, "F").reshape(tr.N, tr.P, 3)
    expected = []
    for j, point in enumerate(tr.points):
        p = np.array([K.contact_positions(littledog, qk, [point])[0] for qk in q])
        gap = p[1:, 2] - point.radius
        lam = F[1:, j, 2]
        step = np.diff(p[1:, :2], axis=0) * F[2:, j, 2][:, None]
        expected += [gap, 0.01 - gap * lam, (0.01 - step).ravel(), (0.01 + step).ravel()]
    np.testing.assert_allclose(rows, np.concatenate(expected), atol=1e-12)
    assert rows.size == 4 * (6 + 6 + 2 * 2 * 5)      # per foot: 6 gaps, 6 products, 5 steps x 2 tangents x 2


def test_drop_landing_decides_its_contacts(littledog, landing):
    tr, homotopy = landing
    result = homotopy.result
    assert result.success and result.converged, result.message
    assert [r.notes["epsilon"] for r in homotopy] == list(C.DEFAULT_EPSILONS)
    assert [r.name for r in homotopy] == [f"eps = {e:g}" for e in C.DEFAULT_EPSILONS]
    assert all(r.result.success for r in homotopy)
    assert homotopy[-1].notes["product"] == C.contact_report(tr, result.x).largest_product
    report = C.contact_report(tr, result.x)
    assert report.largest_product <= 1e-6                     # m x m g
    assert report.largest_sliding_product <= 1e-6
    assert report.force_off_contact <= 1e-6                   # no force where the gap > 1 mm [m g]
    assert report.penetration <= 1e-6
    for foot, knots in report.contact.items():
        assert knots.size and knots[0] >= 1, foot             # knot 0 is held in the air
        assert np.array_equal(knots, np.arange(knots[0], tr.N)), foot       # it lands and stays
        assert report.force[foot][report.gap[foot] <= 1e-3].sum() > 0.1, foot
    # the landing carries the weight at the end (at rest): the normal forces sum to m g
    forces = tr.layout.get(result.x, "F").reshape(tr.N, tr.P, 3)
    assert forces[-1, :, 2].sum() == pytest.approx(1.0, abs=0.01)
    traj = tr.trajectory(result.x)
    cert = verify_trajectory(littledog, traj)
    assert cert.passed, cert.table()
    for row in ("gap x normal force", "sliding x normal force", "penetration", "force where the gap > 1 mm"):
        assert cert.value(f"unscheduled contact: {row}") <= 1e-6
    first = min(k[0] for k in report.contact.values())
    assert airborne_knots(littledog, traj)[:first].all() and not airborne_knots(littledog, traj)[first:].any()


def test_scheduling_what_the_solver_chose_lands_in_the_same_place(littledog, landing):
    """The landing rescheduled with the contact knots it found converges from the
    complementarity plan, with the feet landing within 2 cm of where that plan put them; the
    scheduled solve ends lower (0.124 against 0.140 with the default homotopy): the
    complementarity solve stops at a stationary point of a non-convex problem, not the best
    motion with its own contact pattern (docs/problems.md)."""
    from wholebody import kinematics as K
    from wholebody.trajopt import solve

    tr, homotopy = landing
    report = C.contact_report(tr, homotopy.result.x)
    scheduled, _ = drop.build(scheduled=report.contact, robot=littledog)
    result = solve(scheduled, homotopy.result.x)
    assert result.success and result.converged, result.message
    feet = [K.contact_positions(littledog, tr_.layout.get(x, "q")[-1])
            for tr_, x in ((tr, homotopy.result.x), (scheduled, result.x))]
    assert np.abs(feet[0] - feet[1]).max() < 0.02
    assert result.cost <= homotopy.result.cost


@pytest.mark.parametrize("unscheduled, message", [
    ({"front_left_foot": (None, [1, 2])}, "unscheduled contact of 'front_left_foot' has no surface"),
    ({"front_left_foot": (Bar((0, 0, 0), (1, 0, 0), 0.01, GraspWrench(1.0, 1.0, 1.0)), [1])},
     "an unscheduled contact is with a surface a point may touch and leave \\(a plane\\); "
     "'front_left_foot' was given the bar 'bar'"),
    ({"front_left_foot": (Plane(), [0, 1])}, r"scheduled in stance at knots \[0\]"),
    ({"front_left_foot": (Plane(), [])}, "must be a non-empty list of integers in 0..3"),
    ({"front_left_foot": (Plane(), [7])}, "must be a non-empty list of integers in 0..3"),
    ({"paw": (Plane(), [1])}, "unscheduled contact of 'paw', which is not in the schedule"),
])
def test_bad_unscheduled_contacts(littledog, unscheduled, message):
    feet = [p.name for p in littledog.all_contact_points()]
    stance = np.zeros((4, 4), bool)
    stance[:, 0] = True
    with pytest.raises(TranscriptionError, match=message):
        Transcription(littledog, 4, ContactSchedule(feet, stance, unscheduled=unscheduled), (0.01, 0.05),
                      (0.03, 0.15))


def test_bad_epsilon_and_homotopy(littledog):
    tr, x0 = drop.build(num_knots=4, robot=littledog)
    with pytest.raises(C.ComplementarityError,
                       match=r"eps must be a finite number >= 0 \[m x m g\], got -0.1"):
        C.Complementarity(-0.1)
    with pytest.raises(C.ComplementarityError, match="non-increasing list of eps"):
        C.solve_homotopy(tr, x0, epsilons=[1e-3, 1e-2])
    with pytest.raises(C.ComplementarityError, match="got -1e-06"):
        C.solve_homotopy(tr, x0, epsilons=[1e-3, -1e-6])
    plain, _ = drop.build(num_knots=4, scheduled={}, robot=littledog)
    with pytest.raises(C.ComplementarityError, match="has no unscheduled contacts"):
        C.complementarity_set(plain)
    with pytest.raises(TranscriptionError, match="the drop height must be > 0"):
        drop.build(height=0.0, robot=littledog)


def test_the_rows_values_come_without_their_jacobian_too():
    """IPOPT asks for the rows' values alone (``nonlinear(x, jacobian=False)``): the
    complementarity rows give the same values as with their Jacobian."""
    tr, x0 = drop.build()
    values = tr.nonlinear(x0, jacobian=False)[0]
    assert np.array_equal(values, tr.nonlinear(x0)[0])
