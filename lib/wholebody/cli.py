"""The ``wholebody`` command line.

    wholebody figures [--only NAME] [--list] [--out DIR] [--save-notebooks]
    wholebody plan ROBOT --scene NAME [--out FILE] [--method scp|ipopt|slsqp] [--max-iterations K]
                                     (--gait NAME is the same as --scene NAME)
    wholebody show TRAJECTORY.npz [--html FILE] [--gait NAME --cycles K] [--slow S]
    wholebody replay TRAJECTORY.npz [--gait NAME --cycles K] [--controller qp|pd] [--html FILE] [--slow S]
    wholebody sweep SPEC.toml --out DIR [--scheduler ADDRESS | --workers K]
    wholebody sweep --scenes
    wholebody homework list | release [NAMES] [--out DIR] | check-lab [NAME]
    wholebody homework grade DIR [--assignment NAME] [--out CSV]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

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
    if args.check:
        import tempfile

        with tempfile.TemporaryDirectory(prefix="wholebody-check-") as scratch:
            status = _run_figures(selected, Path(scratch), save=False)
            if status:
                return status
            return _report_differences(figures.compare_outputs(selected, Path(scratch), paths.figures_dir()))
    out = Path(args.out).resolve() if args.out else paths.figures_dir()
    return _run_figures(selected, out, args.save_notebooks)


def _report_differences(rows) -> int:
    from . import figures

    print(f"\nregenerated against committed (same: at most {100 * figures.PIXEL_FRACTION:g} % of pixels "
          f"moved by more than {figures.PIXEL_DIFFERENCE}, plans within {figures.PLAN_DIFFERENCE:g}):")
    for row in rows:
        print(f"  {'same   ' if row.same else 'DIFFERS'}  {row.name:32s} {row.detail}")
    differ = [row.name for row in rows if not row.same]
    print(f"{len(rows) - len(differ)} of {len(rows)} outputs the same"
          + (f"; differ: {', '.join(differ)}" if differ else ""))
    return 1 if differ else 0


def _run_figures(selected, out: Path, save: bool) -> int:
    from . import figures

    out.mkdir(parents=True, exist_ok=True)
    for i, nb in enumerate(selected, 1):
        print(f"[{i}/{len(selected)}] running notebooks/{nb.notebook} ...", flush=True)
        started = time.time()
        seconds = figures.run_notebook(nb, out, save_notebook=save, progress=True)
        for name in nb.outputs:
            path = out / name
            if not path.is_file() or path.stat().st_mtime < started:
                print(f"error: notebooks/{nb.notebook} did not write {path}", file=sys.stderr)
                return 1
            print(f"      wrote {path} ({path.stat().st_size / 1024:.0f} KB)")
        print(f"      done in {seconds:.1f} s", flush=True)
    return 0


PLANNERS = {"littledog": ("wholebody.scenarios.littledog_gaits",),
            "atlas": ("wholebody.scenarios.atlas_running", "wholebody.scenarios.atlas_door",
                      "wholebody.scenarios.atlas_monkey_bars", "wholebody.scenarios.atlas_salmon_ladder")}


def _modules(robot: str) -> list:
    import importlib

    if robot not in PLANNERS:
        raise WholeBodyError(f"no planner for robot {robot!r}; robots: {sorted(PLANNERS)}")
    return [importlib.import_module(name) for name in PLANNERS[robot]]


def _planner(robot: str, scene: str | None = None):
    """The scenario module of a robot (its first), or the one that has ``scene``."""
    modules = _modules(robot)
    if scene is None:
        return modules[0]
    for module in modules:
        if scene in _module_scenes(module):
            return module
    raise WholeBodyError(f"unknown scene {scene!r} for {robot}; scenes: {_scenes(robot)}")


def _module_scenes(module) -> list[str]:
    return list(getattr(module, "SCENES", None) or module.GAITS)


def _scenes(robot: str) -> list[str]:
    """A robot's scenes (LittleDog's gaits, Atlas's scenes)."""
    return [scene for module in _modules(robot) for scene in _module_scenes(module)]


def _gait_list() -> str:
    """Every robot's scenes, for --help."""
    return "; ".join(f"{robot}: {', '.join(_scenes(robot))}" for robot in PLANNERS)


