"""LittleDog dropped from rest lands on flat ground, and nobody tells the planner when each
foot touches down: every foot is an unscheduled contact (complementarity between its gap and
its normal force, :mod:`wholebody.trajopt.complementarity`) at every knot but the first.

The smallest whole-body problem with contact the solver decides (18 DOF, 12 knots), for the
tests and for teaching: knot 0 holds the robot at rest with its feet ``height`` above the
ground; the last knot is at rest again. The costs pull toward the standing posture and keep
velocities and COM accelerations small. Not a scene of the paper.
"""

from __future__ import annotations

import numpy as np

from .. import kinematics as K
from ..robot import Robot, load_robot
from ..surfaces import Plane
from ..trajopt.errors import TranscriptionError
from ..trajopt.schedule import ContactSchedule
from ..trajopt.transcription import Transcription

NUM_KNOTS = 12
HEIGHT = 0.08           # [m] the feet above the ground at knot 0
MU = 0.8
H_BOUNDS = (0.01, 0.06)  # [s]
TOTAL_TIME = (0.1, 0.8)  # [s]


def build(height: float = HEIGHT, num_knots: int = NUM_KNOTS, mu: float = MU, scheduled=None,
          robot: Robot | None = None):
    """(transcription, initial guess). ``scheduled``: None for unscheduled contact, or
    {foot: knots in stance} to schedule it instead (the comparison, with a force at every
    stance knot as complementarity allows: ``contact_forces="knot"``)."""
    robot = robot or load_robot("littledog")
    if not (np.isfinite(height) and height > 0):
        raise TranscriptionError(f"the drop height must be > 0 [m], got {height}")
    n = int(num_knots)
    feet = [p.name for p in robot.all_contact_points()]
    ground = Plane.ground(0.0, mu)
    stance = np.zeros((len(feet), n), bool)
    if scheduled is None:
        schedule = ContactSchedule(feet, stance, unscheduled={f: (ground, range(1, n)) for f in feet})
    else:
        for j, f in enumerate(feet):
            stance[j, list(scheduled.get(f, []))] = True
        schedule = ContactSchedule(feet, stance)
    joints = np.r_[np.ones(3), np.zeros(3), np.ones(robot.nq - 6)]
    # complementarity lets a force act at every knot where the gap is closed (the paper's
    # timing), so the schedule it chose is planned with that timing too: the same contacts
    tr = Transcription(robot, n, schedule, H_BOUNDS, TOTAL_TIME, mu=mu, clearance=0.0, Q=joints,
                       Qv=0.01 * np.ones(robot.nv), Q_comddot=0.01 * np.ones(3), contact_forces="knot")
    q0 = robot.nominal_posture()
    q0[5] += height
    tr.add_bound("q", [0], None, q0, q0)
    tr.add_bound("v", [0], None, 0.0, 0.0)
    tr.add_bound("v", [n - 1], None, 0.0, 0.0)
    return tr, initial_guess(tr, q0)


def initial_guess(tr: Transcription, q0) -> np.ndarray:
    """The posture lowered from q0 to the standing one over the first four intervals, then
    held; forces a quarter of the weight each from then on; h = 0.04 s."""
    L, robot = tr.layout, tr.robot
    x = np.zeros(tr.n)
    qn = robot.nominal_posture()
    for k in range(tr.N):
        s = min(1.0, k / 4)
        x[L.idx["q"][k]] = (1 - s) * q0 + s * qn
        x[L.idx["r"][k]] = K.com(robot, x[L.idx["q"][k]])
    x[L.idx["h"]] = 0.04
    x[L.idx["F"][5:]] = np.tile([0.0, 0.0, 1.0 / tr.P], tr.P)
    return np.clip(x, tr.lower, tr.upper)


__all__ = ["HEIGHT", "NUM_KNOTS", "build", "initial_guess"]
