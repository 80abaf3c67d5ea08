"""Checking helpers for tests, notebooks and homework graders: random states and central
finite differences on the configuration manifold."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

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
