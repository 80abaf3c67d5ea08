"""Coulomb friction, written once: the coefficient's check, the tangent frame of a contact
normal, the cone as the matrix every consumer reads, and its polyhedral stand-ins.

The cone of a unit normal n and coefficient mu is ``||T f|| <= mu n . f`` with T the two unit
tangents; as one matrix M = [mu n; t1; t2] it is s = M f, ``||s[1:]|| <= s[0]``, the form of
every second-order cone in the package (:meth:`wholebody.surfaces.Surface.force_cone`).
A pyramid of k facets replaces the cone by the linear rows
``cos(a) s1 + sin(a) s2 <= c s0`` at the facet angles a = 2 pi i / k, with c = cos(pi / k) for
the pyramid inside the cone and c = 1 for the one around it.

The tangent frame: t1 = normalize(e_y x n) (e_z x n when n is along y), t2 = n x t1, so that
the level ground's frame is (e_x, e_y, e_z) exactly.
"""

from __future__ import annotations

import numpy as np

from .errors import WholeBodyError, positive_number


class ContactModelError(WholeBodyError, ValueError):
    """A contact model with invalid parameters."""


def friction_coefficient(mu, what: str = "friction coefficient mu", error=ContactModelError) -> float:
    """``mu`` as a float, refused with ``error`` unless it is a finite number > 0 (``what``
    names it)."""
    return positive_number(mu, what, error)


def tangents(normal: np.ndarray) -> np.ndarray:
    """(2, 3) unit tangents t1, t2 of a unit normal, with (t1, t2, n) right-handed; the ground's
    are e_x and e_y."""
    helper = np.array([0.0, 1.0, 0.0]) if abs(normal[1]) < 0.9 else np.array([0.0, 0.0, 1.0])
    t1 = np.cross(helper, normal)
    t1 /= np.linalg.norm(t1)
    return np.array([t1, np.cross(normal, t1)])


def coulomb_cone(normal: np.ndarray, mu: float) -> np.ndarray:
    """(3, 3) M = [mu n; t1; t2]: a force f is in the cone when ||(M f)[1:]|| <= (M f)[0]."""
    return np.vstack([mu * normal, tangents(normal)])


def pyramid_edges(edges) -> int:
    """``edges`` as an int, refused unless it is an integer >= 3."""
    if isinstance(edges, bool) or not isinstance(edges, int | float | np.integer | np.floating) \
            or int(edges) != edges or edges < 3:
        raise ContactModelError(f"a friction pyramid needs an integer number of edges >= 3, got {edges}")
    return int(edges)


def pyramid_facets(cone: np.ndarray, edges: int, inscribed: bool = True) -> np.ndarray:
    """(edges, 3) rows A of a pyramid A f <= 0 that stands for the cone M = ``cone``: inside it
    (``inscribed``, its edges on the cone) or around it (its facets tangent to the cone)."""
    edges = pyramid_edges(edges)
    angles = 2 * np.pi * np.arange(edges) / edges
    scale = np.cos(np.pi / edges) if inscribed else 1.0
    return np.array([np.cos(a) * cone[1] + np.sin(a) * cone[2] - scale * cone[0] for a in angles])


__all__ = ["ContactModelError", "coulomb_cone", "friction_coefficient", "pyramid_edges", "pyramid_facets",
           "tangents"]
