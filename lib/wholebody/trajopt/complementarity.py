"""Contact that the solver decides: complementarity between a point's gap to a plane and its
normal force, and a homotopy that tightens it to zero.

A contact point may be given, in the :class:`~.transcription.ContactSchedule`, as
``unscheduled={point: (plane, knots)}``: at those knots nobody says whether it touches the
plane. Its force is free there (in the plane's friction cone, like a stance force), and the
:class:`Complementarity` set lets it act only where the point is on the plane. With the gap
phi(q) = n . p(q) - n . o - radius and the normal force lambda = n . F (units m g):

* gap:                 phi_k >= 0                                               [m]
* gap x force:         eps - phi_k lambda_k >= 0                                [m x m g]
* sliding x force:     eps -+ lambda_k+1 t_i . (p_k+1 - p_k) >= 0, i = 1, 2     [m x m g]

the last for consecutive knots k, k+1 of the point where k is unscheduled and k+1 is
unscheduled too or in stance on the same plane: a point that carries force does not slide
(the 2014 planner's ComplementarityStaticContactConstraint, with the normal force of the
later knot). The original stated these with slack variables gamma (phi - gamma = 0, gamma >= 0,
|t . dp| <= gamma, gamma lambda <= eps); the slacks are eliminated here (gamma = phi, gamma =
|t . dp|), which gives the same feasible set without new variables.

With eps = 0 the rows say phi lambda = 0 (both >= 0): a mathematical program with
complementarity constraints, whose feasible set has no interior and on which the linearized
constraints are degenerate wherever phi = lambda = 0. :func:`solve_homotopy` solves a sequence
with eps decreasing (1e-1, 3e-2, 1e-2, ... to 0 by default, :data:`DEFAULT_EPSILONS`), each
from the previous solution (Posa, Cantu and Tedrake 2014 relax the same way), and judges the
last: every product within the solvers' 1e-6 (m x m g), which for Atlas is 1 micrometre at
one body weight. The solution is a stationary point of a non-convex problem: another
homotopy path can end in another contact pattern (measured on LittleDog's drop).

:func:`contact_report` says, per point, at which knots the plan ended in contact: gap at most
1 mm (the original's ``compareMonkeybarLanding`` criterion), and the force where the gap is
larger.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import kinematics as K
from ..errors import positive_number
from ..verify import CONTACT_GAP  # [m] a point nearer than this to its plane is in contact
from .errors import TranscriptionError
from .sets import ConstraintSet
from .stages import Stage, StageLog, continuation

# Measured on Atlas's monkey-bar landing (docs/scenes/monkey_bars.md): with steps of 10
# (1e-1 ... 1e-4, 0) SCP stalled at 1e-4 (the trust region collapsed, products 4.5e-4); with
# 1e-3 -> 0 directly it was still not converged after 300 iterations at 0; with steps of about 3
# every stage converged (366 iterations in all) and the last at eps = 0 ended at a lower cost.
DEFAULT_EPSILONS = (1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 0.0)


class ComplementarityError(TranscriptionError):
    """A bad complementarity setting (names it and the valid range)."""


def check_epsilon(epsilon) -> float:
    return positive_number(epsilon, "the complementarity tolerance eps", ComplementarityError,
                           allow_zero=True, unit="[m x m g]")


class Complementarity(ConstraintSet):
    """The rows of the module docstring for every unscheduled contact of the transcription;
    ``epsilon`` [m x m g] may be changed between solves (the pattern stays)."""

    name = "complementarity"
    blocks = ("q", "F")

    def __init__(self, epsilon: float = 0.0):
        self.epsilon = check_epsilon(epsilon)

    def knots(self, problem) -> np.ndarray:
        return np.unique(np.concatenate([ks for _, _, ks in problem.unscheduled]))

    @staticmethod
    def pairs(problem):
        """(j, plane, knots (R,), next-knot pairs (S,)) per unscheduled contact: the knots k with
        k + 1 unscheduled or in stance on the same plane."""
        for j, plane, ks in problem.unscheduled:
            nxt = ks[ks + 1 < problem.N]
            on_plane = [i >= 0 and problem.surfaces[i] is plane for i in problem.surface_index[j, nxt + 1]]
            same = problem.may_touch[j, nxt + 1] | np.array(on_plane, bool).reshape(nxt.shape)
            yield j, plane, ks, nxt[same]

    def add_rows(self, problem, rows, s):
        ix, pos, jp, F = problem.layout.idx, s["kin"].points, s["kin"].points_dq, s["F"]
        eps = self.epsilon
        for j, plane, ks, held in self.pairs(problem):
            n, t = plane.normal, plane.sliding()
            fcols = ix["F"][:, 3 * j:3 * j + 3]
            phi = plane.gap(pos[ks, j], problem.radius[j])                   # (R,)
            lam = F[ks, j] @ n                                               # (R,)
            dphi = None if jp is None else np.einsum("i,rik->rk", n, jp[ks, j])     # (R, nq), or no Jacobian
            rows.block("complementarity: gap", phi[:, None], lambda dphi=dphi, ks=ks: [
                (ix["q"][ks], dphi[:, None])], inequality=True)
            rows.block("complementarity: gap x force", (eps - phi * lam)[:, None],
                       lambda dphi=dphi, ks=ks, phi=phi, lam=lam: [
                           (ix["q"][ks], -(lam[:, None] * dphi)[:, None]),
                           (fcols[ks], -(phi[:, None] * n[None])[:, None])], inequality=True)
            if held.size:
                step = (pos[held + 1, j] - pos[held, j]) @ t.T               # (S, 2)
                lam1 = F[held + 1, j] @ n                                    # (S,)
                slide = lam1[:, None] * step                                 # (S, 2)
                ja = None if jp is None else np.einsum("ti,rik->rtk", t, jp[held + 1, j])    # (S, 2, nq)
                jb = None if jp is None else np.einsum("ti,rik->rtk", t, jp[held, j])
                for sign in (1.0, -1.0):
                    rows.block("complementarity: sliding x force", eps - sign * slide,
                               lambda sign=sign, held=held, ja=ja, jb=jb, lam1=lam1, step=step: [
                                   (ix["q"][held + 1], -sign * lam1[:, None, None] * ja),
                                   (ix["q"][held], sign * lam1[:, None, None] * jb),
                                   (fcols[held + 1], -sign * step[:, :, None] * n[None, None])],
                               inequality=True)


def complementarity_set(problem) -> Complementarity:
    """The :class:`Complementarity` set of a transcription (it has one when its schedule names
    unscheduled contacts)."""
    for cset in problem.sets:
        if isinstance(cset, Complementarity):
            return cset
    raise ComplementarityError("this transcription has no unscheduled contacts (ContactSchedule("
                               "..., unscheduled={point: (plane, knots)})), so no complementarity set")


def solve_homotopy(problem, x0, epsilons=DEFAULT_EPSILONS, method: str = "scp", progress="auto",
                   callback=None, log: StageLog | None = None, **options) -> StageLog:
    """Solve ``problem`` with the complementarity tolerance set to each of ``epsilons`` in turn
    (decreasing, the last usually 0), each solve starting from the previous one's solution
    (:func:`~.stages.continuation`); the problem is left at the last eps. Stops early when a
    stage does not end feasible. Each record's notes: its ``epsilon`` and the largest
    gap x force ``product`` at its solution [m x m g]."""

    options = {"method": method, "progress": progress, **options}
    return continuation(homotopy(problem, x0, epsilons, options), callback, log)


def homotopy(problem, x0, epsilons=DEFAULT_EPSILONS, options: dict | None = None):
    """The stages (:mod:`.stages`) of :func:`solve_homotopy`: one solve per eps (each called
    "eps = ..."), each from the one before, solved with ``options``; stops at the first that
    does not end feasible. Returns the last record."""
    cset = complementarity_set(problem)
    epsilons = [check_epsilon(e) for e in epsilons]
    if not epsilons or any(b > a for a, b in zip(epsilons, epsilons[1:], strict=False)):
        raise ComplementarityError(f"the homotopy needs a non-empty, non-increasing list of eps, "
                                   f"got {epsilons}")
    x = np.asarray(x0, float)
    for eps in epsilons:
        cset.epsilon = eps
        record = yield Stage(f"eps = {eps:g}", problem, x, dict(options or {}), {"epsilon": eps})
        record.notes["product"] = contact_report(problem, record.result.x).largest_product
        if not record.result.success:
            break
        x = record.result.x
    return record


@dataclass
class ContactReport:
    """Per unscheduled point: its gap [m] and normal force [m g] at each of its knots, the knots
    in contact (gap <= ``CONTACT_GAP``), and the figures the acceptance reads."""

    knots: dict[str, np.ndarray]         # the unscheduled knots of each point
    gap: dict[str, np.ndarray]           # [m]
    force: dict[str, np.ndarray]         # normal force [m g]
    contact: dict[str, np.ndarray]       # knots in contact
    largest_product: float               # max gap x force [m x m g]
    largest_sliding_product: float       # max |force x sliding| [m x m g]
    force_off_contact: float             # the largest normal force [m g] where the gap > CONTACT_GAP
    penetration: float                   # the deepest negative gap [m]

    def table(self) -> str:
        lines = [f"{'point':18s} contact knots (gap <= {CONTACT_GAP * 1e3:g} mm)"]
        lines += [f"{name:18s} {ks.tolist()}" for name, ks in self.contact.items()]
        lines += [f"largest gap x force      {self.largest_product:.2e} m x m g",
                  f"largest sliding x force  {self.largest_sliding_product:.2e} m x m g",
                  f"force where gap > 1 mm   {self.force_off_contact:.2e} m g",
                  f"deepest penetration      {self.penetration:.2e} m"]
        return "\n".join(lines)


def contact_report(problem, x) -> ContactReport:
    """Which knots ended in contact, per unscheduled point, and the complementarity figures."""

    L = problem.layout
    q, F = L.get(x, "q"), L.get(x, "F").reshape(problem.N, problem.P, 3)
    knots, gap, force, contact = {}, {}, {}, {}
    product = sliding = off = depth = 0.0
    for j, plane, ks, held in Complementarity.pairs(problem):
        point = problem.points[j]
        pos = np.array([K.contact_positions(problem.robot, q[k], [point])[0] for k in range(problem.N)])
        phi = plane.gap(pos[ks], point.radius)
        lam = F[ks, j] @ plane.normal
        knots[point.name], gap[point.name], force[point.name] = ks, phi, lam
        contact[point.name] = ks[phi <= CONTACT_GAP]
        product = max(product, float(np.max(phi * lam)))
        off = max(off, float(np.max(lam[phi > CONTACT_GAP], initial=0.0)))
        depth = max(depth, float(np.max(-phi, initial=0.0)))
        if held.size:
            step = (pos[held + 1] - pos[held]) @ plane.sliding().T
            sliding = max(sliding, float(np.max(np.abs((F[held + 1, j] @ plane.normal)[:, None] * step))))
    return ContactReport(knots, gap, force, contact, product, sliding, off, depth)


__all__ = ["CONTACT_GAP", "Complementarity", "ComplementarityError", "ContactReport", "DEFAULT_EPSILONS",
           "check_epsilon", "complementarity_set", "contact_report", "homotopy", "solve_homotopy"]
