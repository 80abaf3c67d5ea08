"""Atlas running through a doorway under a tilted beam: the paper's Fig. 4 (the add_obstacle
option of testRunning.m in the 2014 MATLAB planner; every number and its source:
``docs/scenes/atlas_door.md``).

The runner of :mod:`.atlas_running` takes one step through a door in a 0.2 m wall whose
opening is 0.83 m wide and 2 m high, past a beam of radius 0.1 m that crosses the opening just
behind the wall, tilted 30 degrees: 1.39 m above the ground (its axis) at the opening's -y
jamb, 1.87 m at its +y jamb. It starts at the apex of a flight with its base at x = -1 and
ends at the apex of the next flight past the wall and the beam, in the posture, momentum
and COM velocity of the periodic half stride's first and last knots; the total time is free
in [0, 5] s. Every body keeps 0.03 m from the walls, the lintel, the beam, the ground and the
other bodies, so the torso has to duck or lean under the beam.

Adaptations (besides those of :mod:`.atlas_running`, which this scene inherits):

* the boundary knots take every coordinate but the base's x and y from the periodic plan's
  first and last knots, with H, H' and the COM velocity, as the original did (joint_tol = 0,
  com_tol = 0); the COM height follows from q (r = com(q) in this project);
* the door stands at x = -0.3 (DOOR_X; the original's obstacle_x_position was 0) and the base
  ends at x >= 0.4 (END_X), where the original asked x >= 0: the v5 model's backpack reaches
  0.42 m behind the base, so that the end posture is clear of the beam only from 0.55 to 0.7 m
  past the door on (with the standing and the arms-forward postures), and with the door at 0
  the step is a leap of 1.6 m or more (the periodic step is 1 m);
* it is solved by continuation (:func:`stages`), where the original seeded q linear from the
  start to an end posture at x = 0.5: the periodic half stride shifted to start at -1 (so it
  ends at 0) and SEED_Y towards the beam's high end, the step lengthened to END_X in
  LENGTHEN_STAGES stages with no obstacle, then the obstacles eased in from out of the way
  (:func:`eased`); a stage that fails with the boundary momenta held is solved with them free
  and then pulled back to the stride's (:func:`solve`); every solve before the last stage's
  only seeds the next: it minimizes its distance from where it starts, not the scene's costs
  (SEED_DISTANCE), and ends within SEED_TOLERANCE;
* the obstacles are checked against the start posture (base at start_x) and the end posture
  (base at end_x) before any solve: an obstacle within d_min of either is an error;
* the periodic half stride it starts from is planned with collision at the knots only (the
  runner ``Running(between=0)``, as the doorway's stages before the last);
* the runner holds its arms forward (``Running(posture="arms_forward")``, POSTURE), in the
  periodic half stride and so at both ends of the step, where the original's runner passed
  the door with the stride of Fig. 3: the v5 model's standing posture spans 1.235 m across in
  the stride (the hands 0.62 m out), and the opening is 0.83 m;
* the collision rows have corner rows (CORNERS: a robot box flat above the ground or along a
  wall makes a pair's distance kink, which collapsed SCP's trust region).
"""

from __future__ import annotations

from contextlib import contextmanager, nullcontext
from dataclasses import asdict, dataclass, field, replace
from functools import partial

import numpy as np

from .. import kinematics as K
from ..collision import CollisionModel, WorldBox, WorldCapsule, world_from_descriptions
from ..constraints import MinDistance
from ..robot import Robot, load_robot
from ..trajectory import SceneInfo
from ..trajopt.bounds import add_velocity_limits
from ..trajopt.costs import Costs, QuadraticCost
from ..trajopt.scp import trust_scale
from ..trajopt.stages import StageLog, continuation, single
from ..trajopt.torques import LIMITS_RESIDUAL_BOUND, RESIDUAL_BOUND, FloatingBaseResidual, selected_rows
from ..trajopt.transcription import Transcription
from ..verify import verify_trajectory
from . import atlas_running as AR


class DoorError(AR.RunningError):
    """An ill-posed doorway scene (names the bad setting)."""


