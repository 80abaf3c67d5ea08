"""Plots of a planned trajectory (any robot): the gait diagram, COM height, contact forces,
centroidal momentum, the solver's iteration history, and snapshot strips of chosen knots."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .. import kinematics as K  # noqa: E402
from .snapshot import Camera, Snapshot  # noqa: E402


def plot_plan(traj, stance: dict[str, np.ndarray], history: list[dict], path: str | Path, mass: float,
              title: str = "") -> Path:
    """Six panels: gait diagram (stance knots per contact point), COM height, vertical contact
    forces / (m g), centroidal momentum, and the solver's cost and violation per iteration."""
    fig, ax = plt.subplots(3, 2, figsize=(11, 8.5))
    t = traj.t
    names = list(stance)
    for j, name in enumerate(names):
        on = np.asarray(stance[name], bool)
        for k in np.flatnonzero(on):
            width = t[k + 1] - t[k] if k + 1 < len(t) else 0.004    # the last knot: a thin bar
            ax[0, 0].barh(j, width, left=t[k], color="tab:blue", height=0.6)
    ax[0, 0].set_yticks(range(len(names)), names)
    ax[0, 0].set_xlabel("t [s]")
    ax[0, 0].set_title("gait diagram (stance)")
    ax[0, 1].plot(t, traj.r[:, 2], "o-", ms=3)
    ax[0, 1].set_xlabel("t [s]")
    ax[0, 1].set_ylabel("COM height [m]")
    mg = mass * 9.81
    for name, f in traj.forces.items():
        ax[1, 0].plot(t, f[:, 2] / mg, "o-", ms=3, label=name)
    ax[1, 0].set_ylabel("vertical force / (m g)")
    ax[1, 0].set_xlabel("t [s]")
    ax[1, 0].legend(fontsize=7)
    for i, label in enumerate(["k_x", "k_y", "k_z"]):
        ax[1, 1].plot(t, traj.H[:, i], label=label)
    for i, label in enumerate(["l_x", "l_y", "l_z"]):
        ax[1, 1].plot(t, traj.H[:, 3 + i], "--", label=label)
    ax[1, 1].set_ylabel("centroidal momentum [kg m^2/s, kg m/s]")
    ax[1, 1].set_xlabel("t [s]")
    ax[1, 1].legend(fontsize=7, ncol=2)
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
    return _save(fig, path)


def snapshot_strip(robot, traj, knots, labels, path: str | Path, camera: Camera | None = None,
                   ground=(0.5, 0.35), radius: float = 0.22, force_scale: float = 0.15,
                   azim: float = -80.0, elev: float = 8.0) -> Path:
    """One offscreen snapshot per knot side by side, each centred on the robot's COM (view
    half-width ``radius`` [m], seen from ``azim``, ``elev`` [deg]) unless one ``camera`` is
    given, with the contact forces drawn as arrows (1 m g drawn as ``force_scale`` metres)."""
    mg = robot.mass * 9.81
    points = {p.name: p for p in robot.all_contact_points()}
    tiles = []
    for k in knots:
        c = traj.r[k]
        cam = camera or Camera(azim=azim, elev=elev, target=(c[0], c[1], 0.45 * c[2]), radius=radius)
        snap = Snapshot(size=(420, 340), camera=cam)
        snap.add_ground(center=(c[0], c[1]), size=ground)
        snap.add_robot(robot, traj.q[k])
        for name, f in traj.forces.items():
            if np.linalg.norm(f[k]) > 1e-3 * mg:
                p = K.contact_positions(robot, traj.q[k], [points[name]])[0]
                snap.add_arrow(p, force_scale * f[k] / mg, color="tab:red", radius=0.004)
        tiles.append(snap.figure())
    fig, ax = plt.subplots(1, len(tiles), figsize=(3.6 * len(tiles), 3.3))
    for a, tile, label in zip(np.atleast_1d(ax), tiles, labels, strict=True):
        tile.canvas.draw()
        a.imshow(np.asarray(tile.canvas.buffer_rgba()))
        a.set_title(label, fontsize=10)
        a.axis("off")
        plt.close(tile)
    return _save(fig, path)


def _save(fig, path: str | Path) -> Path:
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
