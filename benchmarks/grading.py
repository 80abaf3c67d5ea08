"""Grading a class: COPIES submissions of one assignment (the solution, with a warning, a log
line and prints in each answer) graded one at a time (``jobs=1``) and on every core
(``jobs=None``), one after the other in one run; the wall time of each whole ``grade`` call
(the course set up once, every submission executed in its own kernel with one BLAS thread) and
each submission's own grading time.

    python benchmarks/grading.py [--copies 20] [--assignment 04_new_gait] [--save]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import nbformat
from machine import save, where

from wholebody import homework as hw
from wholebody.homework.answers import answered
from wholebody.homework.grading import default_jobs


def one(folder: Path, name: str, jobs: int | None) -> dict:
    start = time.perf_counter()
    table = hw.grade(folder, name, jobs=jobs)
    wall = time.perf_counter() - start
    item = hw.assignment(name)
    full = sum(1 for r in table.rows if r.points == item.points and not r.error)
    seconds = [r.seconds for r in table.rows]
    row = {"assignment": name, "submissions": len(table.rows), "jobs": jobs or default_jobs(),
           "wall_s": wall, "per_submission_median_s": statistics.median(seconds),
           "per_submission_max_s": max(seconds), "full_marks": full, "machine": where()}
    print(f"{name}: {len(table.rows)} submissions, {row['jobs']} at a time: {wall:.1f} s "
          f"(median {row['per_submission_median_s']:.1f} s each); {full} with full marks", flush=True)
    return row


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--copies", type=int, default=20)
    parser.add_argument("--assignment", default="04_new_gait")
    parser.add_argument("--save", action="store_true", help="write benchmarks/results/grading.json")
    args = parser.parse_args()
    item = hw.assignment(args.assignment)
    with tempfile.TemporaryDirectory() as scratch:
        released = hw.release(Path(scratch) / "release", [item.name])[0]
        folder = Path(scratch) / "class"
        folder.mkdir()
        for k in range(args.copies):
            nbformat.write(answered(released, item, noisy=True), folder / f"student{k:02d}.ipynb")
        rows = [one(folder, item.name, jobs) for jobs in (1, None)]
    print(f"{rows[1]['jobs']} at a time took {rows[1]['wall_s'] / rows[0]['wall_s']:.2f} of one at a time")
    if args.save:
        print(f"wrote {save('grading', {'rows': rows})}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
