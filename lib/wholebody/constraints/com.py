"""Centre of mass: bounds, and quasi-static balance over a support polygon."""

from __future__ import annotations

import numpy as np

from .. import kinematics as K
from ..robot import ContactPoint, Robot
from .base import Constraint, ConstraintError, SingleKnotConstraint, finite_vector


class ComBounds(SingleKnotConstraint):
    """lower <= com(q) <= upper [m] (world); +-inf leaves an axis free."""

    units = "m"

    def __init__(self, robot: Robot, lower, upper, name="COM bounds"):
        lower = finite_vector(lower, 3, "COM lower bound")
        upper = finite_vector(upper, 3, "COM upper bound")
        if np.any(lower > upper):
            raise ConstraintError(f"empty COM box: lower {lower.tolist()} > upper {upper.tolist()}")
        super().__init__(robot, name, lower, upper)

    def _single(self, q):
        return K.com(self.robot, q), K.com_jacobian(self.robot, q)


class QuasiStaticBalance(Constraint):
    """The COM projected on the ground lies in the support polygon of contact points.

    As in Drake's QuasiStaticConstraint, the polygon is the convex hull of the points' xy,
    shrunk about its centroid m by ``shrink`` in (0, 1]: the constraint owns one weight per
    point, w >= 0 with sum w = 1, and requires

        c_xy - sum_i w_i (m + shrink (p_i - m))_xy = 0,   sum_i w_i - 1 = 0     [m, -]
    """

    units = "m"

    def __init__(self, robot: Robot, points, shrink: float = 1.0, name="quasi-static balance"):
        pts: list[ContactPoint] = []
        for p in ([points] if isinstance(points, str) else points):
            pts.extend(robot.contact_set(p) if isinstance(p, str) else [p])
        if len(pts) < 1:
            raise ConstraintError("quasi-static balance needs at least one contact point")
        shrink = float(shrink)
        if not 0.0 < shrink <= 1.0:
            raise ConstraintError(f"support polygon shrink factor must be in (0, 1], got {shrink}")
        self.points, self.shrink = pts, shrink
        self.num_aux = len(pts)
        super().__init__(robot, name, np.zeros(3), np.zeros(3))

    def aux_bounds(self):
        return np.zeros(self.num_aux), np.ones(self.num_aux)

    def aux_initial(self):
        return np.full(self.num_aux, 1.0 / self.num_aux)

    def _tangent(self, qs, aux):
        q = qs[0]
        c, jc = K.com(self.robot, q), K.com_jacobian(self.robot, q)
        pos = K.contact_positions(self.robot, q, self.points)
        jp = K.contact_jacobians(self.robot, q, self.points).reshape(len(self.points), 3, -1)
        s = self.shrink
        m, jm = pos.mean(axis=0), jp.mean(axis=0)
        support = m + s * (pos - m)                       # (k, 3) shrunk points
        g = np.r_[c[:2] - aux @ support[:, :2], aux.sum() - 1.0]
        jac = np.zeros((3, self.robot.nv))
        jac[:2] = jc[:2] - np.einsum("i,ijk->jk", aux, (1 - s) * jm[None] + s * jp)[:2]
        jac_aux = np.vstack([-support[:, :2].T, np.ones(self.num_aux)])
        return g, [jac], jac_aux
