"""Checks worth points, for the test cells of an assignment.

A graded test cell makes one :class:`Checks`, runs each check through it and ends with its
score, the cell's last expression::

    checks = Checks("q2_momentum_matrix")

    @checks.add(1, "A(q) has shape (6, nv)")
    def shape():
        assert momentum_matrix(robot, q).shape == (6, robot.nv), "..."

    checks.score()

``checks.add`` runs the function at once. A check scores its points when it returns, and 0 when
it raises: the assertion's message (or the error and the line of the student's code that raised
it) is its feedback. One check failing does not stop the next. The score is the cell's
execute result, a number: nbgrader reads it as the cell's partial credit, and the grader also
reads each check's record (a display output of type :data:`MIME`) for the grade table's
per-check columns and the student's feedback page.

Time: each check stops after ``seconds`` (a ``while True`` in the student's code costs that
check, not the whole submission); while grading, the environment variable :data:`DEADLINE`
holds the submission's deadline, after which the checks left are not run. ``Checks.once``
computes what several checks share once (a solve), so that a slow or failing computation is
paid for and reported once. ``replacing`` runs the checks with some of the student's functions
replaced by reference ones, so that a question is graded on its own: a mistake in Q1 is not
counted again in Q2.
"""

from __future__ import annotations

import json
import os
import signal
import threading
import time
import traceback
from dataclasses import asdict, dataclass

MIME = "application/vnd.wholebody.checks+json"
DEADLINE = "WHOLEBODY_GRADING_DEADLINE"     # [s since the epoch] while grading: the submission's deadline
CHECK_SECONDS = 30.0                        # default time limit of one check
MESSAGE_CHARS = 300


class CheckTimeout(BaseException):
    """A check ran past its time limit (a BaseException, so that the student's ``except
    Exception`` does not swallow it)."""


@dataclass
class CheckRecord:
    id: str
    what: str
    points: float
    scored: float
    status: str          # "passed", "failed" (an assertion), "error", "timeout" or "not run"
    message: str = ""
    seconds: float = 0.0


