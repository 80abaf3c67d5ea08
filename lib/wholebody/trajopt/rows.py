"""Assembling a transcription's nonlinear rows, one named set after another.

A set's rows come as values (R, r): R instances (its knots, or its knot intervals) of r rows
each. Its Jacobian comes as blocks (column indices, matrix). Either the columns are (R, c)
with a dense matrix (R, r, c), or the columns are (R, r) with a diagonal, that is anything
that broadcasts to (R, r). The sparsity pattern is the same for every x. So the first call
records the rows, the columns, which rows are inequalities, and the set of each row; later
calls append only values and Jacobian entries.

Rows are owned by the set being evaluated (:meth:`RowAssembler.begin`), which may be relaxed
by a band b: an equality c = 0 becomes the two inequalities c + b >= 0 and b - c >= 0, an
inequality c >= 0 becomes c + b >= 0.
"""

from __future__ import annotations

import numpy as np


class RowAssembler:
    """The rows of one evaluation. ``jacobian``: build the Jacobian entries too; ``known``:
    the pattern is known already (only values and entries are appended)."""

    def __init__(self, jacobian: bool, known: bool):
        self.jacobian, self.known = jacobian, known
        self.vals, self.rows, self.cols, self.data, self.ineq, self.sets = [], [], [], [], [], []
        self.count = 0
        self.owners, self.owner, self.band = [], -1, 0.0

    def begin(self, owner: int, band: float = 0.0) -> None:
        """The rows that follow belong to set number ``owner``, relaxed by ``band``."""
        self.owner, self.band = owner, float(band)

    def block(self, name: str, values, jac=None, inequality: bool = False) -> None:
        """Append the rows of the set ``name`` (values c = 0, or c >= 0 with ``inequality``);
        ``jac()`` returns its Jacobian blocks (module docstring), called only when needed."""
        values = np.asarray(values, float)
        if values.size == 0:
            return
        if self.band > 0:
            if not inequality:
                self._append(name, values + self.band, jac, True)
                self._append(name, self.band - values, None if jac is None else
                             (lambda: [(c, -np.asarray(m)) for c, m in jac()]), True)
                return
            values = values + self.band
        self._append(name, values, jac, inequality)

    def _append(self, name, values, jac, inequality) -> None:
        values = values.reshape(values.shape[0], -1)
        count, r = values.shape
        for colidx, mat in jac() if self.jacobian and jac is not None else ():
            self._entries(np.asarray(colidx), mat, count, r)
        self.vals.append(values.ravel())
        if not self.known:
            self.ineq.append(np.full(count * r, inequality))
            self.sets.append((name, count * r))
            self.owners.append((self.owner, count * r))
        self.count += count * r

    def _entries(self, colidx, mat, count: int, r: int) -> None:
        base = self.count
        if np.ndim(mat) == 3:
            self.data.append(np.asarray(mat, float).ravel())
            if not self.known:
                c = colidx.shape[1]
                self.rows.append(np.repeat(np.arange(count * r) + base, c))
                self.cols.append(np.repeat(colidx[:, None, :], r, axis=1).ravel())
        else:
            self.data.append(np.broadcast_to(np.asarray(mat, float), (count, r)).ravel())
            if not self.known:
                self.rows.append(np.arange(count * r) + base)
                self.cols.append(colidx.reshape(count, r).ravel())

    def pattern(self):
        """(rows, cols, inequality mask), the row group name of each row and the number of the
        set that owns it, after a first call."""
        names = np.repeat([name for name, _ in self.sets], [r for _, r in self.sets])
        owners = np.repeat([o for o, _ in self.owners], [r for _, r in self.owners]).astype(int)
        def cat(parts, dtype):
            return np.concatenate(parts) if parts else np.zeros(0, dtype)

        return (cat(self.rows, np.int64), cat(self.cols, np.int64), cat(self.ineq, bool)), names, owners

    def values(self) -> np.ndarray:
        return np.concatenate(self.vals) if self.vals else np.zeros(0)

    def entries(self) -> np.ndarray | None:
        if not self.jacobian:
            return None
        return np.concatenate(self.data) if self.data else np.zeros(0)


def row_violation(c, ineq) -> np.ndarray:
    """Violation of each nonlinear row: |c| for an equality, max(0, -c) for c >= 0."""
    return np.where(ineq, np.maximum(0.0, -c), np.abs(c))
