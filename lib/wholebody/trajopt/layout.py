"""Named blocks of decision variables, per knot or per interval (TOWR/ifopt style)."""

from __future__ import annotations

import numpy as np


def knot_rows(knots, rows: int) -> np.ndarray | None:
    """``knots`` (an int or a sequence) as an integer index array into 0..rows-1, or None when
    they are not such indices (empty, not integers, out of range)."""
    ks = np.atleast_1d(np.asarray(knots))
    if ks.size == 0 or ks.dtype.kind not in "iu" or ks.min() < 0 or ks.max() >= rows:
        return None
    return ks


class Layout:
    """Decision variables as named blocks. ``add(name, rows, width)`` reserves a (rows, width)
    block; ``idx[name]`` is its index array of the same shape into the stacked vector x."""

    def __init__(self):
        self.idx: dict[str, np.ndarray] = {}
        self.size = 0

    def add(self, name: str, rows: int, width: int) -> np.ndarray:
        if name in self.idx:
            raise ValueError(f"variable block {name!r} exists already")
        block = np.arange(self.size, self.size + rows * width).reshape(rows, width)
        self.idx[name] = block
        self.size += rows * width
        return block

    def get(self, x: np.ndarray, name: str) -> np.ndarray:
        return x[self.idx[name]]

    def set(self, x: np.ndarray, name: str, value) -> None:
        x[self.idx[name]] = value

    def names(self) -> list[str]:
        return list(self.idx)
