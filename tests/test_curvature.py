"""The constraints' curvature in SCP's subproblem (wholebody.trajopt.curvature): the second
derivatives of the momentum coupling against finite differences of DART's A(q) and of the
rows' own Jacobian, the positive part against an eigendecomposition, and SCP with it."""

import numpy as np
import pytest

from wholebody import kinematics as K
from wholebody import knot_kinematics as KK
from wholebody.scenarios import atlas_running
from wholebody.testing import random_states
from wholebody.trajopt import SolverError
from wholebody.trajopt.curvature import LagrangianCurvature, positive_factor
from wholebody.trajopt.scp import SCP, solve_scp, trust_scale
from wholebody.verify import verify_trajectory

from .test_trajopt import FEET, lift_one_foot


def test_momentum_matrix_derivatives_match_finite_differences_of_darts(robot):
    states = random_states(robot, n=3, seed=31)
    q, v = np.array([s[0] for s in states]), np.array([s[1] for s in states])
    d = KK.momentum_matrix_dq(robot, q)
    assert d.shape == (3, robot.nv, 6, robot.nq)
    np.testing.assert_allclose(np.einsum("ni,nijk->njk", v, d), KK.evaluate(robot, q, v=v).momentum_dq,
                               atol=1e-10 * np.abs(d).max())
    eps = 1e-6
    for k in range(len(q)):
        fd = np.empty((6, robot.nv, robot.nq))
        for j in range(robot.nq):
            e = np.zeros(robot.nq)
            e[j] = eps
            fd[:, :, j] = (K.centroidal_momentum_matrix(robot, q[k] + e)
                           - K.centroidal_momentum_matrix(robot, q[k] - e)) / (2 * eps)
        np.testing.assert_allclose(d[k], fd.transpose(1, 0, 2), atol=1e-6 * max(1.0, np.abs(fd).max()))


def test_positive_factor_is_the_positive_part_in_the_scaled_coordinates():
    rng = np.random.default_rng(4)
    g = rng.normal(size=(3, 4, 5))
    sa, sb = rng.uniform(0.1, 10.0, (3, 5)), rng.uniform(0.1, 10.0, (3, 4))
    factor = positive_factor(g, sa, sb)
    assert factor.shape == (3, 4, 9)
    for k in range(3):
        scale = np.r_[sa[k], sb[k]]
        gt = sb[k][:, None] * g[k] * sa[k][None, :]
        cross = np.block([[np.zeros((5, 5)), gt.T], [gt, np.zeros((4, 4))]])
        lam, vec = np.linalg.eigh(cross)        # ±σ_i and a zero
        positive = (vec * np.maximum(lam, 0.0)) @ vec.T
        expected = positive / np.outer(scale, scale)
        got = factor[k].T @ factor[k]
        np.testing.assert_allclose(got, expected, atol=1e-12 * np.abs(expected).max())
        d = rng.normal(size=(20, 9))        # above the cross term in every direction
        full = np.block([[np.zeros((5, 5)), g[k].T], [g[k], np.zeros((4, 4))]])
        assert np.all(np.einsum("ri,ij,rj->r", d, got - full, d) >= -1e-12)


def test_coupling_curvature_is_the_second_derivative_of_its_rows():
    """G = ∂²(yᵀ c)/∂v ∂q from the set, against central differences in q of the v-part of its
    rows' own Jacobian (the transcription's), for random multipliers: the rows' order, the
    linear rows' 1/m, the q-coordinates."""
    problem, x0 = atlas_running.build()
    assert problem.scheme == "momentum"
    coupling = next(s for s in problem.sets if s.name == "coupling")
    problem.nonlinear(x0, jacobian=False)
    rows = np.flatnonzero(problem.row_owner == problem.sets.index(coupling))
    rng = np.random.default_rng(5)
    y = rng.normal(size=rows.size)
    x = x0 + 1e-2 * rng.normal(size=x0.size)
    blocks = {name: problem.layout.get(x, name) for name in problem.layout.names()}
    (a, b, g), = coupling.curvature(problem, blocks, y)
    ix = problem.layout.idx
    # without the base's translation
    base_q, base_v = np.r_[0:3, 6:problem.robot.nq], np.r_[0:3, 6:problem.robot.nv]
    np.testing.assert_array_equal(a, ix["q"][:, base_q])
    np.testing.assert_array_equal(b, ix["v"][:, base_v])
    m, n = problem.row_owner.size, problem.n

    def v_gradient(x_):
        c, r, col, val, _ = problem.nonlinear(x_)
        full = np.zeros(m)
        full[rows] = y
        return np.bincount(col, weights=val * full[r], minlength=n)     # Jᵀ y

    eps = 1e-6
    for k in (0, 7, problem.N - 1):
        fd = np.empty((problem.robot.nv, problem.robot.nq))
        for j in range(problem.robot.nq):
            e = np.zeros(n)
            e[ix["q"][k, j]] = eps
            fd[:, j] = (v_gradient(x + e) - v_gradient(x - e))[ix["v"][k]] / (2 * eps)
        np.testing.assert_allclose(g[k], fd[base_v][:, base_q], atol=1e-6 * max(1.0, np.abs(fd).max()))
        fd[np.ix_(base_v, base_q)] = 0.0        # what the set leaves out is zero
        assert np.abs(fd).max() <= 1e-6 * max(1.0, np.abs(g[k]).max())
    assert not coupling.curvature(problem, blocks, y[:-3])      # not its rows (a relaxed set): none


