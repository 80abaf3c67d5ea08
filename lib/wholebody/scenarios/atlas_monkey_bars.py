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

from .. import kinematics as K
from .. import statics
from ..collision import WorldBox
from ..constraints import ComBounds, GazeDirection, LinearPosture, MinDistance, PointInBox, PostureBounds
from ..constraints import ComBounds as Com
from ..constraints import PointInBox as Box
from ..constraints import PostureBounds as Posture
from ..errors import WholeBodyError
from ..robot import Robot, load_robot
from ..surfaces import Bar, GraspWrench, Plane
from ..trajectory import SceneInfo, stitch
from ..trajopt import torques
from ..trajopt.complementarity import homotopy
from ..trajopt.costs import QuadraticCost
from ..trajopt.gait import Mirror
from ..trajopt.initial_guess import from_configurations
from ..trajopt.schedule import ContactSchedule
from ..trajopt.stages import StageLog, continuation, single
from ..trajopt.torques import WITHIN_LIMITS, limit_sets, selected_rows
from ..trajopt.transcription import Transcription
from ..verify import verify_trajectory
from .atlas_running import keep_bodies_apart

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
HANGING_APART = 0.005             # [m] every pair of bodies at the fixed point (the feet: 12.8 mm inside each
                                  # other without it, the hip yaws at 0.116 rad; with it 0.013)
TAKEOFF_STAGE_TOP, LANDING_STAGE_TOP = -0.10, -0.20      # [m], the stages' top surfaces
TAKEOFF_STAGE_X, LANDING_STAGE_X = (-2.2, -0.2), (3.35 - 1.0, 3.35 + 1.0)

# When a stance force acts (trajopt.contacts.CONTACT_FORCES): the paper's timing, a force at every
# stance knot, so a new grasp pulls over the interval in which the hand reaches the bar (the
# certificate's force-off-its-surface row). With "interval", the package's default, a grasp's
# force waits one knot, and SCP does not find the first swing feasible from its seed.
CONTACT_FORCES = "knot"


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


def world() -> list:
    """The bars and the two stages as world boxes (for pictures and collision models)."""

    boxes = [WorldBox(f"bar {i + 1}", tuple(c), (BAR_WIDTH, 2.0, BAR_WIDTH))
             for i, c in enumerate(BAR_CENTERS)]
    for name, top, (lo, hi) in (("takeoff stage", TAKEOFF_STAGE_TOP, TAKEOFF_STAGE_X),
                                ("landing stage", LANDING_STAGE_TOP, LANDING_STAGE_X)):
        boxes.append(WorldBox(name, (0.5 * (lo + hi), 0.0, top - 0.05), (hi - lo, 2.0, 0.1)))
    return boxes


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
                       name="right hand out"),
            MinDistance.self_collision(robot, HANGING_APART)]
    return out + hanging_posture(robot)


def hanging_posture(robot: Robot) -> list:
    """The original's posture rules of a hanging fixed point (the monkey bars' and the salmon
    ladder's): the elbows ELBOW_MARGIN from straight, the hip yaws (l in [0, 0.2], r in
    [-0.2, 0]) and ankle pitches (>= 0), and q its own mirror image within SYMMETRY_TOLERANCE."""
    joints = ["l_arm_elx", "r_arm_elx", "l_leg_hpz", "r_leg_hpz", "l_leg_aky", "r_leg_aky"]
    return [PostureBounds(robot, joints,
                          [ELBOW_MARGIN, -np.inf, 0.0, -0.2, 0.0, 0.0],
                          [np.inf, -ELBOW_MARGIN, 0.2, 0.0, np.inf, np.inf], name="elbows, hip yaw, ankles"),
            LinearPosture.symmetric(robot, Mirror.from_robot(robot), tolerance=SYMMETRY_TOLERANCE)]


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


def hanging_on(index: int, fixed_point: statics.FixedPoint) -> np.ndarray:
    """The fixed point's posture moved to bar ``index`` (a fixed point on bar 1 moved by the
    bars' offset: still static, and every stage starts where the last one ended)."""
    bar(index)
    q = np.array(fixed_point.q, float)
    q[3:6] += BAR_CENTERS[index] - BAR_CENTERS[0]
    return q


