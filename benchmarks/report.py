"""docs/benchmarks.md and the README's table of notebooks, written from the benchmarks'
results (benchmarks/results/*.json):

    python benchmarks/report.py            # write docs/benchmarks.md and the README's table
    python benchmarks/report.py --check    # exit 1 when either is not what the results make

Every measured number the project quotes lives on that page, with the machine it was
measured on; tests/test_benchmarks_page.py checks that both are what this script writes.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
PAGE = ROOT / "docs" / "benchmarks.md"
README = ROOT / "README.md"
TABLE_BEGIN, TABLE_END = "<!-- notebooks: written by benchmarks/report.py -->", "<!-- /notebooks -->"


def load() -> dict:
    """Every results file, by name (its stem)."""
    return {path.stem: json.loads(path.read_text()) for path in sorted(RESULTS.glob("*.json"))}


def _machine(m: dict) -> str:
    return f"{m['cpu']}, {m['cores']} cores, {m['date']}; kernels {m['kernels']}"


def _number(value, digits: int = 3) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.{digits}g}" if abs(value) < 1e4 else f"{value:,.0f}"
    return f"{value:,}" if isinstance(value, int) else str(value)


def _measured_on(rows) -> list[str]:
    """A "Measured on" line for each machine (processor, cores, kernels) the rows were measured
    on, in order, with the day or the days they were measured on, and a blank."""
    days: dict[tuple, list[str]] = {}
    for r in rows:
        m = r["machine"]
        days.setdefault((m["cpu"], m["cores"], m["kernels"]), []).append(m["date"])
    lines = []
    for (cpu, cores, kernels), dates in days.items():
        first, last = min(dates), max(dates)
        when = first if first == last else f"{first} to {last} (each row on one of these days)"
        lines.append(f"Measured on: {cpu}, {cores} cores, {when}; kernels {kernels}.")
    return [*lines, ""]


def _scenes(data: dict) -> list[str]:
    rows = data["rows"]
    lines = ["## Scenes", "",
             "Each registered scene planned as `wholebody plan ROBOT --scene NAME` plans it, in a process "
             "of its own (`python benchmarks/scenes.py --save`): the wall time of the whole command's work "
             "(the problems built, every stage solved, the certificate), the solver's iterations summed "
             "over every solve, the size of the last problem (a motion stitched from stages has none), "
             "the certificate's whole-body floating-base residual (the largest over the knots), the "
             "largest joint torque over its effort limit, the process's peak memory.", ""]
    lines += _measured_on(rows)
    lines += ["| robot | scene | solver | knots | variables | constraints | solves | iterations | wall [s] | "
              "feasible | converged | residual [m g] | torque / limit | certificate | peak memory [MB] |",
              "|" + "---|" * 15]
    for r in rows:
        failed = "passes" if r["certificate_passed"] else "fails: " + ", ".join(r["failed_rows"])
        lines.append(f"| {r['robot']} | {r['scene']} | {r['method']} | {r['knots']} | "
                     f"{_number(r.get('variables'))} | {_number(r.get('constraints'))} | {r['solves']} | "
                     f"{r['iterations']} | {r['wall_s']:.1f} | {'yes' if r['feasible'] else 'no'} | "
                     f"{'yes' if r['converged'] else 'no'} | {r['residual_mg']:.3f} | "
                     f"{_number(r.get('torque_ratio'), 3)} | {failed} | {r['peak_memory_mb']:.0f} |")
    return lines + [""]


def _commands(data: dict) -> list[str]:
    lines = ["## Commands", "",
             "Whole commands on a clean clone, timed by `python benchmarks/timed.py NAME -- COMMAND`.", "",
             "| command | wall | machine | note |", "|---|---|---|---|"]
    for r in data["rows"]:
        minutes, seconds = divmod(round(r["wall_s"]), 60)
        lines.append(f"| `{r['command']}` | {minutes} min {seconds:02d} s | {_machine(r['machine'])} | "
                     f"{r.get('note', '')} |")
    return lines + [""]


def _duration(seconds) -> str:
    if seconds is None:
        return "-"
    minutes = round(seconds / 60)
    return f"{seconds:.0f} s" if seconds < 90 else f"{minutes} min"


def _notebooks(data: dict) -> list[str]:
    from wholebody.figures import NOTEBOOKS

    rows = data["rows"]
    lines = ["## Notebooks", "",
             "Each notebook as `./run figures --record` runs it (the monkey bars: the whole sequence).",
             ""] + _measured_on(rows.values())
    lines += ["| notebook | wall |", "|---|---|"]
    lines += [f"| `{nb.notebook}` | {_duration(rows.get(nb.name, {}).get('seconds'))} |" for nb in NOTEBOOKS]
    return lines + [""]


def notebook_table(results: dict) -> str:
    """The README's table: each notebook, what it teaches, the paper's figure, how long it runs."""
    from wholebody.figures import NOTEBOOKS

    times = results.get("notebooks", {}).get("rows", {})
    lines = [TABLE_BEGIN, "| notebook | what it teaches | paper | runs in |", "|---|---|---|---|"]
    for nb in NOTEBOOKS:
        seconds = times.get(nb.name, {}).get("seconds")
        lines.append(f"| [{nb.notebook.removesuffix('.ipynb')}](notebooks/{nb.notebook}) | {nb.about} | "
                     f"{nb.paper or '-'} | {_duration(seconds)} |")
    return "\n".join(lines + [TABLE_END])


def readme(text: str, results: dict) -> str:
    """The README with its table of notebooks rewritten from the results."""
    if TABLE_BEGIN not in text or TABLE_END not in text:
        raise SystemExit(f"README.md has no table markers ({TABLE_BEGIN} ... {TABLE_END})")
    head, rest = text.split(TABLE_BEGIN, 1)
    return head + notebook_table(results) + rest.split(TABLE_END, 1)[1]


def _reproduce(data: dict) -> list[str]:
    rows = data["rows"]
    lines = ["## Reproducibility", "",
             "Each LittleDog gait planned again (`python benchmarks/reproduce.py --save`, the kernels "
             "pinned): the largest difference of t, q, v or a contact force from the committed plan of "
             "its figure (`figures/04_*.npz`), and from the plan that starts from the initial guess moved "
             f"by {data['nudge']:g} (a random sign per variable), with both solves' iterations.", ""]
    lines += _measured_on(rows)
    lines += ["| gait | iterations | vs the committed plan | iterations from the moved guess | "
              "vs the plan from the moved guess |", "|---|---|---|---|---|"]
    lines += [f"| {r['scene']} | {r['iterations']} | {r['vs_committed']:.2g} | {r['nudged_iterations']} | "
              f"{r['vs_nudged']:.2g} |" for r in rows]
    return lines + [""]


PHYSICS_COLUMNS = (("force over an interval with its point off its surface", "force off its surface [m]"),
                   ("slip where a force acts", "slip [m/s]"),
                   ("floating-base residual force", "residual force [m g]"),
                   ("floating-base residual torque about the COM", "residual torque [m g m]"),
                   ("bodies inside each other", "bodies inside each other [m]"),
                   ("bounces: a contact that lifts and touches again", "bounces"))


def _physics_cell(rows: list[dict], name: str) -> str:
    """The largest value of the rows named ``name`` (or ending with it), marked when over its threshold."""
    found = [r for r in rows if r["name"] == name or r["name"].endswith(name + ", at and between knots")]
    if not found:
        return "-"
    worst = max(found, key=lambda r: r["value"] - (r["threshold"] or 0.0))
    return _number(worst["value"]) + (" **over**" if worst["passed"] is False else "")


def _physics(data: dict) -> list[str]:
    rows = data["rows"]
    lines = ["## Physics between the knots", "",
             "Each committed plan (`figures/*.npz`) certified by its registered scene (`python "
             "benchmarks/physics.py --save`): whether it solves its problem (the certificate's first "
             "part), the joint torques over their limits, and the rows of the second part, which read the "
             "plan as backward Euler does (the force of knot k+1 acts over [t_k, t_k+1]); thresholds: "
             "1 mm off its surface, 5 mm/s of slip, 0.05 m g and m g m of residual, 1 mm inside each "
             "other, no bounce (`docs/certificate.md`). **over** marks a value over its threshold.", ""]
    lines += _measured_on(rows)
    lines += ["| plan | solves its problem | torque / limit | "
              + " | ".join(label for _, label in PHYSICS_COLUMNS) + " | physical |",
              "|" + "---|" * (4 + len(PHYSICS_COLUMNS))]
    for r in rows:
        solves = "yes" if r["solves_its_problem"] else "no: " + ", ".join(r["failed"])
        residual = next(x for x in r["rows"] if x["name"] == "floating-base residual force")
        median = residual["note"].split(",")[0]
        cells = [_physics_cell(r["rows"], name) for name, _ in PHYSICS_COLUMNS]
        cells[2] += f" ({median})"
        lines.append(f"| {r['plan']} | {solves} | {_number(r['torque_ratio'])} | " + " | ".join(cells)
                     + f" | {'yes' if r['physical'] else 'no'} |")
    return lines + [""]


def _contact_forces(data: dict) -> list[str]:
    rows = data["rows"]
    lines = ["## The paper's contact scheme and the consistent one", "",
             "Each LittleDog gait planned with the paper's contact scheme (`contact_forces=\"knot\"`: a "
             "force at every stance knot; `sphere_contact=\"held\"`: the foot sphere's centre held) and "
             "with the default (forces over whole intervals in stance, the feet rolling where they push, "
             "then the floating-base residual held within `gaits.RESIDUAL_BOUND` per entry where "
             "`gaits.RESIDUAL_BOUNDS` says), the gaits in one run "
             "(`python benchmarks/contact_forces.py --save`; `--gait NAME` measures one again, the others "
             "kept as they were), each gait's two schemes side by side: SCP's iterations and solve time "
             "over every solve, the cost, the certificate's largest distance of a loaded point from its "
             "surface over its interval, the slip where a force acts and the residual force, and the plan "
             f"replayed in DART under the whole-body QP for {data['cycles']} strides (how long it stayed "
             "up, of the strides' duration).", ""]
    lines += _measured_on(rows)
    lines += ["| gait | scheme | iterations | solve [s] | cost | off its surface [mm] | slip [mm/s] "
              "| residual force [m g] | replayed [s] | of [s] | fell |", "|" + "---|" * 11]
    lines += [f"| {r['gait']} | {r['scheme']} | {r['iterations']} | {r['solve_s']:.1f} | {r['cost']:.6g} "
              f"| {1e3 * r['off_surface_m']:.1f} | {1e3 * r['slip_m_s']:.1f} | {r['residual_force_mg']:.3f} "
              f"| {r['replayed_s']:.3f} | {r['reference_s']:.3f} | {'yes' if r['fell'] else 'no'} |"
              for r in rows]
    return lines + [""]


def _replay(data: dict) -> list[str]:
    rows = data["rows"]
    lines = ["## Replay in DART", "",
             "Each committed plan replayed in DART at 1 kHz (`python benchmarks/replay.py --save`): the "
             "LittleDog gaits for three strides under the whole-body QP and the joint-PD baseline, the "
             "Atlas running stride (two half strides) under the QP with a base-position task of the weight "
             "given and its effort limits held or, as a diagnosis, ignored. The base's largest position and "
             "orientation error up to the end of each cycle (the targets: 2 cm and 5 deg per LittleDog "
             "stride, 3 cm and 5 deg over the Atlas stride), the COM's largest distance from the plan's, "
             "the largest joint error and the largest torque over its effort limit (`docs/replay.md`).",
             ""]
    lines += _measured_on(rows)
    lines += ["| plan | controller | base weight | effort limits | stayed up [s] | of [s] "
              "| base error per cycle [cm, deg] | COM [cm] | joint error [deg] | torque / limit |",
              "|" + "---|" * 10]
    for r in rows:
        limits = ("none in the model" if r["torque_ratio"] is None
                  else "held" if r["effort_limits"] else "ignored")
        cycles = "; ".join(f"{100 * p:.2f}, {o:.1f}" for p, o in r["cycles"])
        lines.append(f"| {r['plan']} | {r['controller']} | {r['base_weight']:g} | {limits} "
                     f"| {r['simulated_s']:.3f} | {r['reference_s']:.3f} | {cycles} "
                     f"| {100 * r['com_error_m']:.2f} "
                     f"| {r['joint_error_deg']:.1f} ({r['joint']}) | {_number(r['torque_ratio'])} |")
    return lines + [""]


def _grading(data: dict) -> list[str]:
    rows = data["rows"]
    lines = ["## Grading a class", "",
             "The same class of submissions (the solution of one assignment, with a warning, a log line and "
             "prints in every answer) graded one at a time and then on every core, one after the other in "
             "one run (`python benchmarks/grading.py --save`): the wall time of the whole `grade` call (the "
             "course set up once, each submission in a kernel of its own with one BLAS thread) and each "
             "submission's own time.", ""]
    lines += _measured_on(rows)
    lines += ["| assignment | submissions | at a time | wall [s] | of one at a time "
              "| per submission, median [s] | slowest [s] | full marks |", "|" + "---|" * 8]
    first = rows[0]["wall_s"]
    lines += [f"| {r['assignment']} | {r['submissions']} | {r['jobs']} | {r['wall_s']:.0f} | "
              f"{r['wall_s'] / first:.2f} | {r['per_submission_median_s']:.1f} | "
              f"{r['per_submission_max_s']:.1f} | {r['full_marks']} of {r['submissions']} |" for r in rows]
    return lines + [""]


def _profile_share(parts: list[dict], kind: str) -> float:
    """The share of a plan's wall time spent in the parts of one kind (profile.py's KINDS)."""
    return sum(p["share"] for p in parts if p["kind"] == kind)


def _profile(data: dict) -> list[str]:
    rows = data["rows"]
    lines = ["## Where a plan's time goes", "",
             "Each scene planned as `wholebody plan` plans it, with timers around the parts of every SCP "
             "iteration (`python benchmarks/profile.py ROBOT SCENE --save`), exclusive times as shares of "
             "the whole: the convex subproblem's solve by Clarabel, its update (the linearization written "
             "into Clarabel's matrices), the collision rows (at the knots and between them), every other "
             "row with the knots' kinematics, the Jacobian put on its pattern and the violation measured, "
             "and the rest (the trust-region and merit logic, the guess projected, the problems built "
             "between stages, the certificate). A subproblem is solved once per iteration, and once more "
             "for the second-order correction of a step the linear model misjudged; _corrected_ counts the "
             "accepted steps that were accepted only so.", ""]
    lines += _measured_on(rows)
    lines += ["| robot | scene | wall [s] | SCP iterations | accepted | corrected | subproblems | "
              "per subproblem [s] | solve | update | collision | other rows | rest | peak memory [MB] |",
              "|" + "---|" * 14]
    for r in rows:
        solve = next((p for p in r["parts"] if p["kind"] == "solve"), None)
        calls, per = (solve["calls"], solve["seconds"] / solve["calls"]) if solve else (0, None)
        shares = " | ".join(f"{100 * _profile_share(r['parts'], k):.0f} %"
                            for k in ("solve", "update", "collision", "rows", "rest"))
        lines.append(f"| {r['robot']} | {r['scene']} | {r['wall_s']:.1f} | {r['iterations']} | "
                     f"{r.get('accepted', '-')} | {r.get('corrected', '-')} | {calls} | "
                     f"{_number(per, 2)} | {shares} | {r['peak_memory_mb']:.0f} |")
    return lines + [""]


def _convergence(data: dict) -> list[str]:
    rows = data["rows"]
    lines = ["## How SCP converges", "",
             "The LittleDog running trot and the Atlas running half stride planned by SCP from their "
             "guesses (`python benchmarks/convergence.py --save`, which draws `docs/convergence.png`: the "
             "violation, the trial step and the trust radius against iteration), twice: with the rows "
             "linearized (the default) and with the constraints' curvature in the subproblem "
             "(`curvature=True`: the positive part of the momentum coupling's second derivatives, with the "
             "previous subproblem's multipliers), one after the other in one process. The accepted steps, "
             "those accepted only after a second-order correction, those that reached the trust radius, the "
             "first accepted iteration with its largest violation below 1e-3 and 1e-6, and the local rate: "
             "the factor by which the largest violation falls per iteration once below 1e-3 (fitted on its "
             "logarithm; near 1, linear convergence).", "",
             "![violation and step against iteration](convergence.png)", ""]
    lines += _measured_on(rows)
    lines += ["| scene | model | iterations | wall [s] | cost | accepted | corrected | at the trust radius | "
              "below 1e-3 at | below 1e-6 at | local rate |", "|" + "---|" * 11]
    lines += [f"| {r['scene']} | {r['model']} | {r['iterations']} | "
              f"{_number(r['wall_s'])} | {_number(r['cost'], 7)} | {r['accepted']} | "
              f"{r['corrected']} | {r['at_trust_radius']} | {_number(r['first_below_1e-3'])} | "
              f"{_number(r['first_below_1e-6'])} | {_number(r['local_rate'])} |" for r in rows]
    lines += ["", "The curvature the linear model misses: at the iterate halfway through each solve with the "
              "rows linearized, one subproblem step d as SCP takes it, and the l1 norm of the second-order "
              "remainder c(x + d) - c(x) - J d of the rows, by row group (the five largest, as shares of the "
              "whole).",
              "",
              "| scene | iteration | remainder (l1) | " + " | ".join(f"{i}." for i in range(1, 6)) + " |",
              "|" + "---|" * 8]
    for r in rows:
        if r["remainder"] is None:          # measured with the rows linearized only
            continue
        total = sum(r["remainder"].values())
        largest = sorted(r["remainder"].items(), key=lambda item: -item[1])[:5]
        top = [f"{g} {100 * v / total:.0f} %" for g, v in largest]
        lines.append(f"| {r['scene']} | {r['checkpoint']} | {total:.2e} | " + " | ".join(top) + " |")
    return lines + [""]


def _compare(data: dict) -> list[str]:
    rows = data["rows"]
    lines = ["## This tree against an earlier revision", "",
             "Each scene planned by `wholebody plan` in this tree (as it was on the row's day) and in an "
             "earlier revision (a git worktree, its own package), in turn, each plan in a fresh process "
             "(`python benchmarks/compare.py REV --scene ROBOT/NAME ... --save`): the median wall time of "
             "the whole command on each side, their ratio, the SCP iterations over every solve, and the "
             "largest difference between the two plans' joint coordinates (0: the same plan).", ""]
    lines += _measured_on(rows)
    lines += ["| scene | earlier revision | this tree [s] | earlier [s] | ratio | iterations, this tree | "
              "iterations, earlier | plans differ by [rad or m] | runs each |", "|" + "---|" * 9]
    lines += [f"| {r['scene']} | {r['revision']} | {r['new_s']:.1f} | {r['old_s']:.1f} | {r['ratio']:.2f} | "
              f"{r['new_iterations']} | {r['old_iterations']} | {r['q_difference']:.1e} | {r['repeats']} |"
              for r in rows]
    return lines + [""]


def _subproblems(data: dict) -> list[str]:
    lines = ["## The subproblem, solved by other solvers", "",
             f"{data['count']} consecutive SCP subproblems of each scene's plan, from the {data['first']}th "
             "on, dumped and solved again by each variant in one process (`python benchmarks/subproblems.py "
             "--save`): the median time of one subproblem, the solver's iterations, the subproblems it "
             "failed, and the largest difference of its step from Clarabel's on the same cones, over the "
             "trust radius. The polyhedral variants replace each friction cone by an 8-face pyramid (a "
             "torque cone by a 14-face one), a different problem, compared with Clarabel on the same "
             "polyhedra; the warm-started ones start from the previous subproblem's solution.", ""]
    lines += _measured_on([data])
    for scene, entry in data["scenes"].items():
        shape = entry["shape"]
        lines += [f"**{scene}**: {shape['variables']:,} variables, {shape['rows']:,} rows, "
                  f"{shape['nonzeros']:,} nonzeros, {shape['second_order_cones']} second-order cones.", "",
                  "| variant | per subproblem [ms] | iterations | failed | step difference |",
                  "|" + "---|" * 5]
        for r in entry["variants"]:
            if "missing" in r:
                lines.append(f"| {r['variant']} | not installed | | | |")
                continue
            its = f"{min(r['iterations'])}-{max(r['iterations'])}"
            seconds = f"{1e3 * r['median_s']:.1f}"
            if r.get("stopped_at_limit"):
                seconds = f"over {data['time_limit_s']:g} s: stopped at its first"
            failed, difference = r["failed"], r["step_difference"]
            difference = "-" if difference != difference else f"{difference:.1e}"        # NaN: none solved
            lines.append(f"| {r['variant']} | {seconds} | {its} | {failed} of {data['count']} | "
                         f"{difference} |")
        lines.append("")
    return lines


SECTIONS = {"scenes": _scenes, "notebooks": _notebooks, "commands": _commands, "reproduce": _reproduce,
            "physics": _physics, "contact_forces": _contact_forces, "replay": _replay, "grading": _grading,
            "profile": _profile, "convergence": _convergence, "subproblems": _subproblems,
            "compare": _compare}


def render(results: dict) -> str:
    """The page's text from the results."""
    lines = ["# Benchmarks", "",
             "Measured numbers of the planner, written by `./run bench --report` (`benchmarks/report.py`) "
             "from `benchmarks/results/*.json`; do not edit by hand. Times are wall-clock seconds on the "
             "machine named with each table: compare them only side by side, in one run on one machine.",
             ""]
    for name, section in SECTIONS.items():
        if name in results:
            lines += section(results[name])
    return "\n".join(lines).rstrip() + "\n"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare the page with what the results make")
    args = parser.parse_args()
    results = load()
    wanted = {PAGE: render(results), README: readme(README.read_text(), results)}
    if args.check:
        stale = [path.name for path, text in wanted.items() if not path.is_file() or path.read_text() != text]
        print(f"{', '.join(stale)} not what the results make: run ./run bench --report" if stale else
              "docs/benchmarks.md and the README's table are up to date")
        return 1 if stale else 0
    for path, text in wanted.items():
        path.write_text(text)
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