def _plan(args) -> int:
    from . import trajopt

    if args.max_iterations is not None and args.max_iterations < 0:
        raise WholeBodyError(f"--max-iterations must be >= 0, got {args.max_iterations}")
    scenario = _planner(args.robot, args.scene)
    method = args.method or getattr(scenario, "METHOD", "scp")
    options = {} if args.max_iterations is None else {"max_iterations": args.max_iterations}
    if hasattr(scenario, "plan_trajectory"):    # several problems, one motion (the monkey bars)
        return _plan_motion(args, scenario, method, options)
    if hasattr(scenario, "plan_scene"):         # a scene solved in stages (the doorway)
        print(f"planning {args.robot} {args.scene} in stages, method {method}", flush=True)
        tr, result = scenario.plan_scene(args.scene, method, report=print, **options)
    else:
        tr, x0 = scenario.build(args.scene)
        print(f"planning {args.robot} {args.scene}: {tr.N} knots, {tr.n} variables, method {method}",
              flush=True)
        result = trajopt.solve(tr, x0, method=method, verbose=True, progress=False, **options)
    traj = tr.trajectory(result.x)
    traj.status = result.status()
    out = Path(args.out)
    traj.save(out)
    if result.interrupted:
        print(f"\ninterrupted: wrote the last accepted iterate ({result.iterations} iterations, "
              f"{result.status()}) to {out}", file=sys.stderr)
        return 130
    print(f"\n{result.status()}: {result.iterations} iterations, {result.time_s:.1f} s, "
          f"cost {result.cost:.6g} ("
          + ", ".join(f"{k} {v:.4g}" for k, v in result.cost_terms.items()) + ")")
    if result.message != "converged":
        print(f"solver: {result.message}")
    print("\nconstraint set violation (transcription units, tolerance 1e-6):")
    for name, value in result.violation.items():
        print(f"  {name:32s} {value:9.2e}{'' if value <= 1e-6 else '  VIOLATED'}")
    _print_certificate(scenario.certificate(tr, traj, args.scene))
    print(f"\nwrote {out}")
    return 0 if result.success else 1


def _plan_motion(args, scenario, method: str, options: dict) -> int:
    """A scene planned as several problems (each stage reported as it ends) and saved as one
    stitched motion."""
    print(f"planning {args.robot} {args.scene} in stages, method {method}", flush=True)
    traj, success, report = scenario.plan_trajectory(args.scene, method, report=print, **options)
    out = Path(args.out)
    traj.save(out)
    _print_certificate(report)
    print(f"\n{'every stage converged' if success else 'a stage did not converge'}; wrote {out}")
    return 0 if success else 1


def _print_certificate(report) -> None:
    from .verify import RESIDUAL_MEANING

    print("\nplan certificate (recomputed from the saved trajectory):\n" + report.table())
    row = report.row("inverse dynamics floating-base residual")
    verdict = ("within" if row.passed else "ABOVE") + f" the threshold of {row.threshold:g} m g"
    print(f"\nfloating-base residual {row.value:.2e} m g, {verdict}: " + RESIDUAL_MEANING + ".")


def _load_played(args):
    """The plan of ``args.trajectory``, its robot, and the motion to play: ``args.cycles``
    strides of ``args.gait``, or the plan itself."""
    from .robot import load_robot
    from .trajectory import Trajectory

    if args.slow <= 0:
        raise WholeBodyError(f"--slow must be > 0 (1 is real time, 4 four times slower), got {args.slow}")
    if args.cycles < 1:
        raise WholeBodyError(f"--cycles must be >= 1, got {args.cycles}")
    traj = Trajectory.load(args.trajectory)
    robot = load_robot(traj.robot)
    traj.check_robot(robot)
    played = traj
    if args.gait is not None:
        played = _planner(traj.robot).stride_cycles(traj, args.gait, args.cycles)
    elif args.cycles > 1:
        raise WholeBodyError("--cycles needs --gait (how the plan repeats: mirrored half strides or strides)")
    return traj, robot, played


def _replay(args) -> int:
    from .replay import simulate
    from .viz.meshcat_view import write_animation

    traj, robot, played = _load_played(args)
    period = (played.t[-1] - played.t[0]) / args.cycles
    print(f"replaying {played.t[-1] - played.t[0]:.3f} s of {traj.robot} in DART "
          f"({args.controller} controller, 1 kHz)", flush=True)
    result = simulate(robot, played, args.controller, period=period)
    print(result.summary())
    out = Path(args.html) if args.html else Path(args.trajectory).with_suffix(".replay.html")
    write_animation(robot, result.trajectory(), out, slow=args.slow, ghost=played)
    print(f"wrote {out} ({out.stat().st_size / 1e6:.1f} MB): the simulation, "
          f"with the plan as an orange ghost")
    return 1 if result.stopped else 0