def _grasp_gaze(tr, robot, hand: str, knots) -> None:
    knots = list(knots)
    if knots:
        tr.add_constraint(GazeDirection(robot, hand, GRASP_AXES[hand], BAR_AXIS, GRASP_TOLERANCE,
                                        name=f"{hand} along the bar"), knots)


def _comddot_bounds(tr, limits) -> None:
    for axis, limit in enumerate(limits):
        tr.add_bound("rdd", "all", axis, -limit, limit)


# ------------------------------------------------------------------------------ the take-off

TAKEOFF_KNOTS = 12
TAKEOFF_FEET_DOWN, TAKEOFF_TOES_DOWN = range(0, 4), range(4, 6)   # 1-based 1..4 and 5..6
TAKEOFF_GRASP = range(8, 12)    # 1-based 9..12; flight at 7..8
TAKEOFF_H, TAKEOFF_FLIGHT_H, TAKEOFF_TIME = (0.08, 0.2), (0.1, 0.2), (1.0, 3.0)     # [s]
TAKEOFF_BASE_X = -0.4           # [m] bar 1's x - 0.4: where the robot stands on the stage
TAKEOFF_LIFT = 0.01             # [m] heels (from knot 5) and toes (from knot 7) above the stage
KNEE_BEND = 0.4                 # [rad] more than standing at knot 3
TORSO_UPRIGHT = 0.15            # [rad] at knots 1..9


def takeoff(fixed_point: statics.FixedPoint | None = None, robot: Robot | None = None):
    """The jump from the take-off stage to bar 1 (the original's mode 1), as (transcription,
    initial guess).

    N = 12; both feet flat on the stage (their four sole corners) at knots 1..4 (1-based),
    the toes only at 5..6, flight at 7..8, both hands on bar 1 at 9..12 (their force from
    knot 10: the first grasp knot only places them, as the original's active_knot); 1 to 3 s
    in steps of 0.08 to 0.2 s, 0.1 to 0.2 s over the flight; Qv = 1, Q_comddot = 1; q at knot 1
    standing on the stage with the base at x = -0.4, at knot 12 the hanging fixed point, v = 0
    at both; the grasp axes within 15 degrees of the bar at knots 9..11; heels 1 cm above the
    stage from knot 5 to 9 and toes from knot 7 to 9; the hands behind the bar at knot 8; the
    knees bent 0.4 rad more than standing at knot 3; the torso within 0.15 rad of upright at
    knots 1..9; the back's yaw within +-0.05 rad and its rate +-0.1 rad/s, the base's yaw
    +-0.1 rad, roll +-0.05 rad and roll rate +-0.1 rad/s; hip roll in [-0.07, 0.1] rad
    (mirrored for the right leg: v5's two hpx joints turn opposite ways) until the grasp (the
    original held it at every knot, its fixed point included; v5's fixed point has its hips at
    -+0.0745 rad, and with the range at every knot but the fixed last one SCP stalled at a
    violation of 4.5e-3); COM accelerations within g, g, 1.5 g."""

    robot = robot or load_robot("atlas")
    fp = fixed_point or hanging(0, robot)
    stage = stages()["takeoff stage"]
    n = TAKEOFF_KNOTS
    points = list(FEET) + list(HANDS)
    stance = np.zeros((len(points), n), bool)
    for j, point in enumerate(FEET):
        stance[j, list(TAKEOFF_FEET_DOWN) + (list(TAKEOFF_TOES_DOWN) if "toe" in point else [])] = True
    stance[len(FEET):, list(TAKEOFF_GRASP)] = True
    clearance = np.zeros((len(points), n))
    for j, point in enumerate(FEET):
        lifted = range(4, 9) if "heel" in point else range(6, 9)
        clearance[j, list(lifted)] = TAKEOFF_LIFT
    b = bar(0, robot)
    schedule = ContactSchedule(points, stance, {f: stage for f in FEET} | {h: b for h in HANDS})
    tr = Transcription(robot, n, schedule, TAKEOFF_H, TAKEOFF_TIME, mu=stage.mu, clearance=clearance,
                       terrain_height=stage.point[2], Qv=1.0, Q_comddot=1.0, contact_forces=CONTACT_FORCES)
    tr.add_bound("h", range(5, 8), 0, lower=TAKEOFF_FLIGHT_H[0], upper=TAKEOFF_FLIGHT_H[1])
    for dof, bound in (("back_bkz", 0.05), ("floating_base_rot_z", 0.1), ("floating_base_rot_x", 0.05)):
        tr.add_bound("q", "all", dof, -bound, bound)
    for dof, bound in (("back_bkz", 0.1), ("floating_base_rot_x", 0.1)):
        tr.add_bound("v", "all", dof, -bound, bound)
    before_grasp = range(TAKEOFF_GRASP[0])        # v5's fixed point has its hips at -+0.0745 rad
    tr.add_bound("q", before_grasp, "l_leg_hpx", -0.07, 0.1)
    tr.add_bound("q", before_grasp, "r_leg_hpx", -0.1, 0.07)
    q_stand = standing_on(robot, stage, TAKEOFF_BASE_X)
    tr.add_bound("q", [0], None, q_stand, q_stand)        # after the ranges: a bound replaces the last
    tr.add_bound("q", [n - 1], None, fp.q, fp.q)
    tr.add_bound("v", [0, n - 1], None, 0.0, 0.0)
    for hand in HANDS:
        tr.add_bound("F", TAKEOFF_GRASP[0], hand, 0.0, 0.0)
        _grasp_gaze(tr, robot, hand, TAKEOFF_GRASP[:-1])
        tr.add_constraint(Box(robot, hand, [-np.inf] * 3, [b.start[0], np.inf, np.inf],
                              name=f"{hand} behind the bar"), [7])
    _comddot_bounds(tr, COMDDOT_LIMIT)
    knees = ["l_leg_kny", "r_leg_kny"]
    bent = q_stand[[robot.dof_index(k) for k in knees]] + KNEE_BEND
    tr.add_constraint(Posture(robot, knees, bent, np.inf, name="knees bent"), [2])
    tr.add_constraint(GazeDirection(robot, "utorso", (0, 0, 1), (0, 0, 1), TORSO_UPRIGHT,
                                    name="torso upright"), range(9))
    s = np.clip((np.arange(n) - TAKEOFF_TOES_DOWN[-1]) / (n - 1 - TAKEOFF_TOES_DOWN[-1]), 0.0, 1.0)[:, None]
    s = 3 * s ** 2 - 2 * s ** 3
    q = (1 - s) * q_stand + s * fp.q
    return tr, np.clip(from_configurations(tr, q, 0.15), tr.lower, tr.upper)


