"""Initial guesses for a :class:`~wholebody.trajopt.transcription.Transcription` from a
kinematic plan: where the floating base and the contact points should be at each knot; or
from a solved plan at another number of knots (:func:`resampled`).

Each knot's configuration comes from inverse kinematics (the base pinned to its planned pose,
each contact point on its planned position, the posture cost toward the nominal posture,
warm-started from the previous knot), and everything else follows from the configurations so
that the guess already satisfies the kinematic coupling and the integration rows: v by
backward differences, r = com(q), [k; m rd] = A(q) v, rdd and k' by backward differences, and
the stance forces share m (rdd + g) evenly. A posture IK cannot reach is kept as IK's best
effort (the guess only needs to be close).
"""

from __future__ import annotations

import numpy as np

from .. import kinematics as K
from ..constraints import Orientation, PointInBox, PostureBounds
from ..ik import InverseKinematics
from .errors import TranscriptionError
from .transcription import Transcription


def kinematic_guess(tr: Transcription, base: np.ndarray, points: dict[str, np.ndarray], h: float,
                    q_seed=None, frames: dict[str, np.ndarray] | None = None,
                    restarts: int = 0) -> np.ndarray:
    """The decision vector of ``tr`` for planned floating-base coordinates ``base`` (N, 6) (or
    None for a fixed-base robot), planned positions ``points`` {contact point: (N, 3)} and
    planned poses ``frames`` {frame: (N, 4, 4)} (a foot's sole: its position and orientation, or
    its position only where the rotation is NaN),
    with time steps h (one for all, or (N-1,)). IK at the first knot starts from ``q_seed``
    (default: the nominal posture), at each later knot from the previous one."""
    robot, n = tr.robot, tr.N
    _check_plan(tr, base, points, frames)
    base_dofs = robot.dof_names[:6] if robot.has_floating_base else []
    q = np.empty((n, robot.nq))
    seed = tr.q_nominal if q_seed is None else q_seed
    for k in range(n):
        cons = []
        for name, path in points.items():
            frame, offset = robot.point_on_body(name)
            cons.append(PointInBox(robot, frame, path[k], path[k], point=offset, name=f"{name} planned"))
        for frame, poses in (frames or {}).items():
            cons.append(PointInBox(robot, frame, poses[k][:3, 3], poses[k][:3, 3], name=f"{frame} planned"))
            if not np.isnan(poses[k][:3, :3]).any():       # NaN: the position only
                cons.append(Orientation(robot, frame, poses[k][:3, :3], name=f"{frame} planned orientation"))
        if base_dofs:
            cons.append(PostureBounds(robot, base_dofs, base[k], base[k], name="planned base"))
        seed = np.array(seed, float)
        if base_dofs:
            seed[:6] = base[k]
        q[k] = InverseKinematics(robot, cons, q_nominal=tr.q_nominal).solve(seed, restarts=restarts).q
        seed = q[k]
    return from_configurations(tr, q, h)


def from_configurations(tr: Transcription, q: np.ndarray, h) -> np.ndarray:
    """The decision vector of ``tr`` that follows from the configurations q (N, nq) and the
    time steps h (one for all, or (N-1,)): v by backward differences, r = com(q),
    [k; m rd] = A(q) v, rdd and k' by backward differences, and the stance forces sharing
    m (rdd + g) evenly (no upward pull)."""
    robot, L, n = tr.robot, tr.layout, tr.N
    x = np.zeros(tr.n)
    x[L.idx["q"]] = q
    x[L.idx["h"]] = np.reshape(h, (-1, 1)) if np.ndim(h) else h
    steps = np.broadcast_to(np.asarray(h, float), (n - 1,))
    v = np.zeros((n, robot.nv))
    for k in range(1, n):
        v[k] = K.difference(robot, q[k - 1], q[k]) / steps[k - 1]
    v[0] = v[1]
    x[L.idx["v"]] = v
    H = np.array([K.centroidal_momentum(robot, q[k], v[k]) for k in range(n)])
    rd = H[:, 3:] / tr.m
    rdd = _backward_rate(rd, h)
    x[L.idx["r"]] = [K.com(robot, qk) for qk in q]
    x[L.idx["rd"]] = rd
    x[L.idx["rdd"]] = rdd
    x[L.idx["k"]] = H[:, :3]
    x[L.idx["kd"]] = _backward_rate(H[:, :3], h) / tr.mg
    for k in range(n):
        down = np.flatnonzero(tr.stance[:, k])
        if down.size:
            push = np.maximum(rdd[k] / 9.81 + [0.0, 0.0, 1.0], [-np.inf, -np.inf, 0.0])
            for j in down:
                x[L.idx["F"][k, 3 * j:3 * j + 3]] = push / down.size
    return x


