"""Inverse kinematics: the Fig. 2 problem from random initial guesses, infeasible problems
that must fail and say why, and bad input."""

import numpy as np
import pytest

from wholebody import constraints as C
from wholebody import kinematics as K
from wholebody.constraints import ConstraintError
from wholebody.errors import DimensionError
from wholebody.ik import InverseKinematics, random_seed
from wholebody.scenarios import fig2_ik

N_SEEDS = 20


@pytest.fixture(scope="module")
def fig2(atlas):
    return fig2_ik.build(atlas)


def test_fig2_from_random_initial_guesses(fig2):
    rng = np.random.default_rng(2014)
    results = [fig2.ik.solve(random_seed(fig2.robot, rng, fig2.ik.q_nominal)) for _ in range(N_SEEDS)]
    rate = np.mean([r.success for r in results])
    print(f"Fig. 2 IK success rate from {N_SEEDS} random initial guesses: {rate:.2f}")
    assert rate >= 0.9
    for r in results:
        if not r.success:
            assert r.violated(), "a failure names the violated constraints"
            continue
        # every constraint holds within 1e-6, checked afresh from the returned q
        for c in fig2.ik.constraints:
            aux = c.aux_initial()
            assert c.violation(c.values([r.q], aux)) <= 1e-6, c.name
            assert c.measured_violation([r.q], aux)[0] <= 1e-6, c.name
        assert np.all(r.q >= fig2.robot.position_lower - 1e-9)
        assert np.all(r.q <= fig2.robot.position_upper + 1e-9)
        assert fig2.collision.min_distance(r.q) >= fig2_ik.MIN_DISTANCE - 1e-6   # metres, not the penalty
        assert fig2_ik.gaze_angle(fig2, r.q) <= fig2_ik.GAZE_HALF_ANGLE + 1e-5


def test_infeasible_hand_target_fails_and_names_it(atlas):
    pose = K.frame_pose(atlas, atlas.nominal_posture(), "l_foot_sole")
    cons = [C.PointInBox(atlas, "l_foot_sole", pose[:3, 3], pose[:3, 3], name="left foot fixed"),
            C.Orientation(atlas, "l_foot_sole", pose[:3, :3], name="left foot flat")]
    cons.append(C.PointInBox(atlas, "r_hand_grasp", [2.5, -0.1, 1.0], [2.6, 0.1, 1.1],
                             name="hand out of reach"))
    result = InverseKinematics(atlas, cons).solve(restarts=1)
    assert not result.success
    assert "hand out of reach" in result.violated()
    assert "hand out of reach" in result.table() and "FAILED" in result.table()


def test_contradictory_constraints_never_succeed(atlas):
    cons = [C.ComBounds(atlas, [-np.inf, -np.inf, 1.5], [np.inf, np.inf, np.inf], name="COM high"),
            C.PointInBox(atlas, "l_foot_sole", [-1, -1, 0], [1, 1, 0], name="sole on ground")]
    result = InverseKinematics(atlas, cons).solve()
    assert not result.success and set(result.violated()) & {"COM high", "sole on ground"}


def test_quasi_static_balance_ik(atlas):
    """Reach forward with both feet fixed where they stand and the COM over the support."""
    q0 = atlas.nominal_posture()
    cons = []
    for sole in ("l_foot_sole", "r_foot_sole"):  # pin each foot by its sole pose (6 independent rows)
        pose = K.frame_pose(atlas, q0, sole)
        cons += [C.PointInBox(atlas, sole, pose[:3, 3], pose[:3, 3], name=f"{sole} position"),
                 C.Orientation(atlas, sole, pose[:3, :3], name=f"{sole} orientation")]
    cons.append(C.QuasiStaticBalance(atlas, ["l_foot", "r_foot"], shrink=0.8))
    cons.append(C.PointInBox(atlas, "r_hand_grasp", [0.6, -0.3, 0.8], [0.7, -0.1, 0.9], name="reach"))
    result = InverseKinematics(atlas, cons).solve()
    assert result.success, result.table()
    pts = K.contact_positions(atlas, result.q, ["l_foot", "r_foot"])
    com = K.com(atlas, result.q)
    assert pts[:, 0].min() <= com[0] <= pts[:, 0].max()


def test_ik_bad_input(atlas):
    with pytest.raises(ConstraintError, match="spans 2 knots"):
        InverseKinematics(atlas, [C.PostureChange(atlas, 0.1)])
    ik = InverseKinematics(atlas, [C.ComBounds(atlas, [-1, -1, 0.5], [1, 1, 1.5])])
    with pytest.raises(DimensionError, match=r"q_seed has shape \(3,\), expected \(36,\)"):
        ik.solve(np.zeros(3))
    with pytest.raises(ConstraintError, match="is not in this problem"):
        ik.aux_slice(C.ComBounds(atlas, [-1, -1, 0.5], [1, 1, 1.5]))


def test_collision_success_is_judged_in_metres(atlas):
    """Soles 4.96 mm above the ground at d_min = 5 mm: the hinge penalty is within 1e-6 (its
    flat band), yet the posture is 0.04 mm short, and IK must report the failure in metres."""
    from wholebody.collision import CollisionModel, WorldBox

    model = CollisionModel(atlas, world=[WorldBox.ground()])
    q = atlas.nominal_posture()
    q[5] += 0.005 - model.min_distance(q) - 0.00004
    assert model.min_distance(q) == pytest.approx(0.00496, abs=1e-9)
    c = C.MinDistance(model, d_min=0.005)
    assert c.violation(c.values([q])) <= 1e-6, "the penalty alone would call this a success"
    shortfall, units = c.measured_violation([q])
    assert units == "m" and shortfall == pytest.approx(4e-5, abs=1e-9)
    rows = {r.name: r for r in InverseKinematics(atlas, [c]).violations(q)}
    assert not rows["collision avoidance"].satisfied and rows["collision avoidance"].units == "m"
    assert 0.0008 < c.blind_band() < 0.0009
    # solved from there, the result holds d_min in metres
    result = InverseKinematics(atlas, [c], q_nominal=q).solve(q)
    assert result.success, result.table()
    assert model.min_distance(result.q) >= 0.005 - 1e-6
