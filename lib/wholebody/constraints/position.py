"""Where points are: in a box or a convex polytope (world or another body's frame), and
fixed over several knots."""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from .. import kinematics as K
from ..robot import Robot
from ..spatial import skew
from .base import Constraint, ConstraintError, SingleKnotConstraint, finite_vector


def point_and_jacobian(robot: Robot, q, frame: str, point, relative_to: str | None = None):
    """Position of ``point`` (in ``frame``) and its tangent Jacobian (3, nv), in world
    coordinates or in the coordinates of the frame ``relative_to``."""
    p = K.point_position(robot, q, frame, point)
    jac = K.point_jacobian(robot, q, frame, point)
    if relative_to is None:
        return p, jac
    pose = K.frame_pose(robot, q, relative_to)
    ref = K.frame_jacobian(robot, q, relative_to)
    rot, origin = pose[:3, :3], pose[:3, 3]
    return rot.T @ (p - origin), rot.T @ (jac - ref[3:] + skew(p - origin) @ ref[:3])


class _PointConstraint(SingleKnotConstraint):
    units = "m"

    def __init__(self, robot: Robot, name, frame, point, relative_to, lower, upper):
        robot.frame(frame)
        if relative_to is not None:
            robot.frame(relative_to)
        self.frame, self.relative_to = frame, relative_to
        self.point = finite_vector(np.zeros(3) if point is None else point, 3, "point")
        super().__init__(robot, name, lower, upper)


class PointInBox(_PointConstraint):
    """lower <= p <= upper for the position p [m] of a point fixed in ``frame`` (world
    coordinates, or those of ``relative_to``). Equal bounds on an axis pin it (e.g. z = 0 for
    a foot on flat ground); +-inf leaves it free."""

    def __init__(self, robot: Robot, frame: str, lower, upper, point=None, relative_to=None, name=None):
        lower = finite_vector(lower, 3, "box lower bound")
        upper = finite_vector(upper, 3, "box upper bound")
        if np.any(lower > upper):
            bad = np.flatnonzero(lower > upper).tolist()
            raise ConstraintError(f"empty box for {frame!r}: lower > upper on axes {bad} "
                                  f"(lower {lower.tolist()}, upper {upper.tolist()})")
        super().__init__(robot, name or f"{frame} in box", frame, point, relative_to, lower, upper)

    def _single(self, q):
        return point_and_jacobian(self.robot, q, self.frame, self.point, self.relative_to)


class PointInPolytope(_PointConstraint):
    """A p <= b: the point inside the convex polytope {x : A x <= b} (world or ``relative_to``
    coordinates). The polytope must have an interior: an empty or flat one is refused (pin an
    axis with :class:`PointInBox` instead)."""

    def __init__(self, robot: Robot, frame: str, A, b, point=None, relative_to=None, name=None):
        A = np.asarray(A, dtype=float)
        b = np.asarray(b, dtype=float).reshape(-1)
        if A.ndim != 2 or A.shape[1] != 3 or A.shape[0] != b.size or b.size == 0:
            raise ConstraintError(f"polytope needs A of shape (m, 3) and b of shape (m,), m >= 1; "
                                  f"got A {A.shape}, b {b.shape}")
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(b))):
            raise ConstraintError("polytope A and b must be finite (no NaN or inf)")
        norms = np.linalg.norm(A, axis=1)
        if np.any(norms < 1e-12):
            raise ConstraintError(f"polytope rows {np.flatnonzero(norms < 1e-12).tolist()} of A are zero")
        # Chebyshev ball: the largest r with a ball of radius r inside (capped at 1 m).
        res = linprog(np.r_[0, 0, 0, -1], A_ub=np.c_[A, norms], b_ub=b,
                      bounds=[(None, None)] * 3 + [(None, 1.0)], method="highs")
        if res.status == 2 or (res.status == 0 and -res.fun < 0):
            raise ConstraintError(f"empty polytope for {frame!r}: no point satisfies A x <= b")
        if res.status != 0 or -res.fun < 1e-9:
            raise ConstraintError(f"degenerate polytope for {frame!r}: it has no interior "
                                  f"(largest inscribed radius {max(-res.fun, 0):.2e} m)")
        self.A = A
        super().__init__(robot, name or f"{frame} in polytope", frame, point, relative_to,
                         np.full(b.size, -np.inf), b)

    def _single(self, q):
        p, jac = point_and_jacobian(self.robot, q, self.frame, self.point, self.relative_to)
        return self.A @ p, self.A @ jac


class PointDistance(SingleKnotConstraint):
    """lower <= |p_a - p_b| <= upper [m]: the distance between the origins of two frames (the
    2014 planner's Point2PointDistanceConstraint; two hands holding one bar)."""

    units = "m"

    def __init__(self, robot: Robot, frame_a: str, frame_b: str, lower: float, upper: float, name=None):
        robot.frame(frame_a)
        robot.frame(frame_b)
        if not (0 <= float(lower) <= float(upper)):
            raise ConstraintError(f"a distance needs 0 <= lower <= upper [m], got [{lower}, {upper}]")
        self.frame_a, self.frame_b = frame_a, frame_b
        super().__init__(robot, name or f"{frame_a} to {frame_b}", [float(lower)], [float(upper)])

    def _single(self, q):
        pa, ja = point_and_jacobian(self.robot, q, self.frame_a, None)
        pb, jb = point_and_jacobian(self.robot, q, self.frame_b, None)
        d = pa - pb
        dist = float(np.linalg.norm(d))
        if dist < 1e-12:
            raise ConstraintError(f"{self.frame_a!r} and {self.frame_b!r} coincide: their distance has no "
                                  f"direction")
        return np.array([dist]), (d / dist @ (ja - jb))[None]


class FixedPoint(Constraint):
    """A point fixed in ``frame`` keeps the same world position at ``num_knots`` knots:
    p(q_k) - p(q_0) = 0, k = 1..num_knots-1 [m]."""

    units = "m"

    def __init__(self, robot: Robot, frame: str, num_knots: int, point=None, name=None):
        robot.frame(frame)
        if int(num_knots) < 2:
            raise ConstraintError(f"a fixed point needs at least 2 knots, got {num_knots}")
        self.frame = frame
        self.point = finite_vector(np.zeros(3) if point is None else point, 3, "point")
        self.num_knots = int(num_knots)
        rows = 3 * (self.num_knots - 1)
        super().__init__(robot, name or f"{frame} fixed", np.zeros(rows), np.zeros(rows))

    def _tangent(self, qs, aux):
        pj = [point_and_jacobian(self.robot, q, self.frame, self.point) for q in qs]
        g = np.concatenate([p - pj[0][0] for p, _ in pj[1:]])
        jacs = [np.zeros((self.size, self.robot.nv)) for _ in qs]
        for k in range(1, self.num_knots):
            rows = slice(3 * (k - 1), 3 * k)
            jacs[k][rows] = pj[k][1]
            jacs[0][rows] = -pj[0][1]
        return g, jacs, np.zeros((self.size, 0))
