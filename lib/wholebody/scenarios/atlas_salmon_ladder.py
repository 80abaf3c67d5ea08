"""Atlas on the salmon ladder (the paper's Fig. 6; testSalmonBar.m of the 2014 MATLAB
planner): hanging from a bar that rests on two rungs, the robot throws the bar up and catches
the next pair of rungs, 0.4 m higher.

Every number and its source: ``docs/scenes/salmon_ladder.md``. Two poles at x = 0, y = +-1
(front faces at x = -0.025); rungs at x = -0.07 pitched 30 degrees, rung 1 at z = 2.5 and rung
2 at 2.9; the bar (radius 0.025 m) rests in the corner of a pole and a rung, its centre line
at x = -0.05, z = 2.5462 on rung 1 (2.9462 on rung 2). The bar is not a body: it is held
rigidly by both hands, and the poles and rungs push on it, mu = 1.5.

Adaptations from the original's Atlas v3 (34 DOF) to this project's Atlas v5 (36 DOF), and
of the model:

* the original applied the pole and rung forces at fixed world points (the bar's contact
  points at rest). Here the bar's two ends are contact points carried by the hands
  (``bar_robot``: a contact set on the hand bodies, on each grasp frame's z axis, where the
  bar's centre line meets the poles), spheres of the bar's radius: a sphere there touches the
  pole's face and the rung's tilted face at once, so each end is two contact points, one per
  surface (the pole: a plane with normal -x; the rung: a plane tilted 30 degrees about y).
  The forces act at the bar's centre line instead of its surface, 0.025 m away;
* the hands hold the bar 2 HAND_HALF_SPAN = 1 m apart (the original searched 1 to 2 m for
  its fixed point, then kept that distance), coaxial at every knot: each hand's point on the
  other's grasp axis (its x and y in the other's grasp frame zero). Stated as a cone (the
  axis within 1 degree of the other hand, as a gaze), SCP stalled on the hop: a cone near its
  axis is flat, and its linearization says little;
* the fixed point (:func:`hanging`): the monkey bars' (:mod:`.atlas_monkey_bars`) with the
  original's salmon-ladder changes: the bar on rung 1, COM y = 0 (by the symmetry) and COM z
  <= 2.0, the torque weights 100 also on the back;
* the hop's terminal posture cost pulls toward the start posture moved up to rung 2 (the
  original's b = 0 pulled toward q = 0, base height included).

The hop as the paper states it converges; its whole-body floating-base residual (how far the
plan is from rigid-body dynamics under its own contact forces) is then 0.17 to 0.29 m g.
With that residual held within 0.2 m g, its joint torques, each end force of the bar put
through one wrist, are 15.6 times the wrists' 25 N m. But the hands hold one rigid bar: a
rigid loop (``Robot.add_rigid_loop``, :mod:`wholebody.loops`) through which they pass an
internal wrench that moves nothing and that the torques may choose; with it the same motion
needs 1.53 times the limits (an elbow and a shoulder at take-off). :func:`plan` (``wholebody
plan atlas --scene salmon_ladder``, notebook 08) solves the paper's problem and then again
within the model's limits: every joint torque within its effort limit, the joints within
their velocity limits, no bodies inside each other at and between the knots, the residual
within LIMITS_RESIDUAL_BOUND (``docs/scenes/salmon_ladder.md`` has the numbers).
"""

from __future__ import annotations

import numpy as np

from .. import kinematics as K
from .. import statics
from ..collision import WorldBox
from ..constraints import ComBounds, LinearPosture, MinDistance, PointDistance, PointInBox
from ..errors import WholeBodyError
from ..robot import Robot, load_robot
from ..surfaces import Plane
from ..trajectory import SceneInfo
from ..trajopt import torques
from ..trajopt.bounds import add_velocity_limits
from ..trajopt.costs import QuadraticCost
from ..trajopt.gait import Mirror
from ..trajopt.initial_guess import from_configurations
from ..trajopt.schedule import ContactSchedule
from ..trajopt.stages import StageLog, continuation, single
from ..trajopt.transcription import Transcription
from ..verify import verify_trajectory
from .atlas_monkey_bars import HANDS, SYMMETRY_TOLERANCE, hanging_posture, hanging_seed
from .atlas_running import keep_bodies_apart

