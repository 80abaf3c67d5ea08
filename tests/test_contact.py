"""Friction cones and contact wrenches that realize a centroidal motion (Fig. 1)."""

import numpy as np
import pytest

from wholebody import kinematics as K
from wholebody.contact import (
    ContactModelError,
    FrictionCone,
    GraspContact,
    PointContact,
    solve_contact_wrenches,
)
from wholebody.scenarios import fig1_contact_wrenches as fig1
from wholebody.verify import inverse_dynamics


def feet(robot, mu=0.7):
    cone = FrictionCone((0, 0, 1), mu)
    return [PointContact(p.name, cone) for p in robot.contact_set("l_foot") + robot.contact_set("r_foot")]


def test_friction_cone():
    cone = FrictionCone((0, 0, 2), 0.5)
    np.testing.assert_allclose(cone.normal, [0, 0, 1])
    assert cone.violation([0.4, 0, 1]) == 0.0
    assert cone.violation([1.0, 0, 1]) == pytest.approx(0.5)
    assert cone.violation([0, 0, -1]) > 0
    for e in cone.edges(4):
        assert cone.violation(e) < 1e-12 and e[2] > 0
    for bad in (0.0, -1.0, np.nan):
        with pytest.raises(ContactModelError, match="friction coefficient mu must be a finite number > 0"):
            FrictionCone((0, 0, 1), bad)
    with pytest.raises(ContactModelError, match="contact normal must be a finite non-zero"):
        FrictionCone((0, 0, 0), 1.0)
    with pytest.raises(ContactModelError, match="at least 3 edges"):
        cone.edges(2)


def test_static_stance_wrenches(atlas):
    q = atlas.nominal_posture()
    result = solve_contact_wrenches(atlas, q, feet(atlas))
    mg = atlas.mass * 9.81
    assert result.success
    assert np.abs(result.residual).max() <= 1e-6 * mg
    for f in result.forces.values():
        assert FrictionCone((0, 0, 1), 0.7).violation(f) <= 1e-6 * mg
    zero = np.zeros(atlas.nv)
    id_result = inverse_dynamics(atlas, q, zero, zero, result.as_wrenches())
    assert np.abs(id_result.base_residual).max() <= 1e-6 * mg


def test_sideways_push_needs_friction(atlas):
    q = atlas.nominal_posture()
    sideways = (0, 1.0, 0)  # 1 m/s^2 sideways needs mu >= 1/9.81 (and does not tip Atlas over)
    assert solve_contact_wrenches(atlas, q, feet(atlas, mu=0.15), com_acceleration=sideways).success
    slippery = solve_contact_wrenches(atlas, q, feet(atlas, mu=0.08), com_acceleration=sideways)
    assert slippery.status == "infeasible" and not slippery.success


def test_fig1_wrench_balance_and_dart(atlas):
    fig = fig1.build(atlas)
    assert fig.posture.success, fig.posture.table()
    w = fig.wrenches
    mg = atlas.mass * 9.81
    assert w.success
    assert np.abs(w.residual).max() <= 1e-6 * mg
    com = K.com(atlas, fig.posture.q)
    feet_xy = K.contact_positions(atlas, fig.posture.q, ["l_foot", "r_foot"])[:, :2]
    assert com[1] > feet_xy[:, 1].max(), "the COM is outside the feet: the hand must help"
    hand = w.forces["l_hand_grasp"]
    assert np.linalg.norm(hand) <= fig1.HAND_FORCE_MAX * mg * (1 + 1e-6) and np.linalg.norm(hand) > 0.05 * mg
    assert np.all(np.abs(w.torques["l_hand_grasp"]) <= fig1.HAND_TORQUE_MAX * (1 + 1e-6))
    for name, f in w.forces.items():
        if name != "l_hand_grasp":
            assert FrictionCone((0, 0, 1), fig1.MU).violation(f) <= 1e-6 * mg
    # the wrenches and the matching acceleration satisfy full rigid-body dynamics (DART)
    vdot = fig1.consistent_acceleration(fig)
    result = inverse_dynamics(atlas, fig.posture.q, np.zeros(atlas.nv), vdot, w.as_wrenches())
    assert np.abs(result.base_residual).max() <= 1e-6 * mg


def test_contact_wrench_bad_input(atlas):
    q = atlas.nominal_posture()
    with pytest.raises(ContactModelError, match="no contacts given"):
        solve_contact_wrenches(atlas, q, [])
    with pytest.raises(ContactModelError, match="grasp force_max must be > 0"):
        GraspContact("l_hand_grasp", 0.0, 1.0)
    with pytest.raises(ContactModelError, match="com_acceleration must be a finite 3-vector"):
        solve_contact_wrenches(atlas, q, feet(atlas), com_acceleration=(0, np.nan, 0))
