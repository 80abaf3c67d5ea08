"""Kinematics of many configurations at once: the knots of a trajectory.

A trajectory optimizer needs, at every knot, the COM, the centroidal momentum matrix A(q),
the contact points and their derivatives. Asking DART for each quantity at each knot costs a
Python call per quantity per knot (measured, it was most of the time of an IPOPT solve of
the walking trot). Here DART gives the model once (:class:`Tree`: parents, joint frames and
axes, inertias), and everything is computed for all knots together (numpy, batched over the
knots), with spatial quantities about the world origin (see :mod:`wholebody.spatial`):

* body poses as products of joint transforms from the root, as DART composes them;
* motion subspaces S_k of every DOF, composite inertias I_c and A0 e_k = I_c(k) S_k, so that
  A = [[1, -[c]x], [0, 1]] A0 and the COM Jacobian is A0's linear rows over the mass;
* a point p fixed on body b moves with J_p e_k = v_k + w_k x p for every DOF k on the path
  from the root to b (S_k = [w_k; v_k]);
* d(A v)/dq from the subtree momenta (:func:`wholebody.kinematics.centroidal_momentum_dq`
  states the formula).

:func:`wholebody.kinematics.centroidal_momentum_dq` and
:func:`~wholebody.kinematics.centroidal_momentum_matrix_composite` are the one-knot case of
this module; the tests compare it with DART's own poses, COM, Jacobians and mass matrix.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np

from .errors import DimensionError, NonFiniteError, UnsupportedModelError
from .robot import Robot
from .spatial import cross, force_cross, motion_cross, skews, so3_exps, so3_left_jacobians


class Tree:
    """Per-robot topology: parents, joint axes, inertias, the DOFs above every body."""

    def __init__(self, robot: Robot):
        sk = robot.skeleton
        if not robot.has_floating_base:
            raise UnsupportedModelError(f"knot kinematics needs a floating base (FreeJoint root); robot "
                                        f"{robot.name!r} has a {sk.getRootJoint().getType()}")
        self.bodies = [sk.getBodyNode(i) for i in range(sk.getNumBodyNodes())]
        self.index = {b.getName(): i for i, b in enumerate(self.bodies)}
        nb = len(self.bodies)
        self.parent = np.full(nb, -1)
        self.dof = np.full(nb, -1)       # DOF of the body's parent joint; -1 for weld / root
        self.revolute = np.zeros(nb, bool)
        self.axis = np.zeros((nb, 3))    # joint axis and origin in the child-body frame
        self.origin = np.zeros((nb, 3))
        self.above = np.zeros((nb, robot.nv), bool)     # DOFs on the path from the root
        self.joint_in_parent = np.zeros((nb, 4, 4))     # parent joint frame in the parent body
        self.child_in_joint = np.zeros((nb, 4, 4))      # the body in its parent joint's frame
        self.joint_axis = np.zeros((nb, 3))             # in the joint frame
        for i, b in enumerate(self.bodies):
            pb = b.getParentBodyNode()
            p = -1 if pb is None else pb.getIndexInSkeleton()
            if p >= i:
                raise UnsupportedModelError("bodies are not ordered parents first")
            j = b.getParentJoint()
            kind = j.getType()
            t_cj = j.getTransformFromChildBodyNode().matrix()
            self.joint_in_parent[i] = j.getTransformFromParentBodyNode().matrix()
            self.child_in_joint[i] = np.linalg.inv(t_cj)
            if kind in ("RevoluteJoint", "PrismaticJoint"):
                self.joint_axis[i] = np.asarray(j.getAxis())
                self.axis[i] = t_cj[:3, :3] @ self.joint_axis[i]
                self.origin[i] = t_cj[:3, 3]
                self.revolute[i] = kind == "RevoluteJoint"
                self.dof[i] = j.getIndexInSkeleton(0)
            elif not (kind == "WeldJoint" or (kind == "FreeJoint" and p == -1)):
                raise UnsupportedModelError(
                    f"knot kinematics handles a FreeJoint root and revolute, prismatic or weld "
                    f"joints; joint {j.getName()!r} is a {kind}")
            self.parent[i] = p
            self.above[i] = self.above[p] if p >= 0 else np.r_[np.ones(6, bool), np.zeros(robot.nv - 6, bool)]
            if self.dof[i] >= 0:
                self.above[i, self.dof[i]] = True
        self.moving = np.flatnonzero(self.dof >= 0)
        self.mass = np.array([b.getInertia().getMass() for b in self.bodies])
        self.total_mass = float(self.mass.sum())
        self.local_com = np.array([b.getInertia().getLocalCOM() for b in self.bodies])
        self.local_inertia = np.array([b.getInertia().getMoment() for b in self.bodies])


_TREES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()     # robot -> its Tree


def tree(robot: Robot) -> Tree:
    """The robot's :class:`Tree`, built once."""
    if robot not in _TREES:
        _TREES[robot] = Tree(robot)
    return _TREES[robot]


