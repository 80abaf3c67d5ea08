"""Atlas through the obstructed doorway (Fig. 4): the scene's geometry, its problem, its
continuation's parts and its bad input. Nothing here solves it: notebook 06 does, under nbval
(``docs/scenes/atlas_door.md``)."""

import numpy as np
import pytest

from wholebody.collision import CollisionModel, WorldBox
from wholebody.scenarios import atlas_door as AD
from wholebody.scenarios import atlas_running as AR
from wholebody.trajopt import solvers
from wholebody.trajopt.stages import StageRecord


@pytest.fixture(scope="module")
def stride(request):
    """The running problem and its kinematic guess, standing in for a periodic plan where
    only the boundary postures matter (no test here needs a solved stride)."""
    atlas = request.getfixturevalue("atlas")
    return AR.build(AR.Running(between=None), atlas)


def test_paper_geometry():
    """The opening is y in [-0.33, 0.50], z in [0, 2]; the beam's axis is 1.63 m above the
    ground at the door's centre, tilted 30 degrees."""
    wall1, wall2, lintel, beam = AD.paper_obstacles()
    lo1, hi1 = wall1.aabb()
    lo2, hi2 = wall2.aabb()
    assert hi1[1] == pytest.approx(-0.33) and lo2[1] == pytest.approx(0.50)
    assert lintel.aabb()[0][2] == pytest.approx(2.0) and hi1[0] == pytest.approx(-0.1)
    a, b = np.array(beam.start), np.array(beam.end)
    s = (0.085 - a[1]) / (b[1] - a[1])
    assert (a + s * (b - a))[2] == pytest.approx(1.63, abs=0.005)
    assert np.degrees(np.arctan2(b[2] - a[2], b[1] - a[1])) == pytest.approx(30.0)


def test_problem_takes_the_stride_ends(atlas, stride):
    """Every coordinate but the base's x and y fixed at both ends to the stride's, with H, H'
    and the COM velocity; the base starts at x <= -1 and ends at x >= END_X; no periodicity;
    collision against the door's obstacles."""
    str_tr, str_x = stride
    tr = AD.build(str_tr, str_x, AD.Doorway(), atlas)
    q, x_dof = str_tr.layout.get(str_x, "q"), atlas.dof_index("floating_base_pos_x")
    iq = tr.layout.idx["q"]
    for k in (0, tr.N - 1):
        fixed = [i for i in range(atlas.nq) if i not in (x_dof, x_dof + 1)]
        np.testing.assert_array_equal(tr.lower[iq[k, fixed]], q[k, fixed])
        np.testing.assert_array_equal(tr.upper[iq[k, fixed]], q[k, fixed])
        for block in ("rd", "k", "kd"):
            value = str_tr.layout.get(str_x, block)[k]
            np.testing.assert_array_equal(tr.lower[tr.layout.idx[block][k]], value)
    assert tr.upper[iq[0, x_dof]] == -1.0 and tr.lower[iq[-1, x_dof]] == AD.END_X
    assert tr.upper[iq[-1, x_dof]] == np.inf
    assert "periodicity" not in tr.linear_names()
    names = {w.name for w in tr.set_handle("collision").set.constraint.model.world}
    assert names == {"ground", "wall1", "wall2", "lintel", "beam"}


