"""This tree against an earlier revision, on the same scenes, interleaved in one run: each scene
planned by each tree in turn (A B A B ...) with the command a user runs, ``wholebody plan ROBOT
--scene NAME``, every plan in a fresh process; the ratio of their median wall times, each side's
SCP iterations (summed over its solves, from the command's output) and the largest difference
between the two plans' joint trajectories (the same problems' solutions differ by little).

    python benchmarks/compare.py REV [--scene ROBOT/NAME ...] [--repeats 2] [--save]

With ``--save`` the rows go to ``benchmarks/results/compare.json`` in place of the saved rows of
the same revision and scene, each row naming its revision (the tree it was measured in is the
one of its day).

The revision is checked out into a scratch git worktree and planned with its own package
(``PYTHONPATH=<worktree>/lib``) by this environment's interpreter.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from machine import merge, where

ROOT = Path(__file__).resolve().parents[1]
ATLAS = ("atlas/running", "atlas/door", "atlas/monkey_bars", "atlas/salmon_ladder")

# the command, with SCP's iterations counted (solvers load solve_scp from its module by name)
_PLAN = """
import json, sys
from wholebody import cli
from wholebody.trajopt import scp
count, solve = [0], scp.solve_scp
def counted(*args, **kwargs):
    result = solve(*args, **kwargs)
    count[0] += result.iterations
    return result
scp.solve_scp = counted
code = cli.main(sys.argv[1:])
print(json.dumps({"iterations": count[0], "code": code}))
"""


def plan(lib: Path, scene: str, out: Path) -> dict:
    """Plan ``scene`` with the package in ``lib``: wall time, SCP iterations, the plan's q."""
    robot, name = scene.split("/")
    env = {**os.environ, "PYTHONPATH": str(lib)}
    start = time.perf_counter()
    command = [sys.executable, "-c", _PLAN, "plan", robot, "--scene", name, "--out", str(out)]
    run = subprocess.run(command, env=env, capture_output=True, text=True, cwd=out.parent)
    wall = time.perf_counter() - start
    if run.returncode:
        raise RuntimeError(f"{scene} in {lib.parent}: {run.stderr.strip().splitlines()[-1:]}")
    counted = json.loads(run.stdout.strip().splitlines()[-1])
    with np.load(out, allow_pickle=True) as saved:
        q = np.asarray(saved["q"])
    return {"wall_s": wall, "iterations": counted["iterations"], "q": q}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rev", help="the earlier revision (a commit, tag or branch)")
    parser.add_argument("--scene", nargs="+", default=list(ATLAS), metavar="ROBOT/NAME")
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--save", action="store_true", help="write benchmarks/results/compare.json")
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error(f"--repeats must be >= 1, got {args.repeats}")
    revision = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", args.rev], check=True,
                              capture_output=True, text=True).stdout.strip()
    rows = []
    with tempfile.TemporaryDirectory(prefix="wholebody-compare-") as scratch:
        tree = Path(scratch) / "old"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), args.rev],
                       check=True, capture_output=True)
        try:
            sides = {"this tree": ROOT / "lib", args.rev: tree / "lib"}
            for scene in args.scene:
                runs = {side: [] for side in sides}
                for _ in range(args.repeats):
                    for i, (side, lib) in enumerate(sides.items()):
                        runs[side].append(plan(lib, scene, Path(scratch) / f"plan{i}.npz"))
                new, old = (statistics.median(r["wall_s"] for r in runs[s]) for s in sides)
                a, b = (runs[s][-1] for s in sides)
                dq = float(np.max(np.abs(a["q"] - b["q"]))) if a["q"].shape == b["q"].shape else float("nan")
                rows.append({"revision": revision, "scene": scene, "new_s": new, "old_s": old,
                             "ratio": new / old, "new_iterations": a["iterations"],
                             "old_iterations": b["iterations"], "q_difference": dq, "repeats": args.repeats,
                             "machine": where()})
                print(f"{scene:24s} this tree {new:7.1f} s ({a['iterations']} it)  {args.rev} {old:7.1f} s "
                      f"({b['iterations']} it)  ratio {new / old:.2f}  plans differ by {dq:.1e} in q",
                      flush=True)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)],
                           capture_output=True)
    if args.save:
        print(f"wrote {merge('compare', rows, lambda r: (r['revision'], r['scene']))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
