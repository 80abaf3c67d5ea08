"""Joint torques within the effort limits, as a constraint set of the transcription.

The planner's dynamics are centroidal; the joint torques come afterwards from inverse
dynamics, and the plan certificate checks them against the model's effort limits
(:func:`wholebody.verify.verify_trajectory`). :class:`JointTorqueLimits` puts that check into
the program: at every knot k = 1..N-1 the torques the certificate computes,

    tau_k = [M(q_k) vdot_k + C(q_k, v_k) + g(q_k) - sum_j J_j(q_k)^T w_jk]_joints,
    vdot_k = (v_k - v_k-1) / h_k-1                                  (backward differences)

(DART's inverse dynamics under the plan's contact wrenches w, as
:func:`wholebody.verify.knot_inverse_dynamics`), are held within ``fraction`` of each joint's
effort limit L: rows 1 - tau / (fraction L) >= 0 and 1 + tau / (fraction L) >= 0 [ratio], for
the joints with a finite limit.

Jacobian: in vdot, M(q) (DART's mass matrix), which gives the v_k, v_k-1 and h_k-1 blocks; in
the forces and torques, -J^T (the points' world Jacobians); in v_k also dC/dv, and in q_k the
derivative of the whole, both by forward differences of DART's inverse dynamics (nv + nq + 1
calls a knot, steps of 1e-6: relative errors of about 1e-6, which a linearization for SCP
does not notice; central differences took twice as long). About 0.03 s a Jacobian for Atlas
at 15 knots; what costs is the convex subproblem, whose rows the set fills with dense blocks
(q, v of a knot and v of the one before): :func:`solve_within_limits` adds only the rows of
torques near their limits (measured in ``docs/scenes/monkey_bars.md``).

With rigid loops in the robot (two hands holding one bar, :mod:`wholebody.loops`), the torques
are those of the loops' internal wrenches of least sum of squared torque ratios, tau = P(q)
tau_free: every block of the Jacobian is P times its block without the loop, the q block by
forward differences of the whole (about 3e-5 of a ratio off on the salmon hop, where without
the loop it is 1e-8: P's curvature in q).
"""

from __future__ import annotations

import numpy as np

from .. import dynamics, loops
from ..errors import positive_number
from ..spatial import skew
from ..verify import RESIDUAL_THRESHOLD
from .errors import TranscriptionError
from .sets import ConstraintSet
from .stages import Stage, StageLog, continuation

STEP = 1e-6     # forward-difference step in q [rad or m] and v [rad/s or m/s]
# [m g] the floating-base residual a plan is re-solved within, when asked: 0.8 of what the plan
# certificate allows (wholebody.verify.RESIDUAL_THRESHOLD), so that it passes with a margin
RESIDUAL_BOUND = 0.8 * RESIDUAL_THRESHOLD
# [m g] per entry, the residual held with the torques within their limits, so that the length of
# its force and of its moment about the COM stay within the certificate's 0.05 (physical.RESIDUAL):
# the entries are bounded about the base's origin, and at 0.025 the door's and the salmon hop's
# moments about the COM came to 0.052 and 0.051 m g m (measured; at 0.02, 0.039 and 0.038)
LIMITS_RESIDUAL_BOUND = 0.02
# the fraction of its bound at which a (knot, entry) pair gets its rows (selected_rows)
ROWS_FROM = 0.8


