"""The paper's contact scheme against the consistent one, measured on the four LittleDog gaits:
each planned with the paper's (``contact_forces="knot"``, a force at every stance knot, and
``sphere_contact="held"``, the foot sphere's centre held) and with the default (forces over
whole intervals in stance, the feet rolling where they push, then the residual held:
``gaits.plan``), side by side in one run: iterations and solve time over every solve, cost,
and the certificate's rows for a force off its surface, slip and the residual, then each plan
replayed in DART for three strides under the whole-body QP.

    python benchmarks/contact_forces.py [--gait NAME ...] [--save]  # --save: into results/contact_forces.json
"""

from __future__ import annotations

import argparse
import sys

from machine import merge, where

import wholebody
from wholebody import replay
from wholebody.scenarios import littledog_gaits as gaits

GAITS = ("walking_trot", "running_trot", "rotary_gallop", "bound")
SCHEMES = {"paper": {"contact_forces": "knot", "sphere_contact": "held", "residual_bound": 0.0},
           "default": {"contact_forces": "interval", "sphere_contact": "rolling",
                       "residual_bound": None}}      # the gait's (gaits.RESIDUAL_BOUNDS)
CYCLES = 3


def one(robot, gait: str, scheme: str) -> dict:
    options = dict(SCHEMES[scheme])
    bound = options.pop("residual_bound")
    tr, x0 = gaits.build(gait, robot, **options)
    log = gaits.plan(tr, x0, bound, progress=False)
    result = log.result
    plan = tr.trajectory(result.x)
    report = gaits.certificate(tr, plan)
    strides = gaits.stride_cycles(plan, gait, CYCLES)
    span = float(strides.t[-1] - strides.t[0])
    sim = replay.simulate(robot, strides, "qp", period=span / CYCLES)
    position, orientation = sim.cycle_errors()[-1]
    row = {"gait": gait, "scheme": scheme, **SCHEMES[scheme], "status": result.status(),
           "iterations": log.iterations, "solve_s": log.time_s, "cost": float(result.cost),
           "off_surface_m": report.value("force over an interval with its point off its surface"),
           "slip_m_s": report.value("slip where a force acts"),
           "residual_force_mg": report.value("floating-base residual force"),
           "replayed_s": float(sim.t[-1] - sim.t[0]), "reference_s": span, "fell": bool(sim.stopped),
           "position_error_m": float(position), "orientation_error_deg": float(orientation),
           "machine": where()}
    print(f"{gait:14s} {scheme:8s} {row['iterations']:4d} it {row['solve_s']:6.1f} s  cost {row['cost']:.6g}"
          f"  off its surface {1e3 * row['off_surface_m']:5.1f} mm"
          f"  slip {1e3 * row['slip_m_s']:5.1f} mm/s"
          f"  residual {row['residual_force_mg']:.3f} m g"
          f"  replay {row['replayed_s']:.3f} of {span:.3f} s" + ("  fell" if sim.stopped else ""), flush=True)
    return row


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gait", nargs="+", choices=GAITS, default=list(GAITS), help="gaits (default: all)")
    parser.add_argument("--save", action="store_true",
                        help="merge the rows into benchmarks/results/contact_forces.json")
    args = parser.parse_args()
    robot = wholebody.load_robot("littledog")
    rows = [one(robot, gait, scheme) for gait in args.gait for scheme in SCHEMES]
    if args.save:
        path = merge("contact_forces", rows, lambda r: (r["gait"], r["scheme"]),
                     lambda r: (GAITS.index(r["gait"]), list(SCHEMES).index(r["scheme"])), {"cycles": CYCLES})
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
