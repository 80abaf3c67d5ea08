"""The homework graders are honest: the solutions score full marks, the released versions zero,
plausible mistakes less than full marks; the release holds no solution or hidden-test code;
bad submissions get their row and their reason; a released assignment runs in JupyterLab."""

from __future__ import annotations

import csv
import re

import nbformat
import pytest

from wholebody import cli
from wholebody import homework as hw
from wholebody.homework.answers import answered
from wholebody.homework.course import cell_meta
from wholebody.homework.lab import check_in_lab

# One plausible mistake per assignment: (answer cell, text, replacement, the questions it touches)
MISTAKES = {
    "01_centroidal_momentum": ("momentum_matrix", "skew(c_i - c)", "skew(c - c_i)",
                               ["q2_momentum_matrix", "q3_body_momenta"]),          # a sign flip
    "02_gaze_constraint": ("gaze_class", "u @ (-skew(a) @ jac[:3])", "u @ (skew(a) @ jac[:3])",
                           ["q2_jacobian"]),                                    # a sign flip in a Jacobian
    "03_scp_iteration": ("judge_step", "return False, radius * (0.7 if ratio < 0 else 0.9)",
                         "return False, radius", ["q3_judge"]),                     # a radius never shrunk
    "04_new_gait": ("pace_table", '"back_left_foot": (4, 17)', '"back_left_foot": (5, 17)',
                    ["q1_table"]),                                                  # legs out of step
    "05_contact_without_schedule": ("dynamics", "z[1:] - z[:-1] - h * v[1:]", "z[1:] - z[:-1] - v[1:]",
                                    ["q1_dynamics"]),                               # a missing h
}


@pytest.fixture(scope="module")
def released(tmp_path_factory):
    out = tmp_path_factory.mktemp("release")
    paths = hw.release(out)
    return {p.parent.name: p for p in paths}


def test_every_assignment_is_released_with_a_mistake_to_test():
    assert sorted(hw.assignments()) == sorted(MISTAKES)
    assert len(MISTAKES) >= 5


@pytest.mark.parametrize("name", sorted(MISTAKES))
def test_assignment_states_goal_time_and_points(name):
    item = hw.assignment(name)
    intro = nbformat.read(item.notebook, as_version=4).cells[0].source
    assert "**Learning goal.**" in intro and "**Expected time:**" in intro
    stated = re.search(r"\*\*Points:\*\* (\d+) \((.*?)\)", intro)
    assert stated, "the introduction states the points"
    assert float(stated.group(1)) == item.max_total
    per_question = [float(p) for p in re.findall(r"Q\d: (\d+)", stated.group(2))]
    assert per_question == list(item.points.values())


SECRET = r"### BEGIN (SOLUTION|HIDDEN TESTS)\n.*?### END (SOLUTION|HIDDEN TESTS)\n?"


def _regions(source: str, begin: str, end: str) -> list[str]:
    return re.findall(rf"### {begin}\n(.*?)### {end}", source, flags=re.DOTALL)


def test_release_has_no_solution_and_no_hidden_tests(released):
    for name, path in released.items():
        item = hw.assignment(name)
        text = path.read_text()
        for marker in ("BEGIN SOLUTION", "END SOLUTION", "BEGIN HIDDEN TESTS", "END HIDDEN TESTS"):
            assert marker not in text, f"{name}: the release holds {marker!r}"
        source = nbformat.read(item.notebook, as_version=4)
        secret = []
        for cell in source.cells:
            secret += _regions(cell.source, "BEGIN SOLUTION", "END SOLUTION")
            secret += _regions(cell.source, "BEGIN HIDDEN TESTS", "END HIDDEN TESTS")
        assert secret, f"{name} has solution and hidden-test regions"
        released_nb = nbformat.read(path, as_version=4)
        released_lines = {line.strip() for cell in released_nb.cells for line in cell.source.splitlines()}
        public = {line.strip() for cell in source.cells
                  for line in re.sub(SECRET, "", cell.source, flags=re.DOTALL).splitlines()}
        leaked = [line.strip() for region in secret for line in region.splitlines()
                  if len(line.strip()) > 12 and line.strip() in released_lines and line.strip() not in public]
        assert not leaked, f"{name}: the release holds solution or hidden-test lines: {leaked[:3]}"
        # and the answers are stubs the student replaces
        for cell in released_nb.cells:
            if cell_meta(cell).get("solution"):
                assert "raise NotImplementedError()" in cell.source


@pytest.mark.parametrize("name", sorted(MISTAKES))
def test_solution_full_marks_release_zero_mistake_less(name, released, tmp_path):
    item = hw.assignment(name)
    cell, text, replacement, touched = MISTAKES[name]
    folder = tmp_path / "submissions"
    folder.mkdir()
    nbformat.write(answered(released[name], item), folder / "solution.ipynb")
    (folder / "blank.ipynb").write_text(released[name].read_text())
    nbformat.write(answered(released[name], item, {cell: (text, replacement)}), folder / "mistake.ipynb")
    table = hw.grade(folder, name)
    full, blank, wrong = table.row("solution"), table.row("blank"), table.row("mistake")
    assert full.points == item.points, f"the solution scores {full.points}: {full.feedback}"
    assert full.total == item.max_total and not full.error
    assert blank.points == {q: 0.0 for q in item.questions}, f"the released version scores {blank.points}"
    assert not blank.error, "the released version runs under the autograder"
    assert wrong.total < item.max_total
    for q in touched:
        assert wrong.points[q] < item.points[q], f"the mistake keeps the points of {q}"
    assert any(q in f for q in touched for f in wrong.feedback), wrong.feedback