@dataclass
class KnotKinematics:
    """Quantities at N configurations; P points; derivatives are with respect to the
    coordinates q (the tangent map applied) unless asked along the tangent, None unless
    asked for.

    com (N, 3); momentum_matrix A (N, 6, nv); points (N, P, 3); rotations (N, P, 3, 3) of
    the points' bodies; com_dq (N, 3, nq); points_dq (N, P, 3, nq); turns_dq (N, P, 3, nq),
    the derivative of the points' bodies' world rotation along a left perturbation (its
    angular-velocity Jacobian: a change dq turns the body by exp([turns_dq dq]x)); momentum_dq
    d(A v)/dq (N, 6, nq), given velocities only.
    """

    com: np.ndarray
    momentum_matrix: np.ndarray
    points: np.ndarray
    rotations: np.ndarray | None = None
    com_dq: np.ndarray | None = None
    points_dq: np.ndarray | None = None
    turns_dq: np.ndarray | None = None
    momentum_dq: np.ndarray | None = None


def world_transforms(t_: Tree, q: np.ndarray) -> np.ndarray:
    """(N, nb, 4, 4) world poses of every body at every configuration: the product of joint
    transforms from the root (DART's own convention: parent body -> joint frame -> motion of
    the joint -> child body; a FreeJoint moves by [exp(q[:3]), q[3:6]])."""
    n, nb = q.shape[0], len(t_.bodies)
    out = np.empty((n, nb, 4, 4))
    motion = np.zeros((n, 4, 4))
    motion[:, 3, 3] = 1.0
    for i in range(nb):
        k = t_.dof[i]
        if t_.parent[i] < 0:                                    # the FreeJoint root
            motion[:, :3, :3] = so3_exps(q[:, :3])
            motion[:, :3, 3] = q[:, 3:6]
        elif k < 0:                                             # weld
            motion[:] = np.eye(4)
        elif t_.revolute[i]:
            motion[:, :3, :3] = so3_exps(q[:, k, None] * t_.joint_axis[i])
            motion[:, :3, 3] = 0.0
        else:                                                   # prismatic
            motion[:, :3, :3] = np.eye(3)
            motion[:, :3, 3] = q[:, k, None] * t_.joint_axis[i]
        local = t_.joint_in_parent[i] @ motion @ t_.child_in_joint[i]
        out[:, i] = local if t_.parent[i] < 0 else out[:, t_.parent[i]] @ local
    return out


def _check(robot: Robot, x, size: int, name: str) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != size:
        raise DimensionError(f"{name} has shape {arr.shape}, expected (N, {size}) for robot {robot.name!r}")
    if not np.all(np.isfinite(arr)):
        bad = np.flatnonzero(~np.isfinite(arr).all(axis=1))
        raise NonFiniteError(f"{name} contains NaN or inf at knots {bad.tolist()}")
    return arr


