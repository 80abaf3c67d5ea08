"""meshcat viewing: show a robot, animate a trajectory, export a self-contained HTML page.

Two back ends behind one :class:`Viewer`:

* ``Viewer()`` (default) records the scene in memory, like meshcat's server would, and
  writes a static HTML page (three.js inside, about 1.5 MB) without starting any process.
  This is what notebooks under test, the command line and CI use.
* ``Viewer(live=True)`` starts meshcat's server subprocess for interactive viewing in a
  browser (``viewer.url()``); ``close()`` (or leaving a ``with`` block) ends that process.

Shapes are the same triangle meshes as the PNG snapshots (:mod:`wholebody.viz.geometry`).
"""

from __future__ import annotations

import html
import uuid
from collections import Counter
from pathlib import Path

import matplotlib.colors as mcolors
import meshcat
import meshcat.geometry as mg
import numpy as np
import umsgpack
from IPython.display import HTML
from meshcat.animation import Animation
from meshcat.servers.tree import SceneTree, find_node, walk
from meshcat.servers.zmqserver import VIEWER_ROOT, create_command

from .. import kinematics as K
from ..errors import DimensionError
from ..surfaces import distinct
from . import geometry as G

_PAGE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{title}</title></head>
<body>
<div id="meshcat-pane"></div>
<script>{js}</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
{commands}
</script>
<style>body {{margin: 0;}} #meshcat-pane {{width: 100vw; height: 100vh; overflow: hidden;}}</style>
</body>
</html>
"""


class RecordingWindow:
    """Stands in for meshcat's ViewerWindow: keeps the scene tree in memory (as the server
    does) and packs it into a static page. Starts no process."""

    web_url = None

    def __init__(self):
        self.tree = SceneTree()
        self.counts: Counter[str] = Counter()  # commands received, by type
        self._ids: dict[str, str] = {}         # meshcat's random uuids -> ids numbered in order

    def _number_ids(self, data):
        """Replace meshcat's time-based uuids by ids numbered in the order they appear, so that
        the same scene gives the same page byte for byte."""
        if isinstance(data, dict):
            return {k: self._number_ids(v) for k, v in data.items()}
        if isinstance(data, list):
            return [self._number_ids(v) for v in data]
        if isinstance(data, str):
            return self._ids.get(data, data)
        return data

    def send(self, command):
        data = command.lower()
        if data["type"] == "set_object":
            self._collect_ids(data)
            data = self._number_ids(data)
        packed = umsgpack.packb(data)
        path = [p for p in data["path"].split("/") if p]
        kind = data["type"]
        self.counts[kind] += 1
        if kind == "delete":
            if path:
                parent = find_node(self.tree, path[:-1])
                parent.pop(path[-1], None)
            else:
                self.tree = SceneTree()
            return
        node = find_node(self.tree, path)
        if kind == "set_object":
            node.object, node.properties = packed, []
        elif kind == "set_transform":
            node.transform = packed
        elif kind == "set_property":
            node.properties.append(packed)
        elif kind == "set_animation":
            node.animation = packed

    def _collect_ids(self, data):
        """Number every uuid of an object first (its references may come before it)."""
        if isinstance(data, dict):
            if isinstance(data.get("uuid"), str) and data["uuid"] not in self._ids:
                self._ids[data["uuid"]] = str(uuid.UUID(int=len(self._ids) + 1))
            for v in data.values():
                self._collect_ids(v)
        elif isinstance(data, list):
            for v in data:
                self._collect_ids(v)

    def get_scene(self, title: str = "wholebody") -> str:
        commands = []
        for node in walk(self.tree):
            for blob in [node.object, *node.properties, node.transform, node.animation]:
                if blob is not None:
                    commands.append(create_command(blob))
        js = (Path(VIEWER_ROOT) / "main.min.js").read_text()
        return _PAGE.format(title=title, js=js, commands="".join(commands))

    def close(self):
        pass


def _rgb(color) -> int:
    r, g, b = (int(round(255 * c)) for c in mcolors.to_rgb(color))
    return (r << 16) + (g << 8) + b


def _mesh(tris: np.ndarray) -> mg.TriangularMeshGeometry:
    return mg.TriangularMeshGeometry(tris.reshape(-1, 3), np.arange(3 * len(tris)).reshape(-1, 3))


class Viewer:
    """A meshcat scene of robots and environment boxes.

    Example::

        with Viewer() as view:
            view.add_robot(robot)
            view.animate(robot, qs, times)
            view.save_html("figures/motion.html")
    """

    def __init__(self, live: bool = False):
        if live:
            self.window = meshcat.visualizer.ViewerWindow(zmq_url=None, start_server=True, server_args=[])
        else:
            self.window = RecordingWindow()
        self.vis = meshcat.Visualizer(window=self.window)
        self._robots: dict[str, object] = {}

    # ------------------------------------------------------------------------------ scene
    def add_robot(self, robot, name: str | None = None, color=(0.42, 0.52, 0.66), opacity: float = 1.0):
        """Add the robot's visual shapes, one meshcat node per body; returns the name used."""
        name = name or robot.name
        material = mg.MeshLambertMaterial(color=_rgb(color), opacity=opacity, transparent=opacity < 1)
        for i, (body, tris) in enumerate(G.local_visuals(robot)):
            self.vis[name][body][f"shape{i}"].set_object(_mesh(tris), material)
        first = not self._robots
        self._robots[name] = robot
        q = robot.nominal_posture()
        self.show(q, name)
        if first:  # frame the first robot as it stands until told what to frame (frame())
            self.frame(*_box(robot, [q]))
        return name

    def set_camera(self, target, eye):
        """Look at ``target`` from ``eye`` (world coordinates [m])."""
        t = np.eye(4)
        t[:3, 3] = target
        self.vis["/Cameras/default"].set_transform(t)
        d = np.asarray(eye, float) - np.asarray(target, float)
        # three.js is y-up: meshcat's "rotated" camera frame maps world (x, y, z) to (x, z, -y).
        self.vis["/Cameras/default/rotated/<object>"].set_property("position", [d[0], d[2], -d[1]])
        self.vis["/Axes"].set_property("visible", False)

    def frame(self, lower, upper, points=(), shapes=()):
        """Point the camera at the box (``lower``, ``upper``) [m] from far enough to see all of
        it, from the direction of VIEWS that sees the most of ``points`` (the robot along its
        motion) past the world ``shapes`` (the first such in VIEWS' order)."""
        lower, upper = np.asarray(lower, float), np.asarray(upper, float)
        target = 0.5 * (lower + upper)
        reach = max(0.5 * float(np.linalg.norm(upper - lower)), 0.3)
        distance = 1.15 * reach / np.tan(np.radians(FIELD_OF_VIEW / 2))
        eyes = [target + distance * np.asarray(v, float) / np.linalg.norm(v) for v in VIEWS]
        hidden = [sum(any(blocks(shape, eye, np.asarray(p, float)) for shape in shapes) for p in points)
                  for eye in eyes]
        self.set_camera(target, eyes[int(np.argmin(hidden))])

    def set_grid_height(self, height: float):
        """meshcat's grid at ``height`` [m] (the ground of the scene)."""
        t = np.eye(4)
        t[2, 3] = height
        self.vis["/Grid"].set_transform(t)

    def add_ground(self, center=(0.0, 0.0), size=(4.0, 4.0), height: float = 0.0, color=(0.86, 0.86, 0.82)):
        self.add_box("ground", [center[0], center[1], height - 0.005], [size[0], size[1], 0.01], color=color)

    def add_box(self, name: str, center, size, rotation=None, color="tan", opacity: float = 1.0):
        """An environment box named ``name`` (a door frame, a bar)."""
        t = np.eye(4)
        t[:3, :3] = np.eye(3) if rotation is None else rotation
        t[:3, 3] = center
        node = self.vis["environment"][name]
        node.set_object(_mesh(G.box(size)), mg.MeshLambertMaterial(
            color=_rgb(color), opacity=opacity, transparent=opacity < 1))
        node.set_transform(t)

    def add_world(self, shapes, color="tan", opacity: float = 0.6):
        """World shapes of a collision model (walls, a lintel, a beam), the ground left out
        (:meth:`add_ground` draws it)."""
        for shape in shapes:
            if shape.name == "ground":
                continue
            node = self.vis["environment"][shape.name]
            node.set_object(_mesh(G.shape_triangles(shape.dart_shape())), mg.MeshLambertMaterial(
                color=_rgb(color), opacity=opacity, transparent=opacity < 1))
            node.set_transform(shape.transform())

    def _robot(self, name: str | None):
        if name is None and len(self._robots) == 1:
            name = next(iter(self._robots))
        if name not in self._robots:
            raise KeyError(f"no robot named {name!r} in the viewer; robots: {sorted(self._robots)}")
        return name, self._robots[name]

    def _body_transforms(self, robot, q) -> dict[str, np.ndarray]:
        robot.skeleton.setPositions(robot.check_configuration(q))
        return {b: robot.skeleton.getBodyNode(b).getWorldTransform().matrix() for b in robot.body_names}

    def show(self, q, name: str | None = None):
        """Pose a robot at configuration q."""
        name, robot = self._robot(name)
        for body, t in self._body_transforms(robot, q).items():
            self.vis[name][body].set_transform(t)

    def animate(self, qs, times=None, name: str | None = None, fps: int = 30, play: bool = True,
                repetitions: int = 1000, slow: float = 1.0, others=()):
        """Animate a trajectory: configurations ``qs`` (N, nq) at ``times`` [s] (default 1/fps
        apart), played ``slow`` times slower than real time (1: real time) at ``fps`` frames a
        second, each frame interpolated between its two knots on the configuration manifold.
        ``others``: more robots of the viewer animated in the same clip, as (name, qs, times)."""
        if not (np.isfinite(slow) and slow > 0):
            raise DimensionError(f"slow-motion factor must be > 0 (1: real time), got {slow}")
        tracks = [self._track(name, qs, times, fps)] + [self._track(*other, fps) for other in others]
        end = max(track[2][-1] for track in tracks)
        frames = np.arange(0.0, end * slow + 1e-9, 1.0 / fps) / slow     # motion time of each frame
        anim = Animation(default_framerate=fps)
        for f, t in enumerate(frames):
            with anim.at_frame(self.vis, f) as frame:
                for track_name, robot, track_times, track_qs in tracks:
                    q = _interpolated(robot, track_qs, track_times, t)
                    for body, tf in self._body_transforms(robot, q).items():
                        frame[track_name][body].set_transform(tf)
        self.vis.set_animation(anim, play=play, repetitions=repetitions)
        self.frames = len(frames)
        for track_name, _, _, track_qs in tracks:
            self.show(track_qs[0], track_name)

    def _track(self, name, qs, times, fps):
        name, robot = self._robot(name)
        qs = np.asarray(qs, float)
        if qs.ndim != 2 or qs.shape[1] != robot.nq:
            raise DimensionError(f"qs has shape {qs.shape}, expected (N, {robot.nq})")
        times = np.arange(len(qs)) / fps if times is None else np.asarray(times, float) - float(times[0])
        if times.shape != (len(qs),) or np.any(np.diff(times) < 0):
            raise DimensionError(f"times must be {len(qs)} non-decreasing values, got shape {times.shape}")
        return name, robot, times, qs

    # ----------------------------------------------------------------------------- output
    def url(self) -> str | None:
        """The live viewer's address (None for a recording viewer)."""
        return self.window.web_url

    def static_html(self) -> str:
        """A self-contained HTML page of the scene and its animation."""
        if isinstance(self.window, RecordingWindow):
            return self.window.get_scene()
        return self.vis.static_html()

    def notebook_display(self, height: int = 400):
        """The static page as an inline frame for a notebook cell (no server)."""


        return HTML(f'<iframe srcdoc="{html.escape(self.static_html())}" style="width: 100%; '
                    f'height: {int(height)}px; border: none"></iframe>')

    def save_html(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(self.static_html())
        return path

    def close(self):
        """End the live server process, if any."""
        proc = getattr(self.window, "server_proc", None)
        if proc is not None and proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass


def _interpolated(robot, qs, times, t):
    """The configuration at time t of knots qs at times, interpolated on the manifold (the
    last knot after the end)."""

    k = int(np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(qs) - 1))
    if k + 1 < len(qs) and times[k + 1] > times[k]:
        return K.interpolate(robot, qs[k], qs[k + 1], (t - times[k]) / (times[k + 1] - times[k]))
    return qs[k]


