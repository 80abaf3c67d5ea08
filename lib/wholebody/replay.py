"""Replay of a plan in DART's rigid-body simulator, under a whole-body tracking controller.

The plan is a centroidal-dynamics motion; here it meets full rigid-body physics. DART
integrates the robot's equations of motion with its own rigid contact (a boxed LCP with
Coulomb friction at mu), and a controller decides the joint torques at every control step.

Two controllers:

* ``"qp"`` — the whole-body QP (the inverse-dynamics QP of the humanoid and quadruped
  controllers). Its variables are the generalized acceleration v̇ and a force f_j at every
  contact point that the plan has in stance; the torques follow from them::

      minimize   Σ_tasks w ||J v̇ + J̇ v - a*||²  +  w_f ||f - f_plan||²
      subject to (M v̇ + C + g - Σ J_jᵀ f_j)[base] = 0            (the unactuated base)
                 |f_x|, |f_y| <= mu f_z,  f_z >= 0                 (friction pyramid, ground normal)
                 |τ| <= effort limit                               (where the model has one)
      τ = (M v̇ + C + g - Σ J_jᵀ f_j)[joints]

  The tasks are the COM, the base position (weight 0 by default), the base orientation, the
  swing feet and the joints, each with
  a* = a_plan + Kp (x_plan - x) + Kd (ẋ_plan - ẋ), and the stance feet, whose contact
  points are held still (a* = -Kd ẋ). A stance foot is the material point of the foot
  sphere that touches the ground: a rolling sphere's centre moves, its contact point does
  not. Several stance points on one body (a sole's corners) give dependent rows whose
  right-hand sides disagree by the centripetal acceleration of a turning body, which no rigid
  motion has: the rows are reduced to independent ones and their right-hand side to its
  least-squares part (:func:`independent_rows`). Solved with Clarabel at every control step.

* ``"pd"`` — the baseline: joint PD on the planned joint angles plus the joint torques of
  the plan's inverse dynamics (:func:`wholebody.verify.inverse_dynamics`) as feedforward.
  Nothing acts on the base directly.

The reference between knots follows the transcription's backward Euler: over [t_k, t_k+1]
the acceleration is (v_k+1 - v_k) / h_k and the contact force is F_k+1; configurations and
velocities are interpolated between the knots. ``docs/replay.md`` has what was measured.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import clarabel
import numpy as np
import scipy.sparse as sp

from . import kinematics as K
from ._dart import dart
from .dynamics import equations_of_motion
from .errors import WholeBodyError
from .friction import friction_coefficient
from .robot import GRAVITY, Robot
from .spatial import so3_exp, so3_log
from .surfaces import Plane
from .trajectory import Trajectory
from .verify import inverse_dynamics

CONTROLLERS = ("qp", "pd")
FORCE_LIMIT = 5.0   # largest normal force per contact point, in robot weights
RANK_TOLERANCE = 1e-8   # singular values of the stance rows below this times the largest: dependent


class ReplayError(WholeBodyError, ValueError):
    """A replay asked for with values that cannot work."""


@dataclass(frozen=True)
class Gains:
    """Gains of the QP controller: (kp [1/s²], kd [1/s]) per task, the damping that holds a
    stance point still [1/s], and the tasks' relative weights. Chosen on the walking trot
    (``docs/replay.md`` has the measurements). The base-position task's weight is 0: at 30 it
    held the Atlas stride's pelvis within 2 cm of its plan (the default lets it drift 11 cm), and
    made LittleDog's running trot fall at 0.262 s instead of 0.605 s."""

    com: tuple[float, float] = (400.0, 40.0)
    base: tuple[float, float] = (400.0, 40.0)
    orientation: tuple[float, float] = (400.0, 40.0)
    swing: tuple[float, float] = (900.0, 60.0)
    joints: tuple[float, float] = (100.0, 20.0)
    stance_damping: float = 20.0
    weights: dict = field(default_factory=lambda: {"com": 10.0, "base": 0.0, "orientation": 1.0, "swing": 1.0,
                                                   "joints": 1e-2, "force": 1e-5,
                                                   "regularization": 1e-6})


