"""The SCP subproblem handed to Clarabel as matrices, built once and updated in place.

:class:`~wholebody.trajopt.scp.SCP` states the convex subproblem in CVXPY, which reads like
the mathematics and is the statement to study. CVXPY compiles it before its first solve:
1.5 s for the walking trot's 21 knots, and 20 s at 81 knots, growing faster than N. Here the
same problem is written once in Clarabel's standard form,

    minimize    ½ zᵀ P z + qᵀ z
    subject to  A z + s = b,   s ∈ {0}^e × R₊^i × SOC(3)^K × SOC(4)^G,

over z = (x, p, s, u). Besides the variables x, it holds the slack and the surplus of the
equality rows (the linearized value is p - s) and the slack of the inequality rows (the
linearized value is at least -u). With the constraints' curvature (:mod:`.curvature`), z
ends with w, bound by the zero-cone rows L x - w = L x̄ to the curvature's factor L and
costing ½ |w|² (P's identity on w): the model's ½ (x - x̄)ᵀ Lᵀ L (x - x̄), without a dense
block in P. At every iteration only three things change: the Jacobian's and the factor's
values in A, the right-hand sides b, and the penalty weight in q. Clarabel's
``update`` keeps A's pattern and re-solves without a rebuild. A test checks that this form
and the CVXPY statement give the same step.
"""

from __future__ import annotations

import clarabel
import numpy as np
import scipy.sparse as sp

from .curvature import LagrangianCurvature
from .transcription import Transcription


class _Rows:
    """Constraint rows collected as COO triplets on z, in order, with named row ranges."""

    def __init__(self, width: int):
        self.width, self.count = width, 0
        self.rows, self.cols, self.vals, self.rhs = [], [], [], []
        self.ranges: dict[str, slice] = {}

    def add(self, name: str, rows, cols, vals, rhs):
        rhs = np.asarray(rhs, float)
        self.rows.append(np.asarray(rows, np.int64) + self.count)
        self.cols.append(np.asarray(cols, np.int64))
        self.vals.append(np.asarray(vals, float))
        self.rhs.append(rhs)
        self.ranges[name] = slice(self.count, self.count + rhs.size)
        self.count += rhs.size

    def add_matrix(self, name: str, matrix, rhs):
        coo = sp.coo_matrix(matrix)
        self.add(name, coo.row, coo.col, coo.data, rhs)


def _diagonal(columns, sign=1.0):
    """Triplets of one row per column, with entry ``sign``."""
    columns = np.asarray(columns)
    return np.arange(columns.size), columns, np.full(columns.size, sign)


def settings() -> clarabel.DefaultSettings:
    """Clarabel's settings for SCP's subproblems."""
    s = clarabel.DefaultSettings()
    s.verbose = False
    s.presolve_enable = False       # keeps every row, so that the data may be updated
    # Without iterative refinement of the KKT solves, each solve takes 0.060 s instead of
    # 0.083 s (walking trot, 16 interior-point iterations either way) and lands within 2e-5
    # of the refined solution. Measured on whole solves, with it / without it: walking trot
    # 33 / 33 iterations, 4.14 / 3.08 s, same cost to 10 digits; running trot 84 / 84,
    # 16.2 / 11.6 s, cost within 1.1e-6 relative. The bound is not robust to such
    # differences: 45 / 52 iterations, cost 1026.8 / 1023.7, as with another choice of
    # BLAS kernels (environment.md).
    s.iterative_refinement_enable = False
    # QDLDL for the KKT solves: Clarabel 0.11's "auto" picks faer, which took 0.55 s a
    # subproblem on the Atlas running half stride (2,239 variables, 17 interior-point
    # iterations; 0.37 s on one thread) where QDLDL takes 0.18 s, for the same step to 4e-6.
    s.direct_solve_method = "qdldl"
    return s