# ------------------------------------------------------------------------------- the swings

SWING_KNOTS = 15
# 1-based in the original: the left hand on the old bar 1..3 and on the new one 6..15, the right
# hand on the old bar 1..9 and on the new one 12..15 (the left hand leads)
SWING_GRASPS = {"l_hand_grasp": (range(0, 3), range(5, 15)), "r_hand_grasp": (range(0, 9), range(11, 15))}
SWING_H, SWING_TIME = (0.02, 0.2), (0.5, 2.0)        # [s]
SWING_COMDDOT = (9.81 / 2, 9.81 / 2, 1.5 * 9.81)     # [m/s^2]
COM_BELOW_BARS = 0.3            # [m] below the higher of the two bars


def swing(index: int, fixed_point: statics.FixedPoint | None = None, robot: Robot | None = None):
    """The swing from bar ``index`` to bar ``index + 1`` (index 0..3; the original's planBarSwing,
    modes 2, 4, 5, 7), as (transcription, initial guess).

    N = 15; the left hand leads (SWING_GRASPS: each hand on the old bar, then on the new one,
    with single-hand phases between); 0.5 to 2 s in steps of 0.02 to 0.2 s; Q = 1 toward the
    start posture (base x and y free), Qv = 0.1, Q_comddot = 1; q at the first knot the hanging
    fixed point on the old bar, at the last the same on the new bar, v = 0 at both; the grasp
    axes within 15 degrees of the bar at every grasp knot but the first (a grasp keeps its point
    fixed: on the bar's axis, not sliding along it); the COM at least 0.3 m below the higher
    bar; COM accelerations within g/2, g/2, 1.5 g. The initial guess: the start posture moved
    to the end one."""

    integer = isinstance(index, int | np.integer) and not isinstance(index, bool)
    if not integer or not 0 <= index < len(BAR_CENTERS) - 1:
        raise MonkeyBarsError(f"a swing starts at bar index 0..{len(BAR_CENTERS) - 2} (to the next bar), "
                              f"got {index!r}")
    robot = robot or load_robot("atlas")
    fp = fixed_point or hanging(0, robot)
    old, new = bar(index, robot), bar(index + 1, robot)
    n = SWING_KNOTS
    stance = np.zeros((2, n), bool)
    surfaces = {}
    for j, (hand, (on_old, on_new)) in enumerate(SWING_GRASPS.items()):
        stance[j, list(on_old) + list(on_new)] = True
        surfaces[hand] = [(old, on_old), (new, on_new)]
    q0, q1 = hanging_on(index, fp), hanging_on(index + 1, fp)
    Q = np.ones(robot.nq)
    Q[[robot.dof_index("floating_base_pos_x"), robot.dof_index("floating_base_pos_y")]] = 0.0
    tr = Transcription(robot, n, ContactSchedule(list(HANDS), stance, surfaces), SWING_H, SWING_TIME,
                       clearance=-np.inf, q_nominal=q0, Q=Q, Qv=0.1, Q_comddot=1.0,
                       contact_forces=CONTACT_FORCES)
    tr.add_bound("q", [0], None, q0, q0)
    tr.add_bound("q", [n - 1], None, q1, q1)
    tr.add_bound("v", [0, n - 1], None, 0.0, 0.0)
    _comddot_bounds(tr, SWING_COMDDOT)
    for hand, (on_old, on_new) in SWING_GRASPS.items():
        _grasp_gaze(tr, robot, hand, [k for k in list(on_old) + list(on_new) if 0 < k < n - 1])
    top = max(old.start[2], new.start[2]) - COM_BELOW_BARS
    tr.add_constraint(Com(robot, [-np.inf] * 3, [np.inf, np.inf, top], name="COM below the bars"), range(n))
    s = np.linspace(0.0, 1.0, n)[:, None]
    q = (1 - s) * q0 + s * q1

    return tr, np.clip(from_configurations(tr, q, SWING_TIME[1] / (n - 1) / 2), tr.lower, tr.upper)


