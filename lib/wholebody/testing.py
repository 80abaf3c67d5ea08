"""Checking helpers for tests, notebooks and homework graders: random states and central
finite differences on the configuration manifold, and a transcription's Jacobian against them."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.sparse as sp

from . import kinematics as K
from .robot import Robot


def random_states(robot: Robot, n: int = 20, seed: int = 0) -> list[tuple[np.ndarray, np.ndarray]]:
    """n random (q, v) pairs, the floating base included, reproducible from ``seed``."""
    rng = np.random.default_rng(seed)
    return [(K.random_configuration(robot, rng), rng.normal(size=robot.nv)) for _ in range(n)]


def tangent_fd(robot: Robot, q: np.ndarray, fun: Callable[[np.ndarray], np.ndarray],
               eps: float = 1e-6) -> np.ndarray:
    """Central differences of ``fun`` along q ⊕ (±eps e_k), k = 0..nv-1: (dim, nv), the same
    convention as every Jacobian of :mod:`wholebody.kinematics`."""
    cols = []
    for k in range(robot.nv):
        e = np.zeros(robot.nv)
        e[k] = eps
        plus = np.ravel(fun(K.integrate(robot, q, e)))
        minus = np.ravel(fun(K.integrate(robot, q, -e)))
        cols.append((plus - minus) / (2 * eps))
    return np.column_stack(cols)


def assert_jacobian_matches_finite_differences(tr, rotation_scale=0.5):
    """The whole transcription's Jacobian (every set of ``tr.sets``) against central differences at
    a random point (the base rotation random too, of size ``rotation_scale``)."""
    rng = np.random.default_rng(0)
    x = rng.normal(scale=0.3, size=tr.n)
    x[tr.layout.idx["q"][:, :3]] = rng.normal(scale=rotation_scale, size=(tr.N, 3))   # the base rotation too
    x[tr.layout.idx["h"]] = 0.03
    c, rows, cols, data, _ = tr.nonlinear(x)
    jac = sp.coo_matrix((data, (rows, cols)), shape=(c.size, tr.n)).toarray()
    eps = 1e-6
    fd = np.column_stack([(tr.nonlinear(x + eps * e)[0] - tr.nonlinear(x - eps * e)[0]) / (2 * eps)
                          for e in np.eye(tr.n)])
    np.testing.assert_allclose(jac, fd, atol=1e-7 * max(1, np.abs(fd).max()))


def reference_inverse_dynamics(robot, q, v, vdot, wrenches, at=None):
    """M(q) vdot + C(q, v) + g(q) - sum_j J_j^T w_j straight from DART's mass matrix, Coriolis
    and gravity terms and world Jacobians (none of inverse_dynamics' code); ``at``: {name:
    (3,) world offset [m]} from a contact point to where its wrench acts (a rolling sphere's
    touching point), the Jacobian taken there."""
    sk = robot.skeleton
    sk.setPositions(q)
    sk.setVelocities(v)
    tau = np.asarray(sk.getMassMatrix()) @ vdot + np.asarray(sk.getCoriolisAndGravityForces())
    for name, w in wrenches.items():
        body_name, offset = robot.point_on_body(name)
        body = sk.getBodyNode(body_name)
        if at is not None and name in at:
            offset = offset + body.getWorldTransform().rotation().T @ np.asarray(at[name], float)
        jac = np.asarray(sk.getWorldJacobian(body, offset))   # [angular; linear]
        tau -= jac.T @ (w if w.shape == (6,) else np.r_[np.zeros(3), w])
    sk.setVelocities(np.zeros(robot.nv))
    return tau


def free_flight(robot: Robot, q0, steps: int, fine: float = 1e-4, seed: int = 0):
    """A floating robot tumbling from ``q0`` (no contact, no joint torque) by DART's forward
    dynamics, semi-implicit Euler at the step ``fine`` [s], from a random velocity reproducible
    from ``seed``: (qs (steps+1, nq), vs (steps+1, nv)), a motion with no force on it but
    gravity, against which a residual is zero up to O(fine)."""
    sk = robot.skeleton
    rng = np.random.default_rng(seed)
    q = np.array(q0, float)
    v = np.r_[rng.normal(scale=2.0, size=3), 0.5, 0.0, 2.0, rng.normal(scale=3.0, size=robot.nv - 6)]
    qs, vs = [q], [v]
    for _ in range(int(steps)):
        sk.setPositions(q)
        sk.setVelocities(v)
        sk.setForces(np.zeros(robot.nv))
        sk.computeForwardDynamics()
        v = v + fine * np.asarray(sk.getAccelerations())
        q = K.integrate(robot, q, v, fine)
        qs.append(q)
        vs.append(v)
    sk.setVelocities(np.zeros(robot.nv))
    return np.array(qs), np.array(vs)
