"""Triangle meshes of primitive shapes, shared by the PNG snapshots and the meshcat viewer.

Every function returns triangles as an array (k, 3, 3): k triangles, 3 vertices, xyz [m].
"""

from __future__ import annotations

import numpy as np

from ..errors import UnsupportedModelError


def box(size) -> np.ndarray:
    """A box centred at the origin with edge lengths ``size`` (3,)."""
    h = 0.5 * np.asarray(size, dtype=float)
    v = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return np.array([[v[a], v[b], v[c]] for a, b, c, d in quads] +
                    [[v[a], v[c], v[d]] for a, b, c, d in quads])


def _revolve(profile: np.ndarray, segments: int) -> np.ndarray:
    """Surface of revolution about z of a (m, 2) profile of (radius, z) points."""
    ang = np.linspace(0, 2 * np.pi, segments + 1)
    ring = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    pts = np.array([[[r * c, r * s, z] for c, s in ring] for r, z in profile])  # (m, seg+1, 3)
    tris = []
    for i in range(len(profile) - 1):
        a, b = pts[i, :-1], pts[i, 1:]
        c, d = pts[i + 1, :-1], pts[i + 1, 1:]
        tris.append(np.stack([a, b, d], axis=1))
        tris.append(np.stack([a, d, c], axis=1))
    out = np.concatenate(tris)
    area = np.linalg.norm(np.cross(out[:, 1] - out[:, 0], out[:, 2] - out[:, 0]), axis=1)
    return out[area > 1e-14]


def cylinder(radius: float, height: float, segments: int = 20) -> np.ndarray:
    """A cylinder along z, centred at the origin."""
    h = 0.5 * height
    return _revolve(np.array([[0, -h], [radius, -h], [radius, h], [0, h]]), segments)


def sphere(radius: float, segments: int = 16) -> np.ndarray:
    th = np.linspace(np.pi, 0, segments // 2 + 1)
    return _revolve(np.stack([radius * np.sin(th), radius * np.cos(th)], axis=1), segments)


def capsule(radius: float, height: float, segments: int = 16) -> np.ndarray:
    """A capsule along z: a cylinder of length ``height`` with hemispherical caps."""
    k = segments // 4 + 1
    low = np.linspace(np.pi, np.pi / 2, k)
    high = np.linspace(np.pi / 2, 0, k)
    h = 0.5 * height
    profile = np.concatenate([np.stack([radius * np.sin(low), radius * np.cos(low) - h], axis=1),
                              np.stack([radius * np.sin(high), radius * np.cos(high) + h], axis=1)])
    return _revolve(profile, segments)


def cone(apex, axis, half_angle: float, length: float, segments: int = 32) -> np.ndarray:
    """An open cone with its apex at ``apex``, opening along ``axis`` [rad, m]."""
    tris = _revolve(np.array([[0.0, 0.0], [length * np.tan(half_angle), length]]), segments)
    return place(tris, frame_from_z(axis), apex)


def arrow(origin, vector, radius: float | None = None, segments: int = 12) -> np.ndarray:
    """A shaft plus a conical head from ``origin`` to ``origin + vector``."""
    vector = np.asarray(vector, dtype=float)
    length = float(np.linalg.norm(vector))
    if length < 1e-12:
        return np.zeros((0, 3, 3))
    radius = radius or 0.03 * length
    head = min(0.3 * length, 6 * radius)
    profile = np.array([[0, 0], [radius, 0], [radius, length - head], [2.5 * radius, length - head],
                        [0, length]])
    return place(_revolve(profile, segments), frame_from_z(vector), origin)


def frame_from_z(axis) -> np.ndarray:
    """A rotation whose z column is the unit vector along ``axis``."""
    z = np.asarray(axis, dtype=float)
    z = z / np.linalg.norm(z)
    helper = np.array([1.0, 0, 0]) if abs(z[0]) < 0.9 else np.array([0, 1.0, 0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def place(tris: np.ndarray, rotation: np.ndarray, translation) -> np.ndarray:
    """Triangles moved by a rotation and a translation."""
    return tris @ np.asarray(rotation).T + np.asarray(translation, dtype=float)


def shape_triangles(shape) -> np.ndarray:
    """Triangles of a dartpy Shape in its own frame."""
    kind = shape.getType()
    if kind == "BoxShape":
        return box(shape.getSize())
    if kind == "SphereShape":
        return sphere(shape.getRadius())
    if kind == "CylinderShape":
        return cylinder(shape.getRadius(), shape.getHeight())
    if kind == "CapsuleShape":
        return capsule(shape.getRadius(), shape.getHeight())
    if kind == "EllipsoidShape":
        return sphere(1.0) * (0.5 * np.asarray(shape.getDiameters()))
    raise UnsupportedModelError(f"cannot draw a {kind}; drawable shapes: BoxShape, SphereShape, "
                                f"CylinderShape, CapsuleShape, EllipsoidShape")


def robot_triangles(robot, q) -> list[tuple[str, np.ndarray]]:
    """(body name, world triangles) for every visual shape of the robot at configuration q."""
    q = robot.check_configuration(q)
    robot.skeleton.setPositions(q)
    out = []
    for name in robot.body_names:
        for node in robot.skeleton.getBodyNode(name).getShapeNodes():
            if not node.hasVisualAspect():
                continue
            t = node.getWorldTransform().matrix()
            out.append((name, place(shape_triangles(node.getShape()), t[:3, :3], t[:3, 3])))
    return out


def body_triangles(robot, body: str, pose: np.ndarray) -> np.ndarray:
    """Triangles of one body's visual shapes with the body frame at world ``pose`` (4, 4):
    to draw a ghost of a hand at a target orientation, say."""
    tris = [t for name, t in local_visuals(robot) if name == body]
    if not tris:
        robot.body(body)  # raises UnknownNameError for a bad name
        return np.zeros((0, 3, 3))
    return place(np.concatenate(tris), pose[:3, :3], pose[:3, 3])


def local_visuals(robot) -> list[tuple[str, np.ndarray]]:
    """(body name, triangles in the body frame) for every visual shape: for viewers that move
    whole bodies (meshcat)."""
    out = []
    for name in robot.body_names:
        for node in robot.skeleton.getBodyNode(name).getShapeNodes():
            if node.hasVisualAspect():
                t = node.getRelativeTransform().matrix()
                out.append((name, place(shape_triangles(node.getShape()), t[:3, :3], t[:3, 3])))
    return out
