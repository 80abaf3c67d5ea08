"""The feedback a student gets back: a page per submission with every check, its points and its
message, beside the notebook as the autograder executed it; and an index page for the
instructor."""

from __future__ import annotations

import html
import re
import shutil
from pathlib import Path

from .checks import CheckRecord
from .submissions import FEEDBACK_MARK

STYLE = """body{font-family:sans-serif;max-width:60em;margin:2em auto;color:#222}
table{border-collapse:collapse;width:100%;margin-bottom:1.5em}td,th{border:1px solid #ccc;padding:.3em .5em;
text-align:left;vertical-align:top}td:nth-child(2){white-space:nowrap}td:nth-child(3){width:45%}.passed{color:#176f2c}.lost{color:#a61b1b}.hidden{color:#777;font-size:90%}
.error{background:#fde8e8;padding:.5em}"""


def file_stem(student: str) -> str:
    """A file name for a student's pages (their name, without characters a file name cannot hold)."""
    return re.sub(r"[^\w.() -]", "_", student).strip() or "student"


def write_feedback(table, folder: Path) -> Path:
    """Write ``folder/STUDENT.html`` and ``folder/STUDENT.ipynb`` (the executed notebook) for every
    row of ``table`` (a :class:`~.grading.GradeTable`), and ``folder/index.html``; sets each row's
    ``page`` and ``notebook``. Returns the index page."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / FEEDBACK_MARK).write_text("written by wholebody homework grade; not a submission\n")
    for row in table.rows:
        stem = file_stem(row.student)
        if row.notebook is not None:
            row.notebook = Path(shutil.copyfile(row.notebook, folder / f"{stem}.ipynb"))
        row.page = folder / f"{stem}.html"
        row.page.write_text(student_page(table, row))
    index = folder / "index.html"
    index.write_text(_index_page(table))
    return index


def student_page(table, row) -> str:
    e = html.escape
    parts = [f"<h1>{e(table.assignment)}: {e(row.student)}</h1>",
             f"<p><b>{row.total:g} of {table.max_total:g} points.</b> Graded in {row.seconds:.0f} s "
             f"(time limit {table.time_limit:g} s).</p>"]
    if row.error:
        parts.append(f"<p class='error'>Not graded: {e(row.error)}</p>")
    if row.remarks:
        parts.append("<h2>Remarks</h2><ul>" + "".join(f"<li>{e(f)}</li>" for f in row.remarks) + "</ul>")
    for q in table.questions:
        parts.append(f"<h2>{e(q)}: {row.points[q]:g} of {table.max_points[q]:g} points</h2>")
        records = {r.id: r for r in row.checks.get(q, [])}
        lines = ["<tr><th></th><th>points</th><th>check</th><th>what came out</th></tr>"]
        for spec in table.checks.get(q, ()):
            r = records.get(spec.id) or CheckRecord(spec.id, spec.what, spec.points, 0.0, "not run",
                                                    "not run (the cell stopped before it)")
            ok = r.status == "passed"
            mark = "<span class='passed'>&#10003;</span>" if ok else "<span class='lost'>&#10007;</span>"
            hidden = " <span class='hidden'>(hidden check)</span>" if spec.hidden else ""
            came_out = "" if ok else e(f"{r.status}: {r.message}")
            lines.append(f"<tr><td>{mark}</td><td>{r.scored:g} / {spec.points:g}</td>"
                         f"<td>{e(spec.what)}{hidden}</td><td>{came_out}</td></tr>")
        parts.append("<table>" + "".join(lines) + "</table>")
    if row.notebook is not None:
        parts.append(f"<p>Your notebook as the grader ran it: <a href='{e(row.notebook.name)}'>"
                     f"{e(row.notebook.name)}</a>.</p>")
    return _page(f"{table.assignment}: {row.student}", "".join(parts))


def _index_page(table) -> str:
    e = html.escape
    head = "".join(f"<th>{e(q)} ({table.max_points[q]:g})</th>" for q in table.questions)
    lines = [f"<tr><th>student</th>{head}<th>total ({table.max_total:g})</th><th>seconds</th>"
             f"<th>error</th></tr>"]
    for row in table.rows:
        cells = "".join(f"<td>{row.points[q]:g}</td>" for q in table.questions)
        lines.append(f"<tr><td><a href='{e(row.page.name)}'>{e(row.student)}</a></td>{cells}"
                     f"<td>{row.total:g}</td><td>{row.seconds:.0f}</td><td>{e(row.error)}</td></tr>")
    body = f"<h1>{e(table.assignment)}</h1><table>{''.join(lines)}</table>"
    return _page(f"{table.assignment}: grades", body)


def _page(title: str, body: str) -> str:
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
            f"<style>{STYLE}</style></head><body>{body}</body></html>\n")