POLE_FACE_X = -0.025            # [m] the poles' face toward the robot
POLE_Y = 1.0                    # [m] the poles at y = +-1
BAR_RADIUS = 0.025              # [m]
RUNG_X, RUNG_Z = -0.07, (2.5, 2.9)       # [m] the rungs' centres
RUNG_TILT = 30.0                # [deg] about y
MU = 1.5
HAND_HALF_SPAN = 0.5            # [m] each hand this far from the middle of the bar
COM_BELOW_RUNG = 0.5            # [m] the fixed point's COM below rung 1
# [m g] the floating-base residual the hop is re-solved within (the certificate allows 0.25):
# the paper's problem left 0.17 or 0.29 m g as its fixed point moved by rounding (measured)
RESIDUAL_BOUND = torques.RESIDUAL_BOUND
HEAVY = ("bkx", "bky", "bkz", "kny", "aky", "akx")
HOP_KNOTS = 14
ON_RUNG_1, ON_RUNG_2 = range(0, 6), range(9, 14)     # 1-based 1..6 and 10..14; flight 7..9
HOP_H, FLIGHT_H, HOP_TIME = (0.02, 0.15), (0.05, 0.12), (0.5, 2.0)     # [s]
FORCE_WEIGHT = 10.0             # Q_contact_force x (m g)^2
TERMINAL_WEIGHT = 5.0
ROLL_LIMIT = 0.4                # [rad] the base's roll at knots 2..13
METHOD = "scp"
LIMITS_RESIDUAL_BOUND = torques.LIMITS_RESIDUAL_BOUND   # [m g] per entry, with the torques within limits


class SalmonLadderError(WholeBodyError, ValueError):
    """An ill-posed salmon-ladder problem (names the bad setting)."""


def bar_rest(rung: int) -> tuple[float, float]:
    """(x, z) [m] of the bar's centre line resting on rung ``rung`` (0 or 1): in the corner of
    the pole's face and the rung's tilted face, the original's formulas."""
    if rung not in (0, 1):
        raise SalmonLadderError(f"the ladder has rungs 0 and 1, got {rung!r}")
    z_int = RUNG_Z[rung] - (-RUNG_X - 0.025) / np.sqrt(3) + 2 * 0.025 / np.sqrt(3)
    return POLE_FACE_X - BAR_RADIUS, z_int + np.sqrt(3) * BAR_RADIUS


def surfaces(rung: int) -> dict[str, Plane]:
    """The pole face and the rung face the bar rests on at rung ``rung``."""
    x, z = bar_rest(rung)
    tilt = np.radians(RUNG_TILT)
    normal = np.array([np.sin(tilt), 0.0, np.cos(tilt)])
    rung_point = np.array([x, 0.0, z]) - BAR_RADIUS * normal       # the sphere around the centre touches it
    return {"pole": Plane((POLE_FACE_X, 0.0, 0.0), (-1.0, 0.0, 0.0), MU, "pole faces"),
            "rung": Plane(rung_point, normal, MU, f"rung {rung + 1} faces")}


def world() -> list:
    """The two poles and the four rungs as world boxes (for pictures)."""

    tilt = np.radians(RUNG_TILT)
    pitch = np.array([[np.cos(tilt), 0.0, np.sin(tilt)], [0.0, 1.0, 0.0], [-np.sin(tilt), 0.0, np.cos(tilt)]])
    boxes = [WorldBox(f"pole {side}", (0.0, sign * POLE_Y, 2.0), (0.05, 0.05, 4.0))
             for side, sign in (("left", 1.0), ("right", -1.0))]
    for i, z in enumerate(RUNG_Z):
        for side, sign in (("left", 1.0), ("right", -1.0)):
            boxes.append(WorldBox(f"rung {i + 1} {side}", (RUNG_X, sign * POLE_Y, z), (0.06, 0.05, 0.05),
                                  pitch))
    return boxes


