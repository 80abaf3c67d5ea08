"""Every scene the package plans, registered by robot and name, each planned the same way.

``scene("atlas", "door").plan()`` returns a :class:`Plan` whatever the scene: the planned
trajectory (which records its scene, its world and how it repeats), its certificate, and every
solve in order. The command line's ``plan`` reads this registry; ``wholebody plan --help``
lists it.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field, replace

from . import provenance
from .errors import WholeBodyError


class SceneError(WholeBodyError, ValueError):
    """An unknown robot or scene (names the valid ones)."""


@dataclass
class Plan:
    """A planned scene: the ``trajectory``, its ``certificate``, ``solves`` as (what, result)
    in the order they ran, ``success`` (every stage's plan feasible) and the ``problem`` of the
    last solve (None for a motion stitched from several problems)."""

    trajectory: object
    certificate: object
    solves: list = field(default_factory=list)
    success: bool = False
    problem: object = None

    @property
    def result(self):
        """The last solve's result."""
        return self.solves[-1][1]

    @property
    def interrupted(self) -> bool:
        return any(result.interrupted for _, result in self.solves)

    @property
    def iterations(self) -> int:
        return int(sum(result.iterations for _, result in self.solves))

    @property
    def time_s(self) -> float:
        return float(sum(result.time_s for _, result in self.solves))


@dataclass(frozen=True)
class Scene:
    """A scene: its ``robot`` and ``name``, what it is (``about``), the function that plans it
    (``planner(name, method, report, **options) -> Plan``, "module:function", imported when
    used) and the solver it is planned with by default."""

    robot: str
    name: str
    about: str
    planner: str
    method: str = "scp"

    def plan(self, method: str | None = None, report: Callable[[str], None] | None = None, **options) -> Plan:
        """Plan the scene (``method``: a solver of :data:`wholebody.trajopt.SOLVERS`; ``report``
        receives a line as each stage ends; ``options`` go to every solve). A Ctrl-C stops the
        solve under way at the end of its iteration and the stages after it at once: the plan
        is then the last accepted iterate, marked interrupted."""
        from .trajopt.interrupt import stop_on_interrupt
        from .trajopt.solvers import get_solver

        method = method or self.method
        get_solver(method)
        module, function = self.planner.split(":")
        with stop_on_interrupt():
            planned = getattr(importlib.import_module(module, __package__), function)(
                self.name, method, report or (lambda line: None), **options)
        traj = planned.trajectory
        traj.status = traj.status or planned.result.status()
        traj.provenance = provenance.of_plan(method)
        return planned


def _single(name: str, method: str, report, build, certificate, **options) -> Plan:
    """A scene that is one problem: ``build()`` gives (transcription, initial guess)."""
    from . import trajopt

    tr, x0 = build()
    result = trajopt.solve(tr, x0, method=method, **options)
    traj = tr.trajectory(result.x)
    traj.status = result.status()
    report(f"  {name}: {result.status()}, {result.iterations} iterations, {result.time_s:.1f} s, "
           f"largest violation {result.max_violation:.1e}")
    return Plan(traj, certificate(tr, traj), [(name, result)], result.success, tr)


def plan_gait(name: str, method: str, report, **options) -> Plan:
    """A LittleDog gait of Fig. 7 (:mod:`.scenarios.littledog_gaits`)."""
    from .scenarios import littledog_gaits as gaits

    return _single(name, method, report, lambda: gaits.build(name),
                   lambda tr, traj: gaits.certificate(tr, traj, name), **options)


def plan_running(name: str, method: str, report, **options) -> Plan:
    """Atlas's running half stride of Fig. 3 (:mod:`.scenarios.atlas_running`)."""
    from .scenarios import atlas_running as running

    return _single(name, method, report, lambda: running.build(name),
                   lambda tr, traj: running.certificate(tr, traj, name), **options)


def plan_door(name: str, method: str, report, **options) -> Plan:
    """The doorway of Fig. 4, in stages (:mod:`.scenarios.atlas_door`)."""
    from .scenarios import atlas_door as door

    solves = []
    target = door.Doorway()

    def line(solved):
        what = "the periodic half stride" if solved.stage is None else door.describe(solved.stage, target)
        how = f" (boundary momenta {solved.momenta})" if solved.momenta else ""
        result = solved.result
        solves.append((what + how, result))
        report(f"  {what}{how}: {solved.status()}, {result.iterations} iterations, {result.time_s:.0f} s, "
               f"largest violation {result.max_violation:.1e}")

    tr, result, _, _ = door.plan(target, method=method, callback=line, **options)
    traj = tr.trajectory(result.x)
    traj.status = result.status()
    return Plan(traj, door.certificate(tr, traj), solves, result.success, tr)


def plan_monkey_bars(name: str, method: str, report, **options) -> Plan:
    """The monkey-bar sequence of Fig. 5, or its landing alone (:mod:`.scenarios.atlas_monkey_bars`)."""
    from .scenarios import atlas_monkey_bars as bars
    from .verify import verify_trajectory

    names = bars.STAGES if name == "monkey_bars" else ("landing",)
    plans, traj, _ = bars.plan_sequence(names, report=report, method=method, **options)
    traj.scene = replace(traj.scene, name=name)
    solves = [(f"{p.name}: {what}", result) for p in plans for what, result in p.solves]
    success = len(plans) == len(names) and all(p.result.success for p in plans)
    return Plan(traj, verify_trajectory(plans[0].problem.robot, traj), solves, success,
                plans[0].problem if len(plans) == 1 else None)


def plan_salmon_ladder(name: str, method: str, report, **options) -> Plan:
    """One hop of the salmon ladder of Fig. 6 (:mod:`.scenarios.atlas_salmon_ladder`)."""
    from .scenarios import atlas_salmon_ladder as ladder

    planned = ladder.plan(method=method, **options)
    report(f"  hop: {planned.result.status()}, {planned.iterations} iterations, {planned.time_s:.0f} s, "
           f"largest violation {planned.result.max_violation:.1e}")
    return Plan(planned.trajectory(), planned.certificate(), list(planned.solves), planned.result.success,
                planned.problem)


_GAITS = {"walking_trot": "a walking trot at 0.4 m/s (Fig. 7)",
          "running_trot": "a running trot at 0.9 m/s, with flight (Fig. 7)",
          "rotary_gallop": "a rotary gallop at 1.0 m/s (Fig. 7)",
          "bound": "a bound at 1.2 m/s (Fig. 7)"}

SCENES: dict[tuple[str, str], Scene] = {
    (s.robot, s.name): s for s in (
        *(Scene("littledog", gait, about, ".scenes:plan_gait") for gait, about in _GAITS.items()),
        Scene("atlas", "running", "a periodic running half stride at 2 m/s, heel-toe contact (Fig. 3)",
              ".scenes:plan_running"),
        Scene("atlas", "door", "one running step through a doorway under a tilted beam, in stages (Fig. 4)",
              ".scenes:plan_door"),
        Scene("atlas", "monkey_bars", "take-off, four swings and a landing by complementarity (Fig. 5)",
              ".scenes:plan_monkey_bars"),
        Scene("atlas", "monkey_bars_landing", "the landing from the last bar, its contacts decided by "
              "complementarity", ".scenes:plan_monkey_bars"),
        Scene("atlas", "salmon_ladder", "one hop of the bar from rung 1 to rung 2 (Fig. 6)",
              ".scenes:plan_salmon_ladder"),
    )}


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


def listing() -> str:
    """Every robot's scenes, one line each (``wholebody plan --help``)."""
    return "\n".join(f"  {s.robot} {s.name}: {s.about}" for s in SCENES.values())