class ClarabelSubproblem:
    """The SCP subproblem in Clarabel's standard form, with in-place updates.

    Args:
        problem: the transcription.
        ineq: (m,) which nonlinear rows are inequalities (value >= 0).
        pattern: the :class:`~.sparsity.FixedPattern` of the nonlinear rows' Jacobian.
        cost_scale: the cost is divided by it (as in :class:`~.scp.SCP`).
        curvature: a :class:`~.curvature.LagrangianCurvature`: its factor rows L, evaluated at
            every step with the multipliers of the previous solve, define variables
            w = L (x - x̄) whose ½ |w|² joins the cost. None: the rows linearized only.
    """

    def __init__(self, problem: Transcription, ineq: np.ndarray, pattern, cost_scale: float,
                 curvature: LagrangianCurvature | None = None):
        self.problem, self.cost_scale = problem, cost_scale
        self._curvature = curvature or None
        nw = 0 if self._curvature is None else self._curvature.size
        n = problem.n
        self.eq_rows, self.in_rows = np.flatnonzero(~ineq), np.flatnonzero(ineq)
        me, mi = self.eq_rows.size, self.in_rows.size
        self.n, self.ns = n, 2 * me + mi
        nz = n + self.ns + nw
        self.y = np.zeros(ineq.size)        # the rows' multipliers at the last solve
        self.free = np.flatnonzero(problem.lower != problem.upper)
        fixed = np.flatnonzero(problem.lower == problem.upper)
        rank = np.full(ineq.size, -1)
        rank[self.eq_rows], rank[self.in_rows] = np.arange(me), np.arange(mi)
        in_eq = ~ineq[pattern.rows]
        self._eq_entries, self._in_entries = np.flatnonzero(in_eq), np.flatnonzero(~in_eq)
        a, lo, hi, eq, fin_lo, fin_hi = problem.linear_kinds()
        a = sp.csr_matrix(a)
        z = _Rows(nz)
        # zero cone: linearized equality rows J_e x - p + s = J_e x̄ - c̄_e (the Jacobian's
        # triplets first), linear equalities, fixed variables
        e, ie = self._eq_entries, np.arange(me)
        z.add("jac_eq", np.r_[rank[pattern.rows[e]], ie, ie], np.r_[pattern.cols[e], n + ie, n + me + ie],
              np.r_[np.zeros(e.size), -np.ones(me), np.ones(me)], np.zeros(me))
        z.add_matrix("linear_eq", a[eq], lo[eq])
        z.add("fixed", *_diagonal(fixed), problem.lower[fixed])
        if nw:
            self._add_factor_rows(z)
        zero = z.count
        # nonnegative cone: -J_i x - u <= c̄_i - J_i x̄, slacks >= 0, linear inequalities, trust box
        i, ii = self._in_entries, np.arange(mi)
        z.add("jac_in", np.r_[rank[pattern.rows[i]], ii], np.r_[pattern.cols[i], n + 2 * me + ii],
              np.r_[np.zeros(i.size), -np.ones(mi)], np.zeros(mi))
        z.add("slacks", *_diagonal(n + np.arange(self.ns), -1.0), np.zeros(self.ns))
        z.add_matrix("linear_lo", -a[fin_lo], -lo[fin_lo])
        z.add_matrix("linear_hi", a[fin_hi], hi[fin_hi])
        z.add("box_hi", *_diagonal(self.free), np.zeros(self.free.size))
        z.add("box_lo", *_diagonal(self.free, -1.0), np.zeros(self.free.size))
        nonneg = z.count - zero
        # second-order cones: s = b - A x in SOC(d), group after group (.cones)
        socs = []
        for group in problem.cones():
            z.add(group.name, *group.triplets())
            socs += [clarabel.SecondOrderConeT(group.dim)] * len(group)
        self._assemble(z)
        self.cones = [clarabel.ZeroConeT(zero), clarabel.NonnegativeConeT(nonneg)] + socs
        p_x = sp.diags(problem.cost_diag) + sp.csr_matrix(problem.acc_factor.T @ problem.acc_factor)
        self.p = sp.triu(sp.block_diag([p_x / cost_scale, sp.csr_matrix((self.ns, self.ns)), sp.eye(nw)]),
                         format="csc")
        self._q = np.concatenate([problem.cost_lin / cost_scale, np.ones(self.ns), np.zeros(nw)])
        self.settings = settings()
        self._solver = None

    def _add_factor_rows(self, z: _Rows):
        """The zero-cone rows L x - w = L x̄ of the curvature's factor (its triplets first)."""
        lr, lc = self._curvature.triplets()
        nw = self._curvature.size
        z.add("curvature", np.r_[lr, np.arange(nw)], np.r_[lc, self.n + self.ns + np.arange(nw)],
              np.r_[np.zeros(lr.size), -np.ones(nw)], np.zeros(nw))

    def _assemble(self, z: _Rows):
        """A in CSC, and where each triplet's value lands in A.data."""
        rows, cols, vals = (np.concatenate(part) for part in (z.rows, z.cols, z.vals))
        order = sp.csc_matrix((np.arange(1, rows.size + 1, dtype=float), (rows, cols)),
                              shape=(z.count, z.width))
        if order.nnz != rows.size:
            raise AssertionError("repeated entries in the subproblem's constraint matrix")
        self._slot = np.empty(rows.size, np.int64)
        self._slot[order.data.astype(np.int64) - 1] = np.arange(rows.size)   # triplet -> A.data index
        self.a = sp.csc_matrix((np.zeros(rows.size), order.indices, order.indptr), shape=order.shape)
        self.a.data[self._slot] = vals
        self.b = np.concatenate(z.rhs)
        self.ranges = z.ranges
        start = dict(zip(z.ranges, np.cumsum([0] + [v.size for v in z.vals]), strict=False))
        # the Jacobian's triplets lead their blocks
        self._jac_eq = self._slot[start["jac_eq"]:start["jac_eq"] + self._eq_entries.size]
        self._jac_in = self._slot[start["jac_in"]:start["jac_in"] + self._in_entries.size]
        if "curvature" in start:
            entries = self._curvature.triplets()[0].size
            self._factor_slots = self._slot[start["curvature"]:start["curvature"] + entries]

    def objective(self, x_bar, mu):
        """The linear term q of Clarabel's objective at the linearization point x_bar and the
        penalty weight mu, with the function cost terms' gradient and constant there."""
        q = self._q.copy()
        q[self.n:self.n + self.ns] *= mu
        lin_f, const_f = self.problem.costs.linearized_functions(x_bar)      # function cost terms
        q[:self.n] += lin_f / self.cost_scale
        return q, lin_f, const_f

    def step(self, x_bar, c_bar, jac: sp.csr_matrix, radius, mu):
        """The minimizer x, its model merit (scaled cost + mu * linearized violation) and the
        linearized violation, with the rows linearized as c_bar + jac (x - x_bar) (jac on the
        fixed pattern, :meth:`.scp.SCP.jacobian`) and the trust region |x - x_bar| <= radius;
        None when Clarabel does not solve it."""
        problem, n, b, r = self.problem, self.n, self.b, self.ranges
        self.a.data[self._jac_eq] = jac.data[self._eq_entries]
        self.a.data[self._jac_in] = -jac.data[self._in_entries]
        jx = jac @ x_bar
        b[r["jac_eq"]] = jx[self.eq_rows] - c_bar[self.eq_rows]
        b[r["jac_in"]] = c_bar[self.in_rows] - jx[self.in_rows]
        b[r["box_hi"]] = np.minimum(x_bar + radius, problem.upper)[self.free]
        b[r["box_lo"]] = -np.maximum(x_bar - radius, problem.lower)[self.free]
        if self._curvature is not None:
            factor = self._curvature.factor(x_bar, self.y)
            self.a.data[self._factor_slots] = factor
            b[r["curvature"]] = self._curvature.times(factor, x_bar)
        q, lin_f, const_f = self.objective(x_bar, mu)
        if self._solver is None:
            self._solver = clarabel.DefaultSolver(self.p, q, self.a, b, self.cones, self.settings)
        else:
            self._solver.update(q=q, A=self.a.data, b=b)
        out = self._solver.solve()
        if str(out.status) not in ("Solved", "AlmostSolved"):
            return None
        zsol, w = np.asarray(out.x), np.asarray(out.x)[n + self.ns:]
        x, penalty = zsol[:n], float(zsol[n:n + self.ns].sum())
        model = (problem.costs.quadratic_value(x) + lin_f @ x + const_f) / self.cost_scale + 0.5 * w @ w
        if self._curvature is not None:     # the multipliers (.curvature)
            dual = np.asarray(out.z)
            self.y[self.eq_rows], self.y[self.in_rows] = dual[r["jac_eq"]], -dual[r["jac_in"]]
        return x, model + mu * penalty, penalty