def test_continuation_stages(atlas, stride):
    """The step lengthened from the stride's own 1 m to END_X with no obstacle, then the
    obstacles eased in from EASE_DISTANCE away, then the doorway with collision at the knots
    only and no velocity limit or residual bound (as every stage before), last the door
    itself; the first seed is the stride moved to start at start_x, otherwise unchanged."""
    door = AD.Doorway()
    stages = AD.stages(door)
    assert len(stages) == AD.LENGTHEN_STAGES + AD.EASE_STAGES + 2 and stages[-1] is door
    assert all(s.between == 0 and not s.velocity_limits and s.residual_bound is None for s in stages[:-1])
    assert stages[-2].obstacles == door.obstacles and door.between == AD.BETWEEN and door.velocity_limits
    assert AD.stages(stages[-2])[-1] is stages[-2]     # a knots-only doorway is its own last stage, once
    assert stages[-2] not in AD.stages(stages[-2])[:-1]
    stages = stages[:-1]
    ends = [s.end_x for s in stages[:AD.LENGTHEN_STAGES]]
    assert ends[0] > door.start_x + 1.0 and ends[-1] == pytest.approx(AD.END_X) and np.all(np.diff(ends) > 0)
    assert all(s.obstacles == () for s in stages[:AD.LENGTHEN_STAGES])
    beams = [s.beam() for s in stages[AD.LENGTHEN_STAGES:]]
    lift = [b.start[2] - door.beam().start[2] for b in beams]
    assert lift[0] == pytest.approx(AD.EASE_DISTANCE) and lift[-1] == 0 and np.all(np.diff(lift) < 0)
    walls = [dict((o.name, o) for o in s.obstacles)["wall1"].center[1] for s in stages[AD.LENGTHEN_STAGES:]]
    assert np.all(np.diff(walls) > 0), "wall1 moves in from -y"
    str_tr, str_x = stride
    seed = AD.shifted_stride(str_tr, str_x, -1.0)
    q0, q = str_tr.layout.get(str_x, "q"), str_tr.layout.get(seed, "q")
    x_dof = atlas.dof_index("floating_base_pos_x")
    assert q[0, x_dof] == -1.0
    np.testing.assert_allclose(q[:, x_dof] - q0[:, x_dof], q[0, x_dof] - q0[0, x_dof])
    np.testing.assert_array_equal(np.delete(q, x_dof, axis=1), np.delete(q0, x_dof, axis=1))
    # moved sideways too: the base and the COM alike, nothing else
    side = AD.shifted_stride(str_tr, str_x, -1.0, y=AD.SEED_Y)
    moved = side - seed
    ix = str_tr.layout.idx
    np.testing.assert_allclose(moved[ix["q"][:, x_dof + 1]], AD.SEED_Y)
    np.testing.assert_allclose(moved[ix["r"][:, 1]], AD.SEED_Y)
    assert np.count_nonzero(moved) == 2 * str_tr.N


def test_a_stage_that_fails_with_the_momenta_held_is_solved_free_then_pulled_back(atlas, stride, monkeypatch):
    """solve()'s continuation with a stand-in solver that fails the doorway's last stage the
    first time (its boundary momenta held) and solves everything else: that stage is solved
    again with them free, then MOMENTUM_STAGES times with them pulled back in equal steps from
    the free solution's to the stride's, each from the solution before; the knots-only doorway
    (held_first false) starts free and is pulled back alike; the returned problem holds the
    stride's momenta again. Every solve before the last stage's is a seed, solved to
    SEED_TOLERANCE with no optimality test; the last stage's solves get the caller's options."""
    from types import SimpleNamespace

    from wholebody.trajopt.sets import InterpolatedCollision

    str_tr, str_x = stride
    door = AD.Doorway(residual_bound=None)      # the residual's rounds call the solver elsewhere
    stages = AD.stages(door)
    knots_only, last = stages[-2:]
    assert [AD.held_first(s, door) for s in stages] == [True] * (len(stages) - 2) + [False, True]
    calls = []

    def fake_solve(tr, x, **options):
        lower = AD.boundary_momenta(tr, tr.lower)
        is_last = any(isinstance(c, InterpolatedCollision) for c in tr.sets)
        first_of_last = is_last and not any(c[2] for c in calls)
        calls.append((bool(np.all(np.isfinite(lower))), lower.copy(), is_last, options))
        solved = np.array(x, float)
        solved[tr.layout.idx["k"][0]] += 1.0            # a free solution moves the first knot's H
        return SimpleNamespace(converged=not first_of_last, x=solved, interrupted=False)

    monkeypatch.setattr(solvers, "solve", fake_solve)
    done = AD.solve(str_tr, str_x, door, atlas, max_iterations=50)
    tr, result = done.problem, done.result
    m = AD.MOMENTUM_STAGES
    given = {"method": "scp", "max_iterations": 50}
    seed = {**given, "tolerance": AD.SEED_TOLERANCE, "optimality": np.inf}
    assert [c[3] for c in calls] == [seed] * (len(calls) - 2 - m) + [given] * (2 + m)
    assert len(calls) == len(stages) + 1 + 2 * m and result.converged
    pulled = [f"pulled back {i}/{m}" for i in range(1, m + 1)]
    assert [d.notes["momenta"] for d in done if d.notes["stage"] == knots_only] == ["free"] + pulled
    assert [d.notes["momenta"] for d in done if d.notes["stage"] == last] == ["held", "free"] + pulled
    assert done[-1].name == AD.describe(last, door) + f" (boundary momenta {pulled[-1]})"
    assert [held for held, _, is_last, _ in calls if is_last] == [True, False] + [True] * m
    stride_momenta = AD.boundary_momenta(tr, tr.lower)
    pulled_back = np.array([c[1] for c in calls[-m:]])
    gap = np.linalg.norm(pulled_back - stride_momenta, axis=1)
    assert np.all(np.diff(gap) < 0) and gap[-1] == pytest.approx(0.0)
    np.testing.assert_array_equal(AD.boundary_momenta(tr, tr.upper), stride_momenta)


