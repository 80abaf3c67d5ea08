"""How SCP converges, measured on the LittleDog running trot and the Atlas running half stride:
the largest violation, the l1 violation, the trial step and the trust radius at every
iteration (a plot, ``docs/convergence.png``), the local rate of convergence, and which rows'
curvature the linear model misses; each scene solved twice, with the rows linearized (the
default) and with the constraints' curvature in the subproblem (``curvature=True``,
:mod:`wholebody.trajopt.curvature`), one after the other in one process.

    python benchmarks/convergence.py [--save]    # --save: benchmarks/results/convergence.json

The local rate is the factor by which the largest violation falls per iteration, fitted
(least squares on its logarithm against the iteration) over the accepted iterations after it
first falls below 1e-3: a rate near 1 is linear convergence set by the trust radius, the rate a step
with the constraints' curvature in its model (a sequential quadratic program) would improve.

The curvature the model misses: at the iterate halfway through the solve (the solve stopped
there, the same path), one subproblem step d is taken as SCP takes it, and the second-order
remainder c(x + d) - c(x) - J d of every row is summed (l1) by row group: the part of the
merit the linearization cannot see, by the rows it comes from.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from machine import save, where

from wholebody import trajopt
from wholebody.scenarios import atlas_running, littledog_gaits
from wholebody.trajopt import scp as S
from wholebody.trajopt.sparsity import FixedPattern

ROOT = Path(__file__).resolve().parents[1]
PLOT = ROOT / "docs" / "convergence.png"
SCENES = {"littledog/running_trot": lambda: littledog_gaits.build("running_trot"),
          "atlas/running": lambda: atlas_running.build()}
LOCAL = 1e-3        # the rate is fitted below this largest violation
MODELS = {"linear": False, "curvature": True}      # the subproblem's model of the rows: solve_scp(curvature=)


def local_rate(history: list[dict]) -> float | None:
    """The per-iteration factor of the largest violation, fitted over the accepted iterations
    after it first falls below LOCAL (None: fewer than three such iterations)."""
    below = [h for h in history if h["accepted"] and h["violation"] > 0]
    first = next((i for i, h in enumerate(below) if h["violation"] < LOCAL), None)
    if first is None or len(below) - first < 3:
        return None
    its = np.array([h["iteration"] for h in below[first:]], float)
    slope = np.polyfit(its, np.log([h["violation"] for h in below[first:]]), 1)[0]
    return float(np.exp(slope))


def scp_step(tr, x, radius: float, weight: float) -> np.ndarray:
    """SCP's subproblem step d from x at trust radius ``radius`` and penalty ``weight``."""
    scp = S.SCP(tr, x)
    nl = tr.nonlinear(x)
    out = scp.step(x, nl[0], scp.jacobian(nl), radius * S.trust_scale(tr), weight)
    if out is None:
        raise RuntimeError("the subproblem failed")
    return out[0] - x


def remainder_by_group(tr, x, d) -> dict[str, float]:
    """{row group: l1 of the second-order remainder c(x + d) - c(x) - J d of its rows}."""
    nl = tr.nonlinear(x)
    jac = FixedPattern(nl[1], nl[2], (nl[0].size, x.size)).csr(nl[3])
    remainder = np.abs(tr.nonlinear(x + d, jacobian=False)[0] - nl[0] - jac @ d)
    groups = np.asarray(tr.row_sets)
    return {str(g): float(remainder[groups == g].sum()) for g in dict.fromkeys(groups)}