BAR_POINTS = {"l_bar_pole": "l_hand_grasp", "l_bar_rung": "l_hand_grasp",
              "r_bar_pole": "r_hand_grasp", "r_bar_rung": "r_hand_grasp"}


def bar_robot(robot: Robot | None = None) -> Robot:
    """Atlas with the bar's ends as contact points (module docstring): on each grasp frame's
    z axis, -(POLE_Y - HAND_HALF_SPAN) from the grasp point (the l and r grasp z axes point
    to -y and +y with the arms raised), spheres of the bar's radius; and the bar between the
    grasp frames as a rigid loop (:meth:`~wholebody.robot.Robot.add_rigid_loop`)."""
    robot = robot or load_robot("atlas")
    if "salmon bar" in robot.contact_points:
        return robot
    points = {}
    for name, frame in BAR_POINTS.items():
        f = robot.frame(frame)
        along = f.offset[:3, :3] @ np.array([0.0, 0.0, -(POLE_Y - HAND_HALF_SPAN)])
        points[name] = (f.body, f.offset[:3, 3] + along, BAR_RADIUS)
    robot.add_contact_set("salmon bar", points)
    robot.add_rigid_loop("salmon bar", *HANDS)
    return robot


def hand_constraints(robot: Robot) -> list:
    """The hands hold one rigid bar: 2 HAND_HALF_SPAN apart, each grasp axis pointing at the
    other hand."""
    out = [PointDistance(robot, "l_hand_grasp", "r_hand_grasp", 2 * HAND_HALF_SPAN, 2 * HAND_HALF_SPAN,
                         name="hands one bar apart")]
    for hand, other in (("l_hand_grasp", "r_hand_grasp"), ("r_hand_grasp", "l_hand_grasp")):
        out.append(PointInBox(robot, other, [0.0, 0.0, -np.inf], [0.0, 0.0, np.inf], relative_to=hand,
                              name=f"{other} on the axis of {hand}"))
    return out


def hanging(robot: Robot | None = None) -> statics.FixedPoint:
    """The fixed point on rung 1: the bar's ends on the pole and rung faces with their forces,
    the hands one bar apart and coaxial, symmetric (within 1e-5), COM at least 0.5 m below the
    rung, the monkey bars' elbow, hip-yaw and ankle bounds, torque weights 100 on the back,
    knees and ankles."""
    robot = bar_robot(robot)
    faces = surfaces(0)
    supports = {name: faces[name.split("_")[-1]] for name in BAR_POINTS}
    constraints = hand_constraints(robot)
    constraints.append(ComBounds(robot, [-np.inf] * 3, [np.inf, np.inf, RUNG_Z[0] - COM_BELOW_RUNG],
                                 name="COM below the rung"))
    constraints += hanging_posture(robot)
    weights = {n: 100.0 for n in robot.dof_names[6:] if n.split("_")[-1] in HEAVY}
    x, z = bar_rest(0)
    seed = hanging_seed(robot)
    mid = np.mean([_point(robot, seed, h) for h in HANDS], axis=0)
    seed[3:6] += np.array([x, 0.0, z]) - mid
    mg = robot.mass * 9.81
    return statics.solve(robot, supports, constraints, weights, q_seed=seed,
                         forces_seed={name: (0.0, 0.0, mg / 4) for name in BAR_POINTS}, torque_limits=True)


def _point(robot, q, frame):
    return K.point_position(robot, q, frame)


