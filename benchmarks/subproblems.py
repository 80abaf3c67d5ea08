"""The SCP subproblem handed to other solvers and settings: subproblems dumped from a scene's
plan (consecutive ones, so that each solver may start from the one before, as it would inside
SCP), then solved again by each variant, one at a time, in one process.

Variants:

* Clarabel as the package sets it (QDLDL, no iterative refinement), with its library defaults
  (refinement, the "auto" direct solver), without equilibration, with tolerances 1e-6;
* the same subproblem with its friction cones as polyhedra (an 8-face pyramid for SOC(3), a
  14-face one for SOC(4)), by Clarabel and by the QP solvers that take it: PIQP (proximal
  interior point, bounds as bounds), OSQP, warm-started from the previous subproblem's
  solution, and HiGHS. PIQP is optional (``pip install piqp``; ``osqp`` and ``highspy`` come
  with CVXPY): when missing, it is reported. ProxSuite's sparse ProxQP is not among them: it
  did not finish the running trot's first subproblem in 10 minutes (2,000 iterations at most).

Accuracy is the largest difference of the step from Clarabel's, over the trust radius of the
same subproblem (so 1 means a step to the other corner of the box); the polyhedral variants
are compared with Clarabel on the same polyhedra.

    python benchmarks/subproblems.py [--scene ROBOT/NAME ...] [--first 20] [--count 10] [--save]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import clarabel
import numpy as np
import scipy.sparse as sp
from machine import save, where

SCENES = ("littledog/running_trot", "atlas/running", "atlas/door")
TIME_LIMIT = 20.0   # seconds for one subproblem; a variant slower than that stops at it


class _Enough(Exception):
    """Raised inside the plan once the subproblems wanted are dumped."""


def dump(scene: str, first: int, count: int) -> list[dict]:
    """Subproblems number ``first`` .. ``first + count - 1`` (1-based, in the order SCP solves
    them: each iteration's step, then its second-order correction when it has one) of the
    scene's plan, as Clarabel's data."""
    from wholebody import scenes
    from wholebody.trajopt import subproblem

    robot, name = scene.split("/")
    out, seen = [], [0]
    original = subproblem.ClarabelSubproblem.step

    def step(self, x_bar, c_bar, jac, radius, mu):
        result = original(self, x_bar, c_bar, jac, radius, mu)
        seen[0] += 1
        if seen[0] >= first:
            out.append({"P": self.p.copy(), "q": self.objective(x_bar, mu)[0], "A": self.a.copy(),
                        "b": self.b.copy(), "cones": [(type(c).__name__, c.dim) for c in self.cones],
                        "ranges": dict(self.ranges), "n": self.n, "radius": np.asarray(radius)})
            if len(out) == count:
                raise _Enough
        return result

    subproblem.ClarabelSubproblem.step = step
    try:
        scenes.scene(robot, name).plan("scp")
    except _Enough:
        pass
    finally:
        subproblem.ClarabelSubproblem.step = original
    return out


def _directions(dim: int) -> np.ndarray:
    if dim == 3:
        angles = np.arange(8) * np.pi / 4
        return np.c_[np.cos(angles), np.sin(angles)]
    if dim == 4:
        corners = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]) / np.sqrt(3)
        return np.r_[np.eye(3), -np.eye(3), corners]
    raise ValueError(f"no polyhedron for a second-order cone of dimension {dim}")


def polyhedral(d: dict) -> dict:
    """The subproblem with each second-order cone s0 >= |s[1:]| replaced by the faces
    u . s[1:] <= s0 (u over :func:`_directions`), as rows of the nonnegative cone."""
    a, b = sp.csr_matrix(d["A"]), d["b"]
    zero, nonneg = d["cones"][0][1], d["cones"][1][1]
    start = zero + nonneg
    rows, rhs = [a[:start]], [b[:start]]
    for _, dim in d["cones"][2:]:
        block, rb = a[start:start + dim], b[start:start + dim]
        faces = np.c_[-np.ones(len(_directions(dim))), _directions(dim)]     # u . s[1:] - s0 <= 0
        rows.append(sp.csr_matrix(-faces) @ block)                          # faces (b - A z) <= 0
        rhs.append(-faces @ rb)
        start += dim
    a_poly = sp.vstack(rows).tocsc()
    return {**d, "A": a_poly, "b": np.concatenate(rhs),
            "cones": [("ZeroConeT", zero), ("NonnegativeConeT", a_poly.shape[0] - zero)]}


def _settings(**changes):
    s = clarabel.DefaultSettings()
    s.verbose, s.presolve_enable = False, False
    s.iterative_refinement_enable, s.direct_solve_method = False, "qdldl"
    for key, value in changes.items():
        setattr(s, key, value)
    return s


def clarabel_variant(settings: dict):
    def solve(d, previous):
        cones = [getattr(clarabel, kind)(dim) for kind, dim in d["cones"]]
        start = time.perf_counter()
        out = clarabel.DefaultSolver(d["P"], d["q"], d["A"], d["b"], cones, _settings(**settings)).solve()
        ok = str(out.status) in ("Solved", "AlmostSolved")
        return time.perf_counter() - start, np.asarray(out.x) if ok else None, out.iterations
    return solve


def _split(d):
    """The polyhedral subproblem as a QP: equalities (A_eq, b_eq), inequalities G z <= h, and
    the bounds of z (the trust box on x, the slacks' signs), taken out of the rows."""
    a, b = sp.csr_matrix(d["A"]), d["b"]
    zero = d["cones"][0][1]
    nz = a.shape[1]
    lower, upper = np.full(nz, -np.inf), np.full(nz, np.inf)
    bound_rows = np.zeros(a.shape[0], bool)
    for name in ("box_hi", "box_lo", "slacks"):
        r = d["ranges"][name]
        block = a[r].tocoo()
        bound_rows[r] = True
        cols, signs, rhs = block.col, block.data, b[r][block.row]
        hi = signs > 0                                   # +z <= rhs  or  -z <= rhs
        upper[cols[hi]] = np.minimum(upper[cols[hi]], rhs[hi])
        lower[cols[~hi]] = np.maximum(lower[cols[~hi]], -rhs[~hi])
    ineq = ~bound_rows
    ineq[:zero] = False
    return a[:zero].tocsc(), b[:zero], a[ineq].tocsc(), b[ineq], lower, upper


def piqp_solve(d, previous):
    import piqp

    a_eq, b_eq, g, h, lo, hi = _split(d)
    p = sp.csc_matrix(d["P"] + sp.triu(d["P"], 1).T)
    solver = piqp.SparseSolver()
    solver.settings.verbose = False
    solver.settings.eps_abs, solver.settings.eps_rel = 1e-8, 1e-9
    start = time.perf_counter()
    solver.setup(p, d["q"], a_eq, b_eq, g, None, h, lo, hi)
    status = solver.solve()
    x = np.asarray(solver.result.x) if status.name == "PIQP_SOLVED" else None
    return time.perf_counter() - start, x, solver.result.info.iter


def osqp_solve(d, previous):
    import osqp

    a = sp.csc_matrix(d["A"])
    zero = d["cones"][0][1]
    lo = np.r_[d["b"][:zero], np.full(a.shape[0] - zero, -np.inf)]
    start = time.perf_counter()
    solver = osqp.OSQP()
    solver.setup(sp.csc_matrix(d["P"]), d["q"], a, lo, d["b"], verbose=False, eps_abs=1e-6, eps_rel=1e-6,
                 max_iter=20000, polishing=True, time_limit=TIME_LIMIT)
    if previous is not None:
        solver.warm_start(x=previous)
    out = solver.solve()
    ok = out.info.status in ("solved", "solved inaccurate")
    return time.perf_counter() - start, np.asarray(out.x) if ok else None, out.info.iter


def highs_solve(d, previous):
    import highspy

    a_eq, b_eq, g, h, lo, hi = _split(d)
    nz = a_eq.shape[1]
    rows = sp.vstack([a_eq, g]).tocsc()
    h_model = highspy.HighsModel()
    lp = h_model.lp_
    lp.num_col_, lp.num_row_ = nz, rows.shape[0]
    lp.col_cost_, lp.col_lower_, lp.col_upper_ = d["q"], np.where(np.isfinite(lo), lo, -highspy.kHighsInf), \
        np.where(np.isfinite(hi), hi, highspy.kHighsInf)
    lp.row_lower_ = np.r_[b_eq, np.full(g.shape[0], -highspy.kHighsInf)]
    lp.row_upper_ = np.r_[b_eq, h]
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_, lp.a_matrix_.index_, lp.a_matrix_.value_ = rows.indptr, rows.indices, rows.data
    p = sp.csc_matrix(sp.tril(d["P"].T))              # HiGHS: the lower triangle, by columns
    hess = h_model.hessian_
    hess.dim_, hess.format_ = nz, highspy.HessianFormat.kTriangular
    hess.start_, hess.index_, hess.value_ = p.indptr, p.indices, p.data
    solver = highspy.Highs()
    solver.setOptionValue("output_flag", False)
    solver.setOptionValue("time_limit", TIME_LIMIT)
    start = time.perf_counter()
    solver.passModel(h_model)
    solver.run()
    ok = solver.getModelStatus() == highspy.HighsModelStatus.kOptimal
    x = np.asarray(solver.getSolution().col_value) if ok else None
    return time.perf_counter() - start, x, solver.getInfo().qp_iteration_count


VARIANTS = {
    "Clarabel, as the package sets it": (False, clarabel_variant({})),
    "Clarabel, library defaults": (False, clarabel_variant({"iterative_refinement_enable": True,
                                                            "direct_solve_method": "auto"})),
    "Clarabel, no equilibration": (False, clarabel_variant({"equilibrate_enable": False})),
    "Clarabel, tolerances 1e-6": (False, clarabel_variant({"tol_gap_abs": 1e-6, "tol_gap_rel": 1e-6,
                                                           "tol_feas": 1e-6, "tol_ktratio": 1e-5})),
    "Clarabel, polyhedral cones": (True, clarabel_variant({})),
    "PIQP, polyhedral cones": (True, piqp_solve),
    "OSQP, polyhedral cones, warm": (True, osqp_solve),
    "HiGHS, polyhedral cones": (True, highs_solve),
}


def measure(dumps: list[dict]) -> list[dict]:
    """Each variant on every dumped subproblem: median seconds, iterations, failures, and the
    largest step difference from Clarabel's on the same cones (over the trust radius)."""
    poly = [polyhedral(d) for d in dumps]
    reference = {False: [clarabel_variant({})(d, None)[1] for d in dumps],
                 True: [clarabel_variant({})(d, None)[1] for d in poly]}
    rows = []
    for name, (polyhedra, solve) in VARIANTS.items():
        data = poly if polyhedra else dumps
        times, iterations, errors, failed, previous, stopped = [], [], [], 0, None, False
        try:
            for d, ref in zip(data, reference[polyhedra], strict=True):
                seconds, z, its = solve(d, previous)
                times.append(seconds)
                iterations.append(int(its))
                if seconds > TIME_LIMIT:
                    failed, stopped = failed + len(data) - len(times) + (z is None), True
                    break
                if z is None or ref is None:
                    failed += 1
                    previous = None
                    continue
                n, radius = d["n"], np.maximum(d["radius"], 1e-12)
                errors.append(float(np.max(np.abs(z[:n] - ref[:n]) / radius)))
                previous = z
        except ImportError as error:
            rows.append({"variant": name, "missing": str(error)})
            report(rows[-1])
            continue
        rows.append({"variant": name, "median_s": statistics.median(times), "iterations": iterations,
                     "failed": failed, "step_difference": max(errors, default=float("nan")),
                     "stopped_at_limit": stopped})
        report(rows[-1])
    return rows


def report(r: dict) -> None:
    if "missing" in r:
        print(f"  {r['variant']:34s} not installed ({r['missing']})", flush=True)
        return
    its = f"{min(r['iterations'])}-{max(r['iterations'])}"
    stopped = f", stopped at the {TIME_LIMIT:g} s limit" if r["stopped_at_limit"] else ""
    print(f"  {r['variant']:34s} {1e3 * r['median_s']:8.1f} ms  iterations {its:>11s}  "
          f"failed {r['failed']}{stopped}  step difference {r['step_difference']:.1e}", flush=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", nargs="+", default=list(SCENES), metavar="ROBOT/NAME")
    parser.add_argument("--first", type=int, default=20, help="the first subproblem dumped (1-based)")
    parser.add_argument("--count", type=int, default=10, help="how many consecutive subproblems")
    parser.add_argument("--save", action="store_true", help="write benchmarks/results/subproblems.json")
    args = parser.parse_args()
    if args.first < 1 or args.count < 1:
        parser.error(f"--first and --count must be >= 1, got {args.first} and {args.count}")
    out = {"machine": where(), "first": args.first, "count": args.count, "time_limit_s": TIME_LIMIT,
           "scenes": {}}
    for scene in args.scene:
        dumps = dump(scene, args.first, args.count)
        if not dumps:
            print(f"{scene}: its plan solved fewer than {args.first} subproblems")
            continue
        d = dumps[0]
        shape = {"variables": int(d["A"].shape[1]), "rows": int(d["A"].shape[0]), "nonzeros": int(d["A"].nnz),
                 "second_order_cones": len(d["cones"]) - 2}
        print(f"{scene}: subproblems {args.first}-{args.first + len(dumps) - 1}, {shape}", flush=True)
        out["scenes"][scene] = {"shape": shape, "variants": measure(dumps)}
    if args.save:
        print(f"wrote {save('subproblems', out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
