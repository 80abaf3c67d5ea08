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

The tangent frame of a normal n: t1 = normalize(e_y x n) (or e_z x n when n is along y),
t2 = n x t1, so that the ground's frame is (e_x, e_y, e_z) exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .contact import ContactModelError


class SurfaceError(ContactModelError):
    """A contact surface with invalid geometry or friction."""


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


def tangents(normal: np.ndarray) -> np.ndarray:
    """(2, 3) unit tangents t1, t2 of a unit normal, with (t1, t2, n) right-handed; the ground's
    are e_x and e_y."""
    helper = np.array([0.0, 1.0, 0.0]) if abs(normal[1]) < 0.9 else np.array([0.0, 0.0, 1.0])
    t1 = np.cross(helper, normal)
    t1 /= np.linalg.norm(t1)
    return np.array([t1, np.cross(normal, t1)])


def _positive(value, what: str, allow_zero: bool = False) -> float:
    value = float(value)
    ok = np.isfinite(value) and (value >= 0 if allow_zero else value > 0)
    if not ok:
        raise SurfaceError(f"{what} must be a finite number {'>=' if allow_zero else '>'} 0, got {value}")
    return value


@dataclass(frozen=True)
class Plane:
    """A plane through ``point`` with unit ``normal`` (out of the material) and friction ``mu``."""

    point: np.ndarray
    normal: np.ndarray
    mu: float
    name: str

    def __init__(self, point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), mu: float = 1.0, name: str = "plane"):
        object.__setattr__(self, "point", _vector(point, f"point of plane {name!r}"))
        object.__setattr__(self, "normal", _unit(normal, f"normal of plane {name!r}"))
        object.__setattr__(self, "mu", _positive(mu, f"friction coefficient mu of plane {name!r}"))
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

    def force_cone(self):
        """(M (3, 3), o (3,)): ||t f|| <= mu n . f."""
        return np.vstack([self.mu * self.normal, tangents(self.normal)]), np.zeros(3)

    def torque_box(self):
        """None: a point on a plane takes no torque."""
        return None

    def describe(self) -> np.ndarray:
        return np.r_[0.0, self.point, self.normal, self.mu, np.zeros(3)]


@dataclass(frozen=True)
class GraspWrench:
    """What a grasping hand can exert on a bar: a force of norm <= ``force_max`` [N], torques of
    at most ``torque_axis`` [N m] about the bar's axis and ``torque_perp`` about each of the two
    perpendicular axes."""

    force_max: float
    torque_axis: float
    torque_perp: float

    def __init__(self, force_max: float, torque_axis: float, torque_perp: float):
        object.__setattr__(self, "force_max", _positive(force_max, "grasp force bound force_max [N]"))
        object.__setattr__(self, "torque_axis", _positive(torque_axis, "grasp torque bound torque_axis [N m]",
                                                          allow_zero=True))
        object.__setattr__(self, "torque_perp", _positive(torque_perp, "grasp torque bound torque_perp [N m]",
                                                          allow_zero=True))


@dataclass(frozen=True)
class Bar:
    """A bar from ``start`` to ``end`` of ``radius`` [m], grasped with ``wrench``."""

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
        object.__setattr__(self, "radius", _positive(radius, f"radius of bar {name!r}"))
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

    def force_cone(self):
        """(M (4, 3), o (4,)): ||f|| <= force_max."""
        return np.vstack([np.zeros(3), np.eye(3)]), np.r_[self.wrench.force_max, 0.0, 0.0, 0.0]

    def torque_box(self):
        """(B (3, 3), bound (3,)): |B tau| <= bound, B the bar frame."""
        w = self.wrench
        return self.frame, np.array([w.torque_axis, w.torque_perp, w.torque_perp])

    def describe(self) -> np.ndarray:
        w = self.wrench
        return np.r_[1.0, self.start, self.end, self.radius, w.force_max, w.torque_axis, w.torque_perp]


SURFACE_KINDS = {"plane": Plane, "bar": Bar}


def from_description(row, name: str):
    """The surface of :meth:`Plane.describe` or :meth:`Bar.describe` (a trajectory file's row)."""
    row = np.asarray(row, float)
    if row[0] == 0:
        return Plane(row[1:4], row[4:7], row[7], name)
    return Bar(row[1:4], row[4:7], row[7], GraspWrench(*row[8:11]), name)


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


def check_surface(surface, what: str):
    if not isinstance(surface, Plane | Bar):
        kinds = ", ".join(k.__name__ for k in SURFACE_KINDS.values())
        raise SurfaceError(f"{what} must be a surface ({kinds}), got {type(surface).__name__}")
    return surface


__all__ = ["Bar", "GraspWrench", "Plane", "SurfaceError", "SURFACE_KINDS", "check_surface", "distinct",
           "from_description", "index_of", "tangents"]
