"""The ``wholebody`` command line.

    wholebody plan ROBOT --scene NAME [--out FILE] [--method scp|ipopt|slsqp] [--max-iterations K]
    wholebody show PLAN.npz [--html FILE] [--cycles K] [--slow S]
    wholebody replay PLAN.npz [--cycles K] [--controller qp|pd] [--html FILE] [--slow S]
    wholebody figures [--only NAME] [--list] [--out DIR] [--check] [--save-notebooks]
    wholebody sweep SPEC.toml --out DIR [--scheduler ADDRESS | --workers K]
    wholebody sweep --scenes
    wholebody homework list | release [NAMES] [--out DIR] | check-lab [NAME]
    wholebody homework grade DIR [--assignment NAME] [--out CSV]
    wholebody --version

Every file a command will write is checked before it starts its work; Ctrl-C at any moment
ends a command with one line and exit status 130 (``plan`` then saves the last accepted
iterate, marked interrupted).
"""

from __future__ import annotations

import argparse
import importlib
import sys
import tempfile
import textwrap
import time
from pathlib import Path

from . import __version__, figures, paths, scenes
from .collision import world_from_descriptions
from .errors import WholeBodyError
from .replay import CONTROLLERS, simulate
from .trajectory import Trajectory, check_writable
from .trajopt.gait import repeated
from .trajopt.interrupt import stop_on_interrupt
from .trajopt.solvers import SOLVERS
from .verify import RESIDUAL_MEANING, verify_trajectory
from .viz.meshcat_view import write_animation

INTERRUPTED = 130       # the shell's status for a command ended by SIGINT


def _figures(args) -> int:
    if args.list:
        for nb in figures.NOTEBOOKS:
            print(f"{nb.name:8s} {Path(nb.notebook).stem:36s} {nb.about}")
            for out in nb.outputs:
                print(f"{'':8s}   {out}")
        return 0
    selected = figures.select(args.only)
    paths.notebooks_dir()           # a checkout is needed: say so before anything runs
    if args.check:
        given = {"--out": args.out, "--save-notebooks": args.save_notebooks}
        clash = [flag for flag, value in given.items() if value]
        if clash:
            raise WholeBodyError(f"figures --check regenerates into a scratch folder and compares: it "
                                 f"takes no {' or '.join(clash)}")
        with tempfile.TemporaryDirectory(prefix="wholebody-check-") as scratch:
            status = _run_figures(selected, Path(scratch), save=False, record=args.record)
            if status:
                return status
            return _report_differences(figures.compare_outputs(selected, Path(scratch),
                                                               paths.committed_figures_dir()))
    out = Path(args.out).resolve() if args.out else paths.figures_dir()
    return _run_figures(selected, out, args.save_notebooks, args.record)


def _report_differences(rows) -> int:
    print(f"\nregenerated against committed (same: at most {100 * figures.PIXEL_FRACTION:g} % of pixels "
          f"moved by more than {figures.PIXEL_DIFFERENCE}, plans within {figures.PLAN_DIFFERENCE:g}):")
    for row in rows:
        print(f"  {'same   ' if row.same else 'DIFFERS'}  {row.name:32s} {row.detail}")
    differ = [row.name for row in rows if not row.same]
    print(f"{len(rows) - len(differ)} of {len(rows)} outputs the same"
          + (f"; differ: {', '.join(differ)}" if differ else ""))
    return 1 if differ else 0


def _run_figures(selected, out: Path, save: bool, record: bool = False) -> int:
    if out.exists() and not out.is_dir():
        raise WholeBodyError(f"--out {out}: a file, not a directory")
    out.mkdir(parents=True, exist_ok=True)
    times = {}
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
        times[nb.name] = seconds
    if record:
        print(f"wrote {figures.record_times(times)}")
    return 0


# ------------------------------------------------------------------------------------ plan