def test_boundary_momenta_held_freed_and_refused(atlas, stride):
    """build() holds the COM velocity, H and H' of both ends at the stride's; hold_momenta
    frees them (None) or holds them at given values, and refuses values of the wrong size."""
    str_tr, str_x = stride
    tr = AD.build(str_tr, str_x, AD.Doorway(), atlas)
    held = AD.boundary_momenta(tr, tr.lower)
    stride_ends = np.concatenate([str_tr.layout.get(str_x, b)[[0, -1]].ravel() for b in AD.MOMENTA])
    np.testing.assert_array_equal(held, stride_ends)
    np.testing.assert_array_equal(AD.boundary_momenta(tr, tr.upper), stride_ends)
    AD.hold_momenta(tr, None)
    assert np.all(AD.boundary_momenta(tr, tr.lower) == -np.inf)
    assert np.all(AD.boundary_momenta(tr, tr.upper) == np.inf)
    AD.hold_momenta(tr, held + 0.5)
    np.testing.assert_array_equal(AD.boundary_momenta(tr, tr.lower), held + 0.5)
    np.testing.assert_array_equal(AD.boundary_momenta(tr, tr.upper), held + 0.5)
    with pytest.raises(AD.DoorError, match=r"the boundary momenta are 18 numbers, got shape \(3,\)"):
        AD.hold_momenta(tr, held[:3])


@pytest.mark.parametrize("where, box_x", [("start", -1.0), ("end", AD.END_X)])
def test_obstacle_in_the_start_or_end_posture(atlas, stride, where, box_x):
    wall = WorldBox("crate", (box_x, 0.0, 1.0), (0.2, 1.0, 2.0))
    with pytest.raises(AD.DoorError, match=rf"obstacle 'crate' is -?[0-9.]+ m from the {where} posture's "
                                           rf".* less than d_min = 0.03 m"):
        AD.build(*stride, AD.Doorway(obstacles=(wall,)), atlas)


@pytest.mark.parametrize("kwargs, message", [
    ({"end_x": -1.5}, r"end_x = -1.5 must be past start_x = -1.0"),
    ({"start_x": float("nan")}, "start_x must be finite, got nan"),
    ({"between": -2}, "between must be an integer >= 0, got -2"),
    ({"max_time": 0.0}, r"max_time must be > 0 s, got 0.0"),
    ({"residual_bound": 0.0}, r"residual_bound must be > 0 m g or None, got 0.0"),
])
def test_bad_doorway_settings(kwargs, message):
    with pytest.raises(AD.DoorError, match=message):
        AD.Doorway(**kwargs)


def test_beam_clearance_per_knot(atlas, stride):
    """beam_clearance is the smallest distance of any body to the beam, knot by knot: with the
    stride moved to start 0.6 m before the door its torso passes inside the beam."""
    str_tr, str_x = stride
    traj = str_tr.trajectory(AD.shifted_stride(str_tr, str_x, AD.DOOR_X - 0.6))
    clearance = AD.beam_clearance(atlas, traj)
    beam = CollisionModel(atlas, world=[AD.Doorway().beam()], only_between=([], []))
    assert clearance.shape == (str_tr.N,)
    assert clearance[3] == pytest.approx(beam.min_distance(traj.q[3]))
    assert clearance.min() < 0 < clearance[0]


def test_beam_reports_need_a_beam(atlas, stride):
    walls_only = AD.Doorway(obstacles=AD.paper_obstacles()[:3])
    traj = stride[0].trajectory(stride[1])
    with pytest.raises(AD.DoorError, match="the scene has no obstacle named 'beam'"):
        AD.beam_clearance(atlas, traj, walls_only)
    with pytest.raises(AD.DoorError, match="the scene has no obstacle named 'beam'"):
        AD.head_under_beam(atlas, traj, walls_only)


@pytest.mark.parametrize("bad", [0.0, -1e-3, float("nan")])
def test_bad_seed_tolerance(atlas, stride, bad):
    with pytest.raises(AD.DoorError, match=rf"seed_tolerance must be > 0 or None, got {bad}"):
        AD.solve(*stride, AD.Doorway(), atlas, seed_tolerance=bad)


