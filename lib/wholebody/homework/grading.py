"""``grade``: autograde a folder of submitted notebooks with nbgrader, into a grade table and a
feedback page per student.

The assignment's nbgrader course is set up once. Each readable submission is then autograded
in a worker process of its own (:mod:`.autograde`, on a copy of the course), several at a time
(one per core by default, each kernel with one BLAS thread): its test cells and the given code
are overwritten by the source's (so a student cannot edit a check, and the hidden tests come
back), a deleted test cell is put back, and the notebook is executed within the submission's
time limit. Each test cell scores the points of the checks that pass (:mod:`.checks`: nbgrader
reads the cell's result as partial credit); what a cell writes to stderr, a warning or a log
line, costs nothing. The table has one row per submission, one column per question and one per
check; a submission that cannot be graded gets zeros and the reason.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import nbformat

from .. import kernels
from .checks import MIME, CheckRecord
from .course import Assignment, CheckSpec, Course, HomeworkError, assignment, assignments, cell_meta
from .feedback import write_feedback
from .submissions import Submission, check, collect, infer_assignment

FEEDBACK_CHARS = 240      # of each failed cell's error message
GRACE = 120.0             # [s] the autograder may take beyond a submission's time limit before it is stopped


@dataclass
class GradeRow:
    student: str
    points: dict[str, float]                         # question -> points scored
    error: str = ""                                  # why the submission was not graded
    remarks: list[str] = field(default_factory=list)  # about the submission and errors outside the checks
    checks: dict[str, list[CheckRecord]] = field(default_factory=dict)   # question -> its checks' records
    seconds: float = 0.0                             # grading time of this submission
    notebook: Path | None = None                     # the executed notebook, kept with the feedback
    page: Path | None = None                         # the feedback page

    @property
    def total(self) -> float:
        return float(sum(self.points.values()))

    @property
    def feedback(self) -> list[str]:
        """The remarks, then each check that did not pass as ``QUESTION/CHECK: message``."""
        return self.remarks + [f"{q}/{r.id}: {r.message}" for q, recs in self.checks.items() for r in recs
                               if r.status != "passed"]

    def check_points(self, question: str, check_id: str) -> float:
        return next((r.scored for r in self.checks.get(question, []) if r.id == check_id), 0.0)


@dataclass
class GradeTable:
    assignment: str
    max_points: dict[str, float]
    rows: list[GradeRow]
    checks: dict[str, tuple[CheckSpec, ...]] = field(default_factory=dict)
    time_limit: float = 0.0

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

    def check_columns(self) -> list[tuple[str, CheckSpec]]:
        return [(q, spec) for q in self.questions for spec in self.checks.get(q, ())]

    def write_csv(self, path: Path | str) -> Path:
        """student, one column per question (its points in the header), total, one column per
        check (``QUESTION/CHECK (POINTS)``), error, feedback."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        columns = self.check_columns()
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["student"] + [f"{q} ({self.max_points[q]:g})" for q in self.questions]
                       + [f"total ({self.max_total:g})"] + [f"{q}/{c.id} ({c.points:g})" for q, c in columns]
                       + ["error", "feedback"])
            for r in self.rows:
                w.writerow([r.student] + [f"{r.points[q]:g}" for q in self.questions] + [f"{r.total:g}"]
                           + [f"{r.check_points(q, c.id):g}" for q, c in columns]
                           + [r.error, " | ".join(r.feedback)])
        return path


