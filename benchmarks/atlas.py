"""Atlas scenes (Fig. 3, Fig. 4, Fig. 5): solve time, iterations, violation, cost, flight, residual
and the closest collision pair; the running half stride by SCP and by IPOPT from the same
initial guess, side by side; the doorway by the continuation (``atlas_door.solve``, every
stage's time and iterations added up; the periodic stride it starts from is not counted) of
SCP and of IPOPT, each from the same stride, a line per solve as it ends; the monkey bars
stage by stage (``atlas_monkey_bars.plan_stage``: the paper's problem, then within the
joint-torque limits; SCP only), each stage a scene row, the landing with its complementarity
figures, and the landing with the original's schedule beside it.

    python benchmarks/atlas.py [--scene running|door|monkey_bars|monkey_bars_landing|salmon_ladder]
                               [--method scp|ipopt] [--knots N [N ...]] [--between K]
                               [--fidelity] [--acceleration-limit A] [--base-acceleration-limit B]
                               [--effort-acceleration] [--joint-acceleration W]
                               [--acceleration-energy W] [--resample] [--torques] [--save DIR]

The last line is one JSON object: {"scenes": {NAME: {"converged", "solve_s", "iterations",
"max_violation", "cost", "flight_knots", "base_residual_mg", "min_distance_m",
"certificate_passed", "method", "ipopt": {the same keys}}}}: the top-level figures are the
scene's solver's (SCP, ``atlas_running.METHOD``), ``ipopt`` holds IPOPT's from the same guess.
``--knots 20 40`` plans the running scene at both N (rows "running" and "running_N40"), each
from its kinematic guess, or with ``--resample`` N = 40 from the N = 20 plan. The fidelity
check, the floating-base residual at N = 40 below the one at N = 20, holds with the scene's
fidelity options, every acceleration bounded (``atlas_running.FIDELITY``,
docs/scenes/atlas_running.md), and with ``--torques`` each plan is solved again within the
joint-torque limits (``atlas_running.within_torque_limits``: within TORQUE_FRACTION of them,
the floating-base residual held), so that its whole certificate passes:

    python benchmarks/atlas.py --method scp --knots 20 40 --between 0 --fidelity --resample --torques

``min_distance_m`` is the closest pair of the scene's collision models over the knots (and the
interpolated configurations when the scene has them); ``base_residual_mg`` the plan
certificate's whole-body floating-base residual.
There is no published time to compare with: the paper gives none, and no open peer plans
these scenes.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
from plan_record import plan_record, print_record

import wholebody
from wholebody import scenes, trajopt
from wholebody.scenarios import atlas_door as AD
from wholebody.scenarios import atlas_monkey_bars as MB
from wholebody.scenarios import atlas_running as AR
from wholebody.scenarios import atlas_salmon_ladder as SL
from wholebody.trajopt import complementarity as C
from wholebody.trajopt.solvers import SOLVERS
from wholebody.trajopt.torques import WITHIN_LIMITS


def closest_pair(tr, x) -> float:
    """The smallest pair distance [m] of the problem's collision sets, at the configurations
    each set acts on."""
    q = tr.layout.get(x, "q")
    closest = np.inf
    for cset in tr.sets:
        model = getattr(getattr(cset, "judged", None), "model", None)
        if model is None:
            continue
        qs = cset.configurations(q).reshape(-1, q.shape[1])
        closest = min(closest, min(model.min_distance(qk) for qk in qs))
    return float(closest)


def run(scene: AR.Running, method: str, robot, save: Path | None, ipopt_iterations: int,
        start=None, torques: bool = False) -> tuple[dict, object, np.ndarray]:
    """The running scene by ``method``: with ``start`` = (source transcription, its plan, its
    Running), from that plan resampled (``resampled_guess``); otherwise from its kinematic
    guess, and with ``acceleration_energy`` from the plan of the scene without it (from the
    guess, SCP stalled: 179 iterations, 3.9e-3 off), both solves counted. With ``torques``, the
    converged plan is solved again within the joint-torque limits (``within_torque_limits``),
    and the record is that plan's, every solve counted. Returns (record, transcription, the
    plan before the torques' solves)."""
    limit = _iteration_limit(method, ipopt_iterations)
    before = []
    if start is not None:
        tr = AR.problem(scene, robot)
        x0 = AR.resampled_guess(tr, scene, *start)
        began = f"N = {start[2].num_knots} plan resampled"
    elif scene.acceleration_energy > 0:
        plain, x0 = AR.build(replace(scene, acceleration_energy=0.0), robot)
        before.append(trajopt.solve(plain, x0, method=method, progress=False, max_iterations=limit))
        tr, x0 = AR.problem(scene, robot), before[0].x
        began = (f"the plan without acceleration_energy ({before[0].iterations} it, "
                 f"{before[0].time_s:.1f} s, {before[0].status()})")
    else:
        tr, x0 = AR.build(scene, robot)
        began = "kinematic guess"
    result = trajopt.solve(tr, x0, method=method, progress=False, max_iterations=limit)
    plan_x, extra = result.x, {}
    if torques and result.converged:
        before.append(result)
        plain = AR.certificate(tr, tr.trajectory(result.x), scene)
        residual = plain.value("inverse dynamics floating-base residual")
        first = f"{result.iterations} it, {result.time_s:.1f} s, residual {residual:.3f} m g"
        log = AR.within_torque_limits(tr, result.x, method, max_iterations=limit)
        result, solves = log.result, log.results
        extra["torque_solves"] = [{"iterations": r.iterations, "solve_s": r.time_s, "status": r.status()}
                                  for r in solves]
        began += f"; then within the torque limits from its plan ({first})"
        before += solves[:-1]
    traj = tr.trajectory(result.x)
    report = AR.certificate(tr, traj, scene)
    if save is not None:
        traj.save(save / f"running_N{scene.num_knots}_{method}.npz")
    out = plan_record(robot, method, result, traj, report, min_distance_m=closest_pair(tr, result.x),
                      start=began, **extra)
    out["solve_s"] += sum(r.time_s for r in before)
    out["iterations"] += sum(r.iterations for r in before)
    print_record(f"running N={scene.num_knots}", out, result, report,
                 f"closest pair {out['min_distance_m']:.4f} m  (from {began})  ")
    return out, tr, plan_x


