"""Trajectory optimization with centroidal dynamics and full kinematics.

Work in progress. ``transcription.Transcription`` builds the nonlinear program (variables,
centroidal dynamics, kinematic coupling, integration, contact schedule, friction cones, costs)
with an analytic sparse Jacobian checked against finite differences; ``solve`` runs sequential
convex programming (``scp``, the default) or SLSQP (``slsqp``, small problems) on it.

Measured (2 cores, ``python benchmarks/littledog_gaits.py``): a LittleDog problem of 4 to 6
knots (one foot lifted and put down) converges to 1e-6 by both solvers with the same optimal
cost. The walking trot (21 knots, 1,343 variables) converges with the default scheme in 177
SCP iterations, 40 s (every constraint set within 2e-8; DART floating-base residual 0.21 m g
at these 21 knots); pydrake/SNOPT takes 6.6 s on the course's version. The running trot does
not converge (violation 5.6e-3 after 300 iterations, 95 s). With the 2014 planner's scheme
(``scheme="original"``) the walking trot converges too (146 iterations, 41 s), but its plan is
not consistent with rigid-body dynamics (DART floating-base residual 2.1 m g, A(q) v and the
planned momentum 0.37 kg m/s apart), which is why it is not the default. Missing: convergence
of the running gaits, the rotary gallop and bound (non-symmetric periodicity, self-collision),
``wholebody plan``, the Fig. 7 notebook.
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
