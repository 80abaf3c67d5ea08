"""Atlas on the monkey bars (the paper's Fig. 5; testMonkeyBar.m of the 2014 MATLAB planner):
the bars, the stages, and the hanging fixed point that seeds the swings.

Every number and its source: ``docs/scenes/monkey_bars.md``. Five bars, each a 2 m box of
0.05 m section, their long axes along world y, centred at ``BAR_CENTERS``; a hand grasps a bar
within 0.9 m of its centre, with a wrench bounded as in the original's GraspWrench (force
<= 1.5 m g, |torque about the bar| <= 0.5 m g x 1 m, about each perpendicular axis
<= 0.05 m g x 1 m).

**The hanging fixed point** (:func:`hanging`): both hands on a bar, the robot at rest, the
joint torques that hold it, as the original's NonlinearProgram of q, u and the hand forces
(:mod:`wholebody.statics`): static equilibrium through DART's inverse dynamics, the torque
cost u^T R u with R = 1 and 100 on the knee and ankle motors, the hands on the bar's axis
with their grasp axes within 15 degrees of it, the COM at least 0.4 m below the bar, the
hands 0.8 to 1.2 m^2 apart (squared), the elbows 0.1 rad from straight, the hip yaws
(l in [0, 0.2], r in [-0.2, 0]) and the ankle pitches (>= 0) as in the original, joint limits.

Adaptations from the original's Atlas v3 (34 DOF) to this project's Atlas v5 (36 DOF):

* the hand points are the v5 model's ``l_hand_grasp``/``r_hand_grasp`` frames (0.2445 m from
  the hand along the fingers; the original's were (0, +-0.25, 0) in the v3 hand frames);
* the grasp axes: the grasp frames' z axes, ``l`` +z and ``r`` -z along the bar's axis (world
  -y), as the original's l (0, 0, 1) and r (0, 0, -1): in the v5 model the l and r grasp
  frames' z axes point to -y and +y with the arms raised sideways (measured);
* the original's leg and arm symmetry (hpz, hpx, akx opposite; hpy, kny, aky equal; usy, ely,
  uwy equal; shx, elx opposite) and its yaw = 0, base y = 0 are one constraint here: q equal
  to its mirror image (:meth:`~wholebody.constraints.LinearPosture.symmetric` with the mirror
  derived from the v5 joint axes, :meth:`~wholebody.trajopt.gait.Mirror.from_robot`), which
  also sets the base roll, the back's yaw and roll to 0 and pairs the v5 arm's seven joints
  (shz, shx, ely, elx, uwy, mwx, lwy); the neck is free. It holds within 1e-5 rad (or m):
  the v5 model's two sides are mirror images only to about 2e-6 m (its published joint
  origins; a random posture and its mirror image put the hands 1.8e-6 m from mirror images
  of each other), so exact symmetry with both hands exactly on the bar is infeasible by that
  much, and SLSQP failed on it ("positive directional derivative") where with 1e-5 it
  converges;
* the hand distance bound is stated per hand, |y| of each grasp point in [sqrt(0.8),
  sqrt(1.2)] / 2 (equivalent under the symmetry);
* "elx at least 0.1 from its limit": v5's l_arm_elx is in [0, 2.36] and r_arm_elx in
  [-2.36, 0], 0 the straight arm: l_arm_elx >= 0.1, r_arm_elx <= -0.1;
* the seed: the v5 standing posture with the arms raised sideways to the vertical
  (shx = +-pi/2, the other arm joints 0), moved so the hands are at the bar, and each hand
  carrying half the weight (the original: qstar with shx = +-pi/2, hand forces m g / 2).
"""

from __future__ import annotations

import numpy as np

from .. import statics
from ..constraints import ComBounds, GazeDirection, LinearPosture, PointInBox, PostureBounds
from ..errors import WholeBodyError
from ..robot import Robot, load_robot
from ..surfaces import Bar, GraspWrench, Plane
from ..trajopt.gait import Mirror

BAR_CENTERS = np.array([(0.0, 0.0, 2.5), (0.5, 0.0, 2.5), (0.9, 0.0, 2.5), (1.3, 0.0, 2.4), (1.9, 0.0, 2.4)])
BAR_WIDTH = 0.05                  # [m], the bars' square section
GRASP_HALF_SPAN = 0.9             # [m], 0.45 x the bar length, either side of the centre
BAR_AXIS = np.array([0.0, -1.0, 0.0])      # the bars' long axis (the original's rpy puts it along -y)
HANDS = ("l_hand_grasp", "r_hand_grasp")
GRASP_AXES = {"l_hand_grasp": (0.0, 0.0, 1.0), "r_hand_grasp": (0.0, 0.0, -1.0)}
GRASP_TOLERANCE = np.radians(15.0)
FORCE_MAX, TORQUE_AXIS, TORQUE_PERP = 1.5, 0.5, 0.05      # x m g (x 1 m for the torques)
COM_BELOW_BAR = 0.4               # [m]
HAND_DISTANCE_SQUARED = (0.8, 1.2)          # [m^2]
ELBOW_MARGIN = 0.1                # [rad] from the straight arm
HEAVY_MOTORS = ("kny", "aky", "akx")       # torque weight 100 (the others 1)
HEAVY_WEIGHT = 100.0
SYMMETRY_TOLERANCE = 1e-5         # [rad, m]: see the module docstring
TAKEOFF_STAGE_TOP, LANDING_STAGE_TOP = -0.10, -0.20      # [m], the stages' top surfaces
TAKEOFF_STAGE_X, LANDING_STAGE_X = (-2.2, -0.2), (3.35 - 1.0, 3.35 + 1.0)


