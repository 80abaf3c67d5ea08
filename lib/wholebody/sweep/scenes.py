"""The scenes a sweep can plan: scenes of the registry (:mod:`wholebody.scenes`), with their
parameters (name, type, default, meaning) and the solver's. A plan runs on a Dask worker, from
plain values, and returns an :class:`Outcome`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .. import scenes
from ..errors import WholeBodyError
from ..parameters import Parameter, ParameterError, completed, find
from ..trajopt.solvers import SOLVERS


class SweepError(WholeBodyError, ValueError):
    """An ill-posed sweep (names the bad setting and, where there is a fixed set, the valid
    options)."""


@dataclass
class Outcome:
    """One planned set of parameters: the transcription, the last solve's result, the
    trajectory, its certificate (:func:`wholebody.verify.verify_trajectory`), every parameter
    with the value it was planned with (a default of None resolved to the scene's own), and
    the iterations and solver time of every solve (a scene may be planned in several)."""

    params: dict
    robot: Any
    transcription: Any
    result: Any
    trajectory: Any
    report: Any
    iterations: int = 0
    solve_s: float = 0.0


@dataclass(frozen=True)
class SweepScene:
    """A scene a sweep plans, read from the registry (:mod:`wholebody.scenes`): the registry's
    scenes ``choices`` of ``robot``, one of them picked by the parameter ``selector`` (None:
    the one scene; ``default``: the one picked when it is not given), with their parameters
    and the solver's."""

    name: str
    about: str
    robot: str
    choices: tuple[str, ...]
    selector: str | None = None
    default: str | None = None

    def __post_init__(self):
        if self.selector is None and len(self.choices) != 1:
            raise SweepError(f"sweep scene {self.name!r}: several registry scenes {list(self.choices)} "
                             f"need a parameter that picks one")

    def _registry(self, params: dict) -> scenes.Scene:
        return scenes.scene(self.robot, self.choices[0] if self.selector is None else params[self.selector])

    @property
    def parameters(self) -> tuple[Parameter, ...]:
        chosen = scenes.scene(self.robot, self.choices[0]).parameters
        pick = () if self.selector is None else (Parameter(
            self.selector, str, self.default or self.choices[0], f"the {self.selector}", self.choices),)
        return pick + chosen + SOLVER_PARAMETERS

    def _split(self, params: dict) -> tuple[scenes.Scene, dict, dict]:
        """The registry scene of ``params``, its parameters' values and the solver's."""
        solver = {p.name for p in SOLVER_PARAMETERS}
        own = {k: v for k, v in params.items() if k not in solver and k != self.selector}
        return self._registry(params), own, {k: params[k] for k in solver}

    def plan(self, params: dict, time_limit: float | None = None) -> Outcome:
        """Plan one complete set of parameters, the solve stopped at ``time_limit`` [s]."""
        scene, own, solver = self._split(params)
        options = {} if solver["max_iterations"] is None else {"max_iterations": solver["max_iterations"]}
        planned = scene.plan(solver["method"], parameters=own, progress=False, time_limit=time_limit,
                             **options)
        tr = planned.problem
        return Outcome(self.resolve(params), tr.robot, tr, planned.result, planned.trajectory,
                       planned.certificate, planned.iterations, planned.time_s)

    def resolve(self, params: dict) -> dict:
        """Every parameter with the value it is planned with (None replaced by the scene's own);
        ``params`` as given where that cannot be said (an invalid value)."""
        try:
            scene, own, _ = self._split(params)
            return dict(params) | scene.resolved(own)
        except Exception:       # noqa: BLE001 - a record keeps what was asked
            return dict(params)

    def names(self) -> list[str]:
        return [p.name for p in self.parameters]

    def parameter(self, name: str) -> Parameter:
        try:
            return find(self.parameters, name, f"scene {self.name!r}")
        except ParameterError as e:
            raise SweepError(str(e)) from None

    def complete(self, params: dict) -> dict:
        """Every parameter of the scene, ``params`` checked over the defaults."""
        try:
            return completed(self.parameters, params, f"scene {self.name!r}")
        except ParameterError as e:
            raise SweepError(str(e)) from None


SOLVER_PARAMETERS = (
    Parameter("method", str, "scp", "the solver", tuple(SOLVERS)),
    Parameter("max_iterations", int, None, "the solver's iteration limit (None: its default)"),
)


SCENES = {
    "littledog": SweepScene("littledog", "a LittleDog gait of Fig. 7", "littledog",
                            tuple(scenes.names("littledog")), selector="gait",
                            default="running_trot"),
    "atlas_running": SweepScene("atlas_running", "Atlas's periodic running half stride of Fig. 3", "atlas",
                                ("running",)),
}


def get_scene(name: str) -> SweepScene:
    if name not in SCENES:
        raise SweepError(f"unknown sweep scene {name!r}; scenes: {sorted(SCENES)}")
    return SCENES[name]
