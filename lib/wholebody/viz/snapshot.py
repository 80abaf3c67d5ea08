"""Offscreen PNG snapshots with matplotlib (Agg): no display, no GPU.

Everything in a scene (robots, ghosts, ground, boxes, arrows, points, regions, cones) is
triangulated into ONE ``Poly3DCollection`` so that matplotlib's depth sort orders all faces
together (one collection per part gives wrong occlusion); faces are shaded from their
normals. Example::

    snap = Snapshot(camera=Camera(azim=-50, elev=15))
    snap.add_ground()
    snap.add_robot(robot, q)
    snap.add_arrow(point, force / (m * g), color="tab:blue")
    snap.render("figures/stance.png")
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.colors as mcolors  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from ..errors import DimensionError  # noqa: E402
from . import geometry as G  # noqa: E402

ROBOT_COLOR = (0.42, 0.52, 0.66)
GROUND_COLOR = (0.86, 0.86, 0.82)


@dataclass
class Camera:
    """Where the snapshot looks from.

    Attributes:
        azim, elev: viewing azimuth and elevation [deg] (matplotlib's view_init).
        target: point looked at [m]; None centres the scene's bounding box (ground excluded).
        radius: half-width of the visible cube [m]; None fits the scene.
        focal_length: perspective focal length (matplotlib); None for orthographic.
    """

    azim: float = -60.0
    elev: float = 18.0
    target: tuple | None = None
    radius: float | None = None
    focal_length: float | None = 0.6


class Snapshot:
    """A scene of triangles drawn into one PNG."""

    def __init__(self, size=(800, 600), camera: Camera | None = None, light=(-0.4, -0.6, 1.0)):
        self.size = size
        self.camera = camera or Camera()
        self.light = np.asarray(light, float) / np.linalg.norm(light)
        self._tris: list[np.ndarray] = []
        self._rgba: list[np.ndarray] = []
        self._fit: list[np.ndarray] = []  # triangles that count for automatic framing
        self._ground: list[tuple[np.ndarray, np.ndarray]] = []  # (tiles, rgba) of ground patches
        self._ground_regions: list[tuple[np.ndarray, np.ndarray, tuple]] = []  # (lower, upper, rgba)

    # ------------------------------------------------------------------------ adding parts
    def _add(self, tris: np.ndarray, color, alpha: float = 1.0, fit: bool = True):
        if len(tris) == 0:
            return
        rgba = np.array(mcolors.to_rgba(color, alpha))
        self._tris.append(tris)
        self._rgba.append(np.tile(rgba, (len(tris), 1)))
        if fit:
            self._fit.append(tris)

    def add_robot(self, robot, q, color=ROBOT_COLOR, alpha: float = 1.0):
        """The robot's visual shapes at configuration q."""
        for _, tris in G.robot_triangles(robot, q):
            self._add(tris, color, alpha)

    def add_ghosts(self, robot, qs, color=ROBOT_COLOR, alpha: float = 0.25, last_alpha: float = 1.0):
        """A sequence of configurations: faint ghosts, the last one solid."""
        qs = list(qs)
        for i, q in enumerate(qs):
            self.add_robot(robot, q, color, last_alpha if i == len(qs) - 1 else alpha)

    def add_body(self, robot, body: str, pose, color=ROBOT_COLOR, alpha: float = 1.0):
        """One body of a robot with its frame at world ``pose`` (4, 4), e.g. a ghost hand."""
        self._add(G.body_triangles(robot, body, np.asarray(pose, float)), color, alpha)

    def add_ground(self, center=(0.0, 0.0), size=(2.0, 2.0), height: float = 0.0,
                   color=GROUND_COLOR, tiles: int = 40):
        """A flat ground patch, split into tiles so that depth sorting stays right."""
        xs = np.linspace(center[0] - size[0] / 2, center[0] + size[0] / 2, tiles + 1)
        ys = np.linspace(center[1] - size[1] / 2, center[1] + size[1] / 2, tiles + 1)
        tris = []
        for i in range(tiles):
            for j in range(tiles):
                a, b = [xs[i], ys[j], height], [xs[i + 1], ys[j], height]
                c, d = [xs[i + 1], ys[j + 1], height], [xs[i], ys[j + 1], height]
                tris += [[a, b, c], [a, c, d]]
        tris = np.array(tris)
        self._ground.append((tris, np.tile(mcolors.to_rgba(color), (len(tris), 1))))

    def add_ground_region(self, lower, upper, color="tab:green", alpha: float = 0.45):
        """Shade the ground tiles inside the xy extent of a box region (lower, upper) [m]
        (a region painted on the ground, with no depth-sorting fight against it)."""
        self._ground_regions.append((np.asarray(lower, float)[:2], np.asarray(upper, float)[:2],
                                     (mcolors.to_rgba(color), alpha)))

    def add_box(self, center, size, rotation=None, color="tab:brown", alpha: float = 1.0):
        """An environment box (door frame, bar, step)."""
        rot = np.eye(3) if rotation is None else np.asarray(rotation)
        self._add(G.place(G.box(size), rot, center), color, alpha)

    def add_world(self, shapes, color="tab:brown", alpha: float = 1.0):
        """World shapes of a collision model (:class:`~wholebody.collision.WorldBox`,
        :class:`~wholebody.collision.WorldCapsule`: walls, a lintel, a beam), the ground left
        out (:meth:`add_ground` draws it). They do not count for the automatic framing."""
        for shape in shapes:
            if shape.name == "ground":
                continue
            t = shape.transform()
            self._add(G.place(G.shape_triangles(shape.dart_shape()), t[:3, :3], t[:3, 3]), color, alpha,
                      fit=False)

    def add_arrow(self, origin, vector, color="tab:blue", radius: float | None = None):
        """An arrow from ``origin`` along ``vector`` [m] (scale forces before passing them)."""
        self._add(G.arrow(_vec3(origin, "origin"), _vec3(vector, "vector"), radius), color)

    def add_points(self, points, color="tab:red", radius: float = 0.015):
        """Small spheres at the rows of ``points`` (k, 3)."""
        pts = np.asarray(points, float).reshape(-1, 3)
        ball = G.sphere(radius, 10)
        for p in pts:
            self._add(ball + p, color)

    def add_sphere(self, center, radius: float, color="tab:red", alpha: float = 1.0):
        self._add(G.sphere(radius, 20) + _vec3(center, "center"), color, alpha)

    def add_region(self, vertices, color="tab:green", alpha: float = 0.35):
        """A shaded planar convex polygon with vertices (k, 3) in order."""
        v = np.asarray(vertices, float)
        if v.ndim != 2 or v.shape[1] != 3 or len(v) < 3:
            raise DimensionError(f"region vertices have shape {v.shape}, expected (k >= 3, 3)")
        centre = v.mean(axis=0)
        tris = np.array([[centre, v[i], v[(i + 1) % len(v)]] for i in range(len(v))])
        self._add(tris, color, alpha)

    def add_cone(self, apex, axis, half_angle: float, length: float, color="gold", alpha: float = 0.3):
        """A translucent cone (a gaze cone, a friction cone)."""
        self._add(G.cone(_vec3(apex, "apex"), _vec3(axis, "axis"), half_angle, length), color, alpha)

    def add_triangles(self, tris, color, alpha: float = 1.0):
        """Any other triangles (k, 3, 3)."""
        self._add(np.asarray(tris, float), color, alpha)

    # ----------------------------------------------------------------------------- drawing
    def _painted(self, tiles: np.ndarray, rgba: np.ndarray):
        rgba = rgba.copy()
        centre = tiles.mean(axis=1)[:, :2]
        for lo, hi, (color, alpha) in self._ground_regions:
            inside = np.all((centre >= lo) & (centre <= hi), axis=1)
            rgba[inside, :3] = (1 - alpha) * rgba[inside, :3] + alpha * np.asarray(color[:3])
        return tiles, rgba

    def _shaded_colors(self, tris: np.ndarray, rgba: np.ndarray) -> np.ndarray:
        normal = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
        normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-15)
        shade = 0.45 + 0.55 * np.abs(normal @ self.light)
        out = rgba.copy()
        out[:, :3] = np.clip(rgba[:, :3] * shade[:, None], 0, 1)
        return out

    def figure(self):
        """The matplotlib figure of the scene."""
        if not self._tris and not self._ground:
            raise ValueError("the snapshot is empty: add a robot or other parts first")
        ground = [self._painted(t, c) for t, c in self._ground]
        tris = np.concatenate([g[0] for g in ground] + self._tris)
        rgba = np.concatenate([g[1] for g in ground] + self._rgba)
        fit = np.concatenate(self._fit).reshape(-1, 3) if self._fit else tris.reshape(-1, 3)
        cam = self.camera
        lo, hi = fit.min(axis=0), fit.max(axis=0)
        target = np.asarray(cam.target, float) if cam.target is not None else 0.5 * (lo + hi)
        radius = cam.radius if cam.radius is not None else 0.55 * float(np.max(hi - lo))
        # Large faces sort badly by mean depth: split them to a fraction of the view size.
        tris, rgba = _subdivide(tris, rgba, max_edge=radius / 12)
        w, h = self.size
        fig = plt.figure(figsize=(w / 100, h / 100), dpi=100)
        ax = fig.add_axes([0, 0, 1, 1], projection="3d")
        colors = self._shaded_colors(tris, rgba)
        # Edges in the face colour close the anti-aliasing seams between adjacent opaque faces;
        # translucent faces get none (their edges would blend twice and show the mesh).
        edges = colors.copy()
        edges[colors[:, 3] < 1.0, 3] = 0.0
        coll = Poly3DCollection(tris, facecolors=colors, edgecolors=edges, linewidths=0.3)
        ax.add_collection3d(coll)
        aspect = w / h
        ax.set_xlim(target[0] - radius, target[0] + radius)
        ax.set_ylim(target[1] - radius, target[1] + radius)
        ax.set_zlim(target[2] - radius, target[2] + radius)
        ax.set_box_aspect((1, 1, 1), zoom=1.25 * min(aspect, 1.3))
        ax.view_init(elev=cam.elev, azim=cam.azim)
        if cam.focal_length is not None:
            ax.set_proj_type("persp", focal_length=cam.focal_length)
        else:
            ax.set_proj_type("ortho")
        ax.set_axis_off()
        return fig

    def render(self, path: str | Path) -> Path:
        """Draw the scene into a PNG file; returns its path. (Use :meth:`figure` for the
        matplotlib figure itself.)"""
        fig = self.figure()
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=100, facecolor="white")
        plt.close(fig)
        return path


def _subdivide(tris: np.ndarray, rgba: np.ndarray, max_edge: float, rounds: int = 6):
    """Split triangles with an edge longer than ``max_edge`` into four, repeatedly."""
    for _ in range(rounds):
        edges = np.linalg.norm(tris - np.roll(tris, 1, axis=1), axis=2).max(axis=1)
        big = edges > max_edge
        if not big.any():
            break
        t = tris[big]
        a, b, c = t[:, 0], t[:, 1], t[:, 2]
        ab, bc, ca = 0.5 * (a + b), 0.5 * (b + c), 0.5 * (c + a)
        split = np.concatenate([np.stack(x, axis=1) for x in
                                ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))])
        tris = np.concatenate([tris[~big], split])
        rgba = np.concatenate([rgba[~big], np.tile(rgba[big], (4, 1))])
    return tris, rgba


def _vec3(x, name: str) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if arr.shape != (3,):
        raise DimensionError(f"{name} has shape {arr.shape}, expected (3,)")
    return arr