# The camera's vertical field of view [deg] (meshcat's default camera) and the directions it
# may look from (world, towards the camera), in order of preference: the front right, slightly
# above; then the other quarters; then from behind.
FIELD_OF_VIEW = 75.0
WORLD_MARGIN = 0.5      # [m] how much of the world beyond the motion's box the camera frames
VIEWS = ((0.6, -0.75, 0.35), (0.6, 0.75, 0.35), (-0.6, -0.75, 0.35), (-0.6, 0.75, 0.35), (1.0, 0.0, 0.3),
         (-1.0, 0.0, 0.3))


def _box(robot, qs) -> tuple[np.ndarray, np.ndarray]:
    """World bounding box (lower, upper) of the robot's drawn shapes at the configurations qs."""
    pts = np.concatenate([tris.reshape(-1, 3) for q in qs for _, tris in G.robot_triangles(robot, q)])
    return pts.min(axis=0), pts.max(axis=0)


def blocks(shape, a, b) -> bool:
    """Whether a world shape (a box, a capsule) is in the way of the line of sight from a to b."""
    if hasattr(shape, "radius"):        # a capsule: the sight line within its radius of its axis
        axis = np.asarray(shape.start, float), np.asarray(shape.end, float)
        return _segment_distance(a, b, *axis) < shape.radius
    rotation = np.asarray(shape.rotation, float)
    half = 0.5 * np.asarray(shape.size, float)
    local = [rotation.T @ (p - np.asarray(shape.center, float)) for p in (a, b)]
    return _segment_hits(local[0], local[1], -half, half)


