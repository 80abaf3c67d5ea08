"""Every scene the package plans, registered by robot and name, each planned the same way.

``scene("atlas", "door").plan()`` returns a :class:`Plan` whatever the scene: the planned
trajectory (which records its scene, its world and how it repeats), its certificate, and every
solve in order. The command line's ``plan`` reads this registry; ``wholebody plan --help``
lists it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

from . import provenance
from .constraints import MinDistance
from .errors import WholeBodyError
from .parameters import Parameter, completed, find
from .robot import load_robot
from .scenarios import atlas_door as door
from .scenarios import atlas_monkey_bars as bars
from .scenarios import atlas_running as running
from .scenarios import atlas_salmon_ladder as ladder
from .scenarios import littledog_gaits as gaits
from .trajopt.interrupt import stop_on_interrupt
from .trajopt.solvers import get_solver
from .trajopt.stages import StageLog, continuation, single
from .verify import verify_trajectory


class SceneError(WholeBodyError, ValueError):
    """An unknown robot or scene (names the valid ones)."""


@dataclass
class Plan:
    """A planned scene: the ``trajectory``, its ``certificate``, ``solves`` (every solve in the
    order it ran, a :class:`~wholebody.trajopt.stages.StageLog`), ``success`` (every stage's
    plan feasible) and the ``problem`` of the last solve (None for a motion stitched from
    several problems)."""

    trajectory: object
    certificate: object
    solves: StageLog = field(default_factory=StageLog)
    success: bool = False
    problem: object = None

    @property
    def result(self):
        """The last solve's result."""
        return self.solves.result

    @property
    def interrupted(self) -> bool:
        return self.solves.interrupted

    @property
    def iterations(self) -> int:
        return self.solves.iterations

    @property
    def time_s(self) -> float:
        return self.solves.time_s


@dataclass(frozen=True)
class Scene:
    """A scene: its ``robot`` and ``name``, what it is (``about``), the function that plans it
    (``planner(name, values, method, report, **options) -> Plan``, ``values`` every parameter's;
    :func:`one_problem` makes one for a scene that is one problem), the solver it is planned
    with by default, its ``parameters`` (:class:`~wholebody.parameters.Parameter`; none: it is
    planned as the paper does), and ``resolve(name, values)``, what a parameter of None stands
    for (the scene's own values, so that a record of a plan has them all)."""

    robot: str
    name: str
    about: str
    planner: Callable[..., Plan]
    method: str = "scp"
    parameters: tuple[Parameter, ...] = ()
    resolve: Callable[[str, dict], dict] | None = None
    certify: Callable[[object], object] | None = None

    def certificate(self, traj):
        """The certificate of a saved plan of this scene (``certify(traj)``, which rebuilds what
        it needs from the plan; by default :func:`~wholebody.verify.verify_trajectory` with the
        robot's bodies checked against each other)."""
        if self.certify is not None:
            return self.certify(traj)
        robot = load_robot(traj.robot)
        return verify_trajectory(robot, traj, apart=[MinDistance.self_collision(robot)])

    def parameter(self, name: str) -> Parameter:
        """The parameter ``name``, or a ParameterError listing the scene's parameters."""
        return find(self.parameters, name, f"scene {self.name!r}")

    def values(self, given: dict | None = None) -> dict:
        """Every parameter, the ``given`` values checked over the defaults (a ParameterError
        names an unknown parameter or a bad value)."""
        return completed(self.parameters, dict(given or {}), f"scene {self.name!r}")

    def resolved(self, given: dict | None = None) -> dict:
        """:meth:`values` with each None replaced by what it stands for."""
        values = self.values(given)
        return values | (self.resolve(self.name, values) if self.resolve is not None else {})

    def plan(self, method: str | None = None, report: Callable[[str], None] | None = None,
             parameters: dict | None = None, **options) -> Plan:
        """Plan the scene (``method``: a solver of :data:`wholebody.trajopt.SOLVERS`; ``report``
        receives a line as each stage ends; ``parameters``: values of the scene's
        :attr:`parameters`, the others at their defaults; ``options`` go to every solve). A
        Ctrl-C stops the solve under way at the end of its iteration and the stages after it
        at once: the plan is then the last accepted iterate, marked interrupted."""

        method = method or self.method
        get_solver(method)
        values = self.values(parameters)
        with stop_on_interrupt():
            planned = self.planner(self.name, values, method, report or (lambda line: None), **options)
        traj = planned.trajectory
        traj.status = traj.status or planned.result.status()
        traj.provenance = provenance.of_plan(method)
        return planned


