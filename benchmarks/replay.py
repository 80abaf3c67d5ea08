"""Replay of the committed plans in DART: how far the simulated robot stays from its plan,
per cycle, under the whole-body QP controller and the joint-PD baseline (the four LittleDog
gaits over three strides), and under the QP with and without a base-position task and the
effort limits (the Atlas running stride, two half strides); and what happens at the first
touchdown of the running trot.

    python benchmarks/replay.py [--plan NAME] [--cycles K] [--save]   # --plan: one plan, others kept

It replays ``figures/04_*.npz`` and ``figures/05_atlas_running.npz``. Each row: the plan, the
controller and its settings, how long it stayed up of the reference's duration, why it
stopped, the base's largest position and orientation error up to the end of each cycle, the
COM's largest distance from the plan's, the largest joint error and the largest torque over
its effort limit. With ``--save`` the rows go to ``benchmarks/results/replay.json`` (the
table of ``docs/benchmarks.md``), in place of the saved rows of the same plan and settings.
The last line printed is "touchdown": the running trot at 1 ms after its first touchdown,
the QP's solution with every task and with the COM task alone (forces [N], COM acceleration
against its target [m/s²], base angular acceleration [rad/s²]).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
from machine import merge, where

import wholebody
from wholebody import replay
from wholebody.paths import committed_figures_dir
from wholebody.scenarios import atlas_running as R
from wholebody.scenarios import littledog_gaits as G
from wholebody.trajectory import Trajectory

ATLAS_PLAN = "05_atlas_running"
ATLAS_SETTINGS = ((0.0, True), (30.0, True), (30.0, False))     # (base-position weight, effort limits)
PLANS = [f"04_{gait}" for gait in G.GAITS] + [ATLAS_PLAN]


def runs(plan_name: str, cycles: int):
    """(robot, reference, cycles, [(controller, weights, effort limits)]) for one plan."""
    plan = Trajectory.load(committed_figures_dir() / f"{plan_name}.npz")
    robot = wholebody.load_robot(plan.robot)
    if plan_name == ATLAS_PLAN:       # the half stride and its mirror image: one stride
        return robot, R.stride_cycles(plan, None, 1), 2, [("qp", {"base": base}, limits)
                                                          for base, limits in ATLAS_SETTINGS]
    gait = plan_name.removeprefix("04_")
    return robot, G.stride_cycles(plan, gait, cycles), cycles, [(c, {}, True) for c in replay.CONTROLLERS]


def measure(plan_name: str, cycles: int) -> list[dict]:
    robot, reference, count, settings = runs(plan_name, cycles)
    span = float(reference.t[-1] - reference.t[0])
    rows = []
    for controller, weights, limits in settings:
        gains = replay.Gains()
        gains.weights.update(weights)
        started = time.perf_counter()
        result = replay.simulate(robot, reference, controller, period=span / count, gains=gains,
                                 effort_limits=limits)
        seconds = time.perf_counter() - started
        joint, error = result.largest_joint_error()
        ratio = result.largest_torque_ratio()
        rows.append({"plan": plan_name, "controller": controller, "base_weight": weights.get("base", 0.0),
                     "effort_limits": limits, "simulated_s": round(float(result.t[-1] - result.t[0]), 4),
                     "reference_s": round(span, 4), "stopped": result.stopped,
                     "cycles": [[round(p, 4), round(o, 2)] for p, o in result.cycle_errors()],
                     "com_error_m": round(float(result.com_error.max()), 4),
                     "joint_error_deg": round(float(np.degrees(error)), 1), "joint": joint,
                     "torque_ratio": None if ratio is None else round(ratio[1], 2),
                     "ms_per_step": round(1e3 * seconds / result.t.size, 3), "machine": where()})
        position, orientation = result.cycle_errors()[-1]
        print(f"{plan_name:20s} {controller:3s} base {rows[-1]['base_weight']:4.1f} "
              f"limits {'held' if limits else 'ignored':7s} {rows[-1]['simulated_s']:6.3f} of {span:.3f} s  "
              f"base {100 * position:6.2f} cm {orientation:6.1f} deg  "
              f"COM {100 * rows[-1]['com_error_m']:6.2f} cm  "
              f"joints {rows[-1]['joint_error_deg']:6.1f} deg  {rows[-1]['ms_per_step']:.2f} ms/step"
              + (f"  {result.stopped}" if result.stopped else ""), flush=True)
    return rows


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


def _setting(row: dict) -> tuple:
    """What a row measured: the plan, the controller and its settings."""
    return row["plan"], row["controller"], row["base_weight"], row["effort_limits"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--plan", choices=PLANS, help="one plan (default: all)")
    parser.add_argument("--cycles", type=int, default=3, help="LittleDog strides to replay (default 3)")
    parser.add_argument("--save", action="store_true",
                        help="merge the rows into benchmarks/results/replay.json")
    args = parser.parse_args()
    rows = [row for name in ([args.plan] if args.plan else PLANS) for row in measure(name, args.cycles)]
    if args.save:
        path = merge("replay", rows, _setting, lambda r: (PLANS.index(r["plan"]), r["controller"] != "qp",
                                                          r["base_weight"], not r["effort_limits"]))
        print(f"wrote {path}")
    print(json.dumps({"touchdown": touchdown(wholebody.load_robot("littledog"))}))


if __name__ == "__main__":
    main()
