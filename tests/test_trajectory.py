"""Trajectories: the .npz format, the verification table, and its physics (the inverse-
dynamics residual of a sampled motion shrinks as the knots get denser)."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from wholebody import kinematics as K
from wholebody import testing
from wholebody.contact import static_vertical_forces
from wholebody.errors import DimensionError, ModelLoadError, UnknownNameError, WholeBodyError
from wholebody.trajectory import Trajectory
from wholebody.verify import airborne_knots, longest_run, verify_trajectory


def make(robot, t, qs, vs, forces=None):
    pairs = list(zip(qs, vs, strict=True))
    return Trajectory(robot.name, robot.dof_names, t, qs, vs, [K.com(robot, q) for q in qs],
                      [K.com_jacobian(robot, q) @ v for q, v in pairs],
                      [K.centroidal_momentum(robot, q, v) for q, v in pairs], forces or {})


def free_flight(robot, duration=0.3, fine=1e-4):
    """LittleDog tumbling through the air (no contact), by DART forward dynamics with
    semi-implicit Euler at a fine step; returns the states at every fine step."""
    qs, vs = testing.free_flight(robot, robot.nominal_posture(), int(round(duration / fine)), fine)
    return qs, vs, fine


def test_free_flight_residual_shrinks_with_more_knots(littledog):
    qs, vs, fine = free_flight(littledog)
    residual = {}
    for n in (16, 31, 61):
        idx = np.linspace(0, len(qs) - 1, n).round().astype(int)
        report = verify_trajectory(littledog, make(littledog, idx * fine, qs[idx], vs[idx]))
        assert report.value("|com(q) - r|") < 1e-12 and report.value("|A(q) v - H| (angular)") < 1e-10
        assert report.value("|A(q) v - H| (linear) / m") < 1e-10
        residual[n] = report.value("inverse dynamics floating-base residual")
    print("free-flight floating-base residual / (m g) at N = 16, 31, 61:", residual)
    assert residual[31] < 0.7 * residual[16] and residual[61] < 0.7 * residual[31]


def test_static_stance_verifies(atlas):
    q = atlas.nominal_posture()
    n = 5
    forces = static_vertical_forces(atlas, q, ["l_foot", "r_foot"])
    traj = make(atlas, np.linspace(0, 1, n), [q] * n, [np.zeros(atlas.nv)] * n,
                {name: np.tile(f, (n, 1)) for name, f in forces.items()})
    report = verify_trajectory(atlas, traj, mu=0.5, stance={name: np.ones(n, bool) for name in forces})
    for row in report.rows:
        if row.name != "joint torque / effort limit":
            assert row.value < 1e-9, (row.name, row.value)
    assert report.passed and "PASSED" in report.table(), report.table()
    assert 0 < report.value("joint torque / effort limit") < 1, "standing needs torque, within Atlas's limits"
    assert "inverse dynamics floating-base residual" in report.table()
    # dropping the forces leaves gravity unbalanced, and the table says so
    bare = make(atlas, np.linspace(0, 1, n), [q] * n, [np.zeros(atlas.nv)] * n)
    unbalanced = verify_trajectory(atlas, bare).value("inverse dynamics floating-base residual")
    assert unbalanced == pytest.approx(1.0)
    assert not verify_trajectory(atlas, bare).passed


def test_airborne_knots(littledog):
    """Standing: no knot airborne; lifted by 1 mm at knots 2-3: those two (one knot interval of
    flight); a sphere foot counts from its lowest point; an unknown point name is refused."""
    home = littledog.nominal_posture()
    qs = np.tile(home, (6, 1))
    qs[2:4, 5] += 0.001
    names = ["front_left_foot", "front_right_foot", "back_left_foot", "back_right_foot"]
    traj = make(littledog, np.linspace(0, 0.5, 6), qs, np.zeros((6, littledog.nv)),
                {nm: np.zeros((6, 3)) for nm in names})
    flags = airborne_knots(littledog, traj)
    assert flags.tolist() == [False, False, True, True, False, False]
    assert longest_run(flags) == 2 and longest_run([False]) == 0
    assert not airborne_knots(littledog, traj, margin=0.002).any()
    bad = make(littledog, np.linspace(0, 0.5, 6), qs, np.zeros((6, littledog.nv)), {"paw": np.zeros((6, 3))})
    with pytest.raises(UnknownNameError, match="paw"):
        airborne_knots(littledog, bad)


def test_save_load_round_trip(tmp_path, littledog):
    qs, vs, fine = free_flight(littledog, duration=0.01)
    traj = make(littledog, np.arange(len(qs)) * fine, qs, vs,
                {"front_left_foot": np.ones((len(qs), 3))})
    path = traj.save(tmp_path / "flight.npz")
    back = Trajectory.load(path)
    assert back.robot == "littledog" and back.dof_names == littledog.dof_names
    for name in ("t", "q", "v", "r", "rdot", "H"):
        np.testing.assert_array_equal(getattr(back, name), getattr(traj, name))
    np.testing.assert_array_equal(back.forces["front_left_foot"], traj.forces["front_left_foot"])
    with np.load(path) as raw:  # readable with numpy alone
        expected = {"t", "q", "v", "r", "rdot", "H", "force/front_left_foot", "robot", "dof_names"}
        assert expected <= set(raw.files)
        assert "sphere_contact" not in raw.files       # "held", the default of files without it
    assert back.sphere_contact == "held"
    traj.sphere_contact, traj.bounded_rows = "rolling", {"floating-base residual force": "within 0.2 m g"}
    back = Trajectory.load(traj.save(tmp_path / "rolling.npz"))
    assert back.sphere_contact == "rolling" and back.bounded_rows == traj.bounded_rows


def test_show_writes_html(tmp_path, littledog):
    qs, vs, fine = free_flight(littledog, duration=0.05)
    path = make(littledog, np.arange(len(qs)) * fine, qs, vs).save(tmp_path / "flight.npz")
    done = subprocess.run([sys.executable, "-m", "wholebody.cli", "show", str(path), "--html",
                           str(tmp_path / "flight.html")], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "flight.html").stat().st_size > 500_000 and "wrote" in done.stdout


def test_trajectory_bad_input(tmp_path, atlas, littledog):
    q = atlas.nominal_posture()
    with pytest.raises(DimensionError, match=r"q has shape \(2, 35\), expected \(2, 36\)"):
        Trajectory("atlas", atlas.dof_names, [0, 1], np.zeros((2, 35)), np.zeros((2, 36)),
                   np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 6)))
    with pytest.raises(DimensionError, match=r"force at 'x' has shape \(3,\)"):
        make(atlas, [0, 1], [q, q], [np.zeros(36)] * 2, {"x": np.zeros(3)})
    with pytest.raises(WholeBodyError, match="non-decreasing"):
        make(atlas, [1, 0], [q, q], [np.zeros(36)] * 2)
    with pytest.raises(WholeBodyError, match=r"sphere_contact must be one of \('rolling', 'held'\), "
                                             r"got 'slide'"):
        Trajectory("atlas", atlas.dof_names, [0, 1], [q, q], np.zeros((2, 36)), np.zeros((2, 3)),
                   np.zeros((2, 3)), np.zeros((2, 6)), sphere_contact="slide")
    with pytest.raises(ModelLoadError, match="does not exist"):
        Trajectory.load(tmp_path / "none.npz")
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    with pytest.raises(ModelLoadError, match="not a wholebody trajectory"):
        Trajectory.load(tmp_path / "other.npz")
    traj = make(atlas, [0, 1], [q, q], [np.zeros(36)] * 2)
    with pytest.raises(WholeBodyError, match="trajectory is for robot 'atlas'"):
        verify_trajectory(littledog, traj)
    with pytest.raises(DimensionError, match="stance of 'l_foot_toe_in' has shape"):
        verify_trajectory(atlas, traj, stance={"l_foot_toe_in": [True]})


def _damaged_files(tmp_path, good: Path) -> dict[str, Path]:
    raw = good.read_bytes()
    files = {}
    for name, content in (("empty", b""), ("truncated", raw[: len(raw) // 2]),
                          ("random", np.random.default_rng(0).bytes(4096))):
        files[name] = tmp_path / f"{name}.npz"
        files[name].write_bytes(content)
    flipped = bytearray(raw)
    at = raw.index(b"\x93NUMPY", raw.index(b"q.npy")) + 200      # inside the q array's data
    flipped[at] ^= 0xFF
    files["flipped byte"] = tmp_path / "flipped.npz"
    files["flipped byte"].write_bytes(bytes(flipped))
    np.savez(tmp_path / "objects.npz", q=np.array([{"code": 1}], dtype=object))
    files["pickled entry"] = tmp_path / "objects.npz"
    files["directory"] = tmp_path / "a_folder.npz"
    files["directory"].mkdir()
    return files


EXPECTED_REASON = {"empty": "is empty", "truncated": "not a trajectory file",
                   "random": "not a trajectory file", "flipped byte": "damaged",
                   "pickled entry": "not a numpy array", "directory": "is a directory"}


def test_damaged_files_give_a_clear_error(tmp_path, littledog):
    """Each damaged file gets a ModelLoadError naming what is wrong, never numpy's traceback
    and never the advice to load with allow_pickle (which would run code from the file)."""
    qs, vs, fine = free_flight(littledog, duration=0.05)
    good = make(littledog, np.arange(len(qs)) * fine, qs, vs).save(tmp_path / "good.npz")
    for kind, path in _damaged_files(tmp_path, good).items():
        with pytest.raises(ModelLoadError) as err:
            Trajectory.load(path)
        assert EXPECTED_REASON[kind] in str(err.value), (kind, str(err.value))
        assert "allow_pickle" not in str(err.value), kind
        done = subprocess.run([sys.executable, "-m", "wholebody.cli", "show", str(path)], capture_output=True,
                              text=True, timeout=120)
        assert done.returncode == 2 and "Traceback" not in done.stderr, kind
        assert "allow_pickle" not in done.stderr, kind
        assert done.stderr.startswith("error: ") and EXPECTED_REASON[kind] in done.stderr, (kind, done.stderr)




def test_model_additions_travel_with_the_plan(tmp_path, atlas):
    """A plan's added contact sets and rigid loops are saved with it, and the robot it loads
    has them (the certificate of a loaded plan then chooses the loop's internal wrench)."""
    q = atlas.nominal_posture()
    traj = make(atlas, [0.0, 0.1], [q, q], [np.zeros(atlas.nv)] * 2)
    traj.contact_sets = {"bar": {"bar_end": ["l_hand", [0.0, -0.5, 0.0], 0.025]}}
    traj.rigid_loops = {"bar": ["l_hand_grasp", "r_hand_grasp"]}
    back = Trajectory.load(traj.save(tmp_path / "held.npz"))
    assert back.contact_sets == traj.contact_sets and back.rigid_loops == traj.rigid_loops
    robot = back.load_robot()
    assert robot.rigid_loops == {"bar": ("l_hand_grasp", "r_hand_grasp")}
    assert [p.name for p in robot.contact_set("bar")] == ["bar_end"]

    def torque_note(robot, traj):
        rows = verify_trajectory(robot, traj).rows
        return next(r for r in rows if r.name == "joint torque / effort limit").note

    assert "internal wrench" not in torque_note(atlas, traj)
    assert "bar: the internal wrench of least torque at each knot" in torque_note(robot, back)
