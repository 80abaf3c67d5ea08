"""One line of text that updates in place: in a notebook an output line, elsewhere a line
rewritten on stderr (or, when not ``live``, only the final text, for logs). Used by the live
displays of a solve (:mod:`wholebody.trajopt.progress`) and of a sweep (:mod:`wholebody.sweep`)."""

from __future__ import annotations

import sys

from IPython import get_ipython
from IPython.display import Pretty, display


def in_notebook() -> bool:
    """True inside a Jupyter kernel (where an output line can be updated in place)."""
    shell = get_ipython()
    return shell is not None and type(shell).__name__ == "ZMQInteractiveShell"


class UpdatingLine:
    """``show(text)`` replaces the line's text; ``show(text, end=True)`` writes its last."""

    def __init__(self, first: str, notebook: bool | None = None, live: bool = True):
        self.live = live
        self._handle = None
        if in_notebook() if notebook is None else notebook:
            self._pretty = Pretty
            self._handle = display(Pretty(first), display_id=True)
        elif not live:
            self._write(first + "\n")

    @staticmethod
    def _write(text: str) -> None:
        sys.stderr.write(text)
        sys.stderr.flush()

    def show(self, text: str, end: bool = False) -> None:
        if self._handle is not None:
            self._handle.update(self._pretty(text))
        elif self.live:
            self._write("\r" + text + ("\n" if end else ""))
        elif end:
            self._write(text + "\n")
