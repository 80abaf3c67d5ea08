"""Periodic gaits, for any robot: phase tables (which contact point is down at which knots),
stance intervals and swing-clearance ramps, the left/right mirror derived from a robot's names
and joint axes, periodic ties between the first and last knots, the mirror image of a motion,
a half stride joined to its mirror image, repeated cycles, and the jumps at their seams.

A symmetric gait is planned as a half stride whose last knot is the mirror image of its
first (shifted forward); the other half is the mirror image of the first, so the two join
into one stride, and strides into cycles. :func:`~wholebody.trajectory.seam_jumps` measures how
well a join holds
in q, v and the centroidal momentum H: a plan whose periodic ties miss a velocity shows a
jump there, which no contact can produce in flight.

The mirror is the reflection y -> -y of the world. A vector (position, velocity, force)
changes the sign of its y component; a pseudo-vector (angular velocity, angular momentum,
torque, a rotation vector) changes the signs of its x and z components.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import kinematics as K
from ..trajectory import Trajectory
from .errors import TranscriptionError
from .schedule import ContactSchedule

VECTOR = np.array([1.0, -1.0, 1.0])          # the reflection of a vector
PSEUDO = np.array([-1.0, 1.0, -1.0])         # ... and of a pseudo-vector (cross products)


class GaitError(TranscriptionError):
    """An ill-posed gait or stride operation (names what is wrong)."""


@dataclass(frozen=True)
class PhaseTable:
    """Which contact points are down at which knots of a planned piece of gait: for each
    point, its stance span (first, last), 1-based knots, both included, or None for a point
    that stays up. ``name`` only labels the error messages."""

    points: tuple[str, ...]
    num_knots: int
    spans: dict
    name: str = "gait"

    def __post_init__(self):
        n = self.num_knots
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
            raise GaitError(f"gait {self.name!r}: num_knots must be an integer, got {n!r}")
        if n < 3:
            raise GaitError(f"gait {self.name!r}: num_knots must be >= 3 (two knot intervals), got {n}")
        unknown = sorted(set(self.spans) - set(self.points))
        missing = [p for p in self.points if p not in self.spans]
        if unknown or missing:
            raise GaitError(f"gait {self.name!r}: the stance table needs exactly the points "
                            f"{list(self.points)} (None for a point never down); unknown {unknown}, "
                            f"missing {missing}")
        for point, span in self.spans.items():
            if span is None:
                continue
            rule = f"a span is (first, last) knots, 1-based, with 1 <= first <= last <= {n}, or None"
            if (not isinstance(span, tuple | list) or len(span) != 2
                    or not all(isinstance(k, int | np.integer) and not isinstance(k, bool) for k in span)):
                raise GaitError(f"gait {self.name!r}: stance of {point} is {span!r}; {rule}")
            first, last = span
            if not (1 <= first <= last <= n):
                raise GaitError(f"gait {self.name!r}: stance of {point} is {tuple(span)}; {rule}")

    def stance(self) -> np.ndarray:
        """(P, N) True where a point is down."""
        out = np.zeros((len(self.points), self.num_knots), bool)
        for j, point in enumerate(self.points):
            span = self.spans[point]
            if span is not None:
                out[j, span[0] - 1:span[1]] = True
        return out

    def schedule(self) -> ContactSchedule:
        return ContactSchedule(list(self.points), self.stance())

    def refined(self, factor: int) -> PhaseTable:
        """The same table with ``factor`` times as many knot intervals (same stance times)."""
        if isinstance(factor, bool) or int(factor) != factor or factor < 1:
            raise GaitError(f"refinement factor must be a positive integer, got {factor}")
        f = int(factor)
        spans = {p: None if s is None else ((s[0] - 1) * f + 1, (s[1] - 1) * f + 1)
                 for p, s in self.spans.items()}
        return PhaseTable(self.points, (self.num_knots - 1) * f + 1, spans, self.name)

    def intervals(self, h: float, partner: dict[str, str] | None = None) -> dict[str, list[tuple]]:
        """Per point, its stance intervals (t_start, t_end) at knot times k h over three
        periods (the planned one and its neighbours), merged where they meet across a period
        boundary. With ``partner`` (a symmetric gait, planned as a half period), the second
        half is the first with each point's role played by its partner."""
        half = (self.num_knots - 1) * h
        spans = {p: [] if s is None else [((s[0] - 1) * h, (s[1] - 1) * h)] for p, s in self.spans.items()}
        period = half
        if partner is not None:
            spans = {p: spans[p] + [(a + half, b + half) for a, b in spans[partner[p]]] for p in self.points}
            period = 2 * half
        out = {}
        for point in self.points:
            if not spans[point]:
                raise GaitError(f"point {point} never touches the ground in gait {self.name!r}")
            merged = []
            for a, b in sorted((a + t, b + t) for a, b in spans[point] for t in (-period, 0.0, period)):
                if merged and a <= merged[-1][1] + 1e-9:      # one stance across the period boundary
                    merged[-1] = (merged[-1][0], max(b, merged[-1][1]))
                else:
                    merged.append((a, b))
            out[point] = merged
        return out

    def clearance(self, h: float, height: float, ramp: float, partner: dict | None = None) -> np.ndarray:
        """(P, N) swing clearance per point and knot: ``height`` at swing knots at least
        ``ramp`` seconds from the point's nearest stance (:meth:`intervals`), growing linearly
        from 0 towards it."""
        t = np.arange(self.num_knots) * h
        out = np.zeros((len(self.points), self.num_knots))
        for j, ivals in enumerate(self.intervals(h, partner).values()):
            gap = np.min([np.maximum(0.0, np.maximum(a - t, t - b)) for a, b in ivals], axis=0)
            out[j] = height * np.minimum(1.0, gap / ramp)
        return out


