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
With ``contact_forces="interval"`` (the default) a force is zero also at a stance knot whose
interval, the one its force acts over under backward Euler, begins with the point off its
surface (the first knot of each stance phase); ``"knot"`` lets it act there, as the paper does
(:data:`.contacts.CONTACT_FORCES`).
Convex (:mod:`.cones`): the friction cone of every stance force on a plane, around its normal
(second-order cones), or with ``friction="pyramid"`` the inscribed pyramid of
``pyramid_edges`` facets as linear rows; the force bound of every grasp.
Nonlinear, with analytic Jacobians, as ``c(x) = 0`` or ``c(x) >= 0`` rows, in the constraint
sets of ``self.sets`` (:mod:`.sets`, each with its equation; :meth:`Transcription.add_set`
adds one and returns a handle that reads, removes or relaxes it):

* kinematic coupling: com(q_k) = r_k and A(q_k) v_k = [k_k; m rd_k] (linear rows over m);
* Euler: kd_k = sum_j (p_j(q_k) + o_jk - r_k) x F_jk + sum_i tau_ik (units m g x m), o_jk
  from a point to where it touches its surface (a rolling sphere's radius down its plane's
  normal, :data:`.contacts.SPHERE_CONTACTS`; zero for every other point);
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
  surface (with ``sphere_contact="rolling"``, the default, a sphere rolls there: the point
  where it touches does not slide); a swing point clears the ground by ``clearance`` (one
  height for every swing knot, or a (P, N) array per point and knot, -inf for none);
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
``slip between knots``              m/s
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

import numpy as np
import scipy.sparse as sp

from .. import knot_kinematics
from ..robot import GRAVITY, Robot
from ..surfaces import Plane
from ..trajectory import SceneInfo, Trajectory
from . import accelerations
from .bounds import VariableBounds, standard_bounds
from .complementarity import Complementarity
from .cones import ConeGroup
from .contacts import FRICTION_MODELS, Contacts
from .errors import TranscriptionError
from .layout import Layout
from .linear import LinearRows, LinearSetHandle
from .objective import default_costs
from .rows import RowAssembler, row_violation
from .schedule import ContactSchedule
from .sets import (
    DEFAULT_SETS,
    ConstraintSet,
    ContactBetweenKnots,
    InterpolatedCollision,
    KnotConstraintSet,
    SetHandle,
    bounded_rows,
    distance_constraints,
)

SCHEMES = {
    "momentum": "backward Euler for q and both momenta, H = A(q) v, r = com(q) (default)",
    "original": "the 2014 planner: backward Euler for q, rd and k, trapezoid for r, only k = A_ang(q) v",
}