# ------------------------------------------------------------------------------ the landing

LANDING_KNOTS = 14
HANDS_ON = range(0, 6)          # knots 1..6 (1-based): the hands on bar 5
FEET_FREE = range(8, 13)        # knots 9..13: the feet may land (complementarity)
FEET = ("l_foot_toe_in", "l_foot_toe_out", "l_foot_heel_in", "l_foot_heel_out",
        "r_foot_toe_in", "r_foot_toe_out", "r_foot_heel_in", "r_foot_heel_out")
LANDING_CENTER = np.array([3.35, 0.0])      # [m] the landing stage's centre (bar 5 + 1.45 in x)
FOOT_BOX_HALF = 0.95            # [m] the feet land within this of the centre in x and y
SWING_H, FREE_H = (0.05, 0.2), (1e-4, 0.2)  # [s] time steps before and after knot 9
LANDING_TIME = (1.0, 3.0)       # [s]
TERMINAL_WEIGHT = 10.0          # the terminal posture cost (base x, y and yaw free)
TORSO_TILT = 0.25               # [rad] utorso's z axis from vertical at the last knot
COMDDOT_LIMIT = (9.81, 9.81, 1.5 * 9.81)    # [m/s^2]
GUESS_STEP = 0.1                # [s]


def landing(fixed_point: statics.FixedPoint | None = None, scheduled: bool = False,
            robot: Robot | None = None):
    """The landing from bar 5 onto the landing stage (the original's mode 6, or with
    ``scheduled`` its mode 3 with the same costs and constraints), as (transcription,
    initial guess).

    Mode 6: N = 14; the hands on bar 5 at knots 1..6 (1-based); the four sole corners of each
    foot unscheduled on the stage at knots 9..13 (complementarity: the solver decides when
    each lands) and in stance at knot 14; time steps in [0.05, 0.2] s before knot 9 and in
    [1e-4, 0.2] s after, 1 to 3 s in all; Qv = 0.1, Q_comddot = 1, no posture or force cost,
    and a terminal posture cost of 10 toward the standing posture on the stage (base x, y and
    yaw free); q at knot 1 the hanging fixed point (of bar 1) moved to bar 5, v = 0 at both
    ends; the grasp axes
    within 15 degrees of the bar at knots 2..6; every foot corner above the stage top before
    knot 9 and within 0.95 m of its centre in x and y from knot 9; COM accelerations within
    g, g, 1.5 g; the torso within 0.25 rad of upright at knot 14. With ``scheduled`` (mode 3):
    the toes land at knot 9 and the heels at knot 11, then stay.

    Adaptations: the standing posture on the stage is the v5 model's nominal posture moved
    down onto the stage top (the original: v3's qstar); the stage is a plane (its top), so
    a foot corner cannot go below it anywhere (the original's corners held z >= top too);
    mode 3's symmetry, torso and foot-separation extras are not added, so that the two
    modes differ only in the schedule."""

    robot = robot or load_robot("atlas")
    fp = fixed_point or hanging(0, robot)
    q_start = hanging_on(4, fp)
    n = LANDING_KNOTS
    stage = stages()["landing stage"]
    points = list(HANDS) + list(FEET)
    stance = np.zeros((len(points), n), bool)
    stance[:2, list(HANDS_ON)] = True
    stance[2:, n - 1] = True
    free = {}
    if scheduled:
        for j, point in enumerate(FEET, 2):
            stance[j, (FEET_FREE[0] if "toe" in point else FEET_FREE[0] + 2):] = True
    else:
        free = {point: (stage, FEET_FREE) for point in FEET}
    b = bar(4, robot)
    schedule = ContactSchedule(points, stance, {h: b for h in HANDS} | {f: stage for f in FEET}, free)
    tr = Transcription(robot, n, schedule, FREE_H, LANDING_TIME, mu=stage.mu, clearance=0.0,
                       terrain_height=stage.point[2], Qv=0.1, Q_comddot=1.0, contact_forces=CONTACT_FORCES)
    tr.add_bound("h", range(FEET_FREE[0]), 0, lower=SWING_H[0], upper=SWING_H[1])
    tr.add_bound("q", [0], None, q_start, q_start)
    tr.add_bound("v", [0, n - 1], None, 0.0, 0.0)
    _comddot_bounds(tr, COMDDOT_LIMIT)
    for hand in HANDS:
        _grasp_gaze(tr, robot, hand, HANDS_ON[1:])
    lo, hi = LANDING_CENTER - FOOT_BOX_HALF, LANDING_CENTER + FOOT_BOX_HALF
    for foot in FEET:
        body, offset = robot.point_on_body(foot)
        tr.add_constraint(Box(robot, body, [lo[0], lo[1], -np.inf], [hi[0], hi[1], np.inf], point=offset,
                              name=f"{foot} over the stage"), list(range(FEET_FREE[0], n)))
    tr.add_constraint(GazeDirection(robot, "utorso", (0, 0, 1), (0, 0, 1), TORSO_TILT, name="torso upright"),
                      [n - 1])
    stand = standing_on(robot, stage)
    weights = np.full(robot.nq, TERMINAL_WEIGHT)
    for name in ("floating_base_pos_x", "floating_base_pos_y", "floating_base_rot_z"):
        weights[robot.dof_index(name)] = 0.0
    tr.add_cost(QuadraticCost.tracking("terminal posture", tr.layout, "q", [n - 1], weights, stand))
    return tr, landing_guess(tr, q_start, stand)


