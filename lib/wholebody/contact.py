"""Contact forces: friction cones, grasp wrenches, and the contact wrenches that realize a
centroidal motion (Fig. 1). Schedules and complementarity join them with the trajectory
optimizer."""

from __future__ import annotations

from dataclasses import dataclass

import cvxpy as cp
import numpy as np

from . import kinematics as K
from .friction import ContactModelError, coulomb_cone, friction_coefficient, tangents
from .robot import GRAVITY, Robot
from .spatial import skew


def static_vertical_forces(robot: Robot, q, sets) -> dict[str, np.ndarray]:
    """Vertical forces at the contact points of ``sets`` whose sum balances gravity with zero
    moment about the COM: the minimum-norm solution of

        Σ f_j = m g,   Σ (y_j − c_y) f_j = 0,   Σ (x_j − c_x) f_j = 0.

    Returns {contact point name: force (3,) [N], world axes}. A force may come out negative
    (pulling) when the COM is outside the support polygon: check before using it.
    """
    points = [p for s in ([sets] if isinstance(sets, str) else sets) for p in robot.contact_set(s)]
    pos = K.contact_positions(robot, q, points)
    c = K.com(robot, q)
    a = np.vstack([np.ones(len(points)), pos[:, 1] - c[1], pos[:, 0] - c[0]])
    b = np.array([-robot.mass * GRAVITY[2], 0.0, 0.0])
    fz = np.linalg.lstsq(a, b, rcond=None)[0]
    return {p.name: np.array([0.0, 0.0, f]) for p, f in zip(points, fz, strict=True)}


# ----------------------------------------------------------------------------- contact models


def _unit(v, what: str) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)) or np.linalg.norm(v) < 1e-12:
        raise ContactModelError(f"{what} must be a finite non-zero 3-vector, got {v.tolist()}")
    return v / np.linalg.norm(v)


@dataclass(frozen=True)
class FrictionCone:
    """Coulomb friction: ||f - (n.f) n|| <= mu (n.f), n the unit contact normal (world); its
    matrix form is :func:`~wholebody.friction.coulomb_cone`."""

    normal: np.ndarray
    mu: float

    def __init__(self, normal=(0.0, 0.0, 1.0), mu: float = 1.0):
        object.__setattr__(self, "normal", _unit(normal, "contact normal"))
        object.__setattr__(self, "mu", friction_coefficient(mu))

    @property
    def matrix(self) -> np.ndarray:
        """(3, 3) M: f is in the cone when ||(M f)[1:]|| <= (M f)[0]."""
        return coulomb_cone(self.normal, self.mu)

    def violation(self, force) -> float:
        """How far a force [N] is outside the cone (0 inside): max(0, ||f_t|| - mu f_n)."""
        s = self.matrix @ np.asarray(force, float)
        return float(max(0.0, np.linalg.norm(s[1:]) - s[0], -s[0] / self.mu))

    def edges(self, k: int = 4) -> np.ndarray:
        """(k, 3) unit edges of the inscribed k-sided pyramid (the linearized cone)."""
        if int(k) < 3:
            raise ContactModelError(f"a friction pyramid needs at least 3 edges, got {k}")
        t1, t2 = tangents(self.normal)
        ang = 2 * np.pi * np.arange(int(k)) / int(k)
        e = self.normal + self.mu * (np.cos(ang)[:, None] * t1 + np.sin(ang)[:, None] * t2)
        return e / np.linalg.norm(e, axis=1, keepdims=True)

    def cvxpy_constraints(self, force) -> list:
        """Exact second-order cone constraints on a cvxpy 3-vector."""
        m = self.matrix
        return [cp.SOC(m[0] @ force, m[1:] @ force)]


@dataclass(frozen=True)
class PointContact:
    """A contact point pushing with a force inside a friction cone."""

    point: str
    cone: FrictionCone


@dataclass(frozen=True)
class GraspContact:
    """A hand grasping: a force of norm <= ``force_max`` [N] and a torque with
    |tau_i| <= ``torque_max`` [N m] (world axes) at a contact point or frame."""

    point: str
    force_max: float
    torque_max: float

    def __post_init__(self):
        if not (np.isfinite(self.force_max) and self.force_max > 0):
            raise ContactModelError(f"grasp force_max must be > 0 N, got {self.force_max}")
        if not (np.isfinite(self.torque_max) and self.torque_max >= 0):
            raise ContactModelError(f"grasp torque_max must be >= 0 N m, got {self.torque_max}")


