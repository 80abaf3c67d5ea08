"""Trajectory optimization with centroidal dynamics and full kinematics.

Work in progress. ``transcription.Transcription`` builds the nonlinear program (variables,
centroidal dynamics, kinematic coupling, integration, contact schedule, friction cones, costs)
with an analytic sparse Jacobian checked against finite differences; ``scp.solve_scp`` solves
it by sequential convex programming. Measured: a LittleDog problem of 6 knots (one foot lifted
and put down) converges to 1e-8 in about 30 iterations (2 s); the walking trot (21 knots,
1,343 variables) creeps from 1e-1 to about 8e-4 in 150 iterations (45 s) and does not reach
1e-6: the linear model of the bilinear rows (h v, (p - r) x F) is poor, the trust region
shrinks, and the steps become small. ``scenarios.littledog_gaits`` holds the gait tables.
"""


def solve(problem, x0, method: str = "scp", **options):
    """Solve a :class:`~wholebody.trajopt.transcription.Transcription` from x0 with
    ``method`` "scp" (sequential convex programming, the default) or "slsqp" (small problems)."""
    from .scp import solve_scp
    from .slsqp import solve_slsqp

    solvers = {"scp": solve_scp, "slsqp": solve_slsqp}
    if method not in solvers:
        from .transcription import TranscriptionError

        raise TranscriptionError(f"unknown solver {method!r}; solvers: {sorted(solvers)}")
    return solvers[method](problem, x0, **options)
