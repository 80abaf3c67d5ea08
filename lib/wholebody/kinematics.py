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

from .errors import DimensionError, NonFiniteError, UnsupportedModelError
from .robot import ContactPoint, Robot
from .spatial import cross, force_cross, motion_cross, skew, so3_exp, so3_left_jacobian, so3_log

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


def centroidal_momentum(robot: Robot, q, v) -> np.ndarray:
    """H = A(q) v, (6,): [angular momentum about the COM; linear momentum]."""
    v = robot.check_velocity(v)
    return centroidal_momentum_matrix(robot, q) @ v


class _Tree:
    """Per-robot topology for the momentum derivative: parents, joint axes, inertias."""

    def __init__(self, robot: Robot):
        sk = robot.skeleton
        self.bodies = [sk.getBodyNode(i) for i in range(sk.getNumBodyNodes())]
        nb = len(self.bodies)
        self.parent = np.full(nb, -1)
        self.dof = np.full(nb, -1)       # DOF of the body's parent joint; -1 for weld / root
        self.revolute = np.zeros(nb, bool)
        self.axis = np.zeros((nb, 3))    # joint axis and origin in the child-body frame
        self.origin = np.zeros((nb, 3))
        for i, b in enumerate(self.bodies):
            pb = b.getParentBodyNode()
            p = -1 if pb is None else pb.getIndexInSkeleton()
            if p >= i:
                raise UnsupportedModelError("bodies are not ordered parents first")
            j = b.getParentJoint()
            kind = j.getType()
            if kind in ("RevoluteJoint", "PrismaticJoint"):
                t_cj = j.getTransformFromChildBodyNode().matrix()
                self.axis[i] = t_cj[:3, :3] @ np.asarray(j.getAxis())
                self.origin[i] = t_cj[:3, 3]
                self.revolute[i] = kind == "RevoluteJoint"
                self.dof[i] = j.getIndexInSkeleton(0)
            elif not (kind == "WeldJoint" or (kind == "FreeJoint" and p == -1)):
                raise UnsupportedModelError(
                    f"the centroidal momentum derivative handles a FreeJoint root and revolute, "
                    f"prismatic or weld joints; joint {j.getName()!r} is a {kind}")
            self.parent[i] = p
        self.moving = np.flatnonzero(self.dof >= 0)
        self.mass = np.array([b.getInertia().getMass() for b in self.bodies])
        self.local_com = np.array([b.getInertia().getLocalCOM() for b in self.bodies])
        self.local_inertia = np.array([b.getInertia().getMoment() for b in self.bodies])


def _tree(robot: Robot) -> _Tree:
    tree = getattr(robot, "_momentum_tree", None)
    if tree is None:
        tree = robot._momentum_tree = _Tree(robot)
    return tree


