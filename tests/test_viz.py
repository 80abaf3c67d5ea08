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
