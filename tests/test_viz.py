"""Offscreen snapshots and meshcat export: files that show what they should, no leftover
processes."""

import os

import matplotlib.image as mpimg
import numpy as np
import pytest

from wholebody import kinematics as K
from wholebody.errors import DimensionError
from wholebody.viz import geometry as G
from wholebody.viz.meshcat_view import Viewer
from wholebody.viz.snapshot import Camera, Snapshot


def test_primitive_meshes_are_closed_and_sized():
    for tris, extent in [(G.box([0.1, 0.2, 0.3]), [0.1, 0.2, 0.3]),
                         (G.cylinder(0.05, 0.4), [0.1, 0.1, 0.4]),
                         (G.sphere(0.1), [0.2, 0.2, 0.2]),
                         (G.capsule(0.05, 0.2), [0.1, 0.1, 0.3])]:
        pts = tris.reshape(-1, 3)
        np.testing.assert_allclose(np.ptp(pts, axis=0), extent, rtol=0.02)
        # a closed surface: the signed volume (divergence theorem) is positive and near the truth
        volume = abs(np.einsum("ij,ij->i", tris[:, 0], np.cross(tris[:, 1], tris[:, 2])).sum() / 6)
        assert volume > 0.5 * np.prod(extent) * (np.pi / 6)


def test_snapshot_draws_robot_and_annotations(tmp_path, atlas):
    q = atlas.nominal_posture()
    snap = Snapshot(size=(400, 300), camera=Camera(azim=-30, elev=10))
    snap.add_ground(size=(1.5, 1.5))
    snap.add_ghosts(atlas, [q, q], alpha=0.3)
    snap.add_arrow(K.com(atlas, q), [0, 0, -0.5], color="tab:red")
    snap.add_points(K.contact_positions(atlas, q))
    snap.add_region([[0.3, -0.2, 0.001], [0.6, -0.2, 0.001], [0.6, 0.2, 0.001], [0.3, 0.2, 0.001]])
    snap.add_cone(K.frame_pose(atlas, q, "head_camera")[:3, 3], [1, 0, 0], np.radians(15), 0.5)
    snap.add_box([0.8, 0, 1.0], [0.05, 1.0, 2.0], color="tan", alpha=0.5)
    path = snap.render(tmp_path / "atlas.png")
    img = mpimg.imread(path)
    assert img.shape[:2] == (300, 400)
    drawn = img[..., :3].min(axis=2) < 0.95
    assert 0.05 < drawn.mean() < 0.9
    red = (img[..., 0] > 0.6) & (img[..., 1] < 0.4) & (img[..., 2] < 0.4)
    assert red.any(), "the red arrow is visible"


def test_snapshot_bad_input(tmp_path):
    snap = Snapshot()
    with pytest.raises(ValueError, match="empty"):
        snap.render(tmp_path / "x.png")
    with pytest.raises(DimensionError, match=r"region vertices have shape \(2, 3\)"):
        snap.add_region(np.zeros((2, 3)))
    with pytest.raises(DimensionError, match=r"origin has shape \(2,\)"):
        snap.add_arrow([0, 0], [0, 0, 1])


def test_static_html_animation_starts_no_process(tmp_path, littledog):
    children_before = _children()
    q0 = littledog.nominal_posture()
    qs = np.array([q0 + 0.01 * k for k in range(5)])
    with Viewer() as view:
        view.add_ground()
        view.add_robot(littledog)
        view.animate(qs, np.linspace(0, 1, 5))
        page = view.save_html(tmp_path / "dog.html")
        assert view.window.counts["set_animation"] == 1
        shapes = sum(node.hasVisualAspect() for b in littledog.body_names
                     for node in littledog.skeleton.getBodyNode(b).getShapeNodes())
        assert view.window.counts["set_object"] == shapes + 1  # the robot and the ground
    text = page.read_text()
    assert "MeshCat.Viewer" in text and page.stat().st_size > 500_000
    assert _children() == children_before
    view = Viewer()
    view.add_robot(littledog)
    with pytest.raises(DimensionError, match=r"qs has shape \(5, 3\), expected \(N, 18\)"):
        view.animate(np.zeros((5, 3)))
    with pytest.raises(DimensionError, match="times must be 5 non-decreasing values"):
        view.animate(qs, [0, 1, 0.5, 2, 3])


def test_live_viewer_server_is_shut_down(littledog):
    view = Viewer(live=True)
    proc = view.window.server_proc
    assert proc.poll() is None and view.url().startswith("http://127.0.0.1")
    view.add_robot(littledog)
    assert "MeshCat.Viewer" in view.static_html()
    view.close()
    assert proc.poll() is not None


def _children():
    me = str(os.getpid())
    out = set()
    for pid in os.listdir("/proc"):
        if pid.isdigit():
            try:
                with open(f"/proc/{pid}/stat") as f:
                    if f.read().split(") ")[1].split()[1] == me:
                        out.add(pid)
            except (OSError, IndexError):
                pass
    return out


