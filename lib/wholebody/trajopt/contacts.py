"""Where the forces of a transcription act: the schedule checked against the robot, the surface
of every stance pair, the unscheduled contacts, the swing points' clearance, the friction
model, and the points that carry a torque. Every question about a contact goes to its surface
(:class:`~wholebody.surfaces.Surface`)."""

from __future__ import annotations

import numpy as np

from ..errors import DimensionError, positive_number
from ..friction import ContactModelError, friction_coefficient, pyramid_edges
from ..robot import Robot
from ..surfaces import SURFACE_KINDS, Plane
from .cones import ConeGroup
from .errors import TranscriptionError
from .schedule import ContactSchedule

# When a stance force may act. Under backward Euler the force stored at knot k+1 acts over
# [t_k, t_k+1]: only an interval whose two knots are in stance on the same surface has its point
# on that surface at both ends.
CONTACT_FORCES = {
    "interval": "a force at knot k only when the point is in stance on the same surface at knots k-1 "
                "and k (the interval it acts over; at knot 0, in stance there), the default",
    "knot": "a force at every stance knot (the paper's): the first stance knot's force acts over an "
            "interval that begins with the point off its surface",
}

# How a sphere point (radius > 0, LittleDog's feet) in stance moves, and where its force acts.
SPHERE_CONTACTS = {
    "rolling": "the sphere rolls on its surface without slipping between stance knots (its centre "
               "moves by its body's turn about the point where it touches) and its force acts at that "
               "point, the default",
    "held": "the paper's: the sphere's centre stays put between stance knots and its force acts at the "
            "centre, so the point where it touches slides as the leg turns",
}

FRICTION_MODELS = {
    "cone": "||F_xy|| <= mu F_z, exact (second-order cones in the convex subproblem)",
    "pyramid": "the inscribed pyramid of pyramid_edges facets, linear rows (F_z >= 0 follows)",
}