def paper_obstacles(x0: float = 0.0) -> tuple:
    """The walls, the lintel and the beam of testRunning.m's addObstacle, the beam at x = x0:
    boxes by centre and edge lengths; the beam a capsule of radius 0.1 m around a 5 m segment
    centred at (x0, -1, 1), along the local z axis rolled by 120 degrees, (0, -sin 120, cos 120)."""
    roll = np.radians(120.0)
    centre, half = np.array([x0, -1.0, 1.0]), 2.5 * np.array([0.0, -np.sin(roll), np.cos(roll)])
    return (WorldBox("wall1", (x0 - 0.2, -1.565, 1.0), (0.2, 2.47, 2.0)),
            WorldBox("wall2", (x0 - 0.2, 0.65, 1.0), (0.2, 0.30, 2.0)),
            WorldBox("lintel", (x0 - 0.2, -1.0, 2.25), (0.2, 3.6, 0.5)),
            WorldCapsule("beam", tuple(centre + half), tuple(centre - half), 0.1))


# [m], where the beam crosses (the original's obstacle_x_position, 0 in its test). The v5
# model's backpack reaches 0.42 m behind its base, so the end posture clears the beam by d_min
# only well past the door; with the door at 0 the step through it would be a leap of 1.7 m
# where the periodic step is 1 m (docs/scenes/atlas_door.md).
DOOR_X = -0.3
# [m], the least base x of the last knot: 0.7 m past the door (the original asked x >= 0 with
# the door at 0), where the arms-forward end posture clears the beam by d_min.
END_X = DOOR_X + 0.7
LENGTHEN_STAGES = 1     # see stages()
# [m], the seed's base and COM moved this much towards the beam's high end (+y), see solve()
SEED_Y = 0.06
# The boundary momenta pulled back from free to the stride's in this many equal steps when a
# stage fails with them held (see solve): in one step SCP does not converge, and more steps
# cost more solves.
MOMENTUM_STAGES = 2
MOMENTA = ("rd", "k", "kd")     # the boundary knots' COM velocity, centroidal angular momentum, its rate
CORNERS = True          # corner rows for robot shapes near world shapes (see NearestDistances)
SLOTS = 32              # collision rows per knot
POSTURE = "arms_forward"    # the runner's nominal posture (atlas_running.POSTURES)
# Collision configurations between knots in the doorway as stated (the running scene's
# default); the continuation's stages before it have none, see stages()
BETWEEN = 3
# Every solve of the continuation but the last stage's only seeds the next one (see solve): it
# ends at the first accepted step that leaves every constraint set within SEED_TOLERANCE, with no
# optimality test (SCP; IPOPT and SLSQP take the tolerance only). The last stage (the doorway as
# stated) is solved to the caller's tolerance.
SEED_TOLERANCE = 1e-4
SEED_OPTIONS = {"scp": {"optimality": np.inf}}
# A seed minimizes only its distance from where it starts, SEED_DISTANCE x sum_i ((x_i - x0_i) /
# s_i)^2 with s SCP's trust scale of each variable (trajopt.scp.trust_scale), in place of the
# scene's costs, which the last stage then optimizes from the seeds: the distance keeps a seed
# from wandering, and a weight much larger moves the plan elsewhere.
SEED_DISTANCE = 0.01
SEED_START = "distance from the seed's start"      # the name of that cost term
# The last stage's floating-base residual rows at every knot from the start (a threshold of 0 of
# the bound, see trajopt.torques.selected_rows): one round of SCP, where rows added in rounds as the
# residual comes near its bound take several solves.
RESIDUAL_THRESHOLD = 0.0
# After the continuation, the doorway's plan is solved again with every joint torque within its
# effort limit and each entry of the floating-base residual within LIMITS_RESIDUAL_BOUND [m g]
# (trajopt.torques; within_torque_limits). Measured from the doorway's plan: three solves, 138
# SCP iterations, the cost 4267.9 (4284.2 before), the torques within their limits (10.5 times
# them before), the residual force 0.035 m g and its moment about the COM 0.039 m g m (0.346 and
# 0.283, with all three entries at the last stage's 0.2; at 0.025 m g an entry, 0.043 and 0.052).


