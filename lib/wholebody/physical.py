"""What physics needs of a plan, between the knots as at them: the second part of the plan
certificate (:mod:`wholebody.checks`), each row in the user's units with its threshold.

Under the transcription's backward Euler the force stored at knot k+1 acts over the interval
[t_k, t_k+1], and the velocity v_k+1 is the interval's. So a point that carries a force over an
interval must be on its surface at both ends of it and at the configurations between them
(sampled as the collision rows between knots sample them: q_s = (1 - s) q_k + s q_k+1); the
point where the force acts (a sphere's lowest point, a grasp's point on its bar) must not slide
over the interval; the floating-base residual of inverse dynamics is a force and a torque that
nothing supplies, measured by their lengths; bodies are not inside each other at or between the
knots; the joints stay within the model's velocity limits (the torques are a row of the
first part); and a point that touches a
surface does not lift and touch it again within one contact phase.
"""

from __future__ import annotations

import numpy as np

from . import dynamics
from . import kinematics as K
from .checks import CheckRow
from .robot import Robot

FORCE_FLOOR = 1e-3      # [m g] a force below this carries nothing
ON_SURFACE = 1e-3       # [m] how far from its surface a point that carries a force may be
SLIP = 5e-3             # [m/s] how fast the point where a force acts may slide
RESIDUAL = 0.05         # [m g] and [m g m] the floating-base residual's force and torque
PENETRATION = 1e-3      # [m] how deep two bodies may be inside each other
CONTACT_GAP = 1e-3      # [m] a point nearer than this to a surface touches it
BETWEEN = 3             # configurations between two knots
LIMIT_SLACK = 1e-3      # the fraction a joint may pass its velocity limit by (a solve's tolerance)


def fractions(between: int = BETWEEN) -> np.ndarray:
    """The interval fractions s of the configurations between two knots."""
    return np.arange(1, between + 1) / (between + 1)


def between_knots(q, s) -> np.ndarray:
    """(N-1, S, nq) the configurations (1 - s) q_k + s q_k+1 of every interval at fractions s."""
    s = np.asarray(s, float)[None, :, None]
    return (1 - s) * q[:-1, None] + s * q[1:, None]


def _carrying(traj, nm, mg) -> np.ndarray:
    """(N,) bool: the knots whose stored force at ``nm`` carries something."""
    f = traj.forces.get(nm)
    return np.zeros(traj.num_knots, bool) if f is None else np.linalg.norm(f, axis=1) > FORCE_FLOOR * mg


def force_intervals(traj, surfaces: dict[str, list], mg: float):
    """(point, k, surface) for every interval [k, k+1] over which the force stored at k+1 at
    ``point`` carries something, with the surface it acts against (the one at k+1)."""
    for nm, row in surfaces.items():
        carrying = _carrying(traj, nm, mg)
        for k in np.flatnonzero(carrying[1:]):
            if row[k + 1] is not None:
                yield nm, int(k), row[k + 1]


def contact_interval_row(robot: Robot, traj, surfaces, radius, mg, positions) -> CheckRow:
    """The farthest a point that carries a force over an interval is from its surface, at the
    interval's two knots (``positions``: {point: (N, 3)} at the knots) and between them."""
    worst, where, s = 0.0, "", fractions()
    between = between_knots(traj.q, s)
    for nm, k, surface in force_intervals(traj, surfaces, mg):
        body, offset = robot.point_on_body(nm)
        points = [(0.0, positions[nm][k])] + [(f, K.point_position(robot, q, body, offset))
                                              for f, q in zip(s, between[k], strict=True)] \
            + [(1.0, positions[nm][k + 1])]
        for frac, p in points:
            off = surface.misplacement(p, radius.get(nm, 0.0))
            if off > worst:
                at = {0.0: f"at knot {k}", 1.0: f"at knot {k + 1}"}.get(frac, f"{frac:.2f} of the way")
                worst, where = off, f"worst {nm} over knots {k}-{k + 1}, {at}, on {surface.name}"
    return CheckRow("force over an interval with its point off its surface", worst, "m", ON_SURFACE,
                    where or "every force acts with its point on its surface")


