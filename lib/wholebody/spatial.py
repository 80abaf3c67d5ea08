"""Small rotation and spatial-vector helpers (numpy only, no DART).

Conventions:
    * Rotation vectors (axis * angle) parameterize SO(3), as DART's FreeJoint positions do.
    * Spatial vectors are ``[angular; linear]`` (6,), in world axes, as DART's Jacobians are.
    * A twist ``V = [w; v0]`` is expressed at the world origin: ``v0`` is the velocity of the
      body point that momentarily coincides with the origin. A wrench or momentum
      ``f = [n; f]`` is the moment about the origin and the force (or linear momentum).
"""

from __future__ import annotations

import numpy as np


def skew(w: np.ndarray) -> np.ndarray:
    """The cross-product matrix [w]x, so that skew(w) @ u == cross(w, u). Shape (3, 3)."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def so3_exp(rotvec: np.ndarray) -> np.ndarray:
    """Rotation matrix of a rotation vector (Rodrigues). Shape (3, 3)."""
    theta = float(np.linalg.norm(rotvec))
    k = skew(rotvec)
    if theta < 1e-8:
        return np.eye(3) + k + 0.5 * k @ k
    return np.eye(3) + np.sin(theta) / theta * k + (1.0 - np.cos(theta)) / theta**2 * k @ k


def so3_log(rotation: np.ndarray) -> np.ndarray:
    """Rotation vector of a rotation matrix, with angle in [0, pi]. Shape (3,)."""
    cos_theta = np.clip(0.5 * (np.trace(rotation) - 1.0), -1.0, 1.0)
    theta = float(np.arccos(cos_theta))
    axis_sin = 0.5 * np.array([rotation[2, 1] - rotation[1, 2],
                               rotation[0, 2] - rotation[2, 0],
                               rotation[1, 0] - rotation[0, 1]])
    if theta < 1e-8:
        return axis_sin
    if np.pi - theta < 1e-6:
        # Near pi the antisymmetric part vanishes: use the symmetric part.
        sym = 0.5 * (rotation + np.eye(3))
        axis = np.sqrt(np.clip(np.diag(sym), 0.0, None))
        i = int(np.argmax(axis))
        axis = sym[:, i] / axis[i]
        axis /= np.linalg.norm(axis)
        if axis @ axis_sin < 0:
            axis = -axis
        return theta * axis
    return theta / np.sin(theta) * axis_sin


def so3_left_jacobian(rotvec: np.ndarray) -> np.ndarray:
    """Left Jacobian J_l of SO(3): exp(r + dr) = exp(J_l(r) dr) exp(r) to first order."""
    theta = float(np.linalg.norm(rotvec))
    k = skew(rotvec)
    if theta < 1e-6:
        return np.eye(3) + 0.5 * k + k @ k / 6.0
    return (np.eye(3) + (1.0 - np.cos(theta)) / theta**2 * k
            + (theta - np.sin(theta)) / theta**3 * k @ k)


def so3_left_jacobian_inverse(rotvec: np.ndarray) -> np.ndarray:
    """Inverse of :func:`so3_left_jacobian`: log(exp(d) exp(r)) = r + J_l(r)^-1 d to first order."""
    theta = float(np.linalg.norm(rotvec))
    k = skew(rotvec)
    if theta < 1e-6:
        return np.eye(3) - 0.5 * k + k @ k / 12.0
    coef = 1.0 / theta**2 - (1.0 + np.cos(theta)) / (2.0 * theta * np.sin(theta))
    return np.eye(3) - 0.5 * k + coef * k @ k


# Batched: (N, 3) rotation vectors, (N, 3, 3) matrices; the same formulas as above.

def skews(w: np.ndarray) -> np.ndarray:
    """(..., 3) -> (..., 3, 3) cross-product matrices (:func:`skew` of each)."""
    out = np.zeros(w.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -w[..., 2], w[..., 1], -w[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = w[..., 2], -w[..., 1], w[..., 0]
    return out


def _series(rotvecs, small_below: float, exact, small):
    """I + a(theta) K + b(theta) K^2 per rotation vector, with the series coefficients
    ``small`` = (a, b) below ``small_below`` and ``exact(theta)`` = (a, b) otherwise."""
    theta = np.linalg.norm(rotvecs, axis=-1)
    tiny = theta < small_below
    a, b = exact(np.where(tiny, 1.0, theta))
    a, b = np.where(tiny, small[0], a), np.where(tiny, small[1], b)
    k = skews(rotvecs)
    return np.eye(3) + a[:, None, None] * k + b[:, None, None] * k @ k


def so3_exps(rotvecs: np.ndarray) -> np.ndarray:
    """:func:`so3_exp` of each row."""
    return _series(rotvecs, 1e-8, lambda t: (np.sin(t) / t, (1.0 - np.cos(t)) / t**2), (1.0, 0.5))


def so3_left_jacobians(rotvecs: np.ndarray) -> np.ndarray:
    """:func:`so3_left_jacobian` of each row."""
    return _series(rotvecs, 1e-6, lambda t: ((1.0 - np.cos(t)) / t**2, (t - np.sin(t)) / t**3),
                   (0.5, 1.0 / 6.0))


def so3_left_jacobian_inverses(rotvecs: np.ndarray) -> np.ndarray:
    """:func:`so3_left_jacobian_inverse` of each row."""
    return _series(rotvecs, 1e-6, lambda t: (np.full_like(t, -0.5), 1.0 / t**2 - (1.0 + np.cos(t))
                                             / (2.0 * t * np.sin(t))), (-0.5, 1.0 / 12.0))


def so3_logs(rotations: np.ndarray) -> np.ndarray:
    """:func:`so3_log` of each matrix (rows within 1e-6 of a half turn go through it)."""
    cos_theta = np.clip(0.5 * (np.trace(rotations, axis1=1, axis2=2) - 1.0), -1.0, 1.0)
    theta = np.arccos(cos_theta)
    r = rotations
    axis_sin = 0.5 * np.stack([r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0], r[:, 1, 0] - r[:, 0, 1]],
                              axis=1)
    tiny = theta < 1e-8
    scale = np.where(tiny, 1.0, theta / np.sin(np.where(tiny, 1.0, theta)))
    out = scale[:, None] * axis_sin
    for i in np.flatnonzero(np.pi - theta < 1e-6):
        out[i] = so3_log(rotations[i])
    return out


def rpy_to_matrix(rpy) -> np.ndarray:
    """URDF roll-pitch-yaw to a rotation matrix, R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def transform(rotation: np.ndarray, translation) -> np.ndarray:
    """A 4x4 homogeneous transform."""
    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = translation
    return t


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b along the first axis, for (3,) or (3, k) arrays that broadcast: np.cross(a, b,
    axis=0) without its overhead (a tenth of the time on small arrays)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def motion_cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Spatial motion cross product a x b for twists a, b = [w; v] (6,) or (6, k)."""
    w, v = a[:3], a[3:]
    bw, bv = b[:3], b[3:]
    return np.concatenate([cross(w, bw), cross(w, bv) + cross(v, bw)])


def force_cross(a: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Spatial force cross product a x* f for a twist a and a wrench/momentum f = [n; f]."""
    w, v = a[:3], a[3:]
    n, lin = f[:3], f[3:]
    return np.concatenate([cross(w, n) + cross(v, lin), cross(w, lin)])


def spatial_inertia(mass: float, com: np.ndarray, inertia_com: np.ndarray) -> np.ndarray:
    """6x6 spatial inertia about the world origin of a body with world COM ``com`` and
    rotational inertia ``inertia_com`` about its COM in world axes. Maps twist -> momentum."""
    c = skew(com)
    out = np.empty((6, 6))
    out[:3, :3] = inertia_com - mass * c @ c
    out[:3, 3:] = mass * c
    out[3:, :3] = -mass * c
    out[3:, 3:] = mass * np.eye(3)
    return out
