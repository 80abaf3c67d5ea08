"""Bounds on a transcription's variables, set block by block: lower <= x[block][k, i] <= upper."""

from __future__ import annotations

import numpy as np

from .errors import TranscriptionError
from .layout import Layout, knot_rows

# what may name a column of a block besides its number
_NAMED_BY = {"q": " or DOF names", "v": " or DOF names", "F": " or contact point names",
             "tau": " or torque point names"}


class VariableBounds:
    """``lower`` and ``upper`` (n,) of the variables of ``layout``; ``names`` maps a block to
    {name: its columns} (DOF names of q and v, point names of F and tau)."""

    def __init__(self, layout: Layout, names: dict[str, dict[str, list[int]]]):
        self.layout, self.names = layout, names
        self.lower = np.full(layout.size, -np.inf)
        self.upper = np.full(layout.size, np.inf)

    def set(self, block: str, knots, index=None, lower=None, upper=None) -> None:
        """``lower <= x[block][k, index] <= upper`` at every knot k of ``knots`` (an int, a
        sequence, a range or ``"all"``), for the columns ``index`` (an int, a sequence of
        numbers or names, or None for all). A bound left None keeps its present value; the new
        bound replaces the old one."""
        idx = self.layout.idx
        if block not in idx:
            raise TranscriptionError(f"unknown variable block {block!r}; blocks: {sorted(idx)}")
        rows, width = idx[block].shape
        ks = self._knots(block, knots, rows)
        cols = self._columns(block, index, width)
        sel = idx[block][np.ix_(ks, cols)]
        for name, value in (("lower", lower), ("upper", upper)):
            if value is not None and np.any(np.isnan(np.asarray(value, float))):
                raise TranscriptionError(f"{name} bound on block {block!r} is NaN")
        new_lo = self.lower[sel] if lower is None else np.broadcast_to(np.asarray(lower, float), sel.shape)
        new_hi = self.upper[sel] if upper is None else np.broadcast_to(np.asarray(upper, float), sel.shape)
        if np.any(new_lo > new_hi):
            raise TranscriptionError(f"bound on block {block!r}: lower > upper at some entries")
        self.lower[sel], self.upper[sel] = new_lo, new_hi

    @staticmethod
    def _knots(block, knots, rows) -> np.ndarray:
        if isinstance(knots, str):
            if knots != "all":
                raise TranscriptionError(f"knots must be knot indices or 'all', got {knots!r}")
            return np.arange(rows)
        ks = knot_rows(knots, rows)
        if ks is None:
            raise TranscriptionError(f"knots {np.atleast_1d(knots).tolist()} of block {block!r} must be "
                                     f"integers in 0..{rows - 1}")
        return ks

    def _columns(self, block, index, width) -> np.ndarray:
        """Column numbers of ``index``: numbers, or names of the block's columns."""
        if index is None:
            return np.arange(width)
        names = self.names.get(block, {})
        given = np.atleast_1d(index).tolist()
        cols = []
        for i in given:
            named = names.get(i, []) if isinstance(i, str) else [i]
            cols += named
            if not named or not all(isinstance(c, int) and not isinstance(c, bool) and 0 <= c < width
                                    for c in named):
                raise TranscriptionError(f"index {given} of block {block!r} must be column numbers in "
                                         f"0..{width - 1}" + _NAMED_BY.get(block, ""))
        return np.asarray(cols, int)

    def excess(self, x) -> float:
        """The largest amount by which x is outside its bounds (0 inside)."""
        return float(np.maximum(0, np.maximum(self.lower - x, x - self.upper)).max())


def standard_bounds(bounds: VariableBounds, robot, contacts, h_min: float, h_max: float, torque_limit,
                    mg: float) -> None:
    """Joint limits, time-step bounds, no force (or torque) where none may act (out of stance,
    and at a stance knot whose interval begins off the surface: ``contacts.carrying``), torque
    limits."""
    idx = bounds.layout.idx
    bounds.lower[idx["q"]] = robot.position_lower
    bounds.upper[idx["q"]] = robot.position_upper
    bounds.lower[idx["h"]] = h_min
    bounds.upper[idx["h"]] = h_max
    for j in range(contacts.P):
        off = ~(contacts.carrying[j] | contacts.may_touch[j])
        cols = idx["F"][:, 3 * j:3 * j + 3][off]
        bounds.lower[cols] = 0.0
        bounds.upper[cols] = 0.0
    for i, j in enumerate(contacts.torque_points):
        cols = idx["tau"][:, 3 * i:3 * i + 3]
        declared = j in contacts.declared_torque
        if declared and torque_limit is not None:
            bounds.lower[cols], bounds.upper[cols] = -torque_limit / mg, torque_limit / mg
        free = contacts.carrying[j] & (contacts.grasping[j] | declared)
        bounds.lower[cols[~free]] = bounds.upper[cols[~free]] = 0.0


def add_velocity_limits(problem, knots="all") -> None:
    """Every joint with a finite velocity limit in the model of ``problem`` (a transcription)
    within it at ``knots`` (as its ``add_bound``), the floating base left free."""
    robot = problem.robot
    limits = robot.velocity_limits
    joints = [i for i in range(robot.base_dofs, robot.nv) if np.isfinite(limits[i])]
    problem.add_bound("v", knots, joints, -limits[joints], limits[joints])


__all__ = ["VariableBounds", "add_velocity_limits", "standard_bounds"]

