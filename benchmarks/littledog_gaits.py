"""LittleDog gaits (Fig. 7) by sequential convex programming: solve time, iterations, final
violation, cost, flight phase, and the time per SCP iteration as N grows.

    python benchmarks/littledog_gaits.py [--gait NAME] [--scheme momentum|original] [--save DIR]

The last line is one JSON object:
{"gaits": {NAME: {"converged", "solve_s", "iterations", "max_violation", "cost", "flight_knots",
"base_residual_mg"}}, "seconds_per_iteration": {N: s}}. Reference on this machine class: pydrake 1.51
with SNOPT on the Underactuated course's notebook, walking_trot 6.6 s, running_trot 23.6 s,
rotary_gallop 111 s, bound fails.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import wholebody
from wholebody import kinematics as K
from wholebody.scenarios import littledog_gaits as G
from wholebody.trajopt.scp import SCP, _jacobian, _trust_scale, solve_scp
from wholebody.verify import verify_trajectory

ALL = ["walking_trot", "running_trot", "rotary_gallop", "bound"]


def flight_knots(robot, traj) -> int:
    """Knots at which every foot is above the ground (sphere bottom above z = 0)."""
    count = 0
    for q in traj.q:
        feet = K.contact_positions(robot, q, ["front_left", "front_right", "back_left", "back_right"])
        count += bool(np.all(feet[:, 2] - 0.0103 > 1e-6))
    return count


def run(name: str, scheme: str, save: Path | None, robot) -> dict:
    tr, x0 = G.build(name, robot, scheme=scheme)
    result = solve_scp(tr, x0)
    traj = tr.trajectory(result.x)
    report = verify_trajectory(robot, traj, mu=tr.mu, stance=tr.stance_table())
    if save is not None:
        traj.save(save / f"{name}.npz")
    out = {"converged": bool(result.success), "solve_s": result.time_s, "iterations": result.iterations,
           "max_violation": result.max_violation, "cost": result.cost,
           "flight_knots": flight_knots(robot, traj),
           "base_residual_mg": report.value("inverse dynamics floating-base residual")}
    print(f"{name:14s} converged {out['converged']!s:5s}  {out['solve_s']:6.1f} s  "
          f"{out['iterations']:4d} it  violation {out['max_violation']:.1e}  cost {out['cost']:.4g}  "
          f"flight knots {out['flight_knots']}  DART residual {out['base_residual_mg']:.2e} m g", flush=True)
    return out


def seconds_per_iteration(robot, scheme: str) -> dict:
    """Wall time of one SCP iteration (linearize + convex solve) on walking_trot stretched to
    N knots (the stance spans scaled with N)."""
    out = {}
    for factor in (1, 2, 4):
        tr, x0 = G.build(G.refine(G.GAITS["walking_trot"], factor), robot, scheme=scheme)
        n = tr.N
        scp = SCP(tr, x0)
        start = time.perf_counter()
        for _ in range(3):
            nl = tr.nonlinear(x0)
            scp.step(x0, nl[0], _jacobian(nl, tr.n), 0.2 * _trust_scale(tr), 10.0)
        out[n] = (time.perf_counter() - start) / 3
        print(f"N = {n:3d}: {tr.n} variables, {out[n]:.2f} s per SCP iteration", flush=True)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gait", choices=ALL)
    parser.add_argument("--scheme", default="momentum", choices=["momentum", "original"])
    parser.add_argument("--save", type=Path, metavar="DIR")
    args = parser.parse_args()
    if args.save:
        args.save.mkdir(parents=True, exist_ok=True)
    robot = wholebody.load_robot("littledog")
    gaits = {name: run(name, args.scheme, args.save, robot) for name in ([args.gait] if args.gait else ALL)}
    per_iteration = seconds_per_iteration(robot, args.scheme)
    print(json.dumps({"scheme": args.scheme, "gaits": gaits, "seconds_per_iteration": per_iteration}))


if __name__ == "__main__":
    main()
