"""Contact surfaces owned by the environment: planes (the ground at any height, a stage, a
tilted rung) and bars that a hand grasps.

A contact pairs a robot point with a surface at the knots where it is in stance. The surface
says three things, all linear in the point's position p (world, metres) and in the contact
wrench, so that the trajectory optimizer, the plan certificate and the flight test read the
same objects:

* **placement**: where the point must be, as equalities ``D_eq p = d_eq`` and inequalities
  ``D_in p >= d_in``. A plane: n . (p - o) = radius (the sphere of radius ``radius`` around
  p touches it). A bar: p on its axis, (u1, u2) . (p - a) = 0, and within its length,
  0 <= e . (p - a) <= L;
* **sliding**: the directions T in which a held point may not move between two stance knots,
  T (p_k+1 - p_k) = 0 (a plane's two tangents; a bar's axis, since the other two are fixed by
  the placement);
* **wrench**: the force's cone, ``||M[1:] f + o[1:]|| <= M[0] f + o[0]`` with f [N]. A plane:
  the Coulomb cone around its normal, M = [mu n; t1; t2], o = 0. A bar: the grasp force
  bound ||f|| <= force_max, M = [0; I], o = [force_max, 0, 0, 0]. A bar also bounds the hand
  torque in its own frame, |e . tau| <= torque_axis and |u_i . tau| <= torque_perp
  (:class:`GraspWrench`, the monkey bars' GraspWrench of the 2014 planner); a plane takes no
  torque.

Every surface implements :class:`Surface`; the trajectory optimizer, the certificate, the
statics, replay and the drawings ask a surface these things and never which class it is. A new
kind of surface is one subclass here (its ``kind`` and ``code`` registered in
:data:`SURFACE_KINDS`). Coulomb friction itself is :mod:`wholebody.friction`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .errors import positive_number
from .friction import ContactModelError, coulomb_cone, friction_coefficient, pyramid_facets, tangents


class SurfaceError(ContactModelError):
    """A contact surface with invalid geometry or friction."""


class Surface(ABC):
    """What a contact asks of the surface it is on. Positions p are world points [m], forces f
    world vectors [N].

    Class attributes: ``kind`` (its name, in messages and plan files), ``code`` (the first
    entry of its row in a plan file), ``cone`` (the name of its force cones in a problem),
    ``cone_size`` (the rows of its cone's matrix), ``frictional`` (its force cone is a friction
    cone, which a pyramid may stand for; else a bound of its own), ``holds_sphere`` (its
    placement holds a sphere of the point's radius against it, so that a sphere foot that
    turns in stance rolls), ``may_touch`` (an unscheduled contact, complementarity on the gap,
    may be with it)."""

    kind: ClassVar[str]
    code: ClassVar[int]
    cone: ClassVar[str]
    cone_size: ClassVar[int]
    frictional: ClassVar[bool]
    holds_sphere: ClassVar[bool]
    may_touch: ClassVar[bool]
    name: str

    @abstractmethod
    def gap(self, p, radius=0.0) -> np.ndarray:
        """Signed distance [m] of spheres at p (..., 3) of the given radius from the surface."""

    @abstractmethod
    def placement(self, radius):
        """For R points of radii ``radius`` (R,): (D_eq, d_eq (R, e), D_in, d_in (R, i)), the
        rows D_eq p = d_eq and D_in p >= d_in that put a point on the surface."""

    @abstractmethod
    def sliding(self) -> np.ndarray:
        """(s, 3) the directions T a held point may not move in between two stance knots."""

    @abstractmethod
    def touching_point(self, p, radius: float = 0.0) -> np.ndarray:
        """(3,) where a contact point at p (a sphere of ``radius`` held against the surface)
        touches it: the point the contact force acts at, whose motion along :meth:`sliding`
        is slip."""

    @abstractmethod
    def force_cone(self):
        """(M (d, 3), o (d,)): the force is allowed when ||s[1:]|| <= s[0], s = M f + o."""

    @abstractmethod
    def torque_box(self):
        """(B (3, 3), bound (3,)) with |B tau| <= bound for the torque the contact may take, or
        None when it takes none."""

    @abstractmethod
    def smooth_force_rows(self, f, scale: float = 1.0):
        """The force cone as smooth rows g(f) >= 0 for solvers without cones, f in units of
        ``scale`` [N]: (g (r,), dg/df (r, 3))."""

    @abstractmethod
    def parameters(self) -> np.ndarray:
        """(10,) the numbers that make the surface (its plan-file row after the code)."""

    @classmethod
    @abstractmethod
    def from_parameters(cls, values, name: str) -> Surface:
        """The surface of :meth:`parameters`."""

    @property
    def takes_torque(self) -> bool:
        return self.torque_box() is not None

    def misplacement(self, p, radius: float = 0.0) -> float:
        """How far [m] a contact point at p (a sphere of ``radius``) is from its place on the
        surface: the largest residual of :meth:`placement`'s rows (0 when it is on it)."""
        d_eq, e_eq, d_in, e_in = self.placement(np.array([radius]))
        p = np.asarray(p, float)
        return max(float(np.abs(d_eq @ p - e_eq[0]).max(initial=0.0)),
                   float(np.maximum(0.0, e_in[0] - d_in @ p).max(initial=0.0)))

    def pyramid(self, edges: int, inscribed: bool = True) -> np.ndarray:
        """(edges, 3) rows A with A f <= 0: the friction pyramid inside (or around) the force
        cone (:func:`~wholebody.friction.pyramid_facets`); only for a frictional surface."""
        if not self.frictional:
            raise SurfaceError(f"{self.kind} {self.name!r} bounds its force without friction: it has no "
                               f"friction pyramid")
        return pyramid_facets(self.force_cone()[0], edges, inscribed)

    def describe(self) -> np.ndarray:
        """(11,) its row in a plan file: the code, then :meth:`parameters`."""
        return np.r_[float(self.code), self.parameters()]