@dataclass
class ReplayResult:
    """A simulated motion beside the plan it tracked.

    Attributes:
        controller: "qp" or "pd".
        t: (S,) sample times [s].
        q, v: (S, nq) simulated configurations and velocities.
        q_plan: (S, nq) the plan at the same times.
        torques: (S, nv - 6) applied joint torques [N m].
        joint_names: the actuated DOFs, in torque order.
        effort_limits: (nv - 6,) the model's effort limits [N m] (inf where it has none).
        period: the duration of one cycle of the reference [s] (for per-cycle errors).
        stopped: why the run ended before the reference did ("" when it ran to the end): the
            base fell below half its planned height, or the QP had no solution.
        com, com_plan: (S, 3) the simulated and the planned COM [m].
    """

    controller: str
    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    q_plan: np.ndarray
    torques: np.ndarray
    joint_names: list[str]
    effort_limits: np.ndarray
    period: float
    stopped: str = ""
    robot: str = ""
    dof_names: list[str] = field(default_factory=list)
    com: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    com_plan: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))

    @property
    def com_error(self) -> np.ndarray:
        """(S,) distance between the simulated and the planned COM [m]."""
        return np.linalg.norm(self.com - self.com_plan, axis=1)

    @property
    def base_position_error(self) -> np.ndarray:
        """(S,) distance between simulated and planned base origin [m]."""
        return np.linalg.norm(self.q[:, 3:6] - self.q_plan[:, 3:6], axis=1)

    @property
    def base_orientation_error(self) -> np.ndarray:
        """(S,) angle between simulated and planned base orientation [deg]."""
        return np.degrees([np.linalg.norm(so3_log(so3_exp(a) @ so3_exp(b).T))
                           for a, b in zip(self.q[:, :3], self.q_plan[:, :3], strict=True)])

    def cycle_errors(self) -> list[tuple[float, float]]:
        """(largest base position error [m], largest orientation error [deg]) within each
        cycle, from the start to its end."""
        out, pos, ori = [], self.base_position_error, self.base_orientation_error
        count = int(round(self.t[-1] / self.period)) if self.period > 0 else 1
        for i in range(1, max(count, 1) + 1):
            upto = self.t <= i * self.period + 1e-9
            out.append((float(pos[upto].max()), float(ori[upto].max())))
        return out

    def summary(self) -> str:
        lines = [f"{self.controller} controller, {self.t[-1]:.3f} s simulated"
                 + (f" — STOPPED: {self.stopped}" if self.stopped else "")]
        for i, (p, o) in enumerate(self.cycle_errors(), 1):
            lines.append(f"  up to cycle {i}: base position error {100 * p:5.2f} cm, "
                         f"orientation {o:5.2f} deg")
        if self.com.shape[0]:
            lines.append(f"  COM within {100 * self.com_error.max():.2f} cm of the plan's")
        name, error = self.largest_joint_error()
        lines.append(f"  largest joint error: {np.degrees(error):.1f} deg ({name})")
        ratio = self.largest_torque_ratio()
        if ratio is not None:
            lines.append(f"  largest torque / effort limit: {ratio[1]:.2f} ({ratio[0]})")
        else:
            largest = np.abs(self.torques).max(axis=0)
            j = int(largest.argmax())
            lines.append(f"  largest torque {largest[j]:.2f} N m ({self.joint_names[j]}); "
                         f"the model has no effort limits")
        return "\n".join(lines)

    def largest_joint_error(self) -> tuple[str, float]:
        """(joint, its largest |q - q_plan| [rad]) over the run."""
        errors = np.abs(self.q[:, 6:] - self.q_plan[:, 6:]).max(axis=0)
        j = int(errors.argmax())
        return self.joint_names[j], float(errors[j])

    def largest_torque_ratio(self) -> tuple[str, float] | None:
        """(joint, its largest |torque| over its effort limit), or None when the model has no limits."""
        limited = np.isfinite(self.effort_limits)
        if not limited.any():
            return None
        largest = np.abs(self.torques).max(axis=0)
        ratio = np.where(limited, largest / np.where(limited, self.effort_limits, 1.0), -1.0)
        j = int(ratio.argmax())
        return self.joint_names[j], float(ratio[j])

    def trajectory(self) -> Trajectory:
        """The simulated motion as a :class:`Trajectory` (for the viewers; COM and momentum
        are left zero)."""
        n = self.t.size
        zeros = np.zeros((n, 3))
        return Trajectory(self.robot, self.dof_names, self.t, self.q, self.v, zeros, zeros,
                          np.zeros((n, 6)), status=f"replayed ({self.controller})")


