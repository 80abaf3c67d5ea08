"""``grade``: autograde a folder of submitted notebooks with nbgrader, into a grade table.

Each readable submission of the assignment is copied into a throwaway nbgrader course and
autograded there: its test cells and the given code are overwritten by the source's (so a
student cannot edit a check, and the hidden tests come back), a deleted test cell is put back,
the notebook is executed, and each test cell scores its points when it runs without an error
(what it writes to stderr, a warning or a log line, costs nothing).
The table has one row per submission and one column per question; a submission that cannot be
graded gets zeros and the reason.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import nbformat

from .course import Course, assignment, assignments, cell_meta
from .submissions import Submission, check, collect, infer_assignment

FEEDBACK_CHARS = 240      # of each failed check's message


@dataclass
class GradeRow:
    student: str
    points: dict[str, float]                         # question -> points scored
    error: str = ""                                  # why the submission was not graded
    feedback: list[str] = field(default_factory=list)

    @property
    def total(self) -> float:
        return float(sum(self.points.values()))


@dataclass
class GradeTable:
    assignment: str
    max_points: dict[str, float]
    rows: list[GradeRow]

    @property
    def questions(self) -> list[str]:
        return list(self.max_points)

    @property
    def max_total(self) -> float:
        return float(sum(self.max_points.values()))

    def row(self, student: str) -> GradeRow:
        for r in self.rows:
            if r.student == student:
                return r
        raise KeyError(f"no submission of {student!r}; students: {', '.join(r.student for r in self.rows)}")

    def write_csv(self, path: Path | str) -> Path:
        """student, one column per question (its points in the header), total, error, feedback."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["student"] + [f"{q} ({self.max_points[q]:g})" for q in self.questions]
                       + [f"total ({self.max_total:g})", "error", "feedback"])
            for r in self.rows:
                w.writerow([r.student] + [f"{r.points[q]:g}" for q in self.questions]
                           + [f"{r.total:g}", r.error, " | ".join(r.feedback)])
        return path


def grade(folder: Path | str, name: str | None = None, out: Path | str | None = None,
          timeout: float = 600.0, progress=None) -> GradeTable:
    """Autograde every submission in ``folder`` (see :mod:`.submissions` for the layout) for the
    assignment ``name`` (by default the one the submissions' cells belong to), and write the
    table to ``out`` (CSV) when given. ``timeout``: seconds per cell. ``progress(student)`` is
    called before each submission is graded."""
    found = collect(folder)
    table = assignments()
    item = assignment(name, table) if name is not None else infer_assignment(found, table)
    for sub in found:
        check(sub, item, table)
    rows = []
    with Course(item, timeout) as course:
        course.generate()
        for index, sub in enumerate(found):
            if progress is not None:
                progress(sub.student)
            rows.append(_grade_one(course, sub, f"s{index:04d}"))
    result = GradeTable(item.name, dict(item.points), rows)
    if out is not None:
        result.write_csv(out)
    return result


def _zeros(course: Course) -> dict[str, float]:
    return {q: 0.0 for q in course.assignment.questions}


def _grade_one(course: Course, sub: Submission, student_id: str) -> GradeRow:
    """Autograde one submission under an nbgrader student id of its own."""
    if sub.error:
        return GradeRow(sub.student, _zeros(course), error=sub.error)
    name = course.assignment.name
    target = course.root / "submitted" / student_id / name / f"{name}.ipynb"
    target.parent.mkdir(parents=True)
    nbformat.write(sub.notebook, target)
    try:
        course.run("autograde", name, student_id)
    except Exception as exc:
        return GradeRow(sub.student, _zeros(course), error=f"autograding failed: {exc}",
                        feedback=list(sub.notes))
    points = _zeros(course)
    with course.api.gradebook as gb:
        for nb in gb.find_submission(name, student_id).notebooks:
            for g in nb.grades:
                if g.name in points:
                    points[g.name] = float(g.score or 0.0)
    graded = course.root / "autograded" / student_id / name / f"{name}.ipynb"
    failures = _failures(nbformat.read(graded, as_version=4), course.timeout)
    return GradeRow(sub.student, points, feedback=list(sub.notes) + failures)


def _failures(nb, timeout: float) -> list[str]:
    """'cell id: Error: message' of every cell of the executed notebook that raised. A cell
    that ran past the time limit was interrupted by the autograder (its KeyboardInterrupt and
    nbclient's CellTimeoutError become one message)."""
    out = []
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        gid = cell_meta(cell).get("grade_id", "a cell")
        errors = [o for o in cell.get("outputs", []) if o.get("output_type") == "error"]
        if any(o.get("ename") == "CellTimeoutError" for o in errors):
            out.append(f"{gid}: stopped after the time limit of {timeout:g} s per cell")
            continue
        for o in errors:
            message = (o.get("evalue") or "").strip().splitlines()
            text = f"{gid}: {o.get('ename')}" + (f": {message[0]}" if message else "")
            out.append(text[:FEEDBACK_CHARS])
    return out
