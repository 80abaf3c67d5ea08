"""Plots of replays (:mod:`wholebody.replay`): the simulated base's distance from its plan,
and the joint torques against their effort limits."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .plan_plots import plt, save_figure

CONTROLLER_STYLE = {"qp": dict(ls="-", lw=2.0), "pd": dict(ls="--", lw=1.4)}


def replay_errors_figure(replays: dict[str, list]):
    """Base position [cm] and orientation [deg] errors against time, one column per motion
    (``replays``: name -> ReplayResults, e.g. one per controller); a cross marks where a run
    stopped (it fell), dotted lines mark the ends of the cycles."""
    fig, axes = plt.subplots(2, len(replays), figsize=(3.6 * len(replays), 5.2), squeeze=False,
                             sharex="col")
    for col, (name, runs) in enumerate(replays.items()):
        top, bottom = axes[0, col], axes[1, col]
        for run in runs:
            style = CONTROLLER_STYLE.get(run.controller, {})
            for ax, values in ((top, 100 * run.base_position_error), (bottom, run.base_orientation_error)):
                line, = ax.plot(run.t, values, label=run.controller, **style)
                if run.stopped:
                    ax.plot(run.t[-1], values[-1], "x", ms=9, mew=2, color=line.get_color())
        period, end = runs[0].period, max(run.t[-1] for run in runs)
        for ax in (top, bottom):
            for i in range(1, int(end / period + 1e-6) + 1 if period > 0 else 0):
                ax.axvline(i * period, color="0.7", ls=":", lw=1)
            ax.grid(alpha=0.3)
        top.set_title(name.replace("_", " "))
        bottom.set_xlabel("time [s]")
        if col == 0:
            top.set_ylabel("base position error [cm]")
            bottom.set_ylabel("base orientation error [deg]")
            top.legend(loc="upper left", fontsize=8)
    fig.suptitle("replayed in DART: distance from the plan (x: the robot fell, the run stopped)")
    fig.tight_layout()
    return fig


def plot_replay_errors(replays: dict[str, list], path: str | Path) -> Path:
    """:func:`replay_errors_figure` saved as a PNG at ``path``."""
    return save_figure(replay_errors_figure(replays), path)


def torque_figure(run, joints: list[str] | None = None):
    """Joint torques of a replay against time; each joint's effort limit as a dashed line
    where the model has one (the title says when it has none)."""
    joints = joints or run.joint_names
    fig, ax = plt.subplots(figsize=(9.0, 3.4))
    for name in joints:
        j = run.joint_names.index(name)
        line, = ax.plot(run.t, run.torques[:, j], lw=1.2, label=name)
        if np.isfinite(run.effort_limits[j]):
            for sign in (1, -1):
                ax.axhline(sign * run.effort_limits[j], color=line.get_color(), ls="--", lw=0.8)
    limited = np.isfinite(run.effort_limits).any()
    ax.set_title(f"joint torques, {run.controller} controller"
                 + ("" if limited else " (the model has no effort limits)"))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("torque [N m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    return fig
