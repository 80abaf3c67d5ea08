"""One submission autograded by nbgrader, in a process of its own (a grading worker).

``python -m wholebody.homework.autograde COURSE ASSIGNMENT STUDENT SECONDS`` autogrades
``COURSE/submitted/STUDENT/ASSIGNMENT/*.ipynb`` in the course directory ``COURSE`` (a copy of
a generated course, one per submission, so that workers share no gradebook) and writes
``COURSE/result.json``: the points nbgrader recorded per graded cell, or the error. The
submission has ``SECONDS`` in all: the environment variable
:data:`~wholebody.homework.checks.DEADLINE` tells the kernel's checks when that time is up, and
each cell may run only until then (at least a second), so that a slow cell stops and the cells
after it still run. :func:`wholebody.homework.grading.grade` starts these workers, several at a
time.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

from .checks import DEADLINE
from .course import Course, assignment


def autograde(root: Path, name: str, student: str, seconds: float) -> dict:
    deadline = time.time() + seconds
    os.environ[DEADLINE] = repr(deadline)
    with Course(assignment(name), seconds, root=root, deadline=deadline) as course:
        try:
            course.run("autograde", name, student)
        except Exception as exc:
            return {"error": f"autograding failed: {exc}"}
        with course.api.gradebook as gb:
            points = {g.name: float(g.score or 0.0) for nb in gb.find_submission(name, student).notebooks
                      for g in nb.grades}
    return {"points": points}


def main(argv: list[str]) -> int:
    root, name, student, seconds = Path(argv[0]), argv[1], argv[2], float(argv[3])
    result = autograde(root, name, student, seconds)
    (root / "result.json").write_text(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