def _show(args) -> int:
    from .verify import verify_trajectory
    from .viz.meshcat_view import write_animation

    traj, robot, played = _load_played(args)
    if traj.status:
        print(f"plan status: {traj.status}")
    _print_certificate(verify_trajectory(robot, traj))
    out = Path(args.html) if args.html else Path(args.trajectory).with_suffix(".html")
    write_animation(robot, played, out, slow=args.slow)
    print(f"wrote {out} ({out.stat().st_size / 1e6:.1f} MB): {played.num_knots} knots over "
          f"{played.t[-1] - played.t[0]:.3f} s of {traj.robot}, played {args.slow:g}x slower than real time")
    return 0


def _sweep_scenes() -> str:
    from . import sweep

    lines = []
    for scene in sweep.SCENES.values():
        lines.append(f"{scene.name}: {scene.about}")
        for p in scene.parameters:
            choices = f" (one of {', '.join(p.choices)})" if p.choices else ""
            lines.append(f"    {p.name:15s} {p.kind.__name__:5s} default {p.default!s:13s} "
                         f"{p.about}{choices}")
    return "\n".join(lines)


def _sweep(args) -> int:
    from . import sweep

    if args.scenes:
        print(_sweep_scenes())
        return 0
    if args.spec is None or args.out is None:
        raise WholeBodyError("wholebody sweep needs a SPEC file and --out DIR (or --scenes to list "
                             "the scenes)")
    spec = sweep.Sweep.load(args.spec)
    try:
        result = sweep.run(spec, args.out, scheduler=args.scheduler, workers=args.workers)
    except KeyboardInterrupt:
        kept = len(list((Path(args.out) / "records").glob("*.json")))
        print(f"\ninterrupted: {kept} records kept in {args.out}; the same command resumes the sweep",
              file=sys.stderr)
        return 130
    frame = result.table
    print(f"{len(frame)} plans: {len(result.ran)} planned now, {len(result.skipped)} already in "
          f"{result.folder}; "
          f"{int(frame['converged'].sum())} converged, {int((frame['status'] == 'failed').sum())} failed")
    print(f"wrote {result.table_path}")
    return 0 if bool(frame["converged"].all()) else 1


def _homework_parser(sub) -> None:
    hw = sub.add_parser("homework", help="classroom assignments: list, release, grade (nbgrader), check-lab",
                        description="Assignments with autograders (homework/README.md). 'release' writes the "
                                    "student versions; 'grade DIR' autogrades the notebooks in DIR "
                                    "(DIR/STUDENT.ipynb or DIR/STUDENT/NOTEBOOK.ipynb) into a CSV grade "
                                    "table; "
                                    "'check-lab' runs a released assignment's visible checks in a headless "
                                    "JupyterLab server.")
    actions = hw.add_subparsers(dest="action", required=True)
    listing = actions.add_parser("list", help="the assignments, their questions and points")
    listing.set_defaults(run=_homework_list)
    rel = actions.add_parser("release", help="generate the student versions")
    rel.add_argument("names", nargs="*", help="assignments (default: all)")
    rel.add_argument("--out", metavar="DIR", help="where to write them (default homework/release)")
    rel.set_defaults(run=_homework_release)
    grd = actions.add_parser("grade", help="autograde a folder of submitted notebooks")
    grd.add_argument("folder", help="the submissions: DIR/STUDENT.ipynb or DIR/STUDENT/NOTEBOOK.ipynb")
    grd.add_argument("--assignment", help="the assignment (default: the one the notebooks' cells belong to)")
    grd.add_argument("--out", metavar="CSV", help="the grade table (default FOLDER/grades.csv)")
    grd.add_argument("--timeout", type=float, default=600.0, help="seconds per cell (default 600)")
    grd.set_defaults(run=_homework_grade)
    lab = actions.add_parser("check-lab", help="run a released assignment's visible checks in JupyterLab")
    lab.add_argument("name", nargs="?", default="01_centroidal_momentum", help="the assignment")
    lab.set_defaults(run=_homework_check_lab)


def _homework_list(args) -> int:
    from . import homework

    for item in homework.assignments().values():
        questions = ", ".join(f"{q} ({p:g})" for q, p in item.points.items())
        print(f"{item.name}: {item.max_total:g} points: {questions}")
    return 0


def _homework_release(args) -> int:
    from . import homework

    for path in homework.release(args.out, args.names):
        print(f"wrote {path}")
    return 0


def _homework_grade(args) -> int:
    from . import homework

    out = Path(args.out) if args.out else Path(args.folder) / "grades.csv"
    table = homework.grade(args.folder, args.assignment, out, timeout=args.timeout,
                           progress=lambda student: print(f"grading {student}", file=sys.stderr, flush=True))
    for row in table.rows:
        print(f"{row.student:20s} {row.total:5g} / {table.max_total:g}"
              + (f"  error: {row.error}" if row.error else ""))
    print(f"{table.assignment}: {len(table.rows)} submissions; wrote {out}")
    return 0


