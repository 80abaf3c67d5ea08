"""The constraint interface shared by inverse kinematics and trajectory optimization.

A constraint depends on the configurations at ``num_knots`` knots (1 for a single-time
constraint, more for a multi-knot one such as "the right foot stays put between t1 and t2")
and possibly on auxiliary variables it owns (e.g. the support weights of quasi-static
balance). It has values g, bounds ``lower <= g <= upper`` and analytic Jacobians:

    g, jac_q, jac_aux = c.evaluate(qs, aux)

with ``qs`` the configurations of its knots, ``jac_q[k]`` of shape (size, nq) the Jacobian with
respect to the raw coordinates of knot k, and ``jac_aux`` of shape (size, num_aux).
Subclasses implement :meth:`_tangent` (Jacobians along q ⊕ δ, like every
:mod:`wholebody.kinematics` Jacobian); the base class converts them with ``tangent_map``.

Units: each constraint states the units of its values in ``units``; a violation is measured
in those units (metres for positions, cosines for cones, ...).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .. import kinematics as K
from ..errors import DimensionError, NonFiniteError, WholeBodyError
from ..robot import Robot


class ConstraintError(WholeBodyError, ValueError):
    """A constraint built with invalid parameters (names the parameter and the valid range)."""


def finite_vector(x, size: int, what: str) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if arr.shape != (size,):
        raise DimensionError(f"{what} has shape {arr.shape}, expected ({size},)")
    if np.any(np.isnan(arr)):
        raise NonFiniteError(f"{what} contains NaN: {arr.tolist()}")
    return arr


class Constraint:
    """Base class. Subclasses set ``robot``, ``name``, ``size``, ``lower``, ``upper`` and
    implement ``_tangent``."""

    num_knots: int = 1
    num_aux: int = 0
    units: str = ""

    def __init__(self, robot: Robot, name: str, lower, upper):
        self.robot = robot
        self.name = name
        self.lower = np.asarray(lower, dtype=float).reshape(-1)
        self.upper = np.asarray(upper, dtype=float).reshape(-1)
        self.size = self.lower.size

    # auxiliary variables (none by default)
    def aux_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros(0), np.zeros(0)

    def aux_initial(self) -> np.ndarray:
        return np.zeros(self.num_aux)

    def _check_qs(self, qs) -> list[np.ndarray]:
        if isinstance(qs, np.ndarray) and qs.ndim == 1:
            qs = [qs]
        qs = list(qs)
        if len(qs) != self.num_knots:
            raise DimensionError(f"constraint {self.name!r} takes the configurations of {self.num_knots} "
                                 f"knot(s), got {len(qs)}")
        return [self.robot.check_configuration(q, f"q (constraint {self.name!r})") for q in qs]

    def _tangent(self, qs: list[np.ndarray], aux: np.ndarray):
        """Return (g (size,), [J_k (size, nv) along tangent perturbations], J_aux (size, num_aux))."""
        raise NotImplementedError

    def evaluate(self, qs: Sequence[np.ndarray] | np.ndarray, aux=None):
        """Values and Jacobians with respect to each knot's raw coordinates q (and aux)."""
        qs = self._check_qs(qs)
        aux = np.zeros(0) if aux is None else np.asarray(aux, dtype=float)
        if aux.shape != (self.num_aux,):
            raise DimensionError(f"constraint {self.name!r} has {self.num_aux} auxiliary variables, "
                                 f"got {aux.shape}")
        g, jacs, jac_aux = self._tangent(qs, aux)
        jacs = [j @ K.tangent_map(self.robot, q) for j, q in zip(jacs, qs, strict=True)]
        return np.asarray(g, float), jacs, np.asarray(jac_aux, float).reshape(self.size, self.num_aux)

    def values(self, qs, aux=None) -> np.ndarray:
        return self.evaluate(qs, aux)[0]

    def violation(self, g) -> float:
        """Largest bound violation of values g (0 when satisfied)."""
        g = np.asarray(g, float)
        if g.size == 0:
            return 0.0
        return float(max(0.0, np.max(self.lower - g), np.max(g - self.upper)))

    def measured_violation(self, qs, aux=None) -> tuple[float, str]:
        """(violation, units) in the quantity the user asked for: by default the bound
        violation of the values, in ``units``; a constraint whose values are a surrogate
        (the collision penalty) reports the physical quantity instead (metres)."""
        return self.violation(self.values(qs, aux)), self.units

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, size={self.size}, knots={self.num_knots})"


class SingleKnotConstraint(Constraint):
    """A constraint on one configuration; subclasses implement ``_single(q) -> (g, J)``."""

    def _tangent(self, qs, aux):
        g, jac = self._single(qs[0])
        return g, [jac], np.zeros((self.size, 0))

    def _single(self, q: np.ndarray):
        raise NotImplementedError

    def evaluate_many(self, qs):
        """Values (K, size) and Jacobians (K, size, nq) with respect to the raw coordinates at
        each of the configurations qs (K, nq) (the knots of a trajectory); subclasses may
        compute them together."""
        out = [self.evaluate(q) for q in qs]
        return (np.array([g for g, _, _ in out]).reshape(len(out), self.size),
                np.array([j[0] for _, j, _ in out]).reshape(len(out), self.size, self.robot.nq))