def _vector(v, what: str) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise SurfaceError(f"{what} must be a finite 3-vector, got {np.asarray(v).tolist()}")
    return v


def _unit(v, what: str) -> np.ndarray:
    v = _vector(v, what)
    norm = np.linalg.norm(v)
    if norm < 1e-12:
        raise SurfaceError(f"{what} must be non-zero, got {v.tolist()}")
    return v / norm


@dataclass(frozen=True)
class Plane(Surface):
    """A plane through ``point`` with unit ``normal`` (out of the material) and friction ``mu``."""

    kind: ClassVar[str] = "plane"
    code: ClassVar[int] = 0
    cone: ClassVar[str] = "friction cones"
    cone_size: ClassVar[int] = 3
    frictional: ClassVar[bool] = True
    holds_sphere: ClassVar[bool] = True
    may_touch: ClassVar[bool] = True

    point: np.ndarray
    normal: np.ndarray
    mu: float
    name: str

    def __init__(self, point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), mu: float = 1.0, name: str = "plane"):
        object.__setattr__(self, "point", _vector(point, f"point of plane {name!r}"))
        object.__setattr__(self, "normal", _unit(normal, f"normal of plane {name!r}"))
        object.__setattr__(self, "mu", friction_coefficient(mu, f"friction coefficient mu of plane {name!r}",
                                                               SurfaceError))
        object.__setattr__(self, "name", str(name))

    @classmethod
    def ground(cls, height: float = 0.0, mu: float = 1.0, name: str = "ground") -> Plane:
        """Level ground whose surface is at z = ``height``."""
        return cls((0.0, 0.0, float(height)), (0.0, 0.0, 1.0), mu, name)

    @classmethod
    def tilted(cls, point, about: str, degrees: float, mu: float = 1.0, name: str = "tilted plane") -> Plane:
        """A plane through ``point`` whose normal is e_z turned by ``degrees`` about the world
        axis ``about`` ("x" or "y")."""
        a = np.radians(float(degrees))
        normals = {"x": (0.0, -np.sin(a), np.cos(a)), "y": (np.sin(a), 0.0, np.cos(a))}
        if about not in normals:
            raise SurfaceError(f"a tilt is about 'x' or 'y', got {about!r}")
        return cls(point, normals[about], mu, name)

    @property
    def height(self) -> float:
        """n . o: the plane is {p : n . p = height}."""
        return float(self.normal @ self.point)

    def gap(self, p, radius=0.0) -> np.ndarray:
        """Signed distance [m] of spheres at p (..., 3) of the given radius from the plane."""
        return np.asarray(p) @ self.normal - self.height - radius

    def placement(self, radius):
        """For R points of radii ``radius`` (R,): (D_eq (1, 3), d_eq (R, 1), D_in (0, 3),
        d_in (R, 0)), the rows D_eq p = d_eq, D_in p >= d_in: the sphere touches the plane."""
        radius = np.atleast_1d(np.asarray(radius, float))
        no_rows = np.zeros((radius.size, 0))
        return self.normal[None], (self.height + radius)[:, None], np.zeros((0, 3)), no_rows

    def sliding(self) -> np.ndarray:
        return tangents(self.normal)

    def touching_point(self, p, radius: float = 0.0) -> np.ndarray:
        """The sphere's lowest point along the normal."""
        return np.asarray(p, float) - float(radius) * self.normal

    def force_cone(self):
        """(M (3, 3), o (3,)): ||t f|| <= mu n . f."""
        return coulomb_cone(self.normal, self.mu), np.zeros(3)

    def torque_box(self):
        """None: a point on a plane takes no torque."""
        return None

    def smooth_force_rows(self, f, scale: float = 1.0):
        """n . f >= 0 and (mu n . f)^2 - |T f|^2 >= 0."""
        n, t = self.normal, self.sliding()
        fn, ft = n @ f, t @ f
        jacobian = np.vstack([n, 2 * self.mu ** 2 * fn * n - 2 * ft @ t])
        return np.array([fn, (self.mu * fn) ** 2 - ft @ ft]), jacobian

    def parameters(self) -> np.ndarray:
        return np.r_[self.point, self.normal, self.mu, np.zeros(3)]

    @classmethod
    def from_parameters(cls, values, name: str) -> Plane:
        return cls(values[0:3], values[3:6], values[6], name)


