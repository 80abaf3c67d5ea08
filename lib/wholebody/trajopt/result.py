"""What every trajectory solver returns."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class TrajOptResult:
    """What every trajectory solver returns: success (every constraint set within the
    tolerance: a feasible plan), converged (the solver's own optimality test passed too:
    success with "iteration limit reached" is a feasible plan that may not be optimal), the
    solution, iterations, wall time, cost (and per term), the violation per constraint set, a
    message, and the iteration history (per iteration: cost and largest violation, and the
    solver's own measures: SCP's trust radius, acceptance, second-order correction and
    penalty; IPOPT's dual infeasibility, barrier parameter and step length). ``interrupted``:
    stopped by Ctrl-C (or a kernel interrupt), x is then the last accepted iterate."""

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

    @property
    def max_violation(self) -> float:
        return max(self.violation.values())
