"""Rigid loops (wholebody.loops): the internal wrench of a bar held in both hands moves no
floating-base coordinate and changes the joint torques as DART's inverse dynamics says; the
planner's least-squares choice and the certificate's min-max choice against their definitions;
the loop carried by a saved plan; the bad input."""

import numpy as np
import pytest

from wholebody import dynamics, loops
from wholebody import kinematics as K
from wholebody.errors import UnknownNameError, WholeBodyError
from wholebody.robot import load_robot
from wholebody.scenarios import atlas_salmon_ladder as SL


@pytest.fixture(scope="module")
def held():
    """Atlas holding the salmon bar at a random pose, with generalized forces of which an
    internal wrench w0 makes the most (so the loop can undo all of that, and more)."""
    robot = SL.bar_robot(load_robot("atlas"))
    rng = np.random.default_rng(7)
    q = K.random_configuration(robot, rng)
    w0 = rng.normal(scale=300.0, size=6)
    return robot, q, rng.normal(scale=5.0, size=robot.nv) + loops.internal_wrench_map(robot, q) @ w0


def test_internal_wrench_is_dart_s_load_pair(held):
    """B w against DART's inverse dynamics with +w on the left hand and -w on the right hand at
    the same world point (loads through dynamics, not the loop's Jacobians): no base force,
    joint torques lowered by B w."""
    robot, q, _ = held
    b = loops.internal_wrench_map(robot, q)
    assert b.shape == (robot.nv, 6)
    left, right = robot.frame("l_hand_grasp"), robot.frame("r_hand_grasp")
    p = K.point_position(robot, q, "l_hand_grasp")
    robot.skeleton.setPositions(q)
    tb = np.asarray(robot.skeleton.getBodyNode(right.body).getWorldTransform().matrix())
    offset = tb[:3, :3].T @ (p - tb[:3, 3])
    v, a = np.zeros(robot.nv), np.zeros(robot.nv)
    free = dynamics.inverse_dynamics(robot, q, v, a)
    for w in np.random.default_rng(1).normal(scale=100.0, size=(3, 6)):
        pair = [(left.body, left.position, w[3:], w[:3]), (right.body, offset, -w[3:], -w[:3])]
        change = dynamics.inverse_dynamics(robot, q, v, a, pair) - free
        np.testing.assert_allclose(change, -b @ w, atol=1e-9 * np.abs(w).max())
        assert np.abs(change[:6]).max() < 1e-9 * np.abs(w).max()
        assert np.abs(change[6:]).max() > 1.0           # the joints feel it


def test_projection_is_the_weighted_least_squares_choice(held):
    robot, q, tau = held
    weights = 1.0 / robot.effort_limits[6:]
    p = loops.projection(robot, q, weights)
    b = loops.internal_wrench_map(robot, q)[6:]
    out = p @ tau
    np.testing.assert_array_equal(out[:6], tau[:6])
    w = np.linalg.solve((weights[:, None] * b).T @ (weights[:, None] * b),
                        (weights[:, None] * b).T @ (weights * tau[6:]))
    np.testing.assert_allclose(out[6:], tau[6:] - b @ w, atol=1e-8 * np.abs(tau).max())
    np.testing.assert_allclose(p @ out, out, atol=1e-8 * np.abs(tau).max())          # a projection
    best = np.sum((weights * out[6:]) ** 2)
    for dw in np.random.default_rng(2).normal(scale=1.0, size=(5, 6)):
        assert np.sum((weights * (out[6:] - b @ dw)) ** 2) > best


def test_certificate_choice_minimizes_the_largest_ratio(held):
    robot, q, tau = held
    limits = robot.effort_limits[6:]
    out = loops.smallest_torque_ratios(robot, q, tau[6:], limits)
    b = loops.internal_wrench_map(robot, q)[6:]
    w = np.linalg.lstsq(b, tau[6:] - out, rcond=None)[0]
    np.testing.assert_allclose(b @ w, tau[6:] - out, atol=1e-7 * np.abs(tau).max())   # some internal wrench
    worst = np.max(np.abs(out) / limits)
    least_squares = loops.projection(robot, q, 1.0 / limits) @ tau
    assert worst <= np.max(np.abs(least_squares[6:]) / limits) + 1e-9
    assert np.max(np.abs(tau[6:]) / limits) > 2.0 > 0.5 > worst
    for dw in np.random.default_rng(3).normal(scale=0.5, size=(20, 6)):
        assert np.max(np.abs(out - b @ dw) / limits) >= worst - 1e-9


def test_a_robot_without_loops_is_left_as_it_is(atlas):
    q, tau = atlas.nominal_posture(), np.arange(atlas.nv, dtype=float)
    assert loops.internal_wrench_map(atlas, q).shape == (atlas.nv, 0)
    np.testing.assert_array_equal(loops.projection(atlas, q, np.ones(atlas.nv - 6)), np.eye(atlas.nv))
    np.testing.assert_array_equal(loops.smallest_torque_ratios(atlas, q, tau[6:], atlas.effort_limits[6:]),
                                  tau[6:])


def test_bad_input(held):
    robot, q, _ = held
    with pytest.raises(WholeBodyError, match="rigid loop 'salmon bar' exists already on atlas; loops: "):
        robot.add_rigid_loop("salmon bar", "l_hand_grasp", "r_hand_grasp")
    with pytest.raises(WholeBodyError, match="are both on body 'l_hand'; a loop joins two bodies"):
        robot.add_rigid_loop("one hand", "l_hand_grasp", "l_hand")
    with pytest.raises(UnknownNameError, match="no_such_frame"):
        robot.add_rigid_loop("another", "l_hand_grasp", "no_such_frame")
    with pytest.raises(WholeBodyError, match=r"loop weights must be 30 finite numbers > 0 \(one per joint\)"):
        loops.projection(robot, q, np.zeros(30))
    with pytest.raises(WholeBodyError, match="loop weights must be 30"):
        loops.projection(robot, q, np.ones(3))
