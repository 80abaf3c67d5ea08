"""Trajectory optimization with centroidal dynamics and full kinematics.

Work in progress. ``transcription.Transcription`` builds the nonlinear program (variables,
centroidal dynamics, kinematic coupling, integration, contact schedule, friction cones, costs)
with an analytic sparse Jacobian checked against finite differences; ``solve`` runs sequential
convex programming (``scp``, the default) or SLSQP (``slsqp``, small problems) on it.

Measured (2 cores, ``python benchmarks/littledog_gaits.py``): a LittleDog problem of 4 to 6
knots (one foot lifted and put down) converges to 1e-6 by both solvers with the same optimal
cost. The walking trot (21 knots, 1,343 variables) converges in 86 SCP iterations, about 16 s,
from the kinematic initial guess of ``initial_guess.kinematic_guess`` (DART floating-base
residual 0.13 m g at 21 knots); pydrake/SNOPT takes 6.6 s on the course's version. The running
trot, rotary gallop and bound build (``scenarios.littledog_gaits``) but do not converge: the
running trot stalls at a violation of 5.6e-3 after 300 iterations (the base-height integration
at take-off against the stance legs' reach), the gallop and bound were at 8.6e-3 and 2.7e-3
after about 90 iterations when stopped. With the 2014 planner's scheme (``scheme="original"``)
the walking trot converges too, but its plan is not consistent with rigid-body dynamics, which
is why it is not the default.
"""


def solve(problem, x0, method: str = "scp", **options):
    """Solve a :class:`~wholebody.trajopt.transcription.Transcription` from x0 with
    ``method`` "scp" (sequential convex programming, the default), "ipopt" (interior point
    with a limited-memory Hessian model) or "slsqp" (small problems)."""
    from .ipopt import solve_ipopt
    from .scp import solve_scp
    from .slsqp import solve_slsqp

    solvers = {"scp": solve_scp, "ipopt": solve_ipopt, "slsqp": solve_slsqp}
    if method not in solvers:
        from .transcription import TranscriptionError

        raise TranscriptionError(f"unknown solver {method!r}; solvers: {sorted(solvers)}")
    return solvers[method](problem, x0, **options)