def periodic_ties(problem, pairs: dict) -> None:
    """Tie the first knot to the last: for each block name of ``pairs`` and each (i, j, sign)
    of it, x_0[i] = sign x_{N-1}[j] (as a linear equality of the transcription)."""
    idx, last = problem.layout.idx, problem.N - 1
    for block, ties in pairs.items():
        if block not in idx:
            raise GaitError(f"unknown block {block!r} in the periodic ties; blocks: {sorted(idx)}")
        for i, j, sign in ties:
            problem.add_linear([idx[block][0, i], idx[block][last, j]], [1.0, -sign], 0.0, 0.0, "periodicity")


def force_pairs(points, partner: dict[str, str] | None = None) -> list[tuple[int, int, float]]:
    """(i, j, sign) ties of the forces' coordinates (3 per point, in ``points`` order): each
    force to its own (no ``partner``), or to its partner's mirror image (a vector: y flips)."""
    points = list(points)
    if partner is None:
        return [(i, i, 1.0) for i in range(3 * len(points))]
    return [(3 * j + a, 3 * points.index(partner[p]) + a, float(VECTOR[a])) for j, p in enumerate(points)
            for a in range(3)]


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

    @classmethod
    def from_robot(cls, robot, swap=None, tolerance: float = 1e-6) -> Mirror:
        """The mirror of a robot with a floating base, derived from its DOF names and joint
        axes. Each joint's partner is the joint of the swapped name (``swap``, default
        :func:`other_side`); a joint whose name names no side is its own partner. The sign
        takes the joint's world axis a, at the zero configuration, to its partner's axis a':
        an angle is a rotation about a, whose mirror image is a rotation about PSEUDO * a, so
        sign = (PSEUDO * a) . a'. It must be +-1: anything else means the model's two sides
        are not mirror images. The base coordinates are a rotation vector (a pseudo-vector) and
        a position (a vector). Contact points are paired by the same swap."""
        swap = swap or other_side
        if not robot.has_floating_base:
            raise GaitError(f"robot {robot.name!r} has no floating base to mirror")
        names = list(robot.dof_names)
        unknown = [(n, swap(n)) for n in names[6:] if swap(n) not in names]
        if unknown:
            raise GaitError(f"joints without a partner of the swapped name: {unknown}")
        axes = _joint_axes(robot)
        pairs = [(i, i, s) for i, s in enumerate(np.concatenate([PSEUDO, VECTOR]))]
        for i, name in enumerate(names[6:], 6):
            j = names.index(swap(name))
            sign = float((PSEUDO * axes[i]) @ axes[j])
            if abs(abs(sign) - 1.0) > tolerance:
                raise GaitError(f"joint {name!r} and its partner {names[j]!r} have axes that are not mirror "
                                f"images: (PSEUDO * a) . a' = {sign:.6f}, expected +1 or -1")
            pairs.append((i, j, float(np.sign(sign))))
        points = [p.name for p in robot.all_contact_points()]
        missing = [(p, swap(p)) for p in points if swap(p) not in points]
        if missing:
            raise GaitError(f"contact points without a partner of the swapped name: {missing}")
        return cls.from_pairs(robot.nq, pairs, {p: swap(p) for p in points})

    def coordinates(self, q: np.ndarray) -> np.ndarray:
        """The mirror image of q or v (..., nq)."""
        return np.asarray(q)[..., self.source] * self.sign

    def ties(self, skip=()) -> list[tuple[int, int, float]]:
        """(i, j, sign) for :func:`periodic_ties`: x_0[i] = sign x_{N-1}[j], every coordinate
        but those of ``skip`` (e.g. the base's forward position, which a stride moves)."""
        return [(i, int(self.source[i]), float(self.sign[i])) for i in range(self.source.size)
                if i not in skip]


