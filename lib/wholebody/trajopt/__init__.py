"""Trajectory optimization with centroidal dynamics and full kinematics.

``transcription.Transcription`` builds the nonlinear program (variables, centroidal dynamics,
kinematic coupling, integration, contact schedule, friction cones or pyramids, costs) with an
analytic sparse Jacobian checked against finite differences; ``solve`` runs sequential convex
programming (``scp``, the default: l1 penalty, trust region, second-order correction, the
convex subproblem built once as Clarabel matrices and updated in place), IPOPT (``ipopt``,
interior point with a limited-memory Hessian model) or SLSQP (``slsqp``, small problems) on
it, and names the violated constraint sets when it fails. Their times and iterations on every
scene: ``docs/benchmarks.md``.
"""

from .solvers import SOLVERS, SolverError, solve

__all__ = ["SOLVERS", "SolverError", "solve"]
