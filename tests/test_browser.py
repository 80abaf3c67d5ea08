"""The meshcat pages in a real browser: headless Chromium (Debian's `chromium`, which `./run
test` installs) loads a page written by `wholebody show` or `replay`, and its screenshots must
show the robot (the page against the same page with the robot hidden) and a motion that
advances (two moments of the animation)."""

import shutil
import subprocess

import numpy as np
import pytest

from wholebody import cli, paths

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="no headless Chromium here (Debian package "
                                                          "chromium; ./run test installs it when it can)")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--no-first-run", "--disable-sync", "--window-size=800,600"]


def screenshot(page, out, tmp_path, milliseconds: int):
    """The page as Chromium draws it after ``milliseconds`` of (virtual) time, (H, W, 3) in 0..1."""
    import matplotlib.image as mpimg

    profile = tmp_path / f"profile-{out.stem}"
    budget = f"--virtual-time-budget={milliseconds}"
    done = subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", budget, f"--screenshot={out}",
                           page.resolve().as_uri()], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and out.is_file(), done.stderr[-2000:]
    return mpimg.imread(out)[..., :3]


def changed(a, b) -> float:
    """The fraction of pixels that differ by more than 0.05 in a channel."""
    return float((np.abs(a - b).max(axis=2) > 0.05).mean())


def hidden_robot_page(page, robot_name: str, tmp_path):
    """The same page with the robot's node made invisible (an extra meshcat command at the end)."""
    from meshcat.servers.zmqserver import create_command

    from wholebody.viz.meshcat_view import RecordingWindow

    window = RecordingWindow()
    import meshcat

    vis = meshcat.Visualizer(window=window)
    vis[robot_name].set_property("visible", False)
    node = window.tree["meshcat"][robot_name]
    extra = create_command(node.properties[-1])
    text = page.read_text().replace("\n</script>\n<style>", f"\n{extra}\n</script>\n<style>", 1)
    out = tmp_path / f"{page.stem}-hidden.html"
    out.write_text(text)
    return out


@pytest.mark.parametrize("command", ["show", "replay"])
def test_a_page_renders_the_robot_and_animates(command, tmp_path):
    plan = paths.committed_figures_dir() / "04_walking_trot.npz"
    page = tmp_path / f"{command}.html"
    assert cli.main([command, str(plan), "--html", str(page)]) in (0, 1)
    early = screenshot(page, tmp_path / f"{command}-early.png", tmp_path, 400)
    later = screenshot(page, tmp_path / f"{command}-later.png", tmp_path, 1400)
    hidden = screenshot(hidden_robot_page(page, "littledog", tmp_path), tmp_path / f"{command}-hidden.png",
                        tmp_path, 400)
    assert early.std() > 0.05, "the page is blank"
    assert changed(early, hidden) > 0.005, "the robot is not in view"
    assert changed(early, later) > 0.001, "the animation does not advance"