def _lines(report):
    """A continuation's callback: each record in one line through ``report``."""
    return lambda record: report("  " + record.line())


def one_problem(build: Callable, certificate: Callable | None = None) -> Callable[..., Plan]:
    """The planner of a scene that is one problem: ``build(name, **values)`` gives
    (transcription, initial guess) at the scene's parameter values, solved once;
    ``certificate(tr, traj)`` is its certificate (default:
    :func:`~wholebody.verify.verify_trajectory` with the problem's collision constraints)."""

    def planner(name: str, values: dict, method: str, report, **options) -> Plan:
        tr, x0 = build(name, **values)
        log = continuation(single(name, tr, x0, {"method": method, **options}), _lines(report))
        traj = log.trajectory()
        report_ = (certificate(tr, traj) if certificate is not None
                   else verify_trajectory(tr.robot, traj, distances=tr.distance_constraints()))
        return Plan(traj, report_, log, log.success, tr)

    return planner


def plan_running(name: str, values: dict, method: str, report, **options) -> Plan:
    """Atlas running of Fig. 3: the half stride's problem, then its torques within a margin of
    their limits and its residual held (:func:`.scenarios.atlas_running.within_torque_limits`),
    as notebook 05 plans it."""

    tr, x0 = running.build_scene(name, **values)
    log = continuation(single(name, tr, x0, {"method": method, **options}), _lines(report))
    if log.success and not log.interrupted:
        log = running.within_torque_limits(tr, log.result.x, method, callback=_lines(report), log=log,
                                           **options)
    traj = log.trajectory()
    return Plan(traj, running.certificate(tr, traj), log, log.success, tr)


def plan_door(name: str, values: dict, method: str, report, **options) -> Plan:
    """The doorway of Fig. 4: the periodic half stride, then the continuation's stages, then
    its torques within their limits (:func:`.scenarios.atlas_door.plan`)."""

    log = door.plan(door.Doorway(), method=method, callback=_lines(report), **options)
    traj = log.trajectory()
    return Plan(traj, door.certificate(log.problem, traj), log, log.success, log.problem)


def plan_monkey_bars(name: str, values: dict, method: str, report, **options) -> Plan:
    """The monkey-bar sequence of Fig. 5, or its landing alone (:mod:`.scenarios.atlas_monkey_bars`)."""

    names = bars.STAGES if name == "monkey_bars" else ("landing",)
    plans, traj, _ = bars.plan_sequence(names, report=report, method=method, **options)
    traj.scene = replace(traj.scene, name=name)
    log = StageLog([replace(r, name=f"{p.name}: {r.name}") for p in plans for r in p], name=name)
    success = len(plans) == len(names) and all(p.success for p in plans)
    return Plan(traj, bars.certificate(traj, plans[0].problem.robot), log, success,
                plans[0].problem if len(plans) == 1 else None)


def plan_salmon_ladder(name: str, values: dict, method: str, report, **options) -> Plan:
    """One hop of the salmon ladder of Fig. 6 (:mod:`.scenarios.atlas_salmon_ladder`)."""

    log = ladder.plan(method=method, callback=_lines(report), **options)
    traj = log.trajectory()
    return Plan(traj, ladder.plan_certificate(traj), log, log.success, log.problem)


