"""Drawing: headless RGB frames and PNG plots; no GUI import at package import."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from ltl_envs.world import HumanWindow, RobotSpec, plot_trajectory, render_rgb


def test_import_does_not_load_gui_libraries():
    code = "import sys, ltl_envs.world, ltl_envs.scenarios; print('pygame' in sys.modules, 'matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


@pytest.mark.parametrize("size", [(480, 480), (320, 200)], ids=["square", "wide"])
def test_render_rgb_shape_and_content(office, size):
    # pygame and matplotlib are in the dev extra: imported plainly (render_rgb / plot_trajectory import them)
    robots = [RobotSpec(start=(2.0, 5.75)), RobotSpec(name="b", start=(6.0, 3.5), dynamics="unicycle")]
    states = np.array([[2.0, 5.75, 0.0], [6.0, 3.5, 1.0]])
    trail = np.array([[2.0, 5.75], [2.0, 4.0], [4.0, 3.5]])
    img = render_rgb(office, states, robots, size=size, trail=trail)
    assert img.shape == (size[1], size[0], 3) and img.dtype == np.uint8
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 10  # regions, walls, text, robots
    img2 = render_rgb(office, states, robots, size=size, trail=trail)
    np.testing.assert_array_equal(img, img2)
    img2[:] = 0
    assert render_rgb(office, states, robots, size=size).any()  # fresh arrays, cached background intact


def test_human_window_close_is_idempotent():
    w = HumanWindow()
    w.close()
    w.close()


def test_plot_trajectory_writes_png(pickdrop, tmp_path):
    out = tmp_path / "traj.png"
    xy = np.array([[-1.88, -2.59], [0.0, -3.0], [1.88, -2.59]])
    plot_trajectory(pickdrop.workspace, xy, str(out), title="PickDrop", plan_regions=["r3", "r4"])
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
