"""The figures every planning benchmark records for one solve, and the line it prints."""

from __future__ import annotations

from wholebody.verify import airborne_knots, longest_run


def plan_record(robot, method: str, result, traj, report, **extra) -> dict:
    """Solver, convergence, time, iterations, violation, cost, longest flight (knots with every
    contact point off its surfaces), the certificate's floating-base residual and verdict, and
    ``extra`` figures."""
    return {"method": method, "converged": bool(result.success and result.converged),
            "feasible": result.success, "solve_s": result.time_s, "iterations": result.iterations,
            "max_violation": result.max_violation, "cost": result.cost,
            "flight_knots": longest_run(airborne_knots(robot, traj)),
            "base_residual_mg": report.value("inverse dynamics floating-base residual"),
            "certificate_passed": report.passed, **extra}


def print_record(label: str, record: dict, result, report, extra: str = "") -> None:
    """One line: ``label``, the record's figures, ``extra``, the certificate's verdict."""
    verdict = "passed" if report.passed else "FAILED: " + ", ".join(report.failed())
    print(f"{label} {record['method']:5s} {result.status():32s} {record['solve_s']:6.1f} s  "
          f"{record['iterations']:4d} it  violation {record['max_violation']:.1e}  "
          f"cost {record['cost']:.5g}  flight knots {record['flight_knots']}  "
          f"floating-base residual {record['base_residual_mg']:.3f} m g  {extra}certificate {verdict}",
          flush=True)
