"""One picture of a whole motion, as the paper draws its humanoid figures: the robot at chosen
knots drawn over one another along its path (earlier postures lighter), the contact forces at
those knots as arrows, the COM's path, and the world (bars, rungs, walls) in frame."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .. import kinematics as K  # noqa: E402
from ..errors import WholeBodyError  # noqa: E402
from .geometry import robot_triangles  # noqa: E402
from .plan_plots import crop_together, save_figure  # noqa: E402
from .snapshot import ROBOT_COLOR, Camera, Snapshot  # noqa: E402

EARLY_COLOR = (0.80, 0.85, 0.92)      # the first posture's colour; the last is ROBOT_COLOR


def strobe(robot, traj, knots, path: str | Path, azim: float = -90.0, elev: float = 8.0, world=(),
           ground: bool = True, force_scale: float | None = None, alpha: float = 0.6,
           size=(1800, 1100), title: str = "", margin: float = 0.08) -> Path:
    """Draw ``traj``'s postures at ``knots`` in one view from ``azim``, ``elev`` [deg]
    (orthographic), cropped to what is drawn, and save it as a PNG at ``path``.

    The postures go from EARLY_COLOR to ROBOT_COLOR in time, the first and the last solid and
    the others with ``alpha``; every contact force at a drawn knot is a red arrow (1 m g drawn
    as ``force_scale`` metres, by default a third of the standing COM height); the COM's path
    over every knot is a row of dots; ``world`` shapes are drawn, and with ``ground`` a patch of
    flat ground at the trajectory's terrain height under the whole motion."""
    knots = [int(k) for k in knots]
    if not knots or min(knots) < 0 or max(knots) >= traj.num_knots:
        raise WholeBodyError(f"knots must be 0..{traj.num_knots - 1} of the trajectory, got {knots}")
    lo, hi = _motion_box(robot, traj, knots, world)
    centre = 0.5 * (lo + hi)
    radius = 0.5 * float(np.max(hi - lo)) + margin
    snap = Snapshot(size=size, camera=Camera(azim=azim, elev=elev, target=tuple(centre), radius=radius,
                                             focal_length=None))
    if ground:
        snap.add_ground(center=(centre[0], centre[1]), height=traj.terrain_height, tiles=60,
                        size=(hi[0] - lo[0] + 2 * margin, hi[1] - lo[1] + 2 * margin))
    snap.add_world(world, alpha=0.7)
    scale = force_scale if force_scale is not None else float(K.com(robot, robot.nominal_posture())[2]) / 3
    mg = robot.mass * 9.81
    points = {p.name: p for p in robot.all_contact_points()}
    for i, k in enumerate(knots):
        share = i / max(len(knots) - 1, 1)
        color = tuple((1 - share) * np.array(EARLY_COLOR) + share * np.array(ROBOT_COLOR))
        solid = i in (0, len(knots) - 1)
        snap.add_robot(robot, traj.q[k], color=color, alpha=1.0 if solid else alpha)
        for name, f in traj.forces.items():
            if name in points and np.linalg.norm(f[k]) > 1e-3 * mg:
                p = K.contact_positions(robot, traj.q[k], [points[name]])[0]
                snap.add_arrow(p, scale * f[k] / mg, color="tab:red", radius=0.05 * scale)
    snap.add_points(traj.r, color="tab:orange", radius=0.012)
    fig = snap.figure()
    fig.canvas.draw()
    image = crop_together([np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()], pad=10)[0]
    plt.close(fig)
    height, width = image.shape[:2]
    out = plt.figure(figsize=(width / 110, height / 110 + (0.3 if title else 0.0)))
    ax = out.add_axes([0, 0, 1, height / (height + (33 if title else 0))])
    ax.imshow(image)
    ax.axis("off")
    if title:
        out.suptitle(title, fontsize=11)
    return save_figure(out, path)


def _motion_box(robot, traj, knots, world) -> tuple[np.ndarray, np.ndarray]:
    """World bounding box of the drawn postures and the world shapes."""
    pts = [tris.reshape(-1, 3) for k in knots for _, tris in robot_triangles(robot, traj.q[k])]
    for shape in world:
        if shape.name != "ground":
            pts.append(np.array(shape.aabb()))
    pts = np.concatenate(pts)
    return pts.min(axis=0), pts.max(axis=0)


__all__ = ["strobe", "EARLY_COLOR"]
