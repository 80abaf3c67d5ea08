"""Trajectory optimization with centroidal dynamics and full kinematics.

``transcription.Transcription`` builds the nonlinear program (variables, centroidal dynamics,
kinematic coupling, integration, contact schedule, friction cones or pyramids, costs) with an
analytic sparse Jacobian checked against finite differences; ``solve`` runs sequential convex
programming (``scp``, the default: l1 penalty, trust region, second-order correction, the
convex subproblem compiled once), IPOPT (``ipopt``, interior point with a limited-memory
Hessian model) or SLSQP (``slsqp``, small problems) on it, and names the violated constraint
sets when it fails.

Measured (2 cores, Intel Xeon, ``python benchmarks/littledog_gaits.py``, one run with both
solvers side by side; SCP and IPOPT from the same kinematic guesses of
``scenarios.littledog_gaits``, every constraint set within 1e-6, the mirrored gaits tied in
every velocity; the residual is the plan certificate's whole-body floating-base residual):

=============  ==================================  ==================================  ============
gait           SCP (the default)                   IPOPT                               pydrake/SNOPT
=============  ==================================  ==================================  ============
walking_trot   33 iterations, 6.3 s, 0.019 m g     202 iterations, 4.2 s, 0.021 m g    6.6 s
running_trot   84 iterations, 19.3 s, 0.060 m g    267 iterations, 5.2 s, 0.287 m g    23.6 s
rotary_gallop  66 iterations, 42.0 s, 0.115 m g    371 iterations, 22.0 s, 0.088 m g   111 s
bound          45 iterations, 26.5 s, 0.221 m g    336 iterations, 17.2 s, 0.152 m g   fails
=============  ==================================  ==================================  ============

(SNOPT: the Underactuated course's LittleDog notebook, whose motions are not dynamically
feasible by its own account, measured on this machine class, not in the same run.) IPOPT's
running trot converges with a residual of 0.287 m g, above the certificate's threshold of
0.25 m g: a converged plan that the certificate fails. One SCP iteration takes 0.10 / 0.21 /
0.32 s at N = 21 / 41 / 81 knots; compiling the subproblem once takes 1.5 / 5.5 / 20.3 s. The
nonlinear rows of all knots are evaluated at once (``wholebody.knot_kinematics``; collision
pairs go to DART only where their bounding volumes come near): 2.7 ms with the Jacobian, 1.5
ms without, on the walking trot; 4.4 and 2.9 ms on the gallop with its self-collision rows.
The residual does not shrink as N grows on these plans; with the optional joint-acceleration
cost (``Transcription(Q_joint_acc=...)``) it is 2 to 9 times smaller and does
(``docs/scenes/littledog.md``).
"""


from .solvers import SOLVERS, SolverError, solve

__all__ = ["SOLVERS", "SolverError", "solve"]
