"""The measuring tools of benchmarks/: the profile's exclusive timers and the subproblem
benchmark's polyhedral cones and bounds, on problems small enough to know the answer."""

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


def test_a_timed_call_inside_another_is_taken_out_of_the_outer_one():
    class Work:
        def inner(self):
            time.sleep(0.05)

        def outer(self):
            time.sleep(0.02)
            self.inner()

    timers = profiling.Timers()
    timers.wrap(Work, "inner", "inner")
    timers.wrap(Work, "outer", lambda self: "outer")
    Work().outer()
    Work().inner()
    assert timers.calls == {"outer": 1, "inner": 2}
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