@dataclass(frozen=True)
class GraspWrench:
    """What a grasping hand can exert on a bar: a force of norm <= ``force_max`` [N], torques of
    at most ``torque_axis`` [N m] about the bar's axis and ``torque_perp`` about each of the two
    perpendicular axes."""

    force_max: float
    torque_axis: float
    torque_perp: float

    def __init__(self, force_max: float, torque_axis: float, torque_perp: float):
        force = positive_number(force_max, "grasp force bound force_max [N]", SurfaceError)
        axis = positive_number(torque_axis, "grasp torque bound torque_axis [N m]", SurfaceError,
                               allow_zero=True)
        perp = positive_number(torque_perp, "grasp torque bound torque_perp [N m]", SurfaceError,
                               allow_zero=True)
        object.__setattr__(self, "force_max", force)
        object.__setattr__(self, "torque_axis", axis)
        object.__setattr__(self, "torque_perp", perp)


@dataclass(frozen=True)
class Bar(Surface):
    """A bar from ``start`` to ``end`` of ``radius`` [m], grasped with ``wrench``."""

    kind: ClassVar[str] = "bar"
    code: ClassVar[int] = 1
    cone: ClassVar[str] = "grasp force bounds"
    cone_size: ClassVar[int] = 4
    frictional: ClassVar[bool] = False
    holds_sphere: ClassVar[bool] = False
    may_touch: ClassVar[bool] = False

    start: np.ndarray
    end: np.ndarray
    radius: float
    wrench: GraspWrench
    name: str

    def __init__(self, start, end, radius: float, wrench: GraspWrench, name: str = "bar"):
        start, end = _vector(start, f"start of bar {name!r}"), _vector(end, f"end of bar {name!r}")
        if np.linalg.norm(end - start) < 1e-9:
            raise SurfaceError(f"bar {name!r} has zero length: start and end are both {start.tolist()}")
        if not isinstance(wrench, GraspWrench):
            raise SurfaceError(f"the wrench of bar {name!r} must be a GraspWrench, got "
                               f"{type(wrench).__name__}")
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "end", end)
        object.__setattr__(self, "radius", positive_number(radius, f"radius of bar {name!r}", SurfaceError))
        object.__setattr__(self, "wrench", wrench)
        object.__setattr__(self, "name", str(name))

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.end - self.start))

    @property
    def frame(self) -> np.ndarray:
        """(3, 3) rows: the axis e (start to end), and perpendiculars u1, u2."""
        e = (self.end - self.start) / self.length
        return np.vstack([e, tangents(e)])

    @property
    def mu(self) -> float:
        return np.inf

    def gap(self, p, radius=0.0) -> np.ndarray:
        """Distance [m] of spheres at p (..., 3) from the bar's surface (its capsule)."""
        p = np.asarray(p, float)
        e = self.frame[0]
        s = np.clip((p - self.start) @ e, 0.0, self.length)
        nearest = self.start + s[..., None] * e
        return np.linalg.norm(p - nearest, axis=-1) - self.radius - radius

    def placement(self, radius):
        """As :meth:`Plane.placement`: on the axis, (u1, u2) . (p - a) = 0, and within the
        length, e . (p - a) in [0, L] (the hand's point is where its grip closes around the
        axis; ``radius`` unused)."""
        count = np.atleast_1d(radius).size
        e, u1, u2 = self.frame
        d_eq = np.array([u1 @ self.start, u2 @ self.start])
        d_in = np.array([e @ self.start, -(e @ self.start) - self.length])
        return (np.vstack([u1, u2]), np.tile(d_eq, (count, 1)), np.vstack([e, -e]), np.tile(d_in, (count, 1)))

    def sliding(self) -> np.ndarray:
        return self.frame[:1]

    def touching_point(self, p, radius: float = 0.0) -> np.ndarray:
        """The hand's point itself: the grip closes around the axis."""
        return np.asarray(p, float)

    def force_cone(self):
        """(M (4, 3), o (4,)): ||f|| <= force_max."""
        return np.vstack([np.zeros(3), np.eye(3)]), np.r_[self.wrench.force_max, 0.0, 0.0, 0.0]

    def torque_box(self):
        """(B (3, 3), bound (3,)): |B tau| <= bound, B the bar frame."""
        w = self.wrench
        return self.frame, np.array([w.torque_axis, w.torque_perp, w.torque_perp])

    def smooth_force_rows(self, f, scale: float = 1.0):
        """(force_max / scale)^2 - |f|^2 >= 0."""
        bound = self.wrench.force_max / scale
        return np.array([bound ** 2 - f @ f]), -2 * np.asarray(f, float)[None]

    def parameters(self) -> np.ndarray:
        w = self.wrench
        return np.r_[self.start, self.end, self.radius, w.force_max, w.torque_axis, w.torque_perp]

    @classmethod
    def from_parameters(cls, values, name: str) -> Bar:
        return cls(values[0:3], values[3:6], values[6], GraspWrench(*values[7:10]), name)