def _plan(args) -> int:
    if args.max_iterations is not None and args.max_iterations < 0:
        raise WholeBodyError(f"--max-iterations must be >= 0, got {args.max_iterations}")
    scene = scenes.scene(args.robot, args.scene)
    parameters = _parameters(scene, args.parameters)
    out = check_writable(args.out)
    options = {} if args.max_iterations is None else {"max_iterations": args.max_iterations}
    method = args.method or scene.method
    with stop_on_interrupt():       # from here on a Ctrl-C ends the plan with its last accepted iterate
        print(f"planning {args.robot} {args.scene}: {scene.about}; method {method}", flush=True)
        planned = scene.plan(method, report=lambda line: print(line, flush=True), parameters=parameters,
                             progress="auto", **options)
        traj = planned.trajectory
        traj.save(out)
    if planned.interrupted:
        print(f"\ninterrupted: wrote the last accepted iterate ({planned.iterations} iterations, "
              f"{traj.status}) to {out}", file=sys.stderr)
        return INTERRUPTED
    result = planned.result
    print(f"\n{'every stage feasible' if planned.success else 'NOT FEASIBLE'}: {len(planned.solves)} "
          f"solve{'s' if len(planned.solves) != 1 else ''}, {planned.iterations} iterations, "
          f"{planned.time_s:.1f} s; the last: {result.status()}, cost {result.cost:.6g} ("
          + ", ".join(f"{k} {v:.4g}" for k, v in result.cost_terms.items()) + ")")
    if result.message != "converged":
        print(f"solver: {result.message}")
    if planned.problem is not None:
        print("\nconstraint set violation (transcription units, tolerance 1e-6):")
        for name, value in result.violation.items():
            print(f"  {name:32s} {value:9.2e}{'' if value <= 1e-6 else '  VIOLATED'}")
    _print_certificate(planned.certificate)
    print(f"\nwrote {out}")
    return 0 if planned.success else 1


def _parameters(scene, settings: list[str]) -> dict:
    """The scene's parameters of ``--set NAME=VALUE`` options, each checked."""
    values = {}
    for setting in settings:
        name, sep, text = setting.partition("=")
        if not sep:
            raise WholeBodyError(f"--set takes NAME=VALUE, got {setting!r}")
        values[name.strip()] = scene.parameter(name.strip()).parsed(text.strip())
    return values


def _print_certificate(report) -> None:
    print("\nplan certificate (recomputed from the saved trajectory):\n" + report.table())
    row = report.row("inverse dynamics floating-base residual")
    verdict = ("within" if row.passed else "ABOVE") + f" the threshold of {row.threshold:g} m g"
    print(f"\nfloating-base residual {row.value:.2e} m g, {verdict}: " + RESIDUAL_MEANING + ".")
    if not report.physical:
        print(f"\nthe motion is not physical between the knots ({len(report.unphysical())} rows over their "
              "thresholds; docs/certificate.md says what each means): a simulation of it may differ "
              "from the plan.")


# ---------------------------------------------------------------------------- show, replay

def _load_played(args):
    """The plan of ``args.trajectory``, its robot, and the motion to play: ``args.cycles``
    strides of a plan that repeats (as its file says), or the plan itself."""
    if args.slow <= 0:
        raise WholeBodyError(f"--slow must be > 0 (1 is real time, 4 four times slower), got {args.slow}")
    if args.cycles < 1:
        raise WholeBodyError(f"--cycles must be >= 1, got {args.cycles}")
    traj = Trajectory.load(args.trajectory)
    if args.scene is not None and args.scene != traj.scene.name:
        recorded = repr(traj.scene.name) if traj.scene.name else "no scene (a file written without one)"
        raise WholeBodyError(f"{args.trajectory} is a plan of {recorded}, not of {args.scene!r}; drop "
                             f"--scene (the file says what it is)")
    robot = traj.load_robot()
    played = traj if args.cycles == 1 else repeated(traj, args.cycles, robot)
    return traj, robot, played


def _speed(slow: float) -> str:
    return "in real time" if slow == 1 else f"{slow:g} times slower than real time"


def _world(traj) -> list:
    return world_from_descriptions(traj.scene.world)


def _replay(args) -> int:
    out = check_writable(args.html or Path(args.trajectory).with_suffix(".replay.html"))
    traj, robot, played = _load_played(args)
    period = (played.t[-1] - played.t[0]) / args.cycles
    print(f"replaying {played.t[-1] - played.t[0]:.3f} s of {traj.robot} {traj.scene.name} in DART "
          f"({args.controller} controller, 1 kHz)", flush=True)
    result = simulate(robot, played, args.controller, period=period)
    print(result.summary())
    write_animation(robot, result.trajectory(), out, slow=args.slow, ghost=played, world=_world(traj))
    print(f"wrote {out} ({out.stat().st_size / 1e6:.1f} MB): the simulation, "
          f"with the plan as an orange ghost, {_speed(args.slow)}")
    return 1 if result.stopped else 0


