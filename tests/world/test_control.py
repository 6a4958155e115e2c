"""Controllers: navigate (eq. 2.12) reaches targets; waypoints go through doors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ltl_envs.world import RobotSpec, Simulation, WaypointFollower, drive_path, navigate, waypoints_between


@pytest.mark.parametrize("dyn", ["single_integrator", "unicycle"])
@pytest.mark.parametrize("target", [(9.0, 3.2), (5.0, 3.9), (6.0, 3.0)], ids=["east", "west", "behind"])
def test_navigate_reaches_target(office, dyn, target):
    spec = RobotSpec(start=(6.0, 3.5), heading=math.pi / 2, dynamics=dyn)
    sim = Simulation(office, [spec])
    for _ in range(300):
        a = navigate(sim.state(0), target, spec, tolerance=0.05)
        assert a.dtype == np.float32 and a.shape == (2,)
        assert np.all(a >= spec.action_low) and np.all(a <= spec.action_high)
        if not a.any():
            break
        sim.step(a[None, :])
    assert math.dist(sim.position(0), target) <= 0.05


def test_unicycle_turns_first_when_facing_away():
    spec = RobotSpec(dynamics="unicycle")
    a = navigate(np.array([0.0, 0.0, 0.0]), (-1.0, 0.0), spec)
    assert a[0] == 0.0 and abs(a[1]) == pytest.approx(spec.max_turn_rate)
    a = navigate(np.array([0.0, 0.0, 0.05]), (1.0, 0.0), spec)
    assert a[0] > 0 and a[1] < 0  # forward with a small correction


def test_waypoints_go_through_the_door(office):
    pts = waypoints_between(office, "r1", "c1", robot_radius=0.2)
    assert pts[-1] == office.center("c1")
    assert (2.0, 4.5) == pytest.approx(pts[1], abs=1e-6)
    assert pts[0][1] > 4.5 > pts[2][1]
    with pytest.raises(ValueError, match="no opening"):
        waypoints_between(office, "r1", "r2")


def test_drive_path_follows_waypoints(office):
    spec = RobotSpec(start=office.center("r1"))
    pts = waypoints_between(office, "r1", "c1", robot_radius=spec.radius)
    traj = drive_path(office, spec, pts)
    assert office.region_at(*traj[-1, :2]) == office.region_index("c1")
    assert math.dist(traj[-1, :2], office.center("c1")) <= 0.05
    f = WaypointFollower(spec, [])
    assert f.done and not f(np.zeros(3)).any()
