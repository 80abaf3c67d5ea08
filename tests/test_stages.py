"""One continuation mechanism (wholebody.trajopt.stages): stages yielded by a generator, each
solved from the one before and logged as one record; a continuation's stopping rule, its
callback, an interrupted solve, and stages nested with ``yield from``; the torque rows added in
rounds (trajopt.torques.selected_rows) as such a continuation."""

from types import SimpleNamespace

import numpy as np
import pytest

from wholebody.scenarios import atlas_running as AR
from wholebody.trajopt import solvers
from wholebody.trajopt.stages import Stage, StageLog, continuation, single
from wholebody.trajopt.torques import JointTorqueLimits, selected_rows
from wholebody.trajopt.transcription import TranscriptionError


def _result(x, success=True, interrupted=False):
    return SimpleNamespace(x=np.asarray(x, float), success=success, converged=success,
                           interrupted=interrupted, iterations=3, time_s=0.5, max_violation=2e-7,
                           status=lambda: "converged")


@pytest.fixture
def stand_in(monkeypatch):
    """A solver that adds 1 to x and records what it was called with; ``fail_at`` and
    ``interrupt_at`` (call numbers) make a solve fail or be interrupted."""
    calls = []
    state = {"fail_at": None, "interrupt_at": None}

    def solve(problem, x0, **options):
        calls.append((problem, np.array(x0, float), options))
        n = len(calls)
        return _result(np.asarray(x0) + 1.0, success=n != state["fail_at"],
                       interrupted=n == state["interrupt_at"])

    monkeypatch.setattr(solvers, "solve", solve)
    return calls, state


def _rounds(problem, x, names, options):
    for name in names:
        record = yield Stage(name, problem, x, options, {"set": name})
        record.notes["after"] = float(record.result.x[0])
        if not record.result.success:
            return
        x = record.result.x


def test_each_stage_starts_from_the_last_and_is_logged_once(stand_in):
    calls, _ = stand_in
    seen = []
    log = continuation(_rounds("P", np.zeros(2), ["a", "b", "c"], {"method": "scp"}), seen.append)
    assert [r.name for r in log] == ["a", "b", "c"] and seen == list(log)
    assert [float(c[1][0]) for c in calls] == [0.0, 1.0, 2.0]          # each from the one before
    assert all(c[2] == {"method": "scp"} for c in calls)
    assert [r.notes for r in log] == [{"set": n, "after": float(i + 1)} for i, n in enumerate("abc")]
    assert log.result is log[-1].result and log.problem == "P" and log.results == [r.result for r in log]
    assert log.iterations == 9 and log.time_s == pytest.approx(1.5) and log.success and not log.interrupted
    assert log[0].line() == "a: converged, 3 iterations, 0.5 s, largest violation 2.0e-07"


def test_the_stopping_rule_and_an_interrupted_solve_end_the_continuation(stand_in):
    calls, state = stand_in
    state["fail_at"] = 2
    log = continuation(_rounds("P", np.zeros(1), ["a", "b", "c"], {}))
    assert [r.name for r in log] == ["a", "b"] and not log.success and len(calls) == 2
    calls.clear()
    state.update(fail_at=None, interrupt_at=1)
    closed = []

    def guarded():
        try:
            yield Stage("a", "P", np.zeros(1))
            yield Stage("b", "P", np.zeros(1))
        finally:
            closed.append(True)             # the generator is closed: its clean-up runs

    log = continuation(guarded())
    assert [r.name for r in log] == ["a"] and log.interrupted and closed == [True] and len(calls) == 1


def test_nested_stages_and_an_existing_log(stand_in):
    calls, _ = stand_in

    def outer():
        first = yield from single("first", "P", np.zeros(1), {"tolerance": 1e-4}, {"seed_tolerance": 1e-4})
        yield from _rounds("Q", first.result.x, ["second"], {})

    log = StageLog(name="scene")
    out = continuation(outer(), log=log)
    assert out is log and log.name == "scene" and [r.name for r in log] == ["first", "second"]
    assert [c[0] for c in calls] == ["P", "Q"] and float(calls[1][1][0]) == 1.0
    assert log[0].status() == "seed, every set within 0.0001" and log[1].status() == "converged"


def test_selected_rows_add_the_pairs_near_their_limits_in_rounds(atlas, stand_in):
    """The rows of the joint torques at 0.8 of their limits or more from the start; the stand-in
    returns x + 1, which leaves torques over their bound outside the rows, so a second round
    adds them; each record counts the pairs with rows."""
    calls, _ = stand_in
    tr, x0 = AR.build(AR.Running(between=None, **AR.FIDELITY), atlas)
    torques = JointTorqueLimits(atlas)
    log = continuation(selected_rows(tr, x0, [torques], 0.8, 2, "rows", {"method": "scp"}))
    assert torques in tr.sets and [r.name for r in log] == ["rows"] * len(log) and 1 <= len(log) <= 2
    start = np.abs(JointTorqueLimits(atlas).ratios(tr, x0)) >= 0.8
    assert log[0].notes["pairs"] == int(start.sum()) > 0
    if len(log) == 2:
        assert log[1].notes["pairs"] > log[0].notes["pairs"]
    with pytest.raises(TranscriptionError, match="rounds must be an integer >= 1, got 0"):
        continuation(selected_rows(tr, x0, [JointTorqueLimits(atlas)], 0.8, 0))


def test_a_logs_certificate_checks_the_distances_its_problem_holds(littledog, monkeypatch):
    """A StageLog's certificate has the rows of its problem's distance constraints, the legs'
    self-collision of a gait here, as the gait's own certificate has them."""
    from wholebody.scenarios import littledog_gaits as gaits

    monkeypatch.setattr(solvers, "solve", lambda problem, x0, **options: _result(x0))
    tr, x0 = gaits.build("walking_trot", littledog)
    log = continuation(single("as it is", tr, x0, {"method": "scp"}))
    name = "self-collision: short of d_min = 0.003 m"
    assert log.certificate().row(name).value == gaits.certificate(tr, log.trajectory()).row(name).value


def test_the_history_of_a_continuation_counts_its_iterations_on():
    def result(n):
        history = [{"iteration": i + 1, "cost": float(i)} for i in range(n)]
        return SimpleNamespace(iterations=n, history=history)

    log = StageLog([SimpleNamespace(result=result(2)), SimpleNamespace(result=result(3))])
    assert [h["iteration"] for h in log.history] == [1, 2, 3, 4, 5]
    assert [h["cost"] for h in log.history] == [0.0, 1.0, 0.0, 1.0, 2.0]
