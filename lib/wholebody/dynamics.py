"""DART's rigid-body dynamics in one place: the generalized forces of a motion under contact
loads (inverse dynamics), for one velocity or several at one pose, the mass matrix, and the
world Jacobians of the points the loads act at. The plan certificate
(:func:`wholebody.verify.inverse_dynamics`), the statics, the torque and residual rows of the
transcription (:mod:`wholebody.trajopt.torques`) and replay's controller all read these.

DART is stateful: each function sets the pose before anything that reads it (a world force is
placed on its body through the body's transform at the moment it is added), and leaves the
skeleton with no external force and zero velocities and accelerations.

A load is (body name, offset in the body [m], world force [N], world torque [N m] or None).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .robot import Robot

Load = tuple[str, np.ndarray, np.ndarray, "np.ndarray | None"]


def generalized_forces(robot: Robot, q, velocities, vdot, loads: Sequence[Load] = ()) -> np.ndarray:
    """(nv, M) M(q) vdot + C(q, v) + g(q) - sum_j J_j(q)^T w_j for each column v of
    ``velocities`` (nv, M), the pose, the acceleration and the loads set once."""
    sk = robot.skeleton
    velocities = np.asarray(velocities, float)
    out = np.empty((robot.nv, velocities.shape[1]))
    sk.clearExternalForces()
    try:
        sk.setPositions(q)
        sk.setAccelerations(vdot)
        for body_name, offset, force, torque in loads:
            body = sk.getBodyNode(body_name)
            body.addExtForce(force, offset, False, True)
            if torque is not None:
                body.addExtTorque(torque, False)
        for i in range(velocities.shape[1]):
            sk.setVelocities(np.ascontiguousarray(velocities[:, i]))
            sk.computeInverseDynamics(True, False, False)
            out[:, i] = sk.getForces()
    finally:
        sk.clearExternalForces()
        sk.setVelocities(np.zeros(robot.nv))
        sk.setAccelerations(np.zeros(robot.nv))
    return out


def inverse_dynamics(robot: Robot, q, v, vdot, loads: Sequence[Load] = ()) -> np.ndarray:
    """(nv,) the generalized forces of (q, v, vdot) under ``loads``: the first ``base_dofs``
    are the floating base's residual, the others the joint torques."""
    return generalized_forces(robot, q, np.asarray(v, float)[:, None], vdot, loads)[:, 0]


def mass_matrix(robot: Robot, q) -> np.ndarray:
    """(nv, nv) M(q)."""
    robot.skeleton.setPositions(q)
    return np.asarray(robot.skeleton.getMassMatrix(), float)


def equations_of_motion(skeleton) -> tuple[np.ndarray, np.ndarray]:
    """(M, C v + g) of a skeleton at the state it is in: a simulated skeleton, whose pose and
    velocity the simulation sets (replay's controller reads them once per control step)."""
    return (np.asarray(skeleton.getMassMatrix(), float),
            np.asarray(skeleton.getCoriolisAndGravityForces(), float))


def base_wrench(robot: Robot, q, base_forces) -> np.ndarray:
    """(6,) [torque about the COM [N m]; force [N]], world axes: the wrench on the base body
    (the root body, which the floating base's coordinates move) whose generalized force is ``base_forces``
    (nb,), e.g. the floating-base residual of inverse dynamics (J_bᵀ w = base_forces, J_b the
    base body's world Jacobian at its origin, restricted to the base coordinates)."""
    sk, nb = robot.skeleton, robot.base_dofs
    sk.setPositions(q)
    body = sk.getRootBodyNode()             # its parent joint holds the base coordinates
    jac = np.asarray(sk.getWorldJacobian(body, np.zeros(3)), float)[:, :nb]
    wrench = np.linalg.solve(jac.T, np.asarray(base_forces, float))
    origin = np.asarray(body.getWorldTransform().translation(), float)
    com = np.asarray(sk.getCOM(), float)
    return np.r_[wrench[:3] + np.cross(origin - com, wrench[3:]), wrench[3:]]


def world_jacobians(robot: Robot, q, points: Sequence[tuple[str, np.ndarray]]) -> list[np.ndarray]:
    """(6, nv) [angular; linear] world Jacobian of each (body name, offset) point at q."""
    sk = robot.skeleton
    sk.setPositions(q)
    return [np.asarray(sk.getWorldJacobian(sk.getBodyNode(body), offset), float) for body, offset in points]


__all__ = ["Load", "base_wrench", "equations_of_motion", "generalized_forces", "inverse_dynamics",
           "mass_matrix", "world_jacobians"]