class InverseDynamicsRows(ConstraintSet):
    """Rows -1 <= scale_i x tau_i <= 1 on entries ``joints`` of the generalized forces that
    DART's inverse dynamics gives at knots 1..N-1 (module docstring), for the (knot, entry)
    pairs of ``pairs`` ((N-1, len(joints)) bool over knots 1..N-1; None: all). The shared part
    of :class:`JointTorqueLimits` and :class:`FloatingBaseResidual`."""

    blocks = ("q", "v", "h", "F", "tau")
    loop_weights = None     # (nv - nb,): the robot's rigid loops' internal wrenches chosen by them

    def __init__(self, joints, scale, pairs=None):
        self.joints, self.scale = np.asarray(joints, int), np.asarray(scale, float)
        self.pairs = None if pairs is None else np.asarray(pairs, bool)

    def knots(self, problem) -> np.ndarray:
        return np.arange(1, problem.N)

    def ratios(self, problem, x) -> np.ndarray:
        """(N-1, J) scale x tau at knots 1..N-1 and the entries ``joints`` (for the torque
        limits, tau / (fraction x limit))."""
        s, contacts = problem.state(x, False), _contacts(problem)
        return np.array([self._knot(problem, s, k, contacts)[0][self.joints]
                         for k in range(1, problem.N)]) * self.scale

    def _knot(self, problem, s, k, contacts):
        """(full generalized forces at knot k, its wrenches, vdot, h); ``contacts`` from
        :func:`_contacts`."""
        h = float(s["h"][k - 1, 0])
        vdot = (s["v"][k] - s["v"][k - 1]) / h
        points, grasp = contacts
        wrench = _Wrenches(problem.robot, points, s["F"][k] * problem.mg, s["tau"][k] * problem.mg, grasp,
                           problem.touch_offsets[k], self.loop_weights)
        return wrench.inverse_dynamics(s["q"][k], s["v"][k], vdot), wrench, vdot, h

    def add_rows(self, problem, rows, s):
        ix = problem.layout.idx
        shape = (problem.N - 1, self.joints.size)
        pairs = np.ones(shape, bool) if self.pairs is None else self.pairs
        if pairs.shape != shape:
            raise TranscriptionError(f"the pairs of {self.name!r} have shape {pairs.shape}, expected {shape} "
                                     f"(knots 1..N-1 x its {self.joints.size} entries)")
        contacts = _contacts(problem)
        for k in range(1, problem.N):
            sel = np.flatnonzero(pairs[k - 1])
            if not sel.size:
                continue
            full, wrench, vdot, h = self._knot(problem, s, k, contacts)
            joints, scale = self.joints[sel], self.scale[sel]
            ratio = full[joints] * scale
            values = np.r_[1.0 - ratio, 1.0 + ratio][None]

            def jacobian(k=k, wrench=wrench, vdot=vdot, h=h, joints=joints, scale=scale):
                blocks = self._jacobian(problem, wrench, s["q"][k], s["v"][k], vdot, h)
                sign = np.r_[-scale, scale][:, None]
                out = []
                for name, cols in (("q", ix["q"][k]), ("v", ix["v"][k]), ("v_prev", ix["v"][k - 1]),
                                   ("h", ix["h"][k - 1]), ("F", ix["F"][k]), ("tau", ix["tau"][k])):
                    if cols.size:
                        block = blocks[name][joints]
                        out.append((cols[None], (sign * np.vstack([block, block]))[None]))
                return out

            rows.block(self.name, values, jacobian, inequality=True)

    def _jacobian(self, problem, wrench, q, v, vdot, h) -> dict[str, np.ndarray]:
        """d(full generalized forces)/d(each block) at one knot: (nv, width) each."""
        robot = problem.robot
        mass = wrench.mass_matrix(q)
        base = wrench.inverse_dynamics(q, v, vdot)
        dq = np.empty((robot.nv, robot.nq))
        for i in range(robot.nq):
            e = np.zeros(robot.nq)
            e[i] = STEP
            dq[:, i] = (wrench.inverse_dynamics(q + e, v, vdot) - base) / STEP
        moved = v[:, None] + STEP * np.eye(robot.nv)        # column i: v with v_i moved by STEP
        dv = (wrench.inverse_dynamics_of_velocities(q, moved, vdot) - base[:, None]) / STEP
        jf, jt = wrench.jacobians(q)
        return {"q": dq, "v": dv + mass / h, "v_prev": -mass / h, "h": -(mass @ vdot)[:, None] / h,
                "F": -jf * problem.mg, "tau": -jt * problem.mg}


class JointTorqueLimits(InverseDynamicsRows):
    """|tau_j| <= fraction x effort limit_j at knots 1..N-1 (module docstring), for the
    (knot, joint) pairs of ``pairs`` ((N-1, J) bool over knots 1..N-1 and the joints with a
    finite limit, ``self.joints``; None: all)."""

    name = "joint torque limits"

    def __init__(self, robot, fraction: float = 1.0, pairs=None):
        fraction = positive_number(fraction, "the torque limit fraction", TranscriptionError)
        nb = robot.base_dofs
        limits = robot.effort_limits[nb:]
        joints = np.flatnonzero(np.isfinite(limits) & (limits > 0)) + nb
        if not joints.size:
            raise TranscriptionError(f"robot {robot.name!r} has no finite effort limits: no joint torque "
                                     f"to bound")
        super().__init__(joints, 1.0 / (fraction * robot.effort_limits[joints]), pairs)
        self.fraction = float(fraction)
        if robot.rigid_loops:       # the internal wrenches of least sum of squared torque ratios
            weights = np.full(robot.nv - nb, self.scale.min())
            weights[joints - nb] = self.scale
            self.loop_weights = weights

    def bounded_rows(self) -> dict[str, str]:
        return {"joint torque / effort limit": f"each within {self.fraction:g} of its limit"}


