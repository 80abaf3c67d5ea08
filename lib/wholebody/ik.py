"""Inverse kinematics: a posture cost subject to kinematic constraints, solved by SciPy's SLSQP
with analytic gradients.

    ik = InverseKinematics(robot, [PointInBox(...), Gaze(...), MinDistance(...)])
    result = ik.solve(q_seed)
    print(result.table())          # one row per constraint: its largest violation

The problem is

    minimize    1/2 (q - q_nom)^T W (q - q_nom)
    subject to  lower_c <= g_c(q, aux_c) <= upper_c   for every constraint c
                joint limits, bounds of the auxiliary variables

``success`` means a valid posture: every constraint (and the joint limits) holds within
``tolerance`` in its own units, checked afresh at the returned q; a result never claims success
otherwise. ``converged`` says whether SLSQP also declared the posture cost optimal (it may stop
at its iteration limit on a feasible point, e.g. when collision pairs switch near the margin).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize

from . import kinematics as K
from .constraints.base import Constraint, ConstraintError
from .constraints.collision import MinDistance
from .robot import Robot


@dataclass(frozen=True)
class ViolationRow:
    name: str
    units: str
    violation: float
    tolerance: float
    note: str = ""

    @property
    def satisfied(self) -> bool:
        return self.violation <= self.tolerance


@dataclass
class IKResult:
    """What a solve returns: the configuration, the solver's account, and the violations."""

    success: bool
    q: np.ndarray
    cost: float
    converged: bool
    iterations: int
    time_s: float
    message: str
    violations: list[ViolationRow] = field(default_factory=list)
    attempts: int = 1
    aux: np.ndarray = field(default_factory=lambda: np.zeros(0))
    auxes: dict = field(default_factory=dict)       # {constraint: its auxiliary variables}

    def aux_of(self, constraint) -> np.ndarray:
        """The auxiliary variables of ``constraint`` at the solution."""
        return self.auxes[constraint]

    @property
    def max_violation(self) -> float:
        return max((r.violation for r in self.violations), default=0.0)

    def violated(self) -> list[str]:
        """Names of the constraints that do not hold within their tolerance."""
        return [r.name for r in self.violations if not r.satisfied]

    def table(self) -> str:
        """The violation table, one row per constraint."""
        width = max([len(r.name) for r in self.violations] + [10])
        lines = [f"{'constraint':{width}s}  {'max violation':>13s}  {'units':7s}  ok   note",
                 "-" * (width + 40)]
        for r in self.violations:
            lines.append(f"{r.name:{width}s}  {r.violation:13.2e}  {r.units:7s}  "
                         f"{'yes' if r.satisfied else 'NO ':3s}  {r.note}")
        status = ("success" if self.converged else "success (feasible)") if self.success else "FAILED"
        lines.append(f"{status}: {self.iterations} iterations, {self.time_s:.3f} s, cost {self.cost:.4g}"
                     f" ({self.message})")
        return "\n".join(lines)


