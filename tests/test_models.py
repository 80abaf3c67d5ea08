"""The project's robot models against the reference facts (data/README.md cites them)."""

import re

import numpy as np
import pytest

from wholebody import kinematics as K
from wholebody import paths

ATLAS_MASS_ALL_LINKS = 175.118  # kg, sensor placeholders lumped into their parent links
LITTLEDOG_MASS = 2.7464  # kg


def test_atlas_mass(atlas):
    assert abs(atlas.mass - ATLAS_MASS_ALL_LINKS) <= 0.005 * ATLAS_MASS_ALL_LINKS
    assert atlas.mass == pytest.approx(ATLAS_MASS_ALL_LINKS, abs=1e-3)


def test_littledog_mass(littledog):
    assert littledog.mass == pytest.approx(LITTLEDOG_MASS, rel=0.005)


def test_atlas_zero_configuration_heights(atlas):
    q = np.zeros(atlas.nq)
    soles = K.contact_positions(atlas, q, ["l_foot", "r_foot"])
    pelvis_above_soles = q[5] - soles[:, 2].min()
    assert pelvis_above_soles == pytest.approx(0.93845, abs=2e-3)
    assert np.ptp(soles[:, 2]) < 1e-12, "both soles flat at zero joint angles"
    com_above_ground = K.com(atlas, q)[2] - soles[:, 2].min()
    assert com_above_ground == pytest.approx(1.2293, abs=2e-3)


def test_littledog_home_height(littledog):
    q = littledog.nominal_posture()
    feet = K.contact_positions(littledog, q)
    radius = littledog.contact_set("front_left")[0].radius
    assert radius == pytest.approx(0.0103)
    assert (feet[:, 2] - radius).min() == pytest.approx(0.0, abs=1e-12)
    assert q[5] == pytest.approx(0.1459, abs=2e-3)
    home = {"front_left_hip_roll": 0.1, "front_right_hip_roll": -0.1, "front_left_hip_pitch": 1.0,
            "back_left_hip_pitch": -1.0, "front_left_knee": -1.55, "back_right_knee": 1.55}
    for name, value in home.items():
        assert q[littledog.dof_index(name)] == value


def test_dof_counts(atlas, littledog):
    assert (atlas.nq, atlas.nv) == (36, 36)
    assert (littledog.nq, littledog.nv) == (18, 18)
    assert len(atlas.body_names) == 31


def test_atlas_nominal_posture_stands(atlas):
    q = atlas.nominal_posture()
    soles = K.contact_positions(atlas, q, ["l_foot", "r_foot"])
    assert np.abs(soles[:, 2]).max() < 1e-9, "all eight sole corners on the ground"
    assert np.all(q >= atlas.position_lower) and np.all(q <= atlas.position_upper)
    c = K.com(atlas, q)
    assert soles[:, 0].min() < c[0] < soles[:, 0].max(), "COM over the support polygon"


def _documented_dof_order(robot_name):
    text = (paths.SOURCE_ROOT / "data" / "README.md").read_text()
    section = text.split(f"<!-- dof-order:{robot_name} -->")[1].split("<!-- /dof-order -->")[0]
    return re.findall(r"^\|\s*\d+\s*\|\s*`([^`]+)`", section, flags=re.M)


def test_dof_order_is_documented(robot):
    assert _documented_dof_order(robot.name) == robot.dof_names


def test_named_frames(atlas, littledog):
    for f in ["l_foot_sole", "r_foot_sole", "l_foot_toe", "r_foot_toe", "l_foot_heel",
              "r_foot_heel", "l_hand_palm", "r_hand_palm", "l_hand_grasp", "r_hand_grasp",
              "head_camera"]:
        assert f in atlas.frame_names
    for leg in ["front_left", "front_right", "back_left", "back_right"]:
        assert f"{leg}_foot_center" in littledog.frame_names
        assert len(littledog.contact_set(leg)) == 1


def test_head_camera_looks_forward(atlas):
    pose = K.frame_pose(atlas, np.zeros(atlas.nq), "head_camera")
    np.testing.assert_allclose(pose[:3, 2], [1, 0, 0], atol=1e-9)


def test_joint_limits(atlas, littledog):
    i = atlas.dof_index("l_leg_kny")
    assert (atlas.position_lower[i], atlas.position_upper[i]) == (0.0, 2.35637)
    assert atlas.effort_limits[i] == 890 and atlas.velocity_limits[i] == 12
    assert np.all(np.isinf(littledog.effort_limits)), "the source gives no effort limits"
    assert np.all(np.isinf(atlas.position_lower[:6]))


def test_collision_geometry_is_primitive(robot):
    allowed = {"BoxShape", "CylinderShape", "SphereShape", "CapsuleShape"}
    kinds = set()
    for i in range(robot.skeleton.getNumBodyNodes()):
        for node in robot.skeleton.getBodyNode(i).getShapeNodes():
            if node.hasCollisionAspect():
                kinds.add(node.getShape().getType())
    assert kinds and kinds <= allowed
    if robot.name == "littledog":
        assert {"CapsuleShape", "SphereShape", "BoxShape"} <= kinds