def hop(fixed_point: statics.FixedPoint | None = None, robot: Robot | None = None):
    """The hop from rung 1 to rung 2 (the original's climbOneStep), as (transcription, initial
    guess).

    N = 14; the bar on rung 1 at knots 1..6 (1-based), in flight at 7..9, on rung 2 at 10..14
    (its forces from knot 11: the landing knot only places it); 0.5 to 2 s in steps of 0.02 to
    0.15 s, 0.05 to 0.12 s over the flight; Q = 1 toward the start posture (base x and y
    free), Qv = 0.1, Q_comddot = 1, forces weighted 10 / (m g)^2 per N^2, a terminal posture
    cost of 5 toward the start posture moved up a rung; q at the first knot the fixed point, v
    = 0 at both ends and no COM acceleration at the last; the hands one bar apart and coaxial at
    every knot; in flight the hands clear the poles (x <= -0.11 at knots 7 and 8, <= -0.08 at
    9) and are above rung 2's rest height + 0.01 at knot 9; symmetric arms at knots 2..10 (within
    1e-5 rad: exactly, with the hands exactly coaxial, SCP stalled 3e-6 short, the v5 model's
    sides being mirror images to 2e-6 m only);
    the base's roll within 0.4 rad at 2..13 and 0 at 14."""

    robot = bar_robot(robot)
    fp = fixed_point or hanging(robot)
    n = HOP_KNOTS
    points = list(BAR_POINTS)
    stance = np.zeros((len(points), n), bool)
    stance[:, list(ON_RUNG_1) + list(ON_RUNG_2)] = True
    low, high = surfaces(0), surfaces(1)
    schedule = ContactSchedule(points, stance, {
        name: [(low[name.split("_")[-1]], ON_RUNG_1), (high[name.split("_")[-1]], ON_RUNG_2)]
        for name in points})
    q0 = fp.q
    q1 = q0.copy()
    q1[5] += bar_rest(1)[1] - bar_rest(0)[1]
    Q = np.ones(robot.nq)
    Q[[robot.dof_index("floating_base_pos_x"), robot.dof_index("floating_base_pos_y")]] = 0.0
    mg = robot.mass * 9.81
    tr = Transcription(robot, n, schedule, HOP_H, HOP_TIME, mu=MU, clearance=-np.inf, q_nominal=q0, Q=Q,
                       Qv=0.1, Q_comddot=1.0, Q_force=FORCE_WEIGHT / mg ** 2)
    tr.add_bound("h", range(ON_RUNG_1[-1], ON_RUNG_2[0]), 0, lower=FLIGHT_H[0], upper=FLIGHT_H[1])
    tr.add_bound("q", range(1, n - 1), "floating_base_rot_x", -ROLL_LIMIT, ROLL_LIMIT)
    tr.add_bound("q", [n - 1], "floating_base_rot_x", 0.0, 0.0)
    tr.add_bound("q", [0], None, q0, q0)
    tr.add_bound("v", [0, n - 1], None, 0.0, 0.0)
    tr.add_bound("rdd", [n - 1], None, 0.0, 0.0)
    for name in points:
        tr.add_bound("F", ON_RUNG_2[0], name, 0.0, 0.0)
    for c in hand_constraints(robot):
        tr.add_constraint(c, range(n))
    x2, z2 = bar_rest(1)
    for hand in HANDS:
        for knots, x_max in (([6, 7], -0.11), ([8], -0.08)):
            tr.add_constraint(PointInBox(robot, hand, [-np.inf] * 3, [x_max, np.inf, np.inf],
                                         name=f"{hand} clear of the poles {knots}"), knots)
        tr.add_constraint(PointInBox(robot, hand, [-np.inf, -np.inf, z2 + 0.01], [np.inf] * 3,
                                     name=f"{hand} above rung 2"), [8])
    arms = [n_ for n_ in robot.dof_names if "_arm_" not in n_]
    symmetric = LinearPosture.symmetric(robot, Mirror.from_robot(robot), skip=arms,
                                        tolerance=SYMMETRY_TOLERANCE, name="arm symmetry")
    tr.add_constraint(symmetric, range(1, 10))
    weights = np.full(robot.nq, TERMINAL_WEIGHT)
    weights[[robot.dof_index("floating_base_pos_x"), robot.dof_index("floating_base_pos_y")]] = 0.0
    tr.add_cost(QuadraticCost.tracking("terminal posture", tr.layout, "q", [n - 1], weights, q1))
    tr.scene = SceneInfo("salmon_ladder", {"stage": "hop"}, tuple(shape.describe() for shape in world()))
    s = np.clip((np.arange(n) - ON_RUNG_1[-1]) / (ON_RUNG_2[0] - ON_RUNG_1[-1]), 0.0, 1.0)[:, None]
    s = 3 * s ** 2 - 2 * s ** 3
    q = (1 - s) * q0 + s * q1
    return tr, np.clip(from_configurations(tr, q, 0.1), tr.lower, tr.upper)


