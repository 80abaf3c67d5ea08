"""Trajectory optimization with centroidal dynamics and full kinematics.

``transcription.Transcription`` builds the nonlinear program (variables, centroidal dynamics,
kinematic coupling, integration, contact schedule, friction cones or pyramids, costs) with an
analytic sparse Jacobian checked against finite differences; ``solve`` runs sequential convex
programming (``scp``, the default: l1 penalty, trust region, second-order correction, the
convex subproblem built once as Clarabel matrices and updated in place), IPOPT (``ipopt``,
interior point with a limited-memory Hessian model) or SLSQP (``slsqp``, small problems) on
it, and names the violated constraint sets when it fails.

Measured (2 cores, Intel Xeon, ``python benchmarks/littledog_gaits.py``, SCP and IPOPT one
after the other from the same kinematic guesses of ``scenarios.littledog_gaits``, while the
Underactuated course's LittleDog notebook, pydrake 1.51 with SNOPT at its full limits, ran
beside them on the other core; every constraint set within 1e-6, the mirrored gaits tied in
every velocity; the residual is the plan certificate's whole-body floating-base residual):

=============  ==================================  ==================================  ====================
gait           SCP (the default)                   IPOPT                               pydrake/SNOPT
=============  ==================================  ==================================  ====================
walking_trot   33 iterations, 3.1 s, 0.019 m g     202 iterations, 4.1 s, 0.021 m g    10.0 s
running_trot   84 iterations, 12.0 s, 0.060 m g    267 iterations, 5.2 s, 0.287 m g    33.8 s (major limit)
rotary_gallop  66 iterations, 23.1 s, 0.115 m g    371 iterations, 22.0 s, 0.088 m g   166 s
bound          52 iterations, 16.8 s, 0.218 m g    336 iterations, 17.2 s, 0.152 m g   fails (18 s)
=============  ==================================  ==================================  ====================

SCP takes 0.31, 0.36 and 0.14 of SNOPT's time on the first three. SNOPT's motions are not
dynamically feasible by the notebook's own account, and its running trot ends at its limit of
200 major iterations (SNOPT info 3). IPOPT's running trot converges with a residual of
0.287 m g, above the certificate's threshold of 0.25 m g: a converged plan that the
certificate fails.

Measured alone afterwards, one SCP iteration takes 0.067 / 0.135 / 0.164 s at N = 21 / 41 /
81 knots (the walking trot refined). Building the
Clarabel subproblem takes 0.08 / 0.16 / 0.20 s, the first solve included. The CVXPY statement
of the same subproblem takes 0.097 / 0.208 / 0.280 s per iteration, and its compile 1.6 / 5.7 /
21.5 s. The nonlinear rows of all knots are evaluated at once (``wholebody.knot_kinematics``;
collision pairs go to DART only where their bounding volumes come near): 2.7 ms with the
Jacobian, 1.5 ms without, on the walking trot; 4.4 and 2.9 ms on the gallop with its
self-collision rows.
The residual does not shrink as N grows on these plans; with the optional joint-acceleration
cost (``Transcription(Q_joint_acc=...)``) it is 2 to 9 times smaller and does
(``docs/scenes/littledog.md``).
"""


from .solvers import SOLVERS, SolverError, solve

__all__ = ["SOLVERS", "SolverError", "solve"]
