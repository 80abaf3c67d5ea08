"""Kinematics of all knots at once (wholebody.knot_kinematics) against DART and the one-knot
functions, and the batched SO(3) helpers against the scalar ones."""

import numpy as np
import pytest

from wholebody import kinematics as K
from wholebody import knot_kinematics as KK
from wholebody import spatial as S
from wholebody.errors import DimensionError, NonFiniteError
from wholebody.testing import random_states


def test_body_poses_match_dart(robot):
    states = random_states(robot, n=6, seed=20)
    q = np.array([s[0] for s in states])
    tree = KK.tree(robot)
    poses = KK.world_transforms(tree, q)
    for k in range(len(q)):
        robot.skeleton.setPositions(q[k])
        for i, body in enumerate(tree.bodies):
            np.testing.assert_allclose(poses[k, i], body.getWorldTransform().matrix(), atol=1e-12,
                                       err_msg=body.getName())


def test_all_knots_match_the_one_knot_functions(robot):
    states = random_states(robot, n=6, seed=21)
    q, v = np.array([s[0] for s in states]), np.array([s[1] for s in states])
    points = robot.all_contact_points()
    out = KK.evaluate(robot, q, points, v=v)
    for k in range(len(q)):
        e = K.tangent_map(robot, q[k])
        np.testing.assert_allclose(out.com[k], K.com(robot, q[k]), atol=1e-12)
        a = K.centroidal_momentum_matrix(robot, q[k])           # DART's mass matrix
        np.testing.assert_allclose(out.momentum_matrix[k], a, atol=1e-10 * np.abs(a).max())
        np.testing.assert_allclose(out.points[k], K.contact_positions(robot, q[k], points), atol=1e-12)
        np.testing.assert_allclose(out.com_dq[k], K.com_jacobian(robot, q[k]) @ e, atol=1e-12)
        np.testing.assert_allclose(out.points_dq[k].reshape(-1, robot.nq),
                                   K.contact_jacobians(robot, q[k], points) @ e, atol=1e-12)
        np.testing.assert_allclose(out.momentum_dq[k], K.centroidal_momentum_dq(robot, q[k], v[k]) @ e,
                                   atol=1e-12 * max(1.0, np.abs(out.momentum_dq[k]).max()))
        for j, p in enumerate(points):      # each point's body: its rotation, angular velocity
            np.testing.assert_allclose(out.rotations[k, j], K.frame_pose(robot, q[k], p.body)[:3, :3],
                                       atol=1e-12)
            np.testing.assert_allclose(out.turns_dq[k, j], K.frame_jacobian(robot, q[k], p.body)[:3] @ e,
                                       atol=1e-12)
    values = KK.evaluate(robot, q, points, derivatives=False)
    assert values.com_dq is None and values.momentum_dq is None
    np.testing.assert_array_equal(values.momentum_matrix, out.momentum_matrix)


def test_knot_kinematics_bad_input(littledog):
    q = np.tile(littledog.nominal_posture(), (3, 1))
    with pytest.raises(DimensionError, match=rf"expected \(N, {littledog.nq}\)"):
        KK.evaluate(littledog, q[:, :5])
    bad = q.copy()
    bad[1, 4] = np.nan
    with pytest.raises(NonFiniteError, match=r"knots \[1\]"):
        KK.evaluate(littledog, bad)
    with pytest.raises(DimensionError, match="v has 2 rows, q has 3"):
        KK.evaluate(littledog, q, v=np.zeros((2, littledog.nv)))


def test_batched_so3_helpers_match_the_scalar_ones():
    rng = np.random.default_rng(3)
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    rotvecs = np.r_[rng.normal(size=(40, 3)), 1e-9 * rng.normal(size=(3, 3)), 1e-7 * rng.normal(size=(3, 3)),
                    [(np.pi - 1e-8) * axis, np.pi * axis]]
    for many, one in ((S.so3_exps, S.so3_exp), (S.so3_left_jacobians, S.so3_left_jacobian),
                      (S.so3_left_jacobian_inverses, S.so3_left_jacobian_inverse), (S.skews, S.skew)):
        np.testing.assert_allclose(many(rotvecs), [one(r) for r in rotvecs], atol=1e-13, err_msg=one.__name__)
    rotations = S.so3_exps(rotvecs)
    np.testing.assert_allclose(S.so3_logs(rotations), [S.so3_log(r) for r in rotations], atol=1e-12)
