"""The trajectory solvers, in one registry read by :func:`solve`, the command line and the
benchmarks. :func:`solve` does what every solver shares: it checks x0, runs the solver with a
progress display and Ctrl-C handling, and completes the result (the violated sets named, the
cost per term). Every solver starts from :func:`~.result.clipped_start` and ends with
:meth:`~.result.TrajOptResult.finished`, which re-checks feasibility at its tolerance in the
problem's own units."""

from __future__ import annotations

import importlib
import time
from dataclasses import dataclass

import numpy as np

from ..errors import DimensionError, NonFiniteError
from .errors import SolverError
from .interrupt import stop_on_interrupt
from .progress import make_progress


@dataclass(frozen=True)
class Solver:
    name: str
    about: str
    function: str                   # "module:function", imported when first used
    max_variables: int | None = None

    def load(self):
        module, name = self.function.split(":")
        return getattr(importlib.import_module(module, __package__), name)


# SLSQP is dense: measured about 0.4 s an iteration at 1,000 variables and about 40 s at the
# walking trot's 1,343 (a dense Jacobian of all rows, and SLSQP's own dense QP); above 1,000
# variables it is refused rather than left to run for hours.
SOLVERS = {s.name: s for s in (
    Solver("scp", "sequential convex programming (Clarabel, the subproblem stated in CVXPY too), default",
           ".scp:solve_scp"),
    Solver("ipopt", "interior point (IPOPT, limited-memory Hessian model)", ".ipopt:solve_ipopt"),
    Solver("slsqp", "SciPy's SLSQP, dense: small problems only", ".slsqp:solve_slsqp", max_variables=1000),
)}


def get_solver(method: str) -> Solver:
    if method not in SOLVERS:
        raise SolverError(f"unknown solver {method!r}; solvers: "
                          + ", ".join(f"{s.name} ({s.about})" for s in SOLVERS.values()))
    return SOLVERS[method]


def check_start(problem, x0) -> np.ndarray:
    """x0 as a float array of the problem's size, finite; a NaN or inf is named by its block."""
    x0 = np.asarray(x0, float)
    if x0.shape != (problem.n,):
        raise DimensionError(f"x0 has shape {x0.shape}, expected ({problem.n},): one value per variable "
                             f"of the transcription (its layout: {problem.layout.names()})")
    bad = ~np.isfinite(x0)
    if bad.any():
        blocks = [name for name, idx in problem.layout.idx.items() if bad[idx].any()]
        raise NonFiniteError(f"x0 contains NaN or inf in the blocks {blocks} ({int(bad.sum())} values)")
    return x0


def check_options(options: dict) -> None:
    limit = options.get("max_iterations")
    if limit is not None and (isinstance(limit, bool) or int(limit) != limit or limit < 0):
        raise SolverError(f"max_iterations must be an integer >= 0, got {limit!r}")


def check_time_limit(time_limit) -> float | None:
    """``time_limit`` [s] as a float > 0, or None (no limit)."""
    if time_limit is None:
        return None
    if isinstance(time_limit, bool) or not isinstance(time_limit, int | float) or not time_limit > 0 \
            or not np.isfinite(time_limit):
        raise SolverError(f"time_limit must be a number of seconds > 0 or None, got {time_limit!r}")
    return float(time_limit)


TIMED_OUT = "time limit reached"


def solve(problem, x0, method: str = "scp", progress="auto", time_limit: float | None = None, **options):
    """Solve a :class:`~wholebody.trajopt.transcription.Transcription` from x0 with a solver
    of :data:`SOLVERS` ("scp", the default; "ipopt"; "slsqp" for small problems).

    ``progress``: "auto" (a live line in a notebook, and a start and an end line on stderr
    elsewhere when it is a terminal), True (a live line), False, or a callable that receives each
    iteration's history entry. ``time_limit`` [s]: the solve stops at the end of the iteration
    that passes it, with the last accepted iterate (the message says "time limit reached").
    ``options`` go to the solver. Ctrl-C stops the solve at the end of the current iteration:
    the result then holds the last accepted iterate, with ``interrupted`` set."""


    solver = get_solver(method)
    x0 = check_start(problem, x0)
    check_options(options)
    time_limit = check_time_limit(time_limit)
    if solver.max_variables is not None and problem.n > solver.max_variables:
        raise SolverError(f"solver {method!r} handles at most {solver.max_variables} variables in practical "
                          f"time (it is dense: about 40 s an iteration at 1,343); this problem has "
                          f"{problem.n}. Use 'scp' or 'ipopt'.")
    callback, line = make_progress(progress, method, problem)
    deadline = None if time_limit is None else time.perf_counter() + time_limit

    def over_time() -> bool:
        return deadline is not None and time.perf_counter() > deadline

    with stop_on_interrupt() as stop:
        result = solver.load()(problem, x0, callback=callback, should_stop=lambda: stop() or over_time(),
                               **options)
    result.interrupted = stop.requested
    if result.interrupted:
        result.converged = False
        result.message = f"interrupted by the user after {result.iterations} iterations"
    elif over_time() and not result.converged:
        result.message = f"{TIMED_OUT} ({time_limit:g} s) after {result.iterations} iterations"
    result.cost_terms = problem.cost_terms(result.x)
    if not result.success:
        tolerance = options.get("tolerance", 1e-6)
        worst = ", ".join(f"{name} ({value:.1e})" for name, value in result.violation.items()
                          if value > tolerance)
        result.message += f"; violated (tolerance {tolerance:g}): {worst}"
    if line is not None:
        line.finish(result)
    return result


__all__ = ["SOLVERS", "Solver", "SolverError", "check_start", "get_solver", "solve"]
