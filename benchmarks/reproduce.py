"""How reproducible the plans are: each LittleDog gait planned here, from its initial guess and
from the guess moved by 1e-12, against the committed plan of its figure.

    python benchmarks/reproduce.py [--save]     # --save: benchmarks/results/reproduce.json

For each gait: the largest difference of t, q, v or a contact force between the plan made here
and the committed one (``figures/04_GAIT.npz``, planned with the pinned kernels, maybe on
another processor), and between the plan from x0 and the plan from x0 + 1e-12 s (s a random
sign per variable), with both solves' iterations. Run it through ``./run bench`` or with the
kernels pinned (``eval "$(python lib/wholebody/kernels.py --exports)"``).
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from machine import save, where

import wholebody  # noqa: F401  (pins the kernels before numpy's first use)
from wholebody import paths
from wholebody.scenarios import littledog_gaits as gaits
from wholebody.trajectory import Trajectory

NUDGE = 1e-12
GAITS = ("walking_trot", "running_trot", "rotary_gallop", "bound")


def largest_difference(a: Trajectory, b: Trajectory) -> float:
    """The largest absolute difference of t, q, v or a contact force (inf when the shapes differ)."""
    if a.q.shape != b.q.shape or a.forces.keys() != b.forces.keys():
        return float("inf")
    return float(max([np.abs(a.t - b.t).max(), np.abs(a.q - b.q).max(), np.abs(a.v - b.v).max()]
                     + [np.abs(a.forces[k] - b.forces[k]).max() for k in a.forces]))


def one(gait: str) -> dict:
    tr, x0 = gaits.build(gait)
    plain = gaits.plan(tr, x0, progress=False)
    again, _ = gaits.build(gait)                  # the residual's rows stay in tr: a problem of its own
    sign = np.random.default_rng(0).choice([-1.0, 1.0], size=tr.n)
    nudged = gaits.plan(again, x0 + NUDGE * sign, progress=False)
    here, moved = tr.trajectory(plain.result.x), again.trajectory(nudged.result.x)
    committed = Trajectory.load(paths.SOURCE_ROOT / "figures" / f"04_{gait}.npz")
    row = {"scene": gait, "iterations": plain.iterations, "nudged_iterations": nudged.iterations,
           "vs_committed": largest_difference(here, committed), "vs_nudged": largest_difference(here, moved),
           "machine": where()}
    print(f"{gait:14s} {plain.iterations:4d} it; from x0 + {NUDGE:g}: {nudged.iterations:4d} it, "
          f"plans {row['vs_nudged']:.2e} apart; this plan vs the committed one: {row['vs_committed']:.2e}",
          flush=True)
    return row


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--save", action="store_true", help="write benchmarks/results/reproduce.json")
    args = parser.parse_args()
    rows = [one(gait) for gait in GAITS]
    if args.save:
        print(f"wrote {save('reproduce', {'nudge': NUDGE, 'rows': rows})}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