def test_a_seeds_status_names_its_tolerance():
    """A solve before the last stage's is a seed: its status gives the tolerance it ended within
    (SCP tests no optimality there); the last stage's and a failed seed's are the result's."""
    from types import SimpleNamespace

    def result(ok):
        return SimpleNamespace(converged=ok, success=ok, status=lambda: "the result's own status")

    def record(ok, tolerance=None):
        notes = {"stage": AD.Doorway(), "momenta": "held", "seed_tolerance": tolerance}
        return StageRecord("a stage", None, result(ok), notes)

    assert record(True, 1e-4).status() == "seed, every set within 0.0001"
    assert record(False, 1e-4).status() == "the result's own status"
    assert record(True).status() == "the result's own status"


def test_seeds_minimize_their_distance_from_their_start(atlas, stride, monkeypatch):
    """A seed's problem has one cost term, its distance from the point it starts from
    (SEED_DISTANCE x sum ((x - x0) / s)^2, s SCP's trust scale): zero there, the weighted sum of
    squares at a point moved off it; the last stage's solves see the scene's costs; after the
    continuation the problem has the scene's terms again."""
    from types import SimpleNamespace

    from wholebody.trajopt.scp import trust_scale

    seen = []

    def fake_solve(tr, x, **options):
        x = np.array(x, float)
        step = np.linspace(-1e-3, 1e-3, tr.n)
        seen.append((options.get("tolerance"), list(tr.costs.terms), tr.cost(x), tr.cost(x + step),
                     AD.SEED_DISTANCE * np.sum((step / trust_scale(tr)) ** 2)))
        return SimpleNamespace(converged=True, x=x, interrupted=False)

    monkeypatch.setattr(solvers, "solve", fake_solve)
    door = AD.Doorway(residual_bound=None)
    tr = AD.solve(*stride, door, atlas).problem
    scene_terms = list(AD.build(*stride, door, atlas).costs.terms)
    assert "posture" in scene_terms and list(tr.costs.terms) == scene_terms
    seeds = [s for s in seen if s[0] == AD.SEED_TOLERANCE]
    assert seeds and len(seen) - len(seeds) == 1            # the last stage: one solve, held
    for _, terms, at_start, moved, expected in seeds:
        assert terms == [AD.SEED_START] and at_start == pytest.approx(0.0, abs=1e-9)
        assert moved == pytest.approx(expected, rel=1e-9)
    assert seen[-1][1] == scene_terms


def test_without_seeds_every_solve_gets_the_callers_options(atlas, stride, monkeypatch):
    """seed_tolerance=None: every stage solved as the caller asks, none as a seed."""
    from types import SimpleNamespace


    options = []

    def fake_solve(tr, x, **kwargs):
        options.append(kwargs)
        terms.append(list(tr.costs.terms))
        return SimpleNamespace(converged=True, x=np.array(x, float), interrupted=False)

    terms = []
    monkeypatch.setattr(solvers, "solve", fake_solve)
    door = AD.Doorway(residual_bound=None)
    done = AD.solve(*stride, door, atlas, seed_tolerance=None, tolerance=1e-7)
    assert options == [{"method": "scp", "tolerance": 1e-7}] * len(options)
    assert AD.SEED_START not in {name for names in terms for name in names}     # the scene's costs
    assert len(options) == len(AD.stages(door)) + AD.MOMENTUM_STAGES     # the knots-only doorway pulled back
    assert all(d.notes["seed_tolerance"] is None for d in done)


def test_within_torque_limits_holds_the_torques_at_their_limits_and_the_residual(atlas, stride, monkeypatch):
    """The doorway's last solve: every joint torque within its full effort limit (no margin)
    and the floating-base residual within LIMITS_RESIDUAL_BOUND, with rows where a torque or a
    residual entry is at TORQUE_THRESHOLD of its bound (a stand-in solver returns the plan as it
    is, so there is one solve)."""
    from types import SimpleNamespace

    from wholebody.trajopt.torques import FloatingBaseResidual, JointTorqueLimits

    tr = AD.build(*stride, AD.Doorway(), atlas)
    x0 = np.clip(AD.shifted_stride(*stride, -1.0), tr.lower, tr.upper)
    monkeypatch.setattr(solvers, "solve", lambda problem, x, **options: SimpleNamespace(
        x=np.array(x, float), success=True, converged=True, interrupted=False))
    log = AD.within_torque_limits(tr, x0)
    torques = [c for c in tr.sets if isinstance(c, JointTorqueLimits)]
    residual = [c for c in tr.sets if isinstance(c, FloatingBaseResidual)]
    assert len(log) == 1 and len(torques) == 1 and torques[0].fraction == 1.0
    assert [c.bound for c in residual][-1] == AD.LIMITS_RESIDUAL_BOUND
    assert log[0].notes["pairs"] == torques[0].pairs.sum() + residual[-1].pairs.sum() > 0