def _segment_hits(a, b, lower, upper) -> bool:
    """Whether the segment from a to b passes through the box (lower, upper) (slab test)."""
    d = b - a
    t0, t1 = 0.0, 1.0
    for i in range(3):
        if abs(d[i]) < 1e-12:
            if not lower[i] <= a[i] <= upper[i]:
                return False
            continue
        lo, hi = sorted(((lower[i] - a[i]) / d[i], (upper[i] - a[i]) / d[i]))
        t0, t1 = max(t0, lo), min(t1, hi)
        if t0 > t1:
            return False
    return True


def _segment_distance(p0, p1, q0, q1, samples: int = 200) -> float:
    """The least distance between two segments (sampled along the first, exact along the second)."""
    d = q1 - q0
    s = np.linspace(0.0, 1.0, samples)[:, None]
    pts = p0 + s * (p1 - p0)
    t = np.clip((pts - q0) @ d / max(d @ d, 1e-12), 0.0, 1.0)[:, None]
    return float(np.linalg.norm(pts - (q0 + t * d), axis=1).min())


def flat_ground(traj) -> float | None:
    """The height [m] of the flat ground a plan stands on: its terrain height when every contact
    surface is one horizontal plane (or none is named), None otherwise (bars, stages at several
    heights, walls: scenes whose supports are world shapes)."""

    surfaces = distinct(s for row in traj.surfaces.values() for s in row)
    heights = set()
    for surface in surfaces:
        normal = getattr(surface, "normal", None)
        if normal is None or abs(float(normal[2])) < 1 - 1e-9:
            return None
        heights.add(round(float(surface.point[2]), 9))
    if len(heights) > 1:
        return None
    return heights.pop() if heights else traj.terrain_height


