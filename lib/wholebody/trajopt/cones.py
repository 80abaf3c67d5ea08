"""The second-order cones of a transcription, in one form that every solver reads.

A group holds K cones of one dimension d over three variables each (a contact force):

    s_i = M_i x[cols_i] + o_i,   ||s_i[1:]|| <= s_i[0],

with M_i (d, 3) and o_i (d,). A friction cone around a surface normal n is M = [mu n; t1; t2],
o = 0; a grasp's force bound ||F|| <= F_max is M = [0; I], o = [F_max, 0, 0, 0]
(:mod:`wholebody.surfaces`). SCP keeps them exact (Clarabel's SOC(d), or ``cp.SOC``). IPOPT and
SLSQP see the smooth rows s0² - |s[1:]|² >= 0 with the linear rows s0 >= 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import cvxpy as cp
import numpy as np
import scipy.sparse as sp


@dataclass
class ConeGroup:
    name: str
    cols: np.ndarray        # (K, 3) columns of x
    matrix: np.ndarray      # (K, d, 3)
    offset: np.ndarray      # (K, d)

    @classmethod
    def stack(cls, name: str, entries, dim: int) -> ConeGroup:
        """From (cols (3,), M (d, 3), o (d,)) entries."""
        entries = list(entries)
        return cls(name, np.array([e[0] for e in entries], dtype=np.int64).reshape(-1, 3),
                   np.array([e[1] for e in entries], float).reshape(-1, dim, 3),
                   np.array([e[2] for e in entries], float).reshape(-1, dim))

    def __len__(self) -> int:
        return self.cols.shape[0]

    @property
    def dim(self) -> int:
        return self.matrix.shape[1]

    def values(self, x) -> np.ndarray:
        """(K, d) the s_i."""
        return np.einsum("kij,kj->ki", self.matrix, x[self.cols]) + self.offset

    def excess(self, x) -> np.ndarray:
        """(K,) ||s[1:]|| - s0: positive outside the cone."""
        s = self.values(x)
        return np.linalg.norm(s[:, 1:], axis=1) - s[:, 0]

    def smooth(self, x):
        """s0² - |s[1:]|² (K,) and its derivatives (K, 3) with respect to x[cols]."""
        s = self.values(x)
        weights = np.c_[s[:, :1], -s[:, 1:]]
        return (s[:, 0] ** 2 - (s[:, 1:] ** 2).sum(axis=1),
                2 * np.einsum("ki,kij->kj", weights, self.matrix))

    def lead(self):
        """The rows s0 = M[:, 0] x[cols] + o[:, 0] >= 0 that the smooth form needs besides,
        only those that depend on x: (mask (K,), coefficients (K', 3), offsets (K',))."""
        keep = np.any(self.matrix[:, 0] != 0, axis=1)
        return keep, self.matrix[keep, 0], self.offset[keep, 0]

    def triplets(self):
        """Clarabel's rows: s = b - A x in SOC(d), cone after cone; (rows, cols, vals, b), the
        zero entries of M left out."""
        k, d = len(self), self.dim
        rows = np.repeat(np.arange(k * d), 3).reshape(k, d, 3)
        cols = np.broadcast_to(self.cols[:, None, :], (k, d, 3))
        keep = self.matrix != 0
        return rows[keep], cols[keep], -self.matrix[keep], self.offset.ravel()

    def cvxpy(self, x) -> list:
        """The cones on a cvxpy variable x (n,), as one ``cp.SOC``."""

        if not len(self):
            return []
        k = len(self)
        rows = np.repeat(np.arange(k), 3)
        s = [sp.csr_matrix((self.matrix[:, i].ravel(), (rows, self.cols.ravel())), shape=(k, x.shape[0])) @ x
             + self.offset[:, i] for i in range(self.dim)]
        return [cp.SOC(s[0], cp.vstack(s[1:]), axis=0)]


class SmoothCones:
    """Cone groups as smooth inequality rows for solvers without cones (IPOPT, SLSQP): for each
    cone s0² - |s[1:]|² >= 0, then for each whose s0 depends on x the linear row
    M[0] x[cols] >= -o[0] (without it the smooth row also admits the mirror cone s0 <= 0).
    ``rows``, ``cols``: the Jacobian's pattern (row numbers from 0); ``lower``: each row's bound."""

    def __init__(self, groups):
        self.groups = [g for g in groups if len(g)]
        self.leads = [g.lead() for g in self.groups]
        sizes = [len(g) for g in self.groups] + [int(keep.sum()) for keep, _, _ in self.leads]
        starts = np.r_[0, np.cumsum(sizes)].astype(int)
        self.count = int(starts[-1])
        cols = [g.cols for g in self.groups] + [g.cols[keep] for g, (keep, _, _) in self._led()]
        self.rows = np.concatenate([np.repeat(np.arange(c.shape[0]) + s0, 3) for c, s0 in zip(cols, starts,
                                                                                             strict=False)]
                                   + [np.zeros(0, np.int64)]).astype(np.int64)
        self.cols = np.concatenate([c.ravel() for c in cols] + [np.zeros(0, np.int64)]).astype(np.int64)
        self.lower = np.concatenate([np.zeros(self.count - sum(int(k.sum()) for k, _, _ in self.leads))]
                                    + [-off for _, _, off in self.leads])
        self._lead_entries = np.concatenate([coef.ravel() for _, coef, _ in self.leads] + [np.zeros(0)])

    def _led(self):
        return zip(self.groups, self.leads, strict=True)

    def values(self, x) -> np.ndarray:
        smooth = [g.smooth(x)[0] for g in self.groups]
        lead = [np.einsum("kj,kj->k", coef, x[g.cols[keep]]) for g, (keep, coef, _) in self._led()]
        return np.concatenate(smooth + lead + [np.zeros(0)])

    def entries(self, x) -> np.ndarray:
        """The Jacobian's values on (rows, cols)."""
        return np.concatenate([g.smooth(x)[1].ravel() for g in self.groups] + [self._lead_entries])


__all__ = ["ConeGroup", "SmoothCones"]
