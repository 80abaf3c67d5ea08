"""A live one-line display of a running solve: in a notebook an output line that updates in
place, elsewhere a line rewritten on stderr. ``trajopt.solve(..., progress=...)`` makes one."""

from __future__ import annotations

import sys
import time

from ..display import UpdatingLine, in_notebook
from .errors import SolverError


class LiveLine:
    """Shows the latest history entry of a solve, at most every ``interval`` seconds, and the
    outcome at the end (:meth:`finish`); with ``live=False`` only a start and an end line
    (for logs, where a rewritten line would be noise)."""

    def __init__(self, method: str, notebook: bool, interval: float = 0.25, live: bool = True,
                 about: str = ""):
        self.method, self.interval, self.live = method, interval, live
        self.start = time.perf_counter()
        self._shown = -float("inf")
        self._line = UpdatingLine(f"{method}: starting{about}", notebook, live)

    def _show(self, text: str, end: bool = False):
        self._line.show(text, end)

    def __call__(self, entry: dict):
        now = time.perf_counter()
        if not self.live or now - self._shown < self.interval:
            return
        self._shown = now
        trust = f", trust radius {entry['trust_radius']:.1e}" if "trust_radius" in entry else ""
        self._show(f"{self.method}: iteration {entry['iteration']}, cost {entry['cost']:.5g}, "
                   f"violation {entry['violation']:.1e}{trust}, {now - self.start:.1f} s")

    def finish(self, result):
        self._show(f"{self.method}: {result.status()} after {result.iterations} iterations, "
                   f"{result.time_s:.1f} s, cost {result.cost:.5g}, largest violation "
                   f"{result.max_violation:.1e}", end=True)


def make_progress(progress, method: str, problem=None):
    """(callback for the solver or None, the LiveLine to finish or None) for a ``progress``
    setting: "auto" (a live line in a notebook or on a terminal's stderr, elsewhere a start and
    an end line on stderr), True (a live line, in a notebook or on stderr), False, or a
    callable that receives each history entry."""
    if callable(progress):
        return progress, None
    notebook = in_notebook()
    about = "" if problem is None else f" ({problem.N} knots, {problem.n} variables)"
    if progress == "auto":
        live = notebook or sys.stderr.isatty()
        line = LiveLine(method.upper(), notebook, live=live, about=about)
        return line, line
    if progress is True or progress is False:
        line = LiveLine(method.upper(), notebook, about=about) if progress else None
        return line, line
    raise SolverError(f"unknown progress setting {progress!r}; settings: 'auto', True, False, or a "
                             f"callable that receives each iteration's history entry")
