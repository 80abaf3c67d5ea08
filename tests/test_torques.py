"""Joint torques within the effort limits as a constraint set (wholebody.trajopt.torques):
its values against the certificate's inverse dynamics, its Jacobian against finite
differences, the row selection, a rigid loop's internal wrench, and the bad input."""

import numpy as np
import pytest
import scipy.sparse as sp

from wholebody import loops
from wholebody.robot import load_robot
from wholebody.scenarios import atlas_monkey_bars as MB
from wholebody.scenarios import atlas_salmon_ladder as SL
from wholebody.trajopt.torques import FloatingBaseResidual, JointTorqueLimits
from wholebody.trajopt.transcription import TranscriptionError
from wholebody.verify import knot_inverse_dynamics


@pytest.fixture(scope="module")
def swing(atlas):
    """A swing's transcription at a moving point: its initial guess with a random velocity
    and random grasp forces and torques (so every block of the Jacobian matters)."""
    tr, x = MB.swing(1, robot=atlas)
    rng = np.random.default_rng(4)
    L = tr.layout
    x = x.copy()
    x[L.idx["v"]] += rng.normal(scale=0.3, size=L.idx["v"].shape)
    for block in ("F", "tau"):
        free = tr.upper[L.idx[block]] > tr.lower[L.idx[block]]
        x[L.idx[block][free]] = rng.normal(scale=0.2, size=free.sum())
    return tr, x


def test_values_are_the_certificates_torques(swing):
    tr, x = swing
    cset = JointTorqueLimits(tr.robot, fraction=0.5)
    handle = tr.add_set(cset)
    try:
        rows = handle.rows(x).reshape(tr.N - 1, 2, -1)
        knots = knot_inverse_dynamics(tr.robot, tr.trajectory(x))
        reference = np.array([res.joint_torques for _, res in knots])
        ratio = reference[:, cset.joints - 6] / (0.5 * tr.robot.effort_limits[cset.joints])
        np.testing.assert_allclose(rows[:, 0], 1 - ratio, atol=1e-9)
        np.testing.assert_allclose(rows[:, 1], 1 + ratio, atol=1e-9)
        np.testing.assert_allclose(cset.ratios(tr, x), ratio, atol=1e-9)
        assert np.abs(ratio).max() > 1.0          # the guess is far over the limits: the rows bite
    finally:
        handle.remove()


def test_residual_rows_are_the_certificates_floating_base_residual(swing):
    tr, x = swing
    cset = FloatingBaseResidual(tr.robot, bound=0.2)
    handle = tr.add_set(cset)
    try:
        rows = handle.rows(x).reshape(tr.N - 1, 2, 6)
        knots = knot_inverse_dynamics(tr.robot, tr.trajectory(x))
        residual = np.array([res.base_residual for _, res in knots]) / (0.2 * tr.robot.mass * 9.81)
        np.testing.assert_allclose(rows[:, 0], 1 - residual, atol=1e-9)
        np.testing.assert_allclose(rows[:, 1], 1 + residual, atol=1e-9)
        assert np.abs(residual).max() > 1.0
    finally:
        handle.remove()


def assert_columns_match_finite_differences(tr, handle, x, columns, rtol=1e-6):
    """The Jacobian columns ``columns`` of the set of ``handle`` at x against central finite
    differences of its rows, within ``rtol`` of the largest difference (at least 1)."""
    c, r, cols, data, _ = tr.nonlinear(x)
    mask = tr.row_owner == tr.sets.index(handle.set)
    jac = sp.coo_matrix((data, (r, cols)), shape=(c.size, tr.n)).tocsr()[mask]
    for col in columns:
        e = np.zeros(tr.n)
        e[col] = 1e-6
        fd = (handle.rows(x + e) - handle.rows(x - e)) / 2e-6
        np.testing.assert_allclose(jac[:, col].toarray().ravel(), fd, atol=rtol * max(1.0, np.abs(fd).max()))


@pytest.mark.parametrize("make", [JointTorqueLimits, lambda robot: FloatingBaseResidual(robot, 0.2)],
                         ids=["joint torques", "floating-base residual"])
def test_jacobian_matches_finite_differences(swing, make):
    tr, x = swing
    handle = tr.add_set(make(tr.robot))
    try:
        L, rng = tr.layout, np.random.default_rng(1)
        picks = np.r_[rng.choice(L.idx["q"][4].ravel(), 8), rng.choice(L.idx["v"][4:6].ravel(), 8),
                      L.idx["h"][3:5].ravel(), rng.choice(L.idx["F"][2:4].ravel(), 4),
                      rng.choice(L.idx["tau"][2:4].ravel(), 4)]
        assert_columns_match_finite_differences(tr, handle, x, picks)
    finally:
        handle.remove()


def test_a_residual_bound_set_anew_scales_its_rows(swing):
    """The residual's bound set on a set already made (a continuation that tightens it stage by
    stage) holds from the next evaluation on: halved, every ratio doubles, and the rows' values
    1 - ratio follow; a bound that is not a force in m g is rejected and the old one kept."""
    tr, x = swing
    cset = FloatingBaseResidual(tr.robot, 0.2)
    before = cset.ratios(tr, x)
    handle = tr.add_set(cset)
    try:
        rows = handle.rows(x)
        cset.bound = 0.1
        assert np.allclose(cset.ratios(tr, x), 2 * before) and cset.bound == 0.1
        assert np.allclose(1 - handle.rows(x), 2 * (1 - rows))
        for bad in (True, 0.0, float("nan"), "x"):
            with pytest.raises(TranscriptionError, match=f"finite number > 0 .m g., got {bad!r}"):
                cset.bound = bad
        assert cset.bound == 0.1
    finally:
        handle.remove()