class Contacts:
    """The contacts of a transcription of ``num_knots`` knots (the arguments of
    :class:`~.transcription.Transcription` of the same names).

    Attributes: ``points`` (the robot's contact points, in schedule order), ``stance`` (P, N),
    ``carrying`` (P, N) (the stance knots whose force may act, :data:`CONTACT_FORCES`),
    ``surfaces`` (the distinct surfaces, the ground first) and ``surface_index`` (P, N) (-1 in
    swing), ``unscheduled`` [(point, surface, knots)], ``may_touch`` (P, N) (the unscheduled
    knots), ``clearance`` (P, N) [m], ``radius`` (P,) [m], ``torque_points`` (the point
    numbers with a torque block), ``grasping`` (P, N) (a point on a surface that takes a
    torque), ``sphere_contact`` (:data:`SPHERE_CONTACTS`) and ``touch_offsets`` (N, P, 3) [m]:
    from a point to where it touches its surface at each knot, where its force acts (a rolling
    sphere's radius along the surface's inward normal; zero elsewhere)."""

    def __init__(self, robot: Robot, num_knots: int, schedule: ContactSchedule, mu: float = 1.0,
                 friction: str = "cone", edges: int = 8, terrain_height: float = 0.0, clearance=0.01,
                 torque_points=(), torque_limit=None, contact_forces: str = "interval",
                 sphere_contact: str = "rolling"):
        self.points = schedule.check(robot, num_knots)
        self.stance = schedule.stance
        self.P = len(self.points)
        self._friction_settings(mu, friction, edges, terrain_height)
        self._clearance(clearance)
        self.surfaces, self.surface_index = schedule.surface_table(self.ground)
        self.carrying = self._carrying(contact_forces)
        self.unscheduled = schedule.unscheduled_table()
        self.may_touch = np.zeros_like(self.stance)       # (P, N): unscheduled contact knots
        for j, _, ks in self.unscheduled:
            self.may_touch[j, ks] = True
            self.clearance[j, ks] = -np.inf               # a point that may land need not clear
        self.radius = np.array([p.radius for p in self.points])     # (P,) sphere radius of each point
        self._torque_settings(torque_points, torque_limit)
        self.touch_offsets = self._touch_offsets(sphere_contact)

    def _touch_offsets(self, sphere_contact: str) -> np.ndarray:
        """(N, P, 3): :attr:`touch_offsets` under ``sphere_contact`` (:data:`SPHERE_CONTACTS`)."""
        if sphere_contact not in SPHERE_CONTACTS:
            raise TranscriptionError(f"unknown sphere_contact {sphere_contact!r}; choices: "
                                     + "; ".join(f"{k}: {v}" for k, v in SPHERE_CONTACTS.items()))
        self.sphere_contact = sphere_contact
        out = np.zeros(self.stance.shape[::-1] + (3,))
        if sphere_contact == "held":
            return out
        surfaces = [[None if i < 0 else self.surfaces[i] for i in row] for row in self.surface_index]
        for j, surface, ks in self.unscheduled:
            for k in ks:
                surfaces[j][k] = surface
        for j in np.flatnonzero(self.radius > 0):
            for k, surface in enumerate(surfaces[j]):
                if surface is not None:
                    out[k, j] = surface.touching_point(np.zeros(3), self.radius[j])
        return out

    def _carrying(self, contact_forces: str) -> np.ndarray:
        """(P, N): the stance knots whose force may act (:data:`CONTACT_FORCES`)."""
        if contact_forces not in CONTACT_FORCES:
            raise TranscriptionError(f"unknown contact_forces {contact_forces!r}; choices: "
                                     + "; ".join(f"{k}: {v}" for k, v in CONTACT_FORCES.items()))
        self.contact_forces = contact_forces
        if contact_forces == "knot":
            return self.stance.copy()
        same = self.surface_index[:, 1:] == self.surface_index[:, :-1]
        return np.c_[self.stance[:, :1], self.stance[:, 1:] & self.stance[:, :-1] & same]

    def _friction_settings(self, mu, friction, edges, terrain_height) -> None:
        mu = friction_coefficient(mu)
        if friction not in FRICTION_MODELS:
            raise ContactModelError(f"unknown friction model {friction!r}; models: {sorted(FRICTION_MODELS)}")
        self.friction = friction
        self.pyramid_edges = pyramid_edges(edges) if friction == "pyramid" else int(edges)
        self.terrain = float(terrain_height)
        self.ground = Plane.ground(self.terrain, mu)

    def _clearance(self, clearance) -> None:
        clearance = np.asarray(clearance, float)
        if clearance.ndim not in (0, 2) or (clearance.ndim == 2 and clearance.shape != self.stance.shape):
            raise DimensionError(f"clearance must be one height or an array of shape {self.stance.shape} "
                                 f"(points x knots), got shape {clearance.shape}")
        if np.any(np.isnan(clearance) | (clearance == np.inf)):
            raise TranscriptionError("clearance must be finite, or -inf where a swing point need not clear "
                                     "the ground")
        self.clearance = np.broadcast_to(clearance, self.stance.shape).copy()    # (P, N) [m]

    def _torque_settings(self, torque_points, torque_limit) -> None:
        """The points with a torque block: those named in ``torque_points`` (a torque within
        ``torque_limit`` per world axis at their stance knots), then every point on a surface
        that takes a torque at some knot (a grasped bar: its torque in the bar's box there)."""
        scheduled = [p.name for p in self.points]
        for name in torque_points:
            if name not in scheduled:
                raise TranscriptionError(f"torque point {name!r} is not in the contact schedule; scheduled "
                                         f"points: {scheduled}")
        if torque_limit is not None:
            positive_number(torque_limit, "torque_limit", TranscriptionError, allow_zero=True,
                            unit="[N m] or None")
        self.declared_torque = [scheduled.index(name) for name in dict.fromkeys(torque_points)]
        self.grasping = np.array([[i >= 0 and self.surfaces[i].takes_torque for i in row]
                                  for row in self.surface_index], bool).reshape(self.stance.shape)
        grasping = [j for j in range(self.P) if self.grasping[j].any()]
        self.torque_points = list(dict.fromkeys(self.declared_torque + grasping))

    def set_ground_friction(self, mu: float) -> None:
        """A new friction coefficient of the ground (refused with a pyramid, whose facets are
        built into linear rows)."""
        if self.friction == "pyramid":
            raise ContactModelError("mu of a friction pyramid is built into its linear rows: build the "
                                    "transcription again with the new mu")
        self.ground = self.surfaces[0] = Plane.ground(self.terrain, friction_coefficient(mu))

    def column_names(self) -> dict[str, dict[str, list[int]]]:
        """{block: {point name: its three columns}} of the force and torque blocks."""
        return {"F": {p.name: [3 * j, 3 * j + 1, 3 * j + 2] for j, p in enumerate(self.points)},
                "tau": {self.points[j].name: [3 * i, 3 * i + 1, 3 * i + 2]
                        for i, j in enumerate(self.torque_points)}}

    def forces(self, layout, frictional: bool | None = None):
        """(force columns (3,), surface) of every point and knot where a force may act, knot
        after knot: the stance knots, then the unscheduled contacts' knots (only those on
        frictional surfaces, or only those on others, when ``frictional`` is given)."""
        columns = layout.idx["F"]
        for k in range(self.stance.shape[1]):
            for j in range(self.P):
                i = self.surface_index[j, k]
                if i >= 0 and frictional in (None, self.surfaces[i].frictional):
                    yield columns[k, 3 * j:3 * j + 3], self.surfaces[i]
        for j, surface, ks in self.unscheduled:
            if frictional in (None, surface.frictional):
                for k in ks:
                    yield columns[k, 3 * j:3 * j + 3], surface

    def stance_groups(self, held: bool = False):
        """(surface, knots (R,), points (R,)) of the stance pairs on each surface, knot after
        knot; with ``held`` the pairs (k, j) with point j on the same surface at k and k+1."""
        st = self.surface_index.T                                   # (N, P)
        if held:
            ks, js = np.nonzero((st[1:] == st[:-1]) & (st[1:] >= 0))
        else:
            ks, js = np.nonzero(st >= 0)
        sid = st[ks, js]
        for i in np.unique(sid):
            sel = sid == i
            yield self.surfaces[i], ks[sel], js[sel]

    def cone_groups(self, layout, mg: float) -> list[ConeGroup]:
        """One cone group per kind of surface (:meth:`~wholebody.surfaces.Surface.force_cone`,
        forces in m g); with a friction pyramid the friction cones are left to linear rows."""
        groups = {cls.cone: [] for cls in SURFACE_KINDS.values()}
        for cols, surface in self.forces(layout, None if self.friction == "cone" else False):
            m, o = surface.force_cone()
            groups[surface.cone].append((cols, m, o / mg))
        return [ConeGroup.stack(cls.cone, groups[cls.cone], cls.cone_size) for cls in SURFACE_KINDS.values()]

    def pyramid_rows(self, layout):
        """(force columns, facet a) with a F <= 0: the inscribed pyramid of every friction cone
        (:meth:`~wholebody.surfaces.Surface.pyramid`)."""
        for cols, surface in self.forces(layout, frictional=True):
            for facet in surface.pyramid(self.pyramid_edges):
                yield cols, facet

    def grasp_torque_rows(self, layout, mg: float):
        """(torque columns, axis, bound) with |axis . tau| <= bound (over m g) at every knot a
        point is on a surface that takes a torque (a bar: its frame)."""
        for i, j in enumerate(self.torque_points):
            for k in np.flatnonzero(self.grasping[j]):
                frame, bound = self.surfaces[self.surface_index[j, k]].torque_box()
                cols = layout.idx["tau"][k, 3 * i:3 * i + 3]
                for axis, b in zip(frame, bound / mg, strict=True):
                    yield cols, axis, b

    def stance_table(self) -> dict[str, np.ndarray]:
        """{contact point name: stance flags over the knots}."""
        return {p.name: self.stance[j] for j, p in enumerate(self.points)}

    def surface_table(self) -> dict:
        """{point: (N,) its surface at each knot, None in swing}, or {} when every contact is on
        the ground. At an unscheduled contact's knots (swing knots of the schedule) the surface
        it may touch."""
        if len(self.surfaces) == 1 and not self.unscheduled:
            return {}
        table = {p.name: [None if i < 0 else self.surfaces[i] for i in self.surface_index[j]]
                 for j, p in enumerate(self.points)}
        for j, surface, ks in self.unscheduled:
            for k in ks:
                table[self.points[j].name][k] = surface
        return table


__all__ = ["CONTACT_FORCES", "FRICTION_MODELS", "SPHERE_CONTACTS", "Contacts"]
