"""The homework graders are honest: each graded cell's checks add up to its points; the release
holds no solution or hidden-test code and keeps the visible checks; a check's time limit, its
messages and its references hold; a submission past its time limit is stopped; bad submissions
get their row and their reason; a released assignment runs in JupyterLab. (The points each
answer gets, right or wrong: tests/test_homework_grades.py.)"""

from __future__ import annotations

import csv
import re
import shutil
import time

import nbformat
import pytest

from wholebody import cli
from wholebody import homework as hw
from wholebody.homework.answers import answered
from wholebody.homework.checks import DEADLINE, Checks
from wholebody.homework.course import cell_meta, declared_checks
from wholebody.homework.lab import check_in_lab
from wholebody.homework.submissions import collect

NAMES = sorted(hw.assignments())


@pytest.fixture(scope="module")
def released(tmp_path_factory):
    out = tmp_path_factory.mktemp("release")
    paths = hw.release(out)
    return {p.parent.name: p for p in paths}


def test_there_are_five_assignments():
    assert len(NAMES) >= 5


@pytest.mark.parametrize("name", NAMES)
def test_assignment_states_goal_time_points_and_its_checks(name):
    item = hw.assignment(name)
    intro = nbformat.read(item.notebook, as_version=4).cells[0].source
    assert "**Learning goal.**" in intro and "**Expected time:**" in intro
    stated = re.search(r"\*\*Points:\*\* (\d+) \((.*?)\)", intro)
    assert stated, "the introduction states the points"
    assert float(stated.group(1)) == item.max_total
    per_question = [float(p) for p in re.findall(r"Q\d: (\d+)", stated.group(2))]
    assert per_question == list(item.points.values())
    assert f"the whole notebook has {item.time_limit:g} s under the grader" in intro
    for q, points in item.points.items():
        checks = item.checks[q]
        assert checks and sum(c.points for c in checks) == pytest.approx(points), q
        assert any(c.hidden for c in checks) and any(not c.hidden for c in checks), q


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
        # and the answers are stubs the student replaces; the test cells keep their visible checks
        for cell in released_nb.cells:
            meta = cell_meta(cell)
            if meta.get("solution"):
                assert "raise NotImplementedError()" in cell.source
            if meta.get("grade"):
                visible = [c for c in item.checks[meta["grade_id"]] if not c.hidden]
                assert declared_checks(cell.source) == tuple(visible), meta["grade_id"]
                assert cell.source.rstrip().endswith("checks.score()"), meta["grade_id"]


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
    assert header[:5] == ["student", "q1_com (2)", "q2_momentum_matrix (4)", "q3_body_momenta (2)",
                          "total (8)"]
    assert header[-2:] == ["error", "feedback"]
    assert header[5:-2] == [f"{q}/{c.id} ({c.points:g})" for q in item.questions for c in item.checks[q]]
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
    # the feedback pages are written beside the table; in the submissions' folder (the default
    # place) they are not a student's submission the next time
    feedback = out.parent / "feedback"
    assert (feedback / "good.html").is_file() and (feedback / "good.ipynb").is_file()
    assert "8 of 8 points" in (feedback / "good.html").read_text()
    assert "Not graded: no notebook in nobody/" in (feedback / "nobody.html").read_text()
    assert "good" in (feedback / "index.html").read_text()
    shutil.copytree(feedback, folder / "feedback")
    assert {sub.student for sub in collect(folder)} == set(rows)


def test_a_submission_past_its_time_limit_is_stopped_and_the_rest_not_run(released, tmp_path):
    """A slow function that the checks call costs the check that calls it first; a slow answer
    cell is stopped at the submission's deadline; either way the checks left are not run and the
    row says why, long before the default limits."""
    item = hw.assignment("01_centroidal_momentum")
    start = "total, weighted = 0.0, np.zeros(3)"
    asleep = "import time; time.sleep(600); " + start
    in_a_check = answered(released[item.name], item, {"system_com": (start, asleep)})
    nbformat.write(in_a_check, tmp_path / "slow_function.ipynb")
    asleep = "import time\ntime.sleep(600)\ndef system_com"
    in_a_cell = answered(released[item.name], item, {"system_com": ("def system_com", asleep)})
    nbformat.write(in_a_cell, tmp_path / "slow_cell.ipynb")
    limit = 30      # the course set up and a kernel started within it on a loaded machine
    table = hw.grade(tmp_path, time_limit=limit)
    for student in ("slow_function", "slow_cell"):
        row = table.row(student)
        assert row.points == {q: 0.0 for q in item.questions} and not row.error, (student, row.points)
        assert row.seconds < limit + 45, (student, row.seconds)
        statuses = {r.status for records in row.checks.values() for r in records}
        assert "not run" in statuses, (student, statuses)
        assert any("time limit" in f for f in row.feedback), row.feedback
    assert table.row("slow_function").checks["q1_com"][0].status == "timeout"
    assert "system_com: stopped at the submission's time limit of 30 s" in table.row("slow_cell").feedback
    with pytest.raises(hw.HomeworkError, match="time limit must be a positive number"):
        hw.grade(tmp_path, time_limit=0)
    with pytest.raises(hw.HomeworkError, match="jobs must be at least 1"):
        hw.grade(tmp_path, jobs=0)


def test_checks_score_what_passes_and_stop_what_runs_too_long(monkeypatch):
    """In process, as a test cell runs them: one check failing, raising or running past its limit
    does not stop the next; a shared computation that failed is not run again; a replaced function
    is put back; after the submission's deadline nothing runs."""
    namespace = {"answer": lambda: 1}
    checks = Checks("q", seconds=0.5, replacing={"answer": lambda: 2}, namespace=namespace)
    calls = []

    def slow():
        calls.append(1)
        while True:
            pass

    shared = checks.once(slow)

    @checks.add(0.2, "passes")
    def passes():
        assert namespace["answer"]() == 2      # the reference, while the check runs

    @checks.add(0.2, "fails")
    def fails():
        raise AssertionError("what came out")

    @checks.add(0.2, "raises")
    def raises():
        raise NotImplementedError()

    @checks.add(0.2, "too slow")
    def too_slow():
        shared()

    @checks.add(0.2, "shares the slow computation")
    def shares():
        shared()

    status = {r.id: (r.status, r.message) for r in checks.records}
    assert status["passes"] == ("passed", "") and status["fails"] == ("failed", "what came out")
    assert status["raises"][0] == "error"
    assert status["raises"][1].startswith("not answered yet: NotImplementedError")
    assert status["too_slow"] == ("timeout", "stopped after its time limit of 0.5 s")
    assert status["shares"] == ("error", "not checked: it ran out of time in an earlier check")
    assert calls == [1], "the shared computation ran once"
    assert namespace["answer"]() == 1, "the student's function is put back"
    assert checks.score() == 0.2 and checks.points == 1.0
    monkeypatch.setenv(DEADLINE, repr(time.time() - 1))
    late = Checks("q")
    late.add(1, "after the deadline")(lambda: None)
    assert late.records[0].status == "not run" and late.score() == 0
    with pytest.raises(ValueError, match="namespace"):
        Checks("q", replacing={"a": 1})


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
