"""Simulation: collisions stop robots, determinism, dynamics, action clipping."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from ltl_envs.world import RobotSpec, Simulation

DYNAMICS = ["single_integrator", "unicycle"]
# a contact is found after the step that makes it, so a robot may overlap a wall by at most one
# step of motion (max_speed * dt) before the push-out removes the overlap
STEP = 1.0 * 0.1


def _drive(sim, action, steps):
    traj = []
    for _ in range(steps):
        sim.step(np.asarray(action, dtype=np.float32)[None, :])
        traj.append(sim.states()[0])
    return np.array(traj)


@pytest.mark.parametrize("dyn", DYNAMICS)
def test_robot_stops_at_interior_wall(office, dyn):
    # r1 is [0,4]x[4.5,7]; the wall x = 4 separates it from r2
    spec = RobotSpec(start=(3.0, 5.75), heading=0.0, dynamics=dyn)
    sim = Simulation(office, [spec])
    action = (1.0, 0.0)
    traj = _drive(sim, action, 100)
    limit = 4.0 - 0.025 - spec.radius
    assert traj[:, 0].max() <= limit + STEP
    assert traj[-20:, 0].max() <= limit + 0.002  # the overlap is pushed out
    assert traj[-1, 0] == pytest.approx(limit, abs=0.02)  # and it did reach the wall
    assert sim.label(0) == {"r1"}


@pytest.mark.parametrize("dyn", DYNAMICS)
def test_robot_stops_at_boundary_and_slides(office, dyn):
    spec = RobotSpec(start=(1.0, 6.0), heading=math.pi / 2, dynamics=dyn)
    sim = Simulation(office, [spec])
    traj = _drive(sim, (1.0, 0.0) if dyn == "unicycle" else (0.3, 1.0), 100)
    assert traj[:, 1].max() <= 7.0 - 0.025 - spec.radius + STEP
    assert traj[-20:, 1].max() <= 7.0 - 0.025 - spec.radius + 0.002
    assert all(office.region_at(x, y) == office.region_index("r1") for x, y, _ in traj)


def test_robot_stops_at_obstacle(pickdrop):
    spec = replace(pickdrop.robot, start=(-3.0, 0.0))
    sim = Simulation(pickdrop.workspace, [spec])
    traj = _drive(sim, (1.0, 0.0), 80)
    d = np.hypot(traj[:, 0], traj[:, 1])
    assert d.min() >= 1.0 + spec.radius - STEP
    assert d[-20:].min() >= 1.0 + spec.radius - 0.002
    assert d[-1] == pytest.approx(1.0 + spec.radius, abs=0.02)


def test_robot_stays_inside_disk_boundary(pickdrop):
    spec = replace(pickdrop.robot, start=(3.5, 0.0))
    traj = _drive(Simulation(pickdrop.workspace, [spec]), (1.0, 0.0), 60)
    assert np.hypot(traj[-20:, 0], traj[-20:, 1]).max() <= 5.0 - 0.025 - spec.radius + 0.002


def test_robots_collide_with_each_other(office):
    a = RobotSpec(name="a", start=(1.0, 3.5))
    b = RobotSpec(name="b", start=(3.0, 3.5))
    sim = Simulation(office, [a, b])
    gaps = []
    for _ in range(60):
        sim.step(np.array([[1.0, 0.0], [-1.0, 0.0]]))
        s = sim.states()
        gaps.append(math.dist(s[0, :2], s[1, :2]))
    assert min(gaps) >= a.radius + b.radius - 2 * STEP
    assert gaps[-1] >= a.radius + b.radius - 0.002


@pytest.mark.parametrize("dyn", DYNAMICS)
def test_same_actions_same_states(office, dyn):
    spec = RobotSpec(start=(2.0, 5.75), dynamics=dyn)
    actions = np.random.default_rng(0).uniform(spec.action_low, spec.action_high, size=(500, 1, 2))
    runs = []
    for _ in range(2):
        sim = Simulation(office, [spec])
        states = []
        for a in actions:
            sim.step(a)
            states.append(sim.states())
        runs.append(np.array(states))
    np.testing.assert_array_equal(runs[0], runs[1])


def test_unicycle_turns_then_drives(office):
    spec = RobotSpec(start=(6.0, 3.5), heading=0.0, dynamics="unicycle", max_turn_rate=2.0)
    sim = Simulation(office, [spec], dt=0.1)
    traj = _drive(sim, (0.0, 1.0), 10)  # turn on the spot for 1 s at 1 rad/s
    np.testing.assert_allclose(traj[:, :2], [[6.0, 3.5]] * 10, atol=1e-9)
    assert traj[-1, 2] == pytest.approx(1.0)
    traj = _drive(sim, (0.5, 0.0), 10)  # 0.5 m along heading 1 rad
    assert traj[-1, :2] == pytest.approx((6.0 + 0.5 * math.cos(1.0), 3.5 + 0.5 * math.sin(1.0)), abs=1e-6)
    assert traj[-1, 2] == pytest.approx(1.0)


@pytest.mark.parametrize("dyn", DYNAMICS)
def test_actions_are_clipped(office, dyn):
    spec = RobotSpec(start=(6.0, 3.5), dynamics=dyn, max_speed=0.5, max_turn_rate=1.0)
    sim = Simulation(office, [spec], dt=0.1)
    sim.step(np.array([[100.0, 0.0]]))
    assert sim.position(0) == pytest.approx((6.05, 3.5))
    sim.step(np.array([[0.0, -100.0]]))
    if dyn == "unicycle":
        assert sim.states()[0, 2] == pytest.approx(-0.1)
    else:
        assert sim.position(0) == pytest.approx((6.05, 3.45))


def test_action_bounds():
    si = RobotSpec(max_speed=1.5)
    np.testing.assert_array_equal(si.action_high, np.array([1.5, 1.5], np.float32))
    uni = RobotSpec(dynamics="unicycle", max_speed=1.0, max_turn_rate=2.0)
    np.testing.assert_array_equal(uni.action_low, np.array([-1.0, -2.0], np.float32))
    assert uni.action_high.dtype == np.float32 and uni.action_high.shape == (2,)
    with pytest.raises(ValueError, match="dynamics"):
        RobotSpec(dynamics="car")


def test_states_are_fresh_and_labels(office):
    sim = Simulation(office, [RobotSpec(start=(6.0, 1.0))])
    s = sim.states()
    s[:] = 0.0
    assert sim.states()[0, 0] == 6.0
    assert sim.label(0) == {"r5", "rball"}
    with pytest.raises(ValueError, match="NaN"):
        sim.step(np.array([[np.nan, 0.0]]))
    with pytest.raises(ValueError):
        sim.step(np.zeros((2, 2)))


def test_non_convex_obstacle_blocks():
    from ltl_envs.world import Obstacle, Polygon, Rect, Region, Workspace

    ell = Polygon(((2, 0.5), (3, 0.5), (3, 3.5), (2, 3.5), (2, 3), (2.5, 3), (2.5, 1), (2, 1)))
    ws = Workspace((0, 0, 5, 4), [Region("w", Rect(0, 0, 5, 4))], obstacles=[Obstacle("ell", ell)], partition=True)
    sim = Simulation(ws, [RobotSpec(start=(1.0, 2.0))])
    traj = _drive(sim, (1.0, 0.0), 60)
    assert traj[:, 0].max() <= 2.5 - 0.2 + STEP
    assert traj[-1, 0] == pytest.approx(2.5 - 0.2 - 0.01, abs=0.01)