class Reference:
    """The plan at any time t in [t_k, t_k+1]: q at constant velocity between the knots, v
    linear, the acceleration (v_k+1 - v_k) / h_k, the force F_k+1 (backward Euler), and a
    point in stance when the plan has it in stance at both knots."""

    def __init__(self, robot: Robot, plan: Trajectory):
        self.robot, self.plan = robot, plan
        h = np.maximum(plan.h, 1e-12)
        self._a = np.diff(plan.v, axis=0) / h[:, None]
        self._rdd = np.diff(plan.rdot, axis=0) / h[:, None]
        self.stance = {name: flags[:-1] & flags[1:] for name, flags in plan.stance.items()}

    def interval(self, t: float) -> tuple[int, float]:
        k = int(np.clip(np.searchsorted(self.plan.t, t, side="right") - 1, 0, self.plan.num_knots - 2))
        h = self.plan.t[k + 1] - self.plan.t[k]
        return k, float(np.clip((t - self.plan.t[k]) / h, 0.0, 1.0)) if h > 0 else 0.0

    def at(self, t: float) -> dict:
        k, s = self.interval(t)
        p = self.plan

        def lerp(a):
            return (1 - s) * a[k] + s * a[k + 1]

        return {"q": K.interpolate(self.robot, p.q[k], p.q[k + 1], s), "v": lerp(p.v), "a": self._a[k],
                "r": lerp(p.r), "rd": lerp(p.rdot),
                "rdd": self._rdd[k], "forces": {n: f[k + 1] for n, f in p.forces.items()},
                "stance": {n: bool(f[k]) for n, f in self.stance.items()}}


def _check(robot: Robot, plan: Trajectory, controller: str, dt: float, mu):
    plan.check_robot(robot)
    if controller not in CONTROLLERS:
        raise ReplayError(f"unknown controller {controller!r}; available: {', '.join(CONTROLLERS)}")
    if not (np.isfinite(dt) and 0 < dt <= 0.01):
        raise ReplayError(f"control step dt must be in (0, 0.01] s, got {dt}")
    if not robot.has_floating_base:
        raise ReplayError(f"robot {robot.name!r} has no floating base: there is nothing to replay")
    mu = plan.mu if mu is None else mu
    if mu is None:
        raise ReplayError("the plan has no friction coefficient saved: pass mu=")
    mu = friction_coefficient(mu, error=ReplayError)
    points = {p.name for p in robot.all_contact_points()}
    missing = [n for n in plan.stance if n not in points]
    if missing:
        raise ReplayError(f"the plan's stance names {missing} are not contact points of {robot.name!r}")
    if not plan.stance and controller == "qp":
        raise ReplayError("the plan has no stance schedule (stance/NAME arrays): the QP controller needs "
                          "to know which points are in contact; use controller='pd'")
    return float(mu)


