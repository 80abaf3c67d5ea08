"""Microseconds per call of the kinematic quantities a planner evaluates at every knot.

    python benchmarks/kinematics.py [--calls 1000]

For each robot: A(q); all contact-point Jacobians; the COM Jacobian; d(A v)/dq. Each call
sets a new random configuration (so nothing is served from DART's caches); the figure is the
median over the calls. The last line is one JSON object:
{ROBOT: {"A_us", "contact_jacobians_us", "com_jacobian_us", "dAv_dq_us"}}.
Targets for Atlas: A(q) plus all sole-point Jacobians under 200 us, d(A v)/dq under 2 ms.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import wholebody
from wholebody import kinematics as K


def median_us(fun, states) -> float:
    times = []
    for q, v in states:
        start = time.perf_counter()
        fun(q, v)
        times.append(time.perf_counter() - start)
    return float(np.median(times) * 1e6)


def bench(name: str, calls: int) -> dict[str, float]:
    robot = wholebody.load_robot(name)
    states = wholebody.testing.random_states(robot, n=calls, seed=0)
    points = robot.all_contact_points()
    feet = [p for s, pts in robot.contact_points.items() for p in pts if "hand" not in s]
    feet = list({p.name: p for p in feet}.values())
    out = {
        "A_us": median_us(lambda q, v: K.centroidal_momentum_matrix(robot, q), states),
        "contact_jacobians_us": median_us(lambda q, v: K.contact_jacobians(robot, q, points), states),
        "com_jacobian_us": median_us(lambda q, v: K.com_jacobian(robot, q), states),
        "dAv_dq_us": median_us(lambda q, v: K.centroidal_momentum_dq(robot, q, v), states),
        "A_plus_sole_jacobians_us": median_us(
            lambda q, v: (K.centroidal_momentum_matrix(robot, q), K.contact_jacobians(robot, q, feet)),
            states),
    }
    print(f"{name:10s} nv={robot.nv:2d}  contact points={len(points):2d} (feet {len(feet)})  " +
          "  ".join(f"{k}={v:7.1f}" for k, v in out.items()))
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=1000)
    args = parser.parse_args()
    results = {name: bench(name, args.calls) for name in ("atlas", "littledog")}
    atlas = results["atlas"]
    print(f"Atlas targets: A + sole Jacobians {atlas['A_plus_sole_jacobians_us']:.0f} us (< 200): "
          f"{atlas['A_plus_sole_jacobians_us'] < 200};  d(Av)/dq {atlas['dAv_dq_us']:.0f} us (< 2000): "
          f"{atlas['dAv_dq_us'] < 2000}")
    print(json.dumps(results))


if __name__ == "__main__":
    main()