def _iteration_limit(method: str, ipopt_iterations: int) -> int:
    """A solve's iteration limit: ``ipopt_iterations`` for IPOPT, SCP's 300."""
    return ipopt_iterations if method == "ipopt" else 300


def run_door(door: AD.Doorway, robot, save: Path | None, methods=("scp", "ipopt"),
             ipopt_iterations: int = 2000) -> dict:
    """The doorway by the continuation (``atlas_door.solve``) of each of ``methods`` from the
    same periodic stride (SCP's, solved first, not timed): the first method's record, with the
    others' under their names."""
    stride, stride_result = AR.plan(door.run, robot)
    records = {}
    for method in methods:
        limit = _iteration_limit(method, ipopt_iterations)
        done = AD.solve(stride, stride_result.x, door, robot, method=method,
                        callback=lambda record: print("  " + record.line(), flush=True), max_iterations=limit)
        tr, result = done.problem, done.result
        traj = tr.trajectory(result.x)
        report = AD.certificate(tr, traj, door)
        if save is not None:
            traj.save(save / f"door_{method}.npz")
        lowest, _ = AD.head_under_beam(robot, traj, door)
        out = plan_record(robot, method, result, traj, report, min_distance_m=closest_pair(tr, result.x),
                          head_lowest_under_beam_m=lowest,
                          stages=[{"stage": AD.describe(d.notes["stage"], door),
                                   "momenta": d.notes["momenta"], "converged": d.result.converged,
                                   "seed_tolerance": d.notes["seed_tolerance"], "solve_s": d.result.time_s,
                                   "iterations": d.result.iterations} for d in done])
        out["solve_s"], out["iterations"] = done.time_s, done.iterations
        print_record("door", out, result, report, f"closest pair {out['min_distance_m']:.4f} m  "
                     f"head under the beam {lowest:.3f} m  ")
        records[method] = out
    first, *others = methods
    return records[first] | {m: records[m] for m in others}


def run_monkey_bars(names, robot, save: Path | None) -> dict:
    """Each stage of ``names`` planned by :func:`~wholebody.scenarios.atlas_monkey_bars.
    plan_stage` (and the landing also with its schedule): one record per stage, with the
    paper's problem's time and iterations apart (``paper_s``, ``paper_iterations``, the
    homotopy's for the landing) and, for the landing, the complementarity figures."""
    fp = MB.hanging(0, robot)
    rows = {}
    runs = [(name, name, False) for name in names]
    if "landing" in names:
        runs.append(("landing (scheduled, mode 3)", "landing", True))
    for label, name, scheduled in runs:
        plan = MB.plan_stage(name, fp, robot, scheduled=scheduled)
        traj, report = plan.trajectory(), plan.certificate()
        paper = [r.result for r in plan if r.name != WITHIN_LIMITS]
        extra = {"paper_s": sum(r.time_s for r in paper),
                 "paper_iterations": sum(r.iterations for r in paper),
                 "paper_converged": bool(paper[-1].success and paper[-1].converged)}
        if plan.problem.unscheduled:
            contacts = C.contact_report(plan.problem, plan.result.x)
            extra |= {"largest_product": contacts.largest_product,
                      "largest_sliding_product": contacts.largest_sliding_product,
                      "force_off_contact_mg": contacts.force_off_contact,
                      "contact_knots": {k: v.tolist() for k, v in contacts.contact.items()}}
        record = plan_record(robot, "scp", plan.result, traj, report, **extra)
        record["solve_s"], record["iterations"] = plan.time_s, plan.iterations
        print_record(label, record, plan.result, report,
                     f"(the paper's problem {extra['paper_s']:.1f} s, {extra['paper_iterations']} it)  ")
        if save is not None:
            traj.save(save / f"monkey_bars_{label.split(' (')[0].replace(' ', '_')}"
                              f"{'_scheduled' if scheduled else ''}.npz")
        rows[label] = record
    return rows


