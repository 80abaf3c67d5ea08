"""Accelerations by backward differences of the velocities, (v_{k+1} - v_k) / h_k: their limits
as linear rows, and their squares as a cost factor, over the joints or the floating base."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .errors import TranscriptionError
from .linear import LinearRows, LinearSetHandle

DOFS = {"joints": "joint", "base": "base"}


def velocity_columns(layout, robot, dofs: str) -> np.ndarray:
    """(N, count) the variables of the velocities of ``dofs``: "joints" or "base" (the floating
    base's)."""
    nb = robot.base_dofs
    return layout.idx["v"][:, nb:] if dofs == "joints" else layout.idx["v"][:, :nb]


def add_limits(linear: LinearRows, layout, robot, limit, dofs: str, name: str) -> LinearSetHandle:
    """-a_j h_k <= v_{k+1,j} - v_{k,j} <= a_j h_k for every interval k and velocity j of
    ``dofs``, ``limit`` one a for all or one per velocity; the rows' handle."""
    v = velocity_columns(layout, robot, dofs)
    count = v.shape[1]
    what = DOFS[dofs]
    if count == 0:
        raise TranscriptionError(f"robot {robot.name!r} has no {what} velocities to bound")
    a = np.asarray(limit, float)
    if a.ndim == 0:
        a = np.full(count, float(a))
    if a.shape != (count,) or not np.all(np.isfinite(a) & (a > 0)):
        raise TranscriptionError(f"a {what} acceleration limit is one value or {count} values (one per "
                                 f"{what} velocity), each finite and > 0; "
                                 f"got {np.asarray(limit).tolist()}")
    h = layout.idx["h"][:, 0]
    for k in range(v.shape[0] - 1):
        for j in range(count):
            cols = [v[k + 1, j], v[k, j], h[k]]
            linear.add(cols, [1.0, -1.0, -a[j]], -np.inf, 0.0, name)
            linear.add(cols, [1.0, -1.0, a[j]], 0.0, np.inf, name)
    return LinearSetHandle(linear, name)


def cost_factor(layout, robot, weight, h0: float, dofs: str) -> sp.csr_matrix:
    """D with 1/2 |D x|^2 = sum_k h0 sum_j w_j ((v_{k+1,j} - v_{k,j}) / h0)^2 over the
    velocities j of ``dofs``, "joints" (Q_joint_acc) or "base" (the floating base's,
    Q_base_acc), ``weight`` one w for all or one per velocity (no rows when every weight is 0)."""
    label = {"joints": "Q_joint_acc", "base": "Q_base_acc"}[dofs]
    v = velocity_columns(layout, robot, dofs)
    w = np.asarray(weight, float)
    if w.ndim == 0:
        w = np.full(v.shape[1], float(w))
    if w.shape != (v.shape[1],) or not np.all(np.isfinite(w) & (w >= 0)):
        raise TranscriptionError(f"{label} must be a finite weight >= 0 (one, or {v.shape[1]}: one per "
                                 f"velocity), got {np.asarray(weight).tolist()}")
    if not w.any():
        return sp.csr_matrix((0, layout.size))
    count = v[1:].size
    rows = np.repeat(np.arange(count), 2)
    cols = np.stack([v[1:].ravel(), v[:-1].ravel()], axis=1).ravel()
    scale = np.repeat(np.tile(np.sqrt(2 * w * h0) / h0, v.shape[0] - 1), 2)
    vals = np.tile([1.0, -1.0], count) * scale
    return sp.csr_matrix((vals, (rows, cols)), shape=(count, layout.size))


__all__ = ["add_limits", "cost_factor", "velocity_columns"]
