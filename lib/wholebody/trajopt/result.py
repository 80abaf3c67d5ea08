"""What every trajectory solver returns."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np


@dataclass
class TrajOptResult:
    """What every trajectory solver returns: success (every constraint set within the
    tolerance: a feasible plan), converged (the solver's own optimality test passed too:
    success with "iteration limit reached" is a feasible plan that may not be optimal), the
    solution, iterations, wall time, cost (and per term), the violation per constraint set, a
    message, and the iteration history (per iteration: cost and largest violation, and the
    solver's own measures: SCP's trust radius, its trial step (``step``: the largest |dx| over
    the variable's trust scale; ``inside``: the subproblem's step stopped short of the trust
    region), acceptance, second-order correction and penalty; IPOPT's dual
    infeasibility, barrier parameter and step length). ``interrupted``: stopped by Ctrl-C (or
    a kernel interrupt), x is then the last accepted iterate."""

    success: bool
    x: np.ndarray
    iterations: int
    time_s: float
    cost: float
    violation: dict[str, float]
    message: str
    history: list[dict] = field(default_factory=list)
    cost_terms: dict[str, float] = field(default_factory=dict)     # filled in by trajopt.solve
    converged: bool = False
    interrupted: bool = False

    def status(self) -> str:
        """One phrase that keeps feasibility and optimality apart."""
        if self.interrupted:
            return "interrupted, " + ("feasible" if self.success else "not feasible")
        if self.converged and self.success:
            return "converged (feasible and optimal)"
        return "feasible, not converged" if self.success else "did not converge (not feasible)"

    @classmethod
    def finished(cls, problem, x, tolerance: float, started: float, iterations: int, message: str,
                 history: list, converged: bool, nonlinear=None) -> TrajOptResult:
        """The shared finish of every solver: the violation of each constraint set recomputed
        at x in the problem's own units, success when the largest is within ``tolerance``,
        the wall time since ``started`` (``time.perf_counter()``) and the cost."""
        viol = problem.violation(x, nonlinear)
        return cls(max(viol.values()) <= tolerance, x, iterations, time.perf_counter() - started,
                   problem.cost(x), viol, message, history, converged=converged)

    @property
    def max_violation(self) -> float:
        return max(self.violation.values())


def clipped_start(problem, x0) -> np.ndarray:
    """The shared start of every solver: x0 as floats, clipped into the variable bounds."""
    return np.clip(np.asarray(x0, float), problem.lower, problem.upper)
