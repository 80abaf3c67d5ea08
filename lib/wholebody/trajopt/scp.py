"""Sequential convex programming (the TrajOpt family) for a :class:`Transcription`.

Each iteration linearizes the nonlinear rows c(x) at the current iterate x̄ and solves the
convex subproblem (stated in CVXPY by :class:`CvxpySubproblem`; handed to Clarabel as matrices
by :mod:`.subproblem`, the default)

    minimize    cost(x) + weight (sum t + sum u)
    subject to  -t <= c(x̄) + J (x - x̄) <= t           (equality rows),   t >= 0
                c(x̄) + J (x - x̄) >= -u                (inequality rows), u >= 0
                linear constraints, variable bounds, friction cones          (exact)
                |x - x̄| <= Δ s                         (trust region, s per variable)

with an exact l1 penalty on the linearized violation. The step is accepted when the merit
cost + weight ||violation||_1 falls by at least 10 % of the decrease the model predicted. A step
that fails that test gets one second-order correction first (Fletcher's SOC): the same
subproblem is solved again with the constant term c(x_new) - J (x_new - x̄), which brings a
step that the constraints' curvature carried off them back on, and the corrected point is
judged instead. Without it the linear model of the bilinear rows (h v, h rdd, (p - r) x F)
lets only tiny steps through near the constraint manifold (measured on the walking trot: trust
radius ~3e-5 and the cost still falling by 0.06 % per iteration after 1,000 iterations, at 590
where IPOPT finds 317 to 366; with it, 92 iterations to cost 334, with the trust-radius
factors of then), and the running trot stalled at a violation of 5.4e-3 (with it, it
converged in 164 iterations; 83 with today's factors, see GROW). The trust
radius grows by 5 % after steps that achieve a quarter of the prediction and shrinks by 10 %
(30 % if the merit rose) after rejected ones; weight triples when the subproblem left violation
although the trust region did not stop it, or when the violation stalled for ten iterations.
The cost is divided by its value at the initial guess, so that the penalty weight compares
a violation with a relative change of cost.
"""

from __future__ import annotations

import time
import warnings

import cvxpy as cp
import numpy as np
import scipy.sparse as sp

from ..errors import positive_number
from .curvature import LagrangianCurvature
from .errors import SolverError
from .result import TrajOptResult, clipped_start
from .rows import row_violation
from .sparsity import FixedPattern
from .subproblem import ClarabelSubproblem
from .transcription import Transcription

# Measured on walking_trot (same guess): F 1, kd 10, k 1 took 300+ iterations (a row of the
# k integration could move by only ~1e-5 per step); F 10, kd 100, k 10 converged in 86
# iterations (16.8 s); F 30, kd 300, k 30 in 87.
TRUST_SCALE = {"q": 1.0, "v": 10.0, "r": 1.0, "rd": 10.0, "rdd": 100.0, "k": 10.0, "kd": 100.0, "F": 10.0,
               "tau": 10.0, "h": 0.05}


# Trust-radius updates: x GROW after a step that achieved a quarter of the predicted decrease,
# x SHRINK after a rejected one (x SHRINK_NEG when the merit rose). Swept on the four LittleDog
# gaits (iterations: walking trot, running trot, gallop, bound; two runs at a time on 2 cores):
# 1.5 / 0.5 / 0.3 took 105, 158, 125, 47; 1.2 / 0.7 / 0.5 took 42, 109; 1.1 / 0.8 / 0.6 46, 82;
# 1.1 / 0.9 / 0.7 22, 85, 118, 71; 1.1 / 0.95 / 0.8 89, 80; 1.05 / 0.9 / 0.7 27, 83, 64, 57.
# Gentle changes keep the radius near the size at which the corrected model holds, where the
# old factors swung it by 10x within a few iterations (1e-3 to 1e-2 on the walking trot).
GROW, SHRINK, SHRINK_NEG = 1.05, 0.9, 0.7