def slip_row(robot: Robot, traj, surfaces, radius, mg) -> CheckRow:
    """The fastest that the point where a force acts slides along its surface over an
    interval the force acts in with the point on its surface at both ends: the material point
    where it touches, at the interval's middle configuration, moving at the interval's velocity
    v_k+1 (a point held at both ends moves by its curvature only; a sphere that turns in place
    slides by its radius times the turn). An interval that begins off the surface is the row
    above's."""
    worst, where = 0.0, ""
    for nm, k, surface in force_intervals(traj, surfaces, mg):
        body, centre = robot.point_on_body(nm)
        r = radius.get(nm, 0.0)
        ends = (traj.q[k], traj.q[k + 1])
        if max(surface.misplacement(K.point_position(robot, q, body, centre), r) for q in ends) > ON_SURFACE:
            continue
        speed = float(np.linalg.norm(sliding_velocity(robot, 0.5 * (ends[0] + ends[1]), traj.v[k + 1], nm,
                                                      surface, r)))
        if speed > worst:
            worst, where = speed, f"worst {nm} over knots {k}-{k + 1}"
    return CheckRow("slip where a force acts", worst, "m/s", SLIP, where or "no force slides")


def sliding_velocity(robot: Robot, q, v, point: str, surface, radius: float = 0.0) -> np.ndarray:
    """(s,) the velocity along ``surface``'s sliding directions of the material point where the
    contact ``point`` (a sphere of ``radius``) touches it, at configuration q moving at v (DART's
    Jacobian at that point)."""
    body, centre = robot.point_on_body(point)
    pose = K.frame_pose(robot, q, body)
    rot, origin = pose[:3, :3], pose[:3, 3]
    touching = surface.touching_point(rot @ centre + origin, radius)
    jac = K.point_jacobian(robot, q, body, rot.T @ (touching - origin))
    return surface.sliding() @ (jac @ v)


def residual_rows(robot: Robot, traj, base_residuals: np.ndarray, mg: float) -> list[CheckRow]:
    """The floating-base residual at knots 1..N-1 (``base_residuals`` (N-1, nb)) as a world
    force and a torque about the COM: their lengths, max and median."""
    wrench = np.array([dynamics.base_wrench(robot, q, tau) for q, tau in
                       zip(traj.q[1:], base_residuals, strict=True)])
    force = np.linalg.norm(wrench[:, 3:], axis=1) / mg
    torque = np.linalg.norm(wrench[:, :3], axis=1) / mg

    def note(values):
        k = int(np.argmax(values)) + 1
        return f"median {np.median(values):.3g}, worst at knot {k}"

    return [CheckRow("floating-base residual force", float(force.max()), "m g", RESIDUAL, note(force)),
            CheckRow("floating-base residual torque about the COM", float(torque.max()), "m g m", RESIDUAL,
                     note(torque))]


