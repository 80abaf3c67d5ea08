"""A folder of submitted notebooks: who submitted what, and whether it can be graded.

Layout (either, or both mixed): ``DIR/STUDENT.ipynb``, or ``DIR/STUDENT/ANY_NAME.ipynb`` (a
folder per student, as a course platform's download gives). Each problem a submission can have
becomes a message in its row of the grade table instead of stopping the grading of the others.
A folder the grader wrote its feedback into (it holds :data:`FEEDBACK_MARK`) is not a submission.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import nbformat

from .course import Assignment, HomeworkError, nbgrader_cells

FEEDBACK_MARK = ".wholebody-feedback"     # in a feedback folder: the grader's output, not a submission


@dataclass
class Submission:
    student: str
    path: Path | None
    error: str = ""                                  # why it cannot be graded ("" when it can)
    notes: list[str] = field(default_factory=list)   # graded, with these remarks
    notebook: object = None                          # the parsed notebook
    cell_ids: set[str] = field(default_factory=set)


def collect(folder: Path | str) -> list[Submission]:
    """Every submission in ``folder``, parsed (an unreadable one carries its error)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise HomeworkError(f"submission folder {folder} does not exist or is not a folder")
    found: list[Submission] = []
    for entry in sorted(folder.iterdir()):
        if entry.name.startswith("."):
            continue
        if entry.is_file() and entry.suffix == ".ipynb":
            found.append(_parse(entry.stem, entry))
        elif entry.is_dir() and not (entry / FEEDBACK_MARK).exists():
            notebooks = sorted(p for p in entry.glob("*.ipynb") if not p.name.startswith("."))
            if not notebooks:
                found.append(Submission(entry.name, None, error=f"no notebook in {entry.name}/"))
            elif len(notebooks) > 1:
                names = ", ".join(p.name for p in notebooks)
                error = f"{len(notebooks)} notebooks in {entry.name}/ ({names}); submit one"
                found.append(Submission(entry.name, None, error=error))
            else:
                found.append(_parse(entry.name, notebooks[0]))
    if not found:
        raise HomeworkError(f"no notebooks in {folder}: expected {folder}/STUDENT.ipynb or "
                            f"{folder}/STUDENT/NOTEBOOK.ipynb")
    _unique_names(found)
    return found


def _parse(student: str, path: Path) -> Submission:
    try:
        nb = nbformat.read(path, as_version=4)
    except (json.JSONDecodeError, nbformat.reader.NotJSONError, UnicodeDecodeError) as exc:
        return Submission(student, path, error=f"{path.name} is not a valid notebook (not JSON: {exc})")
    except Exception as exc:  # nbformat's schema and version errors
        return Submission(student, path,
                          error=f"{path.name} is not a valid notebook ({type(exc).__name__}: {exc})")
    return Submission(student, path, notebook=nb, cell_ids={gid for gid, _ in nbgrader_cells(nb)})


def _unique_names(found: list[Submission]) -> None:
    seen: dict[str, int] = {}
    for sub in found:
        count = seen.get(sub.student, 0)
        seen[sub.student] = count + 1
        if count:
            sub.student = f"{sub.student} ({count + 1})"


def infer_assignment(found: list[Submission], table: dict[str, Assignment]) -> Assignment:
    """The assignment most of the readable submissions belong to (by their graded cells' ids)."""
    votes = {name: sum(1 for s in found if s.cell_ids & a.cell_ids) for name, a in table.items()}
    best = max(votes, key=votes.get)
    if votes[best] == 0:
        raise HomeworkError(f"no submission holds a cell of any assignment ({', '.join(table)}); "
                            f"name the assignment with --assignment")
    return table[best]


def check(sub: Submission, item: Assignment, table: dict[str, Assignment]) -> None:
    """Mark a readable submission that belongs to another assignment, or has lost cells."""
    if sub.error:
        return
    if not sub.cell_ids & item.cell_ids:
        others = [name for name, a in table.items() if name != item.name and sub.cell_ids & a.cell_ids]
        sub.error = (f"a notebook of assignment {others[0]}, not {item.name}" if others else
                     f"no cell of assignment {item.name} in {sub.path.name}: is it the right notebook?")
        return
    deleted_tests = [gid for gid in item.questions if gid not in sub.cell_ids]
    if deleted_tests:
        sub.notes.append(f"graded cell(s) deleted: {', '.join(deleted_tests)}; restored from the source and "
                         f"graded")
    deleted_answers = [gid for gid in item.answers if gid not in sub.cell_ids]
    if deleted_answers:
        sub.notes.append(f"answer cell(s) deleted: {', '.join(deleted_answers)}")