def trust_scale(problem: Transcription) -> np.ndarray:
    """Trust radius per variable, relative to the radius of q: rates get more room than
    positions (a velocity changes by about a position change over a time step). TRUST_SCALE,
    block by block, where the problem's own ``trust_scale`` ({block: scale}, which a scene's
    builder may set) does not say otherwise."""
    blocks = problem.layout.idx
    unknown = sorted(set(problem.trust_scale) - set(blocks))
    if unknown:
        raise SolverError(f"the problem's trust_scale names {unknown}, which are not its blocks; blocks: "
                          f"{list(blocks)}")
    given = {name: positive_number(value, f"the trust scale of block {name!r}", SolverError)
             for name, value in problem.trust_scale.items()}
    scale = np.ones(problem.n)
    for name, idx in blocks.items():
        scale[idx] = given.get(name, TRUST_SCALE.get(name, 1.0))
    return scale


STATEMENTS = ("clarabel", "cvxpy")


class SCP:
    """The convex subproblem of one transcription, built once and re-solved at every
    linearization point. Two statements of the same problem (module docstring), chosen by
    ``statement``:

    * ``"cvxpy"`` (:class:`CvxpySubproblem`): the subproblem as CVXPY reads it, the one to
      study; CVXPY compiles it on the first solve.
    * ``"clarabel"`` (:class:`~.subproblem.ClarabelSubproblem`, the default): the same rows in
      Clarabel's standard form, updated in place. It needs no compile.

    Both give the same step to 1e-10 (a test checks it). Measured on the walking trot (3,115
    variables): the CVXPY compile takes 1.5 s of its first solve, and later solves take 0.095 s;
    the Clarabel form builds in 3 ms and solves in 0.085 s.
    """

    def __init__(self, problem: Transcription, x0: np.ndarray, statement: str = "clarabel",
                 curvature: bool = False):
        if statement not in STATEMENTS:
            raise SolverError(f"unknown subproblem statement {statement!r}; "
                              f"available: {', '.join(STATEMENTS)}")
        if not isinstance(curvature, bool):
            raise SolverError(f"curvature must be True or False, got {curvature!r}")
        self.problem = problem
        c, rows, cols, _, self.ineq = problem.nonlinear(x0)
        self.cost_scale = max(1.0, abs(problem.cost(x0)))
        self._pattern = FixedPattern(rows, cols, (c.size, problem.n))
        model = LagrangianCurvature(problem, trust_scale(problem)) if curvature else None
        make = ClarabelSubproblem if statement == "clarabel" else CvxpySubproblem
        self.subproblem = make(problem, self.ineq, self._pattern, self.cost_scale, model)

    def jacobian(self, nonlinear) -> sp.csr_matrix:
        """The Jacobian of problem.nonlinear(x)'s output, on the fixed pattern."""
        return self._pattern.csr(nonlinear[3])

    def cost(self, x):
        return self.problem.cost(x) / self.cost_scale

    def project(self, x0):
        """The point nearest x0 that satisfies the linear constraints, bounds and cones (the
        merit measures only the nonlinear rows, so SCP starts from there)."""
        x = cp.Variable(self.problem.n)
        prob = cp.Problem(cp.Minimize(cp.sum_squares(x - x0)), convex_set(self.problem, x))
        prob.solve(solver=cp.CLARABEL, ignore_dpp=True)
        if prob.status not in ("optimal", "optimal_inaccurate"):
            raise SolverError(f"the linear constraints, bounds and friction cones admit no point "
                              f"(CVXPY status {prob.status}): the problem is infeasible")
        return np.asarray(x.value)

    def l1_violation(self, c) -> float:
        """||violation||_1 of the nonlinear rows' values c."""
        return float(row_violation(c, self.ineq).sum())

    def step(self, x_bar, c_bar, jac: sp.csr_matrix, radius, weight):
        """The subproblem's minimizer, its model merit and its linearized violation, with the
        rows linearized as c_bar + jac (x - x_bar) (jac from :meth:`jacobian`) and the trust
        region |x - x_bar| <= radius; None when the convex solver fails."""
        return self.subproblem.step(x_bar, c_bar, jac, radius, weight)


