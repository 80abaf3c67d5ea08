"""Where a plan's time goes: one registered scene planned as ``wholebody plan`` plans it, with
timers around the parts of every SCP iteration, in one process:

* the knots' kinematics (``Transcription.state``: poses, Jacobians and momentum of every knot);
* each constraint set's rows and Jacobian (``add_rows``), collision sets apart from the others;
* the Jacobian put on its fixed pattern (``SCP.jacobian``) and the violation measured;
* the convex subproblem: its update (the linearization written into Clarabel's matrices) and
  Clarabel's solve, apart;
* how many SCP steps were accepted, and how many of those only after their second-order
  correction (a step the linear model misjudged, solved again);
* the rest of the solve (the trust-region and merit logic, the projection of the first guess,
  the problems built between stages) and, outside the solves, the certificate.

Exclusive times (a set's rows do not count again in the kinematics), calls, and the process's
peak memory.

    python benchmarks/profile.py ROBOT SCENE [--save]    # --save: merge into results/profile.json
    python benchmarks/profile.py --all [--save]          # every registered scene, a process each
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import time
from collections import defaultdict

from machine import merge, where

KINDS = ("solve", "update", "collision", "rows", "rest")     # what each part is, for the page's shares


class Timers:
    """Exclusive wall time per bucket: a timed call inside another is taken out of the outer one.
    Each bucket has a kind (one of KINDS), ``kinds``."""

    def __init__(self):
        self.seconds, self.calls, self._stack = defaultdict(float), defaultdict(int), []
        self.kinds: dict[str, str] = {}

    def wrap(self, owner, attribute: str, bucket, kind="rest"):
        """Time ``owner.attribute`` (a function or method) into ``bucket`` of ``kind`` (each a
        name, or a function of the call's arguments giving one)."""
        if not callable(kind) and kind not in KINDS:
            raise ValueError(f"unknown kind {kind!r}; kinds: {', '.join(KINDS)}")
        original = getattr(owner, attribute)
        timers = self

        def timed(*args, **kwargs):
            name = bucket(*args) if callable(bucket) else bucket
            timers.kinds[name] = kind(*args) if callable(kind) else kind
            timers._stack.append(0.0)
            start = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                spent = time.perf_counter() - start
                inner = timers._stack.pop()
                timers.seconds[name] += spent - inner
                timers.calls[name] += 1
                if timers._stack:
                    timers._stack[-1] += spent
        setattr(owner, attribute, timed)


def _set_kind(cset, *args) -> str:
    label = f"{type(cset).__name__} {cset.name}".lower()
    return "collision" if "collision" in label or "distance" in label else "rows"


def _set_bucket(cset, *args) -> str:
    return f"{_set_kind(cset)}: {cset.name}"


class _Solver:
    """Clarabel's solver behind Python methods, which :meth:`Timers.wrap` can time (the C
    extension's cannot be wrapped)."""

    def __init__(self, solver):
        self._solver = solver

    def solve(self):
        return self._solver.solve()

    def update(self, **kwargs):
        return self._solver.update(**kwargs)


def instrument(timers: Timers) -> None:
    from wholebody.trajopt import scp, sets, subproblem, transcription

    T = transcription.Transcription
    timers.wrap(T, "state", "knot kinematics", "rows")
    timers.wrap(T, "nonlinear", "rows: assembly", "rows")
    timers.wrap(T, "violation", "violation", "rows")
    timers.wrap(scp.SCP, "jacobian", "Jacobian on its pattern", "rows")
    timers.wrap(scp.SCP, "project", "projection of the guess")
    timers.wrap(subproblem.ClarabelSubproblem, "step", "subproblem: update", "update")
    for cls in _set_classes(sets):
        if "add_rows" in vars(cls):
            timers.wrap(cls, "add_rows", _set_bucket, _set_kind)
    timers.wrap(_Solver, "solve", "subproblem: Clarabel solve", "solve")
    real = subproblem.clarabel.DefaultSolver
    subproblem.clarabel = _ClarabelModule(subproblem.clarabel, lambda *a: _Solver(real(*a)))


class _ClarabelModule:
    """The clarabel module with DefaultSolver replaced."""

    def __init__(self, module, make):
        self._module, self.DefaultSolver = module, make

    def __getattr__(self, name):
        return getattr(self._module, name)


def _set_classes(module):
    from wholebody.trajopt.sets import ConstraintSet

    out, todo = [], [ConstraintSet]
    while todo:
        cls = todo.pop()
        out.append(cls)
        todo += cls.__subclasses__()
    return out


def profile(robot: str, name: str) -> dict:
    from wholebody import scenes
    from wholebody.trajopt import scp

    timers, history, report = Timers(), [], scp._report
    instrument(timers)

    def recorded(entry, callback, verbose):
        history.append(entry)
        report(entry, callback, verbose)
    scp._report = recorded
    timers.wrap(scenes.Scene, "plan", "the rest (SCP logic, problems built, certificate)")
    start = time.perf_counter()
    planned = scenes.scene(robot, name).plan("scp")
    wall = time.perf_counter() - start
    parts = sorted(timers.seconds.items(), key=lambda item: -item[1])
    return {"robot": robot, "scene": name, "wall_s": wall, "iterations": int(planned.iterations),
            "solve_s": float(planned.time_s), "accepted": sum(bool(e["accepted"]) for e in history),
            "corrected": sum(bool(e["accepted"] and e["corrected"]) for e in history),
            "parts": [{"part": k, "kind": timers.kinds[k], "seconds": v, "share": v / wall,
                       "calls": timers.calls[k]} for k, v in parts],
            "peak_memory_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, "machine": where()}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("robot", nargs="?")
    parser.add_argument("scene", nargs="?")
    parser.add_argument("--all", action="store_true",
                        help="every registered scene, each in a process of its own")
    parser.add_argument("--save", action="store_true",
                        help="merge the row into benchmarks/results/profile.json")
    args = parser.parse_args()
    if args.all:
        from wholebody import scenes

        for robot, name in scenes.SCENES:
            save_it = ["--save"] if args.save else []
            subprocess.run([sys.executable, __file__, robot, name, *save_it], check=True)
        return 0
    if not (args.robot and args.scene):
        parser.error("give ROBOT and SCENE (wholebody plan --help lists them), or --all")
    row = profile(args.robot, args.scene)
    print(f"{args.robot}/{args.scene}: {row['wall_s']:.1f} s, {row['iterations']} SCP iterations "
          f"({row['accepted']} accepted, {row['corrected']} of them corrected), "
          f"peak memory {row['peak_memory_mb']:.0f} MB")
    for p in row["parts"]:
        print(f"  {p['part']:58s} {p['seconds']:8.2f} s  {100 * p['share']:5.1f} %  {p['calls']:6d} calls")
    if args.save:
        from wholebody import scenes

        order = list(scenes.SCENES)
        path = merge("profile", [row], lambda r: (r["robot"], r["scene"]),
                     lambda r: order.index((r["robot"], r["scene"])))
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