def _flight_plan(littledog, n=9):
    """A short planned-looking trajectory: standing, then two airborne knots, then standing."""
    from wholebody.trajectory import Trajectory

    q = np.tile(littledog.nominal_posture(), (n, 1))
    q[3:6, 5] += 0.02
    feet = [p.name for p in littledog.all_contact_points()]
    stance = {nm: np.r_[np.ones(3, bool), np.zeros(3, bool), np.ones(n - 6, bool)] for nm in feet}
    forces = {nm: np.outer(stance[nm], [0.0, 0.0, 0.25 * littledog.mass * 9.81]) for nm in feet}
    t = np.linspace(0.0, 0.4, n)
    r = np.array([K.com(littledog, qk) for qk in q])
    return Trajectory("littledog", littledog.dof_names, t, q, np.zeros_like(q), r, np.zeros((n, 3)),
                      np.zeros((n, 6)), forces, {}, stance, 1.0)


def test_plan_figure_spans_the_whole_motion_and_keeps_coinciding_curves_apart(littledog):
    """The gait diagram's time axis is the motion's (flight at the start and end included,
    the same as the other time plots), flight is shaded, and coinciding force curves get
    different line styles."""
    from wholebody.verify import airborne_knots
    from wholebody.viz.plan_plots import plan_figure

    traj = _flight_plan(littledog)
    flying = airborne_knots(littledog, traj)
    assert flying.tolist() == [False] * 3 + [True] * 3 + [False] * 3
    fig = plan_figure(traj, traj.stance, [{"iteration": 1, "cost": 1.0, "violation": 1e-7}], littledog.mass,
                      airborne=flying)
    gait, com, forces, momentum = fig.axes[:4]
    for ax in (gait, com, forces, momentum):
        assert ax.get_xlim() == pytest.approx((traj.t[0], traj.t[-1]))
    assert any(patch.get_label() == "flight" for patch in gait.patches), "flight shaded"
    styles = {(line.get_linestyle(), line.get_marker()) for line in forces.get_lines()}
    assert len(styles) == 4, "four feet with the same force: four different styles"


