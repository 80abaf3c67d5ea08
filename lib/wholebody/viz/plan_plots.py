"""Plots of a planned trajectory (any robot): the gait diagram, COM height, contact forces,
centroidal momentum, the solver's iteration history, and snapshot strips of chosen knots."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .. import kinematics as K  # noqa: E402
from .geometry import robot_triangles
from .snapshot import Camera, Snapshot  # noqa: E402

# Line styles that keep coinciding curves apart (the bound's left and right feet carry the
# same force): each contact point gets its own dash pattern, marker and width.
STYLES = [dict(ls="-", marker="o", lw=2.6), dict(ls="--", marker="s", lw=1.8),
          dict(ls=":", marker="^", lw=2.2), dict(ls="-.", marker="D", lw=1.2)]


def _style(i: int) -> dict:
    return {**STYLES[i % len(STYLES)], "ms": 3.5 if i % len(STYLES) else 4.5}


def plot_plan(traj, stance: dict[str, np.ndarray], history: list[dict], path: str | Path, mass: float,
              title: str = "", airborne=None) -> Path:
    """:func:`plan_figure` saved as a PNG at ``path``."""
    return save_figure(plan_figure(traj, stance, history, mass, title, airborne), path)


def plan_figure(traj, stance: dict[str, np.ndarray], history: list[dict], mass: float, title: str = "",
                airborne=None):
    """Six panels: gait diagram (stance knots per contact point, flight shaded), COM height,
    vertical contact forces / (m g), centroidal momentum (the four time plots share one time
    axis spanning the whole motion), and the solver's cost and violation per iteration.
    ``airborne``: (N,) flags of the knots with every contact point off the ground."""
    fig, ax = plt.subplots(3, 2, figsize=(11, 8.5))
    t = traj.t
    times = [ax[0, 0], ax[0, 1], ax[1, 0], ax[1, 1]]
    for a in times[1:]:
        a.sharex(ax[0, 0])
    _gait_diagram(ax[0, 0], t, stance, airborne)
    ax[0, 1].plot(t, traj.r[:, 2], "o-", ms=3)
    ax[0, 1].set_ylabel("COM height [m]")
    mg = mass * 9.81
    for i, (name, f) in enumerate(traj.forces.items()):
        ax[1, 0].plot(t, f[:, 2] / mg, label=name, **_style(i))
    ax[1, 0].set_ylabel("vertical force / (m g)")
    ax[1, 0].legend(fontsize=7)
    for i, label in enumerate(["k_x", "k_y", "k_z"]):
        ax[1, 1].plot(t, traj.H[:, i], label=label)
    for i, label in enumerate(["l_x", "l_y", "l_z"]):
        ax[1, 1].plot(t, traj.H[:, 3 + i], "--", label=label)
    ax[1, 1].set_ylabel("centroidal momentum [kg m^2/s, kg m/s]")
    ax[1, 1].legend(fontsize=7, ncol=2)
    for a in times:
        a.set_xlabel("t [s]")
    ax[0, 0].set_xlim(t[0], t[-1])
    its = [h["iteration"] for h in history]
    ax[2, 0].plot(its, [h["cost"] for h in history])
    ax[2, 0].set_xlabel("iteration")
    ax[2, 0].set_ylabel("cost")
    ax[2, 1].semilogy(its, [max(h["violation"], 1e-16) for h in history], label="max violation")
    if history and "trust_radius" in history[0]:
        ax[2, 1].semilogy(its, [h["trust_radius"] for h in history], label="trust radius")
    ax[2, 1].axhline(1e-6, color="k", lw=0.8, ls=":", label="tolerance 1e-6")
    ax[2, 1].set_xlabel("iteration")
    ax[2, 1].legend(fontsize=7)
    if title:
        fig.suptitle(title)
    return fig


def _gait_diagram(ax, t, stance, airborne):
    """Stance bars per contact point over the whole motion; flight intervals shaded."""
    names = list(stance)
    for j, name in enumerate(names):
        on = np.asarray(stance[name], bool)
        for k in np.flatnonzero(on):
            width = t[k + 1] - t[k] if k + 1 < len(t) else 0.004 * (t[-1] - t[0])  # the last knot: a thin bar
            ax.barh(j, width, left=t[k], color="tab:blue", height=0.6)
    if airborne is not None:
        flags = np.asarray(airborne, bool)
        flight = np.flatnonzero(flags[:-1] & flags[1:])       # steps with every point in the air
        for i, k in enumerate(flight):
            ax.axvspan(t[k], t[k + 1], color="tab:orange", alpha=0.25, lw=0, label=None if i else "flight")
        if flight.size:
            ax.legend(fontsize=7, loc="upper right")
    ax.set_yticks(range(len(names)), names)
    ax.set_ylim(-0.6, len(names) - 0.4)
    ax.set_title("gait diagram (stance)")


def snapshot_strip(robot, traj, knots, labels, path: str | Path, camera: Camera | None = None,
                   force_scale: float | None = None, azim: float = -80.0, elev: float = 8.0,
                   stance: dict | None = None, margin: float = 0.03, world=(), ground: bool = True) -> Path:
    """One offscreen snapshot per knot side by side, all at one scale, each centred on the
    robot at that knot (seen from ``azim``, ``elev`` [deg]) unless one ``camera`` is given,
    cropped to what is drawn. Contact forces are drawn as arrows (1 m g drawn as
    ``force_scale`` metres, by default the robot's standing COM height), and the contact
    points in stance at each knot (``stance``, default the trajectory's) as green balls;
    ``world`` shapes (walls, a beam: :meth:`~.snapshot.Snapshot.add_world`) in every tile;
    ``ground``: a patch of flat ground at the trajectory's terrain height under the robot
    (off where the world shapes are the only support, as on the monkey bars)."""
    mg = robot.mass * 9.81
    points = {p.name: p for p in robot.all_contact_points()}
    stance = traj.stance if stance is None else stance
    scale = force_scale if force_scale is not None else float(K.com(robot, robot.nominal_posture())[2])
    boxes = [_robot_box(robot, traj.q[k]) for k in knots]
    radius = 0.5 * max(float(np.max(hi - lo)) for lo, hi in boxes) + margin
    tiles = []
    for k, (lo, hi) in zip(knots, boxes, strict=True):
        centre = 0.5 * (lo + hi)
        if ground:                  # the ground patch in the picture too
            centre[2] = 0.5 * (hi[2] + traj.terrain_height)
        cam = camera or Camera(azim=azim, elev=elev, target=tuple(centre), radius=radius)
        snap = Snapshot(size=(420, 340), camera=cam)
        if ground:
            snap.add_ground(center=(centre[0], centre[1]),
                            size=(hi[0] - lo[0] + 2 * margin, hi[1] - lo[1] + 2 * margin),
                            height=traj.terrain_height)
        snap.add_robot(robot, traj.q[k])
        snap.add_world(world, alpha=0.5)
        for name, f in traj.forces.items():
            p = K.contact_positions(robot, traj.q[k], [points[name]])[0]
            if name in stance and stance[name][k]:
                snap.add_sphere(p, 1.5 * max(points[name].radius, 0.01 * radius), color="tab:green")
            if np.linalg.norm(f[k]) > 1e-3 * mg:
                snap.add_arrow(p, scale * f[k] / mg, color="tab:red", radius=0.04 * scale)
        tile = snap.figure()
        tile.canvas.draw()
        tiles.append(np.asarray(tile.canvas.buffer_rgba())[..., :3].copy())
        plt.close(tile)
    tiles = crop_together(tiles)
    height, width = tiles[0].shape[:2]
    fig, ax = plt.subplots(1, len(tiles), figsize=(len(tiles) * 3.6, 3.6 * height / width + 0.35))
    for a, tile, label in zip(np.atleast_1d(ax), tiles, labels, strict=True):
        a.imshow(tile)
        a.set_title(label, fontsize=9)
        a.axis("off")
    return save_figure(fig, path)


def _robot_box(robot, q) -> tuple[np.ndarray, np.ndarray]:
    """World bounding box (lower, upper) of the robot's visual shapes at q."""

    pts = np.concatenate([tris.reshape(-1, 3) for _, tris in robot_triangles(robot, q)])
    return pts.min(axis=0), pts.max(axis=0)


def crop_together(tiles: list[np.ndarray], pad: int = 6) -> list[np.ndarray]:
    """The tiles cut to the smallest common box holding everything drawn (non-white) in any."""
    drawn = np.any([np.any(tile < 250, axis=2) for tile in tiles], axis=0)
    rows, cols = np.flatnonzero(drawn.any(axis=1)), np.flatnonzero(drawn.any(axis=0))
    if rows.size == 0:
        return tiles
    r0, r1 = max(rows[0] - pad, 0), min(rows[-1] + pad + 1, drawn.shape[0])
    c0, c1 = max(cols[0] - pad, 0), min(cols[-1] + pad + 1, drawn.shape[1])
    return [tile[r0:r1, c0:c1] for tile in tiles]


def save_figure(fig, path: str | Path) -> Path:
    """Save a matplotlib figure as a PNG (110 dpi), making its folder, and close it."""
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
