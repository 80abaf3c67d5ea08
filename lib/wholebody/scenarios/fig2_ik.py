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
from ..spatial import rpy_to_matrix

LEFT_FOOT_REGION = ([-0.15, 0.05, 0.0], [0.25, 0.35, 0.0])   # (lower, upper) [m]
RIGHT_TOE_REGION = ([0.05, -0.50, 0.0], [0.40, -0.20, 0.0])
RIGHT_HAND_BOX = ([0.45, -0.45, 1.05], [0.65, -0.25, 1.25])
GAZE_HALF_ANGLE = np.radians(15.0)
LEFT_PALM_RPY = (0.0, np.pi / 2, 0.4)   # palm normal pointing forward and down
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
    palm = rpy_to_matrix(LEFT_PALM_RPY)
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
