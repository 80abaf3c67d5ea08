"""Every registered scene planned as ``wholebody plan`` plans it, one process per scene and
solver: knots, variables, constraints, solves, iterations, wall time of the whole plan (the
problem built, every stage solved, the certificate), peak memory, and what the certificate
says (the floating-base residual, the largest joint torque against its limit, the verdict).

    python benchmarks/scenes.py [--scene ROBOT/NAME ...] [--method scp ipopt] [--save]

With ``--save`` the rows go to ``benchmarks/results/scenes.json`` (merged by scene and solver
with the rows there), which ``./run bench --report`` turns into ``docs/benchmarks.md``. The
last line printed is the rows as JSON. IPOPT runs only where it is listed in IPOPT_SCENES.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

from machine import merge, where

# IPOPT side by side with SCP on the scenes where it finishes in practical time (it does not
# solve the doorway's last stage and is slower on every Atlas scene).
IPOPT_SCENES = ("littledog/walking_trot", "littledog/running_trot", "littledog/rotary_gallop",
                "littledog/bound", "atlas/running")


def one(robot: str, name: str, method: str) -> dict:
    """Plan one scene in this process and measure it."""
    import math
    import resource
    import time

    from wholebody import scenes

    started = time.perf_counter()
    planned = scenes.scene(robot, name).plan(method)
    wall = time.perf_counter() - started
    report, tr = planned.certificate, planned.problem
    row = {"robot": robot, "scene": name, "method": method, "wall_s": round(wall, 2),
           "solves": len(planned.solves), "iterations": planned.iterations,
           "solve_s": round(planned.time_s, 2), "feasible": bool(planned.success),
           "converged": bool(planned.success and planned.result.converged),
           "knots": int(planned.trajectory.num_knots),
           "residual_mg": report.value("inverse dynamics floating-base residual"),
           "certificate_passed": bool(report.passed), "failed_rows": report.failed(),
           "peak_memory_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)}
    if "joint torque / effort limit" in [r.name for r in report.rows]:
        row["torque_ratio"] = report.value("joint torque / effort limit")
    if tr is not None:
        x = planned.result.x
        a = tr.linear_constraints()[0]
        rows = len(tr.nonlinear(x)[0]) + a.shape[0] + sum(len(g) for g in tr.cones())
        row |= {"variables": int(tr.n), "constraints": int(rows)}
    row["cost"] = float(planned.result.cost) if math.isfinite(planned.result.cost) else None
    row["machine"] = where()
    return row


def main() -> None:
    from wholebody import scenes

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", nargs="+", metavar="ROBOT/NAME",
                        default=[f"{r}/{n}" for r, n in scenes.SCENES],
                        help="scenes to plan (default: every registered scene)")
    parser.add_argument("--method", nargs="+", default=["scp", "ipopt"], help="solvers (default: scp ipopt)")
    parser.add_argument("--save", action="store_true",
                        help="merge the rows into benchmarks/results/scenes.json")
    parser.add_argument("--one", nargs=3, metavar=("ROBOT", "NAME", "METHOD"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        print(json.dumps(one(*args.one)))
        return
    rows = []
    for key in args.scene:
        robot, name = key.split("/")
        for method in args.method:
            if method != "scp" and key not in IPOPT_SCENES:
                continue
            done = subprocess.run([sys.executable, __file__, "--one", robot, name, method],
                                  capture_output=True, text=True)
            if done.returncode != 0:
                print(f"{key} {method}: failed\n{done.stderr[-2000:]}", file=sys.stderr)
                continue
            row = json.loads(done.stdout.strip().splitlines()[-1])
            rows.append(row)
            print(f"{key:28s} {method:5s} {row['wall_s']:7.1f} s  {row['iterations']:5d} it  "
                  f"residual {row['residual_mg']:.3f} m g  certificate "
                  f"{'passed' if row['certificate_passed'] else 'failed: ' + ', '.join(row['failed_rows'])}",
                  flush=True)
    if args.save:
        order = {key: i for i, key in enumerate(scenes.SCENES)}
        path = merge("scenes", rows, lambda r: (r["robot"], r["scene"], r["method"]),
                     lambda r: (order.get((r["robot"], r["scene"]), len(order)), r["method"] != "scp"))
        print(f"wrote {path}", file=sys.stderr)
    print(json.dumps(rows))


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    main()
