"""The ``wholebody`` command line.

    wholebody figures [--only NAME] [--list] [--out DIR] [--save-notebooks]
    wholebody plan ROBOT --gait NAME [--out FILE] [--method scp|ipopt|slsqp] [--max-iterations K]
    wholebody show TRAJECTORY.npz [--html FILE]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from . import paths
from .errors import WholeBodyError


def _figures(args) -> int:
    from . import figures

    if args.list:
        for nb in figures.NOTEBOOKS:
            print(f"{nb.name:10s} notebooks/{nb.notebook}: {nb.about}")
            for out in nb.outputs:
                print(f"{'':10s}   {out}")
        return 0
    selected = figures.select(args.only)
    out = Path(args.out).resolve() if args.out else paths.figures_dir()
    out.mkdir(parents=True, exist_ok=True)
    for i, nb in enumerate(selected, 1):
        print(f"[{i}/{len(selected)}] running notebooks/{nb.notebook} ...", flush=True)
        started = time.time()
        seconds = figures.run_notebook(nb, out, save_notebook=args.save_notebooks)
        for name in nb.outputs:
            path = out / name
            if not path.is_file() or path.stat().st_mtime < started:
                print(f"error: notebooks/{nb.notebook} did not write {path}", file=sys.stderr)
                return 1
            print(f"      wrote {path} ({path.stat().st_size / 1024:.0f} KB)")
        print(f"      done in {seconds:.1f} s", flush=True)
    return 0


PLANNERS = {"littledog": "wholebody.scenarios.littledog_gaits"}


def _plan(args) -> int:
    import importlib

    from . import trajopt
    from .verify import verify_trajectory

    if args.robot not in PLANNERS:
        print(f"error: no gait planner for robot {args.robot!r}; robots: {sorted(PLANNERS)}",
              file=sys.stderr)
        return 2
    scenario = importlib.import_module(PLANNERS[args.robot])
    tr, x0 = scenario.build(args.gait)          # an unknown gait raises, naming the gaits
    print(f"planning {args.robot} {args.gait}: {tr.N} knots, {tr.n} variables, method {args.method}",
          flush=True)
    options = {} if args.max_iterations is None else {"max_iterations": args.max_iterations}
    result = trajopt.solve(tr, x0, method=args.method, verbose=True, **options)
    traj = tr.trajectory(result.x)
    out = Path(args.out)
    traj.save(out)
    print(f"\n{result.message}: {result.iterations} iterations, {result.time_s:.1f} s, "
          f"cost {result.cost:.6g} (" + ", ".join(f"{k} {v:.4g}" for k, v in result.cost_terms.items()) + ")")
    print("\nconstraint set violation (transcription units, tolerance 1e-6):")
    for name, value in result.violation.items():
        print(f"  {name:32s} {value:9.2e}{'' if value <= 1e-6 else '  VIOLATED'}")
    report = verify_trajectory(tr.robot, traj, mu=tr.mu, stance=tr.stance_table())
    print("\n" + report.table())
    print(f"\nwrote {out}")
    return 0 if result.success else 1


def _show(args) -> int:
    from .robot import load_robot
    from .trajectory import Trajectory
    from .viz.meshcat_view import Viewer

    traj = Trajectory.load(args.trajectory)
    robot = load_robot(traj.robot)
    traj.check_robot(robot)
    out = Path(args.html) if args.html else Path(args.trajectory).with_suffix(".html")
    with Viewer() as view:
        view.add_ground(size=(max(2.0, 2 * float(np.ptp(traj.q[:, 3]))) + 1.0, 2.0))
        view.add_robot(robot)
        view.animate(traj.q, traj.t - traj.t[0])
        view.save_html(out)
    print(f"wrote {out} ({out.stat().st_size / 1e6:.1f} MB): {traj.num_knots} knots over "
          f"{traj.t[-1] - traj.t[0]:.3f} s of {traj.robot}")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="wholebody", description="Whole-body motion planning "
                                     "with centroidal dynamics and full kinematics.")
    sub = parser.add_subparsers(dest="command", required=True)
    fig = sub.add_parser("figures", help="regenerate the figures by executing their notebooks")
    fig.add_argument("--only", metavar="NAME", help="one notebook (see --list) or one output file")
    fig.add_argument("--list", action="store_true", help="list the notebooks and the files they write")
    fig.add_argument("--out", metavar="DIR", help="write the figures here instead of figures/")
    fig.add_argument("--save-notebooks", action="store_true",
                     help="store the executed notebooks, with outputs, back into notebooks/")
    fig.set_defaults(run=_figures)
    plan = sub.add_parser("plan", help="plan a gait; prints the iteration log and the verification table")
    plan.add_argument("robot", help="robot with gait tables (littledog)")
    plan.add_argument("--gait", required=True, help="gait name, e.g. walking_trot")
    plan.add_argument("--out", default="plan.npz", help="trajectory file to write (default plan.npz)")
    plan.add_argument("--method", choices=["scp", "ipopt", "slsqp"], default="scp",
                      help="solver: scp (sequential convex programming, default), ipopt, "
                           "slsqp (small problems)")
    plan.add_argument("--max-iterations", type=int, help="solver iteration limit (default: the solver's)")
    plan.set_defaults(run=_plan)
    show = sub.add_parser("show", help="write a trajectory (.npz) as a static meshcat HTML animation")
    show.add_argument("trajectory", help="a .npz file written by Trajectory.save")
    show.add_argument("--html", metavar="FILE", help="output page (default: next to the .npz)")
    show.set_defaults(run=_show)
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except WholeBodyError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