def _world(robot: Robot, plan: Trajectory, mu: float, dt: float):
    """A DART world with a clone of the robot and a ground box whose top is at the plan's
    terrain height; every shape has friction mu."""
    world = dart.simulation.World()
    world.setGravity(GRAVITY)
    world.setTimeStep(dt)
    sk = robot.skeleton.clone()
    ground = dart.dynamics.Skeleton("ground")
    _, body = ground.createWeldJointAndBodyNodePair()
    node = body.createShapeNode(dart.dynamics.BoxShape([20.0, 20.0, 0.2]))
    node.createVisualAspect()
    node.createCollisionAspect()
    node.createDynamicsAspect()
    iso = dart.math.Isometry3()
    iso.set_translation([0.0, 0.0, plan.terrain_height - 0.1])
    node.setRelativeTransform(iso)
    for skel in (sk, ground):
        for i in range(skel.getNumBodyNodes()):
            for shape in skel.getBodyNode(i).getShapeNodes():
                aspect = shape.getDynamicsAspect()
                if aspect is not None:
                    aspect.setFrictionCoeff(mu)
    solver = world.getConstraintSolver()
    solver.setCollisionDetector(dart.collision.DARTCollisionDetector())
    solver.setSplitImpulseEnabled(True)     # penetration corrected in position, not by a bounce
    world.addSkeleton(sk)
    world.addSkeleton(ground)
    return world, sk


class _Kinematics:
    """What the controller reads off a skeleton at its current state: the COM, the base
    orientation and the contact points, each with its velocity, Jacobian and J̇ v."""

    def __init__(self, robot: Robot, sk, names):
        self.sk = sk
        self.root = sk.getRootBodyNode()
        self.points = []
        for name in names:
            body, offset = robot.point_on_body(name)
            radius = next((p.radius for p in robot.all_contact_points() if p.name == name), 0.0)
            self.points.append((name, sk.getBodyNode(body), np.asarray(offset, float), radius))

    def set_state(self, q, v):
        self.sk.setPositions(q)
        self.sk.setVelocities(v)

    def com(self):
        sk, v = self.sk, self.sk.getVelocities()
        jac = np.asarray(sk.getCOMLinearJacobian())
        return np.asarray(sk.getCOM()), jac @ v, jac, np.asarray(sk.getCOMLinearJacobianDeriv()) @ v

    def base_position(self):
        sk, v = self.sk, self.sk.getVelocities()
        jac = np.asarray(sk.getLinearJacobian(self.root))
        position = np.asarray(self.root.getWorldTransform().translation())
        return position, jac @ v, jac, np.asarray(sk.getLinearJacobianDeriv(self.root)) @ v

    def base(self):
        sk, v = self.sk, self.sk.getVelocities()
        jac = np.asarray(sk.getAngularJacobian(self.root))
        rotation = np.asarray(self.root.getWorldTransform().rotation())
        return rotation, jac @ v, jac, np.asarray(sk.getAngularJacobianDeriv(self.root)) @ v

    def point(self, i, contact: bool = False, normal=(0.0, 0.0, 1.0)):
        """Position, velocity, Jacobian and J̇ v of point i: the sphere's centre, or with
        ``contact`` its lowest point along -normal as a material point of the body."""
        sk, v = self.sk, self.sk.getVelocities()
        _, body, offset, radius = self.points[i]
        tf = body.getWorldTransform()
        rotation = np.asarray(tf.rotation())
        if contact and radius > 0:
            offset = offset - radius * rotation.T @ np.asarray(normal)
        jac = np.asarray(sk.getLinearJacobian(body, offset))
        position = rotation @ offset + np.asarray(tf.translation())
        return position, jac @ v, jac, np.asarray(sk.getLinearJacobianDeriv(body, offset)) @ v


def _servo(gains, error, rate_error, feedforward):
    """a* = a_plan + Kp (x_plan - x) + Kd (ẋ_plan - ẋ)."""
    kp, kd = gains
    return feedforward + kp * error + kd * rate_error


def _friction_pyramid(ground: Plane, fmax: float, column: int, n: int):
    """Rows A and bounds b (A f <= b) of the four-sided pyramid around the ground's friction
    cone (|f_x|, |f_y| <= mu f_z on level ground) and 0 <= n . f <= fmax, for the force at
    x[column:column + 3] of an n-vector."""
    facets = np.vstack([ground.pyramid(4, inscribed=False), -ground.normal, ground.normal])
    rows = np.zeros((6, n))
    rows[:, column:column + 3] = facets
    return rows, np.array([0.0] * 5 + [fmax])