class MonkeyBarsError(WholeBodyError, ValueError):
    """An ill-posed monkey-bar problem (names the bad setting and the valid range)."""


def bar(index: int, robot: Robot | None = None) -> Bar:
    """Bar ``index`` (0..4) as a grasp surface: its axis over the grasp span, the grasp wrench
    bounds of the original scaled by the robot's weight."""
    integer = isinstance(index, int | np.integer) and not isinstance(index, bool)
    if not integer or not 0 <= index < len(BAR_CENTERS):
        raise MonkeyBarsError(f"bar index must be an integer in 0..{len(BAR_CENTERS) - 1} (five bars), "
                              f"got {index!r}")
    robot = robot or load_robot("atlas")
    mg = robot.mass * 9.81
    c = BAR_CENTERS[index]
    half = GRASP_HALF_SPAN * -BAR_AXIS
    wrench = GraspWrench(FORCE_MAX * mg, TORQUE_AXIS * mg, TORQUE_PERP * mg)
    return Bar(c + half, c - half, BAR_WIDTH / 2, wrench,
               name=f"bar {index + 1}")


def stages() -> dict[str, Plane]:
    """The take-off and landing stages' top surfaces (level, mu = 1)."""
    return {"takeoff stage": Plane.ground(TAKEOFF_STAGE_TOP, 1.0, "takeoff stage"),
            "landing stage": Plane.ground(LANDING_STAGE_TOP, 1.0, "landing stage")}


def check_hands(robot: Robot, hands) -> tuple[str, ...]:
    """The grasping points, each a hand frame of ``HANDS``."""
    hands = tuple(hands)
    wrong = [h for h in hands if h not in HANDS]
    if wrong:
        raise MonkeyBarsError(f"a grasp is made by a hand frame, got {wrong}; hand frames: {list(HANDS)}")
    for h in hands:
        robot.frame(h)
    return hands


def hanging_seed(robot: Robot, index: int = 0) -> np.ndarray:
    """The standing posture with the arms raised sideways to the vertical, moved so that the
    hands are at bar ``index``."""
    from .. import kinematics as K

    q = robot.nominal_posture()
    for side, sign in (("l", 1.0), ("r", -1.0)):
        for joint in ("shz", "ely", "elx", "uwy", "mwx", "lwy"):
            q[robot.dof_index(f"{side}_arm_{joint}")] = 0.0
        q[robot.dof_index(f"{side}_arm_shx")] = sign * np.pi / 2
        q[robot.dof_index(f"{side}_arm_elx")] = sign * 2 * ELBOW_MARGIN
    hands = np.mean([K.point_position(robot, q, h) for h in HANDS], axis=0)
    q[3:6] += BAR_CENTERS[index] - hands
    return q


def hanging_constraints(robot: Robot, index: int = 0, hands=HANDS) -> list:
    """The kinematic constraints of the fixed point on bar ``index`` (module docstring)."""
    check_hands(robot, hands)
    b = bar(index, robot)
    out = [GazeDirection(robot, h, GRASP_AXES[h], BAR_AXIS, GRASP_TOLERANCE, name=f"{h} along the bar")
           for h in hands]
    out.append(ComBounds(robot, [-np.inf, -np.inf, -np.inf],
                         [np.inf, np.inf, b.start[2] - COM_BELOW_BAR], name="COM below the bar"))
    lo, hi = (np.sqrt(d) / 2 for d in HAND_DISTANCE_SQUARED)
    out += [PointInBox(robot, "l_hand_grasp", [-np.inf, lo, -np.inf], [np.inf, hi, np.inf],
                       name="left hand out"),
            PointInBox(robot, "r_hand_grasp", [-np.inf, -hi, -np.inf], [np.inf, -lo, np.inf],
                       name="right hand out")]
    out.append(PostureBounds(robot, ["l_arm_elx", "r_arm_elx", "l_leg_hpz", "r_leg_hpz", "l_leg_aky",
                                     "r_leg_aky"],
                             [ELBOW_MARGIN, -np.inf, 0.0, -0.2, 0.0, 0.0],
                             [np.inf, -ELBOW_MARGIN, 0.2, 0.0, np.inf, np.inf],
                             name="elbows, hip yaw, ankles"))
    out.append(LinearPosture.symmetric(robot, Mirror.from_robot(robot), tolerance=SYMMETRY_TOLERANCE))
    return out


def torque_weights(robot: Robot) -> dict[str, float]:
    return {n: HEAVY_WEIGHT for n in robot.dof_names[6:] if n.split("_")[-1] in HEAVY_MOTORS}


def hanging(index: int = 0, robot: Robot | None = None, hands=HANDS) -> statics.FixedPoint:
    """The hanging fixed point on bar ``index`` (module docstring): q, the hand forces and the
    joint torques, with DART's floating-base residual and the largest torque ratio."""
    robot = robot or load_robot("atlas")
    hands = check_hands(robot, hands)
    b = bar(index, robot)
    mg = robot.mass * 9.81
    return statics.solve(robot, {h: b for h in hands}, hanging_constraints(robot, index, hands),
                         torque_weights(robot), q_seed=hanging_seed(robot, index),
                         forces_seed={h: (0.0, 0.0, mg / len(hands)) for h in hands})


__all__ = ["BAR_CENTERS", "HANDS", "MonkeyBarsError", "bar", "check_hands", "hanging", "hanging_constraints",
           "hanging_seed", "stages", "torque_weights"]