def _show(args) -> int:
    out = check_writable(args.html or Path(args.trajectory).with_suffix(".html"))
    traj, robot, played = _load_played(args)
    about = f"{traj.robot} {traj.scene.name}".strip()
    print(f"plan of {about}" + (f", {traj.status}" if traj.status else ""))
    scene = scenes.of_plan(traj)
    _print_certificate(scene.certificate(traj) if scene is not None else verify_trajectory(robot, traj))
    world = _world(traj)
    write_animation(robot, played, out, slow=args.slow, world=world)
    shapes = f" with {len(world)} world shapes" if world else ""
    print(f"wrote {out} ({out.stat().st_size / 1e6:.1f} MB): {played.num_knots} knots over "
          f"{played.t[-1] - played.t[0]:.3f} s of {about}{shapes}, {_speed(args.slow)}")
    return 0


# ----------------------------------------------------------------------------------- sweep

def _needs(extra: str, module: str):
    """Import an optional dependency of a command, or say which extra installs it."""
    try:
        return importlib.import_module(module, __package__)
    except ModuleNotFoundError as err:
        raise WholeBodyError(f"this command needs {err.name}, which the '{extra}' extra installs: "
                             f"pip install 'wholebody[{extra}]'") from err


def _sweep_scenes() -> str:
    sweep = _needs("sweeps", ".sweep")
    lines = []
    for scene in sweep.SCENES.values():
        lines.append(f"{scene.name}: {scene.about}")
        for p in scene.parameters:
            choices = f" (one of {', '.join(p.choices)})" if p.choices else ""
            lines.append(f"    {p.name:15s} {p.kind.__name__:5s} default {p.default!s:13s} "
                         f"{p.about}{choices}")
    return "\n".join(lines)


def _sweep(args) -> int:
    if args.scenes:
        print(_sweep_scenes())
        return 0
    sweep = _needs("sweeps", ".sweep")
    if args.spec == "status":
        if args.folder is None:
            raise WholeBodyError("wholebody sweep status needs the sweep's output folder: "
                                 "wholebody sweep status DIR")
        states = sweep.status(args.folder)
        total = sum(len(ids) for ids in states.values())
        print(f"{args.folder}: {total} plans; "
              + ", ".join(f"{len(ids)} {state}" for state, ids in states.items()))
        for state in ("failed", "running"):
            for task in states[state]:
                print(f"  {state:8s} {task}")
        return 0
    if args.spec is None or args.out is None:
        raise WholeBodyError("wholebody sweep needs a SPEC file and --out DIR (or --scenes to list "
                             "the scenes, or status DIR)")
    spec = sweep.Sweep.load(args.spec)
    try:
        result = sweep.run(spec, args.out, scheduler=args.scheduler, workers=args.workers,
                           retry_failed=args.retry_failed, task_timeout=args.task_timeout,
                           worker_wait=args.worker_wait)
    except KeyboardInterrupt:
        kept = len(list((Path(args.out) / "records").glob("*.json")))
        print(f"\ninterrupted: {kept} records kept in {args.out}; the same command resumes the sweep",
              file=sys.stderr)
        return INTERRUPTED
    print(result.summary())
    print(f"wrote {result.table_path}")
    return 0 if bool(result.table["converged"].all()) else 1


