"""Cost terms of a trajectory problem, each with a name.

A problem's cost is the sum of its terms. ``Transcription.cost_terms(x)`` reports each term's
value by name. There are three kinds of term:

* :class:`QuadraticCost`: ½ xᵀ diag(d) x + lᵀ x + c, a diagonal quadratic. This is the fast
  path: SCP puts it in its convex subproblem exactly. Use :meth:`QuadraticCost.tracking` for a
  weighted squared distance of a block to a target at chosen knots: a posture, a terminal
  posture, per-knot weights.
* :class:`FactorCost`: ½ ||D x||² with a sparse D (the joint-acceleration cost). It is exact
  in SCP too.
* :class:`FunctionCost`: any term given by its value and gradient. IPOPT and SLSQP use them
  as they are. SCP linearizes the term at each iterate, and its trust region keeps the step
  where that holds.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ..errors import WholeBodyError
from .layout import knot_rows


class CostError(WholeBodyError, ValueError):
    """An ill-formed cost term (names the term and what is wrong)."""


def _vector(term: str, what: str, value, n: int) -> np.ndarray:
    out = np.asarray(value, float)
    if out.shape != (n,):
        raise CostError(f"cost term {term!r}: {what} has shape {out.shape}, expected ({n},) "
                        f"(one entry per decision variable)")
    if not np.all(np.isfinite(out)):
        raise CostError(f"cost term {term!r}: {what} contains NaN or inf")
    return out


@dataclass
class QuadraticCost:
    """½ xᵀ diag(diag) x + lin · x + const over the n decision variables."""

    name: str
    diag: np.ndarray
    lin: np.ndarray
    const: float = 0.0

    def check(self, n: int) -> None:
        self.diag = _vector(self.name, "diag", self.diag, n)
        self.lin = _vector(self.name, "lin", self.lin, n)
        if np.any(self.diag < 0):
            raise CostError(f"cost term {self.name!r}: diag has negative entries; a cost must be convex "
                            f"to be quadratic (give it as a FunctionCost otherwise)")
        self.const = float(self.const)

    def value(self, x) -> float:
        return float(0.5 * x @ (self.diag * x) + self.lin @ x + self.const)

    def gradient(self, x) -> np.ndarray:
        return self.diag * x + self.lin

    @classmethod
    def tracking(cls, name: str, layout, block: str, knots, weight, target=None, scale: float = 1.0):
        """scale * Σ_k Σ_i weight_i (x[block][k, i] - target_i)² over ``knots``. ``weight`` is
        one per column of the block, or one row per knot (per-knot weights); ``target``
        defaults to zero."""
        if block not in layout.idx:
            raise CostError(f"cost term {name!r}: unknown variable block {block!r}; "
                            f"blocks: {sorted(layout.idx)}")
        idx = layout.idx[block]
        ks = knot_rows(knots, idx.shape[0])
        if ks is None:
            raise CostError(f"cost term {name!r}: knots {np.atleast_1d(knots).tolist()} must be integers "
                            f"in 0..{idx.shape[0] - 1}")
        width = idx.shape[1]
        w = np.broadcast_to(np.asarray(weight, float), (ks.size, width)) if np.ndim(weight) == 2 \
            else np.broadcast_to(np.asarray(weight, float), (width,))
        t = np.zeros(width) if target is None else np.broadcast_to(np.asarray(target, float), (width,))
        if np.any(w < 0) or not np.all(np.isfinite(w)):
            raise CostError(f"cost term {name!r}: weights must be finite and >= 0")
        diag, lin = np.zeros(layout.size), np.zeros(layout.size)
        for row, k in enumerate(ks):
            wk = w[row] if w.ndim == 2 else w
            diag[idx[k]] += 2 * scale * wk
            lin[idx[k]] -= 2 * scale * wk * t
        const = (float(scale * ks.size * t @ (w * t)) if w.ndim == 1
                 else float(sum(scale * t @ (w[row] * t) for row in range(ks.size))))
        return cls(name, diag, lin, const)

    @classmethod
    def distance(cls, name: str, x0, scale, weight: float = 1.0):
        """weight * Σ_i ((x_i - x0_i) / scale_i)² over every variable: the distance from a
        point x0, each variable in units of its ``scale`` (> 0, one per variable)."""
        x0, scale = np.asarray(x0, float), np.asarray(scale, float)
        if not (np.isfinite(weight) and weight > 0) or not np.all(np.isfinite(scale) & (scale > 0)):
            raise CostError(f"cost term {name!r}: the weight and every scale must be finite and > 0")
        diag = 2.0 * weight / scale ** 2
        return cls(name, diag, -diag * x0, float(0.5 * x0 @ (diag * x0)))


@dataclass
class FactorCost:
    """½ ||factor x||² with a sparse factor of shape (r, n)."""

    name: str
    factor: sp.csr_matrix

    def check(self, n: int) -> None:
        self.factor = sp.csr_matrix(self.factor)
        if self.factor.shape[1] != n:
            raise CostError(f"cost term {self.name!r}: factor has {self.factor.shape[1]} columns, "
                            f"expected {n}")

    def value(self, x) -> float:
        r = self.factor @ x
        return float(0.5 * r @ r)

    def gradient(self, x) -> np.ndarray:
        return self.factor.T @ (self.factor @ x)


@dataclass
class FunctionCost:
    """A term given by ``value(x) -> float`` and ``gradient(x) -> (n,)``."""

    name: str
    value_of: object
    gradient_of: object
    n: int = field(default=0, init=False)

    def check(self, n: int) -> None:
        if not (callable(self.value_of) and callable(self.gradient_of)):
            raise CostError(f"cost term {self.name!r}: value and gradient must be callables")
        self.n = n

    def value(self, x) -> float:
        v = float(self.value_of(x))
        if not np.isfinite(v):
            raise CostError(f"cost term {self.name!r}: its value is {v}")
        return v

    def gradient(self, x) -> np.ndarray:
        return _vector(self.name, "its gradient", self.gradient_of(x), self.n)


KINDS = (QuadraticCost, FactorCost, FunctionCost)


class Costs:
    """The named terms of one problem, and their sums for the solvers: the quadratic fast path
    (``diag``, ``lin``, ``const``, ``factor``) and the function terms."""

    def __init__(self, n: int):
        self.n = n
        self.terms: dict[str, object] = {}
        self._sums = None

    def add(self, term):
        if not isinstance(term, KINDS):
            raise CostError(f"a cost term is one of {[k.__name__ for k in KINDS]}, got {type(term).__name__}")
        if term.name in self.terms:
            raise CostError(f"a cost term named {term.name!r} exists already; terms: {list(self.terms)}")
        term.check(self.n)
        self.terms[term.name] = term
        self._sums = None
        return term

    def remove(self, name: str) -> None:
        if name not in self.terms:
            raise CostError(f"no cost term named {name!r}; terms: {list(self.terms)}")
        del self.terms[name]
        self._sums = None

    def _sum(self):
        if self._sums is None:
            diag, lin, const = np.zeros(self.n), np.zeros(self.n), 0.0
            factors = []
            for term in self.terms.values():
                if isinstance(term, QuadraticCost):
                    diag, lin, const = diag + term.diag, lin + term.lin, const + term.const
                elif isinstance(term, FactorCost):
                    factors.append(term.factor)
            factor = sp.vstack(factors, format="csr") if factors else sp.csr_matrix((0, self.n))
            self._sums = (diag, lin, const, factor)
        return self._sums

    @property
    def diag(self) -> np.ndarray:
        return self._sum()[0]

    @property
    def lin(self) -> np.ndarray:
        return self._sum()[1]

    @property
    def const(self) -> float:
        return self._sum()[2]

    @property
    def factor(self) -> sp.csr_matrix:
        return self._sum()[3]

    @property
    def functions(self) -> list[FunctionCost]:
        return [t for t in self.terms.values() if isinstance(t, FunctionCost)]

    def quadratic_value(self, x) -> float:
        """The fast path's terms (quadratic and factor) summed."""
        diag, lin, const, factor = self._sum()
        acc = factor @ x
        return float(0.5 * x @ (diag * x) + lin @ x + const + 0.5 * acc @ acc)

    def linearized_functions(self, x) -> tuple[np.ndarray, float]:
        """(g, c): the function terms' sum linearized at x is g · y + c."""
        g, value = np.zeros(self.n), 0.0
        for t in self.functions:
            g = g + t.gradient(x)
            value += t.value(x)
        return g, value - float(g @ x)

    def value(self, x) -> float:
        """The summed cost: the fast path's terms at once, then each function term."""
        return float(self.quadratic_value(x) + sum(t.value(x) for t in self.functions))

    def gradient(self, x) -> np.ndarray:
        diag, lin, _, factor = self._sum()
        out = diag * x + lin + factor.T @ (factor @ x)
        for t in self.functions:
            out = out + t.gradient(x)
        return out

    def by_name(self, x) -> dict[str, float]:
        return {name: t.value(x) for name, t in self.terms.items()}
