"""One continuation mechanism: a sequence of solves, each seeded from the one before, for every
scene planned in stages (the door's obstacles moved in, the monkey bars' stages, the homotopy on
complementarity, the rounds that add torque or residual rows where they are needed).

A continuation is a generator that yields :class:`Stage` objects (a problem changed as the
stage needs, its start, its solver options) and receives back the :class:`StageRecord` of each
solve, from which it decides the next stage or stops (its stopping rule). :func:`continuation`
runs one; :class:`StageLog` is what it returns, every solve in order, each as one record::

    def rounds(problem, x):
        for eps in (1e-2, 1e-4, 0.0):
            problem.sets[-1].epsilon = eps
            record = yield Stage(f"eps = {eps:g}", problem, x, {"method": "scp"})
            if not record.result.success:
                return
            x = record.result.x

    log = continuation(rounds(tr, x0))
    log.result, log.iterations, [r.name for r in log]

Stages nest with ``yield from``: :func:`single` is one solve, :func:`.complementarity.homotopy`
the path of eps to 0, :func:`.torques.selected_rows` the rounds that add rows; each returns its
last record. A solve that is interrupted (Ctrl-C, :mod:`.interrupt`) ends the continuation at
once (the generator is closed, so its ``finally`` clauses run).
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from dataclasses import dataclass, field

import numpy as np

from ..verify import verify_trajectory
from . import solvers


@dataclass
class Stage:
    """A solve to run: its ``name``, the ``problem`` as this stage poses it, the start ``x0``,
    the solver's ``options`` (``method`` and the rest, as :func:`~.solvers.solve` takes them) and
    ``notes`` to keep with its record (what the stage set: an eps, a bound, a seed's tolerance)."""

    name: str
    problem: object
    x0: np.ndarray
    options: dict = field(default_factory=dict)
    notes: dict = field(default_factory=dict)


@dataclass
class StageRecord:
    """A solved stage: its ``name``, ``problem``, the solver's ``result``, and its ``notes``
    (the stage's, then whatever its continuation adds after the solve)."""

    name: str
    problem: object
    result: object
    notes: dict = field(default_factory=dict)

    def status(self) -> str:
        """The result's status; a seed (a stage with a ``"seed_tolerance"`` note, solved only to
        start the next one, with no optimality test) that ended within its tolerance says so."""
        tolerance = self.notes.get("seed_tolerance")
        if tolerance is not None and self.result.converged and self.result.success:
            return f"seed, every set within {tolerance:g}"
        return self.result.status()

    def line(self) -> str:
        """The record in one line: its name, status, iterations, time and largest violation."""
        r = self.result
        return (f"{self.name}: {self.status()}, {r.iterations} iterations, {r.time_s:.1f} s, "
                f"largest violation {r.max_violation:.1e}")


class StageLog(list):
    """The records of a continuation, in the order the solves ran; ``name`` says what was
    planned (a scene's stage)."""

    def __init__(self, records=(), name: str = ""):
        super().__init__(records)
        self.name = name

    @property
    def result(self):
        """The last solve's result (None before any)."""
        return self[-1].result if self else None

    @property
    def problem(self):
        return self[-1].problem if self else None

    @property
    def results(self) -> list:
        return [record.result for record in self]

    @property
    def iterations(self) -> int:
        return int(sum(record.result.iterations for record in self))

    @property
    def time_s(self) -> float:
        return float(sum(record.result.time_s for record in self))

    @property
    def history(self) -> list[dict]:
        """Every solve's iteration history, one after the other (:func:`joined_history`)."""
        return joined_history(self.results)

    @property
    def interrupted(self) -> bool:
        return any(record.result.interrupted for record in self)

    @property
    def success(self) -> bool:
        """Whether the last solve ended feasible."""
        return bool(self) and bool(self[-1].result.success)

    def trajectory(self):
        """The last solve's plan as a :class:`~wholebody.trajectory.Trajectory`, with its status."""
        traj = self.problem.trajectory(self.result.x)
        traj.status = self.result.status()
        return traj

    def certificate(self):
        """The plan certificate of :meth:`trajectory` (:func:`wholebody.verify.verify_trajectory`
        with the problem's distance constraints: in metres at the knots, and for bodies inside
        each other between them; scenes with more to check have their own)."""
        return verify_trajectory(self.problem.robot, self.trajectory(),
                                 distances=self.problem.distance_constraints())


def joined_history(results) -> list[dict]:
    """The iteration histories of solver results run one after another, the iterations counted
    on from the solves before (what a plot of the whole sequence of solves shows)."""
    out, done = [], 0
    for result in results:
        out += [dict(h, iteration=h["iteration"] + done) for h in getattr(result, "history", [])]
        done += result.iterations
    return out


def single(name: str, problem, x0, options: dict, notes: dict | None = None):
    """A continuation of one stage (to ``yield from`` in a longer one); returns its record."""
    return (yield Stage(name, problem, x0, options, dict(notes or {})))


def continuation(stages: Generator[Stage, StageRecord, object],
                 callback: Callable[[StageRecord], None] | None = None,
                 log: StageLog | None = None) -> StageLog:
    """Solve each :class:`Stage` the generator ``stages`` yields and send it the record, until
    it stops or a solve is interrupted; ``callback`` receives each record once the generator
    has read it (and added its notes). The records are appended to ``log`` (a new
    :class:`StageLog` by default), which is returned."""
    log = StageLog() if log is None else log
    stage = next(stages, None)
    while stage is not None:
        result = solvers.solve(stage.problem, stage.x0, **stage.options)
        record = StageRecord(stage.name, stage.problem, result, dict(stage.notes))
        log.append(record)
        stage = None if result.interrupted else _send(stages, record)
        if callback is not None:
            callback(record)
    stages.close()
    return log


def _send(stages, record):
    try:
        return stages.send(record)
    except StopIteration:
        return None


__all__ = ["Stage", "StageLog", "StageRecord", "continuation", "joined_history", "single"]
