"""The default cost of a transcription (the terms of :mod:`.transcription`'s docstring):
posture, velocity, COM acceleration and contact force tracked at every knot with the nominal
time step h0, and the joints' and the floating base's accelerations."""

from __future__ import annotations

import numpy as np

from . import accelerations
from .costs import Costs, FactorCost, QuadraticCost


def default_costs(layout, robot, num_knots: int, mg: float, h0: float, q_nominal, Q=None, Qv=None,
                  Q_comddot=None, Q_force: float = 0.0, Q_joint_acc: float = 0.0,
                  Q_base_acc: float = 0.0) -> Costs:
    """The named terms "posture", "velocity", "COM acceleration", "contact force" and, where
    their weights are not all zero, "joint acceleration" and "base acceleration"."""
    Q = np.zeros(robot.nq) if Q is None else np.broadcast_to(np.asarray(Q, float), (robot.nq,))
    Qv = np.zeros(robot.nv) if Qv is None else np.broadcast_to(np.asarray(Qv, float), (robot.nv,))
    Qc = np.zeros(3) if Q_comddot is None else np.broadcast_to(np.asarray(Q_comddot, float), (3,))
    every = np.arange(num_knots)
    costs = Costs(layout.size)
    force = np.zeros(layout.size)
    force[layout.idx["F"]] = 2 * h0 * Q_force * mg**2       # F in m g, weighed in newtons
    for term in (QuadraticCost.tracking("posture", layout, "q", every, Q, q_nominal, scale=h0),
                 QuadraticCost.tracking("velocity", layout, "v", every, Qv, scale=h0),
                 QuadraticCost.tracking("COM acceleration", layout, "rdd", every, Qc, scale=h0),
                 QuadraticCost("contact force", force, np.zeros(layout.size))):
        costs.add(term)
    for name, weight, dofs in (("joint acceleration", Q_joint_acc, "joints"),
                               ("base acceleration", Q_base_acc, "base")):
        factor = accelerations.cost_factor(layout, robot, weight, h0, dofs)
        if factor.shape[0]:
            costs.add(FactorCost(name, factor))
    return costs


__all__ = ["default_costs"]
