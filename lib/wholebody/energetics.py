"""Energy of a planned motion: the joints' mechanical work and the cost of transport.

The joint torques come from whole-body inverse dynamics (:func:`wholebody.verify.
inverse_dynamics`, DART) on the plan's knots, with the plan's contact wrenches, the joint
accelerations by backward differences (the transcription's own integration). The cost of
transport is the dimensionless

    CoT = sum_k h_k sum_j |tau_j,k qdot_j,k| / (m g d),

the positive and the negative mechanical work of the joints both counted (no regeneration), per
unit weight and distance d travelled by the COM in the horizontal plane."""

from __future__ import annotations

import numpy as np

from .errors import WholeBodyError
from .robot import GRAVITY, Robot
from .verify import knot_inverse_dynamics


def joint_power(robot: Robot, traj) -> np.ndarray:
    """(N - 1,) the joints' absolute mechanical power sum_j |tau_j qdot_j| [W] at knots
    1..N-1 (the knots whose accelerations backward differences give)."""
    traj.check_robot(robot)
    nb = robot.base_dofs
    power = np.zeros(traj.num_knots - 1)
    for k, result in knot_inverse_dynamics(robot, traj):
        power[k - 1] = float(np.abs(result.joint_torques * traj.v[k, nb:]).sum())
    return power


def mechanical_work(robot: Robot, traj) -> float:
    """sum_k h_k |tau_k . qdot_k| over the plan's intervals [J] (:func:`joint_power`)."""
    return float(np.dot(traj.h, joint_power(robot, traj)))


def cost_of_transport(robot: Robot, traj) -> float:
    """The plan's cost of transport (the module's formula), dimensionless. A plan whose COM
    does not move horizontally has none: that is an error, not an infinity."""
    distance = float(np.linalg.norm(traj.r[-1, :2] - traj.r[0, :2]))
    if distance <= 1e-9:
        raise WholeBodyError(f"the plan's COM moves {distance:.2e} m horizontally: a cost of transport "
                             f"needs a plan that goes somewhere")
    return mechanical_work(robot, traj) / (robot.mass * float(np.linalg.norm(GRAVITY)) * distance)
