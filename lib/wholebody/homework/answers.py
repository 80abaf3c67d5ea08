"""Submissions made from the sources: the released notebook with the source's answers typed in
(as a student who solved it), optionally with a mistake. The tests grade these; a lecturer can
use them to try the graders."""

from __future__ import annotations

import copy
import re

import nbformat

from .course import Assignment, HomeworkError, cell_meta

_MARKERS = re.compile(r"^\s*### (BEGIN|END) SOLUTION\s*\n", re.MULTILINE)


def answer_sources(item: Assignment) -> dict[str, str]:
    """Each answer cell's source code with the solution markers removed, by cell id."""
    nb = nbformat.read(item.notebook, as_version=4)
    out = {}
    for cell in nb.cells:
        meta = cell_meta(cell)
        if meta.get("solution"):
            out[meta["grade_id"]] = _MARKERS.sub("", cell.source)
    return out


def answered(released_path, item: Assignment, mistakes: dict[str, tuple[str, str]] | None = None):
    """The released notebook at ``released_path`` with every answer cell filled in from the
    source; ``mistakes`` {cell id: (text, replacement)} then edits those answers (each text must
    occur in its answer)."""
    nb = copy.deepcopy(nbformat.read(released_path, as_version=4))
    answers = answer_sources(item)
    for cell_id, (text, replacement) in (mistakes or {}).items():
        if cell_id not in answers:
            raise HomeworkError(f"no answer cell {cell_id!r} in {item.name}; answer cells: "
                                f"{', '.join(answers)}")
        if not text or answers[cell_id].count(text) != 1:
            raise HomeworkError(f"the mistake's text {text!r} must occur once in answer {cell_id!r}")
        answers[cell_id] = answers[cell_id].replace(text, replacement)
    for cell in nb.cells:
        meta = cell_meta(cell)
        if meta.get("solution"):
            cell.source = answers[meta["grade_id"]]
    return nb
