"""Region starts (issue 7.4): exact uniform sampling in the free part, checked against areas
computed by hand; load-time validation; the env samples from its seed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ltl_envs.envs.ltl_env import LtlEnv
from ltl_envs.errors import ScenarioError, WorkspaceError
from ltl_envs.scenarios import scenario_from_dict
from ltl_envs.world.geometry import Circle, Obstacle, Rect, Region
from ltl_envs.world.robot import RobotSpec
from ltl_envs.world.start import check_start_regions, sample_start, sample_starts
from ltl_envs.world.workspace import Workspace

ROBOT = RobotSpec(radius=0.2)


def _samples(ws, regions, n, seed=0, robot=ROBOT, occupied=()):
    rng = np.random.default_rng(seed)
    return np.array([sample_start(ws, robot, regions, rng, occupied) for _ in range(n)])


def test_uniform_in_the_free_part_of_a_rectangle():
    ws = Workspace((0, 0, 4, 2), [Region("a", Rect(0, 0, 4, 2))], partition=True)
    s = _samples(ws, ["a"], 4000)
    x, y, h = s.T
    assert x.min() >= 0.2 and x.max() <= 3.8 and y.min() >= 0.2 and y.max() <= 1.8  # disk inside
    assert h.min() >= -math.pi and h.max() < math.pi
    # four equal quadrants of the free box [0.2, 3.8] x [0.2, 1.8]: 1000 each, binomial sd ~27
    counts = np.histogram2d(x, y, bins=[[0.2, 2.0, 3.8], [0.2, 1.0, 1.8]])[0].ravel()
    assert np.all(np.abs(counts - 1000) < 5 * math.sqrt(4000 * 0.25 * 0.75)), counts
    assert abs(np.mean(h)) < 5 * math.pi / math.sqrt(3 * 4000)  # uniform heading: mean 0


def test_overlapping_regions_are_not_counted_twice():
    """Union of [0,2]x[0,2] and [1,3]x[0,2], robot 0.1: free x-range [0.1, 2.9] with the overlap
    [1.1, 1.9]; uniform on the union puts 0.8/2.8 of the samples there (0.444 if counted twice)."""
    ws = Workspace((0, 0, 3, 2), [Region("a", Rect(0, 0, 2, 2)), Region("b", Rect(1, 0, 3, 2))])
    s = _samples(ws, ["a", "b"], 5000, robot=RobotSpec(radius=0.1))
    x = s[:, 0]
    assert x.min() >= 0.1 and x.max() <= 2.9
    frac = np.mean((x > 1.1) & (x < 1.9))
    assert abs(frac - 0.8 / 2.8) < 5 * math.sqrt(0.29 * 0.71 / 5000), frac


def test_clear_of_obstacles_walls_and_other_robots():
    ws = Workspace((0, 0, 4, 4), [Region("a", Rect(0, 0, 4, 4))],
                   obstacles=[Obstacle("o", Circle((2, 2), 1.0))], partition=True)
    occupied = [(0.5, 0.5, 0.3)]
    s = _samples(ws, ["a"], 1500, occupied=occupied)
    d = np.hypot(s[:, 0] - 2, s[:, 1] - 2)
    assert d.min() >= 1.2  # obstacle radius + robot radius
    assert np.hypot(s[:, 0] - 0.5, s[:, 1] - 0.5).min() >= 0.5
    # reference: the free set on a fine grid, tested directly (boundary walls are 0.05 thick)
    g = np.linspace(0, 4, 801)
    gx, gy = np.meshgrid(g, g)
    free = ((gx >= 0.225) & (gx <= 3.775) & (gy >= 0.225) & (gy <= 3.775)
            & (np.hypot(gx - 2, gy - 2) >= 1.2) & (np.hypot(gx - 0.5, gy - 0.5) >= 0.5))
    ring = free & (np.hypot(gx - 0.5, gy - 0.5) < 0.8)
    expected = ring.sum() / free.sum()
    near = np.mean(np.hypot(s[:, 0] - 0.5, s[:, 1] - 0.5) < 0.8)
    assert abs(near - expected) < 5 * math.sqrt(expected * (1 - expected) / len(s)) + 0.002, (near, expected)


def test_fixed_heading_and_determinism():
    ws = Workspace((0, 0, 4, 2), [Region("a", Rect(0, 0, 4, 2))], partition=True)
    a = sample_start(ws, ROBOT, ["a"], np.random.default_rng(7), heading=1.25)
    b = sample_start(ws, ROBOT, ["a"], np.random.default_rng(7), heading=1.25)
    c = sample_start(ws, ROBOT, ["a"], np.random.default_rng(8), heading=1.25)
    assert a == b and a[2] == 1.25 and c[:2] != a[:2]


def test_too_small_free_part_is_an_error():
    ws = Workspace((0, 0, 4, 2), [Region("a", Rect(0, 0, 0.4, 2)), Region("b", Rect(0.4, 0, 4, 2))],
                   partition=True)
    with pytest.raises(WorkspaceError, match=r"free part of 'a' for a robot of radius 0.2 is too small .*0.00%"):
        check_start_regions(ws, ROBOT, ["a"])
    with pytest.raises(WorkspaceError, match="no free start pose .* after 1000 candidates"):
        sample_start(ws, ROBOT, ["a"], np.random.default_rng(0), max_tries=1000)
    # free part of b: x in [0.6, 3.775], y in [0.225, 1.775] (0.025 = half the boundary wall)
    assert check_start_regions(ws, ROBOT, ["b"]) == pytest.approx((3.175 * 1.55) / (3.6 * 2), abs=0.02)


BASE = {"name": "S", "workspace": {"bounds": [0, 0, 8, 4], "partition": True, "regions": [
    {"name": "home", "rect": [0, 0, 4, 4]}, {"name": "shop", "rect": [4, 0, 8, 4]}]},
    "task": {"formula": "<>shop"}}


def _load(robots):
    return scenario_from_dict(dict(BASE, robots=robots), path="s.toml")


def test_loader_start_forms():
    sc = _load([{"start": "home"}, {"start": ["home", "shop"], "heading": 0.5}, {"start": [6.0, 2.0]}])
    assert [s.regions for s in sc.starts] == [("home",), ("home", "shop"), ()]
    assert [s.heading for s in sc.starts] == [None, 0.5, None]
    assert sc.robots[0].start == (2.0, 2.0) and sc.robots[2].start == (6.0, 2.0)  # nominal: the centre
    assert sc.random_start
    assert not _load([{"start": [1.0, 1.0]}]).random_start and _load([{"start": [1.0, 1.0]}]).starts == ()


@pytest.mark.parametrize("start, field, match", [
    (["home", "hom"], "robots[0].start[1]", "no region named 'hom'; did you mean 'home'"),
    (["home", "home"], "robots[0].start[1]", "region 'home' is listed twice"),
    ([], "robots[0].start", "a region name or a list of region names, got"),
    (["home", 1.0], "robots[0].start[0]", "expected a number, got str 'home'"),
])
def test_loader_start_errors(start, field, match):
    with pytest.raises(ScenarioError, match=match) as info:
        _load([{"start": start}])
    assert info.value.field == field


def test_loader_rejects_a_region_too_small_for_the_robot():
    with pytest.raises(ScenarioError, match="too small to sample a start") as info:
        _load([{"start": "home", "radius": 2.0}])
    assert info.value.field == "robots[0].start"


def test_env_samples_every_robot_clear_of_the_others():
    sc = _load([{"start": "home", "radius": 0.5}, {"start": "home", "radius": 0.5}, {"start": [2.0, 2.0]}])
    env = LtlEnv(sc)
    for seed in range(20):
        obs, info = env.reset(seed=seed)
        st = obs["state"]
        assert np.allclose(st[2, :2], (2.0, 2.0))
        radius = [0.5, 0.5, 0.2]
        for i in range(3):
            for j in range(i):
                assert math.dist(st[i, :2], st[j, :2]) >= radius[i] + radius[j] - 1e-5
        assert info["label"] == {"home"}


def test_sample_starts_keeps_fixed_robots():
    sc = _load([{"start": [1.0, 1.0]}, {"start": "shop"}])
    robots = sample_starts(sc.workspace, sc.robots, sc.starts, np.random.default_rng(0))
    assert robots[0] is sc.robots[0]
    assert 4.2 <= robots[1].start[0] <= 7.8 and robots[1].start != sc.robots[1].start
