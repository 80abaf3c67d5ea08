"""How physical the committed plans are between their knots: each figure's plan
(``figures/*.npz``) certified by its registered scene (``scenes.of_plan(plan).certificate``),
the rows of the certificate's second part (:mod:`wholebody.physical`) with the first part's
verdict and the joint torques over their limits.

    python benchmarks/physics.py [--save]     # --save: benchmarks/results/physics.json
"""

from __future__ import annotations

import argparse
import sys
import time

from machine import save, where

import wholebody  # noqa: F401  (pins the kernels before numpy's first use)
from wholebody import paths, scenes
from wholebody.trajectory import Trajectory


def one(path) -> dict:
    plan = Trajectory.load(path)
    scene = scenes.of_plan(plan)
    if scene is None:
        raise SystemExit(f"{path.name}: a plan of {plan.robot} {plan.scene.name!r}, which is not registered")
    started = time.perf_counter()
    report = scene.certificate(plan)
    torque = next((r for r in report.rows if r.name == "joint torque / effort limit"), None)
    row = {"plan": path.name, "robot": plan.robot, "scene": plan.scene.name, "knots": plan.num_knots,
           "solves_its_problem": report.passed, "failed": report.failed(), "physical": report.physical,
           "torque_ratio": None if torque is None else torque.value,
           "rows": [{"name": r.name, "value": r.value, "units": r.units, "threshold": r.threshold,
                     "passed": r.passed, "note": r.note} for r in report.physics],
           "seconds": time.perf_counter() - started, "machine": where()}
    print(f"{path.name:26s} solves its problem {report.passed!s:5s} physical {report.physical!s:5s} "
          f"({', '.join(report.unphysical()) or 'every row within'})", flush=True)
    return row


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--save", action="store_true", help="write benchmarks/results/physics.json")
    args = parser.parse_args()
    rows = [one(path) for path in sorted((paths.SOURCE_ROOT / "figures").glob("*.npz"))]
    if args.save:
        print(f"wrote {save('physics', {'rows': rows})}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
