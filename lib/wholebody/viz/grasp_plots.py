"""Plots of hanging and landing plans: the contact pattern a complementarity solve chose, and
the grasp wrenches against their bounds in each bar's frame."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .plan_plots import save_figure  # noqa: E402


def contact_pattern(report, t, path: str | Path, title: str = "") -> Path:
    """The knots each unscheduled point ended in contact (a :class:`~wholebody.trajopt.
    complementarity.ContactReport`): a gait diagram the solver drew (filled: gap <= 1 mm),
    and beside it each point's normal force [m g] over the same knots."""
    names = list(report.knots)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 0.45 * len(names) + 1.6))
    for row, name in enumerate(names):
        ks = report.knots[name]
        for k in ks:
            touch = k in report.contact[name]
            color = "tab:green" if touch else "0.9"
            ax.add_patch(plt.Rectangle((k - 0.45, row - 0.35), 0.9, 0.7, color=color))
        bx.plot(t[ks], report.force[name], marker="o", ms=3, label=name)
    ax.set_yticks(range(len(names)), names)
    ax.set_ylim(-0.6, len(names) - 0.4)
    every = np.unique(np.concatenate(list(report.knots.values())))
    ax.set_xlim(every[0] - 0.6, every[-1] + 0.6)
    ax.set_xticks(every, [str(k + 1) for k in every])
    ax.set_xlabel("knot (1-based); green: in contact (gap <= 1 mm), grey: in the air")
    ax.invert_yaxis()
    ax.set_title(title or "contact chosen by the solver")
    bx.set_xlabel("t [s]")
    bx.set_ylabel("normal force [m g]")
    bx.legend(fontsize=7, ncol=2)
    bx.grid(alpha=0.3)
    return save_figure(fig, path)


def grasp_wrenches(pieces, path: str | Path, mg: float, title: str = "") -> Path:
    """Each hand's grasp force |F| and its torque about the bar's axis and the two
    perpendiculars (bar frame), against the bounds of the bar's GraspWrench, at the knots where
    it holds a bar; ``pieces``: [(label, trajectory)], one column each."""

    fig, axes = plt.subplots(2, len(pieces), figsize=(5.5 * len(pieces), 6.0), squeeze=False)
    for col, (label, traj) in enumerate(pieces):
        fa, ta = axes[0, col], axes[1, col]
        bound_f = bound_t = None
        for hand, row in traj.surfaces.items():
            ks = [k for k, s in enumerate(row) if s is not None and s.takes_torque and traj.stance[hand][k]]
            if not ks:
                continue
            bar = row[ks[0]]
            frame, bounds = bar.torque_box()
            f = np.linalg.norm(traj.forces[hand][ks], axis=1) / mg
            tau = traj.torques.get(hand, np.zeros((traj.num_knots, 3)))[ks] @ frame.T / mg
            fa.plot(traj.t[ks], f, marker="o", ms=3, label=hand)
            for axis, name, style in ((0, "about the bar", "-"), (1, "perpendicular 1", "--"),
                                      (2, "perpendicular 2", ":")):
                ta.plot(traj.t[ks], tau[:, axis], ls=style, label=f"{hand} {name}")
            bound_f, bound_t = bar.force_cone()[1][0] / mg, bounds / mg
        if bound_f is not None:
            fa.axhline(bound_f, color="k", lw=1, ls="--", label="force bound")
            for b, style in ((bound_t[0], "-"), (bound_t[1], ":")):
                for sign in (1, -1):
                    ta.axhline(sign * b, color="k", lw=0.8, ls=style)
        fa.set_title(f"{label}: grasp force")
        fa.set_ylabel("|F| [m g]")
        ta.set_title(f"{label}: grasp torque, bar frame (black: bounds)")
        ta.set_ylabel("torque [m g x 1 m]")
        ta.set_xlabel("t [s]")
        for a in (fa, ta):
            a.grid(alpha=0.3)
            a.legend(fontsize=6)
    if title:
        fig.suptitle(title)
    return save_figure(fig, path)


__all__ = ["contact_pattern", "grasp_wrenches"]
