"""Static equilibrium of the whole robot: the posture, the contact forces and the joint
torques with which it stands still, or hangs (the fixed point that seeds the monkey-bar
swings of the 2014 planner).

The robot is at rest (v = 0, v' = 0) with point forces f_i at its supports, each on a
:mod:`wholebody.surfaces` surface. Rigid-body dynamics at rest reads

    g(q) = S^T tau + sum_i J_i(q)^T f_i

(g the generalized gravity force, S the selection of the actuated joints, J_i the point
Jacobians). Its six floating-base rows are the statics of the whole body: the forces carry
the weight and have no moment about the COM,

    sum_i f_i = m g e_z,     sum_i (p_i(q) - com(q)) x f_i = 0,

and its joint rows give the torques, tau = [g(q) - sum_i J_i^T f_i]_joints. The problem is

    minimize    1/2 sum_j R_j (tau_j / 100 N m)^2 (+ a posture cost, if asked)
    subject to  the six statics rows; each support on its surface (a plane: on it; a bar: on
                its axis, within its length) with its force in the surface's cone (a plane's
                friction cone, a bar's force bound); the kinematic constraints given
                (:mod:`wholebody.constraints`: gaze, COM bounds, posture, symmetry); joint
                limits; with ``torque_limits``, every |tau_j| within its effort limit,

over q and the forces, solved by :class:`~wholebody.ik.InverseKinematics` (SLSQP): the forces
are the auxiliary variables of :class:`StaticEquilibrium`, the torque cost is
:class:`TorqueCost`. The statics rows have analytic Jacobians. The torques come from DART's
inverse dynamics (:func:`wholebody.verify.inverse_dynamics` at v = v' = 0), and their
derivative in q from central differences of it (2 nq calls, a few milliseconds for Atlas):
the second derivatives of the kinematics that an analytic one needs are not in the package.

After SLSQP, :func:`solve` zeroes the six statics rows by a Gauss-Newton step over q and the
forces (:meth:`StaticEquilibrium.polish`; SLSQP leaves its equalities within a band of 1e-7),
so that the floating-base residual that DART's inverse dynamics reports, an independent
computation, is at rounding level (the check of :class:`FixedPoint`: at most 1e-9 m g).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import kinematics as K
from .constraints.base import Constraint, ConstraintError
from .errors import positive_number
from .ik import InverseKinematics
from .robot import ContactPoint, Robot
from .spatial import skew
from .surfaces import check_surface
from .verify import inverse_dynamics

RESIDUAL_TOLERANCE = 1e-9       # [m g] the floating-base residual a fixed point may show
# The torque rows hold |tau| within (1 - TORQUE_MARGIN) of each limit: the polish of the statics
# rows after SLSQP moved a torque at its limit by up to 1.4e-5 of it (measured on the salmon
# ladder's fixed point), which must not push it over.
TORQUE_MARGIN = 1e-4
# SLSQP's steps are bounded only by the variables' bounds (it has no trust region), and a
# floating base and contact forces have none: from the monkey-bar and salmon-ladder seeds with
# the joints moved by 1e-3 rad, its second and third steps moved the base by 15 rad and 109 m,
# a later one the forces by 2.7e4 m g (measured), and no solve recovered. The fixed point's
# variables are boxed instead: each force component within FORCE_BOUND m g, the base within
# BASE_REACH of the seed (metres for its position, radians for its rotation coordinates).
# Neither binds at a fixed point: statics.solve reports a bound that does as an error.
FORCE_BOUND = 10.0
BASE_REACH = 1.0


class StaticsError(ConstraintError):
    """An ill-posed static-equilibrium problem (names the offending setting)."""


def support_point(robot: Robot, name: str) -> ContactPoint:
    """The contact point, or the origin of the frame, called ``name``."""
    for p in robot.all_contact_points():
        if p.name == name:
            return p
    body, offset = robot.point_on_body(name)     # raises UnknownNameError with the valid names
    return ContactPoint(name, body, np.asarray(offset, float))


class StaticEquilibrium(Constraint):
    """The statics of the whole body at rest, with the support forces as auxiliary variables
    (3 per support, in units of m g, world axes).

    Rows, in this order:

    * ``sum_i f_i - e_z = 0`` [m g] and ``sum_i (p_i - com) x f_i = 0`` [m g x 1 m];
    * per support, its placement on its surface [m] (:meth:`~wholebody.surfaces.Plane.
      placement`: equalities, and a bar's two length inequalities);
    * per support, its force cone [(m g)^2]: a plane's n . f >= 0 and
      (mu n . f)^2 - |T f|^2 >= 0 (T its tangents), a bar's (force_max / m g)^2 - |f|^2 >= 0;
    * with ``torque_limits``, (1 - TORQUE_MARGIN) -+ tau_j / limit_j >= 0 for every joint with
      a finite effort limit [ratio].
    """

    units = "m g, m"

    def __init__(self, robot: Robot, supports: dict, torque_limits: bool = False,
                 name: str = "static equilibrium"):
        if not robot.has_floating_base:
            raise StaticsError(f"robot {robot.name!r} has no floating base: its statics need no support")
        if not supports:
            raise StaticsError("a static equilibrium needs at least one support (a contact point or "
                               "frame on a surface), got none: with no contact nothing carries the weight")
        self.points, self.surfaces = [], []
        for point, surface in supports.items():
            self.points.append(support_point(robot, point))
            self.surfaces.append(check_surface(surface, f"the surface of support {point!r}"))
        self.mg = robot.mass * 9.81
        self.num_aux = 3 * len(self.points)
        lower, upper = [np.zeros(6)], [np.zeros(6)]
        self._placement = []
        for p, surface in zip(self.points, self.surfaces, strict=True):
            d_eq_m, d_eq, d_in_m, d_in = surface.placement([p.radius])
            self._placement.append((np.vstack([d_eq_m, d_in_m]), np.r_[d_eq[0], d_in[0]], len(d_eq_m)))
            lower.append(np.r_[np.zeros(len(d_eq_m)), np.zeros(len(d_in_m))])
            upper.append(np.r_[np.zeros(len(d_eq_m)), np.full(len(d_in_m), np.inf)])
        for surface in self.surfaces:
            rows = len(surface.smooth_force_rows(np.zeros(3))[0])
            lower.append(np.zeros(rows))
            upper.append(np.full(rows, np.inf))
        limits = robot.effort_limits[6:]
        limited = np.isfinite(limits) & (limits > 0)
        self.limited = np.flatnonzero(limited) if torque_limits else np.zeros(0, int)
        if torque_limits and not self.limited.size:
            raise StaticsError(f"robot {robot.name!r} has no finite effort limits to hold the torques within")
        lower.append(np.zeros(2 * self.limited.size))
        upper.append(np.full(2 * self.limited.size, np.inf))
        super().__init__(robot, name, np.concatenate(lower), np.concatenate(upper))

    @property
    def names(self) -> list[str]:
        return [p.name for p in self.points]

    def aux_bounds(self):
        """Each force component within FORCE_BOUND m g (see FORCE_BOUND)."""
        return np.full(self.num_aux, -FORCE_BOUND), np.full(self.num_aux, FORCE_BOUND)

    def aux_initial(self):
        """Each support carrying an equal share of the weight, straight up."""
        f = np.zeros((len(self.points), 3))
        f[:, 2] = 1.0 / len(self.points)
        return f.ravel()

    def statics(self, q, forces):
        """(rows (6,), Jacobian in q (6, nv) along q ⊕ δ, Jacobian in the forces (6, 3P)):
        the net force minus the weight [m g] and the net moment about the COM [m g x 1 m]."""
        f = np.asarray(forces, float).reshape(-1, 3)
        pos = K.contact_positions(self.robot, q, self.points)
        jp = K.contact_jacobians(self.robot, q, self.points).reshape(len(self.points), 3, -1)
        c, jc = K.com(self.robot, q), K.com_jacobian(self.robot, q)
        lever = pos - c
        g = np.r_[f.sum(axis=0) - np.array([0.0, 0.0, 1.0]), np.cross(lever, f).sum(axis=0)]
        jac_q = np.zeros((6, self.robot.nv))
        jac_f = np.zeros((6, self.num_aux))
        for i in range(len(self.points)):
            jac_q[3:] += skew(f[i]).T @ (jp[i] - jc)       # d(l x f) = -f x dl = skew(f)^T dl
            jac_f[:3, 3 * i:3 * i + 3] = np.eye(3)
            jac_f[3:, 3 * i:3 * i + 3] = skew(lever[i])
        return g, jac_q, jac_f

    def _tangent(self, qs, aux):
        q = qs[0]
        f = aux.reshape(-1, 3)
        g, jac_q, jac_f = self.statics(q, aux)
        values, jq, jf = [g], [jac_q], [jac_f]
        pos = K.contact_positions(self.robot, q, self.points)
        jp = K.contact_jacobians(self.robot, q, self.points).reshape(len(self.points), 3, -1)
        for i, (m, d, _) in enumerate(self._placement):
            values.append(m @ pos[i] - d)
            jq.append(m @ jp[i])
            jf.append(np.zeros((len(d), self.num_aux)))
        for i, surface in enumerate(self.surfaces):
            value, jac = surface.smooth_force_rows(f[i], self.mg)
            rows_f = np.zeros((len(value), self.num_aux))
            rows_f[:, 3 * i:3 * i + 3] = jac
            values.append(value)
            jq.append(np.zeros((len(rows_f), self.robot.nv)))
            jf.append(rows_f)
        if self.limited.size:
            value, jac_q_t, jac_f_t = self._torque_rows(q, aux, jp)
            values.append(value)
            jq.append(jac_q_t)
            jf.append(jac_f_t)
        return np.concatenate(values), [np.vstack(jq)], np.vstack(jf)

    def measured_violation(self, qs, aux=None) -> tuple[float, str]:
        """The rows' violation, the torque rows judged against the limits themselves (they are
        solved within 1 - TORQUE_MARGIN of them)."""
        g = self.values(qs, aux)
        if self.limited.size:
            g = g.copy()
            g[-2 * self.limited.size:] += TORQUE_MARGIN
        return self.violation(g), self.units

    def _torque_rows(self, q, aux, jp, step: float = 1e-6):
        """1 -+ tau_j / limit_j >= 0 for the joints with a finite limit: values, the Jacobian
        along q ⊕ δ (central differences of DART's inverse dynamics in the raw coordinates,
        mapped to the tangent) and in the forces (-J^T m g / limit)."""
        robot, joints = self.robot, self.limited
        scale = 1.0 / robot.effort_limits[6:][joints]
        ratio = self.joint_torques(q, aux)[joints] * scale
        raw = np.empty((joints.size, robot.nq))
        for k in range(robot.nq):
            e = np.zeros(robot.nq)
            e[k] = step
            raw[:, k] = (self.joint_torques(q + e, aux)[joints] - self.joint_torques(q - e, aux)[joints]) \
                * scale / (2 * step)
        tangent = raw @ np.linalg.inv(K.tangent_map(robot, q))
        jac_f = -self.mg * jp[:, :, 6 + joints].transpose(2, 0, 1).reshape(joints.size, -1) * scale[:, None]
        margin = 1.0 - TORQUE_MARGIN
        return (np.r_[margin - ratio, margin + ratio], np.vstack([-tangent, tangent]),
                np.vstack([-jac_f, jac_f]))

    def wrenches(self, forces) -> dict[str, np.ndarray]:
        """{support: force [N]} from the auxiliary variables (units of m g)."""
        f = np.asarray(forces, float).reshape(-1, 3) * self.mg
        return {p.name: f[i] for i, p in enumerate(self.points)}

    def joint_torques(self, q, forces) -> np.ndarray:
        """tau [N m] of the actuated joints that hold q at rest under these forces (DART's
        inverse dynamics at v = v' = 0)."""
        return inverse_dynamics(self.robot, q, np.zeros(self.robot.nv), np.zeros(self.robot.nv),
                                self.wrenches(forces)).joint_torques

    def polish(self, q, forces, steps: int = 5) -> tuple[np.ndarray, np.ndarray]:
        """(q, forces) moved by the least change that zeroes the six statics rows (Gauss-Newton,
        minimum-norm steps over q and the forces together): the solver leaves them within its
        band of 1e-7; after this they hold to rounding. The forces alone do not suffice: two
        point forces (two hands) cannot make a moment about the line through them."""
        q, f = np.array(q, float), np.array(forces, float)
        nq = self.robot.nq
        for _ in range(steps):
            g, jac_q, jac_f = self.statics(q, f)
            if np.abs(g).max() <= 1e-14:
                break
            jac = np.hstack([jac_q @ np.linalg.inv(K.tangent_map(self.robot, q)), jac_f])
            step = np.linalg.lstsq(jac, -g, rcond=None)[0]
            q, f = q + step[:nq], f + step[nq:]
        return q, f


class TorqueCost:
    """1/2 sum_j w_j (tau_j / scale)^2 over the actuated joints, tau the joint torques of a
    :class:`StaticEquilibrium` (the 2014 planner's u^T R u, divided by scale^2: the same
    minimizer, and SLSQP's steps stay well scaled; with scale = 1 N m the cost is in the
    thousands and SLSQP stopped on Atlas's hanging at its first steps). ``weights``: one number
    for every joint, or {joint name: weight} over a default of 1. ``scale`` [N m]."""

    def __init__(self, equilibrium: StaticEquilibrium, weights=1.0, scale: float = 100.0, step: float = 1e-6):
        robot = equilibrium.robot
        names = robot.dof_names[6:]
        if isinstance(weights, dict):
            unknown = sorted(set(weights) - set(names))
            if unknown:
                raise StaticsError(f"torque weights for unknown joints {unknown}; joints: {names}")
            w = np.array([float(weights.get(n, 1.0)) for n in names])
        else:
            w = np.full(len(names), float(weights))
        if not np.all(np.isfinite(w) & (w >= 0)):
            raise StaticsError(f"torque weights must be finite and >= 0, got {w.tolist()}")
        positive_number(scale, "the torque scale", StaticsError, unit="[N m]")
        self.equilibrium, self.weights, self.step = equilibrium, w / float(scale) ** 2, float(step)

    def value(self, q, forces) -> float:
        tau = self.equilibrium.joint_torques(q, forces)
        return 0.5 * float(tau @ (self.weights * tau))

    def gradient(self, q, forces) -> tuple[float, np.ndarray, np.ndarray]:
        """(value, gradient in the raw coordinates q (nq,), gradient in the forces (3P,))."""
        eq, robot = self.equilibrium, self.equilibrium.robot
        tau = eq.joint_torques(q, forces)
        wt = self.weights * tau
        jp = K.contact_jacobians(robot, q, eq.points).reshape(len(eq.points), 3, -1)[:, :, 6:]
        grad_f = -eq.mg * np.einsum("j,pij->pi", wt, jp).ravel()      # tau = g - sum J^T f mg
        grad_q = np.zeros(robot.nq)
        for k in range(robot.nq):
            e = np.zeros(robot.nq)
            e[k] = self.step
            diff = eq.joint_torques(q + e, forces) - eq.joint_torques(q - e, forces)
            grad_q[k] = wt @ diff / (2 * self.step)
        return 0.5 * float(tau @ wt), grad_q, grad_f


@dataclass
class FixedPoint:
    """A static equilibrium found by :func:`solve`."""

    q: np.ndarray
    forces: dict[str, np.ndarray]            # [N], world axes
    joint_torques: np.ndarray                # [N m], actuated joints in DOF order
    joint_names: list[str]
    base_residual_mg: float                  # DART's floating-base residual, in m g
    torque_ratio: float                      # the largest |tau| / effort limit
    worst_joint: str
    success: bool
    ik: object = field(repr=False, default=None)      # the IKResult

    def table(self) -> str:
        lines = [self.ik.table() if self.ik is not None else "",
                 f"floating-base residual (DART)  {self.base_residual_mg:.2e} m g  (at most "
                 f"{RESIDUAL_TOLERANCE:.0e})",
                 f"largest torque / effort limit  {self.torque_ratio:.3f}  ({self.worst_joint})"]
        lines += [f"force at {name}: {np.round(f, 1).tolist()} N" for name, f in self.forces.items()]
        return "\n".join(line for line in lines if line)


def solve(robot: Robot, supports: dict, constraints=(), torque_weights=1.0, q_seed=None, forces_seed=None,
          posture_weight: float = 0.0, q_nominal=None, max_iterations: int = 500,
          torque_limits: bool = False) -> FixedPoint:
    """The static equilibrium of ``robot`` on ``supports`` ({point or frame name: surface})
    that minimizes the joint torques (:class:`TorqueCost`) under the kinematic ``constraints``;
    see the module docstring. ``forces_seed``: {support: force [N]} (default: the weight shared
    equally, straight up). ``torque_limits``: hold every joint torque within its effort limit
    (rows of :class:`StaticEquilibrium`)."""
    equilibrium = StaticEquilibrium(robot, supports, torque_limits)
    aux0 = equilibrium.aux_initial()
    if forces_seed is not None:
        unknown = sorted(set(forces_seed) - set(equilibrium.names))
        if unknown:
            raise StaticsError(f"force seeds for {unknown}, which are not supports; supports: "
                               f"{equilibrium.names}")
        f0 = aux0.reshape(-1, 3)
        for i, name in enumerate(equilibrium.names):
            if name in forces_seed:
                f0[i] = np.asarray(forces_seed[name], float) / equilibrium.mg
        aux0 = f0.ravel()
    if q_seed is None:
        q_seed = robot.nominal_posture() if q_nominal is None else np.asarray(q_nominal, float)
    if constraints:         # the kinematic constraints first, near the seed, with no forces
        placed = InverseKinematics(robot, list(constraints), q_nominal=q_seed, posture_weight=1.0)
        _box_base(placed, q_seed)
        q_seed = _solve_restarting(placed, None, q_seed, None, max_iterations).q
    if torque_limits:       # then without the torque rows: far from equilibrium they are incompatible
        free = StaticEquilibrium(robot, supports)
        first = InverseKinematics(robot, [*constraints, free], q_nominal=q_nominal,
                                  posture_weight=posture_weight,
                                  extra_cost=_ik_cost(free, TorqueCost(free, torque_weights), q_seed, aux0))
        _box_base(first, q_seed)
        warm = _solve_restarting(first, free, q_seed, aux0, max_iterations)
        q_seed, aux0 = warm.q, warm.aux_of(free)
    cost = _ik_cost(equilibrium, TorqueCost(equilibrium, torque_weights), q_seed, aux0)
    ik = InverseKinematics(robot, [*constraints, equilibrium], q_nominal=q_nominal,
                           posture_weight=posture_weight, extra_cost=cost)
    _box_base(ik, q_seed)
    result = _solve_restarting(ik, equilibrium, q_seed, aux0, max_iterations)
    _check_box(ik, equilibrium, result)
    q, forces = equilibrium.polish(result.q, result.aux_of(equilibrium))
    result.q, result.auxes[equilibrium] = q, forces
    result.violations = ik.violations(q, [result.auxes.get(c, c.aux_initial()) for c in ik.constraints])
    result.success = all(r.satisfied for r in result.violations)
    wrenches = equilibrium.wrenches(forces)
    dynamics = inverse_dynamics(robot, q, np.zeros(robot.nv), np.zeros(robot.nv), wrenches)
    residual = float(np.abs(dynamics.base_residual).max()) / equilibrium.mg
    limits = robot.effort_limits[6:]
    ratio = np.abs(dynamics.joint_torques) / limits
    worst = int(np.argmax(ratio))
    return FixedPoint(q, wrenches, dynamics.joint_torques, dynamics.joint_names, residual,
                      float(ratio[worst]),
                      dynamics.joint_names[worst], bool(result.success and residual <= RESIDUAL_TOLERANCE),
                      result)


def _box_base(ik: InverseKinematics, q_seed) -> None:
    """The floating base's coordinates within BASE_REACH of the seed's (see BASE_REACH)."""
    if ik.robot.has_floating_base:
        ik.lower[:6] = np.maximum(ik.lower[:6], q_seed[:6] - BASE_REACH)
        ik.upper[:6] = np.minimum(ik.upper[:6], q_seed[:6] + BASE_REACH)


def _check_box(ik: InverseKinematics, equilibrium: StaticEquilibrium, result) -> None:
    """A StaticsError, naming the variables, when the solve ended on the box of BASE_REACH
    (the floating base) or FORCE_BOUND (the support forces)."""
    robot, lo, hi = ik.robot, ik.lower, ik.upper
    names, values, bounds = [], [], []
    if robot.has_floating_base:
        names += list(robot.dof_names[:6])
        values.append(result.q[:6])
        bounds.append((lo[:6], hi[:6]))
    cut = ik.aux_slice(equilibrium)
    names += [f"{point}'s force {axis}" for point in equilibrium.names for axis in "xyz"]
    values.append(result.aux_of(equilibrium))
    bounds.append((lo[cut], hi[cut]))
    x = np.concatenate(values)
    low, high = (np.concatenate([b[i] for b in bounds]) for i in (0, 1))
    at = (np.abs(x - low) < 1e-9) | (np.abs(x - high) < 1e-9)
    if at.any():
        raise StaticsError(f"the fixed point ended on the solver's box (the floating base within "
                           f"{BASE_REACH} of the seed, each force component within {FORCE_BOUND} m g) at "
                           f"{[names[i] for i in np.flatnonzero(at)]}: give a seed nearer the equilibrium")


RESTARTS = 2     # SLSQP solves again from where a failed solve ended, at most this often


def _solve_restarting(ik: InverseKinematics, equilibrium: StaticEquilibrium, q, forces, max_iterations: int):
    """SLSQP from (q, forces); a solve that ends with a constraint violated is solved again
    from where it ended, up to RESTARTS times, while that lowers the largest violation. A
    restart drops SLSQP's quasi-Newton Hessian, the usual cause of its "positive directional
    derivative" exit. Measured on the salmon ladder's fixed point: which solve fails depends on
    the rounding of the BLAS (the same problem failed with one OpenBLAS thread and converged
    with two). With the box, the scaled cost, the kinematic stage first and these restarts, the
    fixed point was found from 9 of 10 perturbed salmon-ladder seeds and 9 of 9 monkey-bar
    seeds (docs/problems.md)."""
    def seeds(forces):
        return {} if equilibrium is None else {equilibrium: forces}

    result = ik.solve(q, max_iterations=max_iterations, aux_seeds=seeds(forces))
    for _ in range(RESTARTS):
        if result.success:
            break
        again = ik.solve(result.q, max_iterations=max_iterations,
                         aux_seeds=seeds(None if equilibrium is None else result.aux_of(equilibrium)))
        if again.max_violation >= result.max_violation:
            break
        again.iterations += result.iterations
        result = again
    return result


def _ik_cost(equilibrium: StaticEquilibrium, cost: TorqueCost, q0, forces0):
    """The torque cost as a function of the IK's variables [q, aux...] (set by the IK), divided
    by its gradient's norm at the seed (q0, forces0) when that exceeds 1. SLSQP's first step is
    a steepest-descent step of the gradient's length (its quasi-Newton Hessian starts as the
    identity): the salmon ladder's seed has a gradient of norm 1.1e4. Measured with the
    variables boxed (BASE_REACH) and seeds with the joints moved by up to 1e-3 rad: without the
    scaling 3 of 6 solves failed (3 monkey-bar and 3 salmon-ladder seeds), with it none. The
    minimizer is the same."""
    _, grad_q, grad_f = cost.gradient(q0, forces0)
    scale = max(1.0, float(np.linalg.norm(np.r_[grad_q, grad_f])))

    def fun(q, aux):
        value, grad_q, grad_f = cost.gradient(q, aux[equilibrium])
        return value / scale, grad_q / scale, {equilibrium: grad_f / scale}

    return fun


__all__ = ["FixedPoint", "RESIDUAL_TOLERANCE", "StaticEquilibrium", "StaticsError", "TorqueCost", "solve",
           "support_point"]
