"""Checks of a motion against full rigid-body dynamics, through DART.

The planner uses centroidal dynamics only; joint torques come afterwards from inverse
dynamics. For a motion that is dynamically consistent with the planned contact wrenches,
the generalized force on the (unactuated) floating base is zero: the 6-D base residual
measures how far a plan is from that.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np

from . import dynamics, loops
from . import kinematics as K
from .checks import CheckRow, TrajectoryReport
from .errors import DimensionError, NonFiniteError, UnknownNameError
from .physical import physics_rows, runs
from .robot import GRAVITY, Robot
from .spatial import so3_log
from .surfaces import Plane, distinct
from .trajectory import seam_jumps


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


def _checked_wrenches(contact_wrenches) -> dict[str, np.ndarray]:
    out = {}
    for name, wrench in (contact_wrenches or {}).items():
        w = np.asarray(wrench, dtype=float)
        if w.shape not in ((3,), (6,)):
            raise DimensionError(f"wrench at {name!r} has shape {w.shape}, expected (3,) "
                                 f"(a force) or (6,) ([torque; force])")
        if not np.all(np.isfinite(w)):
            raise NonFiniteError(f"wrench at {name!r} contains NaN or inf: {w.tolist()}")
        out[name] = w
    return out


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
    loads = []
    for name, w in _checked_wrenches(contact_wrenches).items():
        body_name, offset = robot.point_on_body(name)
        loads.append((body_name, offset, w, None) if w.shape == (3,) else (body_name, offset, w[3:], w[:3]))
    tau = dynamics.inverse_dynamics(robot, q, v, vdot, loads)
    nb = robot.base_dofs
    return InverseDynamicsResult(tau, tau[:nb].copy(), tau[nb:].copy(), robot.dof_names[nb:])


# ------------------------------------------------------------------------ trajectories

TOLERANCE = 1e-6          # the planner's tolerance per constraint set, in its units
RESIDUAL_THRESHOLD = 0.25  # [m g] the whole-body floating-base residual a plan may show (see below)
RESIDUAL_MEANING = (
    "the floating-base residual measures how far the planned motion is from rigid-body "
    "dynamics: DART's inverse dynamics of (q, v, vdot = backward difference of v) under the "
    "planned contact wrenches must need no force on the unactuated base; the planner's "
    "centroidal model holds exactly, so what is left is the discretization's error (for one "
    "motion it shrinks with the time step; a plan re-solved at more knots need not, see "
    "docs/certificate.md)")


def verify_trajectory(robot: Robot, traj, mu: float | None = None, stance=None, terrain_height=None,
                      distances=(), next_period=None, tolerance: float = TOLERANCE,
                      residual_threshold: float = RESIDUAL_THRESHOLD, apart=()) -> TrajectoryReport:
    """The plan certificate: a trajectory checked against the planner's integration scheme,
    the kinematic coupling, its contacts, full rigid-body dynamics and the torque limits.

    Args:
        mu, stance, terrain_height: the friction coefficient, the stance flags ({point name:
            (N,) bool}) and the ground height [m]; by default those saved with the trajectory.
        distances: :class:`~wholebody.constraints.MinDistance` constraints, checked in metres
            at every knot (the problem's), and for bodies inside each other between the knots.
        apart: more distance constraints, which the problem does not impose, checked for
            bodies inside each other at and between the knots only (e.g. a robot's self-collision).
        next_period: the trajectory that follows this one in a periodic motion (the mirror
            image of a half stride, or the next stride): the seam between them must be
            continuous in q, v and H.
        tolerance: threshold of the rows that the planner imposes (1e-6 in their units; twice
            that for rows that add two of its sets).
        residual_threshold: [m g] of the floating-base residual (:data:`RESIDUAL_MEANING`).

    The report has two parts (:mod:`wholebody.checks`): the rows above, which say the plan
    solves its problem (``passed``), and :mod:`wholebody.physical`'s, which say its motion is
    physical between the knots (``physical``).

    Integration (the planner's scheme, see :mod:`wholebody.trajopt.transcription`): backward
    Euler for q and for both momenta (q_{k+1} ⊖ q_k = h_k v_{k+1}, rates taken at k+1 from the
    contact wrenches); the COM position against its velocity by a backward difference holds to
    O(h) only and is reported without a threshold. Forces and wrench defects are divided by
    m g; the momentum defects are in their own units.
    """
    traj.check_robot(robot)
    n, h = traj.num_knots, traj.h
    if n < 2 or np.any(h <= 0):
        raise DimensionError("verifying a trajectory needs at least 2 knots at strictly increasing times")
    mu = traj.mu if mu is None else mu
    stance = dict(traj.stance if stance is None else stance)
    terrain = traj.terrain_height if terrain_height is None else float(terrain_height)
    mg = robot.mass * 9.81
    pos = _point_positions(robot, traj, set(traj.forces) | set(stance) | set(traj.surfaces))
    rows = _integration_rows(robot, traj, pos, tolerance) + _coupling_rows(robot, traj, tolerance)
    rows += _contact_rows(robot, traj, pos, mu, stance, terrain, tolerance)
    rows += [_distance_row(c, traj, tolerance) for c in distances]
    if next_period is not None:
        rows += _seam_rows(traj, next_period, tolerance)
    residuals, torques = _whole_body(robot, traj)
    rows.append(CheckRow("inverse dynamics floating-base residual", float(np.abs(residuals).max()) / mg,
                         "m g", residual_threshold, "largest entry; vdot by backward difference"))
    nb = robot.base_dofs
    names, limits = robot.dof_names[nb:], robot.effort_limits[nb:]
    rows.append(_torque_row(robot.name, names, limits, torques, tolerance, list(robot.rigid_loops)))
    joint = {nm: (float(t), float(lim)) for nm, t, lim in zip(names, torques, limits, strict=True)}
    radius = {p.name: p.radius for p in robot.all_contact_points()}
    surfaces = _surfaces_of_points(traj, stance, mu, terrain)
    physics = physics_rows(robot, traj, surfaces, radius, residuals, pos, [*distances, *apart])
    return TrajectoryReport(_bounded(rows, traj), joint, _bounded(physics, traj))


def _bounded(rows: list[CheckRow], traj) -> list[CheckRow]:
    """The rows that the plan's problem bounded inside its solve (``traj.bounded_rows``) with
    that said in their note: such a row within its threshold says that the solve held it
    there, not that the motion came out so."""
    held = traj.bounded_rows
    return [replace(r, note="; ".join(filter(None, [r.note, f"bounded in the solve: {held[r.name]}"])))
            if r.name in held else r for r in rows]


def _surfaces_of_points(traj, stance, mu, terrain) -> dict[str, list]:
    """{point: (N,) the surface it is in stance on, or may touch (an unscheduled contact), at
    each knot; None elsewhere}."""
    n = traj.num_knots
    table, free = contact_surfaces(traj, stance, mu, terrain), unscheduled_surfaces(traj, stance)
    none = [None] * n
    return {nm: [a if a is not None else b
                 for a, b in zip(table.get(nm, none), free.get(nm, none), strict=True)]
            for nm in sorted(set(table) | set(free))}


def _point_positions(robot, traj, names) -> dict[str, np.ndarray]:
    return {nm: np.array([K.point_position(robot, q, *robot.point_on_body(nm)) for q in traj.q])
            for nm in names}


def _integration_rows(robot, traj, pos, tol) -> list[CheckRow]:
    m, mg, n, h = robot.mass, robot.mass * 9.81, traj.num_knots, traj.h
    names, offsets = list(traj.forces), touch_offsets(robot, traj)
    f_sum = sum((traj.forces[nm] for nm in names), np.zeros((n, 3)))
    tau = [sum((np.cross(pos[nm][k] + offsets[nm][k] - traj.r[k], traj.forces[nm][k]) for nm in names),
               np.zeros(3))
           + sum((traj.torques[nm][k] for nm in traj.torques), np.zeros(3)) for k in range(n)]
    dq = max(np.abs(K.difference(robot, traj.q[k], traj.q[k + 1]) - h[k] * traj.v[k + 1]).max()
             for k in range(n - 1))
    dr = np.abs(np.diff(traj.r, axis=0) / h[:, None] - traj.rdot[1:]).max()
    drdot = np.abs(m * np.diff(traj.rdot, axis=0) - h[:, None] * (f_sum[1:] + m * GRAVITY)).max() / mg
    dk = max(np.abs(traj.H[k + 1, :3] - traj.H[k, :3] - h[k] * tau[k + 1]).max() for k in range(n - 1)) / mg
    return [CheckRow("integration q (backward Euler)", float(dq), "rad or m", tol),
            CheckRow("COM motion vs COM velocity (backward difference)", float(dr), "m/s", None,
                     "O(h) by design: the COM is r = com(q), not integrated"),
            CheckRow("integration COM velocity (Newton)", float(drdot), "m g s", 2 * tol),
            CheckRow("integration angular momentum (Euler)", float(dk), "m g m s", 2 * tol)]


def _coupling_rows(robot, traj, tol) -> list[CheckRow]:
    m = robot.mass
    com = max(np.abs(K.com(robot, q) - r).max() for q, r in zip(traj.q, traj.r, strict=True))
    av = np.array([K.centroidal_momentum(robot, q, v) for q, v in zip(traj.q, traj.v, strict=True)]) - traj.H
    return [CheckRow("|com(q) - r|", float(com), "m", tol),
            CheckRow("|A(q) v - H| (angular)", float(np.abs(av[:, :3]).max()), "kg m^2/s", tol),
            CheckRow("|A(q) v - H| (linear) / m", float(np.abs(av[:, 3:]).max() / m), "m/s", tol),
            CheckRow("|m rdot - l| / m", float(np.abs(m * traj.rdot - traj.H[:, 3:]).max() / m), "m/s", tol)]


def contact_surfaces(traj, stance, mu, terrain) -> dict[str, list]:
    """{point: (N,) its surface at each knot, None where it is not in stance}: the
    trajectory's own surfaces (:mod:`wholebody.surfaces`), and flat ground at ``terrain`` with
    friction ``mu`` for stance knots it names none for."""

    ground = Plane.ground(terrain, 1.0 if mu is None else mu)
    out = {}
    for nm, flags in stance.items():
        given = traj.surfaces.get(nm)
        out[nm] = [(ground if given is None or given[k] is None else given[k]) if on else None
                   for k, on in enumerate(np.asarray(flags, bool))]
    return out


def _contact_rows(robot, traj, pos, mu, stance, terrain, tol) -> list[CheckRow]:
    mg, n = robot.mass * 9.81, traj.num_knots
    for nm, flags in stance.items():
        if np.asarray(flags).shape != (n,):
            raise DimensionError(f"stance of {nm!r} has shape {np.asarray(flags).shape}, expected ({n},)")
    table = contact_surfaces(traj, stance, mu, terrain)
    free = unscheduled_surfaces(traj, stance)
    cones = {nm: [s if s is not None else free.get(nm, [None] * n)[k] for k, s in enumerate(row)]
             for nm, row in table.items()}
    rows = [] if mu is None and not traj.surfaces else [_wrench_row(traj, cones, mu, terrain, mg, tol)]
    if table and any(s is not None and s.takes_torque for row in table.values() for s in row):
        rows.append(_grasp_torque_row(traj, table, mg, tol))
    if not stance:
        return rows
    radius = {p.name: p.radius for p in robot.all_contact_points()}
    offsets = touch_offsets(robot, traj)
    off = on = slide = drift = 0.0
    for nm, row in table.items():
        flags = np.array([s is not None for s in row])
        may = flags | np.array([s is not None for s in free.get(nm, [None] * n)])
        if nm in traj.forces:
            off = max(off, float(np.abs(traj.forces[nm][~may]).max(initial=0.0)))
        steps = np.zeros((n, 3))            # the touching point's slide from knot k to k+1
        for k in np.flatnonzero(flags):
            on = max(on, row[k].misplacement(pos[nm][k], radius.get(nm, 0.0)))
            if k + 1 < n and row[k + 1] is row[k]:
                steps[k] = _held_step(robot, traj, nm, k, pos, offsets.get(nm))
                slide = max(slide, float(np.abs(row[k].sliding() @ steps[k]).max()))
        for first, last in runs(flags):  # each contiguous stance phase keeps the point put
            drift = max(drift, float(np.abs(np.cumsum(steps[first:last], axis=0)).max(initial=0.0)))
    names = sorted({s.name for row in table.values() for s in row if s is not None})
    rows += [CheckRow("force out of stance", off / mg, "m g", tol),
             CheckRow("stance point on its surface", on, "m", tol, "surfaces: " + ", ".join(names)),
             CheckRow("stance point sliding per step", slide, "m", tol),
             CheckRow("stance point motion over a phase", drift, "m", None,
                      "the steps' sliding added up" + (", spheres rolling" if traj.sphere_contact == "rolling"
                                                       else ""))]
    if free:
        rows += _unscheduled_rows(traj, pos, free, table, radius, mg, tol)
    return rows


def _held_step(robot, traj, nm, k, pos, offset) -> np.ndarray:
    """(3,) how far the point where ``nm`` touches moves from knot k to k+1: its own step, less
    o × θ for a rolling sphere (``offset`` (N, 3) from its centre to where it touches, θ its
    body's turn over the step); as the transcription's no-sliding rows state it."""
    step = pos[nm][k + 1] - pos[nm][k]
    if offset is None or not np.any(offset[k]):
        return step
    body = robot.point_on_body(nm)[0]
    rot_a, rot_b = (K.frame_pose(robot, traj.q[i], body)[:3, :3] for i in (k, k + 1))
    return step - np.cross(offset[k], so3_log(rot_b @ rot_a.T))


def unscheduled_surfaces(traj, stance) -> dict[str, list]:
    """{point: (N,) the plane it may touch at each knot where it is not in stance, None
    elsewhere}: the unscheduled contacts (complementarity) of a plan, from its surfaces."""
    out = {}
    for nm, row in traj.surfaces.items():
        flags = np.asarray(stance.get(nm, np.zeros(len(row), bool)), bool)
        free = [s if s is not None and not on else None for s, on in zip(row, flags, strict=True)]
        if any(s is not None for s in free):
            out[nm] = free
    return out


CONTACT_GAP = 1e-3      # [m] an unscheduled point nearer than this to its plane is in contact


def _unscheduled_rows(traj, pos, free, table, radius, mg, tol) -> list[CheckRow]:
    """Complementarity at the unscheduled contacts, from the plan's positions and forces: no
    penetration, gap x normal force, normal force x sliding to the next knot (unscheduled, or
    in stance on the same plane), and no force where the gap is over CONTACT_GAP."""
    n = traj.num_knots
    depth = product = sliding = off = 0.0
    for nm, row in free.items():
        for k, plane in enumerate(row):
            if plane is None:
                continue
            gap = float(plane.gap(pos[nm][k], radius.get(nm, 0.0)))
            lam = float(plane.normal @ traj.forces[nm][k]) / mg
            depth, product = max(depth, -gap), max(product, gap * lam)
            if gap > CONTACT_GAP:
                off = max(off, lam)
            nxt = row[k + 1] if k + 1 < n and row[k + 1] is not None else (
                table.get(nm, [None] * n)[k + 1] if k + 1 < n else None)
            if nxt is plane:
                lam1 = float(plane.normal @ traj.forces[nm][k + 1]) / mg
                step = plane.sliding() @ (pos[nm][k + 1] - pos[nm][k])
                sliding = max(sliding, float(np.abs(lam1 * step).max()))
    return [CheckRow("unscheduled contact: penetration", depth, "m", tol),
            CheckRow("unscheduled contact: gap x normal force", product, "m x m g", tol),
            CheckRow("unscheduled contact: sliding x normal force", sliding, "m x m g", tol),
            CheckRow(f"unscheduled contact: force where the gap > {CONTACT_GAP * 1e3:g} mm", off, "m g", tol)]


def _wrench_row(traj, table, mu, terrain, mg, tol) -> CheckRow:
    """The largest excess [m g] of a force over its surface's cone (:mod:`wholebody.surfaces`:
    friction around the normal, or a grasp's force bound); forces at knots without a surface
    are held to the ground's cone."""

    ground = Plane.ground(terrain, 1.0 if mu is None else mu)
    worst = 0.0
    for nm, f in traj.forces.items():
        row = table.get(nm, [None] * len(f))
        for k, surface in enumerate(row):
            m, o = (surface or ground).force_cone()
            s = m @ f[k] + o
            worst = max(worst, float(np.linalg.norm(s[1:]) - s[0]))
    name = f"friction cones (mu = {mu:g})" if mu is not None else "friction cones"
    if traj.surfaces:
        name = "friction cones and grasp force bounds (each surface's own)"
    return CheckRow(name, max(0.0, worst) / mg, "m g", tol)


def _grasp_torque_row(traj, table, mg, tol) -> CheckRow:
    worst = 0.0
    for nm, row in table.items():
        for k, surface in enumerate(row):
            if surface is not None and surface.takes_torque:
                frame, bound = surface.torque_box()
                tau = traj.torques.get(nm, np.zeros((len(row), 3)))[k]
                worst = max(worst, float(np.max(np.abs(frame @ tau) - bound)))
    return CheckRow("grasp torques in their bars' bounds", max(0.0, worst) / mg, "m g", tol, "bar frame")


def _distance_row(constraint, traj, tol) -> CheckRow:
    closest = min(constraint.min_distance(q) for q in traj.q)
    return CheckRow(f"{constraint.name}: short of d_min = {constraint.d_min:g} m",
                    max(0.0, constraint.d_min - closest), "m", tol, f"closest pair {closest:.4f} m")


def _seam_rows(traj, following, tol) -> list[CheckRow]:
    jumps = seam_jumps(traj, following)
    return [CheckRow("periodic seam: jump in q", jumps["q"], "rad or m", tol),
            CheckRow("periodic seam: jump in v", jumps["v"], "rad/s or m/s", tol),
            CheckRow("periodic seam: jump in H", jumps["H"], "kg m^2/s or kg m/s", tol)]


def touch_offsets(robot: Robot, traj) -> dict[str, np.ndarray]:
    """{point: (N, 3) [m]} from each contact point to where its force acts: a rolling
    sphere's (``traj.sphere_contact``) touching point on the surface it is in stance on or may
    touch at each knot, its radius down the surface's normal; zero for every other point and
    knot (a held sphere's force acts at its centre, as the paper's planner has it)."""
    out = {nm: np.zeros((traj.num_knots, 3)) for nm in traj.forces}
    if traj.sphere_contact != "rolling":
        return out
    radius = {p.name: p.radius for p in robot.all_contact_points()}
    surfaces = _surfaces_of_points(traj, traj.stance, traj.mu, traj.terrain_height)
    for nm, row in surfaces.items():
        if radius.get(nm, 0.0) > 0 and nm in out:
            for k, surface in enumerate(row):
                if surface is not None:
                    out[nm][k] = surface.touching_point(np.zeros(3), radius[nm])
    return out


def knot_inverse_dynamics(robot: Robot, traj):
    """(k, :class:`InverseDynamicsResult`) at knots k = 1..N-1 of a plan, with its contact
    wrenches (each force at the point it acts at, :func:`touch_offsets`: a force f at o from
    its contact point is f there and o x f about it) and the accelerations by backward
    differences (the transcription's integration)."""
    offsets = touch_offsets(robot, traj)
    for k in range(1, traj.num_knots):
        vdot = (traj.v[k] - traj.v[k - 1]) / traj.h[k - 1]
        wrenches = {nm: np.r_[(traj.torques[nm][k] if nm in traj.torques else np.zeros(3))
                              + np.cross(offsets[nm][k], traj.forces[nm][k]), traj.forces[nm][k]]
                    for nm in traj.forces}
        yield k, inverse_dynamics(robot, traj.q[k], traj.v[k], vdot, wrenches)


def _whole_body(robot, traj) -> tuple[np.ndarray, np.ndarray]:
    """((N-1, nb) the floating-base residual at knots 1..N-1 [N m, N], the largest |torque|
    per joint [N m]; with rigid loops, each knot's torques those of the internal wrenches that
    minimize its largest torque ratio (:func:`wholebody.loops.smallest_torque_ratios`)."""
    limits = robot.effort_limits[robot.base_dofs:]
    residuals, torques = [], []
    for k, result in knot_inverse_dynamics(robot, traj):
        residuals.append(result.base_residual)
        torques.append(np.abs(loops.smallest_torque_ratios(robot, traj.q[k], result.joint_torques, limits)))
    return np.array(residuals), np.max(torques, axis=0)


def _torque_row(robot_name: str, names, limits, torques, tol: float, loop_names=()) -> CheckRow:
    """The largest |torque| / effort limit, within 1 + tol (a planner may impose it: the
    transcription's JointTorqueLimits set)."""
    known = np.isfinite(limits)
    if not known.any():
        worst = int(np.argmax(torques))
        return CheckRow("largest joint torque", float(torques[worst]), "N m", None,
                        f"{names[worst]}; no effort limits are known for {robot_name}")
    ratio = np.where(known, torques / np.where(known, limits, 1.0), 0.0)
    worst = int(np.argmax(ratio))
    held = "".join(f"; {name}: the internal wrench of least torque at each knot" for name in loop_names)
    return CheckRow("joint torque / effort limit", float(ratio[worst]), "ratio", 1.0 + tol,
                    f"worst {names[worst]}: {torques[worst]:.1f} of {limits[worst]:.0f} N m{held}")


def airborne_knots(robot: Robot, traj, terrain_height: float | None = None,
                   margin: float = 1e-6) -> np.ndarray:
    """(N,) bool: the knots at which every contact point of the trajectory (its force names)
    is more than ``margin`` away from every contact surface of the plan (a sphere point by its
    surface): the surfaces its stance knots name (:func:`contact_surfaces`; flat ground at
    ``terrain_height``, by default the trajectory's, where they name none), and the planes of
    its unscheduled contacts (:func:`unscheduled_surfaces`). A flight phase
    lasting at least one knot interval is two consecutive True."""

    traj.check_robot(robot)
    points = {p.name: p for p in robot.all_contact_points()}
    names = list(traj.forces)
    unknown = sorted(set(names) - set(points))
    if unknown:
        raise UnknownNameError("contact point", unknown[0], sorted(points))
    terrain = traj.terrain_height if terrain_height is None else float(terrain_height)
    table = contact_surfaces(traj, traj.stance, traj.mu, terrain)
    free = unscheduled_surfaces(traj, traj.stance)
    surfaces = distinct(s for rows in (table, free) for row in rows.values() for s in row) \
        or [Plane.ground(terrain)]
    radius = np.array([points[nm].radius for nm in names])
    pos = np.array([K.contact_positions(robot, q, [points[nm] for nm in names]) for q in traj.q])
    gaps = np.array([surface.gap(pos, radius) for surface in surfaces])      # (S, N, P)
    return np.all(gaps > margin, axis=(0, 2))


def longest_run(flags) -> int:
    """Length of the longest run of True in a boolean sequence."""
    return max((last - first + 1 for first, last in runs(np.asarray(flags, bool))), default=0)
