"""LittleDog gaits (Fig. 7): solve time, iterations, final violation, cost, flight phase, and
the time per SCP iteration as N grows.

    python benchmarks/littledog_gaits.py [--gait NAME] [--method scp|ipopt|slsqp]
                                         [--scheme momentum|original] [--save DIR]

Each gait is solved by SCP and by IPOPT from the same initial guess, side by side, unless
``--method`` names one. The last line is one JSON object:
{"gaits": {NAME: {"converged", "feasible", "solve_s", "iterations", "max_violation", "cost",
"flight_knots", "base_residual_mg", "certificate_passed", "method", "ipopt": {the same keys}}},
"seconds_per_iteration": {N: {STATEMENT: {"iteration_s", "first_solve_s"}}}}: the top-level
figures of a gait are SCP's (or --method's), ``ipopt`` holds IPOPT's; ``converged`` is
feasible and optimal; ``flight_knots`` is the longest
run of knots with every foot above the ground; ``base_residual_mg`` the plan certificate's
whole-body floating-base residual (corrected inverse dynamics, vdot by backward difference).
The peer to compare with is pydrake with SNOPT on the Underactuated course's LittleDog
notebook, run beside this benchmark on the same machine: a time against SNOPT means something
only side by side.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from plan_record import plan_record, print_record

import wholebody
from wholebody import trajopt
from wholebody.scenarios import littledog_gaits as G
from wholebody.trajopt.scp import SCP, STATEMENTS, trust_scale

ALL = ["walking_trot", "running_trot", "rotary_gallop", "bound"]


def run(name: str, method: str, scheme: str, save: Path | None, robot) -> dict:
    tr, x0 = G.build(name, robot, scheme=scheme)
    result = trajopt.solve(tr, x0, method=method, progress=False)
    traj = tr.trajectory(result.x)
    report = G.certificate(tr, traj, name)
    if save is not None:
        traj.save(save / f"{name}_{method}.npz")
    out = plan_record(robot, method, result, traj, report)
    print_record(f"{name:14s}", out, result, report)
    return out


def seconds_per_iteration(robot, scheme: str) -> dict:
    """Wall time of one SCP iteration (linearize + convex solve) on walking_trot stretched to
    N knots (the stance spans scaled with N), and the time to build the subproblem and solve
    it once, for both statements of the subproblem (``scp.STATEMENTS``)."""
    out = {}
    for factor in (1, 2, 4):
        tr, x0 = G.build(G.refine(G.GAITS["walking_trot"], factor), robot, scheme=scheme)
        n = tr.N
        out[n] = {}
        for statement in STATEMENTS:
            start = time.perf_counter()
            scp = SCP(tr, x0, statement)
            nl = tr.nonlinear(x0)
            scp.step(x0, nl[0], scp.jacobian(nl), 0.2 * trust_scale(tr), 10.0)     # builds (compiles) it
            first = time.perf_counter() - start
            start = time.perf_counter()
            for _ in range(3):
                nl = tr.nonlinear(x0)
                scp.step(x0, nl[0], scp.jacobian(nl), 0.2 * trust_scale(tr), 10.0)
            each = (time.perf_counter() - start) / 3
            out[n][statement] = {"iteration_s": round(each, 4), "first_solve_s": round(first, 3)}
            print(f"N = {n:3d}, {statement:8s}: {tr.n} variables, {each:.3f} s per SCP iteration "
                  f"(evaluation, Jacobian, convex solve), {first:.2f} s for the first (build or compile, "
                  f"and solve)",
                  flush=True)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gait", choices=ALL)
    parser.add_argument("--method", choices=list(trajopt.SOLVERS),
                        help="only this solver (default: SCP and IPOPT side by side)")
    parser.add_argument("--scheme", default="momentum", choices=["momentum", "original"])
    parser.add_argument("--save", type=Path, metavar="DIR")
    args = parser.parse_args()
    if args.save:
        args.save.mkdir(parents=True, exist_ok=True)
    robot = wholebody.load_robot("littledog")
    gaits = {}
    for name in [args.gait] if args.gait else ALL:
        gaits[name] = run(name, args.method or "scp", args.scheme, args.save, robot)
        if args.method is None:
            gaits[name]["ipopt"] = run(name, "ipopt", args.scheme, args.save, robot)
    per_iteration = seconds_per_iteration(robot, args.scheme)
    print(json.dumps({"scheme": args.scheme, "gaits": gaits, "seconds_per_iteration": per_iteration}))


if __name__ == "__main__":
    main()
