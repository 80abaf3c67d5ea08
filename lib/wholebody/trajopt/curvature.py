"""The constraints' curvature in SCP's subproblem: the positive part of the Lagrangian's cross
terms, as dense blocks on fixed columns.

SCP's subproblem models the cost to second order and the rows to first. Where the rows bend
much within a step, the trust radius alone sets the step (``benchmarks/convergence.py``: on the
Atlas running stride every accepted step reaches it, and 97 % of what the linear model misses
halfway is in the rows A(q) v = H). A constraint set that can differentiate its rows twice
gives the curvature of yᵀ c(x) (:meth:`~.sets.ConstraintSet.curvature`), y the multipliers of
the last subproblem solved, as cross terms: per instance (a knot), the block G = ∂²(yᵀc)/∂x_b∂x_a
between two column groups a and b. The Hessian [[0, Gᵀ], [G, 0]] of such a term is indefinite,
with eigenvalues ±σ_i (G's singular values); the subproblem takes its positive part

    ½ [[(GᵀG)^½, Gᵀ], [G, (GGᵀ)^½]],

computed in the trust region's scaled coordinates (where the box is a cube), so that the
model stays convex: a metric on (x_a, x_b) that knows how the rows couple them.

Multipliers y make ∇cost + Jᵀ y = 0, the Lagrangian cost + yᵀ c. Clarabel's dual z of a row
of A z + s = b makes the stationarity P z + q + Aᵀ z = 0; the linearized equality rows enter
A as +J (so y = z) and the inequality rows c >= 0 as -J (so y = -z). CVXPY's duals follow the
same convention (its dual of lin >= -u multiplies -lin).
"""

from __future__ import annotations

import numpy as np


def positive_factor(g: np.ndarray, scale_a: np.ndarray, scale_b: np.ndarray) -> np.ndarray:
    """L (K, r, na + nb), r = min(na, nb), with Lᵀ L the positive part of [[0, Gᵀ], [G, 0]]
    for each instance: in the coordinates scaled by (scale_a, scale_b), where it is
    ½ Σ σ_i (v_i; u_i)(v_i; u_i)ᵀ (G = Σ σ_i u_i v_iᵀ), mapped back. g (K, nb, na), scales
    (K, na) and (K, nb).

    All of it: measured on the Atlas running half stride, where G's singular values are 1 and
    0.9 of the largest, then 0.15 and below, the factor cut to its 2, 4 or 8 largest stalled
    (SCP stopped as likely infeasible after 188-227 iterations; with all of them, 58)."""
    gt = scale_b[:, :, None] * g * scale_a[:, None, :]
    u, s, vt = np.linalg.svd(gt, full_matrices=False)
    root = np.sqrt(0.5 * s)[:, :, None]
    factor = np.concatenate([root * vt, root * u.transpose(0, 2, 1)], axis=2)
    return factor / np.concatenate([scale_a, scale_b], axis=1)[:, None, :]


class LagrangianCurvature:
    """The convexified curvature of the sets that give one (module docstring), as factor rows
    L on the columns the sets name: the subproblem's model gains ½ |L (x - x̄)|².

    Args:
        problem: the transcription, its rows' pattern known.
        scale: (n,) the trust region's scale per variable (:func:`~.scp.trust_scale`).
    """

    def __init__(self, problem, scale: np.ndarray):
        self.problem, self.scale = problem, np.asarray(scale, float)
        if problem.row_owner is None:
            problem.nonlinear(np.zeros(problem.n), jacobian=False)
        self._rows = [np.flatnonzero(problem.row_owner == i) for i in range(len(problem.sets))]
        terms = self._terms(np.zeros(problem.n), np.zeros(problem.row_owner.size))
        self.columns = [np.concatenate([a, b], axis=1) for a, b, _ in terms]     # (K, nc) each
        self.ranks = [min(a.shape[1], b.shape[1]) for a, b, _ in terms]
        self.size = sum(c.shape[0] * r for c, r in zip(self.columns, self.ranks, strict=True))
        self._triplets = self._all_triplets()

    def _terms(self, x, y) -> list:
        problem = self.problem
        s = {name: problem.layout.get(x, name) for name in problem.layout.names()}
        return [term for cset, rows in zip(problem.sets, self._rows, strict=True)
                for term in cset.curvature(problem, s, y[rows])]

    def __bool__(self) -> bool:
        return bool(self.columns)

    def triplets(self) -> tuple[np.ndarray, np.ndarray]:
        """(rows, cols) of the factor's entries, rows numbered 0..size-1, in the order of
        :meth:`factor`."""
        return self._triplets

    def times(self, values, x) -> np.ndarray:
        """L x, for the factor's entries ``values`` (:meth:`factor`)."""
        rows, cols = self._triplets
        return np.bincount(rows, weights=values * x[cols], minlength=self.size)

    def _all_triplets(self):
        rows, cols, base = [np.zeros(0, np.int64)], [np.zeros(0, np.int64)], 0
        for c, r in zip(self.columns, self.ranks, strict=True):
            k, nc = c.shape
            rows.append(np.repeat(base + np.arange(k * r), nc))
            cols.append(np.repeat(c[:, None, :], r, axis=1).ravel())
            base += k * r
        return np.concatenate(rows), np.concatenate(cols)

    def factor(self, x, y) -> np.ndarray:
        """The factor's entries at x with the rows' multipliers y (m,), in the order of
        :meth:`triplets`."""
        out = []
        for a, b, g in self._terms(x, y):
            if g.shape != (a.shape[0], b.shape[1], a.shape[1]):
                raise AssertionError(f"a curvature term's block has shape {g.shape}, its columns "
                                     f"{a.shape} and {b.shape}")
            out.append(positive_factor(g, self.scale[a], self.scale[b]).ravel())
        return np.concatenate(out) if out else np.zeros(0)


__all__ = ["LagrangianCurvature", "positive_factor"]