def standing_on(robot: Robot, plane: Plane, x: float | None = None) -> np.ndarray:
    """The nominal standing posture with its soles on ``plane`` (level), the base at ``x``
    (default: 0.45 m before the landing stage's centre)."""
    q = robot.nominal_posture()
    q[3:5] = [LANDING_CENTER[0] - 0.45 if x is None else x, 0.0]
    q[5] += plane.point[2]
    return q


def landing_guess(tr, q_start, q_stand) -> np.ndarray:
    """The hanging posture held while the hands are on the bar, then the configuration moved
    smoothly to standing on the stage, h = GUESS_STEP (:func:`~wholebody.trajopt.initial_guess.
    from_configurations`)."""

    n, release = tr.N, HANDS_ON[-1]
    q = np.empty((n, tr.robot.nq))
    for k in range(n):
        s = 0.0 if k <= release else (k - release) / (n - 1 - release)
        s = 3 * s ** 2 - 2 * s ** 3
        q[k] = (1 - s) * q_start + s * q_stand
    return np.clip(from_configurations(tr, q, GUESS_STEP), tr.lower, tr.upper)


# ------------------------------------------------------------------------ planning the stages

STAGES = ("takeoff", "swing 1", "swing 2", "swing 3", "swing 4", "landing")
# The landing's solve within the limits has all its torque and residual rows from the start
# (rows_from): with rows only where a torque came within 0.8 of its limit (the other stages'), the
# second round stalled at 2.5e-6 on the complementarity's slip x force rows (at 0.5, the first
# round ended at 1.0e-6); with all of them one round converged, 63 iterations.
ROWS_FROM = {"landing": 0.0}    # the other stages': torques.ROWS_FROM
JOIN_TOLERANCE = 1e-6           # [rad, m] a planned stage's hanging end from the sequence's fixed point
METHOD = "scp"