def evaluate(robot: Robot, q, points=(), v=None, derivatives: bool = True,
             tangent: bool = False) -> KnotKinematics:
    """Kinematics at the configurations q (N, nq) of the contact points ``points``
    (:class:`~wholebody.robot.ContactPoint` list). With ``derivatives``, the COM and point
    Jacobians with respect to q (``tangent=True``: along tangent perturbations, the
    Jacobians that map v); with velocities v (N, nv) besides, d(A v)/dq."""
    t_ = tree(robot)
    q = _check(robot, q, robot.nq, "q")
    n, nv = q.shape[0], robot.nv
    rot, pos, com, inertia, composite, S, a0 = _mass_distribution(t_, q)
    body_of = np.array([t_.index[p.body] for p in points], int)
    offsets = np.array([p.position for p in points], float).reshape(-1, 3)
    point_pos = np.einsum("npij,pj->npi", rot[:, body_of], offsets) + pos[:, body_of]
    A = a0.copy()
    A[:, :3] -= skews(com) @ a0[:, 3:]
    out = KnotKinematics(com, A, point_pos, rot[:, body_of])
    if not derivatives:
        return out
    jl = so3_left_jacobians(q[:, :3])

    def coordinates(jac):             # tangent derivative -> derivative w.r.t. q, last axis
        if tangent:
            return jac
        jac = jac.copy()
        jl_ = jl.reshape((n,) + (1,) * (jac.ndim - 3) + (3, 3))
        jac[..., :3] = jac[..., :3] @ jl_
        return jac

    com_tangent = a0[:, 3:] / t_.total_mass
    out.com_dq = coordinates(com_tangent)
    s_ang, s_lin = S[:, None, :3], S[:, None, 3:]       # (N, 1, 3, nv)
    jp = s_lin + np.cross(s_ang, point_pos[..., None], axisa=2, axisb=2, axisc=2)
    out.points_dq = coordinates(jp * t_.above[body_of][None, :, None, :])
    out.turns_dq = coordinates(np.broadcast_to(s_ang, jp.shape) * t_.above[body_of][None, :, None, :])
    if v is not None:
        v = _check(robot, v, nv, "v")
        if v.shape[0] != n:
            raise DimensionError(f"v has {v.shape[0]} rows, q has {n}")
        out.momentum_dq = coordinates(_momentum_dq(t_, S, inertia, composite, com, com_tangent, v))
    return out


def momentum_matrix_dq(robot: Robot, q) -> np.ndarray:
    """The derivatives of A(q)'s columns, (N, nv, 6, nq): [n, i] = d(A(q) e_i)/dq at q[n].
    A(q) v is linear in v, so d(A v)/dq = Σ_i v_i [n, i]: the second derivatives of the rows
    A(q) v = H (their curvature, :meth:`wholebody.trajopt.sets.Coupling.curvature`). The
    kinematics once per configuration, the subtree momenta once per unit velocity."""
    t_ = tree(robot)
    q = _check(robot, q, robot.nq, "q")
    n, nv = q.shape[0], robot.nv
    _, _, com, inertia, composite, S, a0 = _mass_distribution(t_, q)

    def each_velocity(a):
        return np.repeat(a, nv, axis=0)

    unit = np.tile(np.eye(nv), (n, 1))
    out = _momentum_dq(t_, each_velocity(S), each_velocity(inertia), each_velocity(composite),
                       each_velocity(com), each_velocity(a0[:, 3:] / t_.total_mass), unit)
    out[..., :3] = out[..., :3] @ each_velocity(so3_left_jacobians(q[:, :3]))      # tangent -> q
    return out.reshape(n, nv, 6, robot.nq)


def _mass_distribution(t_: Tree, q):
    """Per configuration: the bodies' world rotations and positions, the COM, the bodies' spatial
    and composite inertias (:func:`_spatial_inertias`), the motion subspaces S and A0 (the
    momentum about the world origin, A0 e_k = I_c(k) S_k)."""
    n, nv = q.shape[0], t_.above.shape[1]
    transforms = world_transforms(t_, q)
    rot, pos = transforms[:, :, :3, :3], transforms[:, :, :3, 3]
    body_com = np.einsum("nbij,bj->nbi", rot, t_.local_com) + pos
    com = np.einsum("b,nbi->ni", t_.mass, body_com) / t_.total_mass
    inertia, composite = _spatial_inertias(t_, rot, body_com)
    S = _motion_subspaces(t_, rot, pos, nv)
    mv, dofs = t_.moving, t_.dof[t_.moving]
    a0 = np.empty((n, 6, nv))
    a0[:, :, :6] = composite[:, 0] @ S[:, :, :6]
    a0[:, :, dofs] = np.einsum("nbij,njb->nib", composite[:, mv], S[:, :, dofs])
    return rot, pos, com, inertia, composite, S, a0


