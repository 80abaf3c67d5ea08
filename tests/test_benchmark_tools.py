"""The measuring tools of benchmarks/: the profile's exclusive timers, the subproblem
benchmark's polyhedral cones and bounds, and the convergence benchmark's rate and
second-order remainders, on problems small enough to know the answer."""

import importlib.util
import sys
import time
from pathlib import Path

import clarabel
import numpy as np
import pytest
import scipy.sparse as sp

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))         # their shared module, machine.py


def _load(name: str):
    """benchmarks/NAME.py as a module of its own name (profile.py would otherwise be the
    standard library's profile)."""
    spec = importlib.util.spec_from_file_location(f"benchmarks_{name}", BENCHMARKS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


profiling, subproblems = _load("profile"), _load("subproblems")
convergence = _load("convergence")


def test_a_timed_call_inside_another_is_taken_out_of_the_outer_one():
    class Work:
        def inner(self):
            time.sleep(0.05)

        def outer(self):
            time.sleep(0.02)
            self.inner()

    timers = profiling.Timers()
    timers.wrap(Work, "inner", "inner", "solve")
    timers.wrap(Work, "outer", lambda self: "outer")
    Work().outer()
    Work().inner()
    assert timers.calls == {"outer": 1, "inner": 2}
    assert timers.kinds == {"outer": "rest", "inner": "solve"}
    with pytest.raises(ValueError, match="unknown kind 'solver'; kinds: solve, update"):
        timers.wrap(Work, "inner", "inner", "solver")
    assert 0.10 <= timers.seconds["inner"] < 0.2
    assert 0.02 <= timers.seconds["outer"] < 0.045      # without the 0.05 s of the inner call


def _solve(d):
    cones = [getattr(clarabel, kind)(dim) for kind, dim in d["cones"]]
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    out = clarabel.DefaultSolver(d["P"], d["q"], d["A"], d["b"], cones, settings).solve()
    assert str(out.status) == "Solved"
    return np.asarray(out.x)


@pytest.mark.parametrize("dim, direction, expected", [
    # SOC(3): (1, x) in the cone, |x| <= 1; the 8-face pyramid reaches 1 / cos(pi / 8) between faces
    (3, [np.cos(np.pi / 8), np.sin(np.pi / 8)], 1 / np.cos(np.pi / 8)),
    (3, [1.0, 0.0], 1.0),
    # SOC(4): the 14 faces (the axes and the cube's diagonals) reach 1 along an axis
    (4, [0.0, 0.0, 1.0], 1.0),
])
def test_a_cone_becomes_the_polyhedron_its_faces_make(dim, direction, expected):
    k = dim - 1
    # maximize direction . x subject to (1, x) in SOC(dim): s = b - A x with A = [0; -I], b = e0
    a = sp.csc_matrix(np.r_[np.zeros((1, k)), -np.eye(k)])
    d = {"P": sp.csc_matrix((k, k)), "q": -np.asarray(direction), "A": a, "b": np.r_[1.0, np.zeros(k)],
         "cones": [("ZeroConeT", 0), ("NonnegativeConeT", 0), ("SecondOrderConeT", dim)]}
    exact = _solve(d)
    assert np.asarray(direction) @ exact == pytest.approx(1.0, abs=1e-6)
    poly = subproblems.polyhedral(d)
    assert poly["cones"] == [("ZeroConeT", 0), ("NonnegativeConeT", len(subproblems._directions(dim)))]
    assert np.asarray(direction) @ _solve(poly) == pytest.approx(expected, abs=1e-6)


def test_the_trust_box_and_the_slacks_signs_become_bounds():
    # z = (x0, x1, slack): one equality, box rows on x, the slack's sign row, one other inequality
    a = sp.csr_matrix(np.array([[1.0, 1.0, 0.0],      # zero cone: x0 + x1 = 1
                                [1.0, 0.0, 0.0],      # box_hi: x0 <= 2, x1 <= 3
                                [0.0, 1.0, 0.0],
                                [-1.0, 0.0, 0.0],     # box_lo: x0 >= -1, x1 >= -4
                                [0.0, -1.0, 0.0],
                                [0.0, 0.0, -1.0],     # slacks: slack >= 0
                                [1.0, -1.0, -1.0]]))  # another row: x0 - x1 - slack <= 5
    b = np.array([1.0, 2.0, 3.0, 1.0, 4.0, 0.0, 5.0])
    d = {"A": a, "b": b, "cones": [("ZeroConeT", 1), ("NonnegativeConeT", 6)],
         "ranges": {"box_hi": slice(1, 3), "box_lo": slice(3, 5), "slacks": slice(5, 6)}}
    a_eq, b_eq, g, h, lower, upper = subproblems._split(d)
    assert a_eq.toarray().tolist() == [[1.0, 1.0, 0.0]] and b_eq.tolist() == [1.0]
    assert g.toarray().tolist() == [[1.0, -1.0, -1.0]] and h.tolist() == [5.0]
    assert lower.tolist() == [-1.0, -4.0, 0.0]
    assert upper.tolist() == [2.0, 3.0, np.inf]


def test_the_local_rate_is_the_violation_s_factor_per_iteration_below_1e_3():
    """The violation halves at every accepted step and every third step is rejected: per
    iteration it falls by 0.5 ** (2 / 3), which the rate fits from where it is below 1e-3."""
    history, violation = [], 1.0
    for it in range(1, 40):
        accepted = it % 3 != 0
        violation *= 0.5 if accepted else 1.0
        history.append({"iteration": it, "violation": violation, "accepted": accepted})
    assert convergence.local_rate(history) == pytest.approx(0.5 ** (2 / 3), rel=0.02)
    assert convergence.local_rate(history[:10]) is None         # never below 1e-3


def test_the_remainder_of_a_bilinear_row_is_the_product_of_its_steps():
    """rd_k+1 - rd_k - h rdd_k+1 and (k_k+1 - k_k) / m g - h k'_k+1 are bilinear: their
    second-order remainder along a step d is -dh dr̈ and -dh dk', exactly."""
    from wholebody.scenarios import littledog_gaits
    from wholebody.trajopt.scp import SCP

    tr, x0 = littledog_gaits.build("walking_trot")
    x = SCP(tr, x0).project(x0)                 # SCP's start: the linear rows and bounds hold
    d = convergence.scp_step(tr, x, 0.05, 10.0)
    remainder = convergence.remainder_by_group(tr, x, d)
    ix = tr.layout.idx
    dh = d[ix["h"]]
    assert np.abs(dh).max() > 1e-4            # the step moves the time steps
    for group, rate in (("integration rd", "rdd"), ("integration k", "kd")):
        expected = np.abs(dh * d[ix[rate]][1:]).sum()
        assert expected > 1e-9 and remainder[group] == pytest.approx(expected, rel=1e-6), group
    assert remainder["integration q"] > 0 and sum(remainder.values()) > remainder["integration rd"]


def test_saved_rows_are_replaced_by_key_and_the_others_kept(tmp_path, monkeypatch):
    import json

    import machine

    monkeypatch.setattr(machine, "RESULTS", tmp_path)
    machine.save("rows", {"cycles": 3, "rows": [{"k": "a", "v": 1}, {"k": "b", "v": 2}]})
    path = machine.merge("rows", [{"k": "b", "v": 5}, {"k": "c", "v": 0}], lambda r: r["k"],
                         lambda r: r["v"], {"cycles": 3})
    assert json.loads(path.read_text()) == {"cycles": 3, "rows": [{"k": "c", "v": 0}, {"k": "a", "v": 1},
                                                                  {"k": "b", "v": 5}]}