class FloatingBaseResidual(InverseDynamicsRows):
    """The certificate's whole-body floating-base residual held within ``bound`` [m g] at knots
    1..N-1: the same inverse dynamics as :class:`JointTorqueLimits`, its six floating-base
    rows (forces [N] and moments [N m], each divided by ``bound`` m g, as the certificate's
    :data:`wholebody.verify.RESIDUAL_THRESHOLD` compares them). The centroidal transcription
    leaves this residual free (it is O(h): H integrated by Euler and A(q) v at the knots, where
    inverse dynamics differentiates v); holding it makes the knots' whole-body dynamics the
    centroidal one within ``bound``."""

    name = "floating-base residual"

    def __init__(self, robot, bound: float, pairs=None):
        if not robot.has_floating_base:
            raise TranscriptionError(f"robot {robot.name!r} has no floating base: no residual to bound")
        super().__init__(np.arange(6), np.zeros(6), pairs)
        self._mass = robot.mass
        self.bound = bound

    @property
    def bound(self) -> float:
        """[m g] the bound on each entry; set, it holds from the next evaluation of the rows on
        (a continuation may tighten one set in the problem stage by stage)."""
        return self._bound

    @bound.setter
    def bound(self, bound: float) -> None:
        self._bound = positive_number(bound, "the residual bound", TranscriptionError, unit="[m g]")
        self.scale = np.full(6, 1.0 / (self._bound * self._mass * 9.81))

    def bounded_rows(self) -> dict[str, str]:
        held = f"each entry within {self.bound:g} m g (a moment's in m g m)"
        return {"inverse dynamics floating-base residual": held, "floating-base residual force": held,
                "floating-base residual torque about the COM": held}


def _contacts(problem):
    """(body and offset of each contact point, {point number: its torque block}) of a
    transcription: the same at every knot and evaluation, so looked up once per evaluation."""
    points = [problem.robot.point_on_body(p.name) for p in problem.points]
    return points, {j: i for i, j in enumerate(problem.torque_points)}


class _Wrenches:
    """The contact loads of one knot (:data:`wholebody.dynamics.Load`: world forces at their
    points, world torques on their bodies), for DART's dynamics at any pose. A force whose point
    of action is ``offsets`` (P, 3) [m, world] from its contact point (a rolling sphere's, where
    it touches) is applied at the contact point with the torque o x f about it. With
    ``loop_weights``, every generalized force is the one with the robot's rigid loops' internal
    wrenches chosen by :func:`wholebody.loops.projection` at the same pose."""

    def __init__(self, robot, points, forces, torques, grasp, offsets, loop_weights=None):
        self.robot, self.loop_weights = robot, loop_weights
        self.order = sorted(grasp, key=grasp.get)       # the points with a torque, in block order
        self.points = points
        self.offsets = np.asarray(offsets, float)
        self.loads = []
        for j, (body, offset) in enumerate(points):
            torque = torques[grasp[j]] if j in grasp else None
            if np.any(self.offsets[j]):
                torque = np.cross(self.offsets[j], forces[j]) + (0.0 if torque is None else torque)
            self.loads.append((body, np.asarray(offset, float), forces[j], torque))

    def _looped(self, q, forces):
        if self.loop_weights is None:
            return forces
        return loops.projection(self.robot, q, self.loop_weights) @ forces

    def inverse_dynamics(self, q, v, vdot) -> np.ndarray:
        return self._looped(q, dynamics.inverse_dynamics(self.robot, q, v, vdot, self.loads))

    def inverse_dynamics_of_velocities(self, q, velocities, vdot) -> np.ndarray:
        """(nv, M) the generalized forces at each column of ``velocities`` (nv, M)."""
        return self._looped(q, dynamics.generalized_forces(self.robot, q, velocities, vdot, self.loads))

    def mass_matrix(self, q) -> np.ndarray:
        return self._looped(q, dynamics.mass_matrix(self.robot, q))

    def jacobians(self, q) -> tuple[np.ndarray, np.ndarray]:
        """(nv, 3P) J^T of each point's world force (with J_angular^T [o]x where it acts at an
        offset o), and (nv, 3T) J_angular^T of each torque, in
        the order of the transcription's torque points."""
        jacs = dynamics.world_jacobians(self.robot, q, self.points)
        nv = self.robot.nv
        jf = np.hstack([j[3:].T + j[:3].T @ skew(o) for j, o in zip(jacs, self.offsets, strict=True)]) \
            if jacs else np.zeros((nv, 0))
        jt = np.hstack([jacs[j][:3].T for j in self.order]) if self.order else np.zeros((nv, 0))
        return self._looped(q, jf), self._looped(q, jt)


