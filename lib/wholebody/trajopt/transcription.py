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

Contacts. Each stance point is paired, knot by knot, with a surface of the environment
(:mod:`wholebody.surfaces`, given in the :class:`ContactSchedule`): a plane at any height and
tilt with its own mu, or a bar that a hand grasps. Stance knots given no surface are on the
ground, the level plane at ``terrain_height`` with friction ``mu``.

Constraints. Linear ones (kept exact in the convex subproblem), in named linear sets
(:meth:`Transcription.linear_set`): Newton's law m rdd_k = sum_j F_jk + m g at every knot,
the total time, the grasp torques in their bars' bounds (bar frame), the joints' acceleration
limits (:meth:`Transcription.add_joint_acceleration_limits`), and whatever a scenario adds
(periodicity, symmetry); bounds (joint limits, time steps, forces and torques zero out of
stance, ``torque_limit`` [N m] per axis for ``torque_points``, :meth:`Transcription.add_bound`).
Convex (:mod:`.cones`): the friction cone of every stance force on a plane, around its normal
(second-order cones), or with ``friction="pyramid"`` the inscribed pyramid of
``pyramid_edges`` facets as linear rows; the force bound of every grasp.
Nonlinear, with analytic Jacobians, as ``c(x) = 0`` or ``c(x) >= 0`` rows, in the constraint
sets of ``self.sets`` (:mod:`.sets`, each with its equation; :meth:`Transcription.add_set`
adds one and returns a handle that reads, removes or relaxes it):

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
* contact kinematics: a stance point on its surface (a plane: n . p = n . o + radius; a bar: on
  its axis, within its length), not sliding between consecutive stance knots on the same
  surface; a swing point clears the ground by ``clearance`` (one height for every swing knot,
  or a (P, N) array per point and knot, -inf for none);
* the :mod:`wholebody.constraints` constraints of :meth:`Transcription.add_constraint` at their
  knots, and collision between knots (:meth:`Transcription.add_interpolated_collision`).

Cost (convex quadratic): sum_k h0 [(q_k - q_nom)^T Q (q_k - q_nom) + v_k^T Qv v_k +
rdd_k^T Qc rdd_k + F_k^T Q_F F_k] with forces in newtons and h0 the nominal time step, a fixed
weight in time (the final 2014 planner weighted each knot by its own h_k; with h free that
makes the cost non-convex), plus ``Q_joint_acc`` sum_k h0 |(v_{k+1} - v_k) / h0|^2 over the
joints (this project's: without it, finer knots let the optimizer sharpen the landings, and a
plan's rigid-body residual does not shrink with N; ``docs/scenes/littledog.md``) and
``Q_base_acc`` the same over the floating base's six velocities (Atlas's pelvis otherwise
swings its angular velocity back and forth within two steps; ``docs/scenes/atlas_running.md``),
each one weight or one per velocity.
Each of these is a named term of ``self.costs`` ("posture", "velocity", "COM acceleration",
"contact force", "joint acceleration", "base acceleration"); ``add_cost`` adds others
(:mod:`.costs`: a terminal posture, per-knot weights, any term given by its value and
gradient), ``remove_cost`` drops one by name.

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
friction cones, grasp force bounds  m g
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
from ..surfaces import Bar, Plane, check_surface, index_of
from ..trajectory import SceneInfo, Trajectory
from .cones import ConeGroup
from .costs import Costs, FactorCost, QuadraticCost
from .layout import Layout, knot_rows
from .rows import RowAssembler
from .sets import DEFAULT_SETS, ConstraintSet, InterpolatedCollision, KnotConstraintSet, SetHandle

FRICTION_MODELS = {
    "cone": "||F_xy|| <= mu F_z, exact (second-order cones in the convex subproblem)",
    "pyramid": "the inscribed pyramid of pyramid_edges facets, linear rows (F_z >= 0 follows)",
}
SCHEMES = {
    "momentum": "backward Euler for q and both momenta, H = A(q) v, r = com(q) (default)",
    "original": "the 2014 planner: backward Euler for q, rd and k, trapezoid for r, only k = A_ang(q) v",
}


NEWTON = "Newton: m rdd = sum F + m g"


class TranscriptionError(WholeBodyError, ValueError):
    """An ill-posed trajectory problem (names the offending setting)."""


