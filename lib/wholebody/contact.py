"""Contact forces. For now: the static vertical forces that hold a stance (later issues add
friction cones, contact wrench cones and complementarity here)."""

from __future__ import annotations

import numpy as np

from . import kinematics as K
from .robot import GRAVITY, Robot


def static_vertical_forces(robot: Robot, q, sets) -> dict[str, np.ndarray]:
    """Vertical forces at the contact points of ``sets`` whose sum balances gravity with zero
    moment about the COM: the minimum-norm solution of

        Σ f_j = m g,   Σ (y_j − c_y) f_j = 0,   Σ (x_j − c_x) f_j = 0.

    Returns {contact point name: force (3,) [N], world axes}. A force may come out negative
    (pulling) when the COM is outside the support polygon: check before using it.
    """
    points = [p for s in ([sets] if isinstance(sets, str) else sets) for p in robot.contact_set(s)]
    pos = K.contact_positions(robot, q, points)
    c = K.com(robot, q)
    a = np.vstack([np.ones(len(points)), pos[:, 1] - c[1], pos[:, 0] - c[0]])
    b = np.array([-robot.mass * GRAVITY[2], 0.0, 0.0])
    fz = np.linalg.lstsq(a, b, rcond=None)[0]
    return {p.name: np.array([0.0, 0.0, f]) for p, f in zip(points, fz, strict=True)}