def stage(name: str, fixed_point: statics.FixedPoint | None = None, robot: Robot | None = None,
          scheduled: bool = False):
    """(transcription, initial guess) of the stage ``name`` of STAGES (``scheduled``: the
    landing's mode 3 instead of its complementarity)."""
    if name not in STAGES:
        raise MonkeyBarsError(f"unknown monkey-bar stage {name!r}; stages: {list(STAGES)}")
    robot = robot or load_robot("atlas")
    fp = fixed_point or hanging(0, robot)
    if name == "takeoff":
        tr, x0 = takeoff(fp, robot)
    elif name == "landing":
        tr, x0 = landing(fp, scheduled, robot)
    else:
        tr, x0 = swing(int(name.split()[1]) - 1, fp, robot)
    tr.scene = scene_info({"stage": name, "scheduled": scheduled})
    return tr, x0


def scene_info(parameters: dict, name: str = "monkey_bars") -> SceneInfo:
    """What a plan of the monkey bars is (one stage, or a sequence), with the bars and the
    stages as its world."""
    return SceneInfo(name, parameters, tuple(shape.describe() for shape in world()))


def plan_stage(name: str, fixed_point: statics.FixedPoint | None = None, robot: Robot | None = None,
               torque_limits: bool = True, scheduled: bool = False, method: str = METHOD, callback=None,
               **options) -> StageLog:
    """Plan a stage: the paper's problem from the stage's initial guess (the landing by the
    homotopy of :func:`~wholebody.trajopt.complementarity.homotopy`, eps to 0), then, with
    ``torque_limits``, the same problem within the v5 robot's limits, from there: no bodies
    inside each other at and between the knots (:func:`add_limits`), the joint torques within
    their effort limits and each entry of the floating-base residual within
    LIMITS_RESIDUAL_BOUND (the paper's plans need up to 5.8 times the v5 wrists' 25 N m; within
    the limits alone, the scheduled landing's residual was 0.39 m g; docs/scenes/monkey_bars.md).
    Returns the stage's solves, a
    :class:`~wholebody.trajopt.stages.StageLog` called ``name`` (``callback`` receives each
    record as it ends)."""

    tr, x0 = stage(name, fixed_point, robot, scheduled)
    rows_from = ROWS_FROM.get(name, torques.ROWS_FROM)
    solves = _stage_solves(tr, x0, torque_limits, rows_from, {"method": method, **options})
    return continuation(solves, callback, StageLog(name=name))


def _stage_solves(tr, x0, torque_limits: bool, rows_from: float, options: dict):
    if tr.unscheduled:
        record = yield from homotopy(tr, x0, options=options)
    else:
        record = yield from single("the paper's problem", tr, x0, options)
    if torque_limits and record.result.success:
        add_limits(tr)
        csets = limit_sets(tr.robot)
        yield from selected_rows(tr, record.result.x, csets, rows_from, name=WITHIN_LIMITS, options=options)


def add_limits(tr: Transcription) -> None:
    """What the paper's stages leave free and the v5 robot cannot: no two bodies inside each
    other at the knots and between them (:func:`~.atlas_running.keep_bodies_apart`; without
    them, and from a fixed point that did not keep its bodies apart, the feet passed 27 mm into
    each other)."""
    keep_bodies_apart(tr)