def convex_set(problem: Transcription, x, bounds: bool = True) -> list:
    """The exact constraints on a cvxpy variable x: linear rows (equalities as such), the
    friction cones, and with ``bounds`` the variable bounds."""
    a, lo, hi, eq, fin_lo, fin_hi = problem.linear_kinds()
    cons = [a[eq] @ x == lo[eq], a[fin_lo] @ x >= lo[fin_lo], a[fin_hi] @ x <= hi[fin_hi]]
    if bounds:
        bl, bu = np.isfinite(problem.lower), np.isfinite(problem.upper)
        cons += [x[bl] >= problem.lower[bl], x[bu] <= problem.upper[bu]]
    for group in problem.cones():
        cons += group.cvxpy(x)
    return cons


class CvxpySubproblem:
    """The subproblem as a CVXPY problem, built once and re-solved with new parameter values
    (disciplined parametrized programming). The Jacobian is a sparse parameter on the fixed
    sparsity pattern of the nonlinear rows; the constant terms, the trust region and the
    penalty weight are parameters too. The compile grows faster than N: 1.5 s at 21 knots,
    5.0 s at 41 and 20.7 s at 81 (``benchmarks/littledog_gaits.py``)."""

    def __init__(self, problem: Transcription, ineq: np.ndarray, pattern: FixedPattern, cost_scale: float,
                 curvature: LagrangianCurvature | None = None):
        self.problem, self.cost_scale, self._curvature = problem, cost_scale, curvature or None
        self.y = np.zeros(ineq.size)        # the rows' multipliers at the last solve (.curvature)
        n = problem.n
        prow, pcol = pattern.rows, pattern.cols
        self._parts = []
        x = self._x = cp.Variable(n)
        penalty = 0
        cons = []
        for rows_of_part, inequality in ((~ineq, False), (ineq, True)):
            if not rows_of_part.any():
                continue
            entries = np.flatnonzero(rows_of_part[prow])
            rank = np.cumsum(rows_of_part) - 1          # row index within the part
            size = int(rows_of_part.sum())
            index = (rank[prow[entries]], pcol[entries])
            jac = cp.Parameter((size, n), sparsity=index)
            const = cp.Parameter(size)
            slack = cp.Variable(size, nonneg=True)
            lin = const + jac @ x
            if inequality:      # its dual λ >= 0 multiplies -lin: the row's multiplier is -λ
                cons.append(lin >= -slack)
                penalty = penalty + cp.sum(slack)
            else:       # lin = slack - surplus: the Jacobian enters once (not in two rows)
                surplus = cp.Variable(size, nonneg=True)
                cons.append(lin == slack - surplus)
                penalty = penalty + cp.sum(slack) + cp.sum(surplus)
            self._parts.append((np.flatnonzero(rows_of_part), entries, index, jac, const, cons[-1],
                                -1.0 if inequality else 1.0))
        # Variables fixed by their bounds are equalities, the others' bounds are folded into the
        # trust region's box, linear equalities stay equalities, and an equality row's Jacobian
        # enters once (lin = slack - surplus). Measured on the walking trot's first subproblem:
        # 6,640 inequality rows with the Jacobian twice -> 1,141 equalities and 4,146
        # inequalities, Clarabel 0.109 -> 0.078 s (15 interior-point iterations).
        self._fixed = problem.lower == problem.upper
        self._free = ~self._fixed
        self._lo, self._hi = cp.Parameter(int(self._free.sum())), cp.Parameter(int(self._free.sum()))
        self._weight = cp.Parameter(nonneg=True)
        cons += [x[self._free] >= self._lo, x[self._free] <= self._hi] + convex_set(problem, x, bounds=False)
        if self._fixed.any():
            cons.append(x[self._fixed] == problem.lower[self._fixed])
        model_cost = 0.5 * cp.sum(cp.multiply(problem.cost_diag, cp.square(x))) + problem.cost_lin @ x
        if problem.acc_factor.shape[0]:
            # through its own variables, a = D x, whose squares CVXPY hands to Clarabel as a
            # diagonal quadratic (sum_squares(D @ x) became a cone that made every solve 5x slower)
            acc = cp.Variable(problem.acc_factor.shape[0])
            cons.append(acc == problem.acc_factor @ x)
            model_cost = model_cost + 0.5 * cp.sum(cp.square(acc))
        # function cost terms, linearized at x̄: g · x + c
        self._lin_f, self._const_f = cp.Parameter(n), cp.Parameter()
        model_cost = model_cost + self._lin_f @ x + self._const_f
        self._model_cost = (model_cost + problem.cost_const) / cost_scale
        if self._curvature is not None:
            self._model_cost = self._model_cost + self._factor_model(cons)
        self._penalty = penalty
        self._prob = cp.Problem(cp.Minimize(self._model_cost + self._weight * penalty), cons)

    def _factor_model(self, cons: list):
        """½ |w|² with w = L (x - x̄) (its rows appended to cons), for the curvature's factor L."""
        size = self._curvature.size
        self._factor_index = self._curvature.triplets()
        self._factor = cp.Parameter((size, self.problem.n), sparsity=self._factor_index)
        self._factor_at = cp.Parameter(size)
        w = cp.Variable(size)
        cons.append(self._factor @ self._x - w == self._factor_at)
        return 0.5 * cp.sum_squares(w)

    def step(self, x_bar, c_bar, jac: sp.csr_matrix, radius, weight):
        """As :meth:`SCP.step`."""
        for rows, entries, index, param, const, _, _ in self._parts:
            param.value_sparse = sp.coo_array((jac.data[entries], index), shape=param.shape)
            const.value = c_bar[rows] - jac[rows] @ x_bar
        if self._curvature is not None:
            values = self._curvature.factor(x_bar, self.y)
            self._factor.value_sparse = sp.coo_array((values, self._factor_index), shape=self._factor.shape)
            self._factor_at.value = self._curvature.times(values, x_bar)
        free, problem = self._free, self.problem
        self._lo.value = np.maximum(x_bar - radius, problem.lower)[free]
        self._hi.value = np.minimum(x_bar + radius, problem.upper)[free]
        self._weight.value = weight
        self._lin_f.value, self._const_f.value = problem.costs.linearized_functions(x_bar)
        try:
            with warnings.catch_warnings():     # CVXPY reads its own sparse parameters densely
                warnings.simplefilter("ignore", RuntimeWarning)
                self._prob.solve(solver=cp.CLARABEL)
        except cp.error.SolverError:
            return None
        if self._prob.status not in ("optimal", "optimal_inaccurate"):
            return None
        if self._curvature is not None:
            for rows, *_, constraint, sign in self._parts:
                self.y[rows] = sign * constraint.dual_value
        penalty = float(self._penalty.value)
        return np.asarray(self._x.value), float(self._model_cost.value) + weight * penalty, penalty