NEWTON = "Newton: m rdd = sum F + m g"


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
    """The nonlinear program of one planning problem (see the module docstring): it assembles
    the variables' layout and bounds (:mod:`.bounds`), the contacts (:mod:`.contacts`), the
    linear rows (:mod:`.linear`), the cones (:mod:`.cones`), the cost terms (:mod:`.costs`,
    :mod:`.objective`) and the nonlinear constraint sets (:mod:`.sets`), and hands them to the
    solvers."""

    def __init__(self, robot: Robot, num_knots: int, schedule: ContactSchedule, h_bounds, total_time,
                 mu: float = 1.0, clearance=0.01, terrain_height: float = 0.0, q_nominal=None,
                 Q=None, Qv=None, Q_comddot=None, Q_force: float = 0.0, scheme: str = "momentum",
                 friction: str = "cone", pyramid_edges: int = 8, torque_points=(), torque_limit=None,
                 Q_joint_acc: float = 0.0, Q_base_acc: float = 0.0, contact_forces: str = "interval",
                 sphere_contact: str = "rolling"):
        if scheme not in SCHEMES:
            raise TranscriptionError(f"unknown integration scheme {scheme!r}; schemes: {sorted(SCHEMES)}")
        self.scheme = scheme
        if int(num_knots) < 2:
            raise TranscriptionError(f"a trajectory needs at least 2 knots, got {num_knots}")
        n = self.N = int(num_knots)
        self.robot = robot
        self.scene = SceneInfo()        # set by the scene's builder, copied into its plans
        self.trust_scale = {}           # {block: scale} over scp.TRUST_SCALE in SCP's trust box
        h_min, h_max, t_min, t_max = _time_bounds(n, h_bounds, total_time)
        c = self.contacts = Contacts(robot, n, schedule, mu, friction, pyramid_edges, terrain_height,
                                     clearance, torque_points, torque_limit, contact_forces, sphere_contact)
        self.points, self.stance, self.P, self.radius = c.points, c.stance, c.P, c.radius
        self.surfaces, self.surface_index, self.unscheduled = c.surfaces, c.surface_index, c.unscheduled
        self.may_touch, self.clearance, self.torque_points = c.may_touch, c.clearance, c.torque_points
        self.friction, self.pyramid_edges, self.terrain = c.friction, c.pyramid_edges, c.terrain
        self.sphere_contact, self.touch_offsets = c.sphere_contact, c.touch_offsets
        self.m, self.mg = robot.mass, robot.mass * 9.81
        self.layout = _layout(robot, n, self.P, len(self.torque_points))
        self.n = self.layout.size
        self.bounds = VariableBounds(self.layout, {"q": _dof_columns(robot), "v": _dof_columns(robot),
                                                   **c.column_names()})
        self.lower, self.upper = self.bounds.lower, self.bounds.upper
        standard_bounds(self.bounds, robot, c, h_min, h_max, torque_limit, self.mg)
        self.linear = LinearRows(self.n)
        self._linear_rows(t_min, t_max)
        h0 = 0.5 * (t_min + t_max) / (n - 1) if t_max > 0 else h_min
        self.q_nominal = (robot.nominal_posture() if q_nominal is None
                          else robot.check_configuration(q_nominal))
        self.costs = default_costs(self.layout, robot, n, self.mg, h0, self.q_nominal, Q, Qv, Q_comddot,
                                   Q_force, Q_joint_acc, Q_base_acc)
        self.sets: list[ConstraintSet] = [make() for make in DEFAULT_SETS]
        if self.unscheduled:
            self.sets.append(Complementarity())
        self._bands: dict[int, float] = {}       # id(set): its relaxation band
        self.row_sets = None          # the row group name of each nonlinear row (after nonlinear())
        self.row_owner = None         # the index in self.sets of each row's set
        self._pattern = None          # (rows, cols, inequality mask) of the nonlinear rows, once known

    def _linear_rows(self, t_min, t_max) -> None:
        """Newton, m rdd = sum F + m g (in m g units); the total time; the pyramid's facets; the
        grasp torques in their surfaces' boxes."""
        L, n, P = self.layout, self.N, self.P
        for k in range(n):
            for a in range(3):
                idx = [L.idx["rdd"][k, a]] + [L.idx["F"][k, 3 * j + a] for j in range(P)]
                coef = [1.0 / 9.81] + [-1.0] * P
                target = GRAVITY[a] / 9.81
                self.add_linear(idx, coef, target, target, NEWTON)
        self.add_linear(L.idx["h"].ravel(), np.ones(n - 1), t_min, t_max, "total time")
        if self.friction == "pyramid":
            for cols, facet in self.contacts.pyramid_rows(L):
                self.add_linear(cols, facet, -np.inf, 0.0, "friction pyramids")
        for cols, axis, b in self.contacts.grasp_torque_rows(L, self.mg):
            self.add_linear(cols, axis, -b, b, "grasp torque bounds")

    # ------------------------------------------------------------------ contacts
    @property
    def ground(self) -> Plane:
        return self.contacts.ground

    @property
    def mu(self) -> float:
        """The friction coefficient of the ground (other surfaces carry their own)."""
        return self.contacts.ground.mu

    @mu.setter
    def mu(self, value: float):
        self.contacts.set_ground_friction(value)

    def stance_groups(self, held: bool = False):
        """(surface, knots (R,), points (R,)) of the stance pairs on each surface
        (:meth:`.contacts.Contacts.stance_groups`)."""
        return self.contacts.stance_groups(held)

    def stance_table(self) -> dict[str, np.ndarray]:
        """{contact point name: stance flags over the knots}, as :func:`~wholebody.verify.
        verify_trajectory` takes them."""
        return self.contacts.stance_table()

    def surface_table(self) -> dict:
        """{point: (N,) its surface at each knot, None in swing}, or {} when every contact is on
        the ground (which ``mu`` and ``terrain_height`` describe)."""
        return self.contacts.surface_table()

    def cones(self) -> list[ConeGroup]:
        """The second-order cones the solvers keep exact (:mod:`.cones`): the friction cone of
        every stance force on a plane, around the plane's normal (none with
        ``friction="pyramid"``: its facets are linear rows), and the force bound of every grasp."""
        return self.contacts.cone_groups(self.layout, self.mg)

    # ------------------------------------------------------------------ bounds and linear rows
    def add_bound(self, block: str, knots, index=None, lower=None, upper=None) -> None:
        """Bound variables: ``lower <= x[block][k, index] <= upper`` at every knot k of
        ``knots`` (an int, a sequence, a range or ``"all"``), for the columns ``index`` of the
        block (an int, a sequence, or None for all; a DOF name of q or v works too, and a
        contact point's name stands for its three columns of F or tau). A bound
        left None keeps its present value; setting both equal fixes the variable. The new
        bound replaces the old one, so a bound may also be relaxed."""
        self.bounds.set(block, knots, index, lower, upper)

    def add_linear(self, idx, coef, lower: float, upper: float, name: str = "linear constraints"):
        """Add the linear constraint lower <= sum coef_i x[idx_i] <= upper, to the linear set
        ``name`` (:meth:`linear_set` gives its handle)."""
        return self.linear.add(idx, coef, lower, upper, name)

    def add_joint_acceleration_limits(self, limit, name: str = "joint acceleration limits"
                                      ) -> LinearSetHandle:
        """Every joint's acceleration by backward differences within ``limit`` [rad/s^2 or
        m/s^2; one value, or one per joint, the floating base left free]: -a_j h_k <= v_{k+1,j}
        - v_{k,j} <= a_j h_k for every interval k, linear in v and h (kept exact in the convex
        subproblem). Without it the centroidal transcription lets a limb's velocity jump within
        one step (no force acts on a swinging foot), and such a jump does not shrink with the
        step: the rigid-body residual of the plan then does not shrink with N
        (``docs/scenes/atlas_running.md``). Returns the rows' handle."""
        return accelerations.add_limits(self.linear, self.layout, self.robot, limit, "joints", name)

    def add_base_acceleration_limits(self, limit, name: str = "base acceleration limits"
                                     ) -> LinearSetHandle:
        """The same rows as :meth:`add_joint_acceleration_limits` on the floating base's
        velocities (one value, or one per base velocity in the robot's order: for a free joint
        the angular ones [rad/s^2] first, then the linear ones [m/s^2]). The joints' limits
        leave the pelvis free to whip round within one step where no force acts, which the
        centroidal model does not see either. Returns the rows' handle."""
        return accelerations.add_limits(self.linear, self.layout, self.robot, limit, "base", name)

    def linear_set(self, name: str) -> LinearSetHandle:
        """The handle of the linear rows named ``name``."""
        return self.linear.handle(name)

    def linear_excess(self, x) -> np.ndarray:
        """How far each linear row is outside its bounds at x (0 where it holds)."""
        return self.linear.excess(x)

    def linear_names(self) -> list[str]:
        return self.linear.names()

    def linear_kinds(self):
        """(A, lower, upper) of :meth:`linear_constraints`, and masks of its rows: the
        equalities, and of the others those with a finite lower and with a finite upper bound."""
        return self.linear.kinds()

    def linear_constraints(self):
        """(A sparse (rows, n), lower, upper) of every linear constraint (built once)."""
        return self.linear.constraints()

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
        s = self.state(x, rows.jacobian)
        for i, cset in enumerate(self.sets):
            rows.begin(i, self._bands.get(id(cset), 0.0))
            cset.add_rows(self, rows, s)
        if not known:
            self._pattern, self.row_sets, self.row_owner = rows.pattern()
        r, c, ineq = self._pattern
        return rows.values(), r, c, rows.entries(), ineq

    def state(self, x, jacobian: bool) -> dict:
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
        return self.add_set(KnotConstraintSet.at_knots(constraint, knots, self.robot, self.N))

    def add_contact_between_knots(self, between: int = 3, within: float = 5e-4, slip=None) -> SetHandle:
        """:class:`~.sets.ContactBetweenKnots` (points held ``within`` [m] of their surfaces between
        knots, and with ``slip`` [m/s] not sliding there); returns its handle."""
        return self.add_set(ContactBetweenKnots(between, within, slip))

    def add_interpolated_collision(self, constraint, intervals="all", per_interval: int = 7) -> SetHandle:
        """A :class:`~wholebody.constraints.MinDistance` at ``per_interval`` configurations
        between the knots of each interval k (0..N-2) of ``intervals`` (:class:`~.sets.
        InterpolatedCollision`); returns its handle."""
        return self.add_set(InterpolatedCollision.on_intervals(constraint, intervals, self.robot, self.N,
                                                               per_interval))

    def distance_constraints(self) -> list:
        """The minimum-distance constraints as the user gave them (:func:`~.sets.
        distance_constraints`)."""
        return distance_constraints(self.sets)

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
                          scene=self.scene, **self.robot.additions(),
                          sphere_contact=self.sphere_contact, bounded_rows=bounded_rows(self.sets))

    def violation(self, x, nonlinear=None) -> dict[str, float]:
        """Largest violation of each constraint set at x, in the scaled units above
        (``nonlinear``: the output of :meth:`nonlinear` at x, if already computed): each group
        of nonlinear rows, each linear set, the variable bounds and each cone group."""
        c, _, _, _, ineq = self.nonlinear(x) if nonlinear is None else nonlinear
        violation = row_violation(c, ineq)
        out = {str(name): float(violation[self.row_sets == name].max())
               for name in dict.fromkeys(self.row_sets)}
        out.update(self.linear.violation(x))
        out["variable bounds"] = self.bounds.excess(x)
        for group in self.cones():
            out[group.name] = float(np.maximum(0.0, group.excess(x)).max(initial=0.0))
        q = self.layout.get(x, "q")
        for cset in self.sets:
            measured = cset.measured(self, q)
            if measured is not None:
                out[cset.name] = max(out.get(cset.name, 0.0), measured)
        return out


def _layout(robot: Robot, num_knots: int, points: int, torque_points: int) -> Layout:
    """The variable blocks: per knot q, v, r, rd, rdd, k, kd, F (3 per point), tau (3 per
    torque point); per interval h."""
    layout = Layout()
    for name, width in (("q", robot.nq), ("v", robot.nv), ("r", 3), ("rd", 3), ("rdd", 3), ("k", 3),
                        ("kd", 3), ("F", 3 * points), ("tau", 3 * torque_points)):
        layout.add(name, num_knots, width)
    layout.add("h", num_knots - 1, 1)
    return layout


def _dof_columns(robot: Robot) -> dict[str, list[int]]:
    return {name: [i] for i, name in enumerate(robot.dof_names)}


__all__ = ["FRICTION_MODELS", "ContactSchedule", "LinearSetHandle", "Transcription", "TranscriptionError",
           "row_violation"]