def plan(fixed_point=None, robot: Robot | None = None, torque_limits: bool = True,
         residual_bound: float | None = RESIDUAL_BOUND, method: str = METHOD, callback=None,
         **options) -> StageLog:
    """The hop: the paper's problem, then with ``torque_limits`` re-solved within the model's
    limits (:func:`add_limits`, :func:`~wholebody.trajopt.torques.limit_sets`: the floating-base
    residual within LIMITS_RESIDUAL_BOUND), or without them with the residual alone held within
    ``residual_bound`` [m g] (None: not) at the knots where it is needed
    (:class:`~wholebody.trajopt.torques.FloatingBaseResidual`). Returns the solves, a
    :class:`~wholebody.trajopt.stages.StageLog` called "hop" (``callback`` receives each record
    as it ends).

    Measured: started from the plan with its residual held within 0.2 m g instead of the
    paper's, the solve within the limits did not converge (8.4e-4 off after 300 iterations)."""

    tr, x0 = hop(fixed_point, robot)
    solves = _hop_solves(tr, x0, torque_limits, residual_bound, {"method": method, **options})
    return continuation(solves, callback, StageLog(name="hop"))


def _hop_solves(tr, x0, torque_limits: bool, residual_bound: float | None, options: dict):
    record = yield from single("the paper's problem", tr, x0, options)
    if not record.result.success:
        return
    if torque_limits:
        add_limits(tr)
        yield from torques.selected_rows(tr, record.result.x, torques.limit_sets(tr.robot),
                                         name=torques.WITHIN_LIMITS, options=options)
    elif residual_bound is not None:
        held = [torques.FloatingBaseResidual(tr.robot, residual_bound)]
        yield from torques.selected_rows(tr, record.result.x, held, options=options,
                                         name=f"the residual within {residual_bound:g} m g")


def add_limits(tr: Transcription) -> None:
    """What the paper's hop leaves free and the v5 robot cannot: every joint within its
    velocity limit, and no two bodies inside each other at the knots and between them
    (:func:`~.atlas_running.keep_bodies_apart`: the fixed point's feet are 2 mm apart).
    Measured with the bar's ends held within 0.5 mm of their surfaces between knots as well
    (:class:`~wholebody.trajopt.sets.ContactBetweenKnots`, 3 a interval): the second round of
    torque rows did not converge (1.4e-4 off after 300 iterations; 9e-4 with the residual
    within 0.04 m g)."""
    add_velocity_limits(tr)
    keep_bodies_apart(tr)


__all__ = ["BAR_POINTS", "SalmonLadderError", "add_limits", "bar_rest", "bar_robot",
           "hand_constraints", "world",
           "hanging", "hop", "plan", "surfaces"]


def plan_certificate(traj):
    """The certificate of a saved plan of the hop (:func:`wholebody.verify.verify_trajectory`),
    its bodies checked against each other at and between the knots."""
    robot = bar_robot()
    return verify_trajectory(robot, traj, apart=[MinDistance.self_collision(robot)])
