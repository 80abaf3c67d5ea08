"""Trajectory optimization with centroidal dynamics and full kinematics.

``transcription.Transcription`` builds the nonlinear program (variables, centroidal dynamics,
kinematic coupling, integration, contact schedule, friction cones or pyramids, costs) with an
analytic sparse Jacobian checked against finite differences; ``solve`` runs sequential convex
programming (``scp``, the default: l1 penalty, trust region, second-order correction, the
convex subproblem compiled once), IPOPT (``ipopt``, interior point with a limited-memory
Hessian model) or SLSQP (``slsqp``, small problems) on it, and names the violated constraint
sets when it fails.

Measured (2 cores, ``python benchmarks/littledog_gaits.py``; SCP and IPOPT from the same
kinematic guesses of ``scenarios.littledog_gaits``, every constraint set within 1e-6):

=============  ===========================  ===========================  ============
gait           SCP                          IPOPT                        pydrake/SNOPT
=============  ===========================  ===========================  ============
walking_trot   92 iterations, 25 s          282 iterations, 11 s         6.6 s
running_trot   164 iterations, 44 s         288 iterations, 11 s         23.6 s
rotary_gallop  122 iterations, 80 s         713 iterations, 77 s         111 s
bound          101 iterations, 69 s         445 iterations, 38 s         fails
=============  ===========================  ===========================  ============

(SNOPT: the Underactuated course's LittleDog notebook, whose motions are not dynamically
feasible by its own account.) One SCP iteration takes 0.11 / 0.25 / 0.40-0.56 s (two runs)
at N = 21 / 41 / 81 knots; compiling the subproblem once takes 2.4 / 8.3 / 34 s. SCP's time
is mostly Clarabel's: ~0.1 s per convex solve at 21 knots, about two solves per iteration.
The DART floating-base residual of the planned walking trot falls from 0.22 m g at 21 knots
to 0.13 at 41.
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
    result = solvers[method](problem, x0, **options)
    result.cost_terms = problem.cost_terms(result.x)
    if not result.success:
        tolerance = options.get("tolerance", 1e-6)
        worst = ", ".join(f"{name} ({value:.1e})" for name, value in result.violation.items()
                          if value > tolerance)
        result.message += f"; violated (tolerance {tolerance:g}): {worst}"
    return result
