"""Kinematics and centroidal quantities: Jacobians against central finite differences,
momentum against body sums, integration against DART."""

import numpy as np
import pytest

from wholebody import kinematics as K
from wholebody.spatial import so3_exp, so3_log
from wholebody.testing import random_states, tangent_fd

FRAMES = {"atlas": ["l_foot_sole", "r_hand_grasp", "head_camera", "utorso"],
          "littledog": ["front_left_foot_center", "back_right_foot_center", "body"]}


def test_point_jacobians_match_finite_differences(robot):
    for q, _ in random_states(robot):
        for frame in FRAMES[robot.name]:
            point = np.array([0.03, -0.02, 0.05])
            jac = K.point_jacobian(robot, q, frame, point)
            fd = tangent_fd(robot, q, lambda x: K.point_position(robot, x, frame, point))
            np.testing.assert_allclose(jac, fd, atol=1e-7, err_msg=frame)


def test_frame_jacobians_match_finite_differences(robot):
    for q, _ in random_states(robot, seed=1):
        for frame in FRAMES[robot.name]:
            jac = K.frame_jacobian(robot, q, frame)
            r0 = K.frame_pose(robot, q, frame)[:3, :3]
            ang = tangent_fd(robot, q, lambda x: so3_log(K.frame_pose(robot, x, frame)[:3, :3] @ r0.T))
            lin = tangent_fd(robot, q, lambda x: K.frame_pose(robot, x, frame)[:3, 3])
            np.testing.assert_allclose(jac[:3], ang, atol=1e-7, err_msg=frame)
            np.testing.assert_allclose(jac[3:], lin, atol=1e-7, err_msg=frame)


def test_contact_jacobians_stack_point_jacobians(robot):
    q, _ = random_states(robot, n=1, seed=2)[0]
    points = robot.all_contact_points()
    stacked = K.contact_jacobians(robot, q)
    fd = tangent_fd(robot, q, lambda x: K.contact_positions(robot, x))
    assert stacked.shape == (3 * len(points), robot.nv)
    np.testing.assert_allclose(stacked, fd, atol=1e-7)


def test_com_jacobian_matches_finite_differences(robot):
    for q, _ in random_states(robot, seed=3):
        np.testing.assert_allclose(K.com_jacobian(robot, q),
                                   tangent_fd(robot, q, lambda x: K.com(robot, x)), atol=1e-7)


def test_com_is_mass_weighted_body_coms(robot):
    for q, _ in random_states(robot, n=5, seed=4):
        K.com(robot, q)
        bodies = [robot.skeleton.getBodyNode(i) for i in range(len(robot.body_names))]
        masses = np.array([b.getMass() for b in bodies])
        coms = np.array([b.getCOM() for b in bodies])
        np.testing.assert_allclose(K.com(robot, q), masses @ coms / masses.sum(), atol=1e-12)
        assert masses.sum() == pytest.approx(robot.mass, rel=1e-12)


def body_momentum_sum(robot, q, v):
    """Σ_i [R_i I_i R_iᵀ ω_i + m_i (c_i − c) × ċ_i ; m_i ċ_i], straight from DART's bodies."""
    sk = robot.skeleton
    sk.setPositions(q)
    sk.setVelocities(v)
    c = np.asarray(sk.getCOM())
    k, lin = np.zeros(3), np.zeros(3)
    for i in range(sk.getNumBodyNodes()):
        b = sk.getBodyNode(i)
        rot = b.getWorldTransform().rotation()
        inertia = rot @ b.getInertia().getMoment() @ rot.T
        cdot = np.asarray(b.getCOMLinearVelocity())
        k += inertia @ b.getAngularVelocity() + b.getMass() * np.cross(b.getCOM() - c, cdot)
        lin += b.getMass() * cdot
    return np.concatenate([k, lin])


def test_centroidal_momentum_matches_body_sum(robot):
    for q, v in random_states(robot, seed=5):
        h = K.centroidal_momentum(robot, q, v)
        ref = body_momentum_sum(robot, q, v)
        assert np.linalg.norm(h - ref) <= 1e-9 * np.linalg.norm(ref)


def test_centroidal_momentum_matrix_two_paths_agree(robot):
    for q, _ in random_states(robot, n=5, seed=6):
        a = K.centroidal_momentum_matrix(robot, q)
        assert a.shape == (6, robot.nv)
        np.testing.assert_allclose(K.centroidal_momentum_matrix_composite(robot, q), a,
                                   atol=1e-10 * np.abs(a).max())


def test_linear_momentum_is_mass_times_com_velocity(robot):
    q, v = random_states(robot, n=1, seed=7)[0]
    np.testing.assert_allclose(K.centroidal_momentum(robot, q, v)[3:],
                               robot.mass * K.com_jacobian(robot, q) @ v, atol=1e-10)


def test_momentum_derivative_matches_central_differences(robot):
    for q, v in random_states(robot, n=10, seed=8):
        analytic = K.centroidal_momentum_dq(robot, q, v)
        fd = tangent_fd(robot, q, lambda x: K.centroidal_momentum(robot, x, v), eps=1e-6)
        scale = max(1.0, np.abs(fd).max())
        np.testing.assert_allclose(analytic, fd, atol=1e-7 * scale)


def test_momentum_derivative_in_coordinates(robot):
    """d(Av)/dq with respect to the raw q (rotation-vector base) through tangent_map."""
    q, v = random_states(robot, n=1, seed=9)[0]
    analytic = K.centroidal_momentum_dq(robot, q, v) @ K.tangent_map(robot, q)
    eps = 1e-6
    fd = np.column_stack([(K.centroidal_momentum(robot, q + eps * e, v)
                           - K.centroidal_momentum(robot, q - eps * e, v)) / (2 * eps)
                          for e in np.eye(robot.nq)])
    np.testing.assert_allclose(analytic, fd, atol=1e-7 * max(1.0, np.abs(fd).max()))


def test_integrate_matches_dart(robot):
    sk = robot.skeleton
    for q, v in random_states(robot, n=5, seed=10):
        for dt in (0.01, 0.3):
            sk.setPositions(q)
            sk.setVelocities(v)
            sk.integratePositions(dt)
            np.testing.assert_allclose(K.integrate(robot, q, v, dt), sk.getPositions(), atol=1e-10)
    sk.setVelocities(np.zeros(robot.nv))


def test_integrate_difference_round_trip(robot):
    for q, v in random_states(robot, seed=11):
        q1 = K.integrate(robot, q, 0.2 * v, 1.0)
        np.testing.assert_allclose(K.difference(robot, q, q1), 0.2 * v, atol=1e-9)
        np.testing.assert_allclose(K.integrate(robot, q, K.difference(robot, q, q1)), q1, atol=1e-9)


def test_integrate_is_not_adding_velocities(atlas):
    q = np.zeros(atlas.nq)
    q[:3] = [0.0, 0.0, 1.0]
    v = np.zeros(atlas.nv)
    v[0] = 1.0  # spin about world x
    q1 = K.integrate(atlas, q, v, 0.5)
    np.testing.assert_allclose(so3_exp(q1[:3]), so3_exp([0.5, 0, 0]) @ so3_exp(q[:3]), atol=1e-12)
    assert not np.allclose(q1[:3], q[:3] + 0.5 * v[:3])


def test_tangent_map_relates_coordinates_and_tangent(robot):
    q, _ = random_states(robot, n=1, seed=12)[0]
    dq = 1e-6 * np.random.default_rng(0).normal(size=robot.nq)
    np.testing.assert_allclose(K.integrate(robot, q, K.tangent_map(robot, q) @ dq), q + dq, atol=1e-11)
