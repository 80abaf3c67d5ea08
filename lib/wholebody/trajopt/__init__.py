"""Trajectory optimization with centroidal dynamics and full kinematics.

``transcription.Transcription`` builds the nonlinear program (variables, centroidal dynamics,
kinematic coupling, integration, contact schedule, friction cones or pyramids, costs) with an
analytic sparse Jacobian checked against finite differences; ``solve`` runs sequential convex
programming (``scp``, the default: l1 penalty, trust region, second-order correction, the
convex subproblem compiled once), IPOPT (``ipopt``, interior point with a limited-memory
Hessian model) or SLSQP (``slsqp``, small problems) on it, and names the violated constraint
sets when it fails.

Measured (2 cores, ``python benchmarks/littledog_gaits.py``, one run with both solvers side by
side; SCP and IPOPT from the same kinematic guesses of ``scenarios.littledog_gaits``, every
constraint set within 1e-6):

=============  ===========================  ===========================  ============
gait           SCP (the default)            IPOPT                        pydrake/SNOPT
=============  ===========================  ===========================  ============
walking_trot   27 iterations, 5.5 s         293 iterations, 5.9 s        6.6 s
running_trot   83 iterations, 18.4 s        275 iterations, 5.1 s        23.6 s
rotary_gallop  64 iterations, 36.0 s        625 iterations, 45.5 s       111 s
bound          57 iterations, 35.7 s        411 iterations, 24.3 s       fails
=============  ===========================  ===========================  ============

(SNOPT: the Underactuated course's LittleDog notebook, whose motions are not dynamically
feasible by its own account, measured on this machine class, not in the same run.) Both
solvers are within SNOPT's times on all four gaits. SCP's time is Clarabel's: about two convex
solves per iteration (the second-order correction), 0.06 to 0.1 s each at 21 knots. One SCP
iteration takes 0.10-0.16 / 0.23 / 0.25-0.30 s at N = 21 / 41 / 81 knots (two runs);
compiling the subproblem once takes 1.8-2.0 / 6.0-6.9 / 22-23 s. The nonlinear rows of all
knots are evaluated at once (``wholebody.knot_kinematics``; collision pairs go to DART only
where their bounding volumes come near): 2.7 ms with the Jacobian, 1.5 ms without, on the
walking trot; 4.4 and 2.9 ms on the gallop with its self-collision rows.
The DART floating-base residual of the planned walking trot falls from 0.22 m g at 21 knots
to 0.13 at 41.
"""


from .solvers import SOLVERS, SolverError, solve

__all__ = ["SOLVERS", "SolverError", "solve"]
