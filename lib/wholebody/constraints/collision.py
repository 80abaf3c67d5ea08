"""Collision avoidance as one constraint: sum over pairs of gamma((d - d_min)/scale) <= 0."""

from __future__ import annotations

import numpy as np

from ..collision import CollisionModel, gamma
from .base import ConstraintError, SingleKnotConstraint


class MinDistance(SingleKnotConstraint):
    """Every collision pair of ``model`` at least ``d_min`` [m] apart, as ONE constraint on
    the smooth penalty P(q) = sum gamma((d - d_min)/scale) (see :mod:`wholebody.collision`):
    P(q) <= 0, and P >= 0 always, so it holds exactly when all pairs are far enough.
    Units: the penalty is dimensionless; :meth:`min_distance` and :meth:`measured_violation`
    report metres, and success is judged in metres (distance >= d_min - tolerance): the hinge
    is so flat near zero that a penalty within a solver's tolerance of 1e-6 still allows a pair
    up to :meth:`blind_band` (0.85 mm at the default scale of 1 cm) inside d_min."""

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

    @classmethod
    def self_collision(cls, robot, d_min: float = 0.0) -> MinDistance:
        """The robot's bodies against each other (but its model's neighbours), ``d_min`` apart."""
        return cls(CollisionModel(robot), d_min, name="self-collision")

    def _single(self, q):
        value, grad = self.model.penalty(q, self.d_min, self.scale, jacobian=True)
        return np.array([value]), grad[None, :]

    def evaluate_many(self, qs):
        """As :meth:`evaluate` at each configuration, asking DART only where a pair's bounding
        volumes come within :attr:`query_distance` (elsewhere the rows are :meth:`_far_rows`,
        with a zero gradient: for the penalty, 0)."""
        qs = np.asarray(qs, float)
        g = np.tile(self._far_rows(), (len(qs), 1))
        jac = np.zeros((len(qs), self.size, self.robot.nq))
        for k in np.flatnonzero(self.model.near(qs, self.query_distance)):
            value, jacs, _ = self.evaluate(qs[k])
            g[k], jac[k] = value, jacs[0]
        return g, jac

    @property
    def query_distance(self) -> float:
        """[m] pairs farther apart than this do not change the rows: d_min for the penalty."""
        return self.d_min

    def _far_rows(self) -> np.ndarray:
        """The rows where no pair comes within :attr:`query_distance`."""
        return np.zeros(self.size)

    def min_distance(self, q) -> float:
        return self.model.min_distance(q)

    def measured_violation(self, qs, aux=None) -> tuple[float, str]:
        """(max(0, d_min - smallest pair distance), "m"): only the pairs whose bounding volumes
        come within d_min can be closer than d_min, so only those are asked of DART."""
        q = self._check_qs(qs)[0]
        return max(0.0, self.d_min - self.model.min_distance(q, within=self.d_min)), "m"

    def shortfall_many(self, qs) -> float:
        """The largest :meth:`measured_violation` [m] over the configurations qs (K, nq),
        asking DART only where a pair's bounding volumes come within d_min (elsewhere every
        pair is at least d_min apart)."""
        qs = np.asarray(qs, float)
        near = np.flatnonzero(self.model.near(qs, self.d_min))
        return max((self.measured_violation([qs[k]])[0] for k in near), default=0.0)

    @property
    def penalty_scale(self) -> float:
        return max(self.d_min, 0.01) if self.scale is None else self.scale

    def blind_band(self, tolerance: float = 1e-6) -> float:
        """The largest shortfall below d_min [m] of one pair whose penalty is still within
        ``tolerance``: scale * |x| with gamma(x) = tolerance."""
        lo, hi = -10.0, -1e-12          # gamma is decreasing in x on x < 0
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if gamma(np.array([mid]))[0] > tolerance else (lo, mid)
        return float(-hi * self.penalty_scale)

    def with_margin(self, margin: float) -> MinDistance:
        """The same constraint with d_min raised by ``margin`` [m] (same penalty scale): a
        penalty within tolerance then implies every pair at least d_min + margin - band."""
        return MinDistance(self.model, self.d_min + margin, self.penalty_scale, name=self.name)