# Where SCP stops short of feasibility (its trust region collapsed, or the l1 violation stalled),
# it starts again from that point with the initial trust radius and penalty weight, at most this
# many times (within max_iterations). Measured on the Atlas running half stride at N = 40: the
# trust region collapsed after 215 iterations, 3.5e-3 off in the angular-momentum integration
# with the penalty weight at its 1e5 cap; started again from there, SCP converged in 35
# iterations (58 s). The half stride with the arms forward (atlas_running.POSTURES) stalled
# after 166 iterations, 1.4e-3 off in the same rows; started again, it converged in 47.
RESTARTS = 2
COLLAPSED = "trust region collapsed"
STALLED = "stopped: likely infeasible"


def solve_scp(problem: Transcription, x0, max_iterations: int = 300, tolerance: float = 1e-6,
              optimality: float = 1e-4, trust_radius: float = 0.2, penalty: float = 10.0,
              max_penalty: float = 1e5, second_order: bool = True, verbose: bool = False,
              callback=None, should_stop=None, statement: str = "clarabel",
              restarts: int = RESTARTS, curvature: bool = False) -> TrajOptResult:
    """Solve the transcription from x0 by sequential convex programming (module docstring).

    Stops when every constraint set is within ``tolerance`` and an accepted step changed the
    (scaled) merit by less than ``optimality`` relative to its value (converged); when the
    l1 violation has stopped falling far from feasibility (a likely infeasible problem, see
    :func:`_stalled_infeasible`) or the trust region collapses, for the ``restarts`` + 1-th
    time (before that, SCP goes on from the same point with ``trust_radius`` and ``penalty``
    again, RESTARTS); or at ``max_iterations`` (all runs together). ``callback`` receives
    each iteration's history entry (``restarted`` is True on the iteration after which SCP
    started again); ``should_stop()`` is asked once per iteration (Ctrl-C,
    :mod:`.interrupt`). ``statement``: how the convex subproblem is handed to Clarabel,
    "clarabel" (matrices, default) or "cvxpy" (:class:`SCP`). ``curvature``: the subproblem
    carries the positive part of the constraints' curvature where a set gives it, with the
    previous subproblem's multipliers (:mod:`.curvature`)."""
    if isinstance(restarts, bool) or int(restarts) != restarts or restarts < 0:
        raise SolverError(f"restarts must be an integer >= 0, got {restarts!r}")
    start = time.perf_counter()
    x = clipped_start(problem, x0)
    scp = SCP(problem, x, statement, curvature)
    x = scp.project(x)
    scale = trust_scale(problem)
    radius, weight = trust_radius, penalty
    history = []
    message = "iteration limit reached"
    nl = problem.nonlinear(x)          # values and Jacobian at the current iterate
    jac = scp.jacobian(nl)
    worst = max(problem.violation(x, nl).values())
    since, restarts_left = 0, int(restarts)     # where the present run's history starts
    for it in range(1, max_iterations + 1):
        if should_stop is not None and should_stop():
            message = "interrupted"
            break
        viol0 = scp.l1_violation(nl[0])
        merit0 = scp.cost(x) + weight * viol0
        trial = _trial_step(scp, x, nl, jac, radius * scale, weight, merit0, second_order)
        accepted = corrected = inside = False
        step = 0.0
        if trial is not None:
            x_new, nl_new, actual, ratio, predicted, lin_viol, inside, corrected = trial
            accepted = predicted > 1e-15 and ratio > 0.1
            step = float(np.max(np.abs(x_new - x) / scale))
            if accepted:
                x, nl = x_new, nl_new
                jac = scp.jacobian(nl)
                worst = max(problem.violation(x, nl).values())
                if ratio > 0.25:
                    radius = min(GROW * radius, 10.0)
            else:
                radius *= SHRINK_NEG if ratio < 0 else SHRINK
            # Raise weight only when the model could have gone further but preferred cost to
            # feasibility: the step did not reach the trust region and left violation.
            stalled = (len(history) >= 10 and viol0 > tolerance
                       and viol0 > 0.9 * history[-10]["l1_violation"] and weight == history[-10]["penalty"])
            if (lin_viol > tolerance and inside) or stalled:
                weight = min(weight * 3.0, max_penalty)
        else:
            radius *= 0.5
        history.append({"iteration": it, "cost": problem.cost(x), "violation": worst, "trust_radius": radius,
                        "step": step, "inside": inside, "accepted": accepted, "corrected": corrected,
                        "penalty": weight,
                        "l1_violation": viol0, "restarted": False})
        converged = worst <= tolerance and accepted and abs(actual) <= optimality * (1 + abs(merit0))
        stop = "converged" if converged else _stop_reason(history[since:], radius)
        if stop.startswith((COLLAPSED, STALLED)) and restarts_left:
            restarts_left -= 1
            radius, weight, since, stop = trust_radius, penalty, len(history), ""
            history[-1]["restarted"] = True
        _report(history[-1], callback, verbose)
        if stop:
            message = stop
            break
    return TrajOptResult.finished(problem, x, tolerance, start, len(history), message, history,
                                  converged=message == "converged", nonlinear=nl)