@dataclass(frozen=True)
class Doorway:
    """The doorway scene: the base starts at ``start_x`` and ends at ``end_x`` or beyond [m];
    ``obstacles`` are world shapes (default: :func:`paper_obstacles`); collision at the knots
    and at ``between`` configurations in each interval; with ``velocity_limits`` every joint's
    rate within the model's limit at every knot; with ``residual_bound`` [m g] the whole-body
    floating-base residual within it (:class:`~wholebody.trajopt.torques.FloatingBaseResidual`,
    rows where they are needed: :func:`~wholebody.trajopt.torques.selected_rows`;
    None: free); the runner is ``run`` (by default the
    periodic half stride with collision at its knots only and the arms forward, POSTURE)."""

    start_x: float = -1.0
    end_x: float = END_X
    obstacles: tuple = field(default_factory=lambda: paper_obstacles(DOOR_X))
    between: int = BETWEEN
    velocity_limits: bool = True
    residual_bound: float | None = RESIDUAL_BOUND
    run: AR.Running = field(default_factory=lambda: AR.Running(between=0, posture=POSTURE))
    max_time: float = 5.0                   # [s], the original's tf_range = [0, 10 T]

    def __post_init__(self):
        for name in ("start_x", "end_x"):
            if not np.isfinite(getattr(self, name)):
                raise DoorError(f"{name} must be finite, got {getattr(self, name)}")
        if self.end_x <= self.start_x:
            raise DoorError(f"end_x = {self.end_x} must be past start_x = {self.start_x}")
        if isinstance(self.between, bool) or int(self.between) != self.between or self.between < 0:
            raise DoorError(f"between must be an integer >= 0, got {self.between}")
        if not (np.isfinite(self.max_time) and self.max_time > 0):
            raise DoorError(f"max_time must be > 0 s, got {self.max_time}")
        bound = self.residual_bound
        if bound is not None and not (np.isfinite(bound) and bound > 0):
            raise DoorError(f"residual_bound must be > 0 m g or None, got {self.residual_bound}")

    def beam(self) -> WorldCapsule | None:
        return next((o for o in self.obstacles if o.name == "beam"), None)

    def parameters(self) -> dict:
        """The scene's settings as plain values (the obstacles are the plan's world)."""
        return {"start_x": self.start_x, "end_x": self.end_x, "between": self.between,
                "velocity_limits": self.velocity_limits, "residual_bound": self.residual_bound,
                "max_time": self.max_time, "run": asdict(self.run)}


def build(stride: Transcription, stride_x: np.ndarray, door: Doorway | None = None,
          robot: Robot | None = None) -> Transcription:
    """The transcription of the doorway step, its boundary knots from a periodic half stride
    solved on ``stride`` (a transcription of :func:`.atlas_running.build`, solution
    ``stride_x``)."""
    door = door or Doorway()
    robot = robot or stride.robot
    run = door.run
    if stride.N != run.num_knots:
        raise DoorError(f"the periodic half stride has {stride.N} knots, the door scene's runner "
                        f"{run.num_knots}")
    tr, _ = AR.running_problem(run, robot, (0.0, door.max_time))
    L = stride.layout
    q, last = L.get(stride_x, "q"), tr.N - 1
    x_dof = robot.dof_index("floating_base_pos_x")
    _check_clear(robot, door, q[0], q[last])
    planar = (x_dof, robot.dof_index("floating_base_pos_y"))
    rest = [i for i in range(robot.nq) if i not in planar]
    for k in (0, last):
        tr.add_bound("q", k, rest, q[k, rest], q[k, rest])
    hold_momenta(tr, boundary_momenta(stride, stride_x))
    tr.add_bound("q", 0, x_dof, None, door.start_x)
    tr.add_bound("q", last, x_dof, door.end_x, None)
    AR.add_collision(tr, door_model(robot, door), door.between, slots=SLOTS, corners=CORNERS)
    if door.velocity_limits:
        add_velocity_limits(tr)
    tr.scene = SceneInfo("door", door.parameters(), tuple(o.describe() for o in door.obstacles))
    return tr


