"""Submissions made from the sources: the released notebook with the source's answers typed in
(as a student who solved it), optionally with a mistake. The tests grade these; a lecturer can
use them to try the graders."""

from __future__ import annotations

import copy
import re

import nbformat

from .course import Assignment, HomeworkError, cell_meta

_MARKERS = re.compile(r"^\s*### (BEGIN|END) SOLUTION\s*\n", re.MULTILINE)
_BEGIN = re.compile(r"^([ \t]*)### BEGIN SOLUTION\s*\n", re.MULTILINE)

# what a student's code may print, warn and log without costing points
NOISE = ("import logging, sys, warnings; warnings.warn('a student warning'); logging.warning('a log line'); "
         "print('to stderr', file=sys.stderr); print('a print')\n")


def answer_sources(item: Assignment, noisy: bool = False) -> dict[str, str]:
    """Each answer cell's source code with the solution markers removed, by cell id; ``noisy``
    starts every solution region with a warning, a log line and prints (:data:`NOISE`)."""
    nb = nbformat.read(item.notebook, as_version=4)
    out = {}
    for cell in nb.cells:
        meta = cell_meta(cell)
        if meta.get("solution"):
            source = cell.source
            if noisy:
                source = _BEGIN.sub(lambda m: m.group(0) + m.group(1) + NOISE, source)
            out[meta["grade_id"]] = _MARKERS.sub("", source)
    return out


def answered(released_path, item: Assignment, mistakes: dict[str, tuple[str, str]] | None = None,
             noisy: bool = False):
    """The released notebook at ``released_path`` with every answer cell filled in from the
    source; ``mistakes`` {cell id: (text, replacement)} then edits those answers (each text must
    occur in its answer); ``noisy``: see :func:`answer_sources`."""
    nb = copy.deepcopy(nbformat.read(released_path, as_version=4))
    answers = answer_sources(item, noisy)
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
