"""Kinematics and centroidal quantities, the one module that reads DART's kinematic state.

All quantities are in world coordinates. Jacobians map the velocity ``v`` (see
:mod:`wholebody.robot` for its layout) to world velocities; because ``v`` is also the
tangent coordinate of :func:`integrate`, a Jacobian is the derivative along the tangent
perturbation ``q ⊕ δ = integrate(q, δ, 1)``. :func:`tangent_map` converts such a derivative
into one with respect to the raw coordinates ``q`` (``d/dq = d/dδ @ tangent_map(q)``).

Centroidal momentum ``H = [k; l]`` stacks the angular momentum about the whole-body COM
``k`` [kg m^2/s] and the linear momentum ``l`` [kg m/s], both in world axes:
``H = A(q) v`` with ``A`` the (6, nv) centroidal momentum matrix (Orin and Goswami, 2008).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from . import knot_kinematics
from .errors import DimensionError, NonFiniteError, UnsupportedModelError
from .robot import ContactPoint, Robot
from .spatial import skew, so3_exp, so3_left_jacobian, so3_log

# --------------------------------------------------------------------------------- state


def _set_q(robot: Robot, q) -> np.ndarray:
    q = robot.check_configuration(q)
    robot.skeleton.setPositions(q)
    return q


def _point(point, name="point") -> np.ndarray:
    if point is None:
        return np.zeros(3)
    arr = np.asarray(point, dtype=float)
    if arr.shape != (3,):
        raise DimensionError(f"{name} has shape {arr.shape}, expected (3,)")
    if not np.all(np.isfinite(arr)):
        raise NonFiniteError(f"{name} contains NaN or inf: {arr.tolist()}")
    return arr


def _body_offset(robot: Robot, frame: str, point) -> tuple[object, np.ndarray]:
    """The BodyNode carrying ``frame`` and ``point`` (given in frame coordinates) in body
    coordinates."""
    f = robot.frame(frame)
    return robot.skeleton.getBodyNode(f.body), f.offset[:3, :3] @ _point(point) + f.offset[:3, 3]


# ------------------------------------------------------------------------- frames, points


def frame_pose(robot: Robot, q, frame: str) -> np.ndarray:
    """World pose of a named frame, (4, 4)."""
    _set_q(robot, q)
    f = robot.frame(frame)
    return robot.skeleton.getBodyNode(f.body).getWorldTransform().matrix() @ f.offset


def point_position(robot: Robot, q, frame: str, point=None) -> np.ndarray:
    """World position [m] of ``point`` (frame coordinates, default the origin), (3,)."""
    _set_q(robot, q)
    body, offset = _body_offset(robot, frame, point)
    return body.getWorldTransform().multiply(offset)


def point_jacobian(robot: Robot, q, frame: str, point=None) -> np.ndarray:
    """(3, nv) Jacobian of the world position of ``point`` fixed in ``frame``."""
    _set_q(robot, q)
    body, offset = _body_offset(robot, frame, point)
    return np.asarray(robot.skeleton.getLinearJacobian(body, offset))


def frame_jacobian(robot: Robot, q, frame: str) -> np.ndarray:
    """(6, nv) Jacobian of a frame: rows [angular velocity; velocity of the frame origin]."""
    _set_q(robot, q)
    body, offset = _body_offset(robot, frame, None)
    return np.asarray(robot.skeleton.getWorldJacobian(body, offset))


def _resolve_points(robot: Robot, points) -> list[ContactPoint]:
    if points is None:
        return robot.all_contact_points()
    if isinstance(points, str):
        return list(robot.contact_set(points))
    out: list[ContactPoint] = []
    for p in points:
        out.extend(robot.contact_set(p) if isinstance(p, str) else [p])
    return out


def contact_positions(robot: Robot, q, points: str | Iterable = None) -> np.ndarray:
    """(k, 3) world positions of contact points: a set name, a list of set names or
    ContactPoints, or None for every contact point of the robot."""
    _set_q(robot, q)
    pts = _resolve_points(robot, points)
    sk = robot.skeleton
    return np.array([sk.getBodyNode(p.body).getWorldTransform().multiply(p.position) for p in pts]
                    ).reshape(len(pts), 3)


def contact_jacobians(robot: Robot, q, points: str | Iterable = None) -> np.ndarray:
    """(3k, nv) stacked point Jacobians of the same points as :func:`contact_positions`."""
    _set_q(robot, q)
    pts = _resolve_points(robot, points)
    sk = robot.skeleton
    if not pts:
        return np.zeros((0, robot.nv))
    return np.vstack([sk.getLinearJacobian(sk.getBodyNode(p.body), p.position) for p in pts])


# ---------------------------------------------------------------------------------- COM


def com(robot: Robot, q) -> np.ndarray:
    """Whole-body centre of mass [m], (3,)."""
    _set_q(robot, q)
    return np.asarray(robot.skeleton.getCOM())


def com_jacobian(robot: Robot, q) -> np.ndarray:
    """(3, nv) Jacobian of the whole-body COM."""
    _set_q(robot, q)
    return np.asarray(robot.skeleton.getCOMLinearJacobian())


# --------------------------------------------------------------------- centroidal momentum


def _require_floating_base(robot: Robot, what: str):
    if not robot.has_floating_base:
        raise UnsupportedModelError(f"{what} needs a floating base (FreeJoint root); robot "
                                    f"{robot.name!r} has a {robot.skeleton.getRootJoint().getType()}")


def centroidal_momentum_matrix(robot: Robot, q) -> np.ndarray:
    """A(q), (6, nv): rows [angular momentum about the COM; linear momentum], world axes.

    The first six rows of the joint-space mass matrix give the momentum conjugate to the
    base velocity: the angular momentum about the base origin o and the linear momentum
    (because DART's base velocity is world-aligned). Moving the moment point to the COM c:
    ``A = [[I, [o - c]x], [0, I]] M[:6, :]``.
    """
    _require_floating_base(robot, "the centroidal momentum matrix")
    _set_q(robot, q)
    sk = robot.skeleton
    top = np.asarray(sk.getMassMatrix())[:6, :]
    shift = skew(q[3:6] - np.asarray(sk.getCOM()))
    out = top.copy()
    out[:3] += shift @ top[3:6]
    return out


def mass_matrix(robot: Robot, q) -> np.ndarray:
    """The joint-space mass matrix M(q), (nv, nv) (DART's)."""
    _set_q(robot, q)
    return np.asarray(robot.skeleton.getMassMatrix(), dtype=float).copy()


def centroidal_momentum(robot: Robot, q, v) -> np.ndarray:
    """H = A(q) v, (6,): [angular momentum about the COM; linear momentum]."""
    v = robot.check_velocity(v)
    return centroidal_momentum_matrix(robot, q) @ v


def centroidal_momentum_dq(robot: Robot, q, v) -> np.ndarray:
    """d(A(q) v)/dq along tangent perturbations, (6, nv): column k is
    d/dε [A(q ⊕ ε e_k) v] at ε = 0. Multiply by :func:`tangent_map` for d/dq.

    Analytic (no finite differences), computed by :mod:`wholebody.knot_kinematics`. With
    spatial quantities about the world origin, the total momentum is h0 = Σ_i I_i V_i.
    Moving joint k rigidly moves its subtree, so

        ∂h0/∂q_k = S_k ×* h_sub(k) − I_c(k) (S_k × V_parent(k))

    with S_k the joint's motion subspace, h_sub and I_c the subtree momentum and composite
    inertia, V_parent the twist of the joint's parent body (for the base rotations, the base
    twist; for the base translations, zero since the base velocity is world-aligned). Then
    H = [L0 − c × l; l] gives ∂H/∂q_k = [∂L0 − (J_c e_k) × l − c × ∂l; ∂l].
    """
    _require_floating_base(robot, "the centroidal momentum derivative")
    q, v = robot.check_configuration(q), robot.check_velocity(v)
    return knot_kinematics.evaluate(robot, q[None], v=v[None], tangent=True).momentum_dq[0]


def centroidal_momentum_matrix_composite(robot: Robot, q) -> np.ndarray:
    """A(q) assembled from composite inertias (A0 e_k = I_c(k) S_k, by
    :mod:`wholebody.knot_kinematics`), an independent path to
    :func:`centroidal_momentum_matrix` used to cross-check it."""
    _require_floating_base(robot, "the centroidal momentum matrix")
    q = robot.check_configuration(q)
    return knot_kinematics.evaluate(robot, q[None], derivatives=False).momentum_matrix[0]


# ---------------------------------------------------------------- configuration integration


def _check_dt(dt) -> float:
    dt = float(dt)
    if not np.isfinite(dt):
        raise NonFiniteError(f"dt must be finite, got {dt}")
    return dt


def integrate(robot: Robot, q, v, dt: float = 1.0) -> np.ndarray:
    """The configuration reached from q moving with constant velocity v for dt [s].

    The base turns about its own origin by the world angular velocity, R' = exp(ω dt) R,
    and its origin moves by v_o dt; joints move by v dt. This is DART's FreeJoint
    integration (``Skeleton.integratePositions``).
    """
    q = robot.check_configuration(q)
    v = robot.check_velocity(v)
    dt = _check_dt(dt)
    out = q + v * dt
    if robot.has_floating_base:
        out[:3] = so3_log(so3_exp(v[:3] * dt) @ so3_exp(q[:3]))
    return out


def difference(robot: Robot, q0, q1) -> np.ndarray:
    """q1 ⊖ q0: the velocity v with integrate(q0, v, 1) == q1, (nv,)."""
    q0 = robot.check_configuration(q0, "q0")
    q1 = robot.check_configuration(q1, "q1")
    out = q1 - q0
    if robot.has_floating_base:
        out[:3] = so3_log(so3_exp(q1[:3]) @ so3_exp(q0[:3]).T)
    return out


def interpolate(robot: Robot, q0, q1, s: float) -> np.ndarray:
    """The configuration a fraction s of the way from q0 to q1 at constant velocity:
    integrate(q0, s (q1 ⊖ q0)); the base turns about a fixed world axis."""
    return integrate(robot, q0, s * difference(robot, q0, q1))


def tangent_map(robot: Robot, q) -> np.ndarray:
    """(nv, nq) matrix E with q ⊕ (E dq) = q + dq to first order, so that the derivative of
    any function with respect to the coordinates is its tangent derivative times E.
    For the base rotation vector r, E = J_l(r) (the SO(3) left Jacobian); identity elsewhere."""
    q = robot.check_configuration(q)
    out = np.eye(robot.nv)
    if robot.has_floating_base:
        out[:3, :3] = so3_left_jacobian(q[:3])
    return out


def random_configuration(robot: Robot, rng: np.random.Generator, base_spread: float = 1.0) -> np.ndarray:
    """A random q: joints uniform within their limits (or [-pi, pi] where unbounded), base
    orientation a random rotation vector of norm < pi, base origin within ``base_spread`` m."""
    lo = np.where(np.isfinite(robot.position_lower), robot.position_lower, -np.pi)
    hi = np.where(np.isfinite(robot.position_upper), robot.position_upper, np.pi)
    q = rng.uniform(lo, hi)
    if robot.has_floating_base:
        axis = rng.normal(size=3)
        q[:3] = axis / np.linalg.norm(axis) * rng.uniform(0, 0.95 * np.pi)
        q[3:6] = rng.uniform(-base_spread, base_spread, size=3)
    return q


__all__: Sequence[str] = [
    "frame_pose", "point_position", "point_jacobian", "frame_jacobian", "contact_positions",
    "contact_jacobians", "com", "com_jacobian", "centroidal_momentum_matrix",
    "centroidal_momentum", "centroidal_momentum_dq", "centroidal_momentum_matrix_composite",
    "integrate", "difference", "tangent_map", "random_configuration",
]
