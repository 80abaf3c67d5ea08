"""Loading a robot: a DART skeleton plus the names a planner needs.

A named robot ("atlas", "littledog") is a URDF in ``data/robots/`` with a JSON sidecar of the
same stem that adds what URDF cannot say: named frames (soles, toes, heels, palms, the head
camera), contact points grouped in sets, the nominal posture, capsules (DART's URDF parser
rejects ``<capsule>``) and limits the source does not give. Any other URDF path loads too; a
sidecar next to it is used when present, else every body is a frame and there are no contact
points.

Configuration conventions (DART's): with a floating base, ``q[:3]`` is the base orientation as
a rotation vector and ``q[3:6]`` the base origin in world coordinates; ``v[:3]`` is the base
angular velocity and ``v[3:6]`` the velocity of the base origin, both in world axes. The
remaining entries are joint angles [rad] and rates [rad/s] in ``dof_names`` order (DART's
depth-first order). ``nq == nv``, but ``q`` is not the integral of ``v``: use
``kinematics.integrate``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import paths
from ._dart import dart, native_stderr
from .errors import DimensionError, ModelLoadError, NonFiniteError, UnknownNameError, WholeBodyError
from .spatial import rpy_to_matrix, transform

GRAVITY = np.array([0.0, 0.0, -9.81])  # [m/s^2], as in the paper's planner


@dataclass(frozen=True)
class Frame:
    """A named frame rigidly attached to a body: ``offset`` is its pose in the body frame."""

    name: str
    body: str
    offset: np.ndarray = field(repr=False)  # (4, 4)

    @property
    def position(self) -> np.ndarray:
        """Origin of the frame in body coordinates [m], (3,)."""
        return self.offset[:3, 3]


@dataclass(frozen=True)
class ContactPoint:
    """A point that may touch the environment. ``position`` is in body coordinates [m].

    ``radius`` > 0 marks the centre of a sphere (LittleDog's feet): the point touching flat
    ground is ``radius`` below it.
    """

    name: str
    body: str
    position: np.ndarray = field(repr=False)  # (3,)
    radius: float = 0.0


def available_robots() -> list[str]:
    """Names accepted by :func:`load_robot`."""
    return sorted(p.stem for p in paths.robots_dir().glob("*.json"))


def load_robot(name_or_path: str | Path) -> Robot:
    """Load a named robot ("atlas", "littledog") or a URDF file.

    Raises:
        UnknownNameError: ``name_or_path`` is neither a known robot nor a path.
        ModelLoadError: the file does not exist or DART cannot parse it (with DART's reason).
    """
    text = str(name_or_path)
    named = paths.robots_dir() / f"{text}.json"
    if not isinstance(name_or_path, Path) and "/" not in text and named.is_file():
        meta = json.loads(named.read_text())
        return _load_urdf(named.parent / meta["urdf"], meta)
    path = Path(text).expanduser().resolve()
    if path.is_dir():
        raise ModelLoadError(f"'{path}' is a directory; give a URDF file or a robot name "
                             f"({', '.join(available_robots())})")
    if not path.is_file():
        if isinstance(name_or_path, Path) or "/" in text or text.endswith(".urdf"):
            raise ModelLoadError(f"robot model file '{path}' does not exist")
        raise UnknownNameError("robot", text, available_robots())
    if path.suffix.lower() != ".urdf":
        raise ModelLoadError(f"'{path}' is not a URDF file (a robot model is a .urdf file, or one of the "
                             f"robots {', '.join(available_robots())})")
    sidecar = path.with_suffix(".json")
    meta = json.loads(sidecar.read_text()) if sidecar.is_file() else {}
    return _load_urdf(path, meta)


def _load_urdf(path: Path, meta: dict) -> Robot:
    loader = dart.utils.DartLoader()
    with native_stderr() as log:
        skeleton = loader.parseSkeleton(str(path))
    if skeleton is None:
        reason = log["text"] or "no reason given"
        raise ModelLoadError(f"DART could not parse robot model '{path}': {reason}")
    return Robot(skeleton, meta.get("name", skeleton.getName()), path, meta)


class Robot:
    """A DART skeleton with named frames, contact points and a nominal posture.

    Attributes:
        skeleton: the dartpy Skeleton (its state is scratch space of the kinematics module).
        name: robot name.
        source: the URDF file.
        mass: total mass [kg].
        nq, nv: sizes of a configuration and a velocity.
        dof_names: names of the DOFs, in q and v order.
        body_names: names of the rigid bodies, in DART's order.
        frames: every named frame (each body is a frame too), by name.
        contact_points: named sets of contact points, e.g. ``{"l_foot": (ContactPoint, ...)}``.
        position_lower, position_upper: joint limits [rad], -inf/inf for the floating base.
        velocity_limits, effort_limits: symmetric limits [rad/s], [N m]; inf where unknown.
        collision_ignore: body pairs the model says never to check for collision.
        rigid_loops: frame pairs that hold one rigid body between them (:meth:`add_rigid_loop`).
    """

    def __init__(self, skeleton, name: str, source: Path, meta: dict | None = None):
        meta = meta or {}
        self.skeleton = skeleton
        self.name = name
        self.source = Path(source)
        self.description = meta.get("description", "")
        skeleton.setGravity(GRAVITY)
        root = skeleton.getRootJoint()
        self.has_floating_base = root.getType() == "FreeJoint"
        # the floating base's coordinates (the first 6, rotation then translation; 0 if fixed)
        self.base_dofs = 6 if self.has_floating_base else 0
        if self.has_floating_base:
            root.setName("floating_base", True)
        self.nq = skeleton.getNumDofs()
        self.nv = self.nq
        self.dof_names = [skeleton.getDof(i).getName() for i in range(self.nq)]
        self.body_names = [skeleton.getBodyNode(i).getName() for i in range(skeleton.getNumBodyNodes())]
        self._add_capsules(meta.get("capsules", []))
        self._add_capsules(meta.get("visual_capsules", []), collide=False)     # drawn only
        self.mass = float(skeleton.getMass())
        self._set_unknown_limits(meta.get("unknown_limits", []))
        self.position_lower = np.array(skeleton.getPositionLowerLimits(), dtype=float)
        self.position_upper = np.array(skeleton.getPositionUpperLimits(), dtype=float)
        self.velocity_limits = np.array(skeleton.getVelocityUpperLimits(), dtype=float)
        self.effort_limits = np.array(skeleton.getForceUpperLimits(), dtype=float)
        if self.has_floating_base:
            for arr in (self.position_lower, self.velocity_limits, self.effort_limits):
                arr[:6] = np.inf
            self.position_lower[:6] = -np.inf
            self.position_upper[:6] = np.inf
        self.frames: dict[str, Frame] = {b: Frame(b, b, np.eye(4)) for b in self.body_names}
        for fname, spec in meta.get("frames", {}).items():
            self._check_body(spec["body"])
            self.frames[fname] = Frame(fname, spec["body"], transform(
                rpy_to_matrix(spec.get("rpy", [0, 0, 0])), spec["xyz"]))
        points = {}
        for pname, spec in meta.get("contact_points", {}).items():
            self._check_body(spec["body"])
            points[pname] = ContactPoint(pname, spec["body"], np.array(spec["xyz"], float),
                                         float(spec.get("radius", 0.0)))
        self.contact_points: dict[str, tuple[ContactPoint, ...]] = {
            sname: tuple(points[p] for p in members)
            for sname, members in meta.get("contact_sets", {}).items()}
        self.added_contact_sets: dict[str, dict] = {}   # add_contact_set's, as plain values
        self.rigid_loops: dict[str, tuple[str, str]] = {}
        self._nominal = self._make_nominal(meta.get("nominal_posture", {}))
        self.collision_ignore: list[tuple[str, str]] = [tuple(p) for p in meta.get("collision_ignore", [])]
        for a, b in self.collision_ignore:
            self._check_body(a)
            self._check_body(b)

    # ----------------------------------------------------------------------------- lookups
    @property
    def frame_names(self) -> list[str]:
        return list(self.frames)

    def frame(self, name: str) -> Frame:
        """The named frame; raises UnknownNameError listing the frames."""
        try:
            return self.frames[name]
        except KeyError:
            raise UnknownNameError("frame", name, self.frames) from None

    def body(self, name: str):
        """The dartpy BodyNode of that name; raises UnknownNameError listing the bodies."""
        self._check_body(name)
        return self.skeleton.getBodyNode(name)

    def dof_index(self, name: str) -> int:
        try:
            return self.dof_names.index(name)
        except ValueError:
            raise UnknownNameError("DOF", name, self.dof_names) from None

    def contact_set(self, name: str) -> tuple[ContactPoint, ...]:
        try:
            return self.contact_points[name]
        except KeyError:
            raise UnknownNameError("contact set", name, self.contact_points) from None

    def add_contact_set(self, name: str, points: dict) -> tuple[ContactPoint, ...]:
        """Register a contact set on this robot instance: ``points`` maps each new point's name
        to (body, position in body coordinates [m], radius [m]) (e.g. the ends of a bar held in
        the hands, which touch the world where the model has no point). Returns its points."""
        if name in self.contact_points:
            raise WholeBodyError(f"contact set {name!r} exists already on {self.name}; sets: "
                                 f"{sorted(self.contact_points)}")
        taken = {p.name for p in self.all_contact_points()}
        out = []
        for pname, (body, position, radius) in points.items():
            if pname in taken:
                raise WholeBodyError(f"contact point {pname!r} exists already on {self.name}")
            self._check_body(body)
            position = np.asarray(position, float)
            if position.shape != (3,) or not np.all(np.isfinite(position)):
                raise WholeBodyError(f"contact point {pname!r}: the position must be a finite 3-vector")
            if not (np.isfinite(radius) and radius >= 0):
                raise WholeBodyError(f"contact point {pname!r}: the radius must be >= 0, got {radius}")
            out.append(ContactPoint(pname, body, position, float(radius)))
        self.contact_points[name] = tuple(out)
        self.added_contact_sets[name] = {p.name: [p.body, p.position.tolist(), p.radius] for p in out}
        return self.contact_points[name]

    def add_rigid_loop(self, name: str, frame_a: str, frame_b: str) -> None:
        """Register that frames ``frame_a`` and ``frame_b`` (on two bodies) hold one massless
        rigid body between them, e.g. a bar in both hands: the internal wrench it passes between
        them is the joint torques' to choose (:mod:`wholebody.loops`), which the torque limits of
        the planner and of the plan certificate use."""
        if name in self.rigid_loops:
            raise WholeBodyError(f"rigid loop {name!r} exists already on {self.name}; loops: "
                                 f"{sorted(self.rigid_loops)}")
        a, b = self.frame(frame_a), self.frame(frame_b)
        if a.body == b.body:
            raise WholeBodyError(f"rigid loop {name!r}: frames {frame_a!r} and {frame_b!r} are both on body "
                                 f"{a.body!r}; a loop joins two bodies")
        self.rigid_loops[name] = (frame_a, frame_b)

    def additions(self) -> dict:
        """What was added to this instance after loading, as plain values: a plan's
        ``contact_sets`` and ``rigid_loops`` (:meth:`add_contact_set`, :meth:`add_rigid_loop`;
        :meth:`wholebody.trajectory.Trajectory.load_robot` adds them again)."""
        return {"contact_sets": dict(self.added_contact_sets),
                "rigid_loops": {name: list(frames) for name, frames in self.rigid_loops.items()}}

    def point_on_body(self, name: str) -> tuple[str, np.ndarray]:
        """(body, position in body coordinates) of a contact point or a frame origin, by name."""
        for p in self.all_contact_points():
            if p.name == name:
                return p.body, p.position
        if name in self.frames:
            return self.frames[name].body, self.frames[name].position
        names = {p.name for p in self.all_contact_points()} | set(self.frames)
        raise UnknownNameError("contact point or frame", name, names)

    def all_contact_points(self) -> list[ContactPoint]:
        """Every contact point once, in set order."""
        seen: dict[str, ContactPoint] = {}
        for pts in self.contact_points.values():
            for p in pts:
                seen.setdefault(p.name, p)
        return list(seen.values())

    def nominal_posture(self) -> np.ndarray:
        """q of the standing/home pose: the contact points of the stance sets on z = 0."""
        return self._nominal.copy()

    # ----------------------------------------------------------------------------- checks
    def check_configuration(self, q, name: str = "q") -> np.ndarray:
        """q as a float array of length nq; raises DimensionError or NonFiniteError."""
        return self._check_vector(q, self.nq, name, "nq")

    def check_velocity(self, v, name: str = "v") -> np.ndarray:
        return self._check_vector(v, self.nv, name, "nv")

    def _check_vector(self, x, size: int, name: str, size_name: str) -> np.ndarray:
        arr = np.asarray(x, dtype=float)
        if arr.shape != (size,):
            raise DimensionError(f"{name} has shape {arr.shape}, expected ({size},) "
                                 f"({size_name} = {size} for robot {self.name!r})")
        if not np.all(np.isfinite(arr)):
            bad = np.flatnonzero(~np.isfinite(arr))
            names = [self.dof_names[i] for i in bad[:5]]
            raise NonFiniteError(f"{name} contains NaN or inf at indices {bad.tolist()} "
                                 f"(DOFs {names})")
        return arr

    def _check_body(self, body: str):
        if body not in self.body_names:
            raise UnknownNameError("body", body, self.body_names)

    # ----------------------------------------------------------------------------- set-up
    def _add_capsules(self, capsules, collide: bool = True):
        """The sidecar's capsules (DART's URDF parser takes none): shapes that collide and are
        drawn, or with ``collide=False`` drawn only (the pictures' bones)."""
        for spec in capsules:
            self._check_body(spec["body"])
            node = self.skeleton.getBodyNode(spec["body"]).createShapeNode(
                dart.dynamics.CapsuleShape(spec["radius"], spec["length"]))
            node.createVisualAspect()
            if collide:
                node.createCollisionAspect()
                node.createDynamicsAspect()
            iso = dart.math.Isometry3()
            iso.set_matrix(transform(rpy_to_matrix(spec.get("rpy", [0, 0, 0])), spec["xyz"]))
            node.setRelativeTransform(iso)

    def _set_unknown_limits(self, unknown):
        for i in range(self.nq):
            dof = self.skeleton.getDof(i)
            if "effort" in unknown:
                dof.setForceLowerLimit(-np.inf)
                dof.setForceUpperLimit(np.inf)
            if "velocity" in unknown:
                dof.setVelocityLowerLimit(-np.inf)
                dof.setVelocityUpperLimit(np.inf)

    def _make_nominal(self, spec) -> np.ndarray:
        q = np.zeros(self.nq)
        for joint, value in spec.get("joints", {}).items():
            q[self.dof_index(joint)] = value
        stance = [p for s in spec.get("stand_on", []) for p in self.contact_set(s)]
        if stance and self.has_floating_base:
            self.skeleton.setPositions(q)
            lowest = min(self.skeleton.getBodyNode(p.body).getWorldTransform().multiply(p.position)[2]
                         - p.radius for p in stance)
            q[5] -= lowest
        return q

    def __repr__(self) -> str:
        return (f"Robot({self.name!r}, mass={self.mass:.3f} kg, nq={self.nq}, "
                f"bodies={len(self.body_names)}, contact sets={list(self.contact_points)})")
