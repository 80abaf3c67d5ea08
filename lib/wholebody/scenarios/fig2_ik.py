"""Fig. 2 of the paper: inverse kinematics of Atlas under many kinds of constraints.

* the four sole corners of the left foot inside a shaded region on the ground (z = 0);
* the two toe corners of the right foot inside another region (the heel is free to lift);
* a point on the right hand inside a box in the air;
* the head camera gazing at that hand point within a 15 degree cone;
* the left palm at a given orientation;
* collision avoidance (self and ground; the feet may touch the ground).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import constraints as C
from .. import kinematics as K
from ..collision import CollisionModel, WorldBox
from ..ik import InverseKinematics
from ..robot import Robot, load_robot
from ..viz.snapshot import Camera, Snapshot

LEFT_FOOT_REGION = ([-0.15, 0.05, 0.0], [0.25, 0.35, 0.0])   # (lower, upper) [m]
RIGHT_TOE_REGION = ([0.05, -0.50, 0.0], [0.40, -0.20, 0.0])
RIGHT_HAND_BOX = ([0.45, -0.45, 1.05], [0.65, -0.25, 1.25])
GAZE_HALF_ANGLE = np.radians(15.0)
# The left palm's target orientation: the palm's orientation when the left arm is raised
# forward like this (joint angles added to the nominal posture).
LEFT_ARM_RAISED = {"l_arm_shz": -0.3, "l_arm_shx": -1.0, "l_arm_ely": 1.2, "l_arm_elx": 1.0}
MIN_DISTANCE = 0.005   # [m]


@dataclass
class Fig2:
    """The problem and what the figure draws."""

    robot: Robot
    ik: InverseKinematics
    left_foot_region: tuple
    right_toe_region: tuple
    right_hand_box: tuple
    hand_point: np.ndarray          # in the r_hand_grasp frame
    gaze_half_angle: float
    left_palm_target: np.ndarray    # (3, 3)
    collision: CollisionModel


def build(robot: Robot | None = None) -> Fig2:
    robot = robot or load_robot("atlas")
    hand_point = np.zeros(3)
    raised = robot.nominal_posture()
    for joint, angle in LEFT_ARM_RAISED.items():
        raised[robot.dof_index(joint)] = angle
    palm = K.frame_pose(robot, raised, "l_hand_palm")[:3, :3]
    collision = CollisionModel(robot, world=[WorldBox.ground()], touching={"ground": ["l_foot", "r_foot"]})
    lo, hi = LEFT_FOOT_REGION
    cons = [C.PointInBox(robot, p.body, lo, hi, point=p.position, name=f"left foot in region ({p.name})")
            for p in robot.contact_set("l_foot")]
    lo, hi = RIGHT_TOE_REGION
    cons += [C.PointInBox(robot, p.body, lo, hi, point=p.position, name=f"right toe in region ({p.name})")
             for p in robot.contact_set("r_toe")]
    cons += [
        C.PointInBox(robot, "r_hand_grasp", *RIGHT_HAND_BOX, point=hand_point, name="right hand in box"),
        C.Gaze(robot, "head_camera", [0, 0, 1], hand_point, GAZE_HALF_ANGLE, target_frame="r_hand_grasp",
               name="head gazes at right hand"),
        C.Orientation(robot, "l_hand_palm", palm, tolerance=0.0, name="left palm orientation"),
        C.MinDistance(collision, MIN_DISTANCE, name="collision avoidance"),
    ]
    return Fig2(robot, InverseKinematics(robot, cons), LEFT_FOOT_REGION, RIGHT_TOE_REGION, RIGHT_HAND_BOX,
                hand_point, GAZE_HALF_ANGLE, palm, collision)


def gaze_angle(fig: Fig2, q) -> float:
    """Angle [rad] between the head camera axis and the line to the hand point."""
    pose = K.frame_pose(fig.robot, q, "head_camera")
    target = K.point_position(fig.robot, q, "r_hand_grasp", fig.hand_point)
    d = target - pose[:3, 3]
    return float(np.arccos(np.clip(pose[:3, 2] @ d / np.linalg.norm(d), -1, 1)))


def draw(fig: Fig2, q, path, camera=None):
    """The Fig. 2 snapshot: the regions on the ground (green), the hand box (orange), the gaze
    cone (gold), the hand point (red) and a ghost of the left hand at its target orientation
    beside the real one (purple)."""

    robot = fig.robot
    # from the front right, where the right hand in its box is in profile, not hidden by the cone
    snap = Snapshot(camera=camera or Camera(azim=-55, elev=14, target=(0.3, -0.1, 0.9), radius=1.1))
    snap.add_ground(center=(0.1, 0.0), size=(1.6, 1.6))
    snap.add_ground_region(*fig.left_foot_region)
    snap.add_ground_region(*fig.right_toe_region)
    snap.add_robot(robot, q)
    lo, hi = np.asarray(fig.right_hand_box[0]), np.asarray(fig.right_hand_box[1])
    snap.add_box((lo + hi) / 2, hi - lo, color="tab:orange", alpha=0.25)
    camera_pose = K.frame_pose(robot, q, "head_camera")
    hand = K.point_position(robot, q, "r_hand_grasp", fig.hand_point)
    reach = 1.05 * np.linalg.norm(hand - camera_pose[:3, 3])
    snap.add_cone(camera_pose[:3, 3], camera_pose[:3, 2], fig.gaze_half_angle, reach,
                  color="gold", alpha=0.25)
    snap.add_points(hand, color="tab:red", radius=0.015)
    palm = K.frame_pose(robot, q, "l_hand_palm")
    ghost = np.eye(4)
    ghost[:3, :3] = fig.left_palm_target
    ghost[:3, 3] = palm[:3, 3] + np.array([0.0, 0.25, 0.15])
    snap.add_body(robot, "l_hand", ghost @ np.linalg.inv(robot.frame("l_hand_palm").offset),
                  color="tab:purple", alpha=0.35)
    return snap.render(path)