def _check_plan(tr: Transcription, base, points: dict, frames: dict | None) -> None:
    robot, n = tr.robot, tr.N
    names = {p.name for p in robot.all_contact_points()}
    for name, path in points.items():
        if name not in names:
            raise TranscriptionError(f"unknown contact point {name!r}; contact points: {sorted(names)}")
        if np.shape(path) != (n, 3):
            raise TranscriptionError(f"planned path of {name!r} has shape {np.shape(path)}, "
                                     f"expected ({n}, 3)")
    for frame, poses in (frames or {}).items():
        robot.frame(frame)
        if np.shape(poses) != (n, 4, 4):
            raise TranscriptionError(f"planned poses of {frame!r} have shape {np.shape(poses)}, "
                                     f"expected ({n}, 4, 4)")
    if robot.has_floating_base and np.shape(base) != (n, 6):
        raise TranscriptionError(f"planned base has shape {np.shape(base)}, expected ({n}, 6)")


def _backward_rate(values: np.ndarray, h) -> np.ndarray:
    """Backward differences (values_k - values_{k-1}) / h per knot (h one step or (N-1,)), the
    first knot taking the second's."""
    diff = np.diff(values, axis=0) / (h if np.ndim(h) == 0 else np.asarray(h)[:, None])
    return np.vstack([diff[:1], diff])


def resampled(source: Transcription, x: np.ndarray, target: Transcription, source_knots,
              target_knots) -> np.ndarray:
    """The decision vector of ``target`` from a solution x of ``source`` (the same robot and
    blocks, another N): knot ``target_knots[i]`` takes the values of knot ``source_knots[i]``;
    a knot between two such pairs sits as far between the two source knots, in knot index,
    as it does between its own two, and takes the source's values interpolated linearly there
    (every per-knot block, q included). The time steps follow from the knot times so
    interpolated: the total time is the source's. Matching the knots where the contact
    schedule changes puts every stance knot of the target on or between stance knots of the
    source. Both lists start at 0, rise strictly and end at the last knot."""
    src, dst = np.asarray(source_knots, float), np.asarray(target_knots, float)
    for knots, tr, name in ((src, source, "source_knots"), (dst, target, "target_knots")):
        if (knots.ndim != 1 or knots.size < 2 or knots[0] != 0 or knots[-1] != tr.N - 1
                or np.any(np.diff(knots) <= 0)):
            raise TranscriptionError(f"{name} must rise strictly from 0 to {tr.N - 1} (the last knot), "
                                     f"got {knots.tolist()}")
    if src.size != dst.size:
        raise TranscriptionError(f"source_knots and target_knots pair up, got {src.size} and {dst.size}")
    if source.robot is not target.robot or set(source.layout.idx) != set(target.layout.idx):
        raise TranscriptionError("source and target must be transcriptions of one robot with the same blocks")
    at = np.interp(np.arange(target.N), dst, src)            # each target knot's place among the source's
    lo = np.minimum(at.astype(int), source.N - 2)
    share = (at - lo)[:, None]

    def between(values):                                     # (source N, width) -> (target N, width)
        return (1 - share) * values[lo] + share * values[lo + 1]

    out = np.zeros(target.n)
    for name, idx in target.layout.idx.items():
        if idx.size == 0 or name == "h":
            continue
        values = source.layout.get(x, name)
        if idx.shape[0] != target.N or values.shape[0] != source.N:
            raise TranscriptionError(f"block {name!r} is not per knot; resampled takes per-knot blocks and h")
        out[idx] = between(values)
    times = np.r_[0.0, np.cumsum(source.layout.get(x, "h")[:, 0])]
    out[target.layout.idx["h"][:, 0]] = np.diff(between(times[:, None])[:, 0])
    return out
