"""The contact schedule a transcription is built from: which point is in stance at which knot,
on which surface, and which contacts the solver decides (complementarity)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import DimensionError
from ..robot import Robot
from ..surfaces import SURFACE_KINDS, Surface, check_surface, index_of
from .errors import TranscriptionError
from .layout import knot_rows


@dataclass
class ContactSchedule:
    """Which contact points are in stance at which knot: ``stance[j, k]`` for point
    ``points[j]`` at knot k, and on which surface (:mod:`wholebody.surfaces`): ``surfaces``
    maps a point to one surface for all its stance knots, or to a list of (surface, knots)
    pairs, knots 0-based. Stance knots left out are on the transcription's ground.

    ``unscheduled`` maps a point to (plane, knots): at those knots (swing knots of ``stance``)
    the solver decides whether the point touches the plane, through complementarity between
    its gap and its normal force (:class:`~.complementarity.Complementarity`)."""

    points: list[str]
    stance: np.ndarray
    surfaces: dict | None = None
    unscheduled: dict | None = None

    def check(self, robot: Robot, num_knots: int):
        stance = np.asarray(self.stance, dtype=bool)
        if stance.shape != (len(self.points), num_knots):
            raise DimensionError(f"contact schedule has shape {stance.shape}, expected "
                                 f"({len(self.points)} points, {num_knots} knots)")
        names = {p.name: p for p in robot.all_contact_points()}
        for p in self.points:
            if p not in names:
                raise TranscriptionError(f"unknown contact point {p!r} in the schedule; contact points of "
                                         f"{robot.name}: {sorted(names)}")
        self.stance = stance
        return [names[p] for p in self.points]

    def unscheduled_table(self) -> list[tuple[int, Surface, np.ndarray]]:
        """(point number, surface, knots) of each unscheduled contact, checked: a scheduled
        point, a surface it may touch (:attr:`~wholebody.surfaces.Surface.may_touch`), swing
        knots in range."""
        out = []
        for point, entry in dict(self.unscheduled or {}).items():
            if point not in self.points:
                raise TranscriptionError(f"unscheduled contact of {point!r}, which is not in the schedule; "
                                         f"scheduled points: {list(self.points)}")
            surface, knots = entry if isinstance(entry, tuple | list) and len(entry) == 2 else (entry, None)
            if surface is None:
                raise TranscriptionError(f"unscheduled contact of {point!r} has no surface: give the plane "
                                         f"it may touch, as {{{point!r}: (plane, knots)}}")
            check_surface(surface, f"the surface of the unscheduled contact of {point!r}")
            if not surface.may_touch:
                kinds = " or ".join(kind for kind, cls in SURFACE_KINDS.items() if cls.may_touch)
                raise TranscriptionError(f"an unscheduled contact is with a surface a point may touch and "
                                         f"leave (a {kinds}); {point!r} was given the {surface.kind} "
                                         f"{surface.name!r}")
            n = self.stance.shape[1]
            ks = None if knots is None else knot_rows(list(knots), n)
            if ks is None or ks.size == 0:
                raise TranscriptionError(f"the knots of the unscheduled contact of {point!r} must be a "
                                         f"non-empty list of integers in 0..{n - 1}, got {knots!r}")
            j = self.points.index(point)
            scheduled = ks[self.stance[j, ks]]
            if scheduled.size:
                raise TranscriptionError(f"{point!r} is scheduled in stance at knots {scheduled.tolist()}, "
                                         f"where its contact was to be unscheduled: the solver decides "
                                         f"contact only at swing knots")
            out.append((j, surface, np.unique(ks)))
        return out

    def surface_table(self, ground) -> tuple[list, np.ndarray]:
        """(surfaces, index (P, N)): the distinct surfaces, the ground first, and the surface
        of each point at each knot (-1 at swing knots)."""
        surfaces, index = [ground], np.where(self.stance, 0, -1)
        given = dict(self.surfaces or {})
        unknown = sorted(set(given) - set(self.points))
        if unknown:
            raise TranscriptionError(f"surfaces given for {unknown}, which are not in the schedule; "
                                     f"scheduled points: {list(self.points)}")
        for point, entries in given.items():
            j = self.points.index(point)
            entries = [(entries, np.flatnonzero(self.stance[j]))] if not isinstance(entries, list | tuple) \
                else entries
            named = np.full(self.stance.shape[1], None, dtype=object)
            for surface, knots in entries:
                check_surface(surface, f"the surface of {point!r}")
                ks = knot_rows(list(knots), self.stance.shape[1])
                if ks is None:
                    raise TranscriptionError(f"knots {list(knots)} of {point!r} on {surface.name!r} must be "
                                             f"integers in 0..{self.stance.shape[1] - 1}")
                swing = ks[~self.stance[j, ks]]
                if swing.size:
                    raise TranscriptionError(f"{point!r} is put on {surface.name!r} at knots "
                                             f"{swing.tolist()}, where the schedule has it in swing")
                for k in ks:
                    if named[k] is not None and named[k] is not surface:
                        raise TranscriptionError(f"{point!r} is scheduled on two surfaces at knot {k}: "
                                                 f"{named[k].name!r} and {surface.name!r}")
                    named[k] = surface
                if index_of(surface, surfaces) < 0:
                    surfaces.append(surface)
                index[j, ks] = index_of(surface, surfaces)
        return surfaces, index


__all__ = ["ContactSchedule"]