def _report(entry: dict, callback, verbose: bool) -> None:
    """Hand an iteration's history entry to the callback, and print it when verbose."""
    if callback is not None:
        callback(entry)
    if verbose:
        verdict = "accepted" if entry["accepted"] else "rejected"
        verdict += " (corrected)" if entry["corrected"] else ""
        verdict += ", stopped short: started again" if entry["restarted"] else ""
        print(f"{entry['iteration']:4d}  cost {entry['cost']:11.5g}  violation {entry['violation']:9.2e}  "
              f"trust {entry['trust_radius']:8.2e}  penalty {entry['penalty']:8.2g}  {verdict}", flush=True)


def _stop_reason(history: list[dict], radius: float) -> str:
    """Why SCP stops short of convergence after this iteration ("" to go on)."""
    if radius < 1e-8:
        return COLLAPSED
    if _stalled_infeasible(history):
        return (f"{STALLED}, the l1 violation fell by less than {100 * STALL_DECREASE:g} % "
                f"in {STALL_WINDOW} accepted steps (now {history[-1]['l1_violation']:.2e})")
    return ""


def _trial_step(scp: SCP, x, nl, jac, radius, weight, merit0, second_order: bool):
    """The subproblem's step from x, judged by the merit: (x_new, its nonlinear rows, actual
    and predicted merit decrease and their ratio, the linearized violation, whether the step
    stayed inside the trust region, whether it was corrected), or None when the subproblem
    failed. A step whose ratio is 0.1 or less gets one second-order correction (Fletcher):
    the same subproblem with the constant term c(x_new) - J (x_new - x), which pulls a step
    that the constraints' curvature pushed off them back on, before the step is judged."""
    problem = scp.problem
    out = scp.step(x, nl[0], jac, radius, weight)
    if out is None:
        return None
    x_new, model, lin_viol = out
    # the step stopped short of the trust region: the model chose it freely
    inside = float(np.max(np.abs(x_new - x) / radius)) < 0.99
    predicted = merit0 - model
    nl_new = problem.nonlinear(x_new)
    actual = merit0 - (scp.cost(x_new) + weight * scp.l1_violation(nl_new[0]))
    ratio = actual / predicted if predicted > 1e-15 else 0.0
    corrected = False
    if second_order and predicted > 1e-15 and ratio <= 0.1:
        out_soc = scp.step(x, nl_new[0] - jac @ (x_new - x), jac, radius, weight)
        if out_soc is not None:
            nl_soc = problem.nonlinear(out_soc[0])
            actual_soc = merit0 - (scp.cost(out_soc[0]) + weight * scp.l1_violation(nl_soc[0]))
            if actual_soc / predicted > 0.1:
                x_new, nl_new, actual, ratio = out_soc[0], nl_soc, actual_soc, actual_soc / predicted
                corrected = True
    return x_new, nl_new, actual, ratio, predicted, lin_viol, inside, corrected


