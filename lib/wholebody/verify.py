"""Checks of a motion against full rigid-body dynamics, through DART.

The planner uses centroidal dynamics only; joint torques come afterwards from inverse
dynamics. For a motion that is dynamically consistent with the planned contact wrenches,
the generalized force on the (unactuated) floating base is zero: the 6-D base residual
measures how far a plan is from that.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .errors import DimensionError, NonFiniteError, UnknownNameError
from .robot import GRAVITY, Robot


@dataclass(frozen=True)
class InverseDynamicsResult:
    """Generalized forces that realize (q, v, vdot) under gravity and the given wrenches.

    Attributes:
        generalized_forces: (nv,) tau = M vdot + C(q, v) + g(q) - sum J^T w.
        base_residual: (6,) the floating-base part, [torque about the base origin [N m];
            force [N]] in world axes; zero for a dynamically consistent motion.
        joint_torques: (nv - 6,) actuated joint torques [N m] in ``joint_names`` order.
        joint_names: names of the actuated DOFs.
    """

    generalized_forces: np.ndarray
    base_residual: np.ndarray
    joint_torques: np.ndarray
    joint_names: list[str]

    def torque(self, joint: str) -> float:
        try:
            return float(self.joint_torques[self.joint_names.index(joint)])
        except ValueError:
            raise UnknownNameError("joint", joint, self.joint_names) from None


def inverse_dynamics(robot: Robot, q, v, vdot,
                     contact_wrenches: Mapping[str, np.ndarray] | None = None) -> InverseDynamicsResult:
    """Joint torques and the floating-base residual of a motion, through DART.

    Args:
        robot: the robot.
        q, v, vdot: configuration, velocity and acceleration (nq,), (nv,), (nv,).
        contact_wrenches: external wrenches by contact-point or frame name, applied at that
            point, in world coordinates: a force (3,) [N] or a wrench (6,) [torque [N m];
            force [N]].
    """
    q = robot.check_configuration(q)
    v = robot.check_velocity(v)
    vdot = robot.check_velocity(vdot, "vdot")
    sk = robot.skeleton
    sk.clearExternalForces()
    try:
        for name, wrench in (contact_wrenches or {}).items():
            w = np.asarray(wrench, dtype=float)
            if w.shape not in ((3,), (6,)):
                raise DimensionError(f"wrench at {name!r} has shape {w.shape}, expected (3,) "
                                     f"(a force) or (6,) ([torque; force])")
            if not np.all(np.isfinite(w)):
                raise NonFiniteError(f"wrench at {name!r} contains NaN or inf: {w.tolist()}")
            body_name, offset = robot.point_on_body(name)
            body = sk.getBodyNode(body_name)
            force, torque = (w, None) if w.shape == (3,) else (w[3:], w[:3])
            body.addExtForce(force, offset, False, True)
            if torque is not None:
                body.addExtTorque(torque, False)
        sk.setPositions(q)
        sk.setVelocities(v)
        sk.setAccelerations(vdot)
        sk.computeInverseDynamics(True, False, False)
        tau = np.asarray(sk.getForces(), dtype=float).copy()
    finally:
        sk.clearExternalForces()
        sk.setVelocities(np.zeros(robot.nv))
        sk.setAccelerations(np.zeros(robot.nv))
    nb = 6 if robot.has_floating_base else 0
    return InverseDynamicsResult(tau, tau[:nb].copy(), tau[nb:].copy(), robot.dof_names[nb:])


# ------------------------------------------------------------------------ trajectories


@dataclass(frozen=True)
class CheckRow:
    name: str
    value: float
    units: str


@dataclass
class TrajectoryReport:
    """Verification of a trajectory, one row per check (largest value over the knots)."""

    rows: list[CheckRow]

    def value(self, name: str) -> float:
        for r in self.rows:
            if r.name == name:
                return r.value
        raise UnknownNameError("check", name, [r.name for r in self.rows])

    def table(self) -> str:
        width = max(len(r.name) for r in self.rows)
        return "\n".join([f"{'check':{width}s}  {'max value':>10s}  units", "-" * (width + 24)] +
                         [f"{r.name:{width}s}  {r.value:10.2e}  {r.units}" for r in self.rows])


def verify_trajectory(robot: Robot, traj, mu: float | None = None, stance=None) -> TrajectoryReport:
    """Check a trajectory against the planner's integration scheme, the kinematics and DART.

    Integration (the planner's scheme, see :mod:`wholebody.trajopt.transcription`): backward
    Euler for q and for both momenta (q_{k+1} ⊖ q_k = h_k v_{k+1}, rates taken at k+1 from the
    contact wrenches); the COM position is compared with its velocity by a backward
    difference, which holds to O(h) only. Kinematic coupling: com(q) = r, A(q) v = H, l = m rdot. Contact:
    friction cones of coefficient ``mu`` about the vertical, and with ``stance`` ({point name:
    (N,) bool}) zero force out of stance and a point that stays put during each stance phase.
    Dynamics: the DART inverse dynamics floating-base residual at knots 1..N-1 with
    vdot_{k+1} = (v_{k+1} - v_k)/h_k and the planned wrenches, divided by m g. Forces and
    wrench defects are divided by m g; the momentum defects are in their own units.
    """
    from . import kinematics as K

    traj.check_robot(robot)
    m, mg = robot.mass, robot.mass * 9.81
    n, h = traj.num_knots, traj.h
    if n < 2 or np.any(h <= 0):
        raise DimensionError("verifying a trajectory needs at least 2 knots at strictly increasing times")
    names = list(traj.forces)
    stance = stance or {}
    located = set(names) | set(stance)
    pos = {nm: np.array([K.point_position(robot, q, *robot.point_on_body(nm)) for q in traj.q])
           for nm in located}
    zero = np.zeros((n, 3))
    f_sum = sum((traj.forces[nm] for nm in names), zero)
    tau = [sum((np.cross(pos[nm][k] - traj.r[k], traj.forces[nm][k]) for nm in names), np.zeros(3))
           + sum((traj.torques[nm][k] for nm in traj.torques), np.zeros(3)) for k in range(n)]
    rows = []
    dq = max(np.abs(K.difference(robot, traj.q[k], traj.q[k + 1]) - h[k] * traj.v[k + 1]).max()
             for k in range(n - 1))
    rows.append(CheckRow("integration q (backward Euler)", float(dq), "rad or m"))
    dr = np.abs(np.diff(traj.r, axis=0) / h[:, None] - traj.rdot[1:]).max()
    rows.append(CheckRow("COM motion vs COM velocity (backward difference)", float(dr), "m/s"))
    drdot = np.abs(m * np.diff(traj.rdot, axis=0) - h[:, None] * (f_sum[1:] + m * GRAVITY)).max() / mg
    dk = max(np.abs(traj.H[k + 1, :3] - traj.H[k, :3] - h[k] * tau[k + 1]).max() for k in range(n - 1))
    rows.append(CheckRow("integration COM velocity (Newton)", float(drdot), "m g s"))
    rows.append(CheckRow("integration angular momentum (Euler)", float(dk), "N m s"))
    rows.append(CheckRow("|com(q) - r|", float(max(np.abs(K.com(robot, q) - r).max()
                                                   for q, r in zip(traj.q, traj.r, strict=True))), "m"))
    rows.append(CheckRow("|A(q) v - H|", float(max(np.abs(K.centroidal_momentum(robot, q, v) - hh).max()
                                                   for q, v, hh in zip(traj.q, traj.v, traj.H, strict=True))),
                         "kg m^2/s or kg m/s"))
    rows.append(CheckRow("|m rdot - l|", float(np.abs(m * traj.rdot - traj.H[:, 3:]).max()), "kg m/s"))
    if mu is not None:
        worst = 0.0
        for f in traj.forces.values():
            tangential = np.linalg.norm(f[:, :2], axis=1)
            worst = max(worst, float(np.max(np.maximum(0, np.maximum(tangential - mu * f[:, 2], -f[:, 2])))))
        rows.append(CheckRow(f"friction cones (mu = {mu})", worst / mg, "m g"))
    if stance:
        off, drift = 0.0, 0.0
        for nm, flags in stance.items():
            flags = np.asarray(flags, bool)
            if flags.shape != (n,):
                raise DimensionError(f"stance of {nm!r} has shape {flags.shape}, expected ({n},)")
            if nm in traj.forces:
                off = max(off, float(np.abs(traj.forces[nm][~flags]).max(initial=0.0)))
            for first, last in _runs(flags):  # each contiguous stance phase keeps the point put
                p = pos[nm][first:last + 1]
                drift = max(drift, float(np.abs(p - p[0]).max()))
        rows.append(CheckRow("force out of stance", off / mg, "m g"))
        rows.append(CheckRow("stance point motion", drift, "m"))
    residual = 0.0
    for k in range(1, n):
        vdot = (traj.v[k] - traj.v[k - 1]) / h[k - 1]
        wrenches = {nm: np.r_[traj.torques[nm][k] if nm in traj.torques else np.zeros(3), traj.forces[nm][k]]
                    for nm in names}
        result = inverse_dynamics(robot, traj.q[k], traj.v[k], vdot, wrenches)
        residual = max(residual, float(np.abs(result.base_residual).max()))
    rows.append(CheckRow("inverse dynamics floating-base residual", residual / mg, "m g"))
    return TrajectoryReport(rows)


def airborne_knots(robot: Robot, traj, terrain_height: float = 0.0, margin: float = 1e-6) -> np.ndarray:
    """(N,) bool: the knots at which every contact point of the trajectory (its force names)
    is more than ``margin`` above flat terrain at ``terrain_height`` (a sphere point by its
    lowest point). A flight phase lasting at least one knot interval is two consecutive True."""
    from . import kinematics as K

    traj.check_robot(robot)
    points = {p.name: p for p in robot.all_contact_points()}
    names = list(traj.forces)
    unknown = sorted(set(names) - set(points))
    if unknown:
        raise UnknownNameError("contact point", unknown[0], sorted(points))
    radius = np.array([points[nm].radius for nm in names])
    heights = np.array([K.contact_positions(robot, q, [points[nm] for nm in names])[:, 2] - radius
                        for q in traj.q])
    return np.all(heights - terrain_height > margin, axis=1)


def longest_run(flags) -> int:
    """Length of the longest run of True in a boolean sequence."""
    return max((last - first + 1 for first, last in _runs(np.asarray(flags, bool))), default=0)


def _runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) knots of each run of True."""
    out, start = [], None
    for k, f in enumerate(list(flags) + [False]):
        if f and start is None:
            start = k
        elif not f and start is not None:
            out.append((start, k - 1))
            start = None
    return out
