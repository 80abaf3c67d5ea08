"""The joints' power and the cost of transport (wholebody.energetics) on a planned gait,
against torques assembled from DART's mass matrix, Coriolis and gravity terms and contact
Jacobians (wholebody.testing.reference_inverse_dynamics: none of the module's code)."""

import numpy as np
import pytest

from wholebody import energetics
from wholebody.errors import WholeBodyError
from wholebody.paths import committed_figures_dir
from wholebody.testing import reference_inverse_dynamics
from wholebody.trajectory import Trajectory


@pytest.fixture(scope="module")
def walk():
    return Trajectory.load(committed_figures_dir() / "04_walking_trot.npz")      # the committed plan


def test_joint_power_and_cost_of_transport_against_the_equations_of_motion(littledog, walk):
    """The plan's feet roll: each force acts where its sphere touches the ground, the sphere's
    radius below its centre."""
    assert walk.sphere_contact == "rolling"
    radius = {p.name: p.radius for p in littledog.all_contact_points()}
    touching = {nm: np.array([0.0, 0.0, -radius[nm]]) for nm in walk.forces}
    power = []
    for k in range(1, walk.num_knots):
        vdot = (walk.v[k] - walk.v[k - 1]) / walk.h[k - 1]
        tau = reference_inverse_dynamics(littledog, walk.q[k], walk.v[k], vdot,
                                         {nm: f[k] for nm, f in walk.forces.items()}, at=touching)
        power.append(np.abs(tau[6:] * walk.v[k, 6:]).sum())
    power = np.array(power)
    got = energetics.joint_power(littledog, walk)
    np.testing.assert_allclose(got, power, rtol=1e-9, atol=1e-9 * power.max())
    distance = np.linalg.norm(walk.r[-1, :2] - walk.r[0, :2])
    assert distance == pytest.approx(0.125, abs=1e-6)         # half of the 0.25 m stride
    expected = np.dot(walk.h, power) / (littledog.mass * 9.81 * distance)
    assert energetics.cost_of_transport(littledog, walk) == pytest.approx(expected, rel=1e-12)


def test_a_plan_that_goes_nowhere_has_no_cost_of_transport(littledog, walk):
    still = Trajectory(walk.robot, walk.dof_names, walk.t, walk.q, walk.v,
                       np.tile(walk.r[:1], (walk.num_knots, 1)), walk.rdot, walk.H, walk.forces)
    with pytest.raises(WholeBodyError, match="COM moves 0.00e\\+00 m horizontally"):
        energetics.cost_of_transport(littledog, still)