def _spatial_inertias(t_: Tree, rot, body_com):
    """The bodies' spatial inertias about the world origin (N, bodies, 6, 6), and their
    composite inertias (each body with everything below it, leaves first)."""
    n, nb = rot.shape[:2]
    cx = skews(body_com)
    m = t_.mass[None, :, None, None]
    inertia = np.empty((n, nb, 6, 6))
    inertia[..., :3, :3] = rot @ t_.local_inertia @ rot.transpose(0, 1, 3, 2) - m * cx @ cx
    inertia[..., :3, 3:] = m * cx
    inertia[..., 3:, :3] = -m * cx
    inertia[..., 3:, 3:] = m * np.eye(3)
    composite = inertia.copy()
    for i in range(nb - 1, 0, -1):
        composite[:, t_.parent[i]] += composite[:, i]
    return inertia, composite


def _motion_subspaces(t_: Tree, rot, pos, nv: int):
    """The motion subspaces S (N, 6, nv) in the world: the base (world-aligned), then one column
    per 1-DOF joint."""
    n = rot.shape[0]
    S = np.zeros((n, 6, nv))
    S[:, :3, :3] = np.eye(3)
    S[:, 3:, :3] = skews(pos[:, 0])
    S[:, 3:, 3:6] = np.eye(3)
    mv, dofs = t_.moving, t_.dof[t_.moving]
    axis = np.einsum("nbij,bj->nbi", rot[:, mv], t_.axis[mv])
    origin = np.einsum("nbij,bj->nbi", rot[:, mv], t_.origin[mv]) + pos[:, mv]
    rev = t_.revolute[mv][None, :, None]
    S[:, :3, dofs] = (axis * rev).transpose(0, 2, 1)
    S[:, 3:, dofs] = np.where(rev, np.cross(origin, axis), axis).transpose(0, 2, 1)
    return S


def _momentum_dq(t_: Tree, S, inertia, composite, com, com_tangent, v):
    """d(A v)/dq along tangent perturbations, (N, 6, nv); see
    :func:`wholebody.kinematics.centroidal_momentum_dq`."""
    n, nb, nv = S.shape[0], len(t_.bodies), S.shape[2]
    twist = np.zeros((n, nb, 6))
    twist[:, 0] = np.einsum("nij,nj->ni", S[:, :, :6], v[:, :6])
    for i in range(1, nb):
        k = t_.dof[i]
        twist[:, i] = twist[:, t_.parent[i]] + (S[:, :, k] * v[:, k, None] if k >= 0 else 0.0)
    subtree = np.einsum("nbij,nbj->nbi", inertia, twist)
    for i in range(nb - 1, 0, -1):
        subtree[:, t_.parent[i]] += subtree[:, i]
    mv, dofs = t_.moving, t_.dof[t_.moving]
    h_sub = np.zeros((n, 6, nv))
    v_parent = np.zeros((n, 6, nv))
    ic = np.zeros((n, nv, 6, 6))
    h_sub[:, :, :6] = subtree[:, 0, :, None]
    ic[:, :6] = composite[:, 0, None]
    v_parent[:, :, :3] = twist[:, 0, :, None]
    h_sub[:, :, dofs] = subtree[:, mv].transpose(0, 2, 1)
    ic[:, dofs] = composite[:, mv]
    v_parent[:, :, dofs] = twist[:, t_.parent[mv]].transpose(0, 2, 1)
    axis_first = (1, 0, 2)          # spatial's cross products work along the first axis
    st = S.transpose(axis_first)
    dh0 = (force_cross(st, h_sub.transpose(axis_first)).transpose(axis_first)
           - np.einsum("nkij,jnk->nik", ic, motion_cross(st, v_parent.transpose(axis_first))))
    lin = subtree[:, 0, 3:]
    out = np.empty((n, 6, nv))
    out[:, 3:] = dh0[:, 3:]
    moved = (cross(com_tangent.transpose(axis_first), lin.T[:, :, None])
             + cross(com.T[:, :, None], dh0[:, 3:].transpose(axis_first)))
    out[:, :3] = dh0[:, :3] - moved.transpose(axis_first)
    return out


__all__ = ["KnotKinematics", "Tree", "evaluate", "momentum_matrix_dq", "tree", "world_transforms"]
