"""The assignments' sources and the nbgrader course they are released and graded in.

Each assignment is one source notebook, ``homework/source/NAME/NAME.ipynb``, with nbgrader's
cell metadata: answer cells (``### BEGIN SOLUTION`` ... ``### END SOLUTION`` regions), locked
test cells worth points (``### BEGIN HIDDEN TESTS`` regions for the hidden checks) and locked
code the student runs. nbgrader works in a *course directory* with a gradebook database; this
module builds a throwaway one for each command, so that nothing but the sources is kept
between commands and no server, exchange or container is needed.
"""

from __future__ import annotations

import ast
import contextlib
import math
import os
import shutil
import sys
import tempfile
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import nbformat

from .. import paths
from ..errors import WholeBodyError


class HomeworkError(WholeBodyError, ValueError):
    """An unknown assignment, a bad submission folder, or a failed nbgrader step."""


def source_dir() -> Path:
    """The assignments' source notebooks (package data)."""
    return paths.homework_source_dir()


def default_release_dir() -> Path:
    """Where ``release`` writes without ``--out``: ``homework/release`` of the checkout, else
    ``homework-release`` in the working directory (an installed package)."""
    root = paths.repository()
    return root / "homework" / "release" if root is not None else Path.cwd() / "homework-release"


DEFAULT_TIME_LIMIT = 300.0     # [s] per submission, for an assignment whose source names none


@dataclass(frozen=True)
class CheckSpec:
    """One check of a graded cell, as its source declares it (``@checks.add(points, what)`` on
    ``def id():``, :mod:`.checks`)."""

    id: str
    points: float
    what: str
    hidden: bool


@dataclass(frozen=True)
class Assignment:
    """One assignment: its name and source notebook, with the ids of its graded test cells (in
    notebook order, with their points and their checks), of its answer cells, and the time a
    submission may take (``"wholebody": {"time_limit": SECONDS}`` in the notebook's metadata)."""

    name: str
    notebook: Path
    points: dict[str, float]        # graded cell id -> points
    answers: tuple[str, ...]        # answer (solution) cell ids
    checks: dict[str, tuple[CheckSpec, ...]]   # graded cell id -> its checks
    time_limit: float = DEFAULT_TIME_LIMIT

    @property
    def questions(self) -> list[str]:
        return list(self.points)

    @property
    def max_total(self) -> float:
        return float(sum(self.points.values()))

    @property
    def cell_ids(self) -> set[str]:
        return set(self.points) | set(self.answers)


def cell_meta(cell) -> dict:
    """A cell's nbgrader metadata ({} for a cell nbgrader does not know)."""
    return cell.get("metadata", {}).get("nbgrader") or {}


def nbgrader_cells(nb) -> list[tuple[str, dict]]:
    """(grade id, nbgrader metadata) of each cell that has nbgrader metadata."""
    return [(meta["grade_id"], meta) for meta in map(cell_meta, nb.cells) if meta.get("grade_id")]


def _read_assignment(folder: Path) -> Assignment:
    notebook = folder / f"{folder.name}.ipynb"
    if not notebook.is_file():
        raise HomeworkError(f"assignment folder {folder} has no notebook {notebook.name}")
    nb = nbformat.read(notebook, as_version=4)
    cells = nbgrader_cells(nb)
    points = {gid: float(meta.get("points", 0)) for gid, meta in cells if meta.get("grade")}
    answers = tuple(gid for gid, meta in cells if meta.get("solution"))
    checks = {}
    for cell in nb.cells:
        gid = cell_meta(cell).get("grade_id")
        if gid in points:
            checks[gid] = declared_checks(cell.source, f"{folder.name}: {gid}")
            stated = sum(c.points for c in checks[gid])
            if checks[gid] and abs(stated - points[gid]) > 1e-9:
                raise HomeworkError(f"{folder.name}: the checks of {gid} are worth {stated:g} points, "
                                    f"the cell {points[gid]:g}")
    time_limit = float(nb.metadata.get("wholebody", {}).get("time_limit", DEFAULT_TIME_LIMIT))
    return Assignment(folder.name, notebook, points, answers, checks, time_limit)


def declared_checks(source: str, where: str = "a cell") -> tuple[CheckSpec, ...]:
    """The checks a test cell declares: each function decorated ``@checks.add(points, "what")``,
    in order, marked hidden when it lies in a hidden-tests region."""
    hidden_lines, inside = set(), False
    for number, line in enumerate(source.splitlines(), 1):
        inside = (inside or "### BEGIN HIDDEN TESTS" in line) and "### END HIDDEN TESTS" not in line
        if inside:
            hidden_lines.add(number)
    try:
        tree = ast.parse(source)
    except SyntaxError as exc:
        raise HomeworkError(f"{where} is not valid Python: {exc}") from None
    out = []
    for node in tree.body:
        for deco in getattr(node, "decorator_list", []):
            func = getattr(deco, "func", None)
            if (isinstance(deco, ast.Call) and isinstance(func, ast.Attribute) and func.attr == "add"
                    and isinstance(func.value, ast.Name) and func.value.id == "checks"):
                try:
                    points, what = ast.literal_eval(deco.args[0]), ast.literal_eval(deco.args[1])
                except (IndexError, ValueError) as exc:
                    raise HomeworkError(f"{where}: check {node.name} must state its points and what it "
                                        f"checks as literals") from exc
                out.append(CheckSpec(node.name, float(points), str(what), node.lineno in hidden_lines))
    ids = [c.id for c in out]
    if len(set(ids)) != len(ids):
        raise HomeworkError(f"{where}: two checks share a name ({', '.join(ids)})")
    return tuple(out)


