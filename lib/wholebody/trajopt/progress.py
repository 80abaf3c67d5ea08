"""A live one-line display of a running solve: in a notebook an output line that updates in
place, elsewhere a line rewritten on stderr. ``trajopt.solve(..., progress=...)`` makes one."""

from __future__ import annotations

import sys
import time

from .transcription import TranscriptionError


def in_notebook() -> bool:
    """True inside a Jupyter kernel (where an output line can be updated in place)."""
    try:
        from IPython import get_ipython
    except ImportError:        # pragma: no cover - IPython comes with jupyter
        return False
    shell = get_ipython()
    return shell is not None and type(shell).__name__ == "ZMQInteractiveShell"


class LiveLine:
    """Shows the latest history entry of a solve, at most every ``interval`` seconds, and the
    outcome at the end (:meth:`finish`)."""

    def __init__(self, method: str, notebook: bool, interval: float = 0.25):
        self.method, self.interval = method, interval
        self.start = time.perf_counter()
        self._shown = -float("inf")
        self._handle = None
        if notebook:
            from IPython.display import Pretty, display

            self._pretty = Pretty
            self._handle = display(Pretty(f"{method}: starting"), display_id=True)

    def _show(self, text: str, end: bool = False):
        if self._handle is not None:
            self._handle.update(self._pretty(text))
        else:
            sys.stderr.write("\r" + text + ("\n" if end else ""))
            sys.stderr.flush()

    def __call__(self, entry: dict):
        now = time.perf_counter()
        if now - self._shown < self.interval:
            return
        self._shown = now
        trust = f", trust radius {entry['trust_radius']:.1e}" if "trust_radius" in entry else ""
        self._show(f"{self.method}: iteration {entry['iteration']}, cost {entry['cost']:.5g}, "
                   f"violation {entry['violation']:.1e}{trust}, {now - self.start:.1f} s")

    def finish(self, result):
        verdict = "converged" if result.success else "did not converge"
        self._show(f"{self.method}: {verdict} after {result.iterations} iterations, {result.time_s:.1f} s, "
                   f"cost {result.cost:.5g}, largest violation {result.max_violation:.1e}", end=True)


def make_progress(progress, method: str):
    """(callback for the solver or None, the LiveLine to finish or None) for a ``progress``
    setting: "auto" (a live line in a notebook, nothing elsewhere), True (a live line, in a
    notebook or on stderr), False, or a callable that receives each history entry."""
    if callable(progress):
        return progress, None
    notebook = in_notebook()
    if progress == "auto":
        progress = notebook
    if progress is True or progress is False:
        line = LiveLine(method.upper(), notebook) if progress else None
        return line, line
    raise TranscriptionError(f"unknown progress setting {progress!r}; settings: 'auto', True, False, or a "
                             f"callable that receives each iteration's history entry")
