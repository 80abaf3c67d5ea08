"""LittleDog gaits of the paper's Fig. 7 (gait tables of RobotLocomotion/LittleDog
gaitOptimization.m; every number and its source: docs/scenes/littledog.md)."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .. import kinematics as K
from ..collision import CollisionModel
from ..constraints import NearestDistances
from ..errors import positive_number
from ..parameters import Parameter, ParameterError
from ..robot import Robot, load_robot
from ..trajectory import Repeat, SceneInfo
from ..trajopt.contacts import CONTACT_FORCES, SPHERE_CONTACTS
from ..trajopt.errors import TranscriptionError
from ..trajopt.gait import (
    Mirror,
    PhaseTable,
    following,
    force_pairs,
    other_side,
    periodic_ties,
    repeated,
    vertical_profile,
)
from ..trajopt.initial_guess import kinematic_guess
from ..trajopt.schedule import ContactSchedule
from ..trajopt.stages import StageLog, continuation, single
from ..trajopt.torques import FloatingBaseResidual, selected_rows
from ..trajopt.transcription import Transcription
from ..verify import verify_trajectory

MIN_COM_HEIGHT = 0.125      # [m], the original's com_z >= 0.125
CLEARANCE = 0.01            # [m], the original's swing foot z >= 0.01
CLEARANCE_RAMP = 0.03       # [s], see clearance_profile (two time steps of the 21-knot trots)
FEET = ["front_left_foot", "front_right_foot", "back_left_foot", "back_right_foot"]


@dataclass(frozen=True)
class Gait:
    name: str
    num_knots: int
    speed: float        # [m/s]
    stride: float       # [m]
    symmetric: bool     # half stride, mirrored
    stance: dict        # foot -> (first, last) 1-based stance knots, or None

    def __post_init__(self):
        """Refuse a gait that cannot be planned, naming the bad field."""
        for field_name, unit in (("speed", "m/s"), ("stride", "m")):
            value = getattr(self, field_name)
            if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating) \
                    or not (np.isfinite(value) and value > 0):
                raise TranscriptionError(f"gait {self.name!r}: {field_name} must be a number > 0 [{unit}], "
                                         f"got {value!r}")
        if not isinstance(self.symmetric, bool | np.bool_):
            raise TranscriptionError(f"gait {self.name!r}: symmetric must be True (a half stride, mirrored) "
                                     f"or False (a full stride), got {self.symmetric!r}")
        if not isinstance(self.stance, dict):
            raise TranscriptionError(f"gait {self.name!r}: stance must be a dict of foot -> (first, last) "
                                     f"1-based knots or None, got {type(self.stance).__name__}")
        self.table      # noqa: B018 (the phase table validates num_knots and the stance spans)

    @property
    def table(self) -> PhaseTable:
        """The stance spans as a :class:`~wholebody.trajopt.gait.PhaseTable`."""
        return PhaseTable(tuple(FEET), self.num_knots, self.stance, self.name)

    @property
    def period(self) -> float:
        """Optimized duration [s]: half the stride period when symmetric."""
        full = self.stride / self.speed
        return full / 2 if self.symmetric else full


GAITS = {
    "walking_trot": Gait("walking_trot", 21, 0.4, 0.25, True,
                         {"front_left_foot": (1, 11), "front_right_foot": (9, 21),
                          "back_left_foot": (9, 21), "back_right_foot": (1, 11)}),
    "running_trot": Gait("running_trot", 21, 0.9, 0.55, True,
                         {"front_left_foot": None, "front_right_foot": (4, 17),
                          "back_left_foot": (4, 17), "back_right_foot": None}),
    "rotary_gallop": Gait("rotary_gallop", 41, 1.0, 0.65, False,
                          {"front_left_foot": (8, 19), "front_right_foot": (4, 15),
                           "back_left_foot": (25, 35), "back_right_foot": (27, 37)}),
    "bound": Gait("bound", 41, 1.2, 0.55, False,
                  {"front_left_foot": (7, 18), "front_right_foot": (7, 18),
                   "back_left_foot": (22, 32), "back_right_foot": (22, 32)}),
}
D_MIN = 0.003      # [m] between the legs (the original's MinDistanceConstraint, left vs right lower legs)
SELF_COLLISION_SLOTS = 4        # nearest pairs a knot, see add_self_collision
SELF_COLLISION_REACH = 0.02     # [m] beyond d_min, a pair has no row
BETWEEN = 3                     # configurations between two knots with self-collision and contact rows
# An optional addition to the original costs, sum_k h0 |joint acceleration|^2 with this weight
# (build(..., joint_acceleration=...), Transcription's Q_joint_acc). Measured with IPOPT on the
# running trot from 21 to 41 knots: without it the plan's rigid-body residual grows (0.29 ->
# 0.44 m g), with 1e-3 it shrinks (0.032 -> 0.021). Not the default: it makes each SCP
# subproblem about 5x slower to solve (Clarabel 0.09 -> 0.48 s on the walking trot), and the
# figures reproduce the original costs.
JOINT_ACCELERATION_WEIGHT = 1e-3


def refine(gait: Gait, factor: int) -> Gait:
    """The same gait with ``factor`` times as many knot intervals (same stance times)."""
    table = gait.table.refined(factor)
    return Gait(gait.name, table.num_knots, gait.speed, gait.stride, gait.symmetric, table.spans)


# A gait is planned in two solves (plan): its problem, then the same problem with each entry of
# the whole-body floating-base residual within RESIDUAL_BOUND [m g] at the knots where it is at
# 0.8 of it or more (FloatingBaseResidual, selected_rows), so that the length of the residual's
# force is within RESIDUAL_BOUND x sqrt(3) = 0.043 m g, under the certificate's 0.05. The
# centroidal rows leave the residual free; without them the flight gaits' was 0.098 (running
# trot), 0.152 (gallop) and 0.228 m g (bound) at the knot after a touch-down, where the landing
# leg stops within one step. The joint-acceleration cost alone brought the running trot's to
# 0.029 m g, the gallop's only to 0.090 (weight 1e-2), and the bound did not converge with it.
RESIDUAL_BOUND = 0.025
# Each gait's bound (plan's default). The bound's is not held: from its plan, SCP ended the second
# solve not feasible after 300 iterations with 0.025 (and with 0.028, and with rows from 0.3 of
# the bound), its residual force still 0.04 to 0.08 m g at the touch-downs.
RESIDUAL_BOUNDS = {"walking_trot": RESIDUAL_BOUND, "running_trot": RESIDUAL_BOUND,
                   "rotary_gallop": RESIDUAL_BOUND, "bound": 0.0}
GAIT_PROBLEM = "the gait's problem"
RESIDUAL_HELD = "the residual held"

# The parameters of a gait scene (the registry's, the sweeps' and the command line's).
PARAMETERS = (Parameter("speed", float, None, "forward speed [m/s] (None: the gait's)"),
              Parameter("stride", float, None, "stride length [m] (None: the gait's)"),
              Parameter("knots", int, None, "N, a whole refinement of the gait's table (None: the gait's)"),
              Parameter("mu", float, 1.0, "friction coefficient"),
              Parameter("contact_forces", str, "interval",
                        "when a stance force acts (interval: over intervals in stance at both ends; knot: "
                        "the paper's, at every stance knot)", tuple(CONTACT_FORCES)),
              Parameter("sphere_contact", str, "rolling",
                        "how a stance foot's sphere moves (rolling: it rolls, its force where it touches; "
                        "held: the paper's, its centre put, its force there)", tuple(SPHERE_CONTACTS)),
              Parameter("residual_bound", float, None,
                        "each entry of the floating-base residual held within it at the knots, once the "
                        "gait's problem is solved [m g] (0: not held, as the paper; None: the gait's, "
                        "RESIDUAL_BOUNDS)"))


def variant(gait: str | Gait, speed: float | None = None, stride: float | None = None,
            knots: int | None = None) -> Gait:
    """The gait at another ``speed`` [m/s], ``stride`` [m] or number of ``knots`` (a whole
    refinement of its table: 21 knots refine to 41, 61, ...; None keeps the gait's)."""
    gait = _gait(gait)
    gait = Gait(gait.name, gait.num_knots, gait.speed if speed is None else speed,
                gait.stride if stride is None else stride, gait.symmetric, gait.stance)
    if knots is None or knots == gait.num_knots:
        return gait
    factor = (knots - 1) / (gait.num_knots - 1)
    if factor != int(factor) or factor < 1:
        valid = [(gait.num_knots - 1) * f + 1 for f in (1, 2, 3, 4)]
        raise ParameterError(f"knots = {knots}: the {gait.name} table refines by whole factors only; "
                             f"knots: {valid}, ...")
    return refine(gait, int(factor))


def resolved(name: str, values: dict) -> dict:
    """What a parameter of None stands for in the gait ``name``: its speed, stride, knots and
    residual bound."""
    gait = variant(name, values.get("speed"), values.get("stride"), values.get("knots"))
    return {"speed": gait.speed, "stride": gait.stride, "knots": gait.num_knots,
            "residual_bound": residual_bound_of(name, values.get("residual_bound"))}


def residual_bound_of(name: str, bound: float | None = None) -> float | None:
    """``bound``, or for None the gait ``name``'s (RESIDUAL_BOUNDS; RESIDUAL_BOUND for a gait
    not listed there)."""
    return RESIDUAL_BOUNDS.get(name, RESIDUAL_BOUND) if bound is None else bound


def build_scene(name: str, speed: float | None = None, stride: float | None = None,
                knots: int | None = None, mu: float = 1.0, contact_forces: str = "interval",
                sphere_contact: str = "rolling"):
    """:func:`build` of the gait ``name`` at the :data:`PARAMETERS` given (the registry's entry)."""
    return build(variant(name, speed, stride, knots), mu=mu, contact_forces=contact_forces,
                 sphere_contact=sphere_contact)


def plan(tr: Transcription, x0, residual_bound: float | None = None, method: str = "scp", callback=None,
         **options) -> StageLog:
    """A gait's problem ``tr`` (:func:`build`) solved from ``x0``, then again from there with
    each entry of the floating-base residual within ``residual_bound`` [m g] where it is needed
    (:func:`hold_residual`; None: the gait's, RESIDUAL_BOUNDS; 0: the first solve alone, as the
    paper plans). ``options`` go to every solve, ``callback`` receives each record as it ends.
    Returns the solves' :class:`~wholebody.trajopt.stages.StageLog`."""
    bound = _residual_bound(residual_bound_of(tr.scene.name, residual_bound))
    return continuation(_solves(tr, x0, bound, {"method": method, **options}), callback,
                        StageLog(name=tr.scene.name))


def hold_residual(tr: Transcription, x, residual_bound: float = RESIDUAL_BOUND, method: str = "scp",
                  callback=None, **options) -> StageLog:
    """A solution ``x`` of the gait's problem ``tr`` solved again with each entry of the
    floating-base residual within ``residual_bound`` [m g] (RESIDUAL_BOUND) at the knots where
    it is at 0.8 of it or more (:class:`~wholebody.trajopt.torques.FloatingBaseResidual`, rows
    added where a solve leaves others over). The rows stay in ``tr``, and its scene records the
    bound. Returns the solves' :class:`~wholebody.trajopt.stages.StageLog`."""
    bound = _residual_bound(residual_bound)
    return continuation(_held(tr, x, bound, {"method": method, **options}), callback,
                        StageLog(name=tr.scene.name))


def _residual_bound(value) -> float:
    return positive_number(value, "residual_bound", TranscriptionError, allow_zero=True,
                           unit="[m g] (0: not held)")


def _solves(tr: Transcription, x0, bound: float, options: dict):
    record = yield from single(GAIT_PROBLEM, tr, x0, options)
    if record.result.success:
        yield from _held(tr, record.result.x, bound, options)


def _held(tr: Transcription, x, bound: float, options: dict):
    tr.scene = replace(tr.scene, parameters={**tr.scene.parameters, "residual_bound": bound})
    if bound > 0:
        yield from selected_rows(tr, x, [FloatingBaseResidual(tr.robot, bound)], name=RESIDUAL_HELD,
                                 options=options)


def schedule(gait: Gait) -> ContactSchedule:
    return gait.table.schedule()


def _partner(gait: Gait) -> dict[str, str] | None:
    """A symmetric gait's second half has each foot do what its mirror partner did."""
    return {foot: other_side(foot) for foot in FEET} if gait.symmetric else None


def mirror(robot: Robot, forward: bool = False) -> list[tuple[int, int, float]]:
    """(i, j, sign): coordinate i of the left/right mirror image (the reflection y -> -y) of a
    configuration or a velocity is sign * coordinate j (:meth:`Mirror.from_robot`: left and
    right legs swap, hip rolls change sign, and so do the base position y and the rotation
    about x and z). Without ``forward`` the base's forward position is left out (a stride
    moves it)."""
    return _pairs(robot, Mirror.from_robot(robot), forward)


def _pairs(robot: Robot, m: Mirror, forward: bool) -> list[tuple[int, int, float]]:
    return m.ties(() if forward else (robot.dof_index("floating_base_pos_x"),))


def gait_mirror(robot: Robot) -> Mirror:
    """LittleDog's left/right mirror, with the feet swapped (:meth:`Mirror.from_robot`)."""
    return Mirror.from_robot(robot)


def _gait(gait: str | Gait) -> Gait:
    if isinstance(gait, Gait):
        return gait
    if gait not in GAITS:
        raise TranscriptionError(f"unknown gait {gait!r}; gaits: {sorted(GAITS)}")
    return GAITS[gait]


def _advance(gait: Gait) -> tuple[float, float, float]:
    """How far one planned piece moves the robot forward [m]."""
    return (gait.stride / 2 if gait.symmetric else gait.stride, 0.0, 0.0)


def _repeat(gait: Gait) -> Repeat:
    return Repeat(_advance(gait), mirror=gait.symmetric)


def stride_cycles(traj, gait: str | Gait, count: int = 1):
    """``count`` full strides of a planned gait: a symmetric gait's half stride followed by
    its mirror image, each piece moved forward by the distance it covers."""
    return repeated(traj, count, load_robot(traj.robot), _repeat(_gait(gait)))


def next_period(traj, gait: str | Gait | None = None):
    """The piece of motion that follows a planned one: the mirror image of a half stride, or
    the same stride moved forward (``gait`` None: as the trajectory's scene says it repeats)."""
    repeat = traj.scene.repeat if gait is None else _repeat(_gait(gait))
    return following(traj, load_robot(traj.robot), repeat)


def certificate(tr: Transcription, traj, gait: str | Gait | None = None):
    """The plan certificate of a planned gait (:func:`wholebody.verify.verify_trajectory`):
    the trajectory's own checks, its collision constraints in metres, and the seam with the
    piece that follows it (``gait`` None: the one the trajectory records); its self-collision
    constraint judges the bodies against each other at and between the knots too."""
    following = next_period(traj, gait)
    return verify_trajectory(tr.robot, traj, distances=tr.distance_constraints(), next_period=following)


def plan_certificate(traj):
    """The certificate of a saved plan of a gait: :func:`certificate` with the problem built
    again from the parameters the plan records."""
    recorded = traj.scene.parameters
    values = {k: recorded.get(k) for k in ("speed", "stride", "knots")}
    tr, _ = build(variant(traj.scene.name, **values), mu=recorded.get("mu", 1.0),
                  contact_forces=recorded.get("contact_forces", "knot"),
                  sphere_contact=recorded.get("sphere_contact", "held"))
    return certificate(tr, traj)


def build(gait: str | Gait, robot: Robot | None = None, scheme: str = "momentum", mu: float = 1.0,
          joint_acceleration: float = 0.0, contact_forces: str = "interval", sphere_contact: str = "rolling"):
    """The transcription of a gait (a name from GAITS, or a Gait) and its initial guess;
    ``mu``: the friction coefficient (the original's 1); ``joint_acceleration``: the weight of
    the optional joint-acceleration cost (e.g. JOINT_ACCELERATION_WEIGHT); ``contact_forces``:
    when a stance force acts (:data:`~wholebody.trajopt.contacts.CONTACT_FORCES`: "interval",
    over intervals in stance at both ends; "knot", the paper's); ``sphere_contact``: how a stance
    foot's sphere moves (:data:`~wholebody.trajopt.contacts.SPHERE_CONTACTS`: "rolling", or
    "held", the paper's)."""
    gait = _gait(gait)
    robot = robot or load_robot("littledog")
    n, T = gait.num_knots, gait.period
    home = robot.nominal_posture()
    Q = np.ones(robot.nq)
    for name, w in (("floating_base_pos_x", 0), ("floating_base_pos_y", 0), ("floating_base_rot_x", 10),
                    ("floating_base_rot_z", 10)):
        Q[robot.dof_index(name)] = w
    for i, name in enumerate(robot.dof_names):
        if "hip_roll" in name:
            Q[i] = 5
    tr = Transcription(robot, n, schedule(gait), (T / (2 * n), 2 * T / n), (0.9 * T, 1.1 * T), mu=mu,
                       clearance=clearance_profile(gait), q_nominal=home, Q=Q, Qv=1.0, Q_comddot=1.0,
                       Q_force=5.0, scheme=scheme, Q_joint_acc=joint_acceleration,
                       contact_forces=contact_forces, sphere_contact=sphere_contact)
    tr.scene = SceneInfo(gait.name, {"speed": gait.speed, "stride": gait.stride, "knots": n, "mu": mu,
                                     "scheme": scheme, "joint_acceleration": joint_acceleration,
                                     "contact_forces": contact_forces, "sphere_contact": sphere_contact,
                                     "stance": {foot: None if span is None else list(span)
                                                for foot, span in gait.stance.items()}},
                         repeat=_repeat(gait))
    # the base orientation fixed (the original's q(4:6) = 0), the COM at least MIN_COM_HEIGHT up
    tr.add_bound("q", "all", ["floating_base_rot_x", "floating_base_rot_y", "floating_base_rot_z"], 0.0, 0.0)
    tr.add_bound("r", "all", 2, lower=MIN_COM_HEIGHT)
    tr.add_bound("rd", "all", 0, lower=0.0)                 # moving forward
    tr.add_bound("r", 0, [0, 1], 0.0, 0.0)
    tr.add_bound("rd", 0, 2, 0.0, 0.0)
    goal = gait.stride / 2 if gait.symmetric else gait.stride
    tr.add_bound("r", n - 1, 0, goal, goal)
    # Periodicity, x_0[i] = sign x_{N-1}[j]: a symmetric half stride ends in the mirror image
    # of its start (mirror()), so that the half stride joined to its mirror image is one cycle,
    # continuous in q and in every velocity (the joints' too: without them the running trot's
    # seam jumped by 22.5 rad/s in a joint, and its angular momentum by 0.014 of at most 0.019
    # kg m^2/s, in flight); a full stride ends where it started but for the forward position.
    # The momenta need no ties of their own: H = A(q) v holds at every knot, so tying q and v
    # ties H (a tie on it too would be a dependent equality). The forces are tied as well:
    # nothing else fixes those of the first knot (backward Euler uses the rates at the end of
    # each step).
    if gait.symmetric:
        m = Mirror.from_robot(robot)
        pairs = {"q": _pairs(robot, m, False), "v": _pairs(robot, m, True),
                 "F": force_pairs(FEET, _partner(gait))}
    else:
        pairs = {"q": [(i, i, 1.0) for i, dof in enumerate(robot.dof_names) if dof != "floating_base_pos_x"],
                 "v": [(i, i, 1.0) for i in range(robot.nv)], "F": force_pairs(FEET)}
    periodic_ties(tr, pairs)
    add_self_collision(tr)
    tr.add_contact_between_knots(BETWEEN)
    return tr, initial_guess(tr, gait, home)


def add_self_collision(tr: Transcription, between: int = BETWEEN) -> None:
    """The legs D_MIN apart from each other (every pair of :meth:`~wholebody.robot.Robot`'s
    self-collision model) at every knot and at ``between`` configurations in each interval, as
    the nearest pairs' distances (:class:`~wholebody.constraints.NearestDistances`). The
    original kept only the left and right lower legs apart, on the gallop and the bound, by
    the hinge penalty (MinDistance) at the knots; then a side's front and back lower legs
    pass through each other under the body (by 19 to 24 mm, on every gait, at and between
    the knots)."""
    model = CollisionModel(tr.robot)
    tr.add_constraint(NearestDistances(model, D_MIN, slots=SELF_COLLISION_SLOTS, reach=SELF_COLLISION_REACH,
                                       name="self-collision"), range(tr.N))
    if between:
        tr.add_interpolated_collision(NearestDistances(model, D_MIN, slots=2, reach=SELF_COLLISION_REACH,
                                                       name="self-collision"), "all", per_interval=between)


def clearance_profile(gait: Gait, height: float = CLEARANCE, ramp: float = CLEARANCE_RAMP) -> np.ndarray:
    """(4, N) swing clearance per foot and knot: ``height`` at swing knots at least ``ramp``
    seconds (at the nominal time step) from the foot's nearest stance, growing linearly from 0
    towards it. Departure from the original, which asked for the full height at every swing
    knot: then a foot must drop the whole height in the last time step before touch-down, an
    impact whose velocity grows as 1/h, so the plan's rigid-body residual could not shrink as
    N grows (measured on the walking trot: 0.13 m g at 21 knots, 0.17 at 41; with the ramp,
    0.22 and 0.13, tests/test_trajopt.py)."""
    return gait.table.clearance(gait.period / (gait.num_knots - 1), height, ramp, _partner(gait))


def foot_paths(tr: Transcription, gait: Gait, home, body_x: np.ndarray, h: float, lift: float = 0.025):
    """Planned foot-centre positions (N, 3) per foot: on the ground under the hip at mid-stance
    during stance, and in swing a straight line from lift-off to the next touch-down raised by
    the largest clearance + ``lift`` sin(pi s). The body moves by body_x (N,) along x."""
    robot, n = tr.robot, tr.N
    speed = gait.speed
    t = np.arange(n) * h
    points = {p.name: p for p in tr.points}
    out = {}
    for foot, ivals in gait.table.intervals(h, _partner(gait)).items():
        offset = K.contact_positions(robot, home, [points[foot]])[0] - home[3:6] * [1, 1, 0]
        z0 = tr.terrain + points[foot].radius
        holds = [body_x[0] + speed * 0.5 * (a + b) + offset[0] for a, b in ivals]
        path = np.zeros((n, 3))
        for k, tk in enumerate(t):
            path[k, 1] = offset[1]
            inside = [i for i, (a, b) in enumerate(ivals) if a - 1e-9 <= tk <= b + 1e-9]
            if inside:
                path[k, 0], path[k, 2] = holds[inside[0]], z0
                continue
            prev = max(i for i, (a, b) in enumerate(ivals) if b < tk)
            s = (tk - ivals[prev][1]) / (ivals[prev + 1][0] - ivals[prev][1])
            path[k, 0] = (1 - s) * holds[prev] + s * holds[prev + 1]
            path[k, 2] = z0 + tr.clearance.max() + lift * np.sin(np.pi * s)
        out[foot] = path
    return out


def initial_guess(tr: Transcription, gait: Gait, home) -> np.ndarray:
    """A kinematic plan turned into a full guess by :func:`~wholebody.trajopt.initial_guess.
    kinematic_guess`: the body level, moving forward at the gait speed, its height following
    :func:`vertical_profile`, its highest point at the home height (the legs reach the ground
    at the ends of a stance) unless that takes the COM below its bound; the feet on footholds
    under the hips at mid-stance, swinging in arcs between them (:func:`foot_paths`)."""
    n = tr.N
    goal = gait.stride / 2 if gait.symmetric else gait.stride
    h = gait.period / (n - 1)
    com_home = K.com(tr.robot, home)
    r_z = vertical_profile(tr.stance.any(axis=0), h)
    r_z -= r_z.max()
    r_z += max(0.0, MIN_COM_HEIGHT + 0.005 - com_home[2] - r_z.min())
    base = np.tile(home[:6], (n, 1))
    base[:, 3] += goal * np.arange(n) / (n - 1) - com_home[0]
    base[:, 5] += r_z
    return kinematic_guess(tr, base, foot_paths(tr, gait, home, base[:, 3], h), h)
