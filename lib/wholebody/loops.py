"""Rigid loops: two frames of a robot that hold one massless rigid body between them (a bar in
both hands), registered with :meth:`wholebody.robot.Robot.add_rigid_loop`.

Through the held body the two frames' bodies exchange an internal wrench w = [torque; force]
(world axes, about the first frame's origin p): +w on the first body at p, -w on the second
at the same world point. It moves no floating-base coordinate (the two Jacobians' base columns
are equal at one world point), so any w leaves the motion and its contact forces as they are
and changes only the joint torques that realize them:

    tau(w) = tau - B(q) w,        B(q) = (J_a(q, p) - J_b(q, p))^T        (nv, 6 per loop)

with tau the inverse dynamics under the contact wrenches alone. Which w the robot uses is the
controller's choice (the loop is statically indeterminate), so the torques of a motion with
loops are those of the best w:

* :func:`smallest_torque_ratios`: the w that minimizes the largest |tau_j| / limit_j, a linear
  program at each knot (the plan certificate's choice);
* :func:`projection`: the w that minimizes sum_j (weight_j tau_j)^2, linear in tau, tau(w) =
  P(q) tau (the planner's torque rows: smooth, and their Jacobians are P times the unlooped ones).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from .errors import WholeBodyError


def internal_wrench_map(robot, q) -> np.ndarray:
    """(nv, 6 L) B(q) of the robot's L rigid loops (module docstring), in the order of
    ``robot.rigid_loops``: column block i maps loop i's internal wrench [torque; force] to
    generalized forces."""
    sk = robot.skeleton
    sk.setPositions(np.asarray(q, float))
    blocks = []
    for frame_a, frame_b in robot.rigid_loops.values():
        a, b = robot.frame(frame_a), robot.frame(frame_b)
        body_a, body_b = sk.getBodyNode(a.body), sk.getBodyNode(b.body)
        ta = np.asarray(body_a.getWorldTransform().matrix(), float)
        tb = np.asarray(body_b.getWorldTransform().matrix(), float)
        p = ta[:3, :3] @ a.position + ta[:3, 3]
        offset_b = tb[:3, :3].T @ (p - tb[:3, 3])
        ja = np.asarray(sk.getWorldJacobian(body_a, a.position), float)
        jb = np.asarray(sk.getWorldJacobian(body_b, offset_b), float)
        blocks.append((ja - jb).T)
    return np.hstack(blocks) if blocks else np.zeros((robot.nv, 0))


def projection(robot, q, weights) -> np.ndarray:
    """(nv, nv) P(q): generalized forces tau to those with each loop's internal wrench chosen to
    minimize sum_j (weights_j tau_j)^2 over the joints (``weights`` (nv - base_dofs,) > 0); the
    floating-base rows stay as they are. The identity for a robot without loops."""
    nb, nv = robot.base_dofs, robot.nv
    weights = np.asarray(weights, float)
    if weights.shape != (nv - nb,) or not np.all(np.isfinite(weights) & (weights > 0)):
        raise WholeBodyError(f"the loop weights must be {nv - nb} finite numbers > 0 (one per joint)")
    out = np.eye(nv)
    if not robot.rigid_loops:
        return out
    b = internal_wrench_map(robot, q)[nb:]
    weighted = weights[:, None] * b
    out[nb:, nb:] -= b @ np.linalg.pinv(weighted) * weights[None, :]
    return out


def smallest_torque_ratios(robot, q, joint_torques, limits) -> np.ndarray:
    """(nv - base_dofs,) the joint torques with each loop's internal wrench chosen to minimize
    the largest |tau_j| / limits_j over the joints with a finite limit (a linear program;
    without finite limits, the smallest sum of squares); ``joint_torques`` as they are for a
    robot without loops."""
    tau = np.asarray(joint_torques, float)
    if not robot.rigid_loops:
        return tau
    b = internal_wrench_map(robot, q)[robot.base_dofs:]
    limits = np.asarray(limits, float)
    known = np.isfinite(limits) & (limits > 0)
    if not known.any():
        return tau - b @ np.linalg.lstsq(b, tau, rcond=None)[0]
    # variables (w, t): minimize t with -t L <= tau - B w <= t L on the limited joints
    m, bk, lk = b.shape[1], b[known], limits[known]
    a_ub = np.block([[-bk, -lk[:, None]], [bk, -lk[:, None]]])
    b_ub = np.r_[-tau[known], tau[known]]
    cost = np.r_[np.zeros(m), 1.0]
    found = linprog(cost, A_ub=a_ub, b_ub=b_ub, bounds=[(None, None)] * m + [(0, None)], method="highs")
    if found.status != 0:
        raise WholeBodyError(f"no internal wrench found for the rigid loops: {found.message}")
    return tau - b @ found.x[:m]


__all__ = ["internal_wrench_map", "projection", "smallest_torque_ratios"]