def shifted_stride(stride: Transcription, stride_x: np.ndarray, start_x: float, y: float = 0.0) -> np.ndarray:
    """The periodic half stride moved forward or back so that its base starts at ``start_x``,
    and sideways by ``y`` (the base and the COM moved alike): the first stage's seed
    (:func:`stages`)."""
    ix, robot = stride.layout.idx, stride.robot
    x_dof, y_dof = robot.dof_index("floating_base_pos_x"), robot.dof_index("floating_base_pos_y")
    seed = np.array(stride_x, float)
    shift = start_x - seed[ix["q"][0, x_dof]]
    for dof, axis, move in ((x_dof, 0, shift), (y_dof, 1, y)):
        seed[ix["q"][:, dof]] += move
        seed[ix["r"][:, axis]] += move
    return seed


def boundary_momenta(tr: Transcription, x: np.ndarray) -> np.ndarray:
    """The COM velocity, the centroidal angular momentum and its rate (MOMENTA) at the first
    and the last knot of x, stacked block after block."""
    ix = tr.layout.idx
    return np.asarray(x)[np.concatenate([ix[block][[0, tr.N - 1]].ravel() for block in MOMENTA])]


def hold_momenta(tr: Transcription, values: np.ndarray | None) -> None:
    """Fix the boundary momenta to ``values`` (stacked as :func:`boundary_momenta` gives
    them), or free them (None), by :meth:`~wholebody.trajopt.transcription.Transcription.
    add_bound`."""
    pieces = [(block, k) for block in MOMENTA for k in (0, tr.N - 1)]
    width = [tr.layout.idx[block].shape[1] for block, _ in pieces]
    if values is not None and np.shape(values) != (sum(width),):
        raise DoorError(f"the boundary momenta are {sum(width)} numbers, got shape {np.shape(values)}")
    start = np.cumsum([0] + width)
    for (block, k), a, b in zip(pieces, start[:-1], start[1:], strict=True):
        lower, upper = (-np.inf, np.inf) if values is None else (values[a:b], values[a:b])
        tr.add_bound(block, k, None, lower, upper)


def lengthened(tr: Transcription, x: np.ndarray, end_x: float) -> np.ndarray:
    """x with its last flight stretched forward so that the base ends at ``end_x`` (if it ends
    short of it): the base's and the COM's x moved by a share of the gap that grows linearly
    from 0 at the last stance knot to all of it at the last knot; the stance is untouched."""
    ix, x_dof = tr.layout.idx, tr.robot.dof_index("floating_base_pos_x")
    out = np.array(x, float)
    gap = end_x - out[ix["q"][-1, x_dof]]
    if gap <= 0:
        return out
    last_stance = int(np.flatnonzero(tr.stance.any(axis=0))[-1])
    share = np.clip((np.arange(tr.N) - last_stance) / (tr.N - 1 - last_stance), 0.0, 1.0)
    out[ix["q"][:, x_dof]] += gap * share
    out[ix["r"][:, 0]] += gap * share
    return out


# The directions in which each obstacle of the paper's doorway is moved out of the way while
# the continuation eases it in (see stages); any other obstacle is lifted.
EASE_AWAY = {"wall1": (0.0, -1.0, 0.0), "wall2": (0.0, 1.0, 0.0), "lintel": (0.0, 0.0, 1.0),
             "beam": (0.0, 0.0, 1.0)}
EASE_DISTANCE = 0.25    # [m], how far they start out of the way
EASE_STAGES = 3


def eased(obstacles, share: float) -> tuple:
    """The obstacles moved ``share`` * EASE_DISTANCE out of the way (EASE_AWAY; 0: where they
    are)."""
    out = []
    for o in obstacles:
        move = share * EASE_DISTANCE * np.asarray(EASE_AWAY.get(o.name, (0.0, 0.0, 1.0)))
        if isinstance(o, WorldCapsule):
            out.append(replace(o, start=tuple(np.add(o.start, move)), end=tuple(np.add(o.end, move))))
        else:
            out.append(replace(o, center=tuple(np.add(o.center, move))))
    return tuple(out)