def test_snapshot_strip_is_cropped_and_marks_the_stance_feet(tmp_path, littledog):
    from wholebody.viz.plan_plots import snapshot_strip

    traj = _flight_plan(littledog)
    path = snapshot_strip(littledog, traj, [0, 4], ["stance", "flight"], tmp_path / "strip.png")
    img = mpimg.imread(path)[..., :3]
    blank_rows = np.all(img > 0.98, axis=(1, 2)).mean()
    assert blank_rows < 0.25, f"{100 * blank_rows:.0f} % of the rows are empty"
    green = (img[..., 1] > img[..., 0] + 0.15) & (img[..., 1] > img[..., 2] + 0.15)
    left, right = green[:, : img.shape[1] // 2], green[:, img.shape[1] // 2:]
    assert left.sum() > 20 and right.sum() == 0, "green stance marks only where the feet are down"


def test_animation_is_real_time_by_default_slowed_on_request_and_deterministic(tmp_path, littledog):
    """Frames at 30 per second of motion (x slow), interpolated between knots, and the same
    scene twice gives the same page byte for byte (meshcat's random ids numbered instead)."""
    from wholebody.viz.meshcat_view import animation_viewer, write_animation

    traj = _flight_plan(littledog)
    for slow in (1, 4):
        view = animation_viewer(littledog, traj, slow=slow)
        assert view.window.counts["set_animation"] == 1
        assert view.frames == int(np.floor(0.4 * slow * 30 + 1e-6)) + 1
    a = write_animation(littledog, traj, tmp_path / "a.html").read_bytes()
    b = write_animation(littledog, traj, tmp_path / "b.html").read_bytes()
    assert a == b
    with pytest.raises(DimensionError, match="slow-motion factor must be > 0"):
        animation_viewer(littledog, traj, slow=0)


def test_world_shapes_drawn_in_snapshots_and_animations(tmp_path, atlas):
    """A wall (box) and a tilted beam (capsule) of a collision model appear in a snapshot,
    where they do not move the framing, and as one meshcat object each; the ground is left
    to add_ground."""
    from wholebody.collision import WorldBox, WorldCapsule

    wall = WorldBox("wall", (0.6, 0.0, 1.0), (0.1, 0.8, 2.0))
    beam = WorldCapsule("beam", (0.4, -2.0, 0.5), (0.4, 2.0, 2.5), 0.1)
    q = atlas.nominal_posture()
    plain, walled = Snapshot(size=(300, 300)), Snapshot(size=(300, 300))
    for snap in (plain, walled):
        snap.add_robot(atlas, q)
    walled.add_world([WorldBox.ground(), wall, beam], color="tab:red")
    assert len(walled._tris) == len(plain._tris) + 2 and len(walled._fit) == len(plain._fit)
    img = mpimg.imread(walled.render(tmp_path / "world.png"))
    red = (img[..., 0] > 0.6) & (img[..., 1] < 0.4) & (img[..., 2] < 0.4)
    assert red.mean() > 0.01
    with Viewer() as view:
        view.add_world([WorldBox.ground(), wall, beam])
        assert view.window.counts["set_object"] == 2


@pytest.mark.parametrize("name", ["atlas", "littledog"])
def test_every_drawn_link_meets_its_parent(name):
    """In the nominal posture each link's drawn shapes come within 3 mm of those of the nearest
    ancestor that has any (DART's signed distance between the visual shapes, placed as drawn):
    no shin ends above its foot, no part of the torso floats."""
    import wholebody
    from wholebody._dart import dart

    robot = wholebody.load_robot(name)
    robot.skeleton.setPositions(robot.nominal_posture())
    drawn = {}
    for body in robot.body_names:
        for node in robot.skeleton.getBodyNode(body).getShapeNodes():
            if node.hasVisualAspect():
                frame = dart.dynamics.SimpleFrame(dart.dynamics.Frame.World(), f"{body}/{len(drawn)}")
                frame.setShape(node.getShape())
                iso = dart.math.Isometry3()
                iso.set_matrix(node.getWorldTransform().matrix())
                frame.setRelativeTransform(iso)
                drawn.setdefault(body, []).append(frame)
    detector = dart.collision.DARTCollisionDetector()
    option = dart.collision.DistanceOption(True, -1.0)
    gaps = {}
    for body, frames in drawn.items():
        parent = robot.skeleton.getBodyNode(body).getParentBodyNode()
        while parent is not None and parent.getName() not in drawn:
            parent = parent.getParentBodyNode()
        if parent is None:
            continue
        gap = np.inf
        for a in frames:
            for b in drawn[parent.getName()]:
                group = detector.createCollisionGroup()
                group.addShapeFrame(a)
                group.addShapeFrame(b)
                gap = min(gap, group.distance(option, dart.collision.DistanceResult()))
        gaps[body] = gap
    assert len(gaps) == len(drawn) - 1, "every drawn link but the root has a drawn ancestor"
    far = {body: round(1000 * gap, 1) for body, gap in gaps.items() if gap > 0.003}
    assert far == {}, f"links drawn apart from their parents [mm]: {far}"


def test_the_camera_frames_the_door_from_a_side_no_wall_hides(atlas):
    """The page's camera sees the robot's COM at every framed knot past the walls, the lintel and
    the beam, and is far enough for the whole motion to fit the view."""
    import umsgpack
    from meshcat.servers.tree import find_node

    from wholebody.paths import committed_figures_dir
    from wholebody.scenarios.atlas_door import Doorway
    from wholebody.trajectory import Trajectory
    from wholebody.viz import meshcat_view as M

    obstacles = Doorway().obstacles
    plan = Trajectory.load(committed_figures_dir() / "06_atlas_door.npz")
    view = M.animation_viewer(atlas, plan, world=obstacles)
    target = umsgpack.unpackb(find_node(view.window.tree, ["Cameras", "default"]).transform)["matrix"]
    target = np.array(target, float).reshape(4, 4).T[:3, 3]
    position = umsgpack.unpackb(find_node(view.window.tree, ["Cameras", "default", "rotated", "<object>"])
                                .properties[-1])["value"]
    eye = target + np.array([position[0], -position[2], position[1]])
    knots = np.linspace(0, plan.num_knots - 1, 7).round().astype(int)
    hidden = [k for k in knots if any(M.blocks(o, eye, plan.r[k]) for o in obstacles)]
    assert hidden == [], f"the COM is behind an obstacle at knots {hidden}"
    lower, upper = M._box(atlas, plan.q[knots])
    corners = np.array([[x, y, z] for x in (lower[0], upper[0]) for y in (lower[1], upper[1])
                        for z in (lower[2], upper[2])])
    axis = (target - eye) / np.linalg.norm(target - eye)
    angles = [np.degrees(np.arccos(np.clip((c - eye) @ axis / np.linalg.norm(c - eye), -1, 1)))
              for c in corners]
    assert max(angles) < M.FIELD_OF_VIEW / 2


def test_a_sight_line_is_blocked_by_a_box_or_a_capsule_in_its_way():
    from wholebody.collision import WorldBox, WorldCapsule
    from wholebody.viz.meshcat_view import blocks

    wall = WorldBox("wall", (0.0, 0.0, 1.0), (0.2, 2.0, 2.0))
    beam = WorldCapsule("beam", (0.0, -1.0, 0.0), (0.0, 1.0, 2.0), 0.1)
    a, b = np.array([-2.0, 0.0, 1.0]), np.array([2.0, 0.0, 1.0])
    assert blocks(wall, a, b) and blocks(beam, a, b)
    over = np.array([2.0, 0.0, 3.0])
    assert not blocks(wall, np.array([-2.0, 0.0, 3.0]), over)
    assert not blocks(beam, np.array([-2.0, 0.0, 2.5]), over)
    upright = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0.0]])
    tilted = WorldBox("tilted", (0.0, 0.0, 1.0), (0.2, 2.0, 0.2), upright)
    assert blocks(tilted, np.array([-2.0, 0.0, 1.8]), np.array([2.0, 0.0, 1.8]))
    assert not blocks(tilted, np.array([-2.0, 0.5, 1.8]), np.array([2.0, 0.5, 1.8]))