class NearestDistances(MinDistance):
    """Every collision pair of ``model`` at least ``d_min`` [m] apart, as ``slots`` rows in
    metres: the ``slots`` smallest pair distances, each capped at d_min + ``reach``,
    d_(1) <= ... <= d_(slots), each >= d_min.

    The same set as :class:`MinDistance` (when no more than ``slots`` pairs come within
    d_min + reach), stated for a solver that linearizes its rows. The hinge penalty of
    MinDistance is flat where the constraint becomes active, so its linearization says nothing
    about which way a pair must move; here each active row is one pair's distance with its
    gradient n^T (J_1(p1) - J_2(p2)), the linearization sequential convex programming uses
    for collisions (TrajOpt, Schulman et al. 2014). The sorted, capped distances are continuous
    in q; each row's slope changes where two pairs swap rank or a pair crosses the cap, and a
    pair beyond the cap has no row until it comes within ``reach`` of d_min. Judged, like
    MinDistance, by the smallest distance over all pairs.

    With ``corners``, a pair of a robot box or capsule with a world shape also has a row for
    each of the robot shape's corners within reach (:meth:`~wholebody.collision.
    CollisionModel.corner_distances`): where a face of the shape lies parallel to the world
    shape's (a hand flat above the ground), the pair's distance has a kink that a linearization
    cannot follow, and the corners' distances, smooth, state the same constraint there. Robot
    pairs keep one row each (none was found at a kink; docs/problems.md)."""

    units = "m"

    def __init__(self, model: CollisionModel, d_min: float, slots: int = 8, reach: float = 0.05,
                 name="collision avoidance", corners: bool = False):
        if isinstance(slots, bool) or int(slots) != slots or slots < 1:
            raise ConstraintError(f"slots must be an integer >= 1, got {slots!r}")
        if not (np.isfinite(reach) and reach > 0):
            raise ConstraintError(f"reach must be a finite distance > 0 m, got {reach}")
        super().__init__(model, d_min, name=name)
        self.slots, self.reach, self.corners = int(slots), float(reach), bool(corners)
        self.lower, self.upper = np.full(self.slots, self.d_min), np.full(self.slots, np.inf)
        self.size = self.slots

    @property
    def cap(self) -> float:
        return self.d_min + self.reach

    @property
    def query_distance(self) -> float:
        return self.cap

    def _far_rows(self) -> np.ndarray:
        return np.full(self.slots, self.cap)

    def _single(self, q):
        g = self._far_rows()
        jac = np.zeros((self.slots, self.robot.nv))
        pairs = [p for p in self.model.distances(q, within=self.cap) if p.distance < self.cap]
        # A world pair keeps its own row beside its corners': where its nearest feature is no
        # corner of the robot's shape (a wall's edge along a hand) only that row states it, and
        # leaving it out where a corner is as near makes the l1 violation jump where it comes
        # back (measured on the doorway: the model off by 1.3e-4 after a step of 1e-4; 4.8e-5).
        if self.corners:
            pairs += [c for p in pairs if p.body2 is None
                      for c in self.model.corner_distances(p, within=self.cap)]
        pairs.sort(key=lambda p: p.distance)
        for s, p in enumerate(pairs[:self.slots]):
            g[s], jac[s] = p.distance, self.model.distance_gradient(p)
        return g, jac

    def blind_band(self, tolerance: float = 1e-6) -> float:
        """0: a row within ``tolerance`` of d_min is a pair within ``tolerance`` metres of it."""
        return 0.0

    def with_margin(self, margin: float) -> NearestDistances:
        if margin == 0:
            return self
        return NearestDistances(self.model, self.d_min + margin, self.slots, self.reach, name=self.name,
                                corners=self.corners)