def stages(door: Doorway) -> list[Doorway]:
    """The scenes solved in turn, each from the solution of the one before (a continuation):
    the step lengthened in LENGTHEN_STAGES equal stages from the periodic half stride's own
    length to end_x with no obstacle, then the obstacles eased in from EASE_DISTANCE out of
    the way in EASE_STAGES stages (:func:`eased`), then the doorway itself: all of these with
    collision at the knots only and no velocity limit, and last the doorway as stated (with
    ``between``, ``velocity_limits`` and the residual bound; a knots-only doorway is its own
    last stage)."""
    first = door.start_x + door.run.stride / 2
    ends = np.linspace(first, door.end_x, LENGTHEN_STAGES + 1)[1:]
    shares = np.linspace(1.0, 0.0, EASE_STAGES + 1)[:-1]
    knots_only = replace(door, between=0, velocity_limits=False, residual_bound=None)
    return ([replace(knots_only, end_x=float(e), obstacles=()) for e in ends]
            + [replace(knots_only, obstacles=eased(door.obstacles, s)) for s in shares]
            + ([door] if door == knots_only else [knots_only, door]))


STRIDE = "the periodic half stride"     # the name of the first solve of plan()


def solve(stride: Transcription, stride_x: np.ndarray, door: Doorway | None = None,
          robot: Robot | None = None, method: str = AR.METHOD, callback=None,
          seed_tolerance: float | None = SEED_TOLERANCE, log: StageLog | None = None,
          **options) -> StageLog:
    """The doorway step by the continuation of :func:`stages`, from the periodic half stride
    shifted to start_x and SEED_Y towards the beam's high end. A stage that fails with the
    boundary momenta held is solved again from the stage before with them free
    (:func:`hold_momenta`), then with them pulled back to the stride's in MOMENTUM_STAGES equal
    steps, each from the solution of the one before: the continuation's plans lean and duck
    with more angular momentum in the flights than the stride has, and with the momenta held
    SCP stops on the first flight's angular-momentum row, which only a move of every flight
    knot at once can satisfy (docs/scenes/atlas_door.md). The stage where that always happens
    starts with them free (:func:`held_first`). Every solve before the last stage's only seeds
    the next: it minimizes its distance from where it starts in place of the scene's costs
    (:func:`seed_costs`) and ends within ``seed_tolerance`` (SEED_TOLERANCE, SEED_OPTIONS; None:
    every solve with the scene's costs to the caller's tolerance). Returns the solves'
    :class:`~wholebody.trajopt.stages.StageLog` (its problem: the doorway's transcription), each
    record named by :func:`describe` and the boundary momenta, with the notes ``stage`` (the
    Doorway), ``momenta`` ("held", "free" or "pulled back k/n") and ``seed_tolerance`` (None for
    the last stage's solves); ``callback`` receives each record as it ends, and the records are
    appended to ``log`` when one is given."""

    door = door or Doorway()
    if seed_tolerance is not None and not (np.isfinite(seed_tolerance) and seed_tolerance > 0):
        raise DoorError(f"seed_tolerance must be > 0 or None, got {seed_tolerance}")
    solves = _doorway(stride, stride_x, door, robot, {"method": method, **options}, seed_tolerance)
    return continuation(solves, callback, log)


def _doorway(stride, stride_x, door: Doorway, robot, options: dict, seed_tolerance):
    """The stages of :func:`solve`."""
    seeding = {**options, **SEED_OPTIONS.get(options["method"], {}), "tolerance": seed_tolerance}
    x = shifted_stride(stride, stride_x, door.start_x, SEED_Y)
    last = stages(door)[-1]
    for stage in stages(door):
        tr = build(stride, stride_x, stage, robot)
        x = lengthened(tr, x, stage.end_x)
        seed = None if stage == last or seed_tolerance is None else seed_tolerance
        step = partial(_stage_solve, tr, stage, describe(stage, door), seed,
                       options if seed is None else seeding)
        result = (yield from step(x, "held")).result if held_first(stage, door) else None
        if result is None or not result.converged:
            held = boundary_momenta(tr, tr.lower)
            hold_momenta(tr, None)
            try:
                result = (yield from step(x, "free")).result
                free = boundary_momenta(tr, result.x)
                for i in range(1, MOMENTUM_STAGES + 1):
                    if not result.converged:
                        break
                    share = i / MOMENTUM_STAGES
                    hold_momenta(tr, (1 - share) * free + share * held)
                    result = (yield from step(result.x, f"pulled back {i}/{MOMENTUM_STAGES}")).result
            finally:
                hold_momenta(tr, held)          # the stage's problem as stated, whatever the result
        x = result.x


