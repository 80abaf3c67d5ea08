"""The nonlinear constraint sets of a transcription, one class each, with its equation.

A set declares the variable blocks it touches (``blocks``) and the knots it acts on
(``knots(problem)``), and appends its rows for all those knots at once to a
:class:`~.rows.RowAssembler` (``add_rows(problem, rows, state)``): values (R, r) and Jacobian
blocks, as :mod:`.rows` describes. ``state`` holds the blocks of x by name and the knot
kinematics (:meth:`~.transcription.Transcription.nonlinear`). A set may name its rows in
several groups (the contact set: on the surface, within the bar, no sliding, clearance); the
violation table reports each group.

:meth:`Transcription.add_set <.transcription.Transcription.add_set>` adds one and returns a
:class:`SetHandle`, which reads the set's rows and violation and can remove or relax it.
"""

from __future__ import annotations

import numpy as np

from .. import knot_kinematics
from ..spatial import skews, so3_exps, so3_left_jacobian_inverses, so3_left_jacobians, so3_logs
from .errors import TranscriptionError
from .layout import knot_rows
from .rows import RowAssembler, row_violation


class ConstraintSet:
    """A named group of nonlinear rows (subclasses give the physics)."""

    name = "constraint set"
    blocks: tuple[str, ...] = ()

    def knots(self, problem) -> np.ndarray:
        return np.arange(problem.N)

    def add_rows(self, problem, rows: RowAssembler, s: dict) -> None:
        raise NotImplementedError

    def measured(self, problem, q) -> float | None:
        """The violation in the user's own units where the rows are a surrogate (a collision
        penalty: metres short of d_min), given the configurations q (N, nq); None otherwise."""
        return None

    def curvature(self, problem, s: dict, y: np.ndarray) -> list:
        """The curvature of yᵀ c(x) over these rows, given their multipliers y (in the order of
        the rows), as cross terms (a, b, G): column indices a (K, na) and b (K, nb) of x per
        instance and the blocks G = ∂²(yᵀ c)/∂x_b ∂x_a (K, nb, na) (:mod:`.curvature`). ``s``
        holds the blocks of x by name. Empty by default (the rows enter SCP's subproblem
        linearized only); the pattern (a, b and the shapes) must not depend on x or y."""
        return []

    def bounded_rows(self) -> dict[str, str]:
        """{certificate row: how these rows bound it in the solve}: the rows of the plan
        certificate (:mod:`wholebody.verify`, :mod:`wholebody.physical`) whose value this set
        holds inside the solve, which the certificate names beside them (a value held at its
        bound proves only that the solve held it there)."""
        return {}

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r})"


class Coupling(ConstraintSet):
    """The kinematics tied to the centroidal state at every knot: com(q) = r and
    A(q) v = [k; m rd] (the linear part over m, only with the "momentum" scheme)."""

    name = "coupling"
    blocks = ("q", "v", "r", "rd", "k")

    def add_rows(self, problem, rows, s):
        ix, kin, m = problem.layout.idx, s["kin"], problem.m
        A, D = kin.momentum_matrix, kin.momentum_dq
        rows.block("com(q) = r", kin.com - s["r"], lambda: [(ix["q"], kin.com_dq), (ix["r"], -1.0)])
        Av = np.einsum("nij,nj->ni", A, s["v"])
        rows.block("A(q) v = H (angular)", Av[:, :3] - s["k"],
                   lambda: [(ix["q"], D[:, :3]), (ix["v"], A[:, :3]), (ix["k"], -1.0)])
        if problem.scheme == "momentum":
            rows.block("A(q) v = H (linear)", Av[:, 3:] / m - s["rd"],
                       lambda: [(ix["q"], D[:, 3:] / m), (ix["v"], A[:, 3:] / m), (ix["rd"], -1.0)])

    def curvature(self, problem, s, y):
        """The q-v cross term of the rows A(q) v = H: G = ∂(A(q)ᵀ w)/∂q per knot, with
        w = [y_angular; y_linear / m]. A(q) v is linear in v, so row i of G is wᵀ d(A v)/dq at
        v = e_i (:func:`~wholebody.knot_kinematics.momentum_matrix_dq`). Without the base's
        position in q and its linear velocity in v, where G is zero (the momentum about the COM
        does not change when the whole robot moves, and depends on the base's linear velocity
        through m times it). The com(q) = r rows' curvature in q is left out, and so is
        everything of a relaxed set (its rows are then bands, not these equalities)."""
        n, robot = problem.N, problem.robot
        groups = 3 if problem.scheme == "momentum" else 2
        if y.size != groups * n * 3:
            return []
        y = y.reshape(groups, n, 3)
        w = np.zeros((n, 6))
        w[:, :3] = y[1]
        if groups == 3:
            w[:, 3:] = y[2] / problem.m
        cols_q, cols_v = np.r_[0:3, 6:robot.nq], np.r_[0:3, 6:robot.nv]
        g = np.zeros((n, cols_v.size, cols_q.size))
        live = np.flatnonzero(np.any(w != 0.0, axis=1))
        if live.size:
            dq = knot_kinematics.momentum_matrix_dq(robot, s["q"][live])[:, cols_v][..., cols_q]
            g[live] = np.einsum("kj,kijl->kil", w[live], dq)
        ix = problem.layout.idx
        return [(ix["q"][:, cols_q], ix["v"][:, cols_v], g)]


