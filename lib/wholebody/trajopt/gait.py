"""Periodic gaits: the left/right mirror image of a motion, a half stride joined to its mirror
image, repeated cycles, and the jumps at their seams.

A symmetric gait is planned as a half stride whose last knot is the mirror image of its
first (shifted forward); the other half is the mirror image of the first, so the two join
into one stride, and strides into cycles. :func:`seam_jumps` measures how well a join holds
in q, v and the centroidal momentum H: a plan whose periodic ties miss a velocity shows a
jump there, which no contact can produce in flight.

The mirror is the reflection y -> -y of the world. A vector (position, velocity, force)
changes the sign of its y component; a pseudo-vector (angular velocity, angular momentum,
torque, a rotation vector) changes the signs of its x and z components.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import WholeBodyError
from ..trajectory import Trajectory

VECTOR = np.array([1.0, -1.0, 1.0])          # the reflection of a vector
PSEUDO = np.array([-1.0, 1.0, -1.0])         # ... and of a pseudo-vector (cross products)


class GaitError(WholeBodyError, ValueError):
    """An ill-posed gait or stride operation (names what is wrong)."""


@dataclass(frozen=True)
class Mirror:
    """The left/right mirror of a robot's coordinates: coordinate i of the mirror image of q
    (or v, same DOF order) is ``sign[i] * q[source[i]]``; ``points`` maps each contact point
    name to its mirror partner."""

    source: np.ndarray      # (nq,) int
    sign: np.ndarray        # (nq,) float, +-1
    points: dict[str, str]

    @classmethod
    def from_pairs(cls, nq: int, pairs, points: dict[str, str]) -> Mirror:
        """From (i, j, sign) triples, one per coordinate i (every coordinate exactly once)."""
        source, sign = np.full(nq, -1), np.zeros(nq)
        for i, j, s in pairs:
            if source[i] >= 0:
                raise GaitError(f"coordinate {i} is given twice in the mirror map")
            source[i], sign[i] = j, s
        if np.any(source < 0):
            raise GaitError(f"the mirror map misses coordinates {np.flatnonzero(source < 0).tolist()}")
        if np.any(sign[source] * sign != 1) or np.any(source[source] != np.arange(nq)):
            raise GaitError("the mirror map is not an involution (the mirror of the mirror must be "
                            "the identity)")
        return cls(source, sign, dict(points))

    def coordinates(self, q: np.ndarray) -> np.ndarray:
        """The mirror image of q or v (..., nq)."""
        return np.asarray(q)[..., self.source] * self.sign


def mirror_trajectory(traj: Trajectory, mirror: Mirror, shift=(0.0, 0.0, 0.0), delay: float = 0.0,
                      robot=None, base_position=slice(3, 6)) -> Trajectory:
    """The mirror image of a trajectory, moved by ``shift`` [m] (world; the base position
    ``q[base_position]`` and the COM move with it) and ``delay`` [s] later.

    With ``robot``, the COM, its velocity and the centroidal momentum of the image are those of
    the robot in the mirrored motion (com(q'), A(q') v'), not the reflected ones: they differ
    when the model is not exactly left/right symmetric (LittleDog's source model has its back
    right hip 2.9 mm closer to the body than the others), and then the image is still a motion
    of this robot, whose verification shows what the asymmetry costs."""
    shift = np.asarray(shift, float)
    q = mirror.coordinates(traj.q)
    q[:, base_position] += shift
    v = mirror.coordinates(traj.v)
    unknown = sorted(set(traj.forces) - set(mirror.points))
    if unknown:
        raise GaitError(f"contact point {unknown[0]!r} has no mirror partner; known: {sorted(mirror.points)}")
    if robot is None:
        r, rdot = traj.r * VECTOR + shift, traj.rdot * VECTOR
        H = np.c_[traj.H[:, :3] * PSEUDO, traj.H[:, 3:] * VECTOR]
    else:
        from .. import kinematics as K

        traj.check_robot(robot)
        r = np.array([K.com(robot, qk) for qk in q])
        H = np.array([K.centroidal_momentum(robot, qk, vk) for qk, vk in zip(q, v, strict=True)])
        rdot = H[:, 3:] / robot.mass
    return Trajectory(traj.robot, traj.dof_names, traj.t + delay, q, v, r, rdot, H,
                      {mirror.points[k]: f * VECTOR for k, f in traj.forces.items()},
                      {mirror.points[k]: m * PSEUDO for k, m in traj.torques.items()},
                      {mirror.points.get(k, k): flags for k, flags in traj.stance.items()},
                      traj.mu, traj.terrain_height, traj.status)


def shifted(traj: Trajectory, shift, delay: float, base_position=slice(3, 6)) -> Trajectory:
    """The same motion moved by ``shift`` [m] and ``delay`` [s]."""
    shift = np.asarray(shift, float)
    q = traj.q.copy()
    q[:, base_position] += shift
    return Trajectory(traj.robot, traj.dof_names, traj.t + delay, q, traj.v, traj.r + shift, traj.rdot,
                      traj.H, dict(traj.forces), dict(traj.torques), dict(traj.stance), traj.mu,
                      traj.terrain_height, traj.status)


def join(first: Trajectory, second: Trajectory, tolerance: float = 1e-9) -> Trajectory:
    """The two motions one after the other. The second's first knot is the instant of the
    first's last (its time must match within ``tolerance``) and is dropped: the joined knot
    keeps the first's values, whose forces are the rates of the step that ends there
    (backward Euler); :func:`seam_jumps` says how far the dropped knot was from them."""
    if first.robot != second.robot or list(first.dof_names) != list(second.dof_names):
        raise GaitError("can join only trajectories of the same robot")
    if abs(second.t[0] - first.t[-1]) > tolerance:
        raise GaitError(f"the second trajectory starts at t = {second.t[0]:.6g} s, the first ends at "
                        f"{first.t[-1]:.6g} s")
    if (set(first.forces) != set(second.forces) or set(first.torques) != set(second.torques)
            or set(first.stance) != set(second.stance)):
        raise GaitError("can join only trajectories with the same contact points")

    def cat(a, b):
        return np.concatenate([a, b[1:]])

    return Trajectory(first.robot, first.dof_names, cat(first.t, second.t), cat(first.q, second.q),
                      cat(first.v, second.v), cat(first.r, second.r), cat(first.rdot, second.rdot),
                      cat(first.H, second.H), {k: cat(f, second.forces[k]) for k, f in first.forces.items()},
                      {k: cat(m, second.torques[k]) for k, m in first.torques.items()},
                      {k: cat(flags, second.stance[k]) for k, flags in first.stance.items()},
                      first.mu, first.terrain_height, first.status)


def seam_jumps(first: Trajectory, second: Trajectory) -> dict[str, float]:
    """Largest jump of q, v and H between the last knot of ``first`` and the first knot of
    ``second`` (the same instant of a periodic motion)."""
    return {"q": float(np.abs(second.q[0] - first.q[-1]).max()),
            "v": float(np.abs(second.v[0] - first.v[-1]).max()),
            "H": float(np.abs(second.H[0] - first.H[-1]).max())}


def cycles(plan: Trajectory, count: int, mirror: Mirror | None = None, shift=(0.0, 0.0, 0.0),
           robot=None) -> Trajectory:
    """``count`` strides of a periodic plan, one after the other. With ``mirror`` the plan is
    a half stride (each half is followed by its mirror image, so a stride is two plans;
    ``robot``: see :func:`mirror_trajectory`); ``shift`` is how far one plan moves the robot [m]."""
    if int(count) != count or count < 1:
        raise GaitError(f"the number of cycles must be an integer >= 1, got {count}")
    pieces = 2 * int(count) if mirror is not None else int(count)
    out = plan
    for i in range(1, pieces):
        out = join(out, piece(plan, i, mirror, shift, robot),
                   tolerance=1e-9 * max(1.0, (plan.t[-1] - plan.t[0]) * pieces))
    return out


def piece(plan: Trajectory, i: int, mirror: Mirror | None = None, shift=(0.0, 0.0, 0.0), robot=None):
    """The i-th piece of a periodic motion made of ``plan`` (the 0th): moved i times by
    ``shift`` [m] and by the plan's duration, and with ``mirror`` the mirror image when i is odd
    (``robot``: see :func:`mirror_trajectory`)."""
    shift = i * np.asarray(shift, float)
    delay = i * (plan.t[-1] - plan.t[0])
    if mirror is not None and i % 2 == 1:
        return mirror_trajectory(plan, mirror, shift, delay, robot)
    return shifted(plan, shift, delay)


__all__ = ["GaitError", "Mirror", "PSEUDO", "VECTOR", "cycles", "join", "mirror_trajectory", "piece",
           "seam_jumps", "shifted"]