def penetration_rows(traj, distances) -> list[CheckRow]:
    """For each distance constraint, how deep its closest pair is inside each other at the
    knots and between them."""
    s = fractions()
    qs = np.concatenate([traj.q, between_knots(traj.q, s).reshape(-1, traj.q.shape[1])])
    rows = []
    for c in distances:
        near = np.flatnonzero(c.model.near(qs, PENETRATION))     # elsewhere no pair is that close
        depths = np.array([-c.min_distance(qs[i]) for i in near])
        inside = near[depths > 0] if near.size else near
        depth = float(depths.max(initial=0.0))
        n = traj.num_knots
        knots = sorted({int(i) if i < n else int((i - n) // len(s)) for i in inside})
        note = (f"{len(inside)} of {len(qs)} configurations; worst {depth * 1e3:.1f} mm; at or after "
                f"knots {knots[:6]}{' ...' if len(knots) > 6 else ''}") if inside.size else \
            f"no pair inside another in {len(qs)} configurations"
        rows.append(CheckRow(f"{c.name}: bodies inside each other, at and between knots", max(0.0, depth),
                             "m", PENETRATION, note))
    return rows


def speed_row(robot: Robot, traj) -> CheckRow:
    """The largest joint speed against the model's velocity limits (a ratio; the torques
    against theirs are a row of the first part, which a problem may impose)."""
    nb = robot.base_dofs
    names, limits = robot.dof_names[nb:], robot.velocity_limits[nb:]
    speeds = np.abs(traj.v[:, nb:]).max(axis=0)
    known = np.isfinite(limits) & (limits > 0)
    if not known.any():
        worst = int(np.argmax(speeds))
        return CheckRow("largest joint speed", float(speeds[worst]), "rad/s", None,
                        f"{names[worst]}; the model gives no velocity limits")
    ratio = np.where(known, speeds / np.where(known, limits, 1.0), 0.0)
    worst, bound = int(np.argmax(ratio)), 1.0 + LIMIT_SLACK
    return CheckRow("joint speed / the model's velocity limit", float(ratio[worst]), "ratio", bound,
                    f"worst {names[worst]}: {speeds[worst]:.3g} of {limits[worst]:.3g} rad/s; "
                    f"{int(np.sum(ratio > bound))} joints over")


def bounce_row(surfaces, radius, positions) -> CheckRow:
    """Touch, lift, touch again: the times a point that may touch a surface comes back to it
    within one contact phase (a run of knots where it has a surface), touching meaning nearer
    than CONTACT_GAP (``positions``: {point: (N, 3)} at the knots)."""
    count, where = 0, []
    for nm, row in surfaces.items():
        has = np.array([s is not None for s in row])
        for first, last in runs(has):
            gaps = [row[k].gap(positions[nm][k], radius.get(nm, 0.0)) for k in range(first, last + 1)]
            touching = np.array(gaps) <= CONTACT_GAP
            touches = runs(touching)
            if len(touches) > 1:
                count += len(touches) - 1
                where += [f"{nm} lifts after knot {first + a[1]}, touches at {first + b[0]}"
                          for a, b in zip(touches, touches[1:], strict=False)]
    return CheckRow("bounces: a contact that lifts and touches again", float(count), "times", 0.0,
                    "; ".join(where[:3]) + (" ..." if len(where) > 3 else "") if where else "none")


def runs(flags) -> list[tuple[int, int]]:
    """(first, last) indices of each run of True."""
    out, start = [], None
    for k, f in enumerate([*flags, False]):
        if f and start is None:
            start = k
        elif not f and start is not None:
            out.append((start, k - 1))
            start = None
    return out


def physics_rows(robot: Robot, traj, surfaces, radius, base_residuals, positions,
                 distances=()) -> list[CheckRow]:
    """Every row of the certificate's second part (the module docstring). ``surfaces``: {point:
    (N,) the surface it is on or may touch at each knot, None elsewhere}; ``base_residuals``
    (N-1, nb) from inverse dynamics at knots 1..N-1; ``positions``: {point: (N, 3)} every
    point of ``surfaces`` at the knots."""
    mg = robot.mass * 9.81
    return [contact_interval_row(robot, traj, surfaces, radius, mg, positions),
            slip_row(robot, traj, surfaces, radius, mg),
            *residual_rows(robot, traj, base_residuals, mg), *penetration_rows(traj, distances),
            speed_row(robot, traj), bounce_row(surfaces, radius, positions)]


__all__ = ["BETWEEN", "CONTACT_GAP", "FORCE_FLOOR", "LIMIT_SLACK", "ON_SURFACE", "PENETRATION", "RESIDUAL",
           "SLIP", "between_knots", "bounce_row", "contact_interval_row", "force_intervals", "fractions",
           "speed_row", "penetration_rows", "physics_rows", "residual_rows", "runs", "sliding_velocity",
           "slip_row"]