def _stage_solve(tr: Transcription, stage: Doorway, what: str, seed: float | None, options: dict, x,
                 momenta: str):
    """One solve of ``stage`` (described as ``what``) from x, the boundary momenta as ``momenta``
    says: a seed (``seed``, its tolerance, not None) minimizes SEED_DISTANCE; a stage with a
    residual bound is solved with the residual's rows (RESIDUAL_THRESHOLD, chosen afresh).
    Returns the last record."""
    name = f"{what} (boundary momenta {momenta})"
    notes = {"stage": stage, "momenta": momenta, "seed_tolerance": seed}
    with seed_costs(tr, x) if seed is not None else nullcontext():
        if stage.residual_bound is None:
            return (yield from single(name, tr, x, options, notes))
        for old in [c for c in tr.sets if isinstance(c, FloatingBaseResidual)]:
            tr.remove_set(old)
        residual = FloatingBaseResidual(tr.robot, stage.residual_bound)
        return (yield from selected_rows(tr, x, [residual], threshold=RESIDUAL_THRESHOLD, name=name,
                                         options=options, notes=notes))


@contextmanager
def seed_costs(tr: Transcription, x0):
    """While a seed is solved, ``tr``'s costs are its distance from x0 alone (SEED_DISTANCE,
    the term "distance from the seed's start"); the scene's costs come back afterwards."""

    scene = tr.costs
    tr.costs = Costs(tr.n)
    tr.add_cost(QuadraticCost.distance(SEED_START, x0, trust_scale(tr), SEED_DISTANCE))
    try:
        yield
    finally:
        tr.costs = scene


def held_first(stage: Doorway, door: Doorway) -> bool:
    """Whether :func:`solve` tries ``stage`` with the boundary momenta held before it frees
    them: every stage but the first with the doorway's own obstacles at the knots only, where
    with them held SCP does not converge."""
    return not (stage.obstacles == door.obstacles and stage.between == 0)


def describe(stage: Doorway, door: Doorway | None = None) -> str:
    """A stage of :func:`stages` in words: where the step ends, and how far its obstacles are
    out of the way of those of ``door`` (default: the paper's doorway)."""
    where = f"end x >= {stage.end_x:.3f}"
    if not stage.obstacles:
        return where + ", no obstacle"
    away = stage.beam().start[2] - _beam(door).start[2]
    if away > 1e-9:
        return where + f", the obstacles {away:.3f} m out of the way"
    limits = ", the joints within their velocity limits" if stage.velocity_limits else ""
    residual = "" if stage.residual_bound is None else f", the residual within {stage.residual_bound} m g"
    return f"{where}, the doorway, collision at {stage.between} configurations a step{limits}{residual}"


def door_model(robot: Robot, door: Doorway) -> CollisionModel:
    """Atlas against itself, the ground and the door's obstacles (:func:`.atlas_running.
    collision_model`)."""
    return AR.collision_model(robot, door.obstacles)


def _check_clear(robot: Robot, door: Doorway, q_start, q_end) -> None:
    """An obstacle within d_min of the start posture (base at start_x) or of the end posture
    (base at end_x) makes the scene ill-posed."""
    x_dof = robot.dof_index("floating_base_pos_x")
    start, end = np.array(q_start, float), np.array(q_end, float)
    start[x_dof], end[x_dof] = door.start_x, door.end_x
    model = CollisionModel(robot, world=list(door.obstacles), only_between=([], []))
    for what, posture in (("start", start), ("end", end)):
        near = [p for p in model.distances(posture, within=AR.D_MIN) if p.distance < AR.D_MIN]
        if near:
            worst = min(near, key=lambda p: p.distance)
            name = worst.shape2.removeprefix("world_")
            raise DoorError(f"obstacle {name!r} is {worst.distance:.3f} m from "
                            f"the {what} posture's {worst.body1} (base x = {posture[x_dof]:.2f} m), less "
                            f"than d_min = {AR.D_MIN} m: move the obstacle or the {what}")