class InverseKinematics:
    """Build once, solve from any seed.

    Args:
        robot: the robot.
        constraints: single-knot constraints (multi-knot ones belong to trajectory problems).
        q_nominal: the posture the cost pulls toward (default: the robot's nominal posture).
        posture_weight: diagonal of W, (nq,), or a scalar: that weight on the joints and on the
            base orientation (rotation vector), none on the base position.
        joint_limits: keep q within the robot's joint limits (as variable bounds).
        tolerance: a constraint holds when its violation is at most this, in its own units.
        extra_cost: a cost added to the posture cost, ``fun(q, auxes) -> (value, gradient in
            q (nq,), {constraint: gradient in its auxiliary variables})`` with ``auxes``
            {constraint: its auxiliary variables} (:mod:`wholebody.statics`: the joint torques).
    """

    def __init__(self, robot: Robot, constraints: list[Constraint], q_nominal=None, posture_weight=1.0,
                 joint_limits: bool = True, tolerance: float = 1e-6, extra_cost=None):
        self.robot = robot
        self.constraints = list(constraints)
        for c in self.constraints:
            if c.num_knots != 1:
                raise ConstraintError(f"constraint {c.name!r} spans {c.num_knots} knots; inverse kinematics "
                                      f"takes single-knot constraints")
            if c.robot is not robot:
                raise ConstraintError(f"constraint {c.name!r} was built for robot {c.robot.name!r}, not this "
                                      f"{robot.name!r} instance")
        self.q_nominal = robot.nominal_posture() if q_nominal is None else robot.check_configuration(
            q_nominal, "q_nominal")
        weight = np.asarray(posture_weight, dtype=float)
        if weight.ndim == 0:
            weight = np.full(robot.nq, float(weight))
            if robot.has_floating_base:
                weight[3:6] = 0.0
        self.weight = robot.check_configuration(weight, "posture_weight")
        if np.any(self.weight < 0):
            raise ConstraintError("posture weights must be >= 0")
        self.joint_limits = joint_limits
        self.tolerance = float(tolerance)
        self.band = 0.1 * self.tolerance
        self.extra_cost = extra_cost
        offsets = np.cumsum([robot.nq] + [c.num_aux for c in self.constraints])
        self._aux_slices = [slice(a, b) for a, b in zip(offsets[:-1], offsets[1:], strict=True)]
        self.num_variables = int(offsets[-1])
        lo = robot.position_lower.copy() if joint_limits else np.full(robot.nq, -np.inf)
        hi = robot.position_upper.copy() if joint_limits else np.full(robot.nq, np.inf)
        for c in self.constraints:
            a_lo, a_hi = c.aux_bounds()
            lo, hi = np.r_[lo, a_lo], np.r_[hi, a_hi]
        self.lower, self.upper = lo, hi
        self._cache_x = None
        self._cache = None

    def aux_slice(self, constraint) -> slice:
        """Where the auxiliary variables of ``constraint`` sit in the solver's variables (and in
        ``lower`` and ``upper``)."""
        for c, sl in zip(self.constraints, self._aux_slices, strict=True):
            if c is constraint:
                return sl
        raise ConstraintError(f"constraint {constraint!r} is not in this problem")

    # --------------------------------------------------------------------- evaluation
    def _split(self, x):
        return x[:self.robot.nq], [x[s] for s in self._aux_slices]

    def _evaluate(self, x):
        if self._cache_x is not None and np.array_equal(x, self._cache_x):
            return self._cache
        q, auxes = self._split(x)
        eq_v, eq_j, in_v, in_j = [], [], [], []
        for c, aux, sl in zip(self.constraints, auxes, self._aux_slices, strict=True):
            g, (jq,), ja = c.evaluate([q], aux)
            jac = np.zeros((c.size, self.num_variables))
            jac[:, :self.robot.nq] = jq
            jac[:, sl] = ja
            # Equalities become a band of half-width `band` (two inequalities): several points of
            # one rigid foot pinned to z = 0 give linearly dependent equality rows, which make
            # SLSQP's least-squares subproblem singular; dependent inequalities do not.
            eq = (c.lower == c.upper) & np.isfinite(c.lower)
            lo = np.isfinite(c.lower)
            hi = np.isfinite(c.upper)
            widen = np.where(eq, self.band, 0.0)
            in_v += [g[lo] - c.lower[lo] + widen[lo], c.upper[hi] + widen[hi] - g[hi]]
            in_j += [jac[lo], -jac[hi]]
        self._cache_x = x.copy()
        n = self.num_variables
        self._cache = (np.concatenate(eq_v) if eq_v else np.zeros(0),
                       np.vstack(eq_j) if eq_j else np.zeros((0, n)),
                       np.concatenate(in_v) if in_v else np.zeros(0),
                       np.vstack(in_j) if in_j else np.zeros((0, n)))
        return self._cache

    def cost(self, q) -> float:
        d = q - self.q_nominal
        return 0.5 * float(d @ (self.weight * d))

    def _cost_and_grad(self, x):
        q = x[:self.robot.nq]
        grad = np.zeros_like(x)
        grad[:self.robot.nq] = self.weight * (q - self.q_nominal)
        value = self.cost(q)
        if self.extra_cost is not None:
            auxes = self._auxes(x)
            extra, grad_q, grad_aux = self.extra_cost(q, auxes)
            value += extra
            grad[:self.robot.nq] += grad_q
            for c, sl in zip(self.constraints, self._aux_slices, strict=True):
                if c in grad_aux:
                    grad[sl] += grad_aux[c]
        return value, grad

    def _auxes(self, x) -> dict:
        """{constraint: its auxiliary variables} of the constraints that have some."""
        return {c: x[sl] for c, sl in zip(self.constraints, self._aux_slices, strict=True) if c.num_aux}

    def violations(self, q, auxes=None) -> list[ViolationRow]:
        """One row per constraint, plus the joint limits, at configuration q."""
        q = self.robot.check_configuration(q)
        auxes = auxes if auxes is not None else [c.aux_initial() for c in self.constraints]
        rows = []
        for c, aux in zip(self.constraints, auxes, strict=True):
            viol, units = c.measured_violation([q], aux)
            if c.num_aux:
                a_lo, a_hi = c.aux_bounds()
                viol = max(viol, float(np.max(np.r_[a_lo - aux, aux - a_hi, 0.0])))
            note = f"min distance {c.min_distance(q):.4f} m" if hasattr(c, "min_distance") else ""
            rows.append(ViolationRow(c.name, units, viol, self.tolerance, note))
        if self.joint_limits:
            over = np.r_[self.robot.position_lower - q, q - self.robot.position_upper, 0.0]
            rows.append(ViolationRow("joint limits", "rad", float(np.max(over)), self.tolerance))
        return rows

    # --------------------------------------------------------------------------- solve
    def solve(self, q_seed=None, max_iterations: int = 300, restarts: int = 0, seed: int = 0,
              seed_spread: float = 0.5, staged: bool = True, aux_seeds=None) -> IKResult:
        """Solve from ``q_seed`` (default: the nominal posture) and ``aux_seeds`` ({constraint:
        its auxiliary variables}, default each constraint's ``aux_initial``). With ``restarts``
        > 0, a failed attempt is retried from random seeds (:func:`random_seed`, reproducible
        from ``seed``) until one succeeds; the best attempt is returned.

        ``staged``: when there is collision avoidance, each attempt first solves without it and
        then with every constraint from that posture (the collision penalty is flat far from
        contact and switches pairs near it, which makes a poor first linearization)."""
        rng = np.random.default_rng(seed)
        start = time.perf_counter()
        q0 = self.q_nominal if q_seed is None else self.robot.check_configuration(q_seed, "q_seed")
        best, total_iterations = None, 0
        for attempt in range(restarts + 1):
            if attempt > 0:
                q0 = random_seed(self.robot, rng, self.q_nominal, seed_spread)
            aux0 = dict(aux_seeds or {})
            deferred = [c for c in self.constraints if isinstance(c, MinDistance)] if staged else []
            if deferred:
                first = InverseKinematics(self.robot, [c for c in self.constraints if c not in deferred],
                                          self.q_nominal, self.weight, self.joint_limits, self.tolerance,
                                          self.extra_cost)
                warm = first._solve_once(q0, max_iterations, aux0)
                total_iterations += warm.iterations
                q0, aux0 = warm.q, warm.auxes
            result = self._solve_once(q0, max_iterations, aux0)
            total_iterations += result.iterations
            if self._only_distances_short(result):
                result = self._with_distance_margins()._solve_once(result.q, max_iterations, result.auxes)
                result.violations = self.violations(result.q, [result.auxes.get(c, c.aux_initial())
                                                               for c in self.constraints])   # the asked d_min
                result.success = all(r.satisfied for r in result.violations)
                result.message = (result.message.split("; violated")[0] + "; re-solved with d_min raised "
                                  "by the collision penalty's blind band, to meet d_min in metres")
                if not result.success:
                    result.message += "; violated: " + ", ".join(result.violated())
                total_iterations += result.iterations
            if best is None or (result.success, -result.max_violation) > (best.success, -best.max_violation):
                best = result
            if best.success:
                break
        best.attempts = attempt + 1
        best.iterations = total_iterations
        best.time_s = time.perf_counter() - start
        return best

    def _only_distances_short(self, result: IKResult) -> bool:
        """True when the only failed rows are minimum distances (in metres): the penalty held
        within tolerance, but its flat hinge let a pair a fraction of a millimetre inside d_min."""
        failed = set(result.violated())
        return bool(failed) and failed <= {c.name for c in self.constraints if isinstance(c, MinDistance)}

    def _with_distance_margins(self) -> InverseKinematics:
        """This problem with every MinDistance's d_min raised by its blind band (a penalty
        within tolerance then implies the asked d_min in metres)."""
        constraints = [c.with_margin(c.blind_band(self.tolerance)) if isinstance(c, MinDistance) else c
                       for c in self.constraints]
        return InverseKinematics(self.robot, constraints, self.q_nominal, self.weight, self.joint_limits,
                                 self.tolerance, self.extra_cost)

    def _solve_once(self, q0, max_iterations: int, aux0=None) -> IKResult:
        aux0 = aux0 or {}
        x0 = np.r_[np.clip(q0, self.lower[:self.robot.nq], self.upper[:self.robot.nq]),
                   *[np.asarray(aux0.get(c, c.aux_initial()), float) for c in self.constraints]]
        cons = [
            {"type": "eq", "fun": lambda x: self._evaluate(x)[0], "jac": lambda x: self._evaluate(x)[1]},
            {"type": "ineq", "fun": lambda x: self._evaluate(x)[2], "jac": lambda x: self._evaluate(x)[3]},
        ]
        cons = [c for c, size in zip(cons, (len(self._evaluate(x0)[0]), len(self._evaluate(x0)[2])),
                                     strict=True) if size]
        bounds = list(zip(np.where(np.isfinite(self.lower), self.lower, None),
                          np.where(np.isfinite(self.upper), self.upper, None), strict=True))
        start = time.perf_counter()
        res = minimize(self._cost_and_grad, x0, jac=True, method="SLSQP", bounds=bounds, constraints=cons,
                       options={"maxiter": max_iterations, "ftol": 1e-10})
        elapsed = time.perf_counter() - start
        q, auxes = self._split(res.x)
        rows = self.violations(q, auxes)
        ok = all(r.satisfied for r in rows)
        message = f"SLSQP: {res.message}"
        if not ok:
            message += "; violated: " + ", ".join(r.name for r in rows if not r.satisfied)
            if res.status in (4, 6):  # incompatible / singular subproblem
                message += (" (dependent equality constraints? e.g. several points of one rigid body "
                            "pinned in 3-D: pin its frame position and orientation instead)")
        return IKResult(ok, q.copy(), float(res.fun), bool(res.success), int(res.nit), elapsed, message, rows,
                        aux=np.concatenate(auxes) if auxes else np.zeros(0), auxes=self._auxes(res.x))


def random_seed(robot: Robot, rng: np.random.Generator, q_nominal, spread: float = 0.5) -> np.ndarray:
    """A random initial guess near ``q_nominal``: each joint moved by up to ``spread`` of its
    half range (within limits), the base shifted by up to 0.1 m and turned by up to 0.3 rad
    about the vertical."""
    q = np.array(q_nominal, dtype=float)
    start = robot.base_dofs
    lo, hi = robot.position_lower[start:], robot.position_upper[start:]
    half = np.where(np.isfinite(hi - lo), 0.5 * (hi - lo), np.pi)
    q[start:] = np.clip(q[start:] + spread * half * rng.uniform(-1, 1, size=half.size), lo, hi)
    if robot.has_floating_base:
        turn = np.zeros(robot.nv)
        turn[2] = rng.uniform(-0.3, 0.3)
        turn[3:5] = rng.uniform(-0.1, 0.1, size=2)
        q = K.integrate(robot, q, turn)
    return q
