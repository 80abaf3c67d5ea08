"""Orientation of a frame, and gaze: an axis of a frame pointing at a target within a cone."""

from __future__ import annotations

import numpy as np

from .. import kinematics as K
from ..robot import Robot
from ..spatial import skew, so3_left_jacobian_inverse, so3_log
from .base import ConstraintError, SingleKnotConstraint, finite_vector


def _rotation(target, what: str) -> np.ndarray:
    rot = np.asarray(target, dtype=float)
    if rot.shape != (3, 3) or np.any(np.isnan(rot)):
        raise ConstraintError(f"{what} must be a finite 3x3 rotation matrix, got shape {rot.shape}")
    if not np.allclose(rot.T @ rot, np.eye(3), atol=1e-6) or np.linalg.det(rot) < 0:
        raise ConstraintError(f"{what} is not a rotation matrix (R^T R != I or det R < 0)")
    return rot


class Orientation(SingleKnotConstraint):
    """The orientation R of ``frame`` within ``tolerance`` [rad] of ``target`` (world).

    ``tolerance == 0``: three equations, the rotation error log(R R_target^T) = 0 [rad].
    ``tolerance > 0``: one inequality on the cosine of the angle between R and the target,
    (trace(R_target^T R) - 1) / 2 >= cos(tolerance) [cosine].
    """

    def __init__(self, robot: Robot, frame: str, target, tolerance: float = 0.0, name=None):
        robot.frame(frame)
        self.frame = frame
        self.target = _rotation(target, "orientation target")
        tolerance = float(tolerance)
        if not 0.0 <= tolerance <= np.pi:
            raise ConstraintError(f"orientation tolerance must be in [0, pi] rad, got {tolerance}")
        self.tolerance = tolerance
        name = name or f"{frame} orientation"
        if tolerance == 0.0:
            self.units = "rad"
            super().__init__(robot, name, np.zeros(3), np.zeros(3))
        else:
            self.units = "cosine"
            super().__init__(robot, name, [np.cos(tolerance)], [np.inf])

    def _single(self, q):
        rot = K.frame_pose(self.robot, q, self.frame)[:3, :3]
        jw = K.frame_jacobian(self.robot, q, self.frame)[:3]
        if self.tolerance == 0.0:
            err = so3_log(rot @ self.target.T)
            return err, so3_left_jacobian_inverse(err) @ jw
        m = rot @ self.target.T
        grad = 0.5 * np.array([m[1, 2] - m[2, 1], m[2, 0] - m[0, 2], m[0, 1] - m[1, 0]])
        return np.array([0.5 * (np.trace(m) - 1.0)]), grad[None, :] @ jw


class Gaze(SingleKnotConstraint):
    """The ``axis`` of ``frame`` (frame coordinates) points at a target within a cone of
    half-angle ``half_angle`` [rad]: cos(angle) >= cos(half_angle) [cosine].

    The target is a world point (``target``), or a point ``target`` fixed in the frame
    ``target_frame`` (e.g. a point on the other hand).
    """

    units = "cosine"

    def __init__(self, robot: Robot, frame: str, axis, target, half_angle: float,
                 target_frame: str | None = None, name=None):
        robot.frame(frame)
        if target_frame is not None:
            robot.frame(target_frame)
        axis = finite_vector(axis, 3, "gaze axis")
        if np.linalg.norm(axis) < 1e-12:
            raise ConstraintError("gaze axis must be a non-zero vector")
        half_angle = float(half_angle)
        if not 0.0 < half_angle <= np.pi / 2:
            raise ConstraintError(f"gaze cone half-angle must be in (0, pi/2] rad, got {half_angle}")
        self.frame, self.target_frame = frame, target_frame
        self.axis = axis / np.linalg.norm(axis)
        self.target = finite_vector(target, 3, "gaze target")
        if np.any(~np.isfinite(self.target)):
            raise ConstraintError(f"gaze target must be finite, got {self.target.tolist()}")
        self.half_angle = half_angle
        super().__init__(robot, name or f"{frame} gaze", [np.cos(half_angle)], [np.inf])

    def _single(self, q):
        pose = K.frame_pose(self.robot, q, self.frame)
        jac = K.frame_jacobian(self.robot, q, self.frame)
        a = pose[:3, :3] @ self.axis
        if self.target_frame is None:
            t, jt = self.target, np.zeros((3, self.robot.nv))
        else:
            t = K.point_position(self.robot, q, self.target_frame, self.target)
            jt = K.point_jacobian(self.robot, q, self.target_frame, self.target)
        d = t - pose[:3, 3]
        dist = np.linalg.norm(d)
        if dist < 1e-9:
            raise ConstraintError(f"gaze target coincides with the origin of {self.frame!r}")
        u = d / dist
        grad = u @ (-skew(a) @ jac[:3]) + a @ ((np.eye(3) - np.outer(u, u)) / dist) @ (jt - jac[3:])
        return np.array([a @ u]), grad[None, :]


class GazeDirection(SingleKnotConstraint):
    """The ``axis`` of ``frame`` (frame coordinates) within ``half_angle`` [rad] of a world
    ``direction`` ("the head camera looks forward, within 15 degrees"): R a . d >= cos(half_angle)
    [cosine], a and d unit vectors."""

    units = "cosine"

    def __init__(self, robot: Robot, frame: str, axis, direction, half_angle: float, name=None):
        robot.frame(frame)
        vectors = []
        for what, v in (("gaze axis", axis), ("gaze direction", direction)):
            v = finite_vector(v, 3, what)
            if not np.all(np.isfinite(v)) or np.linalg.norm(v) < 1e-12:
                raise ConstraintError(f"{what} must be a finite non-zero vector, got {v.tolist()}")
            vectors.append(v / np.linalg.norm(v))
        half_angle = float(half_angle)
        if not 0.0 < half_angle <= np.pi:
            raise ConstraintError(f"gaze cone half-angle must be in (0, pi] rad, got {half_angle}")
        self.frame, (self.axis, self.direction), self.half_angle = frame, vectors, half_angle
        super().__init__(robot, name or f"{frame} gaze direction", [np.cos(half_angle)], [np.inf])

    def _single(self, q):
        rot = K.frame_pose(self.robot, q, self.frame)[:3, :3]
        jw = K.frame_jacobian(self.robot, q, self.frame)[:3]
        a = rot @ self.axis
        return np.array([a @ self.direction]), (self.direction @ -skew(a) @ jw)[None, :]