class Checks:
    """The checks of one graded cell (module docstring)."""

    def __init__(self, question: str, seconds: float = CHECK_SECONDS, replacing: dict | None = None,
                 namespace: dict | None = None):
        if replacing and namespace is None:
            raise ValueError("replacing needs the namespace the functions live in: pass namespace=globals()")
        self.question, self.seconds = question, float(seconds)
        self.replacing, self.namespace = dict(replacing or {}), namespace
        self.records: list[CheckRecord] = []

    def add(self, points: float, what: str, seconds: float | None = None, replacing: dict | None = None):
        """A decorator that runs the check now and records it (returns the function).
        ``replacing`` adds replacements for this check only."""
        if replacing and self.namespace is None:
            raise ValueError("replacing needs the namespace the functions live in: pass namespace=globals()")

        def run(check):
            self.records.append(self._run(check, float(points), what,
                                          self.seconds if seconds is None else float(seconds),
                                          {**self.replacing, **(replacing or {})}))
            return check
        return run

    def once(self, compute):
        """A function of no arguments that runs ``compute`` the first time it is called and then
        returns the same result, or raises the same error again without running it."""
        memo = {}

        def shared():
            if "value" in memo:
                return memo["value"]
            if "error" in memo:
                raise memo["error"]
            try:
                memo["value"] = compute()
            except CheckTimeout:
                memo["error"] = SharedFailure("it ran out of time in an earlier check")
                raise
            except Exception as exc:
                memo["error"] = SharedFailure(f"it failed in an earlier check ({_describe(exc)})")
                raise
            return memo["value"]
        return shared

    @property
    def scored(self) -> float:
        return round(float(sum(r.scored for r in self.records)), 9)     # 0.2 x 5 is 1, not 0.9999...

    @property
    def points(self) -> float:
        return round(float(sum(r.points for r in self.records)), 9)

    def summary(self) -> str:
        lines = [f"{self.question}: {self.scored:g} of {self.points:g} points"]
        for r in self.records:
            mark = "ok  " if r.status == "passed" else "FAIL"
            lines.append(f"  {mark} {r.scored:g}/{r.points:g}  {r.what}"
                         + (f"\n         {r.status}: {r.message}" if r.status != "passed" else ""))
        return "\n".join(lines)

    def score(self) -> float:
        """Show the checks (a text table, and the record the grader reads) and return the points
        scored: the cell's partial credit."""
        try:
            from IPython import get_ipython
            from IPython.display import display
        except ImportError:
            get_ipython = None
        if get_ipython is None or get_ipython() is None:      # outside a kernel: the text only
            print(self.summary())
        else:
            record = {"question": self.question, "checks": [asdict(r) for r in self.records]}
            display({"text/plain": self.summary(), MIME: json.loads(json.dumps(record))}, raw=True)
        return self.scored

    # ------------------------------------------------------------------ one check

    def _run(self, check, points: float, what: str, seconds: float, replacing: dict) -> CheckRecord:
        name = check.__name__
        left = _time_left()
        if left is not None and left <= 0:
            return CheckRecord(name, what, points, 0.0, "not run",
                               "not run: the submission's time limit was used up by the cells before")
        limit = seconds if left is None else min(seconds, left)
        start = time.perf_counter()
        saved = {key: self.namespace[key] for key in replacing if key in self.namespace}
        try:
            if replacing:
                self.namespace.update(replacing)
            with _time_limit(limit):
                check()
        except CheckTimeout:
            status, message = "timeout", f"stopped after its time limit of {limit:.3g} s"
        except AssertionError as exc:
            status, message = "failed", str(exc).strip() or "an assertion failed (no message)"
        except SharedFailure as exc:
            status, message = "error", f"not checked: {exc}"
        except Exception as exc:
            status, message = "error", _describe(exc)
        else:
            status, message = "passed", ""
        finally:
            if replacing:
                for key in replacing:
                    if key in saved:
                        self.namespace[key] = saved[key]
                    else:
                        self.namespace.pop(key, None)
        return CheckRecord(name, what, points, points if status == "passed" else 0.0, status,
                           _shorten(message), time.perf_counter() - start)


class SharedFailure(Exception):
    """What :meth:`Checks.once` raises after its computation failed once."""


def _describe(exc: BaseException) -> str:
    """'Error: message (in function, line n of your code)' for an error raised by the student's
    code (the deepest frame in a notebook cell)."""
    first = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    text = f"{type(exc).__name__}: {first}".rstrip(": ")
    if isinstance(exc, NotImplementedError):
        text = "not answered yet: " + text
    cells = [f for f in traceback.extract_tb(exc.__traceback__) if _in_a_cell(f.filename)]
    if cells:
        text += f" (in {cells[-1].name}, line {cells[-1].lineno} of its cell)"
    return text


def _in_a_cell(filename: str) -> bool:
    return "ipykernel_" in filename or filename.startswith("<ipython-input")


def _shorten(text: str) -> str:
    return text if len(text) <= MESSAGE_CHARS else text[:MESSAGE_CHARS - 3] + "..."


def _time_left() -> float | None:
    deadline = os.environ.get(DEADLINE)
    return None if not deadline else float(deadline) - time.time()


class _time_limit:
    """Raise CheckTimeout in the main thread after ``seconds`` (SIGALRM); no limit where signals
    are not available (another thread, Windows)."""

    def __init__(self, seconds: float):
        self.seconds = seconds
        self.active = hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()

    def __enter__(self):
        if self.active:
            self.previous = signal.signal(signal.SIGALRM, self._expired)
            signal.setitimer(signal.ITIMER_REAL, max(self.seconds, 1e-3))
        return self

    def __exit__(self, *exc):
        if self.active:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, self.previous)
        return False

    @staticmethod
    def _expired(signum, frame):
        raise CheckTimeout()