def plan_gait(name: str, values: dict, method: str, report, **options) -> Plan:
    """A LittleDog gait of Fig. 7: its problem, then its floating-base residual held
    (:func:`.scenarios.littledog_gaits.plan`)."""

    values = dict(values)
    bound = values.pop("residual_bound")
    tr, x0 = gaits.build_scene(name, **values)
    log = gaits.plan(tr, x0, bound, method=method, callback=_lines(report), **options)
    traj = log.trajectory()
    return Plan(traj, gaits.certificate(tr, traj), log, log.success, tr)


_GAITS = {"walking_trot": "a walking trot at 0.4 m/s (Fig. 7)",
          "running_trot": "a running trot at 0.9 m/s, with flight (Fig. 7)",
          "rotary_gallop": "a rotary gallop at 1.0 m/s (Fig. 7)",
          "bound": "a bound at 1.2 m/s (Fig. 7)"}

SCENES: dict[tuple[str, str], Scene] = {
    (s.robot, s.name): s for s in (
        *(Scene("littledog", gait, about, plan_gait,
                parameters=gaits.PARAMETERS, resolve=gaits.resolved, certify=gaits.plan_certificate)
          for gait, about in _GAITS.items()),
        Scene("atlas", "running", "a periodic running half stride at 2 m/s, heel-toe contact (Fig. 3)",
              plan_running,
              parameters=running.PARAMETERS, resolve=running.resolved, certify=running.plan_certificate),
        Scene("atlas", "door", "one running step through a doorway under a tilted beam, in stages (Fig. 4)",
              plan_door, certify=door.plan_certificate),
        Scene("atlas", "monkey_bars", "take-off, four swings and a landing by complementarity (Fig. 5)",
              plan_monkey_bars, certify=bars.certificate),
        Scene("atlas", "monkey_bars_landing", "the landing from the last bar, its contacts decided by "
              "complementarity", plan_monkey_bars, certify=bars.certificate),
        Scene("atlas", "salmon_ladder", "one hop of the bar from rung 1 to rung 2 (Fig. 6)",
              plan_salmon_ladder, certify=ladder.plan_certificate),
    )}


def register(scene: Scene) -> Scene:
    """Add ``scene`` to the registry, which the command line (``wholebody plan``), the
    benchmarks and :func:`scene` read; a robot and name already registered is an error."""
    if not isinstance(scene, Scene):
        raise SceneError(f"register takes a Scene, got {type(scene).__name__}")
    if (scene.robot, scene.name) in SCENES:
        raise SceneError(f"scene {scene.name!r} of {scene.robot} is registered already; "
                         f"its scenes: {', '.join(names(scene.robot))}")
    SCENES[scene.robot, scene.name] = scene
    return scene


def robots() -> list[str]:
    """The robots that have scenes."""
    return sorted({robot for robot, _ in SCENES})


def names(robot: str) -> list[str]:
    """A robot's scenes, in registry order."""
    if robot not in robots():
        raise SceneError(f"no scenes for robot {robot!r}; robots with scenes: {robots()}")
    return [name for r, name in SCENES if r == robot]


def scene(robot: str, name: str) -> Scene:
    """The scene ``name`` of ``robot``, or a :class:`SceneError` listing the robot's scenes."""
    valid = names(robot)
    if name not in valid:
        raise SceneError(f"unknown scene {name!r} for {robot}; scenes: {', '.join(valid)}")
    return SCENES[robot, name]


def of_plan(traj) -> Scene | None:
    """The registered scene a saved plan is of (its robot and the scene name it records), or
    None."""
    return SCENES.get((traj.robot, traj.scene.name))


def listing() -> str:
    """Every robot's scenes, one line each, with their parameters (``wholebody plan --help``)."""
    return "\n".join(f"  {s.robot} {s.name}: {s.about}"
                     + (f" [{', '.join(p.name for p in s.parameters)}]" if s.parameters else "")
                     for s in SCENES.values())