# -------------------------------------------------------------------------------- homework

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
    rel.add_argument("--out", metavar="DIR", help="where to write them (default homework/release of the "
                                                  "checkout, else ./homework-release)")
    rel.set_defaults(run=_homework_release)
    grd = actions.add_parser("grade", help="autograde a folder of submitted notebooks")
    grd.add_argument("folder", help="the submissions: DIR/STUDENT.ipynb or DIR/STUDENT/NOTEBOOK.ipynb")
    grd.add_argument("--assignment", help="the assignment (default: the one the notebooks' cells belong to)")
    grd.add_argument("--out", metavar="CSV", help="the grade table (default FOLDER/grades.csv); the feedback "
                                                  "pages go into a folder 'feedback' beside it")
    grd.add_argument("--time-limit", type=float, metavar="SECONDS",
                     help="seconds per submission (default: the assignment's, 'homework list' shows it)")
    grd.add_argument("--jobs", type=int, help="submissions graded at a time (default: one per core)")
    grd.set_defaults(run=_homework_grade)
    lab = actions.add_parser("check-lab", help="run a released assignment's visible checks in JupyterLab")
    lab.add_argument("name", nargs="?", default="01_centroidal_momentum", help="the assignment")
    lab.set_defaults(run=_homework_check_lab)


def _homework_list(args) -> int:
    homework = _needs("homework", ".homework")
    for item in homework.assignments().values():
        questions = ", ".join(f"{q} ({p:g})" for q, p in item.points.items())
        print(f"{item.name}: {item.max_total:g} points: {questions}; {item.time_limit:g} s per submission")
    return 0


def _homework_release(args) -> int:
    homework = _needs("homework", ".homework")
    for path in homework.release(args.out, args.names):
        print(f"wrote {path}")
    return 0


def _homework_grade(args) -> int:
    homework = _needs("homework", ".homework")
    out = check_writable(args.out if args.out else Path(args.folder) / "grades.csv")
    table = homework.grade(args.folder, args.assignment, out, time_limit=args.time_limit, jobs=args.jobs,
                           progress=lambda student: print(f"grading {student}", file=sys.stderr, flush=True))
    for row in table.rows:
        print(f"{row.student:20s} {row.total:5g} / {table.max_total:g}  {row.seconds:5.0f} s"
              + (f"  error: {row.error}" if row.error else ""))
    print(f"{table.assignment}: {len(table.rows)} submissions; wrote {out} and the feedback pages in "
          f"{out.parent / 'feedback'}")
    return 0


def _homework_check_lab(args) -> int:
    lab = _needs("homework", ".homework.lab")
    report = lab.check_in_lab(args.name)
    print(report.summary())
    return 0 if report.passed else 1


# ---------------------------------------------------------------------------------- parser

