"""Composable kinematic constraints: each has a name, the knots (and auxiliary variables) it
depends on, values, bounds and analytic Jacobians. The same objects serve inverse kinematics
and, at one knot or across several, trajectory optimization."""

from .base import Constraint, ConstraintError, SingleKnotConstraint
from .collision import MinDistance, NearestDistances
from .com import ComBounds, QuasiStaticBalance
from .orientation import Gaze, GazeDirection, Orientation
from .position import FixedPoint, PointDistance, PointInBox, PointInPolytope, point_and_jacobian
from .posture import LinearPosture, PostureBounds, PostureChange

__all__ = [
    "Constraint", "ConstraintError", "SingleKnotConstraint", "MinDistance", "NearestDistances", "ComBounds",
    "QuasiStaticBalance", "Gaze", "GazeDirection", "Orientation", "FixedPoint", "PointDistance", "PointInBox",
    "PointInPolytope",
    "point_and_jacobian", "LinearPosture", "PostureBounds", "PostureChange",
]