def certificate(tr: Transcription, traj, door: Doorway | None = None):
    """The plan certificate (:func:`wholebody.verify.verify_trajectory`) with the collision
    constraints in metres at the knots (``door`` is taken for the same call as the other
    scenes' certificates; the step has no seam to check)."""
    return verify_trajectory(tr.robot, traj, distances=tr.distance_constraints())


def plan_certificate(traj):
    """The certificate of a saved plan of the doorway: its bodies against each other, the
    ground and the obstacles the plan records, at and between the knots (the problem's own
    distance rows are its stages', which a saved plan does not rebuild)."""
    robot = load_robot(traj.robot)
    model = AR.collision_model(robot, world_from_descriptions(traj.scene.world))
    return verify_trajectory(robot, traj, apart=[MinDistance(model, 0.0, name="bodies and the doorway")])


def _beam(door: Doorway | None) -> WorldCapsule:
    beam = (door or Doorway()).beam()
    if beam is None:
        raise DoorError("the scene has no obstacle named 'beam'")
    return beam


def beam_clearance(robot: Robot, traj, door: Doorway | None = None) -> np.ndarray:
    """(N,) the smallest distance [m] of any body to the beam at each knot."""
    model = CollisionModel(robot, world=[_beam(door)], only_between=([], []))
    return np.array([model.min_distance(q) for q in traj.q])


def head_under_beam(robot: Robot, traj, door: Doorway | None = None, reach: float = 0.25):
    """(lowest height [m], knots): the head's origin at the knots where it is within ``reach``
    [m] of the beam's plane (x = the beam's x), and the lowest of its heights there (nan when
    the head never comes that near)."""
    beam = _beam(door)
    head = np.array([K.frame_pose(robot, q, "head")[:3, 3] for q in traj.q])
    knots = np.flatnonzero(np.abs(head[:, 0] - beam.start[0]) <= reach)
    return (float(head[knots, 2].min()) if knots.size else float("nan")), knots


def plan(door: Doorway | None = None, robot: Robot | None = None, method: str = AR.METHOD, callback=None,
         **options) -> StageLog:
    """The periodic half stride (:func:`.atlas_running.build`, the first record, STRIDE), then
    the doorway step from it (:func:`solve`), then its torques within their limits
    (:func:`within_torque_limits`); ``options`` go to every solve, ``callback``
    receives each record as it ends. Returns every solve's
    :class:`~wholebody.trajopt.stages.StageLog` (its problem: the doorway's transcription)."""
    door = door or Doorway()
    robot = robot or load_robot("atlas")
    stride, x0 = AR.build(door.run, robot)
    log = continuation(single(STRIDE, stride, x0, {"method": method, **options}), callback)
    if log.interrupted:
        return log
    log = solve(stride, log.result.x, door, robot, method, callback, log=log, **options)
    if log.interrupted or not log.success:
        return log
    return within_torque_limits(log.problem, log.result.x, method, callback=callback, log=log, **options)


def within_torque_limits(tr: Transcription, x: np.ndarray, method: str = AR.METHOD, **options) -> StageLog:
    """The doorway's plan x of ``tr`` solved again with every joint torque within its effort
    limit and each entry of the floating-base residual within LIMITS_RESIDUAL_BOUND [m g]
    (:func:`.atlas_running.within_torque_limits` at the full limits; the running stride's
    tracking margin is not tried here); ``options`` (``callback``, ``log`` among them) go to
    :func:`~wholebody.trajopt.torques.solve_within_limits`. The sets stay in ``tr``."""
    return AR.within_torque_limits(tr, x, method, fraction=1.0, residual_bound=LIMITS_RESIDUAL_BOUND,
                                   **options)