def _batch_skew(w: np.ndarray) -> np.ndarray:
    out = np.zeros(w.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -w[..., 2], w[..., 1], -w[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = w[..., 2], -w[..., 1], w[..., 0]
    return out


def _composite_pass(robot: Robot, q, v):
    """Body twists, composite inertias and subtree momenta, all about the world origin, plus
    every DOF's motion subspace S (6, nv) in the same coordinates."""
    tree = _tree(robot)
    _set_q(robot, q)
    v = robot.check_velocity(v)
    t = np.array([b.getWorldTransform().matrix() for b in tree.bodies])
    rot, pos = t[:, :3, :3], t[:, :3, 3]
    # Spatial inertias about the world origin (see spatial.spatial_inertia), batched.
    c = np.einsum("bij,bj->bi", rot, tree.local_com) + pos
    cx = _batch_skew(c)
    m = tree.mass[:, None, None]
    inertia = np.empty((len(tree.bodies), 6, 6))
    inertia[:, :3, :3] = rot @ tree.local_inertia @ rot.transpose(0, 2, 1) - m * cx @ cx
    inertia[:, :3, 3:] = m * cx
    inertia[:, 3:, :3] = -m * cx
    inertia[:, 3:, 3:] = m * np.eye(3)
    # Motion subspaces: the base (world-aligned), then one column per 1-DOF joint.
    S = np.zeros((6, robot.nv))
    S[:3, :3] = np.eye(3)
    S[3:, :3] = skew(pos[0])
    S[3:, 3:6] = np.eye(3)
    mv = tree.moving
    axis = np.einsum("bij,bj->bi", rot[mv], tree.axis[mv])
    origin = np.einsum("bij,bj->bi", rot[mv], tree.origin[mv]) + pos[mv]
    rev = tree.revolute[mv]
    S[:3, tree.dof[mv]] = (axis * rev[:, None]).T
    S[3:, tree.dof[mv]] = np.where(rev[:, None], np.cross(origin, axis), axis).T
    twist = np.zeros((len(tree.bodies), 6))
    twist[0] = S[:, :6] @ v[:6]
    for i in range(1, len(tree.bodies)):
        k = tree.dof[i]
        twist[i] = twist[tree.parent[i]] + (S[:, k] * v[k] if k >= 0 else 0.0)
    subtree = np.einsum("bij,bj->bi", inertia, twist)
    composite = inertia
    for i in range(len(tree.bodies) - 1, 0, -1):
        composite[tree.parent[i]] += composite[i]
        subtree[tree.parent[i]] += subtree[i]
    return tree, S, twist, composite, subtree


def centroidal_momentum_dq(robot: Robot, q, v) -> np.ndarray:
    """d(A(q) v)/dq along tangent perturbations, (6, nv): column k is
    d/dε [A(q ⊕ ε e_k) v] at ε = 0. Multiply by :func:`tangent_map` for d/dq.

    Analytic (no finite differences). With spatial quantities about the world origin, the
    total momentum is h0 = Σ_i I_i V_i. Moving joint k rigidly moves its subtree, so

        ∂h0/∂q_k = S_k ×* h_sub(k) − I_c(k) (S_k × V_parent(k))

    with S_k the joint's motion subspace, h_sub and I_c the subtree momentum and composite
    inertia, V_parent the twist of the joint's parent body (for the base rotations, the base
    twist; for the base translations, zero since the base velocity is world-aligned). Then
    H = [L0 − c × l; l] gives ∂H/∂q_k = [∂L0 − (J_c e_k) × l − c × ∂l; ∂l].
    """
    _require_floating_base(robot, "the centroidal momentum derivative")
    tree, S, twist, composite, subtree = _composite_pass(robot, q, v)
    nv = robot.nv
    h_sub = np.zeros((6, nv))
    v_parent = np.zeros((6, nv))
    ic = np.zeros((nv, 6, 6))
    h_sub[:, :6] = subtree[0][:, None]
    ic[:6] = composite[0]
    v_parent[:, :3] = twist[0][:, None]
    mv = tree.moving
    h_sub[:, tree.dof[mv]] = subtree[mv].T
    ic[tree.dof[mv]] = composite[mv]
    v_parent[:, tree.dof[mv]] = twist[tree.parent[mv]].T
    dh0 = force_cross(S, h_sub) - np.einsum("kij,jk->ik", ic, motion_cross(S, v_parent))
    h0 = subtree[0]
    c = np.asarray(robot.skeleton.getCOM())
    jc = np.asarray(robot.skeleton.getCOMLinearJacobian())
    out = np.empty((6, nv))
    out[3:] = dh0[3:]
    out[:3] = dh0[:3] - cross(jc, h0[3:][:, None]) - cross(c[:, None], dh0[3:])
    return out


def centroidal_momentum_matrix_composite(robot: Robot, q) -> np.ndarray:
    """A(q) assembled from composite inertias (A0 e_k = I_c(k) S_k), an independent path to
    :func:`centroidal_momentum_matrix` used to cross-check it."""
    _require_floating_base(robot, "the centroidal momentum matrix")
    tree, S, _, composite, _ = _composite_pass(robot, q, np.zeros(robot.nv))
    a0 = np.zeros((6, robot.nv))
    a0[:, :6] = composite[0] @ S[:, :6]
    mv = tree.moving
    a0[:, tree.dof[mv]] = np.einsum("bij,jb->ib", composite[mv], S[:, tree.dof[mv]])
    c = np.asarray(robot.skeleton.getCOM())
    a0[:3] -= skew(c) @ a0[3:]
    return a0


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