@dataclass
class ContactSchedule:
    """Which contact points are in stance at which knot: ``stance[j, k]`` for point
    ``points[j]`` at knot k, and on which surface (:mod:`wholebody.surfaces`): ``surfaces``
    maps a point to one surface for all its stance knots, or to a list of (surface, knots)
    pairs, knots 0-based. Stance knots left out are on the transcription's ground.

    ``unscheduled`` maps a point to (plane, knots): at those knots (swing knots of ``stance``)
    the solver decides whether the point touches the plane, through complementarity between
    its gap and its normal force (:class:`~.complementarity.Complementarity`)."""

    points: list[str]
    stance: np.ndarray
    surfaces: dict | None = None
    unscheduled: dict | None = None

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

    def unscheduled_table(self) -> list[tuple[int, Plane, np.ndarray]]:
        """(point number, plane, knots) of each unscheduled contact, checked: a scheduled
        point, a plane, swing knots in range."""
        out = []
        for point, entry in dict(self.unscheduled or {}).items():
            if point not in self.points:
                raise TranscriptionError(f"unscheduled contact of {point!r}, which is not in the schedule; "
                                         f"scheduled points: {list(self.points)}")
            surface, knots = entry if isinstance(entry, tuple | list) and len(entry) == 2 else (entry, None)
            if surface is None:
                raise TranscriptionError(f"unscheduled contact of {point!r} has no surface: give the plane "
                                         f"it may touch, as {{{point!r}: (plane, knots)}}")
            check_surface(surface, f"the surface of the unscheduled contact of {point!r}")
            if not isinstance(surface, Plane):
                raise TranscriptionError(f"an unscheduled contact is with a plane; {point!r} was given "
                                         f"{type(surface).__name__} {surface.name!r}")
            n = self.stance.shape[1]
            ks = None if knots is None else knot_rows(list(knots), n)
            if ks is None or ks.size == 0:
                raise TranscriptionError(f"the knots of the unscheduled contact of {point!r} must be a "
                                         f"non-empty list of integers in 0..{n - 1}, got {knots!r}")
            j = self.points.index(point)
            scheduled = ks[self.stance[j, ks]]
            if scheduled.size:
                raise TranscriptionError(f"{point!r} is scheduled in stance at knots {scheduled.tolist()}, "
                                         f"where its contact was to be unscheduled: the solver decides "
                                         f"contact only at swing knots")
            out.append((j, surface, np.unique(ks)))
        return out

    def surface_table(self, ground) -> tuple[list, np.ndarray]:
        """(surfaces, index (P, N)): the distinct surfaces, the ground first, and the surface
        of each point at each knot (-1 at swing knots)."""
        surfaces, index = [ground], np.where(self.stance, 0, -1)
        given = dict(self.surfaces or {})
        unknown = sorted(set(given) - set(self.points))
        if unknown:
            raise TranscriptionError(f"surfaces given for {unknown}, which are not in the schedule; "
                                     f"scheduled points: {list(self.points)}")
        for point, entries in given.items():
            j = self.points.index(point)
            entries = [(entries, np.flatnonzero(self.stance[j]))] if not isinstance(entries, list | tuple) \
                else entries
            named = np.full(self.stance.shape[1], None, dtype=object)
            for surface, knots in entries:
                check_surface(surface, f"the surface of {point!r}")
                ks = knot_rows(list(knots), self.stance.shape[1])
                if ks is None:
                    raise TranscriptionError(f"knots {list(knots)} of {point!r} on {surface.name!r} must be "
                                             f"integers in 0..{self.stance.shape[1] - 1}")
                swing = ks[~self.stance[j, ks]]
                if swing.size:
                    raise TranscriptionError(f"{point!r} is put on {surface.name!r} at knots "
                                             f"{swing.tolist()}, where the schedule has it in swing")
                for k in ks:
                    if named[k] is not None and named[k] is not surface:
                        raise TranscriptionError(f"{point!r} is scheduled on two surfaces at knot {k}: "
                                                 f"{named[k].name!r} and {surface.name!r}")
                    named[k] = surface
                if index_of(surface, surfaces) < 0:
                    surfaces.append(surface)
                index[j, ks] = index_of(surface, surfaces)
        return surfaces, index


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
                 Q_joint_acc: float = 0.0, Q_base_acc: float = 0.0):
        if scheme not in SCHEMES:
            raise TranscriptionError(f"unknown integration scheme {scheme!r}; schemes: {sorted(SCHEMES)}")
        self.scheme = scheme
        if int(num_knots) < 2:
            raise TranscriptionError(f"a trajectory needs at least 2 knots, got {num_knots}")
        n = self.N = int(num_knots)
        self.robot = robot
        self.scene = SceneInfo()        # set by the scene's builder, copied into its plans
        self.points = schedule.check(robot, n)
        self.stance = schedule.stance
        h_min, h_max, t_min, t_max = _time_bounds(n, h_bounds, total_time)
        self._contact_settings(mu, friction, pyramid_edges, terrain_height, clearance)
        self.surfaces, self.surface_index = schedule.surface_table(self.ground)
        self.unscheduled = schedule.unscheduled_table()
        self.may_touch = np.zeros_like(self.stance)       # (P, N): unscheduled contact knots
        for j, _, ks in self.unscheduled:
            self.may_touch[j, ks] = True
            self.clearance[j, ks] = -np.inf               # a point that may land need not clear
        self.m = robot.mass
        self.mg = robot.mass * 9.81
        self.P = len(self.points)
        self.radius = np.array([p.radius for p in self.points])     # (P,) sphere radius of each point
        self._torque_settings(torque_points, torque_limit)
        self._make_layout()
        self._variable_bounds(h_min, h_max, torque_limit)
        self._lin_rows: list[tuple[np.ndarray, np.ndarray, float, float, str]] = []
        self._linear_rows(t_min, t_max)
        h0 = 0.5 * (t_min + t_max) / (n - 1) if t_max > 0 else h_min
        self.q_nominal = (robot.nominal_posture() if q_nominal is None
                          else robot.check_configuration(q_nominal))
        self._default_costs(h0, Q, Qv, Q_comddot, Q_force, Q_joint_acc, Q_base_acc)
        self.sets: list[ConstraintSet] = [make() for make in DEFAULT_SETS]
        if self.unscheduled:
            from .complementarity import Complementarity

            self.sets.append(Complementarity())
        self._bands: dict[int, float] = {}       # id(set): its relaxation band
        self.row_sets = None          # the row group name of each nonlinear row (after nonlinear())
        self.row_owner = None         # the index in self.sets of each row's set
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
        self.terrain = float(terrain_height)
        self.ground = Plane.ground(self.terrain, mu)
        clearance = np.asarray(clearance, float)
        if clearance.ndim not in (0, 2) or (clearance.ndim == 2 and clearance.shape != self.stance.shape):
            raise DimensionError(f"clearance must be one height or an array of shape {self.stance.shape} "
                                 f"(points x knots), got shape {clearance.shape}")
        if np.any(np.isnan(clearance) | (clearance == np.inf)):
            raise TranscriptionError("clearance must be finite, or -inf where a swing point need not clear "
                                     "the ground")
        self.clearance = np.broadcast_to(clearance, self.stance.shape).copy()    # (P, N) [m]

    def _torque_settings(self, torque_points, torque_limit) -> None:
        """The points with a torque block: those named in ``torque_points`` (a torque within
        ``torque_limit`` per world axis at their stance knots), then every point that grasps a
        bar at some knot (its torque in the bar's box there, :meth:`_grasp_torque_rows`)."""
        scheduled = [p.name for p in self.points]
        for name in torque_points:
            if name not in scheduled:
                raise TranscriptionError(f"torque point {name!r} is not in the contact schedule; scheduled "
                                         f"points: {scheduled}")
        if torque_limit is not None and not (np.isfinite(torque_limit) and torque_limit >= 0):
            raise TranscriptionError(f"torque_limit must be a finite number >= 0 [N m] or None, "
                                     f"got {torque_limit}")
        self._declared_torque = [scheduled.index(name) for name in dict.fromkeys(torque_points)]
        self.on_bar = np.array([[i >= 0 and isinstance(self.surfaces[i], Bar) for i in row]
                                for row in self.surface_index], bool).reshape(self.stance.shape)
        grasping = [j for j in range(self.P) if self.on_bar[j].any()]
        self.torque_points = list(dict.fromkeys(self._declared_torque + grasping))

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
            off = ~(self.stance[j] | self.may_touch[j])
            cols = L.idx["F"][:, 3 * j:3 * j + 3][off]
            self.lower[cols] = 0.0
            self.upper[cols] = 0.0
        for i, j in enumerate(self.torque_points):
            cols = L.idx["tau"][:, 3 * i:3 * i + 3]
            declared = j in self._declared_torque
            if declared and torque_limit is not None:
                self.lower[cols], self.upper[cols] = -torque_limit / self.mg, torque_limit / self.mg
            free = self.stance[j] & (self.on_bar[j] | declared)
            self.lower[cols[~free]] = self.upper[cols[~free]] = 0.0

    def _linear_rows(self, t_min, t_max) -> None:
        """Newton, m rdd = Σ F + m g (in m g units); the total time; the pyramid's facets; the
        grasp torques in their bars' boxes."""
        L, n, P = self.layout, self.N, self.P
        for k in range(n):
            for a in range(3):
                idx = [L.idx["rdd"][k, a]] + [L.idx["F"][k, 3 * j + a] for j in range(P)]
                coef = [1.0 / 9.81] + [-1.0] * P
                target = GRAVITY[a] / 9.81
                self.add_linear(idx, coef, target, target, NEWTON)
        self.add_linear(L.idx["h"].ravel(), np.ones(n - 1), t_min, t_max, "total time")
        if self.friction == "pyramid":
            self._pyramid_rows()
        self._grasp_torque_rows()

    def _pyramid_rows(self) -> None:
        """The inscribed pyramid of each plane contact's cone s = M F (:mod:`.cones`):
        cos(a) s1 + sin(a) s2 <= cos(pi / k) s0 for k facet angles a."""
        angles = 2 * np.pi * np.arange(self.pyramid_edges) / self.pyramid_edges
        inscribed = np.cos(np.pi / self.pyramid_edges)
        for cols, surface in self._stance_contacts(Plane):
            m = surface.force_cone()[0]
            for a in angles:
                self.add_linear(cols, np.cos(a) * m[1] + np.sin(a) * m[2] - inscribed * m[0], -np.inf, 0.0,
                                "friction pyramids")

    def _grasp_torque_rows(self) -> None:
        """|B tau| <= bound in the bar frame B at every knot a point grasps a bar (over m g)."""
        L = self.layout
        for i, j in enumerate(self.torque_points):
            for k in np.flatnonzero(self.on_bar[j]):
                frame, bound = self.surfaces[self.surface_index[j, k]].torque_box()
                cols = L.idx["tau"][k, 3 * i:3 * i + 3]
                for axis, b in zip(frame, bound / self.mg, strict=True):
                    self.add_linear(cols, axis, -b, b, "grasp torque bounds")

    def _stance_contacts(self, kind=None):
        """(force columns (3,), surface) of every point and knot where a force may act, knot
        after knot: the stance knots, then the unscheduled contacts' knots (only those on
        surfaces of type ``kind`` when given)."""
        for k in range(self.N):
            for j in range(self.P):
                i = self.surface_index[j, k]
                if i >= 0 and (kind is None or isinstance(self.surfaces[i], kind)):
                    yield self.layout.idx["F"][k, 3 * j:3 * j + 3], self.surfaces[i]
        for j, surface, ks in self.unscheduled:
            if kind is None or isinstance(surface, kind):
                for k in ks:
                    yield self.layout.idx["F"][k, 3 * j:3 * j + 3], surface

    def stance_groups(self, held: bool = False):
        """(surface, knots (R,), points (R,)) of the stance pairs on each surface, knot after
        knot; with ``held`` the pairs (k, j) with point j on the same surface at k and k+1."""
        st = self.surface_index.T                                   # (N, P)
        if held:
            ks, js = np.nonzero((st[1:] == st[:-1]) & (st[1:] >= 0))
        else:
            ks, js = np.nonzero(st >= 0)
        sid = st[ks, js]
        for i in np.unique(sid):
            sel = sid == i
            yield self.surfaces[i], ks[sel], js[sel]

    def _default_costs(self, h0, Q, Qv, Q_comddot, Q_force, Q_joint_acc, Q_base_acc) -> None:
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
        for name, weight, dofs in (("joint acceleration", Q_joint_acc, "joints"),
                                   ("base acceleration", Q_base_acc, "base")):
            factor = self._acceleration_factor(weight, h0, dofs)
            if factor.shape[0]:
                self.costs.add(FactorCost(name, factor))

    @property
    def mu(self) -> float:
        """The friction coefficient of the ground (other surfaces carry their own)."""
        return self.ground.mu

    @mu.setter
    def mu(self, value: float):
        if self.friction == "pyramid":
            raise ContactModelError("mu of a friction pyramid is built into its linear rows: build the "
                                    "transcription again with the new mu")
        if not (np.isfinite(value) and value > 0):
            raise ContactModelError(f"friction coefficient mu must be > 0, got {value}")
        self.ground = self.surfaces[0] = Plane.ground(self.terrain, value)

    # ------------------------------------------------------------------ problem pieces
    def add_bound(self, block: str, knots, index=None, lower=None, upper=None) -> None:
        """Bound variables: ``lower <= x[block][k, index] <= upper`` at every knot k of
        ``knots`` (an int, a sequence, a range or ``"all"``), for the columns ``index`` of the
        block (an int, a sequence, or None for all; a DOF name of q or v works too, and a
        contact point's name stands for its three columns of F or tau). A bound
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
        """Column numbers of ``index``: numbers, DOF names of q or v, or contact point names of
        F and tau (their three columns)."""
        if index is None:
            return np.arange(width)
        names = self._column_names(block)
        given = np.atleast_1d(index).tolist()
        cols = []
        for i in given:
            named = names.get(i, []) if isinstance(i, str) else [i]
            cols += named
            if not named or not all(isinstance(c, int) and not isinstance(c, bool) and 0 <= c < width
                                    for c in named):
                kinds = {"q": " or DOF names", "v": " or DOF names", "F": " or contact point names",
                         "tau": " or torque point names"}
                raise TranscriptionError(f"index {given} of block {block!r} must be column numbers in "
                                         f"0..{width - 1}" + kinds.get(block, ""))
        return np.asarray(cols, int)

    def _column_names(self, block) -> dict[str, list[int]]:
        if block in ("q", "v"):
            return {name: [i] for i, name in enumerate(self.robot.dof_names)}
        if block == "F":
            return {p.name: [3 * j, 3 * j + 1, 3 * j + 2] for j, p in enumerate(self.points)}
        if block == "tau":
            return {self.points[j].name: [3 * i, 3 * i + 1, 3 * i + 2]
                    for i, j in enumerate(self.torque_points)}
        return {}

    def add_linear(self, idx, coef, lower: float, upper: float, name: str = "linear constraints"):
        """Add the linear constraint lower <= sum coef_i x[idx_i] <= upper, to the linear set
        ``name`` (:meth:`linear_set` gives its handle)."""
        idx, coef = np.asarray(idx, int).ravel(), np.asarray(coef, float).ravel()
        if idx.shape != coef.shape or idx.size == 0 or idx.min() < 0 or idx.max() >= self.n:
            raise TranscriptionError(f"linear row of {name!r}: needs as many coefficients as columns, "
                                     f"columns in 0..{self.n - 1}; got {idx.size} columns, {coef.size} "
                                     f"coefficients")
        if np.isnan(lower) or np.isnan(upper) or lower > upper or not np.all(np.isfinite(coef)):
            raise TranscriptionError(f"linear row of {name!r}: needs finite coefficients and lower <= "
                                     f"upper, got [{lower}, {upper}]")
        self._linear = None
        self._lin_rows.append((idx, coef, float(lower), float(upper), str(name)))
        return LinearSetHandle(self, str(name))

    def add_joint_acceleration_limits(self, limit, name: str = "joint acceleration limits"
                                      ) -> LinearSetHandle:
        """Every joint's acceleration by backward differences within ``limit`` [rad/s^2 or
        m/s^2; one value, or one per joint, the floating base left free]: -a_j h_k <= v_{k+1,j}
        - v_{k,j} <= a_j h_k for every interval k, linear in v and h (kept exact in the convex
        subproblem). Without it the centroidal transcription lets a limb's velocity jump within
        one step (no force acts on a swinging foot), and such a jump does not shrink with the
        step: the rigid-body residual of the plan then does not shrink with N
        (``docs/scenes/atlas_running.md``). Returns the rows' handle."""
        return self._acceleration_limits(limit, "joints", name)

    def add_base_acceleration_limits(self, limit, name: str = "base acceleration limits"
                                     ) -> LinearSetHandle:
        """The same rows as :meth:`add_joint_acceleration_limits` on the floating base's
        velocities (one value, or one per base velocity in the robot's order: for a free joint
        the angular ones [rad/s^2] first, then the linear ones [m/s^2]). The joints' limits
        leave the pelvis free to whip round within one step where no force acts, which the
        centroidal model does not see either. Returns the rows' handle."""
        return self._acceleration_limits(limit, "base", name)

    def _acceleration_limits(self, limit, dofs: str, name: str) -> LinearSetHandle:
        v = self._velocity_columns(dofs)
        count = v.shape[1]
        what = {"joints": "joint", "base": "base"}[dofs]
        if count == 0:
            raise TranscriptionError(f"robot {self.robot.name!r} has no {what} velocities to bound")
        a = np.asarray(limit, float)
        if a.ndim == 0:
            a = np.full(count, float(a))
        if a.shape != (count,) or not np.all(np.isfinite(a) & (a > 0)):
            raise TranscriptionError(f"a {what} acceleration limit is one value or {count} values (one per "
                                     f"{what} velocity), each finite and > 0; "
                                     f"got {np.asarray(limit).tolist()}")
        h = self.layout.idx["h"][:, 0]
        for k in range(self.N - 1):
            for j in range(count):
                cols = [v[k + 1, j], v[k, j], h[k]]
                self.add_linear(cols, [1.0, -1.0, -a[j]], -np.inf, 0.0, name)
                self.add_linear(cols, [1.0, -1.0, a[j]], 0.0, np.inf, name)
        return LinearSetHandle(self, name)

    def linear_set(self, name: str) -> LinearSetHandle:
        """The handle of the linear rows named ``name``."""
        names = self.linear_names()
        if name not in names:
            raise TranscriptionError(f"no linear set {name!r}; linear sets: {names}")
        return LinearSetHandle(self, name)

    def linear_excess(self, x) -> np.ndarray:
        """How far each linear row is outside its bounds at x (0 where it holds)."""
        a, lo, hi = self.linear_constraints()
        ax = a @ x
        return np.maximum(0, np.maximum(lo - ax, ax - hi))

    def linear_names(self) -> list[str]:
        return list(dict.fromkeys(r[4] for r in self._lin_rows))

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
        for i, (idx, coef, *_) in enumerate(self._lin_rows):
            rows += [i] * idx.size
            cols += list(idx)
            vals += list(coef)
        a = sp.csr_matrix((vals, (rows, cols)), shape=(len(self._lin_rows), self.n))
        self._linear = (a, np.array([r[2] for r in self._lin_rows]), np.array([r[3] for r in self._lin_rows]))
        return self._linear

    def cones(self) -> list[ConeGroup]:
        """The second-order cones the solvers keep exact (:mod:`.cones`): the friction cone of
        every stance force on a plane, around the plane's normal (none with
        ``friction="pyramid"``: its facets are linear rows), and the force bound of every grasp."""
        planes, grasps = [], []
        for cols, surface in self._stance_contacts():
            m, o = surface.force_cone()
            if isinstance(surface, Bar):
                grasps.append((cols, m, o / self.mg))
            elif self.friction == "cone":
                planes.append((cols, m, o))
        return [ConeGroup.stack("friction cones", planes, 3),
                ConeGroup.stack("grasp force bounds", grasps, 4)]

    def stance_table(self) -> dict[str, np.ndarray]:
        """{contact point name: stance flags over the knots}, as :func:`~wholebody.verify.
        verify_trajectory` takes them."""
        return {p.name: self.stance[j] for j, p in enumerate(self.points)}

    def _velocity_columns(self, dofs: str) -> np.ndarray:
        """(N, count) the variables of the velocities of ``dofs``: "joints" or "base" (the
        floating base's)."""
        nb = self.robot.base_dofs
        return self.layout.idx["v"][:, nb:] if dofs == "joints" else self.layout.idx["v"][:, :nb]

    def _acceleration_factor(self, weight, h0: float, dofs: str) -> sp.csr_matrix:
        """D with 1/2 |D x|^2 = sum_k h0 sum_j w_j ((v_{k+1,j} - v_{k,j}) / h0)^2 over the
        velocities j of ``dofs``, "joints" (Q_joint_acc) or "base" (the floating base's,
        Q_base_acc), ``weight`` one w for all or one per velocity: an acceleration term (no
        rows when every weight is 0)."""
        label = {"joints": "Q_joint_acc", "base": "Q_base_acc"}[dofs]
        v = self._velocity_columns(dofs)
        w = np.asarray(weight, float)
        if w.ndim == 0:
            w = np.full(v.shape[1], float(w))
        if w.shape != (v.shape[1],) or not np.all(np.isfinite(w) & (w >= 0)):
            raise TranscriptionError(f"{label} must be a finite weight >= 0 (one, or {v.shape[1]}: one per "
                                     f"velocity), got {np.asarray(weight).tolist()}")
        if not w.any():
            return sp.csr_matrix((0, self.n))
        count = v[1:].size
        rows = np.repeat(np.arange(count), 2)
        cols = np.stack([v[1:].ravel(), v[:-1].ravel()], axis=1).ravel()
        scale = np.repeat(np.tile(np.sqrt(2 * w * h0) / h0, v.shape[0] - 1), 2)
        vals = np.tile([1.0, -1.0], count) * scale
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

        The rows are those of ``self.sets`` (:mod:`.sets`), in order, each set evaluated for
        all its knots at once: the kinematics of all knots come from
        :func:`wholebody.knot_kinematics.evaluate`, and the rows of a set are stacked knot
        after knot (measured on the walking trot against a loop over knots asking DART for each
        quantity: 27 -> 2.7 ms with the Jacobian, 8 -> 1.5 ms without)."""
        known = self._pattern is not None      # then only values and Jacobian entries are built
        rows = RowAssembler(jacobian or not known, known)      # the first call learns the pattern
        s = self._state(x, rows.jacobian)
        for i, cset in enumerate(self.sets):
            rows.begin(i, self._bands.get(id(cset), 0.0))
            cset.add_rows(self, rows, s)
        if not known:
            self._pattern, self.row_sets, self.row_owner = rows.pattern()
        r, c, ineq = self._pattern
        return rows.values(), r, c, rows.entries(), ineq

    def _state(self, x, jacobian: bool) -> dict:
        """The blocks of x by name, and the kinematics of every knot (with their derivatives
        when the Jacobian is wanted)."""
        L, n = self.layout, self.N
        s = {name: L.get(x, name) for name in L.names()}
        s["F"] = L.get(x, "F").reshape(n, self.P, 3)
        s["tau"] = L.get(x, "tau").reshape(n, -1, 3)
        s["kin"] = knot_kinematics.evaluate(self.robot, s["q"], self.points, v=s["v"] if jacobian else None,
                                            derivatives=jacobian)
        return s

    # --------------------------------------------------------------------- constraint sets
    def add_set(self, cset: ConstraintSet) -> SetHandle:
        """Add a nonlinear constraint set (:class:`~.sets.ConstraintSet`); returns its handle."""
        if not isinstance(cset, ConstraintSet):
            raise TranscriptionError(f"a constraint set must be a ConstraintSet, got {type(cset).__name__}")
        unknown = sorted(set(cset.blocks) - set(self.layout.names()))
        if unknown:
            raise TranscriptionError(f"constraint set {cset.name!r} touches unknown blocks {unknown}; "
                                     f"blocks: {self.layout.names()}")
        if any(cset is other for other in self.sets):
            raise TranscriptionError(f"constraint set {cset.name!r} is in the problem already")
        self.sets.append(cset)
        self.rows_changed()
        return SetHandle(self, cset)

    def set_handle(self, name: str) -> SetHandle:
        """The handle of the set named ``name`` (the first, if several share it)."""
        for cset in self.sets:
            if cset.name == name:
                return SetHandle(self, cset)
        raise TranscriptionError(f"no constraint set {name!r}; sets: {[c.name for c in self.sets]}")

    def remove_set(self, cset: ConstraintSet) -> None:
        if not any(cset is other for other in self.sets):
            raise TranscriptionError(f"constraint set {cset.name!r} is not in the problem")
        self.sets = [other for other in self.sets if other is not cset]
        self._bands.pop(id(cset), None)
        self.rows_changed()

    def relax_set(self, cset: ConstraintSet, tolerance: float) -> None:
        if not (np.isfinite(tolerance) and tolerance >= 0):
            raise TranscriptionError(f"a set is relaxed by a finite tolerance >= 0, got {tolerance}")
        if not any(cset is other for other in self.sets):
            raise TranscriptionError(f"constraint set {cset.name!r} is not in the problem")
        self._bands[id(cset)] = float(tolerance)
        self.rows_changed()

    def rows_changed(self) -> None:
        """Forget the rows' pattern, to learn it again at the next evaluation: called when a set
        is added or removed, and to be called after a set's rows change (a set's ``pairs``)."""
        self.row_sets = self.row_owner = self._pattern = None

    def add_constraint(self, constraint, knots) -> SetHandle:
        """Impose a :mod:`wholebody.constraints` constraint (bounds ``lower <= g(q) <= upper``,
        its Jacobian) on the configurations of the given knots: for a single-knot constraint a
        list of knot indices (it holds at each), for a multi-knot one a list of knot tuples.
        Its rows form a constraint set named after it (:class:`~.sets.KnotConstraintSet`);
        returns its handle."""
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
        judged = None
        if hasattr(constraint, "with_margin"):
            # A surrogate (the collision penalty) is solved with its blind band added and
            # judged in metres (violation()): a penalty within 1e-6 allows a pair ~0.85 mm
            # inside d_min otherwise.
            judged, constraint = constraint, constraint.with_margin(constraint.blind_band(1e-6))
        return self.add_set(KnotConstraintSet(constraint, out, judged))

    def add_interpolated_collision(self, constraint, intervals="all", per_interval: int = 7) -> SetHandle:
        """A :class:`~wholebody.constraints.MinDistance` at ``per_interval`` configurations
        between the knots of each interval k (0..N-2) of ``intervals`` (:class:`~.sets.
        InterpolatedCollision`); returns its handle."""
        if constraint.robot is not self.robot:
            raise TranscriptionError(f"constraint {constraint.name!r} is for robot "
                                     f"{constraint.robot.name!r}, the trajectory is for {self.robot.name!r}")
        ks = np.arange(self.N - 1) if isinstance(intervals, str) and intervals == "all" \
            else knot_rows(list(intervals), self.N - 1)
        if ks is None:
            raise TranscriptionError(f"intervals {intervals!r} must be 'all' or integers in 0..{self.N - 2}")
        return self.add_set(InterpolatedCollision(constraint, ks, per_interval))

    def distance_constraints(self) -> list:
        """The minimum-distance constraints as the user gave them (judged in metres; the
        transcription solves them with their blind band added), one per name, collision model
        and d_min: the rows between knots of a constraint held at the knots too are the same
        check at the knots (they are judged between knots by :meth:`violation`)."""
        out = {}
        for c in self.sets:
            judged = getattr(c, "judged", None)
            if judged is not None:
                out.setdefault((judged.name, id(judged.model), judged.d_min), judged)
        return list(out.values())

    def trajectory(self, x):
        """The motion of a solution x as a :class:`~wholebody.trajectory.Trajectory` (forces in
        newtons, torques in N m, H = [k; m rd])."""
        L = self.layout
        t = np.r_[0.0, np.cumsum(L.get(x, "h").ravel())]
        forces = L.get(x, "F").reshape(self.N, self.P, 3) * self.mg
        torques = L.get(x, "tau").reshape(self.N, -1, 3) * self.mg
        return Trajectory(self.robot.name, self.robot.dof_names, t, L.get(x, "q"), L.get(x, "v"),
                          L.get(x, "r"), L.get(x, "rd"), np.c_[L.get(x, "k"), self.m * L.get(x, "rd")],
                          {p.name: forces[:, j] for j, p in enumerate(self.points)},
                          {self.points[j].name: torques[:, i] for i, j in enumerate(self.torque_points)},
                          self.stance_table(), self.mu, self.terrain, surfaces=self.surface_table(),
                          scene=self.scene, contact_sets=dict(self.robot.added_contact_sets))

    def surface_table(self) -> dict:
        """{point: (N,) its surface at each knot, None in swing}, or {} when every contact is on
        the ground (which ``mu`` and ``terrain_height`` describe). At an unscheduled contact's
        knots (swing knots of the schedule) the plane it may touch."""
        if len(self.surfaces) == 1 and not self.unscheduled:
            return {}
        table = {p.name: [None if i < 0 else self.surfaces[i] for i in self.surface_index[j]]
                 for j, p in enumerate(self.points)}
        for j, plane, ks in self.unscheduled:
            for k in ks:
                table[self.points[j].name][k] = plane
        return table

    def violation(self, x, nonlinear=None) -> dict[str, float]:
        """Largest violation of each constraint set at x, in the scaled units above
        (``nonlinear``: the output of :meth:`nonlinear` at x, if already computed): each group
        of nonlinear rows, each linear set, the variable bounds and each cone group."""
        c, _, _, _, ineq = self.nonlinear(x) if nonlinear is None else nonlinear
        violation = row_violation(c, ineq)
        out = {str(name): float(violation[self.row_sets == name].max())
               for name in dict.fromkeys(self.row_sets)}
        excess = self.linear_excess(x)
        names = np.array([r[4] for r in self._lin_rows])
        out.update({name: float(excess[names == name].max()) for name in self.linear_names()})
        out["variable bounds"] = float(np.maximum(0, np.maximum(self.lower - x, x - self.upper)).max())
        for group in self.cones():
            out[group.name] = float(np.maximum(0.0, group.excess(x)).max(initial=0.0))
        q = self.layout.get(x, "q")
        for cset in self.sets:
            measured = cset.measured(self, q)
            if measured is not None:
                out[cset.name] = max(out.get(cset.name, 0.0), measured)
        return out


class LinearSetHandle:
    """The linear rows of a transcription that share a name: read their violation, remove
    them, or relax their bounds."""

    def __init__(self, problem: Transcription, name: str):
        self.problem, self.name = problem, name

    def _rows(self) -> np.ndarray:
        return np.flatnonzero([r[4] == self.name for r in self.problem._lin_rows])

    def rows(self, x) -> np.ndarray:
        """sum coef x of each of its rows at x."""
        a = self.problem.linear_constraints()[0]
        return a[self._rows()] @ x

    def violation(self, x) -> float:
        """The largest excess of its rows over their bounds at x (0 when they hold)."""
        return float(self.problem.linear_excess(x)[self._rows()].max(initial=0.0))

    def remove(self) -> None:
        self.problem._lin_rows = [r for r in self.problem._lin_rows if r[4] != self.name]
        self.problem._linear = None

    def relax(self, tolerance: float) -> None:
        """Widen every row's bounds by ``tolerance``."""
        if not (np.isfinite(tolerance) and tolerance >= 0):
            raise TranscriptionError(f"a set is relaxed by a finite tolerance >= 0, got {tolerance}")
        self.problem._lin_rows = [(i, c, lo - tolerance, hi + tolerance, nm) if nm == self.name
                                  else (i, c, lo, hi, nm) for i, c, lo, hi, nm in self.problem._lin_rows]
        self.problem._linear = None


def row_violation(c, ineq) -> np.ndarray:
    """Violation of each nonlinear row: |c| for an equality, max(0, -c) for c >= 0."""
    return np.where(ineq, np.maximum(0.0, -c), np.abs(c))


__all__ = ["ContactSchedule", "LinearSetHandle", "Transcription", "TranscriptionError", "row_violation"]