def _scene_help() -> str:
    return "; ".join(f"{robot}: {', '.join(scenes.names(robot))}" for robot in scenes.robots())


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="wholebody", description="Whole-body motion planning "
                                     "with centroidal dynamics and full kinematics.")
    parser.add_argument("--version", action="version", version=f"wholebody {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    _plan_parser(sub)
    _show_and_replay_parsers(sub)
    _figures_parser(sub)
    _sweep_parser(sub)
    _homework_parser(sub)
    return parser


def _plan_parser(sub) -> None:
    plan = sub.add_parser("plan", help="plan a scene; prints the solves and the certificate, writes the plan",
                          formatter_class=argparse.RawDescriptionHelpFormatter,
                          description=textwrap.fill(
                              "Plan a scene and write it as a .npz file that records its scene, its world "
                              "and how it repeats (wholebody show and replay read them). Ctrl-C stops the "
                              "solve at the end of its iteration and saves the last accepted iterate, "
                              "marked interrupted (exit 130).", 88) + "\n\nscenes:\n" + scenes.listing())
    plan.add_argument("robot", help=f"robot with scenes ({', '.join(scenes.robots())})")
    plan.add_argument("--scene", "--gait", dest="scene", required=True, help=f"the scene ({_scene_help()})")
    plan.add_argument("--out", default="plan.npz", help="plan file to write (default plan.npz)")
    plan.add_argument("--method", choices=list(SOLVERS),
                      help="solver (default: scp): "
                           + "; ".join(f"{s.name}: {s.about}" for s in SOLVERS.values()))
    plan.add_argument("--max-iterations", type=int,
                      help="solver iteration limit >= 0 (default: the solver's)")
    plan.add_argument("--set", dest="parameters", action="append", default=[], metavar="NAME=VALUE",
                      help="a parameter of the scene (repeatable; the scenes above list theirs), "
                           "e.g. --set speed=0.5")
    plan.set_defaults(run=_plan)


def _show_and_replay_parsers(sub) -> None:
    for name, run, about, html in (
            ("show", _show, "print a plan's certificate and write it as a meshcat HTML animation, with "
                            "its world", ".html"),
            ("replay", _replay, "simulate a plan in DART under a tracking controller; prints the tracking "
                                "errors and writes a meshcat HTML with the plan as a ghost", ".replay.html")):
        fell = " Exit status 1 when the simulated robot fell." if name == "replay" else ""
        cmd = sub.add_parser(name, help=about, description=about + "." + fell)
        cmd.add_argument("trajectory", metavar="PLAN", help="a .npz file written by wholebody plan or "
                                                            "Trajectory.save")
        cmd.add_argument("--html", metavar="FILE", help=f"output page (default: the plan's name with {html})")
        cmd.add_argument("--cycles", type=int, default=1,
                         help="strides to play, for a plan that repeats (a gait, the running stride; "
                              "default 1)")
        cmd.add_argument("--scene", "--gait", dest="scene",
                         help="check that the plan is of this scene (the file says which it is)")
        cmd.add_argument("--slow", type=float, default=1.0, help="slow-motion factor (default 1: real time)")
        cmd.set_defaults(run=run)
        if name == "replay":
            cmd.add_argument("--controller", choices=CONTROLLERS, default="qp",
                             help="qp: whole-body QP (default); pd: joint PD plus inverse-dynamics "
                                  "feedforward")


def _figures_parser(sub) -> None:
    fig = sub.add_parser("figures", help="regenerate the figures by executing their notebooks (a checkout)")
    fig.add_argument("--only", metavar="NAME", help="one notebook (a name, a notebook stem or its number, "
                                                    "see --list) or one output file")
    fig.add_argument("--list", action="store_true", help="list the notebooks and the files they write")
    fig.add_argument("--out", metavar="DIR", help="write the figures here instead of figures/")
    fig.add_argument("--check", action="store_true",
                     help="regenerate into a scratch folder and compare each output with the committed one")
    fig.add_argument("--save-notebooks", action="store_true",
                     help="store the executed notebooks, with outputs, back into notebooks/")
    fig.add_argument("--record", action="store_true",
                     help="record each notebook's time in benchmarks/results/notebooks.json "
                          "(for docs/benchmarks.md)")
    fig.set_defaults(run=_figures)


def _sweep_parser(sub) -> None:
    swp = sub.add_parser("sweep", help="plan a grid of parameters on Dask, one task per plan, resumable",
                         description="Plan every parameter set of a sweep spec (TOML or JSON: scene, grid, "
                                     "points, fixed) on a Dask cluster: a local one sized to the machine, "
                                     "or the scheduler at --scheduler. Records and plans go to --out; "
                                     "running again with the same --out skips the plans already there. "
                                     "'wholebody sweep status DIR' says what is done, running and failed. "
                                     "Exit status 1 when a plan did not converge, 3 when the cluster ended "
                                     "the sweep (a lost scheduler, no worker). Schema: docs/sweeps.md.")
    swp.add_argument("spec", nargs="?", help="the sweep spec file (.toml or .json), or 'status'")
    swp.add_argument("folder", nargs="?", help="with 'status': the sweep's output folder")
    swp.add_argument("--out", metavar="DIR", help="the sweep's output folder")
    swp.add_argument("--retry-failed", action="store_true",
                     help="plan again the tasks whose records failed (an error, a dead worker, a time limit)")
    swp.add_argument("--task-timeout", type=float, metavar="S", help="stop each plan's solve after S seconds")
    swp.add_argument("--worker-wait", type=float, default=60.0, metavar="S",
                     help="stop when the cluster has had no worker for S seconds (default 60)")
    swp.add_argument("--scheduler", metavar="ADDRESS",
                     help="a running Dask scheduler (default: a local cluster)")
    swp.add_argument("--workers", type=int, help="the local cluster's worker processes (default: the cores)")
    swp.add_argument("--scenes", action="store_true", help="list the sweep scenes and their parameters")
    swp.set_defaults(run=_sweep)


def main(argv=None) -> int:
    try:
        args = _parser().parse_args(argv)
        return args.run(args)
    except WholeBodyError as err:
        print(f"error: {err}", file=sys.stderr)
        return getattr(err, "exit_status", 2)
    except KeyboardInterrupt:
        print("\ninterrupted", file=sys.stderr)
        return INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