def other_side(name: str) -> str:
    """The name with its side swapped: "left" and "right" anywhere in it
    (front_left_foot -> front_right_foot), or a leading "l_" and "r_" (l_leg_hpz -> r_leg_hpz).
    A name that names no side is returned unchanged."""
    if "left" in name or "right" in name:
        return name.replace("left", "\0").replace("right", "left").replace("\0", "right")
    if name.startswith(("l_", "r_")):
        return ("r_" if name[0] == "l" else "l_") + name[2:]
    return name


def _joint_axes(robot) -> np.ndarray:
    """(nv, 3) world axis of each DOF's joint at the zero configuration (a revolute joint's
    column of its child body's angular Jacobian)."""
    sk = robot.skeleton
    sk.setPositions(np.zeros(robot.nq))
    axes = np.zeros((robot.nv, 3))
    for b in range(sk.getNumBodyNodes()):
        body = sk.getBodyNode(b)
        joint = body.getParentJoint()
        jac = np.asarray(sk.getAngularJacobian(body))
        for k in range(joint.getNumDofs()):
            i = joint.getIndexInSkeleton(k)
            axes[i] = jac[:, i]
    return axes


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
        traj.check_robot(robot)
        r = np.array([K.com(robot, qk) for qk in q])
        H = np.array([K.centroidal_momentum(robot, qk, vk) for qk, vk in zip(q, v, strict=True)])
        rdot = H[:, 3:] / robot.mass
    return Trajectory(traj.robot, traj.dof_names, traj.t + delay, q, v, r, rdot, H,
                      {mirror.points[k]: f * VECTOR for k, f in traj.forces.items()},
                      {mirror.points[k]: m * PSEUDO for k, m in traj.torques.items()},
                      {mirror.points.get(k, k): flags for k, flags in traj.stance.items()},
                      traj.mu, traj.terrain_height, traj.status, **traj.metadata())


def shifted(traj: Trajectory, shift, delay: float, base_position=slice(3, 6)) -> Trajectory:
    """The same motion moved by ``shift`` [m] and ``delay`` [s]."""
    shift = np.asarray(shift, float)
    q = traj.q.copy()
    q[:, base_position] += shift
    return Trajectory(traj.robot, traj.dof_names, traj.t + delay, q, traj.v, traj.r + shift, traj.rdot,
                      traj.H, dict(traj.forces), dict(traj.torques), dict(traj.stance), traj.mu,
                      traj.terrain_height, traj.status, **traj.metadata())