class QPController:
    """The whole-body QP of the module docstring, one solve per control step."""

    def __init__(self, robot: Robot, sk, reference: Reference, mu: float, gains: Gains,
                 effort_limits: bool = True):
        self.robot, self.reference, self.gains = robot, reference, gains
        self.ground = Plane.ground(reference.plan.terrain_height, mu)
        self.names = list(reference.plan.stance)
        self.sim = _Kinematics(robot, sk, self.names)
        self.plan = _Kinematics(robot, robot.skeleton, self.names)
        self.limits = robot.effort_limits[6:] if effort_limits else np.full(robot.nv - 6, np.inf)
        self.last: dict = {}      # the last solve: v̇ (nv,) and the stance forces (K, 3), world [N]
        self._settings = clarabel.DefaultSettings()
        self._settings.verbose = False

    def torques(self, ref: dict, q, v) -> np.ndarray | None:
        """The joint torques at state (q, v) for the reference sample ``ref``
        (:meth:`Reference.at`), or None when the QP has no solution."""
        self.sim.set_state(q, v)
        self.plan.set_state(ref["q"], ref["v"])
        stance = [i for i, name in enumerate(self.names) if ref["stance"][name]]
        n = self.robot.nv + 3 * len(stance)
        tasks, held = self._tasks(ref, q, v, stance)
        weights = self.gains.weights
        if stance:
            f_ref = np.concatenate([ref["forces"].get(self.names[i], np.zeros(3)) for i in stance])
            tasks.append((np.eye(len(f_ref)), f_ref, weights["force"], self.robot.nv))
        p_mat = weights["regularization"] * np.eye(n)
        q_vec = np.zeros(n)
        for jac, target, weight, column in tasks:        # w ||jac x[column:] - target||²
            a = np.zeros((jac.shape[0], n))
            a[:, column:column + jac.shape[1]] = jac
            p_mat += weight * a.T @ a
            q_vec -= weight * a.T @ target
        return self._solve(p_mat, q_vec, held, n)

    def _tasks(self, ref, q, v, stance):
        """The tracking tasks (jacobian, target acceleration minus J̇ v, weight, first column)
        and the stance points' rows (jacobian, right-hand side of J v̇ = -J̇ v - Kd J v)."""
        g, w, sim, plan = self.gains, self.gains.weights, self.sim, self.plan
        r, rd, jac, bias = sim.com()
        tasks = [(jac, _servo(g.com, ref["r"] - r, ref["rd"] - rd, ref["rdd"]) - bias, w["com"], 0)]
        if w.get("base", 0.0) > 0:
            p, pd, jac, bias = sim.base_position()
            p_ref, pd_ref, jac_ref, bias_ref = plan.base_position()
            target = _servo(g.base, p_ref - p, pd_ref - pd, jac_ref @ ref["a"] + bias_ref)
            tasks.append((jac, target - bias, w["base"], 0))
        rot, omega, jac, bias = sim.base()
        rot_ref, omega_ref, jac_ref, bias_ref = plan.base()
        alpha = _servo(g.orientation, so3_log(rot_ref @ rot.T), omega_ref - omega,
                       jac_ref @ ref["a"] + bias_ref)
        tasks.append((jac, alpha - bias, w["orientation"], 0))
        held = []
        for i in range(len(self.names)):
            if i in stance:
                _, pd, jac, bias = sim.point(i, contact=True)
                held.append((jac, -g.stance_damping * pd - bias))
            else:
                p, pd, jac, bias = sim.point(i)
                p_ref, pd_ref, jac_ref, bias_ref = plan.point(i)
                target = _servo(g.swing, p_ref - p, pd_ref - pd, jac_ref @ ref["a"] + bias_ref)
                tasks.append((jac, target - bias, w["swing"], 0))
        joints = _servo(g.joints, ref["q"][6:] - q[6:], ref["v"][6:] - v[6:], ref["a"][6:])
        tasks.append((np.eye(len(joints)), joints, w["joints"], 6))
        return tasks, held

    def _solve(self, p_mat, q_vec, held, n):
        """min ½ xᵀ P x + qᵀ x over x = (v̇, f) subject to the base rows and the held points
        (equalities), the torque limits and the friction pyramids (inequalities), by Clarabel."""
        sk, nv = self.sim.sk, self.robot.nv
        mass, bias = equations_of_motion(sk)
        jac = np.vstack([j for j, _ in held]) if held else np.zeros((0, nv))
        dyn = np.hstack([mass, -jac.T])                                         # M v̇ - Jᵀ f
        still, rhs = independent_rows(jac, np.concatenate([r for _, r in held]) if held else np.zeros(0))
        eq = [dyn[:6], np.hstack([still, np.zeros((still.shape[0], n - nv))])]
        eq_rhs = [-bias[:6], rhs]
        ineq, bound = [], []                                                    # ineq x <= bound
        finite = np.isfinite(self.limits)
        if finite.any():
            ineq += [dyn[6:][finite], -dyn[6:][finite]]
            bound += [self.limits[finite] - bias[6:][finite], self.limits[finite] + bias[6:][finite]]
        for j in range(len(held)):
            rows, b = _friction_pyramid(self.ground, FORCE_LIMIT * self.robot.mass * 9.81, nv + 3 * j, n)
            ineq.append(rows)
            bound.append(b)
        a = np.vstack(eq + ineq)
        m_eq = 6 + still.shape[0]
        cones = [clarabel.ZeroConeT(m_eq)] + ([clarabel.NonnegativeConeT(a.shape[0] - m_eq)]
                                              if a.shape[0] > m_eq else [])
        out = clarabel.DefaultSolver(sp.csc_matrix(np.triu(p_mat)), q_vec, sp.csc_matrix(a),
                                     np.concatenate(eq_rhs + bound), cones, self._settings).solve()
        if str(out.status) not in ("Solved", "AlmostSolved"):
            return None
        x = np.asarray(out.x)
        self.last = {"vdot": x[:nv], "forces": x[nv:].reshape(-1, 3)}
        return (mass @ x[:nv] + bias - jac.T @ x[nv:])[6:]


