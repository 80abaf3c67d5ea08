"""Inverse dynamics through DART, against the centroidal quantities."""

import numpy as np
import pytest

from wholebody import kinematics as K
from wholebody.contact import static_vertical_forces
from wholebody.robot import GRAVITY
from wholebody.testing import random_states, reference_inverse_dynamics
from wholebody.verify import inverse_dynamics

LITTLEDOG_FEET = ["front_left", "front_right", "back_left", "back_right"]


@pytest.mark.parametrize("name,sets", [("atlas", ["l_foot", "r_foot"]), ("littledog", LITTLEDOG_FEET)])
def test_static_stance_residual(name, sets, atlas, littledog):
    robot = {"atlas": atlas, "littledog": littledog}[name]
    q = robot.nominal_posture()
    forces = static_vertical_forces(robot, q, sets)
    assert all(f[2] > 0 for f in forces.values()), "a stance that pushes on the ground"
    zero = np.zeros(robot.nv)
    result = inverse_dynamics(robot, q, zero, zero, forces)
    mg = robot.mass * 9.81
    assert np.abs(result.base_residual).max() <= 1e-9 * mg
    # Without the contact forces the base must carry the weight: force m g up.
    unsupported = inverse_dynamics(robot, q, zero, zero)
    np.testing.assert_allclose(unsupported.base_residual[3:], [0, 0, mg], atol=1e-9 * mg)


def test_base_residual_is_centroidal_momentum_rate(robot):
    """tau_base = [k' + (c - o) x f; f] with f = l' - m g and H' = A a + d(Av)/dq v."""
    for q, v in random_states(robot, n=5, seed=20):
        a = np.random.default_rng(1).normal(size=robot.nv)
        hdot = K.centroidal_momentum_matrix(robot, q) @ a + K.centroidal_momentum_dq(robot, q, v) @ v
        f = hdot[3:] - robot.mass * GRAVITY
        c, o = K.com(robot, q), q[3:6]
        expected = np.concatenate([hdot[:3] + np.cross(c - o, f), f])
        result = inverse_dynamics(robot, q, v, a)
        np.testing.assert_allclose(result.base_residual, expected, atol=1e-8 * max(1, np.abs(expected).max()))


def test_wrench_with_torque_and_named_frame(atlas):
    q = atlas.nominal_posture()
    zero = np.zeros(atlas.nv)
    torque = np.array([1.0, 2.0, 3.0])
    plain = inverse_dynamics(atlas, q, zero, zero)
    pushed = inverse_dynamics(atlas, q, zero, zero, {"l_hand_palm": np.concatenate([torque, np.zeros(3)])})
    np.testing.assert_allclose(plain.base_residual[:3] - pushed.base_residual[:3], torque, atol=1e-9)
    assert isinstance(pushed.torque("l_leg_kny"), float)


def _wrenches_at_contact_points(robot, rng):
    """Random world-frame wrenches at every contact point: a force, and at one point a torque."""
    names = [p.name for p in robot.all_contact_points()]
    out = {nm: rng.normal(scale=0.2 * robot.mass * 9.81, size=3) for nm in names}
    out[names[0]] = np.concatenate([rng.normal(size=3), out[names[0]]])
    return out


def test_inverse_dynamics_equals_mass_matrix_form_whatever_pose_came_before(robot):
    """The generalized forces equal M vdot + C + g - sum J^T w (DART's terms, assembled
    independently) to 1e-9, and do not depend on the pose the skeleton was left in: a
    world-frame force added before the pose is set would act through the previous pose."""
    rng = np.random.default_rng(7)
    states = random_states(robot, n=4, seed=3)
    previous = [q for q, _ in random_states(robot, n=3, seed=11)] + [robot.nominal_posture()]
    for q, v in states:
        vdot = rng.normal(size=robot.nv)
        wrenches = _wrenches_at_contact_points(robot, rng)
        expected = reference_inverse_dynamics(robot, q, v, vdot, wrenches)
        scale = max(1.0, np.abs(expected).max())
        for before in previous:
            robot.skeleton.setPositions(before)
            got = inverse_dynamics(robot, q, v, vdot, wrenches).generalized_forces
            np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9 * scale)