def test_scp_with_the_curvature_converges_and_starts_as_without(littledog):
    problem, x0 = lift_one_foot(littledog)
    off = SCP(problem, x0)
    on = SCP(problem, x0, curvature=True)
    curvature = LagrangianCurvature(problem, trust_scale(problem))
    assert curvature and curvature.size == problem.N * (min(littledog.nq, littledog.nv) - 3)
    nl = problem.nonlinear(x0)
    jac = off.jacobian(nl)
    radius = 0.2 * trust_scale(problem)
    first_off, first_on = off.step(x0, nl[0], jac, radius, 10.0), on.step(x0, nl[0], jac, radius, 10.0)
    np.testing.assert_allclose(first_on[0], first_off[0], atol=1e-7)    # no multipliers yet: the same step
    assert np.any(on.subproblem.y != 0.0)
    result = solve_scp(problem, x0, curvature=True)
    assert result.converged, result.message
    assert max(result.violation.values()) <= 1e-6
    reference = solve_scp(problem, x0)
    assert abs(result.cost - reference.cost) <= 1e-3 * abs(reference.cost)
    report = verify_trajectory(littledog, problem.trajectory(result.x), mu=1.0,
                               stance=dict(zip(FEET, problem.stance, strict=True)))
    assert report.value("integration q (backward Euler)") <= 1e-6
    assert report.value("|com(q) - r|") <= 1e-6
    assert report.value("stance point on its surface") <= 1e-6


def test_both_statements_give_the_same_step_with_the_curvature(littledog):
    """Clarabel's form and CVXPY's statement with the curvature: the first step (no multipliers
    yet), then a step from another point with the multipliers of the first (their signs)."""
    problem, x0 = lift_one_foot(littledog, n=4)
    x0 = np.clip(x0, problem.lower, problem.upper)
    direct, stated = SCP(problem, x0, "clarabel", curvature=True), SCP(problem, x0, "cvxpy", curvature=True)
    x1 = direct.project(x0 + 0.01 * np.random.default_rng(2).standard_normal(problem.n))
    for x, radius, mu in ((x0, 0.2, 10.0), (x1, 0.05, 30.0)):
        nl = problem.nonlinear(x)
        a = direct.step(x, nl[0], direct.jacobian(nl), radius * trust_scale(problem), mu)
        b = stated.step(x, nl[0], stated.jacobian(nl), radius * trust_scale(problem), mu)
        np.testing.assert_allclose(a[1], b[1], rtol=1e-6)       # model merit
        np.testing.assert_allclose(a[0], b[0], atol=1e-4 * max(1.0, np.abs(b[0]).max()))
        y_scale = np.abs(direct.subproblem.y).max()
        assert y_scale > 0
        np.testing.assert_allclose(stated.subproblem.y, direct.subproblem.y, atol=1e-3 * y_scale)


def test_a_problem_without_curvature_solves_as_without_the_option(littledog):
    """No set gives a curvature (the coupling relaxed into bands): the option changes nothing."""
    problem, x0 = lift_one_foot(littledog, n=4)
    problem.set_handle("coupling").relax(1e-4)
    assert not LagrangianCurvature(problem, trust_scale(problem))
    assert LagrangianCurvature(problem, trust_scale(problem)).size == 0
    on, off = solve_scp(problem, x0, curvature=True), solve_scp(problem, x0)
    assert on.converged and len(on.history) == len(off.history)
    np.testing.assert_array_equal(on.x, off.x)


def test_curvature_bad_input_names_the_choices(littledog):
    problem, x0 = lift_one_foot(littledog)
    with pytest.raises(SolverError, match="curvature must be True or False, got 'yes'"):
        solve_scp(problem, x0, curvature="yes")