def independent_rows(jac: np.ndarray, rhs: np.ndarray, tolerance: float = RANK_TOLERANCE):
    """The rows ``jac`` x = ``rhs`` as they are when independent; otherwise as many independent
    rows as ``jac`` has rank (its range's orthonormal basis U: Uᵀ jac x = Uᵀ rhs, the singular
    values under ``tolerance`` times the largest dropped), whose solutions are the least-squares
    solutions of the rows given."""
    if not jac.shape[0]:
        return jac, rhs
    u, s, _ = np.linalg.svd(jac, full_matrices=False)
    keep = s > tolerance * s[0]
    if keep.all():
        return jac, rhs
    return u[:, keep].T @ jac, u[:, keep].T @ rhs


class PDController:
    """Joint PD on the planned joint angles plus the plan's inverse-dynamics joint torques."""

    def __init__(self, robot: Robot, gains=(3.0, 0.05)):
        self.robot, (self.kp, self.kd) = robot, gains

    def torques(self, ref: dict, q, v) -> np.ndarray:
        """The joint torques at state (q, v) for the reference sample ``ref``."""
        ff = inverse_dynamics(self.robot, ref["q"], ref["v"], ref["a"], ref["forces"]).joint_torques
        return ff + self.kp * (ref["q"][6:] - q[6:]) + self.kd * (ref["v"][6:] - v[6:])


def solve_once(robot: Robot, reference: Trajectory, t: float, q, v, gains: Gains | None = None) -> dict:
    """One solve of the QP controller at state (q, v) and time t, to see what it chose: the
    stance forces [N], the COM acceleration it achieves and the one its COM task asks for
    [m/s²], and the base's angular acceleration [rad/s²]."""
    gains = gains or Gains()
    sk = robot.skeleton.clone()
    mu = _check(robot, reference, "qp", 1e-3, None)
    controller = QPController(robot, sk, Reference(robot, reference), mu, gains)
    ref = controller.reference.at(t)
    if controller.torques(ref, q, v) is None:
        raise ReplayError(f"the QP has no solution at t = {t} s")
    com, com_rate, jac, bias = controller.sim.com()
    return {"forces": controller.last["forces"],
            "com_acceleration": jac @ controller.last["vdot"] + bias,
            "com_target": _servo(gains.com, ref["r"] - com, ref["rd"] - com_rate, ref["rdd"]),
            "base_angular_acceleration": float(np.linalg.norm(controller.last["vdot"][:3])),
            "com_error": com - ref["r"], "com_rate_error": com_rate - ref["rd"]}