def run_salmon_ladder(robot, save: Path | None) -> dict:
    """The hop as the paper states it, re-solved within the model's limits with its
    floating-base residual held (docs/scenes/salmon_ladder.md)."""
    robot = SL.bar_robot(robot)
    plan = SL.plan(robot=robot)
    traj = plan.trajectory()
    report = SL.plan_certificate(traj)
    record = plan_record(robot, "scp", plan.result, traj, report,
                         torque_ratio=report.value("joint torque / effort limit"))
    print_record("salmon ladder hop", record, plan.result, report)
    if save is not None:
        traj.save(save / "salmon_ladder_hop.npz")
    return {"salmon_ladder": record}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", choices=scenes.names("atlas"), default="running")
    parser.add_argument("--method", choices=[m for m in SOLVERS if m != "slsqp"],
                        help="only this solver (default: both; SLSQP is for small problems)")
    parser.add_argument("--ipopt-iterations", type=int, default=2000, help="IPOPT's iteration limit")
    parser.add_argument("--knots", type=int, nargs="+", default=[AR.REFERENCE_KNOTS],
                        help="the running scene at each of these N (a row each: running, running_N40, ...)")
    parser.add_argument("--between", type=int,
                        help="collision configurations per interval (default: the scene's, "
                             f"running {AR.Running().between}, door {AD.Doorway().between})")
    parser.add_argument("--acceleration-limit", type=float, metavar="A",
                        help="the running scene's joints within A rad/s^2 (Running.acceleration_limit; "
                             "default: none, as the paper)")
    parser.add_argument("--base-acceleration-limit", type=float, metavar="B",
                        help="the running scene's floating base within B rad/s^2 and m/s^2 "
                             "(Running.base_acceleration_limit; default: none)")
    parser.add_argument("--effort-acceleration", action="store_const", const=True,
                        help="each joint's acceleration within its effort limit over its own inertia "
                             "(Running.effort_acceleration)")
    parser.add_argument("--fidelity", action="store_true",
                        help="the running scene with atlas_running.FIDELITY (its options as the flags above)")
    parser.add_argument("--joint-acceleration", type=float, metavar="W",
                        help="the running scene's joint-acceleration weight (Running.joint_acceleration)")
    parser.add_argument("--acceleration-energy", type=float, metavar="W",
                        help="weight of vdot^T diag(M) vdot (Running.acceleration_energy)")
    parser.add_argument("--resample", action="store_true",
                        help="each N after the first from the plan before it resampled "
                             "(atlas_running.resampled_guess), not from its kinematic guess")
    parser.add_argument("--torques", action="store_true",
                        help="each running plan solved again within the joint-torque limits "
                             "(atlas_running.within_torque_limits); its record is that plan's")
    parser.add_argument("--save", type=Path, metavar="DIR")
    args = parser.parse_args()
    if args.save:
        args.save.mkdir(parents=True, exist_ok=True)
    robot = wholebody.load_robot("atlas")
    if args.scene == "salmon_ladder":
        print(json.dumps({"scenes": run_salmon_ladder(robot, args.save)}))
        return
    if args.scene in ("monkey_bars", "monkey_bars_landing"):
        names = MB.STAGES if args.scene == "monkey_bars" else ("landing",)
        print(json.dumps({"scenes": run_monkey_bars(names, robot, args.save)}))
        return
    if args.scene == "door":
        door = AD.Doorway() if args.between is None else AD.Doorway(between=args.between)
        methods = (args.method,) if args.method else ("scp", "ipopt")
        record = run_door(door, robot, args.save, methods, args.ipopt_iterations)
        print(json.dumps({"scenes": {"door": record}}))
        return
    options = dict(AR.FIDELITY) if args.fidelity else {}    # then each flag given
    for name in ("acceleration_limit", "base_acceleration_limit", "effort_acceleration", "joint_acceleration",
                 "acceleration_energy", "between"):
        if getattr(args, name) is not None:
            options[name] = getattr(args, name)
    rows, start = {}, None
    for n in args.knots:
        scene = AR.Running(num_knots=n, **options)
        out, tr, x = run(scene, args.method or AR.METHOD, robot, args.save, args.ipopt_iterations, start,
                         args.torques)
        if args.method is None:
            other = "ipopt" if AR.METHOD == "scp" else "scp"
            out[other] = run(scene, other, robot, args.save, args.ipopt_iterations, start, args.torques)[0]
        rows[args.scene if n == AR.REFERENCE_KNOTS else f"{args.scene}_N{n}"] = out
        if args.resample and out["converged"]:
            start = (tr, x, scene)
    print(json.dumps({"scenes": rows}))


if __name__ == "__main__":
    main()
