"""The left/right mirror derived from a robot's names and joint axes (trajopt.gait)."""

import numpy as np
import pytest

from wholebody import kinematics as K
from wholebody.trajopt.gait import PSEUDO, VECTOR, GaitError, Mirror, other_side

# How far each model's two sides are from mirror images (measured; the models are written from
# published numbers, data/README.md). LittleDog's back right hip pitch sits 2.9 mm off its
# mirror. Atlas's joint origins agree to 2e-6 m, but its mid torso has its COM 13 mm off the
# mid-plane, and its forearms' COMs differ from their mirrors by up to 3 mm, as published; so
# its centroidal momentum mirrors only to about 1 % on random motions.
POINT_ASYMMETRY = {"atlas": 1e-5, "littledog": 3e-3}
MOMENTUM_ASYMMETRY = {"atlas": 2e-2, "littledog": 5e-3}     # relative to the largest entry


def test_side_names_swap():
    assert other_side("front_left_foot") == "front_right_foot"
    assert other_side("back_right_knee") == "back_left_knee"
    assert other_side("l_leg_hpz") == "r_leg_hpz" and other_side("r_foot_toe_in") == "l_foot_toe_in"
    assert other_side("back_bkz") == "back_bkz" and other_side("neck_ay") == "neck_ay"


def test_mirror_from_axes_is_an_involution_that_mirrors_the_kinematics(robot):
    """The mirror image of a random configuration puts every contact point where the
    reflection of its partner's point was, and the mirror of the mirror is the identity; the
    centroidal momentum mirrors as [pseudo-vector; vector]."""
    mirror = Mirror.from_robot(robot)
    rng = np.random.default_rng(7)
    points = robot.all_contact_points()
    by_name = {p.name: p for p in points}
    partners = [by_name[mirror.points[p.name]] for p in points]
    for _ in range(5):
        q = K.random_configuration(robot, rng)
        v = rng.standard_normal(robot.nv)
        np.testing.assert_array_equal(mirror.coordinates(mirror.coordinates(q)), q)
        here = K.contact_positions(robot, q, points)
        there = K.contact_positions(robot, mirror.coordinates(q), partners)
        np.testing.assert_allclose(there, VECTOR * here, atol=POINT_ASYMMETRY[robot.name])
        h, hm = K.centroidal_momentum(robot, q, v), K.centroidal_momentum(robot, mirror.coordinates(q),
                                                                         mirror.coordinates(v))
        np.testing.assert_allclose(hm, np.r_[PSEUDO * h[:3], VECTOR * h[3:]],
                                   atol=MOMENTUM_ASYMMETRY[robot.name] * np.abs(h).max())


def test_mirror_signs_follow_the_axes_not_the_names(atlas, littledog):
    """Pitch joints (axis along y) keep their sign, roll and yaw joints (x, z) flip; joints on
    the mid-plane map to themselves. LittleDog's map is the one its gaits were first planned
    with, written by name: hip rolls flip, hip and knee pitches keep their sign."""
    m = Mirror.from_robot(atlas)
    sign = {name: m.sign[i] for i, name in enumerate(atlas.dof_names)}
    source = {name: atlas.dof_names[m.source[i]] for i, name in enumerate(atlas.dof_names)}
    assert source["l_leg_kny"] == "r_leg_kny" and sign["l_leg_kny"] == 1.0
    assert sign["l_leg_hpx"] == -1.0 and sign["l_leg_hpz"] == -1.0 and sign["r_arm_shx"] == -1.0
    assert source["back_bkz"] == "back_bkz" and sign["back_bkz"] == -1.0 and sign["back_bky"] == 1.0
    assert m.points["l_foot_heel_out"] == "r_foot_heel_out"
    dog = Mirror.from_robot(littledog)
    names = littledog.dof_names
    flipped = {"floating_base_rot_x", "floating_base_rot_z", "floating_base_pos_y"}
    expected = [-1.0 if name in flipped or "hip_roll" in name else 1.0 for name in names]
    np.testing.assert_array_equal(dog.sign, expected)
    np.testing.assert_array_equal(dog.source, [names.index(other_side(name)) for name in names])


def test_mirror_refuses_a_joint_without_a_partner(littledog):
    with pytest.raises(GaitError, match="joints without a partner of the swapped name"):
        Mirror.from_robot(littledog, swap=lambda name: name.replace("left", "middle"))


def test_phase_table_stance_refinement_and_intervals():
    """A two-point symmetric table: stance flags, refinement that keeps the stance times, and
    the stance intervals over three periods, merged where a stance crosses the period seam."""
    from wholebody.trajopt.gait import PhaseTable

    table = PhaseTable(("a", "b"), 5, {"a": (1, 3), "b": None}, "test")
    np.testing.assert_array_equal(table.stance(), [[1, 1, 1, 0, 0], [0, 0, 0, 0, 0]])
    fine = table.refined(2)
    assert fine.num_knots == 9 and fine.spans == {"a": (1, 5), "b": None}
    partner = {"a": "b", "b": "a"}
    ivals = table.intervals(0.1, partner)              # half period 0.4 s, period 0.8 s
    np.testing.assert_allclose(ivals["a"], [(-0.8, -0.6), (0.0, 0.2), (0.8, 1.0)], atol=1e-12)
    np.testing.assert_allclose(ivals["b"], [(-0.4, -0.2), (0.4, 0.6), (1.2, 1.4)], atol=1e-12)
    clear = table.clearance(0.1, 0.01, 0.1, partner)
    np.testing.assert_allclose(clear[0], [0, 0, 0, 0.01, 0.01])
    np.testing.assert_allclose(clear[1], [0.01, 0.01, 0.01, 0.01, 0.0])
    with pytest.raises(GaitError, match="never touches the ground"):
        table.intervals(0.1)
    with pytest.raises(GaitError, match="positive integer"):
        table.refined(1.5)


def test_periodic_ties_and_force_pairs(littledog):
    from wholebody.trajopt.gait import force_pairs, periodic_ties

    assert force_pairs(["a", "b"]) == [(i, i, 1.0) for i in range(6)]
    assert force_pairs(["a", "b"], {"a": "b", "b": "a"})[:3] == [(0, 3, 1.0), (1, 4, -1.0), (2, 5, 1.0)]
    from wholebody.scenarios import littledog_gaits as gaits

    tr, _ = gaits.build("walking_trot", littledog)
    rows = len(tr.linear_constraints()[1])
    periodic_ties(tr, {"v": [(0, 0, -1.0)]})
    a, lo, hi = tr.linear_constraints()
    assert len(lo) == rows + 1 and lo[-1] == hi[-1] == 0.0
    row = a.tocsr()[rows]
    assert sorted(row.indices) == sorted([tr.layout.idx["v"][0, 0], tr.layout.idx["v"][tr.N - 1, 0]])
    with pytest.raises(GaitError, match=r"unknown block 'w' in the periodic ties; blocks: \["):
        periodic_ties(tr, {"w": [(0, 0, 1.0)]})