def default_jobs() -> int:
    """One grading worker per core this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def grade(folder: Path | str, name: str | None = None, out: Path | str | None = None,
          time_limit: float | None = None, jobs: int | None = None, feedback: Path | str | None = None,
          progress=None) -> GradeTable:
    """Autograde every submission in ``folder`` (see :mod:`.submissions` for the layout) for the
    assignment ``name`` (by default the one the submissions' cells belong to); write the table
    to ``out`` (CSV) when given, and a feedback page with the executed notebook per student into
    ``feedback`` (default: a ``feedback`` folder beside ``out``; none without either).
    ``time_limit``: seconds per submission (default: the assignment's); ``jobs``: submissions
    graded at a time (default: one per core). ``progress(student)`` is called as each
    submission starts."""
    found = collect(folder)
    table = assignments()
    item = assignment(name, table) if name is not None else infer_assignment(found, table)
    limit = item.time_limit if time_limit is None else float(time_limit)
    jobs = default_jobs() if jobs is None else int(jobs)
    if not limit > 0:
        raise HomeworkError(f"the time limit must be a positive number of seconds, got {time_limit}")
    if jobs < 1:
        raise HomeworkError(f"jobs must be at least 1, got {jobs}")
    for sub in found:
        check(sub, item, table)
    if feedback is None and out is not None:
        feedback = Path(out).parent / "feedback"
    with Course(item, limit) as course, tempfile.TemporaryDirectory(prefix="wholebody-grading-") as scratch:
        course.generate()

        def one(index_sub):
            index, sub = index_sub
            if progress is not None and not sub.error:
                progress(sub.student)
            return _grade_one(item, course.root, sub, Path(scratch) / f"s{index:04d}", limit)

        with ThreadPoolExecutor(max_workers=jobs) as pool:
            rows = list(pool.map(one, enumerate(found)))
        result = GradeTable(item.name, dict(item.points), rows, dict(item.checks), limit)
        if feedback is not None:
            write_feedback(result, Path(feedback))
        else:
            for row in result.rows:
                row.notebook = None          # it was in the scratch course
    if out is not None:
        result.write_csv(out)
    return result


def _zeros(item: Assignment) -> dict[str, float]:
    return {q: 0.0 for q in item.questions}


def _grade_one(item: Assignment, template: Path, sub: Submission, root: Path, limit: float) -> GradeRow:
    """Autograde one submission in a worker process, on its own copy of the course."""
    if sub.error:
        return GradeRow(sub.student, _zeros(item), error=sub.error)
    start = time.perf_counter()
    shutil.copytree(template, root)
    student = "student"
    target = root / "submitted" / student / item.name / f"{item.name}.ipynb"
    target.parent.mkdir(parents=True)
    nbformat.write(sub.notebook, target)
    env = {**os.environ, **kernels.pinned_environment()}
    command = [sys.executable, "-m", "wholebody.homework.autograde", str(root), item.name, student,
               repr(limit)]
    with open(root / "worker.log", "w") as log:
        proc = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, env=env,
                                start_new_session=True)
        try:
            proc.wait(timeout=limit + GRACE)
        except subprocess.TimeoutExpired:
            _kill_group(proc)
            return GradeRow(sub.student, _zeros(item), remarks=list(sub.notes),
                            error=f"stopped: the submission ran past its time limit of {limit:g} s",
                            seconds=time.perf_counter() - start)
    result_file = root / "result.json"
    if not result_file.is_file():
        tail = (root / "worker.log").read_text().strip().splitlines()[-1:] or ["no message"]
        return GradeRow(sub.student, _zeros(item), error=f"autograding failed: {tail[0]}",
                        remarks=list(sub.notes), seconds=time.perf_counter() - start)
    result = json.loads(result_file.read_text())
    if "error" in result:
        return GradeRow(sub.student, _zeros(item), error=result["error"], remarks=list(sub.notes),
                        seconds=time.perf_counter() - start)
    points = _zeros(item)
    points.update({q: p for q, p in result["points"].items() if q in points})
    graded = root / "autograded" / student / item.name / f"{item.name}.ipynb"
    executed = nbformat.read(graded, as_version=4)
    records = check_records(executed)
    notes = list(sub.notes) + _failures(executed, limit)
    for q, recs in records.items():
        summed = sum(r.scored for r in recs)
        if q in points and abs(summed - points[q]) > 1e-9:
            notes.append(f"{q}: its checks sum to {summed:g} points, the cell scored {points[q]:g} (an "
                         f"error in the cell outside its checks)")
    row = GradeRow(sub.student, points, remarks=notes, checks=records, seconds=time.perf_counter() - start)
    row.notebook = graded
    return row


def _kill_group(proc: subprocess.Popen) -> None:
    """Stop a worker and the kernel it started (its process group)."""
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait()


def check_records(nb) -> dict[str, list[CheckRecord]]:
    """Each graded cell's check records (:data:`.checks.MIME` outputs) of an executed notebook."""
    out: dict[str, list[CheckRecord]] = {}
    for cell in nb.cells:
        meta = cell_meta(cell)
        if cell.cell_type != "code" or not meta.get("grade"):
            continue
        for o in cell.get("outputs", []):
            record = o.get("data", {}).get(MIME) if o.get("output_type") == "display_data" else None
            if record is not None:
                out.setdefault(meta["grade_id"], []).extend(CheckRecord(**r) for r in record["checks"])
    return out


def _failures(nb, limit: float) -> list[str]:
    """'cell id: Error: message' of every cell of the executed notebook that raised. A cell
    still running at the submission's time limit was interrupted by the autograder."""
    out = []
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        gid = cell_meta(cell).get("grade_id", "a cell")
        errors = [o for o in cell.get("outputs", []) if o.get("output_type") == "error"]
        if any(o.get("ename") == "CellTimeoutError" for o in errors):
            out.append(f"{gid}: stopped at the submission's time limit of {limit:g} s")
            continue
        for o in errors:
            message = (o.get("evalue") or "").strip().splitlines()
            text = f"{gid}: {o.get('ename')}" + (f": {message[0]}" if message else "")
            out.append(text[:FEEDBACK_CHARS])
    return out