def _homework_check_lab(args) -> int:
    from .homework import lab

    report = lab.check_in_lab(args.name)
    print(report.summary())
    return 0 if report.passed else 1


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="wholebody", description="Whole-body motion planning "
                                     "with centroidal dynamics and full kinematics.")
    sub = parser.add_subparsers(dest="command", required=True)
    fig = sub.add_parser("figures", help="regenerate the figures by executing their notebooks")
    fig.add_argument("--only", metavar="NAME", help="one notebook (see --list) or one output file")
    fig.add_argument("--list", action="store_true", help="list the notebooks and the files they write")
    fig.add_argument("--out", metavar="DIR", help="write the figures here instead of figures/")
    fig.add_argument("--check", action="store_true",
                     help="regenerate into a scratch folder and compare each output with the committed one")
    fig.add_argument("--save-notebooks", action="store_true",
                     help="store the executed notebooks, with outputs, back into notebooks/")
    fig.set_defaults(run=_figures)
    from .trajopt.solvers import SOLVERS

    plan = sub.add_parser("plan", help="plan a scene or gait; prints the iteration log and the certificate",
                          description=f"Plan a scene. Scenes: {_gait_list()}. Ctrl-C stops the solve and "
                                      f"saves the last accepted iterate, marked not converged (exit 130).")
    plan.add_argument("robot", help=f"robot with scenes ({', '.join(sorted(PLANNERS))})")
    plan.add_argument("--scene", "--gait", dest="scene", required=True,
                      help=f"scene or gait name ({_gait_list()})")
    plan.add_argument("--out", default="plan.npz", help="trajectory file to write (default plan.npz)")
    plan.add_argument("--method", choices=list(SOLVERS),
                      help="solver (default: scp): "
                           + "; ".join(f"{s.name}: {s.about}" for s in SOLVERS.values()))
    plan.add_argument("--max-iterations", type=int,
                      help="solver iteration limit >= 0 (default: the solver's)")
    plan.set_defaults(run=_plan)
    show = sub.add_parser("show", help="print a plan's certificate and write it as a meshcat HTML animation")
    show.add_argument("trajectory", help="a .npz file written by Trajectory.save")
    show.add_argument("--html", metavar="FILE", help="output page (default: next to the .npz)")
    show.add_argument("--gait", help=f"the plan's gait, to play full strides ({_gait_list()})")
    show.add_argument("--cycles", type=int, default=1, help="strides to play (with --gait; default 1)")
    show.add_argument("--slow", type=float, default=1.0, help="slow-motion factor (default 1: real time)")
    show.set_defaults(run=_show)
    from .replay import CONTROLLERS

    rep = sub.add_parser("replay", help="simulate a plan in DART under a tracking controller; prints the "
                                        "tracking errors and writes a meshcat HTML with the plan as a ghost",
                         description="Exit status 1 when the simulated robot fell.")
    rep.add_argument("trajectory", help="a .npz file written by Trajectory.save")
    rep.add_argument("--gait", help=f"the plan's gait, to replay full strides ({_gait_list()})")
    rep.add_argument("--cycles", type=int, default=1, help="strides to replay (with --gait; default 1)")
    rep.add_argument("--controller", choices=CONTROLLERS, default="qp",
                     help="qp: whole-body QP (default); pd: joint PD plus inverse-dynamics feedforward")
    rep.add_argument("--html", metavar="FILE", help="output page (default: next to the .npz)")
    rep.add_argument("--slow", type=float, default=1.0, help="slow-motion factor (default 1: real time)")
    rep.set_defaults(run=_replay)
    swp = sub.add_parser("sweep", help="plan a grid of parameters on Dask, one task per plan, resumable",
                         description="Plan every parameter set of a sweep spec (TOML or JSON: scene, grid, "
                                     "points, fixed) on a Dask cluster: a local one sized to the machine, "
                                     "or the scheduler at --scheduler. Records and plans go to --out; "
                                     "running again with the same --out skips the plans already there. "
                                     "Exit status 1 when a plan did not converge. Schema: docs/sweeps.md.")
    swp.add_argument("spec", nargs="?", help="the sweep spec file (.toml or .json)")
    swp.add_argument("--out", metavar="DIR", help="the sweep's output folder")
    swp.add_argument("--scheduler", metavar="ADDRESS",
                     help="a running Dask scheduler (default: a local cluster)")
    swp.add_argument("--workers", type=int, help="the local cluster's worker processes (default: the cores)")
    swp.add_argument("--scenes", action="store_true", help="list the sweep scenes and their parameters")
    swp.set_defaults(run=_sweep)
    _homework_parser(sub)
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except WholeBodyError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