SURFACE_KINDS = {cls.kind: cls for cls in (Plane, Bar)}


def from_description(row, name: str) -> Surface:
    """The surface of :meth:`Surface.describe` (a plan file's row)."""
    row = np.asarray(row, float)
    by_code = {cls.code: cls for cls in SURFACE_KINDS.values()}
    if row.shape != (11,) or row[0] not in by_code:
        codes = ", ".join(f"{c} ({cls.kind})" for c, cls in by_code.items())
        raise SurfaceError(f"surface {name!r}: a plan file's surface row is 11 numbers starting with a "
                           f"kind code ({codes}), got {row.tolist()}")
    return by_code[int(row[0])].from_parameters(row[1:], name)


def distinct(items) -> list:
    """The surfaces among ``items`` (None skipped), each once, in order of first appearance.
    Surfaces are told apart by identity: two equal planes given as two objects stay two."""
    out = []
    for item in items:
        if item is not None and index_of(item, out) < 0:
            out.append(item)
    return out


def index_of(surface, surfaces) -> int:
    """The position of ``surface`` (by identity) in ``surfaces``, -1 when absent or None."""
    return next((i for i, s in enumerate(surfaces) if s is surface), -1)


def check_surface(surface, what: str) -> Surface:
    if not isinstance(surface, Surface):
        kinds = ", ".join(k.__name__ for k in SURFACE_KINDS.values())
        raise SurfaceError(f"{what} must be a surface ({kinds}), got {type(surface).__name__}")
    return surface


__all__ = ["Bar", "GraspWrench", "Plane", "Surface", "SurfaceError", "SURFACE_KINDS", "check_surface",
           "distinct", "from_description", "index_of", "tangents"]
