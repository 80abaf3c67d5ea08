"""Fig. 1 of the paper: contact wrenches. Atlas stands with both feet on the ground and the
left hand grasping a hand rail, leaning toward it so that its COM is outside the support of
the feet; the feet push inside friction cones and the hand adds a force and a torque. The
total contact wrench plus gravity equals the rate of centroidal momentum of a slow motion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import constraints as C
from .. import kinematics as K
from ..collision import CollisionModel, WorldBox
from ..contact import ContactWrenches, FrictionCone, GraspContact, PointContact, solve_contact_wrenches
from ..ik import IKResult, InverseKinematics
from ..robot import Robot, load_robot
from ..viz.snapshot import Camera, Snapshot

RAIL = WorldBox("rail", center=(0.25, 0.55, 1.0), size=(1.2, 0.04, 0.04))
GRASP_X = (0.15, 0.45)        # where along the rail the hand may grasp [m]
COM_LEAN_Y = 0.19             # COM at least this far to the left [m] (the left sole ends at 0.1775)
COM_X = (-0.05, 0.10)         # COM over the feet front to back [m] (soles span -0.10..0.16)
MU = 0.7                      # foot friction coefficient
HAND_FORCE_MAX = 0.6          # [m g]
HAND_TORQUE_MAX = 25.0        # [N m] per axis
COM_ACCELERATION = np.array([0.15, 0.0, 0.1])     # a slow motion [m/s^2]
ANGULAR_MOMENTUM_RATE = np.array([3.0, 6.0, 0.0])  # [N m]


@dataclass
class Fig1:
    robot: Robot
    ik: InverseKinematics
    posture: IKResult
    wrenches: ContactWrenches
    contacts: list
    collision: CollisionModel


def build(robot: Robot | None = None) -> Fig1:
    robot = robot or load_robot("atlas")
    q0 = robot.nominal_posture()
    collision = CollisionModel(robot, world=[WorldBox.ground(), RAIL],
                               touching={"ground": ["l_foot", "r_foot"], "rail": ["l_hand"]})
    cons = []
    for sole in ("l_foot_sole", "r_foot_sole"):        # feet stay where they stand
        pose = K.frame_pose(robot, q0, sole)
        cons += [C.PointInBox(robot, sole, pose[:3, 3], pose[:3, 3], name=f"{sole} on the ground"),
                 C.Orientation(robot, sole, pose[:3, :3], name=f"{sole} flat")]
    cy, cz = RAIL.center[1], RAIL.center[2]
    cons += [
        C.PointInBox(robot, "l_hand_grasp", [GRASP_X[0], cy, cz], [GRASP_X[1], cy, cz],
                     name="left hand on the rail"),
        C.ComBounds(robot, [COM_X[0], COM_LEAN_Y, -np.inf], [COM_X[1], np.inf, np.inf],
                    name="COM leaning left"),
        C.MinDistance(collision, 0.005),
    ]
    ik = InverseKinematics(robot, cons)
    posture = ik.solve(restarts=5)
    floor = FrictionCone((0, 0, 1), MU)
    soles = robot.contact_set("l_foot") + robot.contact_set("r_foot")
    contacts = [PointContact(p.name, floor) for p in soles]
    contacts.append(GraspContact("l_hand_grasp", HAND_FORCE_MAX * robot.mass * 9.81, HAND_TORQUE_MAX))
    wrenches = solve_contact_wrenches(robot, posture.q, contacts, COM_ACCELERATION, ANGULAR_MOMENTUM_RATE)
    return Fig1(robot, ik, posture, wrenches, contacts, collision)


def consistent_acceleration(fig: Fig1) -> np.ndarray:
    """The least-norm vdot with A(q) vdot = [k'; m c''] at zero velocity: the motion whose
    momentum rate the wrenches realize, for checking them with DART's inverse dynamics."""
    a = K.centroidal_momentum_matrix(fig.robot, fig.posture.q)
    rate = np.r_[ANGULAR_MOMENTUM_RATE, fig.robot.mass * COM_ACCELERATION]
    return np.linalg.lstsq(a, rate, rcond=None)[0]


FORCE_SCALE = 1.5    # [m per m g] arrows of the contact forces
TOTAL_FORCE_SCALE = 0.5  # [m per m g] arrow of the aggregated force
TORQUE_SCALE = 0.02  # [m per N m] arrows of the torques


def draw(fig: Fig1, path, camera=None):
    """The Fig. 1 snapshot: contact forces (blue), the hand torque (green), and the aggregated
    contact force and torque at the COM (red sphere, red and dark red arrows)."""

    robot, q, w = fig.robot, fig.posture.q, fig.wrenches
    mg = robot.mass * 9.81
    snap = Snapshot(camera=camera or Camera(azim=25, elev=12, target=(0.1, 0.15, 0.8), radius=1.15))
    snap.add_ground(center=(0.1, 0.2), size=(1.6, 1.6))
    snap.add_box(RAIL.center, RAIL.size, color="tan")
    snap.add_robot(robot, q, alpha=0.35)
    for name, f in w.forces.items():
        snap.add_arrow(w.positions[name], FORCE_SCALE * f / mg, color="tab:blue", radius=0.008)
    for name, tau in w.torques.items():
        snap.add_arrow(w.positions[name], TORQUE_SCALE * tau, color="tab:green", radius=0.008)
    c = K.com(robot, q)
    snap.add_sphere(c, 0.035, color="tab:red")
    snap.add_arrow(c, TOTAL_FORCE_SCALE * w.total_force / mg, color="tab:red", radius=0.012)
    snap.add_arrow(c, TORQUE_SCALE * w.total_torque, color="darkred", radius=0.01)
    return snap.render(path)
