"""The scenes a sweep can plan, each with its parameters (name, type, default, meaning) and
the function that plans one set of them. A plan function runs on a Dask worker: it is a
module-level function of plain values, and it returns an :class:`Outcome`."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from .. import trajopt
from ..errors import WholeBodyError
from ..robot import load_robot
from ..scenarios import atlas_running as AR
from ..scenarios import littledog_gaits as LG
from ..scenarios.littledog_gaits import GAITS
from ..trajopt.solvers import SOLVERS


class SweepError(WholeBodyError, ValueError):
    """An ill-posed sweep (names the bad setting and, where there is a fixed set, the valid
    options)."""


@dataclass(frozen=True)
class Parameter:
    name: str
    kind: type              # float, int or str
    default: Any            # None: the scene's own value
    about: str
    choices: tuple = ()     # the valid values of a str parameter

    def checked(self, value):
        """``value`` as this parameter's type, or a SweepError that names it."""
        if value is None:
            return None
        if self.choices and value not in self.choices:
            raise SweepError(f"parameter {self.name!r}: {value!r} is not one of {list(self.choices)}")
        if self.kind is str:
            if not isinstance(value, str):
                raise SweepError(f"parameter {self.name!r} must be a string, got {value!r}")
            return value
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise SweepError(f"parameter {self.name!r} must be a number, got {value!r}")
        if self.kind is int:
            if int(value) != value:
                raise SweepError(f"parameter {self.name!r} must be an integer, got {value!r}")
            return int(value)
        return float(value)


@dataclass
class Outcome:
    """One planned set of parameters: the transcription, the solver's result, the trajectory,
    its certificate (:func:`wholebody.verify.verify_trajectory`), and every parameter with the
    value it was planned with (a default of None resolved to the scene's own)."""

    params: dict
    robot: Any
    transcription: Any
    result: Any
    trajectory: Any
    report: Any


@dataclass(frozen=True)
class SweepScene:
    """A scene a sweep plans: its parameters, the function that plans one set of them
    (``plan(params, time_limit=None)``), and the one that says what a default of None stands
    for (``defaults(params)``: the scene's own values, so that every record has them)."""

    name: str
    about: str
    parameters: tuple[Parameter, ...]
    planner: Callable[..., Outcome]
    defaults: Callable[[dict], dict]

    def plan(self, params: dict, time_limit: float | None = None) -> Outcome:
        return self.planner(params, time_limit)

    def resolve(self, params: dict) -> dict:
        """Every parameter with the value it is planned with (None replaced by the scene's own);
        ``params`` as given where that cannot be said (an invalid value)."""
        try:
            return dict(params) | self.defaults(params)
        except Exception:       # noqa: BLE001 - a record keeps what was asked
            return dict(params)

    def names(self) -> list[str]:
        return [p.name for p in self.parameters]

    def parameter(self, name: str) -> Parameter:
        for p in self.parameters:
            if p.name == name:
                return p
        raise SweepError(f"unknown parameter {name!r} for scene {self.name!r}; parameters: {self.names()}")

    def complete(self, params: dict) -> dict:
        """Every parameter of the scene, ``params`` checked over the defaults."""
        given = {name: self.parameter(name).checked(value) for name, value in params.items()}
        return {p.name: given.get(p.name, p.default) for p in self.parameters}


SOLVER_PARAMETERS = (
    Parameter("method", str, "scp", "the solver", tuple(SOLVERS)),
    Parameter("max_iterations", int, None, "the solver's iteration limit (None: its default)"),
)


def _solved(params: dict, used: dict, robot, tr, x0, certify, time_limit) -> Outcome:
    """The Outcome of solving ``tr`` from x0 with the sweep's solver parameters, the solve
    stopped at ``time_limit`` [s]; ``certify(tr, traj)`` is the scene's certificate."""

    options = {} if params["max_iterations"] is None else {"max_iterations": params["max_iterations"]}
    result = trajopt.solve(tr, x0, method=params["method"], progress=False, time_limit=time_limit,
                           **options)
    traj = tr.trajectory(result.x)
    return Outcome(used, robot, tr, result, traj, certify(tr, traj))


