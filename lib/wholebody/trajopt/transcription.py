"""Direct transcription of whole-body planning with centroidal dynamics and full kinematics.

Decision variables (``Layout`` blocks), N knots and N-1 intervals:

=========  =========  ==================================================================
block      shape      meaning [unit]
=========  =========  ==================================================================
``q``      (N, nq)    configurations
``v``      (N, nv)    velocities
``r``      (N, 3)     COM [m]
``rd``     (N, 3)     COM velocity [m/s]
``rdd``    (N, 3)     COM acceleration [m/s^2]
``k``      (N, 3)     angular momentum about the COM [kg m^2/s]
``kd``     (N, 3)     its rate, in units of m g x 1 m
``F``      (N, 3P)    contact force of each of the P scheduled points, in units of m g
``tau``    (N, 3T)    contact torque of each of the T points that allow one
                      (``torque_points``, e.g. a grasping hand), in units of m g x 1 m
``h``      (N-1, 1)   time steps [s]
=========  =========  ==================================================================

Constraints. Linear ones (kept exact in the convex subproblem): Newton's law
m rdd_k = sum_j F_jk + m g at every knot, forces and torques zero out of stance, contact
torques within ``torque_limit`` [N m] per axis when given, bounds (joint limits,
time steps, total time), and whatever a scenario adds (periodicity, symmetry, COM bounds).
Convex: friction cones ||F_xy|| <= mu F_z of every stance force (second-order cones), or with
``friction="pyramid"`` the inscribed pyramid of ``pyramid_edges`` facets as linear rows.
Nonlinear, with analytic Jacobians, as ``c(x) = 0`` or ``c(x) >= 0`` rows:

* kinematic coupling: com(q_k) = r_k and A(q_k) v_k = [k_k; m rd_k] (linear rows over m);
* Euler: kd_k = sum_j (p_j(q_k) - r_k) x F_jk + sum_i tau_ik (units m g x m);
* integration between knots k and k+1, backward Euler for the configuration and for both
  momenta: q_{k+1} ⊖ q_k = h_k v_{k+1}, rd_{k+1} - rd_k = h_k rdd_{k+1},
  (k_{k+1} - k_k) / (m g) = h_k kd_{k+1}; the COM itself is not integrated (r = com(q)).
  This departs from the original planner, which integrated r by the trapezoid rule and tied
  only the angular momentum to A(q) v: measured on walking_trot, that scheme converged with
  A_lin(q) v and m rd 0.45 kg m/s apart (the trapezoid rule lets rd zig-zag) and a DART
  floating-base residual of 2.4 m g. Tying the whole momentum to the motion and integrating
  the momenta only makes the plan consistent with rigid-body dynamics up to the O(h)
  discretization. ``scheme="original"`` keeps the original rows (trapezoid r, angular
  coupling only) for comparison;
* contact schedule: a stance point is on the terrain (z = terrain + radius) and does not slide
  between consecutive stance knots; a swing point clears the terrain by ``clearance`` (one
  height for every swing knot, or a (P, N) array per point and knot).

Cost (convex quadratic): sum_k h0 [(q_k - q_nom)^T Q (q_k - q_nom) + v_k^T Qv v_k +
rdd_k^T Qc rdd_k + F_k^T Q_F F_k] with forces in newtons and h0 the nominal time step, a fixed
weight in time (the final 2014 planner weighted each knot by its own h_k; with h free that
makes the cost non-convex), plus ``Q_joint_acc`` sum_k h0 |(v_{k+1} - v_k) / h0|^2 over the
joints (this project's: without it, finer knots let the optimizer sharpen the landings, and a
plan's rigid-body residual does not shrink with N; ``docs/scenes/littledog.md``). Each of these
is a named term of ``self.costs`` ("posture", "velocity", "COM acceleration", "contact force",
"joint acceleration"); ``add_cost`` adds others (:mod:`.costs`: a terminal posture, per-knot
weights, any term given by its value and gradient), ``remove_cost`` drops one by name.

Scaling (the units in which ``violation()`` reports each set, and in which the solvers'
tolerance of 1e-6 applies), forces being in m g as in the original:

==================================  ============================================
set                                 unit of a row
==================================  ============================================
``com(q) = r``                      m
``A(q) v = H (angular)``            kg m^2/s (the angular momentum itself)
``A(q) v = H (linear)``             m/s (linear momentum over m)
``Euler: k' = sum (p - r) x F``     m g x 1 m
``stance: ...``, ``swing: ...``     m
``integration q``                   rad or m
``integration rd``                  m/s
``integration k``                   m g x 1 m x 1 s (angular momentum over m g)
linear rows (Newton)                m/s^2 over g, i.e. m g per m
a collision set (``MinDistance``)   the larger of its penalty (solved with d_min raised by
                                    the hinge's blind band, ``MinDistance.blind_band``) and
                                    the metres by which a pair is closer than d_min
==================================  ============================================

So 1e-6 is a micrometre, a micro-radian, a micro-m g, or 1e-6 kg m^2/s of angular momentum
(LittleDog's gaits reach 0.003 to 0.013 kg m^2/s): the two angular-momentum sets are not in
the same unit (1e-6 in ``integration k`` is 2.7e-5 kg m^2/s for LittleDog), a known unevenness
left as measured rather than retuned.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .. import knot_kinematics
from ..contact import ContactModelError
from ..errors import DimensionError, WholeBodyError
from ..robot import GRAVITY, Robot
from ..spatial import skews, so3_exps, so3_left_jacobian_inverses, so3_left_jacobians, so3_logs
from .costs import Costs, FactorCost, QuadraticCost
from .layout import Layout, knot_rows
from .rows import RowAssembler

FRICTION_MODELS = {
    "cone": "||F_xy|| <= mu F_z, exact (second-order cones in the convex subproblem)",
    "pyramid": "the inscribed pyramid of pyramid_edges facets, linear rows (F_z >= 0 follows)",
}
SCHEMES = {
    "momentum": "backward Euler for q and both momenta, H = A(q) v, r = com(q) (default)",
    "original": "the 2014 planner: backward Euler for q, rd and k, trapezoid for r, only k = A_ang(q) v",
}


class TranscriptionError(WholeBodyError, ValueError):
    """An ill-posed trajectory problem (names the offending setting)."""


@dataclass
class ContactSchedule:
    """Which contact points are in stance at which knot: ``stance[j, k]`` for point
    ``points[j]`` at knot k."""

    points: list[str]
    stance: np.ndarray

    def check(self, robot: Robot, num_knots: int):
        stance = np.asarray(self.stance, dtype=bool)
        if stance.shape != (len(self.points), num_knots):
            raise DimensionError(f"contact schedule has shape {stance.shape}, expected "
                                 f"({len(self.points)} points, {num_knots} knots)")
        names = {p.name: p for p in robot.all_contact_points()}
        for p in self.points:
            if p not in names:
                raise TranscriptionError(f"unknown contact point {p!r} in the schedule; contact points of "
                                         f"{robot.name}: {sorted(names)}")
        self.stance = stance
        return [names[p] for p in self.points]


def _time_bounds(n: int, h_bounds, total_time) -> tuple[float, float, float, float]:
    """(h_min, h_max, T_min, T_max), checked against each other."""
    h_min, h_max = (float(b) for b in h_bounds)
    t_min, t_max = (float(b) for b in total_time)
    if not 0 < h_min <= h_max:
        raise TranscriptionError(f"time step bounds need 0 < h_min <= h_max, got h_min = {h_min}, "
                                 f"h_max = {h_max}")
    if not 0 <= t_min <= t_max:
        raise TranscriptionError(f"total time bounds need 0 <= T_min <= T_max, got [{t_min}, {t_max}]")
    if (n - 1) * h_min > t_max or (n - 1) * h_max < t_min:
        raise TranscriptionError(f"total time [{t_min}, {t_max}] s cannot be reached with {n - 1} steps "
                                 f"in [{h_min}, {h_max}] s (reachable: [{(n - 1) * h_min}, "
                                 f"{(n - 1) * h_max}])")
    return h_min, h_max, t_min, t_max


class Transcription:
    """The nonlinear program of one planning problem (see the module docstring)."""

    def __init__(self, robot: Robot, num_knots: int, schedule: ContactSchedule, h_bounds, total_time,
                 mu: float = 1.0, clearance=0.01, terrain_height: float = 0.0, q_nominal=None,
                 Q=None, Qv=None, Q_comddot=None, Q_force: float = 0.0, scheme: str = "momentum",
                 friction: str = "cone", pyramid_edges: int = 8, torque_points=(), torque_limit=None,
                 Q_joint_acc: float = 0.0):
        if scheme not in SCHEMES:
            raise TranscriptionError(f"unknown integration scheme {scheme!r}; schemes: {sorted(SCHEMES)}")
        self.scheme = scheme
        if int(num_knots) < 2:
            raise TranscriptionError(f"a trajectory needs at least 2 knots, got {num_knots}")
        n = self.N = int(num_knots)
        self.robot = robot
        self.points = schedule.check(robot, n)
        self.stance = schedule.stance
        h_min, h_max, t_min, t_max = _time_bounds(n, h_bounds, total_time)
        self._contact_settings(mu, friction, pyramid_edges, terrain_height, clearance)
        self.m = robot.mass
        self.mg = robot.mass * 9.81
        self.P = len(self.points)
        self.radius = np.array([p.radius for p in self.points])     # (P,) sphere radius of each point
        self._torque_settings(torque_points, torque_limit)
        self._make_layout()
        self._variable_bounds(h_min, h_max, torque_limit)
        self._lin_rows: list[tuple[np.ndarray, np.ndarray, float, float]] = []
        self._linear_rows(t_min, t_max)
        h0 = 0.5 * (t_min + t_max) / (n - 1) if t_max > 0 else h_min
        self.q_nominal = (robot.nominal_posture() if q_nominal is None
                          else robot.check_configuration(q_nominal))
        self._default_costs(h0, Q, Qv, Q_comddot, Q_force, Q_joint_acc)
        self._knot_constraints: list = []
        self._judged: list = []       # (constraint, knots) reported in their own units by violation()
        self.row_sets = None          # the constraint set of each nonlinear row (after nonlinear())
        self._pattern = None          # (rows, cols, inequality mask) of the nonlinear rows, once known

    def _contact_settings(self, mu, friction, pyramid_edges, terrain_height, clearance) -> None:
        if not (np.isfinite(mu) and mu > 0):
            raise ContactModelError(f"friction coefficient mu must be > 0, got {mu}")
        if friction not in FRICTION_MODELS:
            raise ContactModelError(f"unknown friction model {friction!r}; models: {sorted(FRICTION_MODELS)}")
        if friction == "pyramid" and (int(pyramid_edges) != pyramid_edges or pyramid_edges < 3):
            raise ContactModelError(f"a friction pyramid needs an integer number of edges >= 3, "
                                    f"got {pyramid_edges}")
        self.friction, self.pyramid_edges = friction, int(pyramid_edges)
        self._mu, self.terrain = float(mu), float(terrain_height)
        clearance = np.asarray(clearance, float)
        if clearance.ndim not in (0, 2) or (clearance.ndim == 2 and clearance.shape != self.stance.shape):
            raise DimensionError(f"clearance must be one height or an array of shape {self.stance.shape} "
                                 f"(points x knots), got shape {clearance.shape}")
        if not np.all(np.isfinite(clearance)):
            raise TranscriptionError("clearance must be finite")
        self.clearance = np.broadcast_to(clearance, self.stance.shape).copy()    # (P, N) [m]

    def _torque_settings(self, torque_points, torque_limit) -> None:
        scheduled = [p.name for p in self.points]
        for name in torque_points:
            if name not in scheduled:
                raise TranscriptionError(f"torque point {name!r} is not in the contact schedule; scheduled "
                                         f"points: {scheduled}")
        self.torque_points = [scheduled.index(name) for name in dict.fromkeys(torque_points)]
        if torque_limit is not None and not (np.isfinite(torque_limit) and torque_limit >= 0):
            raise TranscriptionError(f"torque_limit must be a finite number >= 0 [N m] or None, "
                                     f"got {torque_limit}")

    def _make_layout(self) -> None:
        """The variable blocks: per knot q, v, r, rd, rdd, k, kd, F (3 per point), tau (3 per
        torque point); per interval h."""
        robot, n = self.robot, self.N
        L = self.layout = Layout()
        for name, width in (("q", robot.nq), ("v", robot.nv), ("r", 3), ("rd", 3), ("rdd", 3), ("k", 3),
                            ("kd", 3), ("F", 3 * self.P), ("tau", 3 * len(self.torque_points))):
            L.add(name, n, width)
        L.add("h", n - 1, 1)
        self.n = L.size

    def _variable_bounds(self, h_min, h_max, torque_limit) -> None:
        """Joint limits, time-step bounds, no force (or torque) out of stance, torque limits."""
        L = self.layout
        self.lower = np.full(self.n, -np.inf)
        self.upper = np.full(self.n, np.inf)
        self.lower[L.idx["q"]] = self.robot.position_lower
        self.upper[L.idx["q"]] = self.robot.position_upper
        self.lower[L.idx["h"]] = h_min
        self.upper[L.idx["h"]] = h_max
        for j in range(self.P):
            off = ~self.stance[j]
            cols = L.idx["F"][:, 3 * j:3 * j + 3][off]
            self.lower[cols] = 0.0
            self.upper[cols] = 0.0
        for i, j in enumerate(self.torque_points):
            cols = L.idx["tau"][:, 3 * i:3 * i + 3]
            if torque_limit is not None:
                self.lower[cols], self.upper[cols] = -torque_limit / self.mg, torque_limit / self.mg
            self.lower[cols[~self.stance[j]]] = self.upper[cols[~self.stance[j]]] = 0.0

    def _linear_rows(self, t_min, t_max) -> None:
        """Newton, m rdd = Σ F + m g (in m g units); the total time; the pyramid's facets."""
        L, n, P = self.layout, self.N, self.P
        for k in range(n):
            for a in range(3):
                idx = [L.idx["rdd"][k, a]] + [L.idx["F"][k, 3 * j + a] for j in range(P)]
                coef = [1.0 / 9.81] + [-1.0] * P
                target = GRAVITY[a] / 9.81
                self.add_linear(idx, coef, target, target)
        self.add_linear(L.idx["h"].ravel(), np.ones(n - 1), t_min, t_max)
        if self.friction == "pyramid":       # inscribed: d_i . F_xy <= mu cos(pi / k) F_z, k facets
            angles = 2 * np.pi * np.arange(self.pyramid_edges) / self.pyramid_edges
            inscribed = np.cos(np.pi / self.pyramid_edges)
            for fz, fxy, mu_j in self._stance_forces():
                for a in angles:
                    self.add_linear([fxy[0], fxy[1], fz], [np.cos(a), np.sin(a), -mu_j * inscribed],
                                    -np.inf, 0.0)

    def _default_costs(self, h0, Q, Qv, Q_comddot, Q_force, Q_joint_acc) -> None:
        """The named terms of the module docstring's cost."""
        L, robot, n = self.layout, self.robot, self.N
        Q = np.zeros(robot.nq) if Q is None else np.broadcast_to(np.asarray(Q, float), (robot.nq,))
        Qv = np.zeros(robot.nv) if Qv is None else np.broadcast_to(np.asarray(Qv, float), (robot.nv,))
        Qc = np.zeros(3) if Q_comddot is None else np.broadcast_to(np.asarray(Q_comddot, float), (3,))
        every = np.arange(n)
        self.costs = Costs(self.n)
        force = np.zeros(self.n)
        force[L.idx["F"]] = 2 * h0 * Q_force * self.mg**2       # F in m g, weighed in newtons
        for term in (QuadraticCost.tracking("posture", L, "q", every, Q, self.q_nominal, scale=h0),
                     QuadraticCost.tracking("velocity", L, "v", every, Qv, scale=h0),
                     QuadraticCost.tracking("COM acceleration", L, "rdd", every, Qc, scale=h0),
                     QuadraticCost("contact force", force, np.zeros(self.n))):
            self.costs.add(term)
        acc_factor = self._joint_acceleration_factor(Q_joint_acc, h0)
        if acc_factor.shape[0]:
            self.costs.add(FactorCost("joint acceleration", acc_factor))

    @property
    def mu(self) -> float:
        """The friction coefficient of every contact."""
        return self._mu

    @mu.setter
    def mu(self, value: float):
        if self.friction == "pyramid":
            raise ContactModelError("mu of a friction pyramid is built into its linear rows: build the "
                                    "transcription again with the new mu")
        if not (np.isfinite(value) and value > 0):
            raise ContactModelError(f"friction coefficient mu must be > 0, got {value}")
        self._mu = float(value)

    # ------------------------------------------------------------------ problem pieces
    def add_bound(self, block: str, knots, index=None, lower=None, upper=None) -> None:
        """Bound variables: ``lower <= x[block][k, index] <= upper`` at every knot k of
        ``knots`` (an int, a sequence, a range or ``"all"``), for the columns ``index`` of the
        block (an int, a sequence, or None for all; a DOF name of q or v works too). A bound
        left None keeps its present value; setting both equal fixes the variable. The new
        bound replaces the old one, so a bound may also be relaxed."""
        idx = self.layout.idx
        if block not in idx:
            raise TranscriptionError(f"unknown variable block {block!r}; blocks: {sorted(idx)}")
        rows, width = idx[block].shape
        ks = self._bound_knots(block, knots, rows)
        cols = self._bound_columns(block, index, width)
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
    def _bound_knots(block, knots, rows) -> np.ndarray:
        if isinstance(knots, str):
            if knots != "all":
                raise TranscriptionError(f"knots must be knot indices or 'all', got {knots!r}")
            return np.arange(rows)
        ks = knot_rows(knots, rows)
        if ks is None:
            raise TranscriptionError(f"knots {np.atleast_1d(knots).tolist()} of block {block!r} must be "
                                     f"integers in 0..{rows - 1}")
        return ks

    def _bound_columns(self, block, index, width) -> np.ndarray:
        if index is None:
            return np.arange(width)
        names = list(self.robot.dof_names) if block in ("q", "v") else []
        given = np.atleast_1d(index).tolist()
        cols = [names.index(i) if isinstance(i, str) and i in names else i for i in given]
        if not all(isinstance(c, int) and not isinstance(c, bool) and 0 <= c < width for c in cols):
            raise TranscriptionError(f"index {given} of block {block!r} must be column numbers in "
                                     f"0..{width - 1}" + (" or DOF names" if names else ""))
        return np.asarray(cols, int)

    def add_linear(self, idx, coef, lower: float, upper: float):
        """Add the linear constraint lower <= sum coef_i x[idx_i] <= upper."""
        self._linear = None
        self._lin_rows.append((np.asarray(idx, int).ravel(), np.asarray(coef, float).ravel(),
                               float(lower), float(upper)))

    def linear_kinds(self):
        """(A, lower, upper) of :meth:`linear_constraints`, and masks of its rows: the
        equalities, and of the others those with a finite lower and with a finite upper bound."""
        a, lo, hi = self.linear_constraints()
        eq = lo == hi
        return a, lo, hi, eq, np.isfinite(lo) & ~eq, np.isfinite(hi) & ~eq

    def linear_constraints(self):
        """(A sparse (rows, n), lower, upper) of every linear constraint (built once)."""
        if getattr(self, "_linear", None) is not None:
            return self._linear
        rows, cols, vals = [], [], []
        for i, (idx, coef, _, _) in enumerate(self._lin_rows):
            rows += [i] * idx.size
            cols += list(idx)
            vals += list(coef)
        a = sp.csr_matrix((vals, (rows, cols)), shape=(len(self._lin_rows), self.n))
        self._linear = (a, np.array([r[2] for r in self._lin_rows]), np.array([r[3] for r in self._lin_rows]))
        return self._linear

    def cones(self):
        """Index arrays (fz (K,), fxy (K, 2)) and mu (K,) of the K stance forces whose friction
        cones ||x[fxy]|| <= mu x[fz] the solvers keep exact (none with ``friction="pyramid"``:
        its facets are linear rows)."""
        forces = self._stance_forces() if self.friction == "cone" else []
        return (np.array([f[0] for f in forces], dtype=int),
                np.array([f[1] for f in forces], dtype=int).reshape(-1, 2),
                np.array([f[2] for f in forces], float))

    def _stance_forces(self):
        L = self.layout
        out = []
        for k in range(self.N):
            for j in range(self.P):
                if self.stance[j, k]:
                    f = L.idx["F"][k, 3 * j:3 * j + 3]
                    out.append((f[2], f[:2], self.mu))
        return out

    def stance_table(self) -> dict[str, np.ndarray]:
        """{contact point name: stance flags over the knots}, as :func:`~wholebody.verify.
        verify_trajectory` takes them."""
        return {p.name: self.stance[j] for j, p in enumerate(self.points)}

    def _joint_acceleration_factor(self, weight: float, h0: float) -> sp.csr_matrix:
        """D with 1/2 |D x|^2 = sum_k h0 Q_joint_acc |(v_{k+1} - v_k) / h0|^2 over the joints:
        the joint-acceleration term (no rows when the weight is 0)."""
        if not (np.isfinite(weight) and weight >= 0):
            raise TranscriptionError(f"Q_joint_acc must be a finite weight >= 0, got {weight}")
        nb = 6 if self.robot.has_floating_base else 0
        v = self.layout.idx["v"][:, nb:]
        if weight == 0:
            return sp.csr_matrix((0, self.n))
        count = v[1:].size
        rows = np.repeat(np.arange(count), 2)
        cols = np.stack([v[1:].ravel(), v[:-1].ravel()], axis=1).ravel()
        vals = np.tile([1.0, -1.0], count) * np.sqrt(2 * weight * h0) / h0
        return sp.csr_matrix((vals, (rows, cols)), shape=(count, self.n))

    # ------------------------------------------------------------------------ costs
    def add_cost(self, term):
        """Add a named cost term (:mod:`.costs`: QuadraticCost, FactorCost, FunctionCost);
        returns it. A name may be used once."""
        return self.costs.add(term)

    def remove_cost(self, name: str) -> None:
        self.costs.remove(name)

    @property
    def cost_diag(self) -> np.ndarray:
        """The quadratic terms' summed diagonal (the solvers' fast path)."""
        return self.costs.diag

    @property
    def cost_lin(self) -> np.ndarray:
        return self.costs.lin

    @property
    def cost_const(self) -> float:
        return self.costs.const

    @property
    def acc_factor(self) -> sp.csr_matrix:
        """The factor terms stacked: their sum is ½ ||acc_factor x||²."""
        return self.costs.factor

    def cost(self, x) -> float:
        return self.costs.value(x)

    def cost_gradient(self, x) -> np.ndarray:
        return self.costs.gradient(x)

    def cost_terms(self, x) -> dict[str, float]:
        """The cost per term, by name (they sum to :meth:`cost`)."""
        return self.costs.by_name(x)

    # ------------------------------------------------------------------- nonlinear rows
    def nonlinear(self, x, jacobian: bool = True):
        """Values c (m,), the Jacobian as COO triplets (rows, cols, vals), and a mask of the
        rows that are inequalities c >= 0 (the others are c = 0). The sparsity pattern is the
        same for every x. With ``jacobian=False`` vals is None and no Jacobian is computed
        (a line search's trial points need the values only).

        Every set is evaluated for all its knots at once: the kinematics of all knots come from
        :func:`wholebody.knot_kinematics.evaluate`, and the rows of a set are stacked knot
        after knot (measured on the walking trot against a loop over knots asking DART for each
        quantity: 27 -> 2.7 ms with the Jacobian, 8 -> 1.5 ms without). The sets, in order:
        :meth:`_coupling_rows`, :meth:`_euler_rows`, :meth:`_contact_rows`,
        :meth:`_integration_rows`, :meth:`_knot_constraint_rows`."""
        known = self._pattern is not None      # then only values and Jacobian entries are built
        rows = RowAssembler(jacobian or not known, known)      # the first call learns the pattern
        s = self._state(x, rows.jacobian)
        for add in (self._coupling_rows, self._euler_rows, self._contact_rows, self._integration_rows,
                    self._knot_constraint_rows):
            add(rows, s)
        if not known:
            self._pattern, self.row_sets = rows.pattern()
        r, c, ineq = self._pattern
        return rows.values(), r, c, rows.entries(), ineq

    def _state(self, x, jacobian: bool) -> dict:
        """The blocks of x by name, and the kinematics of every knot (with their derivatives
        when the Jacobian is wanted)."""
        L, n = self.layout, self.N
        s = {name: L.get(x, name) for name in ("q", "v", "r", "rd", "rdd", "k", "kd", "h")}
        s["F"] = L.get(x, "F").reshape(n, self.P, 3)
        s["tau"] = L.get(x, "tau").reshape(n, -1, 3)
        s["kin"] = knot_kinematics.evaluate(self.robot, s["q"], self.points, v=s["v"] if jacobian else None,
                                            derivatives=jacobian)
        return s

    def _coupling_rows(self, rows: RowAssembler, s: dict) -> None:
        """The kinematics tied to the centroidal state: com(q) = r and A(q) v = [k; m rd] (the
        linear part only with the "momentum" scheme)."""
        ix, kin, m = self.layout.idx, s["kin"], self.m
        A, D = kin.momentum_matrix, kin.momentum_dq
        rows.block("com(q) = r", kin.com - s["r"], lambda: [(ix["q"], kin.com_dq), (ix["r"], -1.0)])
        Av = np.einsum("nij,nj->ni", A, s["v"])
        rows.block("A(q) v = H (angular)", Av[:, :3] - s["k"],
                   lambda: [(ix["q"], D[:, :3]), (ix["v"], A[:, :3]), (ix["k"], -1.0)])
        if self.scheme == "momentum":
            rows.block("A(q) v = H (linear)", Av[:, 3:] / m - s["rd"],
                       lambda: [(ix["q"], D[:, 3:] / m), (ix["v"], A[:, 3:] / m), (ix["rd"], -1.0)])

    def _euler_rows(self, rows: RowAssembler, s: dict) -> None:
        """Euler's equation about the COM at every knot: k' = Σ_j (p_j(q) - r) × F_j + Σ τ."""
        ix, n, P = self.layout.idx, self.N, self.P
        F, tau, jp = s["F"], s["tau"], s["kin"].points_dq
        lever = s["kin"].points - s["r"][:, None]                   # (N, P, 3)
        torque = np.cross(lever, F).sum(axis=1) + tau.sum(axis=1)

        def jacobian():
            skew_f = skews(F)                                      # (N, P, 3, 3)
            levers = -skews(lever).transpose(0, 2, 1, 3).reshape(n, 3, 3 * P)
            return [(ix["kd"], 1.0), (ix["q"], np.einsum("npij,npjk->nik", skew_f, jp)),
                    (ix["r"], -skew_f.sum(axis=1)), (ix["F"], levers),
                    (ix["tau"], np.broadcast_to(-np.tile(np.eye(3), tau.shape[1]), (n, 3, tau.size // n)))]

        rows.block("Euler: k' = sum (p - r) x F", s["kd"] - torque, jacobian)

    def _contact_rows(self, rows: RowAssembler, s: dict) -> None:
        """The schedule: a stance point on the terrain, z(q) - radius = terrain; not sliding
        between consecutive stance knots, xy(q_k+1) = xy(q_k); a swing point clear of it,
        z(q) - radius - terrain >= clearance."""
        ix, pos, jp = self.layout.idx, s["kin"].points, s["kin"].points_dq
        height = pos[..., 2] - self.radius - self.terrain           # (N, P)
        stance = self.stance.T                                      # (N, P)
        ks, js = np.nonzero(stance)
        rows.block("stance: on the terrain", height[ks, js], lambda: [(ix["q"][ks], jp[ks, js, 2][:, None])])
        ks, js = np.nonzero(stance[1:] & stance[:-1])
        rows.block("stance: no sliding", pos[ks + 1, js, :2] - pos[ks, js, :2],
                   lambda: [(ix["q"][ks + 1], jp[ks + 1, js, :2]), (ix["q"][ks], -jp[ks, js, :2])])
        ks, js = np.nonzero(~stance)
        rows.block("swing: clearance", height[ks, js] - self.clearance.T[ks, js],
                   lambda: [(ix["q"][ks], jp[ks, js, 2][:, None])], inequality=True)

    def _integration_rows(self, rows: RowAssembler, s: dict) -> None:
        """Backward Euler between knots k and k+1 (the rows of interval k): q_k+1 = q_k ⊕ h v_k+1
        (the base rotation in exponential coordinates), rd_k+1 = rd_k + h rdd_k+1,
        k_k+1 = k_k + h k'_k+1; with the "original" scheme also the trapezoid for r."""
        ix, robot = self.layout.idx, self.robot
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
        if self.scheme == "original":
            rows.block("integration r (trapezoid)", r[1:] - r[:-1] - 0.5 * h * (rd[:-1] + rd[1:]),
                       lambda: [(ix["r"][1:], 1.0), (ix["r"][:-1], -1.0), (ix["rd"][:-1], -0.5 * h),
                                (ix["rd"][1:], -0.5 * h), (hi, -0.5 * (rd[:-1] + rd[1:])[..., None])])
        rows.block("integration rd", rd[1:] - rd[:-1] - h * rdd[1:],
                   lambda: [(ix["rd"][1:], 1.0), (ix["rd"][:-1], -1.0), (ix["rdd"][1:], -h),
                            (hi, -rdd[1:, :, None])])
        rows.block("integration k", (kk[1:] - kk[:-1]) / self.mg - h * kd[1:],
                   lambda: [(ix["k"][1:], 1 / self.mg), (ix["k"][:-1], -1 / self.mg), (ix["kd"][1:], -h),
                            (hi, -kd[1:, :, None])])

    def _knot_constraint_rows(self, rows: RowAssembler, s: dict) -> None:
        """Each :mod:`wholebody.constraints` constraint of :meth:`add_constraint`, lower <= g(q)
        <= upper: its equality rows g - lower = 0, its finite bounds as g - lower >= 0 and
        upper - g >= 0."""
        ix, q = self.layout.idx, s["q"]
        for constraint, knots in self._knot_constraints:
            if constraint.num_knots == 1:       # all its knots at once
                ks = np.array([kt[0] for kt in knots])
                g, jq = constraint.evaluate_many(q[ks])
                groups = [(g, [(ix["q"][ks], jq)])]
            else:
                groups = []
                for kt in knots:
                    g, jqs, _ = constraint.evaluate([q[k] for k in kt])
                    jac = [(ix["q"][k][None], jk[None]) for k, jk in zip(kt, jqs, strict=True)]
                    groups.append((g[None], jac))
            lo, up = constraint.lower, constraint.upper
            eq = lo == up
            for g, jac in groups:
                if eq.any():
                    rows.block(constraint.name, (g - lo)[:, eq], lambda: [(c_, m[:, eq]) for c_, m in jac])
                for bound, sign in ((lo, 1.0), (up, -1.0)):
                    keep = ~eq & np.isfinite(bound)
                    if keep.any():
                        rows.block(constraint.name, sign * (g - bound)[:, keep],
                                   lambda: [(c_, sign * m[:, keep]) for c_, m in jac], inequality=True)

    def add_constraint(self, constraint, knots):
        """Impose a :mod:`wholebody.constraints` constraint (bounds ``lower <= g(q) <= upper``,
        its Jacobian) on the configurations of the given knots: for a single-knot constraint a
        list of knot indices (it holds at each), for a multi-knot one a list of knot tuples.
        Its rows form a constraint set named after it."""
        if constraint.num_aux:
            raise TranscriptionError(f"constraint {constraint.name!r} has auxiliary variables, which "
                                     f"trajectories do not support yet")
        if constraint.robot is not self.robot:
            raise TranscriptionError(f"constraint {constraint.name!r} is for robot "
                                     f"{constraint.robot.name!r}, the trajectory is for {self.robot.name!r}")
        out = []
        for ks in knots:
            ks = (ks,) if np.ndim(ks) == 0 else tuple(ks)
            if len(ks) != constraint.num_knots:
                raise TranscriptionError(f"constraint {constraint.name!r} takes {constraint.num_knots} "
                                         f"knot(s), got {ks}")
            for k in ks:
                if not 0 <= int(k) < self.N:
                    raise TranscriptionError(f"knot {k} of constraint {constraint.name!r} is outside "
                                             f"0..{self.N - 1}")
            out.append(tuple(int(k) for k in ks))
        if hasattr(constraint, "with_margin"):
            # A surrogate (the collision penalty) is solved with its blind band added and
            # judged in metres (violation()): a penalty within 1e-6 allows a pair ~0.85 mm
            # inside d_min otherwise.
            self._judged.append((constraint, [k for kt in out for k in kt]))
            constraint = constraint.with_margin(constraint.blind_band(1e-6))
        self._knot_constraints.append((constraint, out))
        self.row_sets = self._pattern = None

    def distance_constraints(self) -> list:
        """The minimum-distance constraints as the user gave them (judged in metres; the
        transcription solves them with their blind band added)."""
        return [constraint for constraint, _ in self._judged]

    def trajectory(self, x):
        """The motion of a solution x as a :class:`~wholebody.trajectory.Trajectory` (forces in
        newtons, torques in N m, H = [k; m rd])."""
        from ..trajectory import Trajectory

        L = self.layout
        t = np.r_[0.0, np.cumsum(L.get(x, "h").ravel())]
        forces = L.get(x, "F").reshape(self.N, self.P, 3) * self.mg
        torques = L.get(x, "tau").reshape(self.N, -1, 3) * self.mg
        return Trajectory(self.robot.name, self.robot.dof_names, t, L.get(x, "q"), L.get(x, "v"),
                          L.get(x, "r"), L.get(x, "rd"), np.c_[L.get(x, "k"), self.m * L.get(x, "rd")],
                          {p.name: forces[:, j] for j, p in enumerate(self.points)},
                          {self.points[j].name: torques[:, i] for i, j in enumerate(self.torque_points)},
                          self.stance_table(), self.mu, self.terrain)

    def violation(self, x, nonlinear=None) -> dict[str, float]:
        """Largest violation of each constraint set at x, in the scaled units above
        (``nonlinear``: the output of :meth:`nonlinear` at x, if already computed)."""
        c, _, _, _, ineq = self.nonlinear(x) if nonlinear is None else nonlinear
        a, lo, hi = self.linear_constraints()
        ax = a @ x
        violation = row_violation(c, ineq)
        out = {name: float(violation[self.row_sets == name].max()) for name in dict.fromkeys(self.row_sets)}
        out["linear constraints"] = float(np.maximum(0, np.maximum(lo - ax, ax - hi)).max(initial=0.0))
        out["variable bounds"] = float(np.maximum(0, np.maximum(self.lower - x, x - self.upper)).max())
        fz, fxy, mu = self.cones()
        cone_excess = np.linalg.norm(x[fxy], axis=1) - mu * x[fz]
        out["friction cones"] = float(np.maximum(0.0, cone_excess).max(initial=0.0))
        q = self.layout.get(x, "q")
        for constraint, knots in self._judged:
            out[constraint.name] = max(out.get(constraint.name, 0.0), constraint.shortfall_many(q[knots]))
        return out


def row_violation(c, ineq) -> np.ndarray:
    """Violation of each nonlinear row: |c| for an equality, max(0, -c) for c >= 0."""
    return np.where(ineq, np.maximum(0.0, -c), np.abs(c))


def smooth_cone_rows(x, fz, fxy, mu):
    """The friction cones (:meth:`Transcription.cones`) as smooth rows mu^2 F_z^2 - |F_xy|^2
    >= 0 (for solvers without second-order cones; F_z >= 0 must hold besides): their values
    (K,) and their derivatives (K, 3) with respect to x[fz], x[fxy[:, 0]], x[fxy[:, 1]]."""
    values = mu**2 * x[fz] ** 2 - (x[fxy] ** 2).sum(axis=1)
    return values, np.c_[2 * mu**2 * x[fz], -2 * x[fxy]]


__all__ = ["ContactSchedule", "Transcription", "TranscriptionError", "row_violation", "smooth_cone_rows"]
