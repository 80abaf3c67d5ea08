"""A fixed sparsity pattern given by COO triplets that may repeat (the nonlinear rows'
Jacobian keeps its pattern for every x): values are summed onto it."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp


class FixedPattern:
    """The unique (row, col) entries of triplets (rows, cols) in CSR order, and the map that
    sums each triplet's value onto its entry."""

    def __init__(self, rows, cols, shape: tuple[int, int]):
        m, n = shape
        keys = np.asarray(rows, np.int64) * n + np.asarray(cols, np.int64)
        unique, self._slot = np.unique(keys, return_inverse=True)
        self.rows, self.cols = unique // n, unique % n
        self.shape = shape
        self.nnz = unique.size
        self._indptr = np.searchsorted(self.rows, np.arange(m + 1))

    def values(self, data) -> np.ndarray:
        """(nnz,) entry values of the triplet values ``data``."""
        return np.bincount(self._slot, weights=data, minlength=self.nnz)

    def csr(self, data) -> sp.csr_matrix:
        return sp.csr_matrix((self.values(data), self.cols, self._indptr), shape=self.shape)