def animation_viewer(robot, traj, slow: float = 1.0, ghost=None, world=()) -> Viewer:
    """A recording viewer with the ground under a trajectory's whole path and the motion
    animated (``slow``: slow-motion factor, 1 is real time; the ground of :func:`flat_ground`, if
    any), the camera framing the whole
    motion and its world from a side no world shape hides it from. ``ghost``: a second
    trajectory of the same robot, drawn translucent in the same clip (a plan beside its
    replay); ``world``: world shapes to draw (:meth:`Viewer.add_world`)."""
    view = Viewer()
    knots = np.unique(np.linspace(0, traj.num_knots - 1, 7).round().astype(int))
    lower, upper = _box(robot, traj.q[knots])
    ground = flat_ground(traj)
    if ground is not None:
        view.add_ground(center=(0.5 * (lower[0] + upper[0]), 0.5 * (lower[1] + upper[1])),
                        size=(upper[0] - lower[0] + 1.0, max(upper[1] - lower[1] + 1.0, 1.5)), height=ground)
        view.set_grid_height(ground)
    shapes = [shape for shape in world if shape.name != "ground"]
    view.add_world(shapes)
    view.add_robot(robot)
    near = [(np.maximum(lo, lower - WORLD_MARGIN), np.minimum(hi, upper + WORLD_MARGIN))
            for lo, hi in (shape.aabb() for shape in shapes)]      # the world around the motion
    view.frame(np.min([lower] + [lo for lo, _ in near], axis=0),
               np.max([upper] + [hi for _, hi in near], axis=0), points=traj.r[knots], shapes=shapes)
    others = ()
    if ghost is not None:
        view.add_robot(robot, name=f"{robot.name}_ghost", color=(0.95, 0.6, 0.2), opacity=0.35)
        others = ((f"{robot.name}_ghost", ghost.q, ghost.t),)
    view.animate(traj.q, traj.t, name=robot.name, slow=slow, others=others)
    return view


def write_animation(robot, traj, path, slow: float = 1.0, ghost=None, world=()) -> Path:
    """Write a trajectory as a static meshcat HTML page (:func:`animation_viewer`)."""
    with animation_viewer(robot, traj, slow, ghost, world) as view:
        return view.save_html(path)
