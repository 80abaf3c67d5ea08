"""Joint-space constraints: posture bounds at a knot, linear relations between coordinates
(a left/right symmetry), and posture change between knots."""

from __future__ import annotations

import numpy as np

from .. import kinematics as K
from ..errors import positive_number
from ..robot import Robot
from .base import Constraint, ConstraintError, SingleKnotConstraint


def _indices(robot: Robot, joints) -> np.ndarray:
    if joints is None:
        start = robot.base_dofs
        return np.arange(start, robot.nq)
    return np.array([robot.dof_index(j) for j in joints], dtype=int)


class PostureBounds(SingleKnotConstraint):
    """lower <= q[joints] <= upper [rad] (e.g. keep a knee bent); joints by DOF name."""

    units = "rad"

    def __init__(self, robot: Robot, joints, lower, upper, name="posture bounds"):
        self.index = _indices(robot, joints)
        lower = np.broadcast_to(np.asarray(lower, float), self.index.shape).copy()
        upper = np.broadcast_to(np.asarray(upper, float), self.index.shape).copy()
        if np.any(np.isnan(lower)) or np.any(np.isnan(upper)) or np.any(lower > upper):
            raise ConstraintError("posture bounds need lower <= upper with no NaN")
        super().__init__(robot, name, lower, upper)

    def _single(self, q):
        jac = np.zeros((self.index.size, self.robot.nv))
        jac[np.arange(self.index.size), self.index] = 1.0
        return q[self.index], jac


class LinearPosture(SingleKnotConstraint):
    """lower <= A q <= upper on the raw coordinates q (the 2014 planner's
    SingleTimeLinearPostureConstraint): e.g. ``l_leg_kny - r_leg_kny = 0``.
    :meth:`symmetric` builds the left/right symmetry of a mirror map."""

    units = "rad or m"

    def __init__(self, robot: Robot, matrix, lower, upper, name="linear posture"):
        a = np.atleast_2d(np.asarray(matrix, float))
        if a.shape[1] != robot.nq or not np.all(np.isfinite(a)):
            raise ConstraintError(f"a linear posture constraint needs a finite matrix with {robot.nq} "
                                  f"columns "
                                  f"(one per coordinate of {robot.name}), got shape {a.shape}")
        lower = np.broadcast_to(np.asarray(lower, float), a.shape[:1]).copy()
        upper = np.broadcast_to(np.asarray(upper, float), a.shape[:1]).copy()
        if np.any(np.isnan(lower)) or np.any(np.isnan(upper)) or np.any(lower > upper):
            raise ConstraintError("linear posture bounds need lower <= upper with no NaN")
        self.matrix = a
        super().__init__(robot, name, lower, upper)

    @classmethod
    def symmetric(cls, robot: Robot, mirror, skip=(), tolerance: float = 0.0,
                  name="left/right symmetry") -> LinearPosture:
        """q equal to its mirror image (``mirror``: a :class:`~wholebody.trajopt.gait.Mirror`):
        one row q_i - sign_i q_source(i) = 0 per pair of partner coordinates, and q_i = 0 for a
        coordinate that its mirror negates (the base's roll and yaw, its lateral position, a
        back's roll), each within +-``tolerance`` [rad or m]. ``skip``: DOF names left free."""
        positive_number(tolerance, "symmetry tolerance", ConstraintError, allow_zero=True)
        skipped = {robot.dof_index(n) for n in skip}
        rows = []
        for i, (j, sign) in enumerate(zip(mirror.source, mirror.sign, strict=True)):
            if i in skipped or j < i or (i == j and sign > 0):
                continue
            row = np.zeros(robot.nq)
            row[i] += 1.0
            row[j] -= sign
            rows.append(row / (2.0 if i == j else 1.0))
        return cls(robot, np.array(rows), -float(tolerance), float(tolerance), name)

    def _single(self, q):
        # tangent Jacobian J with J E = A, E the tangent map (A is on the raw coordinates)
        return self.matrix @ q, self.matrix @ np.linalg.inv(K.tangent_map(self.robot, q))


class PostureChange(Constraint):
    """|q1[joints] - q0[joints]| <= max_change [rad] between two knots."""

    num_knots = 2
    units = "rad"

    def __init__(self, robot: Robot, max_change, joints=None, name="posture change"):
        self.index = _indices(robot, joints)
        bound = np.broadcast_to(np.asarray(max_change, float), self.index.shape).copy()
        if np.any(~(bound >= 0)):
            raise ConstraintError(f"posture change bound must be >= 0 rad, got {max_change}")
        super().__init__(robot, name, -bound, bound)

    def _tangent(self, qs, aux):
        eye = np.zeros((self.index.size, self.robot.nv))
        eye[np.arange(self.index.size), self.index] = 1.0
        return qs[1][self.index] - qs[0][self.index], [-eye, eye], np.zeros((self.size, 0))