def test_selected_pairs_only(swing):
    tr, x = swing
    pairs = np.zeros((tr.N - 1, JointTorqueLimits(tr.robot).joints.size), bool)
    pairs[2, [0, 5]] = pairs[7, 3] = True
    handle = tr.add_set(JointTorqueLimits(tr.robot, pairs=pairs))
    try:
        assert handle.rows(x).size == 2 * 3
    finally:
        handle.remove()


def test_bad_input(littledog, atlas):
    with pytest.raises(TranscriptionError, match="has no finite effort limits"):
        JointTorqueLimits(littledog)
    with pytest.raises(TranscriptionError, match="fraction must be a finite number > 0, got 0.0"):
        JointTorqueLimits(atlas, fraction=0.0)
    with pytest.raises(TranscriptionError, match=r"residual bound must be a finite number > 0 .m g., got -1"):
        FloatingBaseResidual(atlas, bound=-1.0)
    tr, x = MB.swing(1, robot=atlas)
    handle = tr.add_set(JointTorqueLimits(atlas, pairs=np.ones((3, 30), bool)))
    shape = r"pairs of 'joint torque limits' have shape \(3, 30\), expected \(14, 30\)"
    with pytest.raises(TranscriptionError, match=shape):
        handle.rows(x)


def test_rolling_spheres_push_where_they_touch(littledog):
    """On LittleDog's rolling feet the rows apply each force where its sphere touches the
    ground, as the certificate's inverse dynamics does (a torque o x f about the sphere's
    centre): the residual rows equal the certificate's, and their force columns match finite
    differences."""
    from wholebody.scenarios import littledog_gaits as gaits

    tr, x = gaits.build("walking_trot", littledog)
    assert tr.sphere_contact == "rolling" and np.any(tr.touch_offsets)
    L, rng = tr.layout, np.random.default_rng(2)
    x = x.copy()
    free = tr.upper[L.idx["F"]] > tr.lower[L.idx["F"]]
    x[L.idx["F"][free]] = rng.normal(scale=0.3, size=free.sum())
    handle = tr.add_set(FloatingBaseResidual(tr.robot, bound=0.2))
    try:
        rows = handle.rows(x).reshape(tr.N - 1, 2, 6)
        knots = knot_inverse_dynamics(tr.robot, tr.trajectory(x))
        residual = np.array([res.base_residual for _, res in knots]) / (0.2 * tr.robot.mass * 9.81)
        np.testing.assert_allclose(rows[:, 1], 1 + residual, atol=1e-9)
        assert_columns_match_finite_differences(tr, handle, x, L.idx["F"][10][free[10]])
    finally:
        handle.remove()


@pytest.fixture(scope="module")
def hop():
    """The salmon hop's transcription (a bar in both hands: a rigid loop) at its guess, with
    random velocities and bar forces."""
    tr, x = SL.hop(robot=SL.bar_robot(load_robot("atlas")))
    rng = np.random.default_rng(5)
    x = x.copy()
    x[tr.layout.idx["v"]] += rng.normal(scale=0.3, size=tr.layout.idx["v"].shape)
    free = tr.upper[tr.layout.idx["F"]] > tr.lower[tr.layout.idx["F"]]
    x[tr.layout.idx["F"][free]] = rng.normal(scale=0.2, size=free.sum())
    return tr, x


def test_rows_with_a_rigid_loop_choose_its_internal_wrench(hop):
    """With the bar's loop, the rows hold the torques of the internal wrench of least weighted
    sum of squares (wholebody.loops.projection of the certificate's inverse dynamics), at each
    knot no more than without it, and their Jacobian matches finite differences."""
    tr, x = hop
    cset = JointTorqueLimits(tr.robot)
    handle = tr.add_set(cset)
    try:
        rows = handle.rows(x).reshape(tr.N - 1, 2, -1)
        traj = tr.trajectory(x)
        weights = 1.0 / tr.robot.effort_limits[6:]
        free = np.array([res.generalized_forces for _, res in knot_inverse_dynamics(tr.robot, traj)])
        chosen = np.array([loops.projection(tr.robot, traj.q[k], weights) @ free[k - 1]
                           for k in range(1, tr.N)])
        ratio = chosen[:, cset.joints] / tr.robot.effort_limits[cset.joints]
        np.testing.assert_allclose(rows[:, 1], 1 + ratio, atol=1e-9)
        squares = [np.sum((weights * g[:, 6:]) ** 2, axis=1) for g in (chosen, free)]
        assert np.all(squares[0] <= squares[1] + 1e-12) and squares[0].sum() < 0.5 * squares[1].sum()
        L, rng = tr.layout, np.random.default_rng(2)
        picks = np.r_[rng.choice(L.idx["q"][4].ravel(), 8), rng.choice(L.idx["v"][4:6].ravel(), 6),
                      L.idx["h"][3:5].ravel(), rng.choice(L.idx["F"][2:4].ravel(), 4)]
        # the q columns are forward differences of the projected torques (step 1e-6), whose
        # curvature in q is larger than without the loop: 3e-5 off, where the others are 1e-8
        assert_columns_match_finite_differences(tr, handle, x, picks, rtol=1e-4)
    finally:
        handle.remove()
