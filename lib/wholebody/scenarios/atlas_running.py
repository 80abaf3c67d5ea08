"""Atlas running at 2 m/s with heel-toe contact: the periodic half stride of the paper's
Fig. 3 (testRunning.m of the 2014 MATLAB planner; every number and its source:
``docs/scenes/atlas_running.md``).

The half stride runs from one apex of flight to the next: flight, the left foot lands flat
(toe and heel), rolls onto its toe, takes off, flight. Its last knot is the left/right mirror
image of its first, shifted forward by half a stride, so the half stride joined to its mirror
image is one full stride.

Adaptations from the original's Atlas v3 (34 DOF) to this project's Atlas v5 (36 DOF):

* toe and heel points: the v5 sole corners ``l_foot_toe_in``/``_out`` and
  ``l_foot_heel_in``/``_out`` (the original's (0.178, +-0.0624, -0.0811) and (-0.082, ...) in
  the v3 foot frame);
* the mirror map comes from the v5 joint names and axes (:meth:`~wholebody.trajopt.gait.Mirror.
  from_robot`: an arm has 7 joints, shz/shx/ely/elx/uwy/mwx/lwy, each sign from its axis),
  where the original listed v3's pairs by hand;
* the neck joint ``neck_ay`` frozen at 0;
* the gaze on ``head_camera``'s viewing axis (its z axis, optical convention) within 15 degrees
  of world +x, where the original used the head link's x axis;
* the nominal posture is the v5 model's standing posture (arms down and out, knees bent 0.9
  rad), not v3's qstar: the posture cost pulls toward it (``Running.posture``; the doorway's
  runner holds its arms forward instead, POSTURES);
* forces are scheduled on the toe from the first toe knot after touch-down and on the heel from
  the first heel knot after touch-down, as in the original (active_knot = in_stance(2:end)):
  with backward Euler the force of knot k acts over the interval before it, which at the
  touch-down knot would push the foot before it lands;
* the COM is r = com(q) and both momenta are integrated (this project's "momentum" scheme), so
  the half-periodicity on q and v ties the COM velocity, H and (in flight, where it is 0) H'
  too; the original tied those separately;
* collision avoidance is stated as the nearest pairs' distances, each >= d_min
  (:class:`~wholebody.constraints.NearestDistances`, see :func:`add_collision`), where the
  original folded every pair into one hinge-penalty row: the same set, which SCP can
  linearize;
* the half stride ends with the base half a stride ahead of where it started, where the
  original asked the COM to end at x = stride / 2: the v5 model is not quite left/right
  symmetric (mtorso's COM is 13 mm off the mid-plane, as published), so a posture and its
  mirror image put the COM at slightly different places over the feet, and with the COM tied
  the mirrored half stride would start 0.14 mm off where this one ends (measured).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from .. import kinematics as K
from .. import physical, trajopt
from ..collision import CollisionModel, WorldBox
from ..constraints import GazeDirection, NearestDistances
from ..parameters import Parameter
from ..robot import Robot, load_robot
from ..trajectory import Repeat, SceneInfo
from ..trajopt.errors import TranscriptionError
from ..trajopt.gait import (
    Mirror,
    PhaseTable,
    following,
    other_side,
    periodic_ties,
    repeated,
    vertical_profile,
)
from ..trajopt.initial_guess import kinematic_guess, resampled
from ..trajopt.stages import StageLog
from ..trajopt.torques import solve_within_limits
from ..trajopt.transcription import Transcription
from ..verify import verify_trajectory

TOES = ("l_foot_toe_in", "l_foot_toe_out")
HEELS = ("l_foot_heel_in", "l_foot_heel_out")
RIGHT_SOLE = ("r_foot_toe_in", "r_foot_toe_out", "r_foot_heel_in", "r_foot_heel_out")
POINTS = TOES + HEELS + RIGHT_SOLE      # the right sole never lands: its corners only clear the ground
REFERENCE_KNOTS = 20                    # the paper's N
TOE_SPAN, HEEL_SPAN = (7, 15), (7, 12)  # 1-based stance knots at N = 20 (toe_first = false)
MU = 1.0
GAZE_HALF_ANGLE = np.radians(15.0)
D_MIN = 0.03                            # [m]
COLLISION_SLOTS, COLLISION_REACH = 16, 0.02     # see add_collision
BETWEEN_SLOTS = 4                       # rows per configuration between knots, see add_collision
APEX_BASE_HEIGHT = 0.83                 # [m], the initial guess's base height at the apex
FLIGHT_TIME = 0.16                      # [s], the initial guess's two flight phases together
CLEARANCE_RAMP = 0.06                   # [s], see _clearance: about two time steps
STEP_WIDENING = 0.04                    # [m], each sole this much further out than standing
SWING_BASE = 0.08                       # [m], the swing sole's height at lift-off and touch-down
SWING_LIFT = 0.15                       # [m], the initial guess's swing-foot arc
FORCE_WEIGHT = 1e-3                     # Q_force (see docs/scenes/atlas_running.md)
BACK_WEIGHT = 100.0                     # Q on the back joints (see docs/scenes/atlas_running.md)
# [rad/s^2], the joints' acceleration limit measured on this scene (Running.acceleration_limit)
ACCELERATION_LIMIT = 500.0
ACCELERATION_ENERGY = 1e-3              # see Running: the fidelity options
# The fidelity options with which the floating-base residual halves from N = 20 to N = 40:
# Running(**FIDELITY), every joint within 100 rad/s^2 and within its effort limit over its own
# inertia, the floating base within 10 rad/s^2 and m/s^2 (measured in docs/scenes/atlas_running.md)
FIDELITY = {"acceleration_limit": 100.0, "effort_acceleration": True, "base_acceleration_limit": 10.0}
# within_torque_limits: a joint torque's rows join the problem from the start where the plan's
# torque is at least this share of its limit. Measured on the FIDELITY plans (SCP, collision at
# the knots only): 0.5 took one solve at N = 20 (22 iterations) and at N = 40 (64), after which
# both certificates pass; 0.8 (the default of solve_within_limits) took two at N = 20, and at
# N = 40 was stopped unfinished in its fourth after 19 minutes, each solve leaving other torques
# over their limits (docs/scenes/atlas_running.md).
TORQUE_THRESHOLD = 0.5
# within_torque_limits holds the joint torques within this share of their effort limits: the
# margin a tracking controller needs on top of the plan's torques. Replayed in DART under the
# whole-body QP (notebook 10, docs/replay.md), the plan with its torques at 1.0 of the limits
# kept its base on the plan only by swinging the arms about 120 deg from theirs, the stance knee
# on its limit; with 0.7 the same controller follows the base, the COM within about 4 cm.
TORQUE_FRACTION = 0.7
# ... and each entry of the floating-base residual within this [m g]: with the torques within
# 0.7 of their limits and the residual free, its force reached 0.084 m g (the certificate's
# threshold is 0.05); held, 0.039.
RESIDUAL_BOUND = 0.025
# The runner's nominal postures (Running.posture): the model's standing posture with these
# joints changed, the left arm's as given and the right arm's their mirror image. The posture
# cost pulls towards it and the initial guess starts from it. "standing" spans 1.1 m across
# (arms down and out; 1.235 m in the stride's plans); "arms_forward" holds the arms forward,
# elbows bent, the hands 0.6 m in front of the base and 0.15 m above it: 0.64 m across, the
# narrowest posture that a random search of the left arm's joints found with the hands in
# front, between 0.15 and 0.35 m above the base, and every body pair 0.05 m apart (the
# doorway's opening is 0.83 m, docs/scenes/atlas_door.md).
POSTURES = {
    "standing": {},
    "arms_forward": {"l_arm_shz": -1.5708, "l_arm_shx": -1.3428, "l_arm_ely": 0.2002, "l_arm_elx": 1.3951,
                     "l_arm_uwy": 0.5507, "l_arm_mwx": -0.2961, "l_arm_lwy": -0.3601},
}
# The solver this scene is planned with: SCP converges from the kinematic guess with the
# collision rows of add_collision (measured in docs/scenes/atlas_running.md).
METHOD = "scp"


class RunningError(TranscriptionError):
    """An ill-posed running problem (names the bad setting)."""


@dataclass(frozen=True)
class Running:
    """A running half stride: ``speed`` [m/s], ``stride`` [m] (a full stride: two steps),
    ``num_knots``; collision at the knots and at ``between`` configurations interpolated in each
    interval (0: at the knots only; None: no collision). The paper has 7; the default is 3,
    measured on this scene by SCP from the kinematic guess (the distance over 7 configurations
    per interval of each plan in brackets): 0 took 77 iterations (67-80 s) and let the swing
    foot touch the stance foot between knots 10 and 11 (1-based; -0.6 mm); 1 took 117 (145 s, 26.6 mm);
    3 took 87 (122 to 204 s, 26.8 mm); 7 took 110 (356 s, 30.0 mm). ``posture``: the nominal
    posture, a name of POSTURES.

    This project's options for the plan's fidelity, all off by default (the paper's problem):
    ``joint_acceleration``, the weight of the joint-acceleration cost (Transcription's
    Q_joint_acc); ``acceleration_energy``, the weight c of sum_k h0 vdot_k^T c diag(M) vdot_k
    over every velocity, the base's included, M the mass matrix at the nominal posture (the
    heavy links' accelerations weigh the most); ``acceleration_limit`` [rad/s^2], every joint's
    acceleration within it at every step (:meth:`~wholebody.trajopt.transcription.Transcription.
    add_joint_acceleration_limits`), and with ``effort_acceleration`` each joint's within its
    effort limit over its own inertia too (L_j / M_jj at the nominal posture: 17 to 24 rad/s^2
    for the back, 60 for the shoulders, 127 and 245 for the hips); ``base_acceleration_limit``
    [rad/s^2 and m/s^2], the floating base's six (:meth:`~wholebody.trajopt.transcription.
    Transcription.add_base_acceleration_limits`). Without them the landing foot slaps flat
    within one step at any N and the rigid-body residual grows with N (0.041 m g at N = 20,
    0.228 at N = 40): the residual at a knot is A'(q, v) (v_k - v_k-1) to 3 digits, and it
    shrinks with the step only where every velocity's change does. With loose limits (500 for
    the joints, with or without 20 for the base, with or without ``acceleration_energy``) N =
    40 found other motions, the pelvis or the back whipped round in the step after touch-down,
    and its residual came out above N = 20's in four of five runs; with :data:`FIDELITY` (every
    acceleration bounded, the torso's by its motors) it halves (docs/scenes/atlas_running.md).
    Each SCP iteration takes 3 to 4 times as long with a limit."""

    speed: float = 2.0
    stride: float = 2.0
    num_knots: int = REFERENCE_KNOTS
    between: int | None = 3
    joint_acceleration: float = 0.0
    acceleration_energy: float = 0.0
    posture: str = "standing"
    acceleration_limit: float | None = None
    base_acceleration_limit: float | None = None
    effort_acceleration: bool = False

    def __post_init__(self):
        for name in ("speed", "stride"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise RunningError(f"{name} must be > 0, got {value}")
        n = self.num_knots
        if isinstance(n, bool) or not isinstance(n, int | np.integer):
            raise RunningError(f"num_knots must be an integer, got {n!r}")
        if n < 10:
            raise RunningError(f"num_knots = {n} is too small for the schedule (flight, heel-toe stance, "
                               f"flight): at least 10 knots")
        if self.between is not None and (int(self.between) != self.between or self.between < 0):
            raise RunningError(f"between must be an integer >= 0 or None, got {self.between}")
        for name in ("joint_acceleration", "acceleration_energy"):
            weight = getattr(self, name)
            if not (np.isfinite(weight) and weight >= 0):
                raise RunningError(f"{name} must be a finite weight >= 0, got {weight}")
        units = {"acceleration_limit": "rad/s^2", "base_acceleration_limit": "rad/s^2 and m/s^2"}
        for name, unit in units.items():
            limit = getattr(self, name)
            if limit is not None and not (np.isfinite(limit) and limit > 0):
                raise RunningError(f"{name} must be > 0 {unit} or None, got {limit}")
        if self.effort_acceleration and self.acceleration_limit is None:
            raise RunningError("effort_acceleration caps acceleration_limit joint by joint: give "
                               "acceleration_limit too")
        if self.posture not in POSTURES:
            raise RunningError(f"unknown posture {self.posture!r}; postures: {sorted(POSTURES)}")

    def nominal(self, robot: Robot) -> np.ndarray:
        """q of the nominal posture: the robot's standing posture with the joints of
        POSTURES[posture], the right arm's the mirror image of the left's."""
        q = robot.nominal_posture()
        for name, value in POSTURES[self.posture].items():
            q[robot.dof_index(name)] = value
        mirrored = Mirror.from_robot(robot).coordinates(q)
        for name in POSTURES[self.posture]:
            other = robot.dof_index(other_side(name))
            q[other] = mirrored[other]
        return q

    @property
    def period(self) -> float:
        """T = stride / 2 / speed [s], the half stride's duration."""
        return self.stride / 2 / self.speed

    def table(self) -> PhaseTable:
        """The toe and heel spans of the paper's 20 knots, scaled to ``num_knots``."""
        scale = (self.num_knots - 1) / (REFERENCE_KNOTS - 1)

        def span(first, last):
            return 1 + round((first - 1) * scale), 1 + round((last - 1) * scale)

        spans = {p: span(*TOE_SPAN) for p in TOES} | {p: span(*HEEL_SPAN) for p in HEELS}
        return PhaseTable(POINTS, self.num_knots, spans | {p: None for p in RIGHT_SOLE}, "running")


SCENES = {"running": "a periodic half stride at 2 m/s, heel-toe contact on the left foot (Fig. 3)"}


def _running(run: Running | str | None) -> Running:
    if run is None or isinstance(run, Running):
        return run or Running()
    if run not in SCENES:
        raise RunningError(f"unknown scene {run!r} for atlas; scenes: {sorted(SCENES)}")
    return Running()


# The parameters of the running scene (the registry's, the sweeps' and the command line's).
PARAMETERS = (Parameter("speed", float, None, "forward speed [m/s] (None: 2)"),
              Parameter("stride", float, None, "full stride length [m] (None: 2)"),
              Parameter("knots", int, None, "N (None: the paper's 20)"),
              Parameter("between", int, None, "collision configurations per knot interval (None: 3)"))


def variant(speed: float | None = None, stride: float | None = None, knots: int | None = None,
            between: int | None = None) -> Running:
    """The running half stride at the :data:`PARAMETERS` given (None: the default's)."""
    given = {"speed": speed, "stride": stride, "num_knots": knots, "between": between}
    return Running(**{k: v for k, v in given.items() if v is not None})


def resolved(name: str, values: dict) -> dict:
    """What a parameter of None stands for: the default's speed, stride, knots and between."""
    run = variant(**values)
    return {"speed": run.speed, "stride": run.stride, "knots": run.num_knots, "between": run.between}


def build_scene(name: str, **values):
    """:func:`build` of the half stride at the :data:`PARAMETERS` given (the registry's entry)."""
    _running(name)
    return build(variant(**values))


def build(run: Running | str | None = None, robot: Robot | None = None):
    """The transcription of the running half stride (a :class:`Running`, or a scene name of
    SCENES) and its initial guess."""
    run = _running(run)
    robot = robot or load_robot("atlas")
    tr = problem(run, robot)
    return tr, initial_guess(tr, run, run.table(), run.nominal(robot))


def problem(run: Running, robot: Robot) -> Transcription:
    """The transcription of the running half stride ``run``."""
    n, T = run.num_knots, run.period
    tr, _ = running_problem(run, robot, (T, T))
    tr.add_bound("r", 0, [0, 1], 0.0, 0.0)
    tr.add_bound("rd", 0, 2, 0.0, 0.0)
    x = tr.layout.idx["q"][:, robot.dof_index("floating_base_pos_x")]
    tr.add_linear([x[n - 1], x[0]], [1.0, -1.0], run.stride / 2, run.stride / 2, "half a stride ahead")
    _half_periodicity(tr, robot)
    if run.between is not None:
        add_collision(tr, collision_model(robot), run.between)
    tr.scene = SceneInfo("running", asdict(run), repeat=_repeat(run))
    return tr


def schedule_knots(run: Running) -> list[int]:
    """The first knot, the knots (0-based) where the heel-toe schedule changes (touch-down,
    heel-off, toe-off) and the last: where a plan at one N is matched to another
    (:func:`resampled_guess`)."""
    spans = run.table().spans
    changes = {spans[p][0] - 1 for p in TOES + HEELS} | {spans[p][1] - 1 for p in TOES + HEELS}
    return sorted({0, run.num_knots - 1} | changes)


def resampled_guess(tr: Transcription, run: Running, source: Transcription, x: np.ndarray,
                    source_run: Running) -> np.ndarray:
    """The initial guess of ``tr`` (the scene ``run``) from a plan x of ``source`` (the scene
    ``source_run``, at another N): its knots matched at :func:`schedule_knots` and interpolated
    between them (:func:`~wholebody.trajopt.initial_guess.resampled`). Measured: with the
    accelerations bounded, N = 40 from the N = 20 plan converged where from its kinematic guess
    it did not (docs/scenes/atlas_running.md)."""

    return resampled(source, x, tr, schedule_knots(source_run), schedule_knots(run))


def running_problem(run: Running, robot: Robot, total_time) -> tuple[Transcription, PhaseTable]:
    """The parts every running scene shares: the heel-toe schedule with its clearance, the time
    steps of the original (T/2N to 2T/N) within ``total_time`` [s], the costs, forces from the
    knot after touch-down, the neck frozen, the head's gaze and the joints' acceleration limit
    (``run.acceleration_limit``)."""
    n, T = run.num_knots, run.period
    table = run.table()
    tr = Transcription(robot, n, table.schedule(), (T / (2 * n), 2 * T / n), total_time, mu=MU,
                       clearance=_clearance(run, table),
                       q_nominal=run.nominal(robot), Q=_posture_weights(robot),
                       Qv=_velocity_weights(robot), Q_comddot=1.0, Q_force=FORCE_WEIGHT,
                       **_acceleration_weights(run, robot))
    touchdown = {p: table.spans[p][0] - 1 for p in TOES + HEELS}
    for point, k in touchdown.items():              # forces from the knot after touch-down
        tr.add_bound("F", k, point, 0.0, 0.0)
    tr.add_bound("q", "all", "neck_ay", 0.0, 0.0)
    tr.add_constraint(GazeDirection(robot, "head_camera", [0, 0, 1], [1, 0, 0], GAZE_HALF_ANGLE,
                                    name="head gaze"), range(n))
    limits = _joint_acceleration_limits(run, robot)
    if limits is not None:
        tr.add_joint_acceleration_limits(limits)
    if run.base_acceleration_limit is not None:
        tr.add_base_acceleration_limits(run.base_acceleration_limit)
    return tr, table


def _joint_acceleration_limits(run: Running, robot: Robot) -> np.ndarray | None:
    """Each joint's acceleration limit [rad/s^2]: ``run.acceleration_limit``, and with
    ``run.effort_acceleration`` no more than the joint's effort limit over its own inertia at
    the nominal posture (L_j / M_jj: what its motor could give it alone); None for none."""
    if run.acceleration_limit is None:
        return None
    nb = robot.base_dofs
    limits = np.full(robot.nv - nb, float(run.acceleration_limit))
    if run.effort_acceleration:
        inertia = _nominal_inertia(run, robot)[nb:]
        effort = robot.effort_limits[nb:]
        finite = np.isfinite(effort) & (effort > 0) & (inertia > 0)
        limits[finite] = np.minimum(limits[finite], effort[finite] / inertia[finite])
    return limits


def _nominal_inertia(run: Running, robot: Robot) -> np.ndarray:
    """(nv,) the diagonal of the mass matrix at the nominal posture: each velocity's own inertia."""
    return np.diag(K.mass_matrix(robot, run.nominal(robot)))


def _acceleration_weights(run: Running, robot: Robot) -> dict:
    """Q_joint_acc and Q_base_acc: ``run.joint_acceleration`` on every joint, plus
    ``run.acceleration_energy`` times the diagonal of the mass matrix at the nominal posture
    on every velocity, the base's included (sum_k h0 vdot_k^T diag(M) vdot_k: the heavy links'
    accelerations weigh the most)."""
    if run.acceleration_energy == 0:
        return {"Q_joint_acc": run.joint_acceleration, "Q_base_acc": 0.0}
    inertia = run.acceleration_energy * _nominal_inertia(run, robot)
    nb = robot.base_dofs
    return {"Q_joint_acc": run.joint_acceleration + inertia[nb:], "Q_base_acc": inertia[:nb]}


def _clearance(run: Running, table: PhaseTable) -> np.ndarray:
    """(P, N) clearance of the sole corners from the ground: D_MIN (the original's collision
    distance between the feet and the ground, see :func:`add_collision`) at swing knots at least
    CLEARANCE_RAMP from the foot's stance, in this half stride or the mirrored one, growing
    linearly from 0 towards it (:meth:`~wholebody.trajopt.gait.PhaseTable.clearance`); 0 for
    the left heel while the toe is down (the original's heel clearance z >= 0).

    Departure from the original, which held every body D_MIN from the ground at every flight
    knot: then the foot must cover D_MIN in the last time step before touch-down, and with
    the time steps of flight at their minimum (T/2N) the plan needs an angular-momentum jump at
    touch-down that no force can make. Measured: SCP stalled with the angular-momentum
    integration 4.1e-3 m g m s off, at the touch-down step, the trust region at 3e-4."""
    h = run.period / (run.num_knots - 1)
    clear = table.clearance(h, D_MIN, CLEARANCE_RAMP, partner={p: other_side(p) for p in POINTS})
    toe_down = table.stance()[POINTS.index(TOES[0])]
    for heel in HEELS:
        clear[POINTS.index(heel), toe_down] = 0.0
    return clear


def _posture_weights(robot: Robot) -> np.ndarray:
    """Q = 1, but 0 on the base's x, y and yaw (free to move and turn), and BACK_WEIGHT on the
    back's three joints."""
    Q = np.ones(robot.nq)
    for name in ("floating_base_pos_x", "floating_base_pos_y", "floating_base_rot_z"):
        Q[robot.dof_index(name)] = 0.0
    for name in ("back_bkz", "back_bky", "back_bkx"):
        Q[robot.dof_index(name)] = BACK_WEIGHT
    return Q


def _velocity_weights(robot: Robot) -> np.ndarray:
    """Qv = 1, 10 on the arm joints."""
    return np.array([10.0 if "_arm_" in name else 1.0 for name in robot.dof_names])


def _half_periodicity(tr: Transcription, robot: Robot) -> None:
    """q_0 = M q_{N-1} but for the base's forward position, v_0 = M v_{N-1} (M the left/right
    mirror): with H = A(q) v and r = com(q) at every knot this ties the COM velocity and H."""
    m = Mirror.from_robot(robot)
    periodic_ties(tr, {"q": m.ties((robot.dof_index("floating_base_pos_x"),)), "v": m.ties()})


def collision_model(robot: Robot, obstacles=()) -> CollisionModel:
    """Atlas's bodies against each other (but the model's ignored pairs), the ground and the
    ``obstacles`` (world shapes); the feet may touch the ground (their clearance is held by
    the sole corners' rows instead, :func:`_clearance`)."""
    return CollisionModel(robot, world=[WorldBox.ground(), *obstacles],
                          touching={"ground": ["l_foot", "r_foot"]})


def add_collision(tr: Transcription, model: CollisionModel, between: int, slots: int = COLLISION_SLOTS,
                  corners: bool = False, between_slots: int = BETWEEN_SLOTS, d_min: float = D_MIN) -> None:
    """Every pair of ``model`` at least ``d_min`` apart at every knot and at ``between``
    configurations in each interval, as the nearest pairs' distances
    (:class:`~wholebody.constraints.NearestDistances`, pairs within COLLISION_REACH of d_min):
    ``slots`` rows a knot, ``between_slots`` a configuration between knots.

    Measured with the paper's single hinge-penalty row instead (MinDistance): SCP stalled, its
    trust region at 1e-4 to 3e-4 with pairs of leg shapes at d_min, where the penalty's gradient
    vanishes. The feet's distance from the ground is held by the clearance rows of their sole
    corners (:func:`_clearance`): as a pair of the hinge penalty it stalled SCP too (the trust
    region at 1e-4, the violation at 5e-4 after 45 iterations, the feet hovering at d_min).
    Between knots, no converged plan had more than 3 pairs within reach at one configuration,
    and each row there depends on two knots' q (72 entries of the subproblem's matrix): with
    16 rows a configuration, as at the knots, they were 56 % of its entries; with 4, the half
    stride took 80 iterations instead of 87 and 21 % less time (side by side), the same
    closest pair (0.0300 m). ``corners``: rows for the corners of robot shapes near world
    shapes too (NearestDistances)."""
    bodies = NearestDistances(model, d_min, slots=slots, reach=COLLISION_REACH, name="collision",
                              corners=corners)
    tr.add_constraint(bodies, range(tr.N))
    if between:
        interpolated = NearestDistances(model, d_min, slots=between_slots, reach=COLLISION_REACH,
                                        name="collision", corners=corners)
        tr.add_interpolated_collision(interpolated, np.arange(tr.N - 1), per_interval=between)


def keep_bodies_apart(tr: Transcription, between: int = physical.BETWEEN) -> None:
    """No two of the robot's bodies inside each other (:func:`add_collision` of its own
    collision model, the nearest pairs' distances >= 0) at every knot and at ``between``
    configurations in each interval (the certificate's, :data:`wholebody.physical.BETWEEN`)."""
    add_collision(tr, CollisionModel(tr.robot), between, d_min=0.0)


def initial_guess(tr: Transcription, run: Running, table: PhaseTable, home) -> np.ndarray:
    """A kinematic plan turned into a full guess (:func:`~wholebody.trajopt.initial_guess.
    kinematic_guess`): the base upright, moving forward at the running speed, its height
    following :func:`~wholebody.trajopt.gait.vertical_profile` from the apex height; each sole
    on the ground, flat, around the COM's position at mid-stance, rolling onto its toe after
    heel-off, and in swing on an arc of SWING_LIFT to its next foothold a stride ahead. The
    right foot does in this half stride what the left does in the next."""
    robot, n = tr.robot, tr.N
    toe_first, toe_last = (s - 1 for s in table.spans[TOES[0]])
    heel_last = table.spans[HEELS[0]][1] - 1
    stance_steps = np.zeros(n - 1, bool)
    stance_steps[toe_first:toe_last] = True             # the intervals ending at a stance knot
    flight_step = FLIGHT_TIME / (~stance_steps).sum()
    h = np.where(stance_steps, (run.period - FLIGHT_TIME) / stance_steps.sum(), flight_step)
    t = np.r_[0.0, np.cumsum(h)]
    pushed = np.zeros(n, bool)
    pushed[toe_first + 1:toe_last + 1] = True           # forces from the knot after touch-down
    base = np.tile(home[:6], (n, 1))
    com_home = K.com(robot, home)
    base[:, 3] = run.speed * t - (com_home[0] - home[3])
    base[:, 5] = APEX_BASE_HEIGHT + vertical_profile(pushed, h)
    events = np.array([t[toe_first], t[toe_last], t[heel_last]])     # touch-down, toe-off, heel-off
    soles = {f"{side}_foot_sole": _sole_path(robot, home, run, t, side, *(events - delay))
             for side, delay in (("l", 0.0), ("r", run.period))}
    return kinematic_guess(tr, base, {}, h, frames=soles, restarts=3)


def _sole_path(robot, home, run, t, side, t_down, t_off, t_heel_off, z0=0.0) -> np.ndarray:
    """(N, 4, 4) sole poses of the ``side`` foot: planted flat at the COM's x at mid-stance
    (plus the sole's home offset), STEP_WIDENING further out than standing, from ``t_down``
    to ``t_off``; pitched about the toe after ``t_heel_off``; in swing on an arc to the
    foothold a stride ahead, its orientation free (NaN); periodic over 2T."""
    sole = K.frame_pose(robot, home, f"{side}_foot_sole")
    toe = K.frame_pose(robot, home, f"{side}_foot_toe")[:3, 3] - sole[:3, 3]
    t_mid = 0.5 * (t_down + t_heel_off)
    width = sole[1, 3] + np.sign(sole[1, 3]) * STEP_WIDENING      # room for the swing foot
    period = 2 * run.period
    out = np.tile(np.eye(4), (t.size, 1, 1))
    for k, tk in enumerate(t):
        phase = (tk - t_down) % period                   # time since the last touch-down
        hold = run.speed * (t_mid + (tk - t_down - phase)) + sole[0, 3]
        out[k, :3, 3] = [hold, width, z0]
        if phase <= t_off - t_down:
            if phase > t_heel_off - t_down:              # rolling onto the toe
                pitch = 0.5 * (phase - (t_heel_off - t_down)) / max(t_off - t_heel_off, 1e-9)
                co, si = np.cos(pitch), np.sin(pitch)
                rot = np.array([[co, 0, si], [0, 1, 0], [-si, 0, co]])
                out[k, :3, :3] = rot
                out[k, :3, 3] = [hold, width, z0] + toe - rot @ toe
            continue
        s = (phase - (t_off - t_down)) / (period - (t_off - t_down))
        out[k, :3, :3] = np.nan                         # in swing, the sole's position only
        out[k, 0, 3] = hold + run.stride * (0.5 - 0.5 * np.cos(np.pi * s))
        out[k, 2, 3] = z0 + SWING_BASE + SWING_LIFT * np.sin(np.pi * s)
    return out


def _repeat(run: Running) -> Repeat:
    return Repeat((run.stride / 2, 0.0, 0.0), mirror=True)


def next_period(traj, run: Running | str | None = None):
    """The half stride that follows a planned one: its mirror image, half a stride ahead
    (``run`` None: as the trajectory's scene says it repeats, else the default's)."""
    repeat = traj.scene.repeat if run is None and traj.scene.repeat is not None else _repeat(_running(run))
    return following(traj, load_robot(traj.robot), repeat)


def stride_cycles(traj, run: Running | str | None = None, count: int = 1):
    """``count`` full strides: the half stride, its mirror image, and again."""
    return repeated(traj, count, load_robot(traj.robot), _repeat(_running(run)))


def certificate(tr: Transcription, traj, run: Running | str | None = None):
    """The plan certificate (:func:`wholebody.verify.verify_trajectory`): the trajectory's own
    checks, the collision constraints in metres at the knots, and the seam with the next half
    stride."""
    return verify_trajectory(tr.robot, traj, distances=tr.distance_constraints(),
                             next_period=next_period(traj, run))


def plan_certificate(traj):
    """The certificate of a saved plan of the running stride: :func:`certificate` with the
    problem built again from the parameters the plan records."""
    run = Running(**traj.scene.parameters)
    return certificate(problem(run, load_robot(traj.robot)), traj, run)


def plan(run: Running | str | None = None, robot: Robot | None = None, method: str = METHOD, **options):
    """The running half stride solved by ``method`` from its kinematic guess (``options`` go to
    the solver). Returns (transcription, result)."""

    tr, x0 = build(run, robot)
    return tr, trajopt.solve(tr, x0, method=method, **options)


def within_torque_limits(tr: Transcription, x: np.ndarray, method: str = METHOD,
                         fraction: float = TORQUE_FRACTION, residual_bound: float | None = RESIDUAL_BOUND,
                         **options) -> StageLog:
    """A plan x of ``tr`` solved again with every joint torque within ``fraction`` of its effort
    limit (the centroidal plan's torques come afterwards, from inverse dynamics, and the
    certificate checks them against the limits) and each entry of the floating-base residual
    within ``residual_bound`` [m g] (None: free): :func:`~wholebody.trajopt.torques.
    solve_within_limits` with the rows of the torques at TORQUE_THRESHOLD of their bound or more
    from the start. The sets stay in ``tr``. Returns the solves'
    :class:`~wholebody.trajopt.stages.StageLog`."""

    return solve_within_limits(tr, x, threshold=TORQUE_THRESHOLD, method=method, fraction=fraction,
                               residual_bound=residual_bound, **options)