def one(name: str, model: str) -> dict:
    tr, x0 = SCENES[name]()
    start = time.perf_counter()
    result = trajopt.solve(tr, x0, method="scp", progress=False, curvature=MODELS[model])
    wall = time.perf_counter() - start
    history = result.history
    half, remainder = max(1, len(history) // 2), None
    if not MODELS[model]:           # what the linear model misses
        stopped = trajopt.solve(tr, x0, method="scp", progress=False, max_iterations=half)
        at = stopped.history[-1]
        d = scp_step(tr, stopped.x, at["trust_radius"], at["penalty"])
        remainder = remainder_by_group(tr, stopped.x, d)
    accepted = [h for h in history if h["accepted"]]
    first = {level: next((h["iteration"] for h in accepted if h["violation"] < level), None)
             for level in (1e-3, 1e-6)}
    row = {"scene": name, "model": model, "status": result.status(), "iterations": len(history),
           "wall_s": wall, "cost": float(result.cost),
           "accepted": len(accepted), "corrected": sum(h["corrected"] for h in accepted),
           "at_trust_radius": sum(not h["inside"] for h in accepted),
           "first_below_1e-3": first[1e-3], "first_below_1e-6": first[1e-6],
           "local_rate": local_rate(history), "checkpoint": half, "remainder": remainder,
           "history": [{"iteration": int(h["iteration"]), "accepted": bool(h["accepted"]),
                        "corrected": bool(h["corrected"]), "inside": bool(h["inside"]),
                        **{k: float(h[k]) for k in ("violation", "l1_violation", "step", "trust_radius")}}
                       for h in history],
           "machine": where()}
    top = ""
    if remainder is not None:
        total = sum(remainder.values())
        top = "; remainder at {}: {}".format(half, ", ".join(
            f"{g} {v / total:.0%}" for g, v in sorted(remainder.items(), key=lambda i: -i[1])[:3]))
    rate = "-" if row["local_rate"] is None else f"{row['local_rate']:.3f}"
    print(f"{name:24s} {model:9s} {row['status']}, {row['iterations']} iterations, {wall:.1f} s, cost "
          f"{row['cost']:.6g} ({row['corrected']} of {row['accepted']} accepted steps corrected), below "
          f"1e-3 at {first[1e-3]}, 1e-6 at {first[1e-6]}, local rate {rate}{top}", flush=True)
    return row


def plot(rows: list[dict], path: Path) -> Path:
    """The violation (both models) and the step of each model against iteration, one column
    per scene."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    fig, axes = plt.subplots(1 + len(MODELS), len(scenes), figsize=(6 * len(scenes), 8.4), sharex="col",
                             squeeze=False)
    for col, scene in enumerate(scenes):
        top = axes[0, col]
        for i, row in enumerate(r for r in rows if r["scene"] == scene):
            h = row["history"]
            its = np.array([e["iteration"] for e in h])
            acc = np.array([e["accepted"] for e in h])
            cor = np.array([e["corrected"] for e in h])
            top.semilogy(its, [e["violation"] for e in h], label=f"largest violation, {row['model']} "
                         f"({row['iterations']} iterations)")
            top.semilogy(its, [e["l1_violation"] for e in h], label=f"l1 violation, {row['model']}",
                         alpha=0.6)
            bottom = axes[1 + i, col]
            step = np.maximum([e["step"] for e in h], 1e-12)
            bottom.semilogy(its[acc & ~cor], step[acc & ~cor], "o", ms=3, label="accepted")
            bottom.semilogy(its[acc & cor], step[acc & cor], "o", ms=3, label="accepted, corrected")
            bottom.semilogy(its[~acc], step[~acc], "x", ms=3, color="0.5", label="rejected")
            bottom.semilogy(its, [e["trust_radius"] for e in h], color="k", lw=0.8, label="trust radius")
            bottom.set_ylabel(f"largest |dx| / trust scale, {row['model']}")
            bottom.legend(loc="lower left", fontsize=8)
        top.axhline(1e-6, color="0.5", lw=0.8, ls=":")
        top.set_title(scene)
        top.legend(loc="upper right", fontsize=8)
        axes[-1, col].set_xlabel("SCP iteration")
    axes[0, 0].set_ylabel("violation")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--save", action="store_true",
                        help="write benchmarks/results/convergence.json and docs/convergence.png")
    args = parser.parse_args()
    rows = [one(name, model) for name in SCENES for model in MODELS]
    if args.save:
        print(f"wrote {plot(rows, PLOT)}")
        print(f"wrote {save('convergence', {'rows': rows})}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
