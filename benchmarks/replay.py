"""Replay of the four LittleDog gaits in DART: how far the simulated robot stays from its
plan over three strides, under the whole-body QP controller and under the joint-PD baseline,
and what happens at the first touchdown of the gaits that fall.

    python benchmarks/replay.py [--gait NAME] [--cycles K]

It replays the plans that notebook 04 saved (``figures/04_*.npz``). The last line is one JSON
object: {"gaits": {NAME: {CONTROLLER: {"simulated_s", "reference_s", "stopped",
"position_error_m", "orientation_error_deg", "ms_per_step"}}}, "touchdown": {...}}, the
errors being the largest over all cycles that ran. "touchdown" is the running trot at 1 ms
after its first touchdown: the QP's solution with every task, and with the COM task alone
(forces [N], COM acceleration against its target [m/s²], base angular acceleration [rad/s²]).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import wholebody
from wholebody import replay
from wholebody.paths import committed_figures_dir
from wholebody.scenarios import littledog_gaits as G
from wholebody.trajectory import Trajectory


def measure(robot, gait: str, cycles: int) -> dict:
    plan = Trajectory.load(committed_figures_dir() / f"04_{gait}.npz")
    reference = G.stride_cycles(plan, gait, cycles)
    span = reference.t[-1] - reference.t[0]
    out = {}
    for controller in replay.CONTROLLERS:
        started = time.perf_counter()
        result = replay.simulate(robot, reference, controller, period=span / cycles)
        seconds = time.perf_counter() - started
        position, orientation = result.cycle_errors()[-1]
        out[controller] = {"simulated_s": round(float(result.t[-1] - result.t[0]), 4),
                           "reference_s": round(float(span), 4), "stopped": result.stopped,
                           "position_error_m": round(position, 4),
                           "orientation_error_deg": round(orientation, 2),
                           "ms_per_step": round(1e3 * seconds / result.t.size, 3)}
        print(f"{gait:14s} {controller:3s} {result.t[-1] - result.t[0]:6.3f} of {span:.3f} s  "
              f"base {100 * position:6.2f} cm {orientation:6.1f} deg  "
              f"{out[controller]['ms_per_step']:.2f} ms/step"
              + (f"  {result.stopped}" if result.stopped else ""), flush=True)
    return out


def touchdown(robot) -> dict:
    """The QP at the running trot's first touchdown: every task, then the COM task alone."""
    plan = Trajectory.load(committed_figures_dir() / "04_running_trot.npz")
    first = min(int(np.argmax(flags)) for flags in plan.stance.values() if flags.any())
    t = float(plan.t[first]) + 1e-3
    run = replay.simulate(robot, plan, duration=t)
    out = {"t_s": round(t, 4)}
    com_alone = {"orientation": 0.0, "swing": 0.0, "joints": 0.0}
    for label, weights in (("every task", {}), ("COM task alone", com_alone)):
        gains = replay.Gains()
        gains.weights.update(weights)
        chosen = replay.solve_once(robot, plan, t, run.q[-1], run.v[-1], gains)
        out["com_error_m"] = chosen["com_error"].round(4).tolist()
        out["com_velocity_error"] = chosen["com_rate_error"].round(3).tolist()
        out[label] = {"forces_N": chosen["forces"].round(2).tolist(),
                      "com_acceleration": chosen["com_acceleration"].round(2).tolist(),
                      "com_target": chosen["com_target"].round(2).tolist(),
                      "base_angular_acceleration": round(chosen["base_angular_acceleration"], 1)}
        print(f"touchdown t = {t:.4f} s, {label}: forces {out[label]['forces_N']} N, COM acceleration "
              f"{out[label]['com_acceleration']} for target {out[label]['com_target']} m/s2, "
              f"base angular acceleration {out[label]['base_angular_acceleration']} rad/s2")
    print(f"touchdown: simulated COM - planned {out['com_error_m']} m, "
          f"velocity {out['com_velocity_error']} m/s")
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--gait", choices=list(G.GAITS), help="one gait (default: all four)")
    parser.add_argument("--cycles", type=int, default=3, help="strides to replay (default 3)")
    args = parser.parse_args()
    robot = wholebody.load_robot("littledog")
    gaits = [args.gait] if args.gait else list(G.GAITS)
    report = {"gaits": {gait: measure(robot, gait, args.cycles) for gait in gaits},
              "touchdown": touchdown(robot)}
    print(json.dumps(report))


if __name__ == "__main__":
    main()
