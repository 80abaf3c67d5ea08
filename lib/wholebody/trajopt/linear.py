"""A transcription's linear rows, ``lower <= sum coef_i x[idx_i] <= upper``, in named sets that
a handle reads, removes or relaxes; kept exact in the convex subproblem."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .errors import TranscriptionError


class LinearRows:
    """The linear rows of a problem of ``n`` variables, in the order they were added."""

    def __init__(self, n: int):
        self.n = n
        self._rows: list[tuple[np.ndarray, np.ndarray, float, float, str]] = []
        self._matrix = None       # (A, lower, upper), built once

    def add(self, idx, coef, lower: float, upper: float, name: str = "linear constraints") -> LinearSetHandle:
        """The row lower <= sum coef_i x[idx_i] <= upper, in the set ``name``; its set's handle."""
        idx, coef = np.asarray(idx, int).ravel(), np.asarray(coef, float).ravel()
        if idx.shape != coef.shape or idx.size == 0 or idx.min() < 0 or idx.max() >= self.n:
            raise TranscriptionError(f"linear row of {name!r}: needs as many coefficients as columns, "
                                     f"columns in 0..{self.n - 1}; got {idx.size} columns, {coef.size} "
                                     f"coefficients")
        if np.isnan(lower) or np.isnan(upper) or lower > upper or not np.all(np.isfinite(coef)):
            raise TranscriptionError(f"linear row of {name!r}: needs finite coefficients and lower <= "
                                     f"upper, got [{lower}, {upper}]")
        self._matrix = None
        self._rows.append((idx, coef, float(lower), float(upper), str(name)))
        return LinearSetHandle(self, str(name))

    def names(self) -> list[str]:
        return list(dict.fromkeys(r[4] for r in self._rows))

    def handle(self, name: str) -> LinearSetHandle:
        """The handle of the rows named ``name``."""
        names = self.names()
        if name not in names:
            raise TranscriptionError(f"no linear set {name!r}; linear sets: {names}")
        return LinearSetHandle(self, name)

    def constraints(self):
        """(A sparse (rows, n), lower, upper) of every row."""
        if self._matrix is not None:
            return self._matrix
        rows, cols, vals = [], [], []
        for i, (idx, coef, *_) in enumerate(self._rows):
            rows += [i] * idx.size
            cols += list(idx)
            vals += list(coef)
        a = sp.csr_matrix((vals, (rows, cols)), shape=(len(self._rows), self.n))
        self._matrix = (a, np.array([r[2] for r in self._rows]), np.array([r[3] for r in self._rows]))
        return self._matrix

    def kinds(self):
        """(A, lower, upper) of :meth:`constraints`, and masks of its rows: the equalities, and of
        the others those with a finite lower and with a finite upper bound."""
        a, lo, hi = self.constraints()
        eq = lo == hi
        return a, lo, hi, eq, np.isfinite(lo) & ~eq, np.isfinite(hi) & ~eq

    def excess(self, x) -> np.ndarray:
        """How far each row is outside its bounds at x (0 where it holds)."""
        a, lo, hi = self.constraints()
        ax = a @ x
        return np.maximum(0, np.maximum(lo - ax, ax - hi))

    def violation(self, x) -> dict[str, float]:
        """{set name: its largest excess at x}."""
        excess = self.excess(x)
        names = np.array([r[4] for r in self._rows])
        return {name: float(excess[names == name].max()) for name in self.names()}

    def numbers(self, name: str) -> np.ndarray:
        """The row numbers of the set ``name``."""
        return np.flatnonzero([r[4] == name for r in self._rows])

    def remove(self, name: str) -> None:
        self._rows = [r for r in self._rows if r[4] != name]
        self._matrix = None

    def relax(self, name: str, tolerance: float) -> None:
        """Widen the bounds of every row of ``name`` by ``tolerance``."""
        if not (np.isfinite(tolerance) and tolerance >= 0):
            raise TranscriptionError(f"a set is relaxed by a finite tolerance >= 0, got {tolerance}")
        self._rows = [(i, c, lo - tolerance, hi + tolerance, nm) if nm == name else (i, c, lo, hi, nm)
                      for i, c, lo, hi, nm in self._rows]
        self._matrix = None


class LinearSetHandle:
    """The linear rows that share a name: read their violation, remove them, or relax their
    bounds."""

    def __init__(self, rows: LinearRows, name: str):
        self._linear, self.name = rows, name

    def rows(self, x) -> np.ndarray:
        """sum coef x of each of its rows at x."""
        return self._linear.constraints()[0][self._linear.numbers(self.name)] @ x

    def violation(self, x) -> float:
        """The largest excess of its rows over their bounds at x (0 when they hold)."""
        return float(self._linear.excess(x)[self._linear.numbers(self.name)].max(initial=0.0))

    def remove(self) -> None:
        self._linear.remove(self.name)

    def relax(self, tolerance: float) -> None:
        """Widen every row's bounds by ``tolerance``."""
        self._linear.relax(self.name, tolerance)


__all__ = ["LinearRows", "LinearSetHandle"]
