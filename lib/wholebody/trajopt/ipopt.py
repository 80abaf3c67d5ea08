"""IPOPT (interior point, through cyipopt) on a :class:`Transcription`.

The nonlinear rows, the linear constraints and the friction cones go to IPOPT as one sparse
constraint vector; a cone ||F_xy|| <= mu F_z becomes the smooth row mu^2 F_z^2 - |F_xy|^2 >= 0
with F_z >= 0 as a variable bound. IPOPT has no exact Hessian here: it keeps a limited-memory
quasi-Newton model of the Lagrangian's curvature. The defaults were measured on the four
LittleDog gaits from build()'s guesses (2 cores, seconds): memory 3 with the monotone barrier
update took 15 / 15 / 97 / 43 s (walking trot, running trot, rotary gallop, bound); IPOPT's
own defaults (memory 6, adaptive barrier) 23 / 34 / (not re-measured) / 46 s; memory 30 took
1,644 iterations where memory 6 took 366 on the walking trot. Trial points of the line search
are evaluated without Jacobians (IPOPT evaluates the constraints 3.2 times per iteration on
the walking trot), which brought the first three to 11 / 11 / 77 s with the same iterates.
"""

from __future__ import annotations

import time

import cyipopt
import numpy as np

from .cones import SmoothCones
from .result import TrajOptResult, clipped_start
from .sparsity import FixedPattern
from .transcription import Transcription

INFINITY = 1e20      # IPOPT's "no bound"


class _Problem:
    """The callbacks cyipopt asks for, on a fixed sparsity pattern."""

    def __init__(self, problem: Transcription, x0: np.ndarray, verbose: bool, callback=None,
                 should_stop=None):
        self.problem, self.verbose, self.callback, self.should_stop = problem, verbose, callback, should_stop
        n = problem.n
        c0, rows, cols, _, self.ineq = problem.nonlinear(x0)
        self.m_nl = c0.size
        self.a, self.lin_lo, self.lin_hi = problem.linear_constraints()
        self.cones = SmoothCones(problem.cones())
        a = self.a.tocoo()
        # All Jacobian entries in one order: nonlinear, linear, cones
        self.m = self.m_nl + a.shape[0] + self.cones.count
        self.pattern = FixedPattern(np.r_[rows, self.m_nl + a.row, self.m_nl + a.shape[0] + self.cones.rows],
                                    np.r_[cols, a.col, self.cones.cols], (self.m, n))
        self.a_data = a.data
        self.scale = max(1.0, abs(problem.cost(x0)))
        self.history: list[dict] = []
        self._cache = (None, False, None)

    def _nonlinear(self, x, jacobian: bool):
        """problem.nonlinear(x), evaluated once per point and with the Jacobian only when asked
        (IPOPT asks for the values at every trial point of its line search, measured 3.2 per
        iteration on the walking trot, and for the Jacobian at the accepted one)."""
        key = x.tobytes()
        if self._cache[0] != key or (jacobian and not self._cache[1]):
            self._cache = (key, jacobian, self.problem.nonlinear(x, jacobian=jacobian))
        return self._cache[2]

    def bounds(self):
        p = self.problem
        lb, ub = p.lower.copy(), p.upper.copy()
        cl = np.r_[np.zeros(self.m_nl), self.lin_lo, self.cones.lower]
        cu = np.r_[np.where(self.ineq, np.inf, 0.0), self.lin_hi, np.full(self.cones.count, np.inf)]

        def finite(b, fill):
            return np.where(np.isfinite(b), b, fill)

        return finite(lb, -INFINITY), finite(ub, INFINITY), finite(cl, -INFINITY), finite(cu, INFINITY)

    def objective(self, x):
        return self.problem.cost(x) / self.scale

    def gradient(self, x):
        return self.problem.cost_gradient(x) / self.scale

    def constraints(self, x):
        c = self._nonlinear(x, jacobian=False)[0]
        return np.r_[c, self.a @ x, self.cones.values(x)]

    def jacobianstructure(self):
        return self.pattern.rows, self.pattern.cols

    def jacobian(self, x):
        data = self._nonlinear(x, jacobian=True)[3]
        return self.pattern.values(np.r_[data, self.a_data, self.cones.entries(x)])

    def intermediate(self, alg_mod, iter_count, obj_value, inf_pr, inf_du, mu, d_norm, regularization_size,
                     alpha_du, alpha_pr, ls_trials):
        self.history.append({"iteration": iter_count, "cost": obj_value * self.scale, "violation": inf_pr,
                             "dual_infeasibility": inf_du, "barrier": mu, "step": alpha_pr, "accepted": True})
        if self.callback is not None:
            self.callback(self.history[-1])
        if self.verbose:
            print(f"{iter_count:4d}  cost {obj_value * self.scale:11.5g}  violation {inf_pr:9.2e}  "
                  f"dual {inf_du:9.2e}  step {alpha_pr:8.2e}", flush=True)
        return self.should_stop is None or not self.should_stop()      # False: IPOPT stops there


def solve_ipopt(problem: Transcription, x0, max_iterations: int = 3000, tolerance: float = 1e-6,
                optimality: float = 1e-4, memory: int = 3, verbose: bool = False,
                options: dict | None = None, callback=None, should_stop=None) -> TrajOptResult:
    """Solve the transcription from x0 with IPOPT and a limited-memory Hessian model.

    Stops at IPOPT's own test with dual infeasibility ``optimality`` (IPOPT's scaled
    measure, the cost divided by its value at x0) and constraint violation below
    ``tolerance``; success is re-checked on the returned point with
    :meth:`Transcription.violation`. ``memory`` is the number of quasi-Newton updates kept;
    ``options`` passes any further IPOPT option by name; ``callback`` receives each
    iteration's history entry. The history's "violation" is IPOPT's
    own primal infeasibility, of its internally scaled problem (it read 6e-5 one iteration
    before the end of a running-trot solve whose result our per-set check puts at 3e-8); the
    result's violation table is ours."""
    start = time.perf_counter()
    x = clipped_start(problem, x0)
    cb = _Problem(problem, x, verbose, callback, should_stop)
    lb, ub, cl, cu = cb.bounds()
    nlp = cyipopt.Problem(n=problem.n, m=cb.m, problem_obj=cb, lb=lb, ub=ub, cl=cl, cu=cu)
    settings = {"hessian_approximation": "limited-memory", "limited_memory_max_history": int(memory),
                "tol": float(optimality), "constr_viol_tol": 0.1 * float(tolerance),
                "max_iter": int(max_iterations), "print_level": 0, "sb": "yes", "mu_strategy": "monotone"}
    settings.update(options or {})
    for key, value in settings.items():
        nlp.add_option(key, value)
    x, info = nlp.solve(x)
    status = info["status_msg"]
    message = f"IPOPT: {status.decode() if isinstance(status, bytes) else status}"
    return TrajOptResult.finished(problem, x, tolerance, start, len(cb.history), message, cb.history,
                                  converged=info["status"] in (0, 1))   # (acceptably) solved