WITHIN_LIMITS = "within the torque limits"       # the name of the stages that add the torque rows


def limit_sets(robot, fraction: float = 1.0, residual_bound: float | None = LIMITS_RESIDUAL_BOUND) -> list:
    """The joint torques within ``fraction`` of their limits, and with ``residual_bound`` [m g]
    (LIMITS_RESIDUAL_BOUND; None: not held) the floating-base residual within it: the sets
    :func:`solve_within_limits` adds, and the scenes' solves within the limits."""
    csets = [JointTorqueLimits(robot, fraction)]
    if residual_bound is not None:
        csets.append(FloatingBaseResidual(robot, residual_bound))
    return csets


def solve_within_limits(problem, x0, threshold: float = ROWS_FROM, rounds: int = 5, method: str = "scp",
                        fraction: float = 1.0, residual_bound: float | None = None, callback=None,
                        log: StageLog | None = None, **options) -> StageLog:
    """Solve ``problem`` with its joint torques within their limits, adding the rows where they
    are needed (:func:`selected_rows`). Every row of the full set costs the convex
    subproblem: with all of them Clarabel took 0.6 s a subproblem on an Atlas swing, against
    0.1 s without. With ``residual_bound`` [m g], the floating-base residual is held within it
    too (:class:`FloatingBaseResidual`). The sets stay in the problem; returns the solves'
    :class:`~.stages.StageLog`, each record called WITHIN_LIMITS."""
    return solve_with_selected_rows(problem, x0, limit_sets(problem.robot, fraction, residual_bound),
                                    threshold, rounds, method, WITHIN_LIMITS, callback, log, **options)


def solve_with_selected_rows(problem, x0, csets, threshold: float = ROWS_FROM, rounds: int = 5,
                             method: str = "scp", name: str | None = None, callback=None,
                             log: StageLog | None = None, **options) -> StageLog:
    """Solve ``problem`` with the sets ``csets``, each with rows only where they are needed
    (:func:`selected_rows`). The sets stay in the problem; returns the solves'
    :class:`~.stages.StageLog`."""
    return continuation(selected_rows(problem, x0, csets, threshold, rounds, name,
                                      {"method": method, **options}), callback, log)


def selected_rows(problem, x0, csets, threshold: float = ROWS_FROM, rounds: int = 5, name: str | None = None,
                  options: dict | None = None, notes: dict | None = None):
    """The stages (:mod:`.stages`) of a solve of ``problem`` with the sets ``csets``
    (:class:`JointTorqueLimits`, :class:`FloatingBaseResidual`), each with rows only where they
    are needed: the (knot, quantity) pairs at least ``threshold`` of their bound at x0; after
    each solve, the pairs over ``threshold`` at the solution join them, and the problem is
    solved again from there, until none is over its bound (at most ``rounds`` solves). Each
    stage is called ``name`` (by default the sets' names), solved with ``options`` and keeps
    ``notes``, and its record gets the number of ``pairs`` with rows. The sets are added to
    the problem first; returns the last record."""
    if isinstance(rounds, bool) or int(rounds) != rounds or rounds < 1:
        raise TranscriptionError(f"rounds must be an integer >= 1, got {rounds}")
    options = dict(options or {})
    for cset in csets:
        cset.pairs = np.abs(cset.ratios(problem, x0)) >= threshold
        problem.add_set(cset)
    name = name or " and ".join(cset.name for cset in csets)
    x = np.asarray(x0, float)
    for _ in range(int(rounds)):
        record = yield Stage(name, problem, x, options, dict(notes or {}))
        result = record.result
        ratios = [np.abs(cset.ratios(problem, result.x)) for cset in csets]
        over = [(r > 1.0 + options.get("tolerance", 1e-6)) & ~cset.pairs
                for r, cset in zip(ratios, csets, strict=True)]
        record.notes["pairs"] = int(sum(cset.pairs.sum() for cset in csets))
        if not result.success or not any(o.any() for o in over):
            break
        for cset, r in zip(csets, ratios, strict=True):
            cset.pairs = cset.pairs | (r >= threshold)
        problem.rows_changed()
        x = result.x
    return record


__all__ = ["LIMITS_RESIDUAL_BOUND", "RESIDUAL_BOUND", "ROWS_FROM", "WITHIN_LIMITS", "FloatingBaseResidual",
           "InverseDynamicsRows", "JointTorqueLimits", "limit_sets", "selected_rows",
           "solve_with_selected_rows", "solve_within_limits"]