def assignments() -> dict[str, Assignment]:
    """Every assignment under homework/source, by name (sorted)."""
    folders = sorted(p for p in source_dir().iterdir() if p.is_dir() and not p.name.startswith((".", "_")))
    return {f.name: _read_assignment(f) for f in folders}


def assignment(name: str, table: dict[str, Assignment] | None = None) -> Assignment:
    """The assignment ``name``, from ``table`` (default: :func:`assignments`)."""
    table = assignments() if table is None else table
    if name not in table:
        raise HomeworkError(f"unknown assignment {name!r}; assignments: {', '.join(table)}")
    return table[name]


STDERR_IGNORED = r"[\s\S]*"      # every stderr output of a graded notebook (nbgrader's IgnorePattern)


class Course:
    """A throwaway nbgrader course directory holding one assignment's source, its gradebook and
    nbgrader's API (``self.api``). Use as a context manager; ``generate()`` releases the student
    version into ``self.root / "release"`` and records the assignment in the gradebook (the
    hidden tests included, which autograding puts back)."""

    def __init__(self, item: Assignment, timeout: float = 600.0, root: Path | None = None,
                 deadline: float | None = None):
        """A new course (``root`` None), or the existing course directory ``root`` (a copy of
        a generated one: a grading worker's). ``timeout``: seconds per cell; with ``deadline``
        (seconds since the epoch) a cell also stops at the deadline (it has a second at least)."""
        self.assignment, self.timeout, self.deadline = item, timeout, deadline
        self._tmp = None
        if root is None:
            self._tmp = tempfile.TemporaryDirectory(prefix="wholebody-course-")
            self.root = Path(self._tmp.name)
            shutil.copytree(item.notebook.parent, self.root / "source" / item.name)
        else:
            self.root = Path(root)

    def __enter__(self) -> Course:
        from nbgrader.apps import NbGraderAPI
        from traitlets.config import Config

        _alembic_on_path()
        config = Config()
        config.CourseDirectory.root = str(self.root)
        config.CourseDirectory.db_url = f"sqlite:///{self.root / 'gradebook.db'}"
        config.Execute.timeout = int(self.timeout)       # per cell [s]
        if self.deadline is not None:
            per_cell, deadline = int(self.timeout), self.deadline
            config.Execute.timeout_func = lambda cell: _seconds_left(per_cell, deadline)
        config.OverwriteCells.add_missing_cells = True   # a deleted test cell is put back and graded
        # nbgrader scores 0 for a test cell that wrote to stderr: a warning, a log line or a print
        # to stderr would cost a correct answer its points. Before the grades are read, every
        # stderr output is dropped; an error still scores 0 (an "error" output, not a stream).
        config.IgnorePattern.enabled = True
        config.IgnorePattern.pattern = STDERR_IGNORED
        self.api = NbGraderAPI(config=config)
        return self

    def __exit__(self, *exc) -> None:
        if self._tmp is not None:
            self._tmp.cleanup()

    def run(self, step: str, *args) -> str:
        """Run an nbgrader API step ("generate_assignment", "autograde"); its log, or a
        HomeworkError with nbgrader's error."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")      # SQLAlchemy's autoflush warnings inside nbgrader
            with open(os.devnull, "w") as null, contextlib.redirect_stderr(null):
                out = getattr(self.api, step)(*args)
        if not out["success"]:
            raise HomeworkError(f"nbgrader {step} failed for {self.assignment.name}: "
                                f"{_last_error_line(out.get('error') or out.get('log') or '')}")
        return out.get("log", "")

    def generate(self) -> Path:
        self.run("generate_assignment", self.assignment.name)
        return self.root / "release" / self.assignment.name


def _seconds_left(per_cell: int, deadline: float) -> int:
    """A cell's time limit: until the deadline (rounded up, so that it stops after it), at least a
    second, at most ``per_cell``."""
    return max(1, min(per_cell, math.ceil(deadline - time.time())))


def _last_error_line(text: str) -> str:
    lines = [line.strip() for line in text.strip().splitlines() if line.strip()]
    return lines[-1] if lines else "no message"


def _alembic_on_path() -> None:
    """nbgrader creates its gradebook by running the ``alembic`` command, which lives beside the
    interpreter in the virtual environment; put that folder on PATH when it is not (the
    ``wholebody`` script run without activating the environment)."""
    folder = str(Path(sys.executable).parent)
    if folder not in os.environ.get("PATH", "").split(os.pathsep):
        os.environ["PATH"] = folder + os.pathsep + os.environ.get("PATH", "")
