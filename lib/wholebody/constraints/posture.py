"""Joint-space constraints: posture bounds at a knot and posture change between knots."""

from __future__ import annotations

import numpy as np

from ..robot import Robot
from .base import Constraint, ConstraintError, SingleKnotConstraint


def _indices(robot: Robot, joints) -> np.ndarray:
    if joints is None:
        start = 6 if robot.has_floating_base else 0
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