def simulate(robot: Robot, reference: Trajectory, controller: str = "qp", dt: float = 1e-3,
             mu: float | None = None, gains: Gains | None = None, period: float | None = None,
             substeps: int = 1, duration: float | None = None, effort_limits: bool = True) -> ReplayResult:
    """Simulate the robot in DART from the reference's first state, under ``controller``
    ("qp" or "pd", module docstring), for the reference's duration.

    Args:
        robot: the robot the reference was planned for.
        reference: the motion to track, e.g. three strides from
            :func:`wholebody.scenarios.littledog_gaits.stride_cycles`.
        dt: control step [s]; DART integrates ``substeps`` steps of dt / substeps in each.
        mu: friction coefficient of the simulated contact (default: the plan's).
        period: duration of one cycle, for :meth:`ReplayResult.cycle_errors` (default: all).
        duration: how long to simulate [s] (default: the reference's whole duration).
        effort_limits: whether the QP keeps the joint torques within the model's effort limits
            (False: a diagnosis, what tracking would take without them; the result still
            reports the torques against the limits).
    """
    mu = _check(robot, reference, controller, dt, mu)
    if not (isinstance(substeps, int) and substeps >= 1):
        raise ReplayError(f"substeps must be an integer >= 1, got {substeps!r}")
    ref = Reference(robot, reference)
    world, sk = _world(robot, reference, mu, dt / substeps)
    sk.setPositions(reference.q[0])
    sk.setVelocities(reference.v[0])
    if not isinstance(effort_limits, bool):
        raise ReplayError(f"effort_limits must be True or False, got {effort_limits!r}")
    ctrl = (QPController(robot, sk, ref, mu, gains or Gains(), effort_limits) if controller == "qp"
            else PDController(robot))
    span = float(reference.t[-1] - reference.t[0])
    if duration is not None and not (np.isfinite(duration) and 0 < duration <= span + 1e-9):
        raise ReplayError(f"duration must be in (0, {span:.4g}] s (the reference's), got {duration}")
    steps = int(round((span if duration is None else duration) / dt))
    ts, qs, vs, qp, taus, coms = [], [], [], [], [], []
    stopped = ""
    for i in range(steps + 1):
        t = reference.t[0] + i * dt
        q, v = np.asarray(sk.getPositions()), np.asarray(sk.getVelocities())
        sample = ref.at(t)              # once per step: the controller reads the same sample
        planned = sample["q"]
        height, planned_height = q[5] - reference.terrain_height, planned[5] - reference.terrain_height
        if not (np.all(np.isfinite(q)) and height >= 0.5 * planned_height):
            stopped = (f"at t = {t:.3f} s the base is {100 * height:.1f} cm above the ground, "
                       f"less than half the planned {100 * planned_height:.1f} cm: it fell")
            break
        tau = ctrl.torques(sample, q, v)
        if tau is None:
            stopped = f"at t = {t:.3f} s the controller's QP had no solution"
            break
        ts.append(t), qs.append(q), vs.append(v), qp.append(planned), taus.append(tau)
        coms.append((np.asarray(sk.getCOM()), sample["r"]))
        if i == steps:
            break
        sk.setForces(np.concatenate([np.zeros(6), tau]))
        for _ in range(substeps):
            world.step()
    return ReplayResult(controller, np.array(ts), np.array(qs), np.array(vs), np.array(qp), np.array(taus),
                        list(robot.dof_names[6:]), robot.effort_limits[6:].copy(),
                        period or span, stopped, robot.name, list(robot.dof_names),
                        *(np.array(c).reshape(-1, 3) for c in zip(*coms, strict=True)) if coms else ())