# An infeasible problem: the l1 violation stops falling far from feasibility. Measured on the
# walking trot with a stride 10x too long for its time: the l1 violation stays at 1.00 +- 0.03
# from iteration 20 on (the largest set 0.6-0.9), and this rule stops it at iteration 44 (it
# ran to 147 iterations and a collapsed trust region before). On the four feasible gaits,
# while their largest violation was above 1e-3, the l1 violation fell over every window of 15
# iterations by at least 36 % (running trot; 99 % on the others).
STALL_WINDOW = 15       # iterations
STALL_DECREASE = 0.01   # the l1 violation falls by less than this fraction over the window
STALL_FLOOR = 1e-3      # ... while the largest violation stays above this


def _stalled_infeasible(history) -> bool:
    """True when, over the last STALL_WINDOW accepted steps, the l1 violation fell by less
    than STALL_DECREASE while the largest violation stayed above STALL_FLOOR: the l1 merit is
    then stationary at a point far from feasibility. Rejected steps do not count: while the
    trust region shrinks to the size at which the model holds, nothing moves (measured on the
    Atlas doorway's continuation: 15 rejections in a row from a radius of 0.2 to 1e-3, after
    which the stage converged; counted, they stopped it as infeasible)."""
    accepted = [e for e in history if e["accepted"]]
    if len(accepted) < STALL_WINDOW:
        return False
    window = accepted[-STALL_WINDOW:]
    if any(e["violation"] <= STALL_FLOOR for e in window):
        return False
    return window[-1]["l1_violation"] > (1 - STALL_DECREASE) * window[0]["l1_violation"]