def _gait(params: dict):
    """The LittleDog gait of the sweep's parameters."""

    gait = LG.GAITS[params["gait"]]
    gait = replace(gait, **{k: params[k] for k in ("speed", "stride") if params[k] is not None})
    knots = params["knots"]
    if knots is not None and knots != gait.num_knots:
        factor = (knots - 1) / (gait.num_knots - 1)
        if factor != int(factor) or factor < 1:
            valid = [(gait.num_knots - 1) * f + 1 for f in (1, 2, 3, 4)]
            raise SweepError(f"knots = {knots}: the {gait.name} table refines by whole factors only; "
                             f"knots: {valid}, ...")
        gait = LG.refine(gait, int(factor))
    return gait


def littledog_defaults(params: dict) -> dict:
    gait = _gait(params)
    return {"speed": gait.speed, "stride": gait.stride, "knots": gait.num_knots}


def plan_littledog(params: dict, time_limit: float | None = None) -> Outcome:
    """A LittleDog gait (:mod:`wholebody.scenarios.littledog_gaits`) at the sweep's speed,
    stride, knots and friction."""

    gait = _gait(params)
    robot = load_robot("littledog")
    tr, x0 = LG.build(gait, robot, mu=params["mu"])
    return _solved(params, params | littledog_defaults(params), robot, tr, x0,
                   lambda tr, traj: LG.certificate(tr, traj, gait), time_limit)


def _running(params: dict):
    return AR.Running(**{k: params[k] for k in ("speed", "stride", "between") if params[k] is not None}
                      | ({} if params["knots"] is None else {"num_knots": params["knots"]}))


def atlas_running_defaults(params: dict) -> dict:
    run = _running(params)
    return {"speed": run.speed, "stride": run.stride, "knots": run.num_knots, "between": run.between}


def plan_atlas_running(params: dict, time_limit: float | None = None) -> Outcome:
    """Atlas's periodic running half stride (:mod:`wholebody.scenarios.atlas_running`)."""

    run = _running(params)
    robot = load_robot("atlas")
    tr, x0 = AR.build(run, robot)
    return _solved(params, params | atlas_running_defaults(params), robot, tr, x0,
                   lambda tr, traj: AR.certificate(tr, traj, run), time_limit)


def _gait_names() -> tuple:
    return tuple(GAITS)


SCENES = {
    "littledog": SweepScene(
        "littledog", "a LittleDog gait of Fig. 7",
        (Parameter("gait", str, "running_trot", "the gait", _gait_names()),
         Parameter("speed", float, None, "forward speed [m/s] (None: the gait's)"),
         Parameter("stride", float, None, "stride length [m] (None: the gait's)"),
         Parameter("knots", int, None, "N, a whole refinement of the gait's table (None: the gait's)"),
         Parameter("mu", float, 1.0, "friction coefficient"))
        + SOLVER_PARAMETERS, plan_littledog, littledog_defaults),
    "atlas_running": SweepScene(
        "atlas_running", "Atlas's periodic running half stride of Fig. 3",
        (Parameter("speed", float, None, "forward speed [m/s] (None: 2)"),
         Parameter("stride", float, None, "full stride length [m] (None: 2)"),
         Parameter("knots", int, None, "N (None: the paper's 20)"),
         Parameter("between", int, None, "collision configurations per knot interval (None: 3)"))
        + SOLVER_PARAMETERS, plan_atlas_running, atlas_running_defaults),
}


def get_scene(name: str) -> SweepScene:
    if name not in SCENES:
        raise SweepError(f"unknown sweep scene {name!r}; scenes: {sorted(SCENES)}")
    return SCENES[name]