def plan_sequence(names=STAGES, robot: Robot | None = None, torque_limits: bool = True, report=None,
                  planned=(), **options):
    """The stages of ``names`` planned one after the other, each from its own guess (every
    stage starts where the one before ends: the fixed point moved to its bar), each reported
    in one line through ``report`` as it ends. ``planned``: stages already planned by
    :func:`plan_stage` with the same settings (StageLogs, each called by its stage), used as
    they are instead of planning them again (the solves are deterministic, so the sequence is
    the one it would plan). Returns (the stages' logs, the stitched trajectory, the jumps in q,
    v and H at each join; :func:`wholebody.trajectory.stitch`)."""

    robot = robot or load_robot("atlas")
    fp = hanging(0, robot)
    done = _planned_stages(planned, names, fp, torque_limits)
    plans = []
    for name in names:
        plan = done.get(name) or plan_stage(name, fp, robot, torque_limits, **options)
        plans.append(plan)
        if report is not None:
            again = " (planned before)" if name in done else ""
            report(f"  {name}: {plan.result.status()}, {plan.iterations} iterations, {plan.time_s:.0f} s"
                   f"{again}, largest violation {plan.result.max_violation:.1e}")
        if plan.interrupted:
            break
    traj, jumps = stitch([p.trajectory() for p in plans])
    traj.scene = scene_info({"stages": list(names), "torque_limits": torque_limits})
    return plans, traj, jumps


def _planned_stages(planned, names, fp: statics.FixedPoint, torque_limits: bool) -> dict[str, StageLog]:
    """{stage name: its log} of ``planned``, each checked to be that stage of this sequence:
    a stage of ``names``, planned once, to its end, by complementarity (the landing), with the
    torque rounds iff ``torque_limits``, and from the fixed point ``fp`` (its hanging end within
    JOIN_TOLERANCE of it)."""
    done = {}
    for log in planned:
        name = getattr(log, "name", None)
        if not isinstance(log, StageLog) or name not in names:
            raise MonkeyBarsError(f"a planned stage is a StageLog of plan_stage called by a stage of the "
                                  f"sequence {list(names)}, got {name!r}")
        problems = []
        if name in done:
            problems.append("given twice")
        if not log.success or log.interrupted:
            problems.append(f"its last solve ended {log.result.status() if log else 'before any'}")
        if log and log.problem.scene.parameters.get("scheduled"):
            problems.append("it is the scheduled landing (the sequence lands by complementarity)")
        if any(record.name == WITHIN_LIMITS for record in log) != torque_limits:
            problems.append(f"the torque rounds {'missing' if torque_limits else 'present'} "
                            f"(torque_limits={torque_limits})")
        if log and log.success and _hanging_end_gap(name, log, fp) > JOIN_TOLERANCE:
            problems.append("planned from another fixed point (its hanging end is not this sequence's)")
        if problems:
            raise MonkeyBarsError(f"planned stage {name!r} cannot stand in the sequence: "
                                  f"{'; '.join(problems)}")
        done[name] = log
    return done


def _hanging_end_gap(name: str, log: StageLog, fp: statics.FixedPoint) -> float:
    """How far the stage's hanging end (the take-off's last knot, another stage's first) is in
    q from the fixed point ``fp`` moved to its bar."""
    q = log.problem.layout.get(log.result.x, "q")
    if name == "takeoff":
        return float(np.abs(q[-1] - hanging_on(0, fp)).max())
    index = 4 if name == "landing" else int(name.split()[1]) - 1
    return float(np.abs(q[0] - hanging_on(index, fp)).max())


__all__ = ["BAR_CENTERS", "HANDS", "MonkeyBarsError", "add_limits", "bar", "check_hands", "hanging",
           "hanging_constraints", "hanging_on", "hanging_posture", "hanging_seed", "landing",
           "landing_guess", "stages", "standing_on", "swing", "world", "takeoff", "STAGES",
           "plan_sequence", "plan_stage", "stage", "torque_weights"]


def certificate(traj, robot: Robot | None = None):
    """The plan certificate of a monkey-bar motion (:func:`wholebody.verify.verify_trajectory`),
    with its bodies checked against each other at and between the knots (the stages keep no
    self-collision rows)."""
    robot = robot or load_robot(traj.robot)
    return verify_trajectory(robot, traj, apart=[MinDistance.self_collision(robot)])