class Euler(ConstraintSet):
    """Euler's equation about the COM at every knot, in m g x 1 m:
    k' = Σ_j (p_j(q) + o_j - r) × F_j + Σ_i τ_i, with o_j from the point to where it touches
    its surface (the transcription's ``touch_offsets``: a rolling sphere's force acts at its
    lowest point)."""

    name = "Euler"
    blocks = ("q", "r", "kd", "F", "tau")

    def add_rows(self, problem, rows, s):
        ix, n, P = problem.layout.idx, problem.N, problem.P
        F, tau, jp = s["F"], s["tau"], s["kin"].points_dq
        lever = s["kin"].points + problem.touch_offsets - s["r"][:, None]      # (N, P, 3)
        torque = np.cross(lever, F).sum(axis=1) + tau.sum(axis=1)

        def jacobian():
            skew_f = skews(F)                                      # (N, P, 3, 3)
            levers = -skews(lever).transpose(0, 2, 1, 3).reshape(n, 3, 3 * P)
            return [(ix["kd"], 1.0), (ix["q"], np.einsum("npij,npjk->nik", skew_f, jp)),
                    (ix["r"], -skew_f.sum(axis=1)), (ix["F"], levers),
                    (ix["tau"], np.broadcast_to(-np.tile(np.eye(3), tau.shape[1]), (n, 3, tau.size // n)))]

        rows.block("Euler: k' = sum (p - r) x F", s["kd"] - torque, jacobian)


class ContactKinematics(ConstraintSet):
    """Where the contact points are (:mod:`wholebody.surfaces`): at a stance knot a point is
    placed on its surface, D_eq p(q) = d_eq and D_in p(q) >= d_in (a plane: n . p = n . o +
    radius; a bar: on its axis, within its length); between two consecutive stance knots on
    the same surface it does not slide, T (p(q_k+1) - p(q_k)) = 0, or, a rolling sphere, the
    point where it touches does not: T (p(q_k+1) - p(q_k) - o × θ) = 0, θ = log(R_k+1 R_kᵀ)
    the turn of its body over the interval and o from its centre to where it touches (a
    sphere of radius ρ on a plane with normal n: o = -ρ n, and the centre rolls by ρ θ × n);
    at a swing knot it clears the ground, n . p(q) - n . o - radius >= clearance (no row where
    the clearance is -inf)."""

    name = "contact kinematics"
    blocks = ("q",)

    def add_rows(self, problem, rows, s):
        ix, pos, jp = problem.layout.idx, s["kin"].points, s["kin"].points_dq
        for surface, ks, js in problem.stance_groups():
            d_eq_m, d_eq, d_in_m, d_in = surface.placement(problem.radius[js])
            p = pos[ks, js]

            def jac(m, ks=ks, js=js):       # called at once by rows.block, when the Jacobian is wanted
                return lambda: [(ix["q"][ks], np.einsum("ij,rjk->rik", m, jp[ks, js]))]

            rows.block("stance: on the surface", p @ d_eq_m.T - d_eq, jac(d_eq_m))
            if len(d_in_m):
                rows.block("stance: within the bar", p @ d_in_m.T - d_in, jac(d_in_m), inequality=True)
        for surface, ks, js in problem.stance_groups(held=True):
            step, jac = _held_step(problem.touch_offsets[ks, js], s["kin"], ks, js)
            t = surface.sliding()
            rows.block("stance: no sliding", step @ t.T,
                       lambda t=t, ks=ks, jac=jac: [(ix["q"][ks + 1], np.einsum("ij,rjk->rik", t, jac(1))),
                                                    (ix["q"][ks], -np.einsum("ij,rjk->rik", t, jac(0)))])
        clear = problem.clearance.T                                  # (N, P)
        ks, js = np.nonzero(~problem.stance.T & np.isfinite(clear))
        ground = problem.ground
        rows.block("swing: clearance", ground.gap(pos[ks, js], problem.radius[js]) - clear[ks, js],
                   lambda: [(ix["q"][ks], np.einsum("j,rjk->rk", ground.normal, jp[ks, js])[:, None])],
                   inequality=True)


class ContactBetweenKnots(ConstraintSet):
    """A point in stance on the same surface at knots k and k+1, the interval its force acts
    over, stays near that surface between them: |D_eq p(q_s) - d_eq| <= ``within`` [m] at the
    configurations q_s = (1 - s) q_k + s q_k+1, s = i / (between + 1), i = 1..between (the
    certificate's and the collision rows' configurations between knots). At the knots alone
    the foot of a leg that turns over the interval leaves its surface in between (a LittleDog
    foot by 2 to 7 mm, rising or sinking), and a force acts there with its point off the
    surface. A band, not an equality: a point held at both knots and at three configurations
    between, with the placement and no-slip rows at the knots, asks more of a leg of three
    joints than it has (a plan with three stance feet and the body's turn given did not
    converge: the violation stalled at 7e-6).

    With ``slip`` [m/s], the point where its force acts (:meth:`~wholebody.surfaces.Surface.
    touching_point`) does not slide either: |t · v_p| <= ``slip`` along each of the surface's
    sliding directions t (:meth:`~wholebody.surfaces.Surface.sliding`; on a plane its speed is
    then within √2 slip), v_p its velocity at the middle configuration under the interval's
    velocity v_k+1, as the certificate measures slip. Held at both knots, a point moves in
    between by the curvature of its path only: an Atlas sole corner slid at 7.7 mm/s in the
    middle of an interval of 0.05 s, 0.4 mm there."""

    name = "contact between knots"
    blocks = ("q",)

    def __init__(self, between: int = 3, within: float = 5e-4, slip: float | None = None):
        if isinstance(between, bool) or int(between) != between or between < 1:
            raise TranscriptionError(f"between must be an integer >= 1, got {between!r}")
        if not (np.isfinite(within) and within > 0):
            raise TranscriptionError(f"within must be a distance > 0 m, got {within!r}")
        if slip is not None and not (isinstance(slip, int | float) and np.isfinite(slip) and slip > 0):
            raise TranscriptionError(f"slip must be a speed > 0 m/s or None (not held), got {slip!r}")
        self.fractions = np.arange(1, int(between) + 1) / (int(between) + 1)
        self.within = float(within)
        self.slip = None if slip is None else float(slip)
        if self.slip is not None:
            self.blocks = ("q", "v")

    def bounded_rows(self) -> dict[str, str]:
        out = {"force over an interval with its point off its surface":
               f"within {1e3 * self.within:g} mm at {self.fractions.size} configurations between knots"}
        if self.slip is not None:
            out["slip where a force acts"] = (f"along each sliding direction within {1e3 * self.slip:g} mm/s "
                                              f"in the middle of each interval")
        return out

    def knots(self, problem) -> np.ndarray:
        ks = np.concatenate([k for _, k, _ in problem.stance_groups(held=True)] or [np.zeros(0, int)])
        return np.unique(np.r_[ks, ks + 1])

    def add_rows(self, problem, rows, s):
        groups = list(problem.stance_groups(held=True))
        if not groups:
            return
        q, ix, frac = s["q"], problem.layout.idx, self.fractions
        intervals = np.unique(np.concatenate([ks for _, ks, _ in groups]))
        w = frac[None, :, None]
        qs = ((1 - w) * q[intervals, None] + w * q[intervals + 1, None]).reshape(-1, q.shape[1])
        want = s["kin"].points_dq is not None
        kin = knot_kinematics.evaluate(problem.robot, qs, problem.points, derivatives=want)
        m, nq = len(frac), q.shape[1]
        pos = kin.points.reshape(len(intervals), m, problem.P, 3)
        for surface, ks, js in groups:
            d_eq_m, d_eq, _, _ = surface.placement(problem.radius[js])
            i, e = np.searchsorted(intervals, ks), len(d_eq_m)
            off = (np.einsum("ej,rsj->rse", d_eq_m, pos[i, :, js]) - d_eq[:, None, :]).reshape(len(ks), m * e)

            def jac(i=i, js=js, ks=ks, d=d_eq_m, e=e):      # of off; the rows are within -+ off
                jp = kin.points_dq.reshape(len(intervals), m, problem.P, 3, nq)[i, :, js]
                dm = np.einsum("ej,rsjk->rsek", d, jp).reshape(len(ks), m * e, nq)
                wm = np.repeat(frac, e)[None, :, None]
                return [(ix["q"][ks], np.concatenate([-(1 - wm) * dm, (1 - wm) * dm], axis=1)),
                        (ix["q"][ks + 1], np.concatenate([-wm * dm, wm * dm], axis=1))]

            rows.block("stance: near the surface between knots", np.c_[self.within - off, self.within + off],
                       jac, inequality=True)
        if self.slip is not None:
            _slip_rows(problem, rows, s, groups, intervals, self.slip)


SLIP_STEP = 1e-6     # [rad or m] the forward-difference step of the slip rows' derivative in q


def _touch_velocities(problem, q, v, offsets) -> tuple[np.ndarray, np.ndarray]:
    """At configurations q (n, nq) with velocities v (n, nv): the velocity (n, P, 3) of each
    contact point moved by ``offsets`` (n, P, 3) on its body, and its Jacobian in v (n, P, 3, nv)."""
    kin = knot_kinematics.evaluate(problem.robot, q, problem.points, tangent=True)
    jac = kin.points_dq - skews(offsets) @ kin.turns_dq
    return np.einsum("npij,nj->npi", jac, v), jac


def _slip_rows(problem, rows, s, groups, intervals, slip: float) -> None:
    """The rows of ContactBetweenKnots' ``slip``: -slip <= T v_p <= slip in the middle of every
    held interval (``intervals``, the k of its groups). The offset from a point to where it
    touches is its surface's touching_point(0, radius), as for the contacts' touch offsets (a
    plane's and a bar's do not depend on the point's place)."""
    q, v, ix = s["q"], s["v"], problem.layout.idx
    mid, vel = 0.5 * (q[intervals] + q[intervals + 1]), v[intervals + 1]
    offsets = np.zeros((intervals.size, problem.P, 3))
    for surface, ks, js in groups:
        offsets[np.searchsorted(intervals, ks), js] = [surface.touching_point(np.zeros(3), r)
                                                       for r in problem.radius[js]]
    speed, jac_v = _touch_velocities(problem, mid, vel, offsets)
    want = s["kin"].points_dq is not None
    if want:        # d speed / d q at the middle, by forward differences (the curvature of the path)
        n, nq = mid.shape
        moved = (mid[:, None] + SLIP_STEP * np.eye(nq)[None]).reshape(-1, nq)
        ahead, _ = _touch_velocities(problem, moved, np.repeat(vel, nq, axis=0),
                                     np.repeat(offsets, nq, axis=0))
        jac_q = ((ahead.reshape(n, nq, -1, 3) - speed[:, None]) / SLIP_STEP).transpose(0, 2, 3, 1)
    for surface, ks, js in groups:
        i, t = np.searchsorted(intervals, ks), surface.sliding()
        along = speed[i, js] @ t.T

        def jac(i=i, js=js, ks=ks, t=t):        # of along; the rows are slip -+ along
            dv, dq = t @ jac_v[i, js], 0.5 * (t @ jac_q[i, js])
            return [(ix["v"][ks + 1], np.concatenate([-dv, dv], axis=1)),
                    (ix["q"][ks], np.concatenate([-dq, dq], axis=1)),
                    (ix["q"][ks + 1], np.concatenate([-dq, dq], axis=1))]

        rows.block("slip between knots", np.c_[slip - along, slip + along], jac,
                   inequality=True)


def _held_step(o, kin, ks, js):
    """How far the held points (knots ks, points js) slide from knot k to k+1, (R, 3), and its
    derivative with respect to q_k+1 (``jac(1)``) and to minus q_k (``jac(0)``), (R, 3, nq):
    the centre's step, less o × θ for a rolling sphere (``o`` (R, 3) from its centre to where it
    touches, zero for any other point; θ its body's turn over the interval, whose derivatives
    are J_l(θ)⁻¹ W_k+1 and -J_l(-θ)⁻¹ W_k with W the body's angular-velocity Jacobian)."""
    step = kin.points[ks + 1, js] - kin.points[ks, js]
    rolling = bool(np.any(o))
    if rolling:
        turn = so3_logs(kin.rotations[ks + 1, js] @ kin.rotations[ks, js].transpose(0, 2, 1))
        step = step - np.cross(o, turn)

    def jac(end):
        k, sign = (ks + 1, 1.0) if end else (ks, -1.0)
        d = kin.points_dq[k, js]
        if rolling:
            d = d - skews(o) @ so3_left_jacobian_inverses(sign * turn) @ kin.turns_dq[k, js]
        return d

    return step, jac


class Integration(ConstraintSet):
    """Backward Euler between knots k and k+1 (the rows of interval k): q_k+1 = q_k ⊕ h v_k+1
    (the base rotation in exponential coordinates), rd_k+1 = rd_k + h rdd_k+1,
    k_k+1 = k_k + h k'_k+1 (over m g); with the "original" scheme also the trapezoid for r."""

    name = "integration"
    blocks = ("q", "v", "r", "rd", "rdd", "k", "kd", "h")

    def knots(self, problem) -> np.ndarray:
        return np.arange(1, problem.N)

    def add_rows(self, problem, rows, s):
        ix, robot = problem.layout.idx, problem.robot
        q, v, r, rd, rdd, kk, kd, h = (s[name] for name in ("q", "v", "r", "rd", "rdd", "k", "kd", "h"))
        qa, qb, vb, hi = ix["q"][:-1], ix["q"][1:], ix["v"][1:], ix["h"]
        lin = slice(3, robot.nq) if robot.has_floating_base else slice(0, robot.nq)
        if robot.has_floating_base:     # rotation rows: the base's exponential coordinates
            e = so3_logs(so3_exps(q[1:, :3]) @ so3_exps(q[:-1, :3]).transpose(0, 2, 1))
            rows.block("integration q", e - h * v[1:, :3],
                       lambda: [(qb[:, :3], so3_left_jacobian_inverses(e) @ so3_left_jacobians(q[1:, :3])),
                                (qa[:, :3], -so3_left_jacobian_inverses(-e) @ so3_left_jacobians(q[:-1, :3])),
                                (vb[:, :3], -h), (hi, -v[1:, :3, None])])
        rows.block("integration q", q[1:, lin] - q[:-1, lin] - h * v[1:, lin],
                   lambda: [(qb[:, lin], 1.0), (qa[:, lin], -1.0), (vb[:, lin], -h), (hi, -v[1:, lin, None])])
        if problem.scheme == "original":
            rows.block("integration r (trapezoid)", r[1:] - r[:-1] - 0.5 * h * (rd[:-1] + rd[1:]),
                       lambda: [(ix["r"][1:], 1.0), (ix["r"][:-1], -1.0), (ix["rd"][:-1], -0.5 * h),
                                (ix["rd"][1:], -0.5 * h), (hi, -0.5 * (rd[:-1] + rd[1:])[..., None])])
        rows.block("integration rd", rd[1:] - rd[:-1] - h * rdd[1:],
                   lambda: [(ix["rd"][1:], 1.0), (ix["rd"][:-1], -1.0), (ix["rdd"][1:], -h),
                            (hi, -rdd[1:, :, None])])
        mg = problem.mg
        rows.block("integration k", (kk[1:] - kk[:-1]) / mg - h * kd[1:],
                   lambda: [(ix["k"][1:], 1 / mg), (ix["k"][:-1], -1 / mg), (ix["kd"][1:], -h),
                            (hi, -kd[1:, :, None])])


class KnotConstraintSet(ConstraintSet):
    """One :mod:`wholebody.constraints` constraint, lower <= g(q) <= upper, at its knots (a
    single-knot constraint at each knot of ``knots``, a multi-knot one on each knot tuple):
    its equality rows g - lower = 0, its finite bounds as g - lower >= 0 and upper - g >= 0."""

    blocks = ("q",)

    def __init__(self, constraint, knots: list[tuple[int, ...]], judged=None):
        self.constraint, self.knot_tuples, self.judged = constraint, knots, judged
        self.name = constraint.name

    @classmethod
    def at_knots(cls, constraint, knots, robot, num_knots: int) -> KnotConstraintSet:
        """The set of ``constraint`` at ``knots`` (indices, or tuples for a multi-knot one) of
        a transcription of ``robot`` with ``num_knots`` knots, checked. A surrogate (the
        collision penalty) is solved with its blind band added and judged in metres
        (:meth:`measured`): a penalty within 1e-6 allows a pair ~0.85 mm inside d_min otherwise."""
        if constraint.num_aux:
            raise TranscriptionError(f"constraint {constraint.name!r} has auxiliary variables, which "
                                     f"trajectories do not support yet")
        _same_robot(constraint, robot)
        out = []
        for ks in knots:
            ks = (ks,) if np.ndim(ks) == 0 else tuple(ks)
            if len(ks) != constraint.num_knots:
                raise TranscriptionError(f"constraint {constraint.name!r} takes {constraint.num_knots} "
                                         f"knot(s), got {ks}")
            for k in ks:
                if not 0 <= int(k) < num_knots:
                    raise TranscriptionError(f"knot {k} of constraint {constraint.name!r} is outside "
                                             f"0..{num_knots - 1}")
            out.append(tuple(int(k) for k in ks))
        if hasattr(constraint, "with_margin"):
            return cls(constraint.with_margin(constraint.blind_band(1e-6)), out, constraint)
        return cls(constraint, out)

    def measured(self, problem, q) -> float | None:
        """A collision constraint (``judged``, solved as ``constraint`` with its blind band
        added): the metres by which a pair at its knots is closer than d_min."""
        if self.judged is None:
            return None
        return self.judged.shortfall_many(self.configurations(q))

    def configurations(self, q) -> np.ndarray:
        """(K, nq) the configurations the constraint acts on, from the knots' q (N, nq)."""
        return q[[k for kt in self.knot_tuples for k in kt]]

    def knots(self, problem) -> np.ndarray:
        return np.unique([k for kt in self.knot_tuples for k in kt])

    def add_rows(self, problem, rows, s):
        ix, q, constraint = problem.layout.idx, s["q"], self.constraint
        if constraint.num_knots == 1:       # all its knots at once
            ks = np.array([kt[0] for kt in self.knot_tuples])
            g, jq = constraint.evaluate_many(q[ks])
            groups = [(g, [(ix["q"][ks], jq)])]
        else:
            groups = []
            for kt in self.knot_tuples:
                g, jqs, _ = constraint.evaluate([q[k] for k in kt])
                jac = [(ix["q"][k][None], jk[None]) for k, jk in zip(kt, jqs, strict=True)]
                groups.append((g[None], jac))
        lo, up = constraint.lower, constraint.upper
        eq = lo == up
        for g, jac in groups:
            if eq.any():
                rows.block(self.name, (g - lo)[:, eq], lambda jac=jac: [(c_, m[:, eq]) for c_, m in jac])
            for bound, sign in ((lo, 1.0), (up, -1.0)):
                keep = ~eq & np.isfinite(bound)
                if keep.any():
                    rows.block(self.name, sign * (g - bound)[:, keep],
                               lambda jac=jac, keep=keep, sign=sign: [(c_, sign * m[:, keep])
                                                                      for c_, m in jac],
                               inequality=True)


class InterpolatedCollision(ConstraintSet):
    """A :class:`~wholebody.constraints.MinDistance` between knots: at ``per_interval``
    configurations q_s = (1 - s) q_k + s q_k+1, s = i / (per_interval + 1), of every interval k
    of ``intervals``, one row per interval, -Σ_s P(q_s) >= 0 (P the smooth hinge penalty, zero
    exactly when every pair is d_min apart); for :class:`~wholebody.constraints.
    NearestDistances`, its distance rows at every q_s. The coordinates are interpolated linearly, the
    base's rotation vector too: for a step of a few degrees it is within a fraction of a
    degree of the geodesic. It is solved with the blind band added (as
    :meth:`~.transcription.Transcription.add_constraint` does at the knots) and judged in
    metres at the same configurations."""

    blocks = ("q",)

    def __init__(self, constraint, intervals, per_interval: int = 7):
        if isinstance(per_interval, bool) or int(per_interval) != per_interval or per_interval < 1:
            raise TranscriptionError(f"per_interval must be an integer >= 1, got {per_interval}")
        if not hasattr(constraint, "with_margin"):
            raise TranscriptionError(f"interpolated collision takes a MinDistance constraint, got "
                                     f"{type(constraint).__name__}")
        self.judged, self.intervals = constraint, np.asarray(intervals, int)
        self.constraint = constraint.with_margin(constraint.blind_band(1e-6))
        self.fractions = np.arange(1, int(per_interval) + 1) / (int(per_interval) + 1)
        self.name = f"{constraint.name} (between knots)"

    @classmethod
    def on_intervals(cls, constraint, intervals, robot, num_knots: int, per_interval: int = 7
                     ) -> InterpolatedCollision:
        """The set on ``intervals`` ("all", or interval numbers in 0..N-2) of a transcription of
        ``robot`` with ``num_knots`` knots, checked."""
        _same_robot(constraint, robot)
        ks = np.arange(num_knots - 1) if isinstance(intervals, str) and intervals == "all" \
            else knot_rows(list(intervals), num_knots - 1)
        if ks is None:
            raise TranscriptionError(f"intervals {intervals!r} must be 'all' or integers in "
                                     f"0..{num_knots - 2}")
        return cls(constraint, ks, per_interval)

    def knots(self, problem) -> np.ndarray:
        return np.unique(np.r_[self.intervals, self.intervals + 1])

    def configurations(self, q) -> np.ndarray:
        """(K, S, nq) the interpolated configurations of the K intervals, from the knots' q."""
        s = self.fractions[None, :, None]
        return (1 - s) * q[self.intervals, None] + s * q[self.intervals + 1, None]

    def add_rows(self, problem, rows, s):
        q, ix = s["q"], problem.layout.idx
        qs = self.configurations(q)
        k, m, nq = qs.shape
        g, jq = self.constraint.evaluate_many(qs.reshape(k * m, nq))
        size = self.constraint.size
        g, jq = g.reshape(k, m, size), jq.reshape(k, m, size, nq)
        w = self.fractions[None, :, None, None]
        if self.constraint.units == "penalty":      # one row per interval: -sum_s P(q_s) >= 0
            rows.block(self.name, -g.sum(axis=(1, 2))[:, None],
                       lambda: [(ix["q"][self.intervals], -((1 - w) * jq).sum(axis=(1, 2))[:, None]),
                                (ix["q"][self.intervals + 1], -(w * jq).sum(axis=(1, 2))[:, None])],
                       inequality=True)
            return
        # distance rows (NearestDistances): d_(i)(q_s) - d_min >= 0 for every s and slot
        lower = self.constraint.lower
        rows.block(self.name, (g - lower).reshape(k, m * size),
                   lambda: [(ix["q"][self.intervals], ((1 - w) * jq).reshape(k, m * size, nq)),
                            (ix["q"][self.intervals + 1], (w * jq).reshape(k, m * size, nq))],
                   inequality=True)

    def measured(self, problem, q) -> float:
        qs = self.configurations(q)
        return self.judged.shortfall_many(qs.reshape(-1, qs.shape[-1]))


def _same_robot(constraint, robot) -> None:
    if constraint.robot is not robot:
        raise TranscriptionError(f"constraint {constraint.name!r} is for robot "
                                 f"{constraint.robot.name!r}, the trajectory is for {robot.name!r}")


def bounded_rows(sets) -> dict[str, str]:
    """{certificate row: how ``sets`` bound it in the solve, and by which set}
    (:meth:`ConstraintSet.bounded_rows`): what a plan records (``Trajectory.bounded_rows``) and
    its certificate names."""
    out: dict[str, list[str]] = {}
    for cset in sets:
        for row, how in cset.bounded_rows().items():
            out.setdefault(row, []).append(f"{how} ({cset.name})")
    return {row: "; ".join(hows) for row, hows in out.items()}


def distance_constraints(sets) -> list:
    """The minimum-distance constraints of ``sets`` as the user gave them (judged in metres;
    the transcription solves them with their blind band added), one per name, collision model
    and d_min: the rows between knots of a constraint held at the knots too are the same check
    at the knots (they are judged between knots by their set's ``measured``)."""
    out = {}
    for c in sets:
        judged = getattr(c, "judged", None)
        if judged is not None:
            out.setdefault((judged.name, id(judged.model), judged.d_min), judged)
    return list(out.values())


class SetHandle:
    """A set of a transcription: read its rows and violation at x, remove it, or relax it."""

    def __init__(self, problem, cset: ConstraintSet):
        self.problem, self.set = problem, cset

    @property
    def name(self) -> str:
        return self.set.name

    @property
    def blocks(self) -> tuple[str, ...]:
        return self.set.blocks

    @property
    def knots(self) -> np.ndarray:
        return self.set.knots(self.problem)

    def _rows(self, x):
        """(values, inequality mask) of the set's rows at x."""

        if not any(self.set is other for other in self.problem.sets):
            raise TranscriptionError(f"constraint set {self.name!r} was removed from the problem")
        c, *_, ineq = self.problem.nonlinear(x, jacobian=False)
        mask = self.problem.row_owner == self.problem.sets.index(self.set)
        return c[mask], ineq[mask]

    def rows(self, x) -> np.ndarray:
        """The values of the set's rows at x: each row is c = 0, or c >= 0 where
        :meth:`inequalities` says so."""
        return self._rows(x)[0]

    def inequalities(self, x) -> np.ndarray:
        """Which of the set's rows are inequalities c >= 0 (the pattern, the same at every x)."""
        return self._rows(x)[1]

    def violation(self, x) -> float:
        """The set's largest row violation at x (0 when it holds)."""

        c, ineq = self._rows(x)
        return float(row_violation(c, ineq).max(initial=0.0))

    def measured(self, x) -> float | None:
        """The violation in the user's units where the rows are a surrogate (metres short of
        d_min for a collision set; :meth:`ConstraintSet.measured`), None otherwise."""
        return self.set.measured(self.problem, self.problem.layout.get(x, "q"))

    def remove(self) -> None:
        self.problem.remove_set(self.set)

    def relax(self, tolerance: float) -> None:
        """Let the set's rows be off by up to ``tolerance`` in its units: |c| <= tolerance for an
        equality, c >= -tolerance for an inequality (0 restores the set)."""
        self.problem.relax_set(self.set, tolerance)

    def __repr__(self) -> str:
        return f"SetHandle({self.name!r}, blocks {list(self.blocks)})"


DEFAULT_SETS = (Coupling, Euler, ContactKinematics, Integration)

__all__ = ["ConstraintSet", "ContactKinematics", "Coupling", "DEFAULT_SETS", "Euler", "Integration",
           "InterpolatedCollision", "KnotConstraintSet", "SetHandle", "distance_constraints"]
