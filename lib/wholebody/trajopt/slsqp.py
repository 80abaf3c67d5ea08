"""SciPy's SLSQP on a :class:`Transcription`, for small problems (dense: about 0.4 s per
iteration at 1,000 variables). The cones become smooth inequalities
(:class:`~.cones.SmoothCones`: mu^2 F_n^2 - |F_t|^2 >= 0 with F_n >= 0)."""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp
from scipy.optimize import minimize

from .cones import SmoothCones
from .result import TrajOptResult, clipped_start
from .transcription import Transcription


def _constraints(problem: Transcription) -> list[dict]:
    """SciPy's equality and inequality constraints (values and dense Jacobians): the
    nonlinear rows, the linear rows and the smooth cones."""
    n = problem.n
    a, lo, hi, eq_lin, fin_lo, fin_hi = problem.linear_kinds()
    a = a.toarray()
    cones = SmoothCones(problem.cones())

    def nonlinear(x):
        c, rows, cols, data, ineq = problem.nonlinear(x)
        return c, sp.csr_matrix((data, (rows, cols)), shape=(c.size, n)).toarray(), ineq

    cache = {}

    def evaluate(x):
        key = x.tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = nonlinear(x)
        return cache[key]

    def eq_fun(x):
        c, _, ineq = evaluate(x)
        return np.r_[c[~ineq], a[eq_lin] @ x - lo[eq_lin]]

    def eq_jac(x):
        _, jac, ineq = evaluate(x)
        return np.vstack([jac[~ineq], a[eq_lin]])

    def in_fun(x):
        c, _, ineq = evaluate(x)
        return np.r_[c[ineq], a[fin_lo] @ x - lo[fin_lo], hi[fin_hi] - a[fin_hi] @ x,
                     cones.values(x) - cones.lower]

    def in_jac(x):
        _, jac, ineq = evaluate(x)
        cone = sp.csr_matrix((cones.entries(x), (cones.rows, cones.cols)), shape=(cones.count, n)).toarray()
        return np.vstack([jac[ineq], a[fin_lo], -a[fin_hi], cone])

    return [{"type": "eq", "fun": eq_fun, "jac": eq_jac}, {"type": "ineq", "fun": in_fun, "jac": in_jac}]


def solve_slsqp(problem: Transcription, x0, max_iterations: int = 300,
                tolerance: float = 1e-6, verbose: bool = False, callback=None,
                should_stop=None) -> TrajOptResult:
    """SciPy's SLSQP on the transcription (dense: small problems); ``callback`` receives each
    iteration's history entry."""
    start = time.perf_counter()
    x0 = clipped_start(problem, x0)
    scale = max(1.0, abs(problem.cost(x0)))
    constraints = _constraints(problem)
    history = []

    def cost(x):
        return problem.cost(x) / scale, problem.cost_gradient(x) / scale

    def record(x):
        history.append({"iteration": len(history) + 1, "cost": problem.cost(x),
                        "violation": max(problem.violation(x).values()), "accepted": True})
        if callback is not None:
            callback(history[-1])
        if verbose:
            h = history[-1]
            print(f"{h['iteration']:4d}  cost {h['cost']:11.5g}  violation {h['violation']:9.2e}", flush=True)
        if should_stop is not None and should_stop():
            raise StopIteration       # SciPy ends the solve at this iterate

    bounds = list(zip(np.where(np.isfinite(problem.lower), problem.lower, None),
                      np.where(np.isfinite(problem.upper), problem.upper, None), strict=True))
    res = minimize(cost, x0, jac=True, method="SLSQP", bounds=bounds, callback=record,
                   constraints=constraints, options={"maxiter": max_iterations, "ftol": 1e-10})
    return TrajOptResult.finished(problem, res.x, tolerance, start, int(res.nit), f"SLSQP: {res.message}",
                                  history, converged=bool(res.success))
