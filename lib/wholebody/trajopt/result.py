"""What every trajectory solver returns."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class TrajOptResult:
    """What every trajectory solver returns: success (every constraint set within the
    tolerance), the solution, iterations, wall time, cost (and per term), the violation per
    constraint set, a message, and the iteration history (per iteration: cost and largest violation, and the
    solver's own measures: SCP's trust radius, acceptance, second-order correction and
    penalty; IPOPT's dual infeasibility, barrier parameter and step length)."""

    success: bool
    x: np.ndarray
    iterations: int
    time_s: float
    cost: float
    violation: dict[str, float]
    message: str
    history: list[dict] = field(default_factory=list)
    cost_terms: dict[str, float] = field(default_factory=dict)     # filled in by trajopt.solve

    @property
    def max_violation(self) -> float:
        return max(self.violation.values())