@dataclass
class ContactWrenches:
    """Contact forces [N] and torques [N m] (world), by point name, and the balance residual."""

    status: str
    forces: dict[str, np.ndarray]
    torques: dict[str, np.ndarray]
    positions: dict[str, np.ndarray]
    residual: np.ndarray           # (6,) [torque about COM; force] of wrench balance [N m, N]
    total_force: np.ndarray        # sum of contact forces [N]
    total_torque: np.ndarray       # contact torque about the COM [N m]

    @property
    def success(self) -> bool:
        return self.status == "optimal"

    def as_wrenches(self) -> dict[str, np.ndarray]:
        """{name: [torque; force]} for :func:`wholebody.verify.inverse_dynamics`."""
        return {n: np.r_[self.torques.get(n, np.zeros(3)), f] for n, f in self.forces.items()}


def solve_contact_wrenches(robot: Robot, q, contacts, com_acceleration=(0, 0, 0),
                           angular_momentum_rate=(0, 0, 0), torque_weight: float = 100.0) -> ContactWrenches:
    """Contact wrenches that realize a centroidal motion at configuration q:

        sum_j f_j + m g = m c'',     sum_j (p_j - c) x f_j + sum_h tau_h = k'

    with every point force in its friction cone (exact second-order cones) and every grasp
    force and torque within its bounds, minimizing sum ||f||^2 + torque_weight sum ||tau||^2
    (forces scaled by m g). Solved with CVXPY (Clarabel)."""

    q = robot.check_configuration(q)
    contacts = list(contacts)
    if not contacts:
        raise ContactModelError("no contacts given")
    cdd = np.asarray(com_acceleration, float)
    kdot = np.asarray(angular_momentum_rate, float)
    for v, what in ((cdd, "com_acceleration"), (kdot, "angular_momentum_rate")):
        if v.shape != (3,) or not np.all(np.isfinite(v)):
            raise ContactModelError(f"{what} must be a finite 3-vector, got {v.tolist()}")
    mg = robot.mass * 9.81
    c = K.com(robot, q)
    positions = {}
    for ct in contacts:
        body, offset = robot.point_on_body(ct.point)
        positions[ct.point] = K.point_position(robot, q, body, offset)
    f = {ct.point: cp.Variable(3) for ct in contacts}            # in units of m g
    tau = {ct.point: cp.Variable(3) for ct in contacts if isinstance(ct, GraspContact)}
    cons = []
    for ct in contacts:
        if isinstance(ct, PointContact):
            cons += ct.cone.cvxpy_constraints(f[ct.point])
        elif isinstance(ct, GraspContact):
            cons += [cp.norm(f[ct.point]) <= ct.force_max / mg, cp.abs(tau[ct.point]) <= ct.torque_max / mg]
        else:
            raise ContactModelError(f"unknown contact model {type(ct).__name__}; "
                                    f"use PointContact or GraspContact")
    force_sum = sum(f.values())
    torque_sum = sum(skew(positions[n] - c) @ fv for n, fv in f.items()) + sum(tau.values(), 0)
    cons += [force_sum == (robot.mass * cdd - robot.mass * GRAVITY) / mg, torque_sum == kdot / mg]
    objective = sum(cp.sum_squares(v) for v in f.values()) + torque_weight * sum(
        (cp.sum_squares(v) for v in tau.values()), 0)
    problem = cp.Problem(cp.Minimize(objective), cons)
    try:
        problem.solve(solver=cp.CLARABEL)
    except cp.error.SolverError as err:
        raise ContactModelError(f"the contact wrench problem could not be solved: {err}") from err
    if problem.status not in ("optimal", "optimal_inaccurate"):
        zero = np.zeros(3)
        return ContactWrenches(problem.status, {}, {}, positions, np.full(6, np.nan), zero, zero)
    forces = {n: mg * np.asarray(v.value) for n, v in f.items()}
    torques = {n: mg * np.asarray(v.value) for n, v in tau.items()}
    total_force = sum(forces.values())
    total_torque = (sum(np.cross(positions[n] - c, fv) for n, fv in forces.items())
                    + sum(torques.values(), np.zeros(3)))
    residual = np.r_[total_torque - kdot, total_force + robot.mass * GRAVITY - robot.mass * cdd]
    return ContactWrenches(problem.status, forces, torques, positions, residual, total_force, total_torque)


