"""Collision avoidance as one constraint: sum over pairs of gamma((d - d_min)/scale) <= 0."""

from __future__ import annotations

import numpy as np

from ..collision import CollisionModel
from .base import ConstraintError, SingleKnotConstraint


class MinDistance(SingleKnotConstraint):
    """Every collision pair of ``model`` at least ``d_min`` [m] apart, as ONE constraint on
    the smooth penalty P(q) = sum gamma((d - d_min)/scale) (see :mod:`wholebody.collision`):
    P(q) <= 0, and P >= 0 always, so it holds exactly when all pairs are far enough.
    Units: the penalty is dimensionless; :meth:`min_distance` reports metres."""

    units = "penalty"

    def __init__(self, model: CollisionModel, d_min: float, scale: float | None = None,
                 name="collision avoidance"):
        d_min = float(d_min)
        if not np.isfinite(d_min) or d_min < 0:
            raise ConstraintError(f"minimum distance d_min must be a finite value >= 0 m, got {d_min}")
        if scale is not None and not scale > 0:
            raise ConstraintError(f"penalty scale must be > 0 m, got {scale}")
        self.model, self.d_min, self.scale = model, d_min, scale
        super().__init__(model.robot, name, [-np.inf], [0.0])

    def _single(self, q):
        value, grad = self.model.penalty(q, self.d_min, self.scale, jacobian=True)
        return np.array([value]), grad[None, :]

    def evaluate_many(self, qs):
        """As :meth:`evaluate` at each configuration, asking DART only where a pair's bounding
        volumes come within d_min (elsewhere the penalty and its gradient are 0)."""
        qs = np.asarray(qs, float)
        g = np.zeros((len(qs), 1))
        jac = np.zeros((len(qs), 1, self.robot.nq))
        for k in np.flatnonzero(self.model.near(qs, self.d_min)):
            value, jacs, _ = self.evaluate(qs[k])
            g[k], jac[k] = value, jacs[0]
        return g, jac

    def min_distance(self, q) -> float:
        return self.model.min_distance(q)
