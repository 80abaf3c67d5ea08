"""A sweep's speed-up: the same plans solved serially, one after another in this process,
and by ``wholebody.sweep`` on a LocalCluster of ``--workers`` single-threaded processes, side
by side in one run (the machines are noisy; compare within a run).

    python benchmarks/sweep.py [--plans 8] [--workers 2] [--gait walking_trot]

The plans are the gait at ``--plans`` speeds from 0.8 to 1.2 times its own. The last line is
one JSON object: {"plans", "workers", "cores", "serial_s", "sweep_s", "speedup",
"cluster_start_stop_s", "worker_plans_s", "serial_plan_s": [...], "sweep_plan_s": [...],
"converged_serial", "converged_sweep"}. ``sweep_s`` counts everything a user waits for:
starting the cluster, the plans, the table; ``worker_plans_s`` is the sum of the workers' plan
times, and ``cluster_start_stop_s`` a cluster started and stopped with no task.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time

import numpy as np

from wholebody import sweep
from wholebody.scenarios.littledog_gaits import GAITS


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plans", type=int, default=8)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--gait", default="walking_trot", choices=sorted(GAITS))
    args = parser.parse_args()
    speeds = [round(float(s), 4) for s in GAITS[args.gait].speed * np.linspace(0.8, 1.2, args.plans)]
    spec = sweep.Sweep("littledog", grid={"speed": speeds}, fixed={"gait": args.gait})

    started = time.perf_counter()
    serial = [sweep.run_task(t.index, t.id, t.scene, t.params)[0] for t in spec.tasks()]
    serial_s = time.perf_counter() - started
    print(f"serial: {len(serial)} plans in {serial_s:.1f} s", flush=True)

    started = time.perf_counter()
    with sweep.connect(workers=args.workers):
        pass
    cluster_s = time.perf_counter() - started       # starting and closing the cluster alone

    with tempfile.TemporaryDirectory(prefix="wholebody-sweep-bench-") as out:
        started = time.perf_counter()
        result = sweep.run(spec, out, workers=args.workers, progress=False)
        sweep_s = time.perf_counter() - started
    frame = result.table
    busy = float(frame["wall_s"].sum())
    print(f"sweep on {args.workers} workers: {len(frame)} plans in {sweep_s:.1f} s "
          f"(speed-up {serial_s / sweep_s:.2f}x on {sweep.machine_workers()} cores); the workers' plans "
          f"took {busy:.1f} s together (serial {sum(r['wall_s'] for r in serial):.1f} s), "
          f"{busy / args.workers:.1f} s each if evenly shared; the cluster alone starts and stops in "
          f"{cluster_s:.1f} s", flush=True)
    for record, (_, row) in zip(serial, frame.iterrows(), strict=True):
        print(f"  speed {row['speed']:.3f} m/s: serial {record['wall_s']:5.1f} s "
              f"({record['iterations']} it), "
              f"worker {row['wall_s']:5.1f} s ({row['iterations']} it), {row['status']}")
    print(json.dumps({"plans": len(frame), "workers": args.workers, "cores": sweep.machine_workers(),
                      "serial_s": serial_s, "sweep_s": sweep_s, "speedup": serial_s / sweep_s,
                      "cluster_start_stop_s": cluster_s, "worker_plans_s": busy,
                      "serial_plan_s": [r["wall_s"] for r in serial], "sweep_plan_s": list(frame["wall_s"]),
                      "converged_serial": sum(bool(r["converged"]) for r in serial),
                      "converged_sweep": int(frame["converged"].sum())}))


if __name__ == "__main__":
    main()