def join(first: Trajectory, second: Trajectory, tolerance: float = 1e-9) -> Trajectory:
    """The two motions one after the other. The second's first knot is the instant of the
    first's last (its time must match within ``tolerance``) and is dropped: the joined knot
    keeps the first's values, whose forces are the rates of the step that ends there
    (backward Euler); :func:`~wholebody.trajectory.seam_jumps` says how far the dropped knot was
    from them."""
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
                      first.mu, first.terrain_height, first.status, **first.metadata())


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


def repeated(plan: Trajectory, count: int, robot, repeat=None) -> Trajectory:
    """``count`` strides of a periodic plan, as its file says it repeats (``plan.scene.repeat``,
    or ``repeat``: a :class:`~wholebody.trajectory.Repeat`); ``robot`` gives the mirror."""
    repeat = repeat or plan.scene.repeat
    if repeat is None:
        what = f"of scene {plan.scene.name!r}" if plan.scene.name else "(its file says no scene)"
        raise GaitError(f"the plan {what} does not repeat: it can be played only once")
    return cycles(plan, count, Mirror.from_robot(robot) if repeat.mirror else None, repeat.advance, robot)


def following(plan: Trajectory, robot, repeat=None) -> Trajectory:
    """The piece of a periodic motion that follows ``plan``: its mirror image or the same plan,
    moved on (as :func:`repeated` reads ``repeat``)."""
    repeat = repeat or plan.scene.repeat
    if repeat is None:
        raise GaitError(f"the plan of scene {plan.scene.name!r} does not repeat: nothing follows it")
    return piece(plan, 1, Mirror.from_robot(robot) if repeat.mirror else None, repeat.advance, robot)


def piece(plan: Trajectory, i: int, mirror: Mirror | None = None, shift=(0.0, 0.0, 0.0), robot=None):
    """The i-th piece of a periodic motion made of ``plan`` (the 0th): moved i times by
    ``shift`` [m] and by the plan's duration, and with ``mirror`` the mirror image when i is odd
    (``robot``: see :func:`mirror_trajectory`)."""
    shift = i * np.asarray(shift, float)
    delay = i * (plan.t[-1] - plan.t[0])
    if mirror is not None and i % 2 == 1:
        return mirror_trajectory(plan, mirror, shift, delay, robot)
    return shifted(plan, shift, delay)


def vertical_profile(down: np.ndarray, h) -> np.ndarray:
    """Heights z_k (relative) of a body that falls freely (z'' = -g) at the knots with no foot
    down and is pushed at the others, integrated by backward Euler from z'_0 = 0, periodic
    (z and z' equal at the first and last knot), with the least squared push; h is one time
    step or one per interval (N-1,)."""
    n = down.size
    idx = np.arange(1, n)
    free, push = idx[~down[1:]], idx[down[1:]]
    if push.size == 0:
        raise GaitError("a periodic gait needs at least one knot with a foot down")
    if np.ndim(h) == 0:     # rd_{N-1} - rd_0 = h sum_i a_i = 0, z_{N-1} - z_0 = h^2 sum_i (N - i) a_i = 0
        rows = np.array([np.ones(n - 1), n - idx], float)
    else:                   # the same with h_i: sum_i h_i a_i = 0, sum_i h_i (sum_{j >= i} h_j) a_i = 0
        h = np.asarray(h, float)
        if h.shape != (n - 1,):
            raise GaitError(f"time steps h have shape {h.shape}, expected ({n - 1},)")
        rows = np.array([h, h * np.cumsum(h[::-1])[::-1]])
    a = np.zeros(n)
    a[free] = -9.81
    rhs = -rows[:, free - 1] @ a[free]
    a[push] = np.linalg.lstsq(rows[:, push - 1], rhs, rcond=None)[0]
    rd = np.concatenate([[0.0], np.cumsum(h * a[1:])])
    return np.concatenate([[0.0], np.cumsum(h * rd[1:])])


__all__ = ["GaitError", "Mirror", "PSEUDO", "VECTOR", "cycles", "join", "mirror_trajectory", "piece",
           "shifted", "vertical_profile"]
