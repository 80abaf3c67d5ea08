"""Collision avoidance: signed distances between convex primitives, folded into ONE smooth
penalty that is zero exactly when every pair is at least ``d_min`` apart.

Geometry: the robot's collision shapes (boxes, cylinders, spheres, capsules) and world
shapes (:class:`WorldBox`: the ground, walls, a door frame; :class:`WorldCapsule`: a beam, a
bar). Distances come from DART's
``DARTCollisionDetector``, which is exact and signed for these primitives (negative when
penetrating) and gives witness points p1, p2. With n = (p1 - p2) / d, the gradient of the
distance is d(d)/dq = n^T (J_1(p1) - J_2(p2)), in or out of penetration.

Penalty: the paper's smooth hinge (Drake's MinDistanceConstraint, 2014),

    gamma(x) = 0            for x >= 0,
    gamma(x) = -x e^{1/x}   for x < 0,

which is C-infinity, positive for x < 0 and gamma(x) / (-x) -> 1 as x -> -inf. It is applied
to the scaled margin x = (d - d_min) / scale (``scale = max(d_min, 0.01 m)`` by default), and
summed over pairs: P(q) = sum_pairs gamma((d_pair - d_min) / scale), with P = 0 iff all pairs
are at least d_min apart.

Exactness (measured on dartpy 6.20, 300 random poses per shape pair, gradient of the distance
against finite differences): separated pairs of boxes, spheres and capsules are exact, and so
are penetrating pairs among spheres and capsules, and sphere-box. Penetrating box-box pairs
and box-capsule pairs whose capsule axis enters the box are not (the reported depth is not a
smooth signed distance there; overlapping boxes even come back as distance 0 with no witness
points). For overlapping boxes this module therefore uses the separating-axis penetration depth
(:func:`box_overlap`, 15 axes), differentiated numerically over the two bodies' motions; for
the rare exactly-touching pair without a normal, the gradient pushes the shape centres apart.
Cylinders are approximate even when separated, which is why the robot models use capsules and
boxes only.

Pair filtering: shapes of the same body, bodies joined by a joint (parent and child) and
bodies two joints apart (grandparent), pairs the model or the user lists as ignored, and the
bodies allowed to touch a world shape (feet on the ground). Pairs whose bounding spheres (or
a sphere and a world box) are farther apart than d_min contribute exactly zero and are skipped
without calling DART.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field
from itertools import combinations

import numpy as np

from . import knot_kinematics
from ._dart import dart
from .errors import UnknownNameError, WholeBodyError
from .robot import Robot
from .spatial import so3_exp


def gamma(x):
    """The smooth hinge: 0 for x >= 0, -x exp(1/x) for x < 0 (elementwise)."""
    x = np.asarray(x, dtype=float)
    out = np.zeros_like(x)
    neg = x < 0
    out[neg] = -x[neg] * np.exp(1.0 / x[neg])
    return out


def gamma_derivative(x):
    """d gamma / dx: 0 for x >= 0, (1/x - 1) exp(1/x) for x < 0."""
    x = np.asarray(x, dtype=float)
    out = np.zeros_like(x)
    neg = x < 0
    out[neg] = (1.0 / x[neg] - 1.0) * np.exp(1.0 / x[neg])
    return out


def box_overlap(t1: np.ndarray, half1: np.ndarray, t2: np.ndarray, half2: np.ndarray) -> float:
    """Penetration depth [m] of two boxes (poses t1, t2 (4, 4), half extents (3,)) by the
    separating-axis test over the 15 candidate axes: the smallest overlap of their projections,
    positive when they overlap (and <= 0 when some axis separates them)."""
    r1, r2 = t1[:3, :3], t2[:3, :3]
    axes = [r1[:, i] for i in range(3)] + [r2[:, j] for j in range(3)]
    for i in range(3):
        for j in range(3):
            cross = np.cross(r1[:, i], r2[:, j])
            norm = np.linalg.norm(cross)
            if norm > 1e-9:
                axes.append(cross / norm)
    axes = np.array(axes)                               # (k, 3)
    gap = np.abs(axes @ (t2[:3, 3] - t1[:3, 3]))
    reach = np.abs(axes @ r1) @ half1 + np.abs(axes @ r2) @ half2
    return float(np.min(reach - gap))


@dataclass(frozen=True)
class WorldBox:
    """A box fixed in the world: ``center`` [m], edge lengths ``size`` [m], ``rotation``."""

    name: str
    center: tuple
    size: tuple
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))

    @staticmethod
    def ground(height: float = 0.0, extent: float = 100.0, thickness: float = 1.0) -> WorldBox:
        """A flat ground whose top face is at z = ``height``."""
        return WorldBox("ground", (0.0, 0.0, height - thickness / 2), (extent, extent, thickness))

    def dart_shape(self):
        return dart.dynamics.BoxShape(np.asarray(self.size, float))

    def transform(self) -> np.ndarray:
        t = np.eye(4)
        t[:3, :3], t[:3, 3] = self.rotation, self.center
        return t

    def describe(self) -> dict:
        """The box as plain values (a plan file's world, :func:`world_from_descriptions`)."""
        return {"kind": "box", "name": self.name, "center": [float(c) for c in self.center],
                "size": [float(c) for c in self.size], "rotation": np.asarray(self.rotation, float).tolist()}

    def aabb(self) -> tuple[np.ndarray, np.ndarray]:
        corners = np.array([[sx, sy, sz] for sx in (-.5, .5) for sy in (-.5, .5) for sz in (-.5, .5)])
        pts = (corners * np.asarray(self.size)) @ np.asarray(self.rotation).T + np.asarray(self.center)
        return pts.min(axis=0), pts.max(axis=0)


@dataclass(frozen=True)
class WorldCapsule:
    """A capsule fixed in the world: the points within ``radius`` [m] of the segment from
    ``start`` to ``end`` (a beam, a bar)."""

    name: str
    start: tuple
    end: tuple
    radius: float

    def __post_init__(self):
        a, b = np.asarray(self.start, float), np.asarray(self.end, float)
        if a.shape != (3,) or b.shape != (3,) or not np.all(np.isfinite(np.r_[a, b])):
            raise WholeBodyError(f"capsule {self.name!r}: start and end must be finite 3-vectors")
        if np.linalg.norm(b - a) < 1e-9:
            raise WholeBodyError(f"capsule {self.name!r} has zero length: start and end are both "
                                 f"{a.tolist()}")
        if not (np.isfinite(self.radius) and self.radius > 0):
            raise WholeBodyError(f"capsule {self.name!r}: radius must be > 0 m, got {self.radius}")

    @classmethod
    def of_bar(cls, bar) -> WorldCapsule:
        """The collision shape of a :class:`wholebody.surfaces.Bar`."""
        return cls(bar.name, tuple(bar.start), tuple(bar.end), bar.radius)

    def dart_shape(self):
        length = float(np.linalg.norm(np.subtract(self.end, self.start)))
        return dart.dynamics.CapsuleShape(float(self.radius), length)

    def transform(self) -> np.ndarray:
        """The capsule's frame: its axis is DART's local z."""
        a, b = np.asarray(self.start, float), np.asarray(self.end, float)
        z = (b - a) / np.linalg.norm(b - a)
        axis = np.cross([0.0, 0.0, 1.0], z)
        angle = np.arctan2(np.linalg.norm(axis), z[2])
        if np.linalg.norm(axis) < 1e-12:
            axis = np.array([1.0, 0.0, 0.0])
        t = np.eye(4)
        t[:3, :3] = so3_exp(axis / np.linalg.norm(axis) * angle)
        t[:3, 3] = 0.5 * (a + b)
        return t

    def describe(self) -> dict:
        """The capsule as plain values (a plan file's world, :func:`world_from_descriptions`)."""
        return {"kind": "capsule", "name": self.name, "start": [float(c) for c in self.start],
                "end": [float(c) for c in self.end], "radius": float(self.radius)}

    def aabb(self) -> tuple[np.ndarray, np.ndarray]:
        pts = np.array([self.start, self.end], float)
        return pts.min(axis=0) - self.radius, pts.max(axis=0) + self.radius


WORLD_SHAPES = (WorldBox, WorldCapsule)


def world_from_descriptions(descriptions) -> list:
    """The world shapes of their descriptions (``describe()``, a plan file's world)."""
    kinds = {"box": lambda d: WorldBox(d["name"], tuple(d["center"]), tuple(d["size"]),
                                       np.asarray(d["rotation"], float)),
             "capsule": lambda d: WorldCapsule(d["name"], tuple(d["start"]), tuple(d["end"]),
                                               float(d["radius"]))}
    shapes = []
    for d in descriptions:
        if d.get("kind") not in kinds:
            raise WholeBodyError(f"unknown world shape kind {d.get('kind')!r} in a plan's world; kinds: "
                                 f"{sorted(kinds)}")
        shapes.append(kinds[d["kind"]](d))
    return shapes
CACHE_SIZE = 512        # configurations whose pair distances CollisionModel keeps


@dataclass(frozen=True)
class PairDistance:
    """The distance of one pair with its witness points (world)."""

    shape1: str
    shape2: str
    body1: str
    body2: str | None  # None for a world shape
    distance: float
    point1: np.ndarray
    point2: np.ndarray
    kinds: tuple[str, str] = ("", "")  # DART shape types, e.g. ("CapsuleShape", "BoxShape")
    center1: np.ndarray | None = None  # world origins of the two shapes, where distance is 0
    center2: np.ndarray | None = None
    box_depth: bool = False  # distance is minus the separating-axis depth of two boxes


def _bounding_radius(shape) -> float:
    kind = shape.getType()
    if kind == "BoxShape":
        return 0.5 * float(np.linalg.norm(shape.getSize()))
    if kind == "SphereShape":
        return float(shape.getRadius())
    if kind == "CylinderShape":
        return float(np.hypot(shape.getRadius(), 0.5 * shape.getHeight()))
    if kind == "CapsuleShape":
        return float(shape.getRadius() + 0.5 * shape.getHeight())
    if kind == "EllipsoidShape":
        return 0.5 * float(np.max(shape.getDiameters()))
    raise WholeBodyError(f"collision shape {kind} is not supported; supported: BoxShape, SphereShape, "
                         f"CylinderShape, CapsuleShape, EllipsoidShape (DART gives no signed distance "
                         f"for meshes)")


def _support_axes(shape) -> tuple[np.ndarray, float]:
    """(A (3, 3), r) with which the shape's support along any unit u in its frame is at most
    sum_i |u . A[:, i]| + r: a box's half edges (exact); a capsule's half segment plus its
    radius (exact); a sphere's radius; a cylinder's half axis and its radius along the two
    other axes (sqrt(x^2 + y^2) <= |x| + |y|); an ellipsoid's semi-axes."""
    kind = shape.getType()
    if kind == "BoxShape":
        return np.diag(0.5 * np.asarray(shape.getSize(), float)), 0.0
    if kind == "SphereShape":
        return np.zeros((3, 3)), float(shape.getRadius())
    if kind == "CylinderShape":
        r = float(shape.getRadius())
        return np.diag([r, r, 0.5 * shape.getHeight()]), 0.0
    if kind == "CapsuleShape":
        return np.diag([0.0, 0.0, 0.5 * shape.getHeight()]), float(shape.getRadius())
    if kind == "EllipsoidShape":
        return np.diag(0.5 * np.asarray(shape.getDiameters(), float)), 0.0
    return np.zeros((3, 3)), _bounding_radius(shape)


class CollisionModel:
    """All potentially colliding pairs of a robot and its environment.

    Args:
        robot: the robot.
        world: world shapes (WorldBox, WorldCapsule: the ground, walls, beams, bars).
        ignore_pairs: body pairs (name, name) never checked, besides the robot model's own
            ``robot.collision_ignore``; a world box is named by its name.
        touching: {world box name: [bodies allowed to touch it]}, e.g. {"ground": ["l_foot"]}.
        adjacent_depth: bodies within this many joints of each other are not checked (2:
            parent/child and grandparent/grandchild; 1: parent/child only; 0: none).
        only_between: two lists of body names; if given, the only robot pairs checked are one
            body of each list (e.g. the left and the right lower legs of a quadruped).
    """

    def __init__(self, robot: Robot, world=(), ignore_pairs=(), touching=None, adjacent_depth: int = 2,
                 only_between=None):
        self.robot = robot
        self.world = list(world)
        self._detector = dart.collision.DARTCollisionDetector()
        self._option = dart.collision.DistanceOption(True, -1e3)
        self._result = dart.collision.DistanceResult()
        ignored = self._ignored_pairs(ignore_pairs, touching or {}, only_between)
        self._robot_shapes()
        self._world_shapes()
        self._frames_by_name = {}       # the first frame of each name, robot shapes first
        for frame in list(self.nodes) + self.world_frames:
            self._frames_by_name.setdefault(frame.getName(), frame)
        self._pairs(self._nearby_bodies(adjacent_depth), ignored, only_between)
        self._groups: dict[tuple, object] = {}
        self._cache: OrderedDict[bytes, tuple] = OrderedDict()
        self._near_bounds: dict[bytes, tuple] = {}      # the last near()'s bounds, see near()
        # the shapes' names and kinds, asked of DART once (each call costs microseconds)
        self._node_names = [n.getName() for n in self.nodes]
        self._node_kinds = [n.getShape().getType() for n in self.nodes]
        self._world_names = [f.getName() for f in self.world_frames]
        self._world_kinds = [f.getShape().getType() for f in self.world_frames]

    def _ignored_pairs(self, ignore_pairs, touching: dict, only_between) -> set[frozenset]:
        """The pairs of names never checked (the model's, ``ignore_pairs``, each world shape with
        the bodies ``touching`` it), every name checked first."""
        robot = self.robot
        names = set(robot.body_names) | {w.name for w in self.world}
        ignore_pairs = list(robot.collision_ignore) + list(ignore_pairs)
        for a, b in ignore_pairs:
            for n in (a, b):
                if n not in names:
                    raise UnknownNameError("body or world box", n, names)
        for wname, bodies in touching.items():
            if wname not in {w.name for w in self.world}:
                raise UnknownNameError("world box", wname, [w.name for w in self.world])
            for b in bodies:
                robot.body(b)
        if only_between is not None:
            for b in set(only_between[0]) | set(only_between[1]):
                robot.body(b)
        ignored = {frozenset(p) for p in ignore_pairs}
        return ignored | {frozenset((w, b)) for w, bodies in touching.items() for b in bodies}

    def _robot_shapes(self) -> None:
        """The robot's collision shapes: body index, relative transform, bounding radius and
        support axes of each."""
        self.nodes, self.node_body, self.node_rel, self.node_radius, self.node_support = [], [], [], [], []
        for bi, bname in enumerate(self.robot.body_names):
            for node in self.robot.skeleton.getBodyNode(bname).getShapeNodes():
                if node.hasCollisionAspect():
                    self.nodes.append(node)
                    self.node_body.append(bi)
                    self.node_rel.append(node.getRelativeTransform().matrix())
                    self.node_radius.append(_bounding_radius(node.getShape()))
                    self.node_support.append(_support_axes(node.getShape()))
        self.node_body = np.array(self.node_body, dtype=int)
        # the support axes in the body frame (nodes, 3, 3) and the radii added to them (nodes,)
        self.node_axes = np.array([rel[:3, :3] @ a for rel, (a, _) in
                                   zip(self.node_rel, self.node_support, strict=True)]).reshape(-1, 3, 3)
        self.node_round = np.array([r for _, r in self.node_support])
        self.node_rel = np.array(self.node_rel)
        self.node_radius = np.array(self.node_radius)

    def _world_shapes(self) -> None:
        """The world shapes as DART SimpleFrames, with their world AABB."""
        self.world_frames, self.world_aabb = [], []
        for w in self.world:
            if not isinstance(w, WORLD_SHAPES):
                raise WholeBodyError(f"a world shape is a WorldBox or a WorldCapsule, got {type(w).__name__}")
            frame = dart.dynamics.SimpleFrame(dart.dynamics.Frame.World(), f"world_{w.name}")
            frame.setShape(w.dart_shape())
            iso = dart.math.Isometry3()
            iso.set_matrix(w.transform())
            frame.setRelativeTransform(iso)
            self.world_frames.append(frame)
            self.world_aabb.append(w.aabb())

    def _pairs(self, near: set, ignored: set, only_between) -> None:
        """The pairs checked: robot shapes on bodies neither the same, ``near`` nor ``ignored``
        (and, with ``only_between``, one in each group), and each robot shape with each world
        shape not ignored; the world pairs' AABBs and capsules."""
        robot = self.robot
        groups = None if only_between is None else [set(g) for g in only_between]
        pairs = []
        for i, j in combinations(range(len(self.nodes)), 2):
            bi, bj = self.node_body[i], self.node_body[j]
            names_ij = frozenset((robot.body_names[bi], robot.body_names[bj]))
            if bi == bj or (bi, bj) in near or names_ij in ignored:
                continue
            if groups is not None and not any(
                    robot.body_names[x] in groups[0] and robot.body_names[y] in groups[1]
                    for x, y in ((bi, bj), (bj, bi))):
                continue
            pairs.append((i, j))
        self.self_pairs = np.array(pairs, dtype=int).reshape(-1, 2)
        wpairs = [(i, w) for w, wbox in enumerate(self.world) for i in range(len(self.nodes))
                  if frozenset((wbox.name, robot.body_names[self.node_body[i]])) not in ignored]
        self.world_pairs = np.array(wpairs, dtype=int).reshape(-1, 2)
        aabbs = np.array([np.asarray(b, float) for b in self.world_aabb]).reshape(-1, 2, 3)
        self._pair_aabb = aabbs[self.world_pairs[:, 1]]          # (world pairs, lo/hi, 3)
        # the world capsules' segments and radii, and which world pairs have one (see _bounds)
        capsules = [(n, self.world[w]) for n, (_, w) in enumerate(self.world_pairs)
                    if isinstance(self.world[w], WorldCapsule)]
        self._capsule_pairs = np.array([n for n, _ in capsules], int)
        self._capsule_start = np.array([c.start for _, c in capsules], float).reshape(-1, 3)
        self._capsule_span = np.array([np.subtract(c.end, c.start) for _, c in capsules]).reshape(-1, 3)
        self._capsule_radius = np.array([c.radius for _, c in capsules], float)

    def _nearby_bodies(self, depth: int) -> set[tuple[int, int]]:
        sk = self.robot.skeleton
        parent = {}
        for i, name in enumerate(self.robot.body_names):
            p = sk.getBodyNode(name).getParentBodyNode()
            parent[i] = None if p is None else p.getIndexInSkeleton()
        near = set()
        for i in parent:
            a, k = i, 0
            while k < depth and parent[a] is not None:
                a, k = parent[a], k + 1
                near |= {(i, a), (a, i)}
        # siblings of one parent are also within two joints of each other
        if depth >= 2:
            for i in parent:
                for j in parent:
                    if i != j and parent[i] is not None and parent[i] == parent[j]:
                        near.add((i, j))
        return near

    @property
    def num_pairs(self) -> int:
        return len(self.self_pairs) + len(self.world_pairs)

    # ------------------------------------------------------------------------- distances
    def _group(self, key, frame1, frame2):
        group = self._groups.get(key)
        if group is None:
            group = self._detector.createCollisionGroup()
            group.addShapeFrame(frame1)
            group.addShapeFrame(frame2)
            self._groups[key] = group
        return group

    def _shape_frames(self, body_poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World centres of the shapes (..., nodes, 3) and their support axes in world axes
        (..., nodes, 3, 3), from the bodies' poses (..., bodies, 4, 4)."""
        poses = body_poses[..., self.node_body, :, :]
        centers = np.einsum("...bij,bj->...bi", poses, self.node_rel[:, :, 3])[..., :3]
        return centers, poses[..., :3, :3] @ self.node_axes

    def _bounds(self, frames, within: float = np.inf):
        """Lower bounds on the distance of every self pair and every world pair from the
        shapes' centres and support axes (:meth:`_shape_frames`): for a self pair, the gap
        between the two shapes' supports along the line of their centres; for a world pair,
        the larger of the gaps between the shape's world-axis bounding box, and its bounding
        sphere, and the world shape's bounding box; -inf where the volumes overlap (the shapes
        may then penetrate to any depth). Each is at least the bounding spheres' gap. Measured
        on the Atlas running stride's guess: 64.5 pairs a configuration within 5 cm by
        bounding spheres, 11.3 by these bounds, 1.0 by their distances. The supports are
        computed only for the self pairs whose bounding spheres come within ``within`` (the
        others' bound is their spheres' gap, >= within)."""
        centers, axes = frames
        i, j = (self.self_pairs[:, 0], self.self_pairs[:, 1]) if len(self.self_pairs) else ([], [])
        # gathered with the shapes' axis first (whole blocks): 16 ms instead of 34 for the
        # doorway's 57 configurations between knots and 3,949 pairs, the same numbers
        by_node = np.moveaxis(centers, -2, 0)
        gap = by_node[i] - by_node[j]
        length = np.moveaxis(np.linalg.norm(gap, axis=-1), 0, -1)
        gap = np.moveaxis(gap, 0, -2)
        self_bound = length - (self.node_radius[i] + self.node_radius[j])
        at = np.nonzero(self_bound < within)       # the supports only where the spheres are near
        if at[-1].size:
            pair, prefix = at[-1], at[:-1]
            u = gap[at] / np.maximum(length[at], 1e-12)[:, None]
            support = sum(self._support(u, axes[prefix + (nodes[pair],)], nodes[pair]) for nodes in (i, j))
            spheres = self.node_radius[i[pair]] + self.node_radius[j[pair]]
            self_bound[at] = length[at] - np.minimum(support, spheres)
        a = self.world_pairs[:, 0]
        half = np.abs(axes[..., a, :, :]).sum(axis=-1) + self.node_round[a][:, None]
        half = np.minimum(half, self.node_radius[a][:, None])
        c = centers[..., a, :]
        lo, hi = self._pair_aabb[:, 0], self._pair_aabb[:, 1]
        boxes = np.linalg.norm(np.maximum(0, np.maximum(lo - (c + half), (c - half) - hi)), axis=-1)
        spheres = np.linalg.norm(np.maximum(0, np.maximum(lo - c, c - hi)), axis=-1) - self.node_radius[a]
        world_bound = np.maximum(boxes, spheres)
        if self._capsule_pairs.size:
            world_bound[..., self._capsule_pairs] = np.maximum(world_bound[..., self._capsule_pairs],
                                                                 self._capsule_bounds(centers, axes))
        # where the volumes overlap, the shapes may penetrate to any depth: no bound
        return np.where(self_bound > 0, self_bound, -np.inf), np.where(world_bound > 0, world_bound, -np.inf)

    def _capsule_bounds(self, centers, axes) -> np.ndarray:
        """(..., capsule pairs) lower bounds on the distance of each robot shape from a world
        capsule: the gap between the capsule and the shape's support (or bounding sphere)
        along the line from the nearest point p of the capsule's segment to the shape's centre
        c. For every point s of the segment (c - p) . (s - p) <= 0 (p is a projection on a
        convex set), so the capsule reaches no farther than its radius past p along that line.
        A tilted beam's bounding box holds most of a runner's shapes; this bound does not
        (measured on the doorway's plan: 68 world pairs asked of DART at a knot, 15 of them
        nearer than 8 cm)."""
        a = self.world_pairs[self._capsule_pairs, 0]
        c = centers[..., a, :]
        start, span = self._capsule_start, self._capsule_span
        t = np.einsum("...mi,mi->...m", c - start, span) / np.einsum("mi,mi->m", span, span)
        t = np.clip(t, 0.0, 1.0)
        gap = c - (start + t[..., None] * span)
        length = np.linalg.norm(gap, axis=-1)
        u = gap / np.maximum(length, 1e-12)[..., None]
        support = self._support(u, axes[..., a, :, :], a)
        return length - self._capsule_radius - np.minimum(support, self.node_radius[a])

    def _support(self, u, axes, nodes) -> np.ndarray:
        """How far the shapes ``nodes`` reach from their centres along the unit vectors u
        (..., 3), their support axes (..., 3, 3) in world axes: sum_i |u . A_i| + r
        (:func:`_support_axes`)."""
        return np.abs(np.einsum("...k,...ki->...i", u, axes)).sum(axis=-1) + self.node_round[nodes]

    def distances(self, q, within: float = np.inf) -> list[PairDistance]:
        """Signed distances of the pairs whose bounding volumes are closer than ``within``
        (every pair for the default), with witness points. Leaves the skeleton at q.

        The last CACHE_SIZE configurations' answers are kept (with each pair's bound): a
        planner's violation report asks again, at d_min, for the configurations whose rows it
        has just evaluated at a larger reach (measured on the Atlas running stride: 12 % of an
        SCP run went to those repeated queries)."""
        sk = self.robot.skeleton
        q = self.robot.check_configuration(q)
        sk.setPositions(q)
        key = q.tobytes()
        hit = self._cache.get(key)
        if hit is not None and hit[0] >= within:
            self._cache.move_to_end(key)
            return [p for p, bound in zip(hit[1], hit[2], strict=True) if bound < within]
        bound = self._pair_bounds(key, within)
        near = np.flatnonzero(bound < within)
        out, bounds = [self._pair_distance(k) for k in near], list(bound[near])
        self._cache[key] = (within, out, bounds)
        if len(self._cache) > CACHE_SIZE:
            self._cache.popitem(last=False)
        return list(out)

    def _pair_bounds(self, key: bytes, within: float) -> np.ndarray:
        """Lower bounds on the distance of every pair at the skeleton's configuration (whose
        bytes are ``key``): the self pairs', then the world pairs' (:meth:`_bounds`), exact
        where they are below ``within``."""
        known = self._near_bounds.get(key)
        if known is not None and known[0] >= within:
            return np.r_[known[1], known[2]]
        sk = self.robot.skeleton
        poses = np.array([sk.getBodyNode(i).getWorldTransform().matrix()
                          for i in range(len(self.robot.body_names))])
        return np.r_[self._bounds(self._shape_frames(poses), within)]

    def _pair_distance(self, k: int) -> PairDistance:
        """The distance of pair k of :meth:`_pair_bounds`'s order at the skeleton's configuration."""
        if k < len(self.self_pairs):
            a, b = self.self_pairs[k]
            return self._distance(("s", a, b), self.nodes[a], self.nodes[b], a, b)
        a, w = self.world_pairs[k - len(self.self_pairs)]
        return self._distance(("w", a, w), self.nodes[a], self.world_frames[w], a, None, w)

    def near(self, qs, within: float) -> np.ndarray:
        """Which of the configurations qs (K, nq) have a pair whose bounding volumes are closer
        than ``within``: the test :meth:`distances` starts with, for all at once (body poses
        from :func:`wholebody.knot_kinematics.world_transforms`, no DART query). Where it is
        False, no pair is within ``within`` and :meth:`penalty` is 0. The bounds of the near
        configurations are kept for the :meth:`distances` of those configurations that follow
        (they were computed twice: with that and the shapes' names and kinds read from DART
        once, the Atlas running stride's rows took 0.08 s instead of 0.15-0.17 s)."""

        qs = np.asarray(qs, float)
        poses = knot_kinematics.world_transforms(knot_kinematics.tree(self.robot), qs)
        self_bound, world_bound = self._bounds(self._shape_frames(poses), within)
        found = (self_bound < within).any(axis=-1) | (world_bound < within).any(axis=-1)
        # kept for the distances() of the near configurations that follow (the same bounds)
        self._near_bounds = {qs[k].tobytes(): (within, self_bound[k], world_bound[k])
                             for k in np.flatnonzero(found)}
        return found

    def _distance(self, key, f1, f2, a, b, w=None) -> PairDistance:
        group = self._group(key, f1, f2)
        self._result.clear()
        d = group.distance(self._option, self._result)
        p1 = np.array(self._result.nearestPoint1)
        p2 = np.array(self._result.nearestPoint2)
        name1 = self._node_names[a]
        name2, kind2 = ((self._node_names[b], self._node_kinds[b]) if w is None
                        else (self._world_names[w], self._world_kinds[w]))
        first = self._result.shapeFrame1        # the same wrapper as f1 or f2 (getName costs 10 us)
        if first is not f1 and (first is f2 or first.getName() != name1):
            p1, p2 = p2, p1
        names = self.robot.body_names
        kinds = (self._node_kinds[a], kind2)
        box_depth = False
        if kinds == ("BoxShape", "BoxShape") and d < 1e-9:
            # DART's box-box result is no signed distance once they overlap: use the
            # separating-axis penetration depth instead.
            depth = box_overlap(f1.getWorldTransform().matrix(), 0.5 * np.asarray(f1.getShape().getSize()),
                                f2.getWorldTransform().matrix(), 0.5 * np.asarray(f2.getShape().getSize()))
            d, box_depth = -max(depth, 0.0), True
        # the shapes' origins only where distance_gradient needs them (no witness points)
        centers = ((f1.getWorldTransform().translation(), f2.getWorldTransform().translation())
                   if abs(d) < 1e-9 else (None, None))
        return PairDistance(name1, name2, names[self.node_body[a]],
                            None if b is None else names[self.node_body[b]], float(d), p1, p2, kinds,
                            *centers, box_depth)

    def corner_distances(self, p: PairDistance, within: float = np.inf) -> list[PairDistance]:
        """The distances of the corners of one shape of the pair ``p`` (from :meth:`distances`,
        at the skeleton's configuration) from the other shape, each with its witness points:
        a robot box's 8 vertices and a robot capsule's 2 end spheres, for both shapes of a
        robot pair and the robot's shape of a world pair (those closer than ``within`` only).
        Where a face or an edge of a shape lies parallel to the face it is nearest to (a hand
        flat above the ground, a forearm along a wall), the pair's distance has a kink: which
        corner is nearest switches, and the slope of the distance jumps with it. Each corner's
        distance is smooth there, and the smallest of them is the pair's distance; elsewhere it
        is no smaller (an edge nearest an edge is nearer than either edge's corners)."""
        frames = self._frames_of(p)
        pieces = [(frames[0], frames[1], p.shape1, p.shape2, p.body1, p.body2, p.kinds)]
        if p.body2 is not None:
            pieces.append((frames[1], frames[0], p.shape2, p.shape1, p.body2, p.body1, p.kinds[::-1]))
        out = []
        for mine, other, name, other_name, body, other_body, kinds in pieces:
            corners, radii = _corners(mine)
            if not len(radii):
                continue
            pose = other.getWorldTransform().matrix()
            d, surface, normal = _nearest_on_shape(other.getShape(), pose, corners)
            d = d - radii
            points = corners - radii[:, None] * normal
            out += [PairDistance(f"{name}#corner{i}", other_name, body, other_body, float(d[i]), points[i],
                                 surface[i], kinds) for i in np.flatnonzero(d < within)]
        return out

    def min_distance(self, q, within: float = np.inf) -> float:
        """The smallest signed distance over all pairs [m] (over the pairs whose bounding
        volumes are closer than ``within``: inf when none is). Leaves the skeleton at q.

        The pairs are measured in the order of their lower bounds (:meth:`_bounds`), and none
        whose bound is no smaller than the smallest distance found so far: it cannot be the
        smallest, so the minimum is the one over every pair, for a few pairs' distances where
        measuring every pair asks DART for thousands at each configuration."""
        q = self.robot.check_configuration(q)
        key = q.tobytes()
        hit = self._cache.get(key)
        if hit is not None and hit[0] >= within:     # answered already: distances() reads it
            return min((p.distance for p in self.distances(q, within)), default=np.inf)
        self.robot.skeleton.setPositions(q)
        bound = self._pair_bounds(key, within)
        best = np.inf
        for k in np.argsort(bound, kind="stable"):
            if bound[k] >= min(best, within):
                break
            best = min(best, self._pair_distance(k).distance)
        return best

    def penalty(self, q, d_min: float, scale: float | None = None, jacobian: bool = False):
        """P(q) = sum gamma((d - d_min)/scale) and, with ``jacobian``, dP/dq along tangent
        perturbations (nv,)."""
        if not np.isfinite(d_min) or d_min < 0:
            raise WholeBodyError(f"d_min must be a finite distance >= 0 [m], got {d_min}")
        scale = max(d_min, 0.01) if scale is None else scale
        pairs = self.distances(q, within=d_min)
        x = np.array([(p.distance - d_min) / scale for p in pairs])
        value = float(gamma(x).sum()) if len(pairs) else 0.0
        if not jacobian:
            return value
        grad = np.zeros(self.robot.nv)
        slopes = gamma_derivative(x) / scale if len(pairs) else []
        for p, slope in zip(pairs, slopes, strict=True):
            if slope != 0.0:
                grad += slope * self.distance_gradient(p)
        return value, grad

    def distance_gradient(self, p: PairDistance) -> np.ndarray:
        """d(distance)/dq of the pair ``p`` (from :meth:`distances` at the skeleton's current
        configuration) along tangent perturbations (nv,): n^T (J_1(p1) - J_2(p2)), with the
        separating-axis depth for overlapping boxes."""
        sk = self.robot.skeleton
        b1 = sk.getBodyNode(p.body1)
        b2 = None if p.body2 is None else sk.getBodyNode(p.body2)
        if p.box_depth:
            return self._box_depth_gradient(p, b1, b2)
        p1, p2, dist = p.point1, p.point2, p.distance
        if abs(dist) < 1e-9:
            # Overlapping boxes come back as distance 0 with no witness points (and exactly
            # touching shapes have no normal): push the shape centres apart instead.
            p1, p2 = p.center1, p.center2
            dist = max(float(np.linalg.norm(p1 - p2)), 1e-9)
        n = (p1 - p2) / dist
        jac = np.asarray(sk.getLinearJacobian(b1, b1.getWorldTransform().inverse().multiply(p1)))
        if b2 is not None:
            jac = jac - sk.getLinearJacobian(b2, b2.getWorldTransform().inverse().multiply(p2))
        return n @ jac

    def _box_depth_gradient(self, p: PairDistance, b1, b2, eps: float = 1e-7) -> np.ndarray:
        """Tangent gradient (nv,) of minus the separating-axis depth of an overlapping box pair.

        The depth is differentiated numerically (central differences, step ``eps``) with
        respect to a small motion of each body, [rotation about its origin; translation] in
        world axes, which is what DART's world Jacobian of the body origin maps v to."""
        sk = self.robot.skeleton
        frames = self._frames_of(p)
        shapes = [(f.getWorldTransform().matrix(), 0.5 * np.asarray(f.getShape().getSize())) for f in frames]
        grad = np.zeros(self.robot.nv)
        for k, body in enumerate((b1, b2)):
            if body is None:
                continue
            origin = body.getWorldTransform().translation()
            g6 = np.zeros(6)
            for axis in range(6):
                vals = []
                for sign in (1.0, -1.0):
                    delta = np.zeros(6)
                    delta[axis] = sign * eps
                    move = np.eye(4)
                    move[:3, :3] = so3_exp(delta[:3])
                    move[:3, 3] = origin - move[:3, :3] @ origin + delta[3:]
                    moved = list(shapes)
                    moved[k] = (move @ shapes[k][0], shapes[k][1])
                    vals.append(-box_overlap(moved[0][0], moved[0][1], moved[1][0], moved[1][1]))
                g6[axis] = (vals[0] - vals[1]) / (2 * eps)
            grad += g6 @ np.asarray(sk.getWorldJacobian(body, np.zeros(3)))
        return grad

    def _frames_of(self, p: PairDistance):
        """The shape frames of a pair (looked up by name: this runs for every near pair of
        every configuration with corner rows)."""
        return [self._frames_by_name[name] for name in (p.shape1, p.shape2)]


# the signs of a box's 8 vertices, in the order its corners are numbered (#corner0 to #corner7)
_BOX_SIGNS = np.array(np.meshgrid(*[[-1.0, 1.0]] * 3)).reshape(3, -1).T


def _corners(frame) -> tuple[np.ndarray, np.ndarray]:
    """(world points (M, 3), radii (M,)) of a shape frame's corners: a box's 8 vertices
    (radius 0), a capsule's 2 end spheres; none for other shapes (a sphere is smooth
    already)."""
    shape, pose = frame.getShape(), frame.getWorldTransform().matrix()
    kind = shape.getType()
    if kind == "BoxShape":
        local, radii = 0.5 * np.asarray(shape.getSize()) * _BOX_SIGNS, np.zeros(8)
    elif kind == "CapsuleShape":
        local = np.array([[0.0, 0.0, 0.5 * shape.getHeight()], [0.0, 0.0, -0.5 * shape.getHeight()]])
        radii = np.full(2, shape.getRadius())
    else:
        return np.zeros((0, 3)), np.zeros(0)
    return local @ pose[:3, :3].T + pose[:3, 3], radii


def _nearest_on_shape(shape, pose: np.ndarray, points):
    """(signed distances of ``points`` (M, 3) from the surface of a DART box, capsule or sphere
    at ``pose`` (4, 4) (M,), the nearest surface points (M, 3), the outward normals there
    (M, 3)); for one point (3,), (distance, point, normal). A box by clamping in its frame
    (inside: its nearest face), a capsule by its axis segment."""
    points = np.asarray(points, float)
    one = points.ndim == 1
    points = np.atleast_2d(points)
    rotation, center = pose[:3, :3], pose[:3, 3]
    kind = shape.getType()
    if kind in ("CapsuleShape", "SphereShape"):
        half, radius = (0.5 * shape.getHeight() if kind == "CapsuleShape" else 0.0), shape.getRadius()
        a, b = center - half * rotation[:, 2], center + half * rotation[:, 2]
        span = b - a
        t = np.clip((points - a) @ span / np.dot(span, span), 0.0, 1.0) if half > 0 else np.zeros(len(points))
        axis_points = a + t[:, None] * span
        offset = points - axis_points
        length = np.maximum(np.linalg.norm(offset, axis=1), 1e-12)
        normal = offset / length[:, None]
        d, surface = length - radius, axis_points + radius * normal
    elif kind == "BoxShape":
        half = 0.5 * np.asarray(shape.getSize(), float)
        local = (points - center) @ rotation
        clamped = np.clip(local, -half, half)
        offset = local - clamped
        outside = np.any(clamped != local, axis=1)
        d = np.linalg.norm(offset, axis=1)
        normal_local = offset / np.where(outside, d, 1.0)[:, None]
        if not outside.all():       # inside: the nearest face
            m = np.flatnonzero(~outside)
            depth = half - np.abs(local[m])
            axis = np.argmin(depth, axis=1)
            side = np.where(local[m, axis] >= 0, 1.0, -1.0)
            clamped[m, axis] = side * half[axis]
            d[m] = -depth[np.arange(m.size), axis]
            normal_local[m] = 0.0
            normal_local[m, axis] = side
        surface, normal = clamped @ rotation.T + center, normal_local @ rotation.T
    else:
        raise WholeBodyError(f"no corner distance to a {kind}: boxes, capsules and spheres only")
    return (float(d[0]), surface[0], normal[0]) if one else (d, surface, normal)


def colliding_pairs(model: CollisionModel, q, d_min: float = 0.0) -> list[PairDistance]:
    """The pairs closer than ``d_min`` at q, closest first: what a violation is made of."""
    return sorted((p for p in model.distances(q, within=d_min) if p.distance < d_min),
                  key=lambda p: p.distance)


__all__ = ["gamma", "gamma_derivative", "WorldBox", "WorldCapsule", "PairDistance", "CollisionModel",
           "colliding_pairs"]
