"""Classroom homework: assignments with autograders, on nbgrader (``homework/README.md``).

* :func:`assignments` — the assignments under ``homework/source``;
* :func:`release` — their student versions (``./run homework release``);
* :func:`grade` — autograde a folder of submissions into a grade table with a column per check,
  and a feedback page per student (``./run homework grade DIR``);
* :class:`wholebody.homework.checks.Checks` — the checks worth points that the test cells run;
* :func:`wholebody.homework.lab.check_in_lab` — run a released assignment's visible checks in
  a real, headless JupyterLab server (``./run homework check-lab``).
"""

from .course import Assignment, HomeworkError, assignment, assignments
from .grading import GradeRow, GradeTable, grade
from .release import release

__all__ = ["Assignment", "HomeworkError", "assignment", "assignments", "GradeRow", "GradeTable", "grade",
           "release"]
