"""LittleDog gaits of the paper's Fig. 7 (gait tables of RobotLocomotion/LittleDog
gaitOptimization.m, see ../shared/reference/scenes/littledog.md)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import kinematics as K
from ..robot import Robot, load_robot
from ..trajopt.transcription import ContactSchedule, Transcription, TranscriptionError

FEET = ["front_left_foot", "front_right_foot", "back_left_foot", "back_right_foot"]


@dataclass(frozen=True)
class Gait:
    name: str
    num_knots: int
    speed: float        # [m/s]
    stride: float       # [m]
    symmetric: bool     # half stride, mirrored
    stance: dict        # foot -> (first, last) 1-based stance knots, or None

    @property
    def period(self) -> float:
        """Optimized duration [s]: half the stride period when symmetric."""
        full = self.stride / self.speed
        return full / 2 if self.symmetric else full


GAITS = {
    "walking_trot": Gait("walking_trot", 21, 0.4, 0.25, True,
                         {"front_left_foot": (1, 11), "front_right_foot": (9, 21),
                          "back_left_foot": (9, 21), "back_right_foot": (1, 11)}),
    "running_trot": Gait("running_trot", 21, 0.9, 0.55, True,
                         {"front_left_foot": None, "front_right_foot": (4, 17),
                          "back_left_foot": (4, 17), "back_right_foot": None}),
}


def schedule(gait: Gait) -> ContactSchedule:
    stance = np.zeros((len(FEET), gait.num_knots), bool)
    for j, foot in enumerate(FEET):
        span = gait.stance[foot]
        if span is not None:
            stance[j, span[0] - 1:span[1]] = True
    return ContactSchedule(list(FEET), stance)


def mirror(robot: Robot) -> list[tuple[int, int, float]]:
    """(i, j, sign): q_i at the start equals sign * q_j at the end of a half stride (left and
    right legs swap, hip rolls change sign; base y, roll and yaw change sign; base x free)."""
    out = []
    for i, name in enumerate(robot.dof_names):
        if name.startswith("floating_base"):
            axis = name.rsplit("_", 2)[-2:]
            if axis == ["pos", "x"]:
                continue
            sign = -1.0 if axis in (["pos", "y"], ["rot", "x"], ["rot", "z"]) else 1.0
            out.append((i, i, sign))
            continue
        other = name.replace("left", "@").replace("right", "left").replace("@", "right")
        out.append((i, robot.dof_index(other), -1.0 if "hip_roll" in name else 1.0))
    return out


def build(gait: str | Gait, robot: Robot | None = None, scheme: str = "momentum"):
    """The transcription of a gait (a name from GAITS, or a Gait) and its initial guess."""
    if isinstance(gait, str):
        if gait not in GAITS:
            raise TranscriptionError(f"unknown gait {gait!r}; gaits: {sorted(GAITS)}")
        gait = GAITS[gait]
    robot = robot or load_robot("littledog")
    n, T = gait.num_knots, gait.period
    home = robot.nominal_posture()
    Q = np.ones(robot.nq)
    for name, w in (("floating_base_pos_x", 0), ("floating_base_pos_y", 0), ("floating_base_rot_x", 10),
                    ("floating_base_rot_z", 10)):
        Q[robot.dof_index(name)] = w
    for i, name in enumerate(robot.dof_names):
        if "hip_roll" in name:
            Q[i] = 5
    tr = Transcription(robot, n, schedule(gait), (T / (2 * n), 2 * T / n), (0.9 * T, 1.1 * T), mu=1.0,
                       clearance=0.01, q_nominal=home, Q=Q, Qv=1.0, Q_comddot=1.0, Q_force=5.0,
                       scheme=scheme)
    L = tr.layout
    # base orientation fixed (the original's q(4:6) = 0)
    for k in range(n):
        tr.lower[L.idx["q"][k, :3]] = 0.0
        tr.upper[L.idx["q"][k, :3]] = 0.0
        tr.lower[L.idx["r"][k, 2]] = 0.125              # COM height
        tr.lower[L.idx["rd"][k, 0]] = 0.0                # moving forward
    tr.lower[L.idx["r"][0, :2]] = 0.0
    tr.upper[L.idx["r"][0, :2]] = 0.0
    tr.lower[L.idx["rd"][0, 2]] = tr.upper[L.idx["rd"][0, 2]] = 0.0
    goal = gait.stride / 2 if gait.symmetric else gait.stride
    tr.lower[L.idx["r"][n - 1, 0]] = tr.upper[L.idx["r"][n - 1, 0]] = goal
    if gait.symmetric:
        for i, j, sign in mirror(robot):
            tr.add_linear([L.idx["q"][0, i], L.idx["q"][n - 1, j]], [1.0, -sign], 0.0, 0.0)
        for a, sign in ((0, 1.0), (1, -1.0), (2, 1.0)):
            tr.add_linear([L.idx["v"][0, 3 + a], L.idx["v"][n - 1, 3 + a]], [1.0, -sign], 0.0, 0.0)
            tr.add_linear([L.idx["rd"][0, a], L.idx["rd"][n - 1, a]], [1.0, -sign], 0.0, 0.0)
    return tr, initial_guess(tr, gait, home)


def initial_guess(tr: Transcription, gait: Gait, home) -> np.ndarray:
    """Home posture sliding forward at the gait speed, with a COM height profile that obeys
    Newton's law for the schedule: falling freely (rdd_z = -g) at knots with no foot down and
    pushed up evenly at the others, so that the vertical velocity comes back to zero over the
    period; the stance forces carry m (g + rdd_z), shared by the feet down."""
    robot, L, n = tr.robot, tr.layout, tr.N
    goal = gait.stride / 2 if gait.symmetric else gait.stride
    h = gait.period / (n - 1)
    down = tr.stance.sum(axis=0)
    flight = down == 0
    rdd_z = np.where(flight, -9.81, 0.0)
    if flight.any() and (~flight).any():
        rdd_z[~flight] = 9.81 * flight.sum() / (~flight).sum()
    rd_z = np.concatenate([[0.0], np.cumsum(h * rdd_z[1:])])   # backward Euler
    r_z = np.concatenate([[0.0], np.cumsum(h * rd_z[1:])])
    r_z -= r_z.min()
    x = np.zeros(tr.n)
    com_home = K.com(robot, home)
    for k in range(n):
        q = home.copy()
        q[3] += goal * k / (n - 1) - com_home[0]
        q[5] += r_z[k]
        x[L.idx["q"][k]] = q
        x[L.idx["v"][k, 3]] = goal / gait.period
        x[L.idx["v"][k, 5]] = rd_z[k]
        x[L.idx["r"][k]] = K.com(robot, q)
        x[L.idx["rd"][k]] = [goal / gait.period, 0.0, rd_z[k]]
        x[L.idx["rdd"][k, 2]] = rdd_z[k]
        for j in np.flatnonzero(tr.stance[:, k]):
            x[L.idx["F"][k, 3 * j + 2]] = (1.0 + rdd_z[k] / 9.81) / down[k]
    x[L.idx["h"]] = h
    return x
