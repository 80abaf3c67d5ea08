"""Checks of a motion against full rigid-body dynamics, through DART.

The planner uses centroidal dynamics only; joint torques come afterwards from inverse
dynamics. For a motion that is dynamically consistent with the planned contact wrenches,
the generalized force on the (unactuated) floating base is zero: the 6-D base residual
measures how far a plan is from that.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .errors import DimensionError, NonFiniteError, UnknownNameError
from .robot import Robot


@dataclass(frozen=True)
class InverseDynamicsResult:
    """Generalized forces that realize (q, v, vdot) under gravity and the given wrenches.

    Attributes:
        generalized_forces: (nv,) tau = M vdot + C(q, v) + g(q) - sum J^T w.
        base_residual: (6,) the floating-base part, [torque about the base origin [N m];
            force [N]] in world axes; zero for a dynamically consistent motion.
        joint_torques: (nv - 6,) actuated joint torques [N m] in ``joint_names`` order.
        joint_names: names of the actuated DOFs.
    """

    generalized_forces: np.ndarray
    base_residual: np.ndarray
    joint_torques: np.ndarray
    joint_names: list[str]

    def torque(self, joint: str) -> float:
        try:
            return float(self.joint_torques[self.joint_names.index(joint)])
        except ValueError:
            raise UnknownNameError("joint", joint, self.joint_names) from None


def inverse_dynamics(robot: Robot, q, v, vdot,
                     contact_wrenches: Mapping[str, np.ndarray] | None = None) -> InverseDynamicsResult:
    """Joint torques and the floating-base residual of a motion, through DART.

    Args:
        robot: the robot.
        q, v, vdot: configuration, velocity and acceleration (nq,), (nv,), (nv,).
        contact_wrenches: external wrenches by contact-point or frame name, applied at that
            point, in world coordinates: a force (3,) [N] or a wrench (6,) [torque [N m];
            force [N]].
    """
    q = robot.check_configuration(q)
    v = robot.check_velocity(v)
    vdot = robot.check_velocity(vdot, "vdot")
    sk = robot.skeleton
    sk.clearExternalForces()
    try:
        for name, wrench in (contact_wrenches or {}).items():
            w = np.asarray(wrench, dtype=float)
            if w.shape not in ((3,), (6,)):
                raise DimensionError(f"wrench at {name!r} has shape {w.shape}, expected (3,) "
                                     f"(a force) or (6,) ([torque; force])")
            if not np.all(np.isfinite(w)):
                raise NonFiniteError(f"wrench at {name!r} contains NaN or inf: {w.tolist()}")
            body_name, offset = robot.point_on_body(name)
            body = sk.getBodyNode(body_name)
            force, torque = (w, None) if w.shape == (3,) else (w[3:], w[:3])
            body.addExtForce(force, offset, False, True)
            if torque is not None:
                body.addExtTorque(torque, False)
        sk.setPositions(q)
        sk.setVelocities(v)
        sk.setAccelerations(vdot)
        sk.computeInverseDynamics(True, False, False)
        tau = np.asarray(sk.getForces(), dtype=float).copy()
    finally:
        sk.clearExternalForces()
        sk.setVelocities(np.zeros(robot.nv))
        sk.setAccelerations(np.zeros(robot.nv))
    nb = 6 if robot.has_floating_base else 0
    return InverseDynamicsResult(tau, tau[:nb].copy(), tau[nb:].copy(), robot.dof_names[nb:])