def test_bad_submissions_get_their_row_and_reason(released, tmp_path):
    name = "01_centroidal_momentum"
    item = hw.assignment(name)
    folder = tmp_path / "submissions"
    (folder / "nobody").mkdir(parents=True)
    (folder / "twice").mkdir()
    for k in (1, 2):
        (folder / "twice" / f"try{k}.ipynb").write_text(released[name].read_text())
    (folder / "broken.ipynb").write_text('{"cells": [ this is not json')
    other = hw.assignment("02_gaze_constraint")
    nbformat.write(answered(released[other.name], other), folder / "wrong_assignment.ipynb")
    good = answered(released[name], item)
    nbformat.write(good, folder / "good.ipynb")
    deleted = nbformat.from_dict(good)
    deleted.cells = [c for c in deleted.cells
                     if cell_meta(c).get("grade_id") != "q2_momentum_matrix"]
    nbformat.write(deleted, folder / "deleted_test.ipynb")
    out = tmp_path / "grades.csv"
    assert cli.main(["homework", "grade", str(folder), "--out", str(out)]) == 0   # assignment inferred
    with open(out) as f:
        rows = {r["student"]: r for r in csv.DictReader(f)}
    assert set(rows) == {"nobody", "twice", "broken", "wrong_assignment", "good", "deleted_test"}
    header = list(next(iter(rows.values())))
    assert header == ["student", "q1_com (2)", "q2_momentum_matrix (4)", "q3_body_momenta (2)", "total (8)",
                      "error", "feedback"]
    assert "no notebook in nobody/" in rows["nobody"]["error"]
    assert "2 notebooks in twice/" in rows["twice"]["error"]
    assert "not a valid notebook" in rows["broken"]["error"]
    assert ("a notebook of assignment 02_gaze_constraint, not 01_centroidal_momentum"
            in rows["wrong_assignment"]["error"])
    for student in ("nobody", "twice", "broken", "wrong_assignment"):
        assert rows[student]["total (8)"] == "0"
    assert rows["good"]["total (8)"] == "8" and rows["good"]["error"] == ""
    # the deleted check is put back from the source and graded
    assert "graded cell(s) deleted: q2_momentum_matrix; restored" in rows["deleted_test"]["feedback"]
    assert rows["deleted_test"]["q2_momentum_matrix (4)"] == "4"


def test_a_cell_past_the_time_limit_is_stopped_and_scores_zero(released, tmp_path):
    item = hw.assignment("01_centroidal_momentum")
    start = "total, weighted = 0.0, np.zeros(3)"
    asleep = "import time; time.sleep(60); " + start
    slow = answered(released[item.name], item, {"system_com": (start, asleep)})
    nbformat.write(slow, tmp_path / "slow.ipynb")
    row = hw.grade(tmp_path, timeout=3).row("slow")
    assert row.points == {q: 0.0 for q in item.questions} and not row.error
    assert "q1_com: stopped after the time limit of 3 s per cell" in row.feedback


def test_warnings_prints_and_log_lines_cost_no_points(released, tmp_path):
    """A correct answer that warns, logs and prints (to stdout and stderr) inside the function
    a check calls keeps its points; a raised error still scores 0."""
    item = hw.assignment("01_centroidal_momentum")
    start = "total, weighted = 0.0, np.zeros(3)"
    noisy = ("import logging, sys, warnings; warnings.warn('a student warning'); "
             "logging.warning('a log line'); print('to stderr', file=sys.stderr); print('a print'); ")
    nbformat.write(answered(released[item.name], item, {"system_com": (start, noisy + start)}),
                   tmp_path / "noisy.ipynb")
    raising = answered(released[item.name], item, {"system_com": (start, "raise ValueError('no'); " + start)})
    nbformat.write(raising, tmp_path / "raising.ipynb")
    table = hw.grade(tmp_path, item.name)
    noisy_row, raising = table.row("noisy"), table.row("raising")
    assert noisy_row.points == item.points, f"it scores {noisy_row.points}: {noisy_row.feedback}"
    assert raising.points["q1_com"] == 0.0 and any("ValueError: no" in f for f in raising.feedback)


def test_folder_without_notebooks_and_unknown_assignment(tmp_path):
    with pytest.raises(hw.HomeworkError, match="no notebooks in"):
        hw.grade(tmp_path)
    with pytest.raises(hw.HomeworkError, match="does not exist"):
        hw.grade(tmp_path / "missing")
    (tmp_path / "a.ipynb").write_text("{}")
    with pytest.raises(hw.HomeworkError, match="unknown assignment 'nope'; assignments: 01_centroidal"):
        hw.grade(tmp_path, "nope")
    with pytest.raises(hw.HomeworkError, match="unknown assignment"):
        hw.release(tmp_path / "out", ["nope"])


def test_a_mistake_must_name_an_answer(released):
    item = hw.assignment("01_centroidal_momentum")
    with pytest.raises(hw.HomeworkError, match="no answer cell 'nope'"):
        answered(released[item.name], item, {"nope": ("a", "b")})
    with pytest.raises(hw.HomeworkError, match="must occur once"):
        answered(released[item.name], item, {"momentum_matrix": ("not in the answer", "b")})


def test_released_assignment_runs_its_checks_in_jupyterlab():
    report = check_in_lab("01_centroidal_momentum")
    assert report.page_served
    kinds = {c.kind for c in report.cells}
    assert kinds == {"given", "answer", "test"}
    assert report.passed, report.summary()
