"""LtlVectorEnv's batched kernel with per-episode layouts and the lidar (Zones-v0) against
Gymnasium's SyncVectorEnv of the single env; the batched labels and lidar against the single env's."""

from __future__ import annotations

import math

import gymnasium
import numpy as np
import pytest

from ltl_envs.envs.lidar import BLOCK, RegionLidar, ray_distances
from ltl_envs.scenarios import zones_scenario
from ltl_envs.scenarios.zones import COLOURS
from ltl_envs.world.membership import LayoutMembership, RegionMembership
from tests.envs.vector_reference import run_both

ZONES = "ltl_envs/Zones-v0"
#: tasks a robot driving straight for a while both satisfies and violates
ZONE_TASKS = ("F blue", "G !green", "!yellow U magenta", "F (blue | green)", "G F blue && G !yellow")


def zone_tasks(rng: np.random.Generator) -> str:
    return ZONE_TASKS[int(rng.integers(len(ZONE_TASKS)))]


def straight_runs(n: int, seed: int, every: int = 30, unicycle: bool = False):
    """Actions: each env drives at full speed in a random direction, a new one every ``every`` steps
    (a unicycle: full speed ahead with a random slow turn rate)."""
    rng = np.random.default_rng(seed)
    angle = np.zeros(n)

    def actions(t: int, obs=None) -> np.ndarray:
        if t % every == 0:
            angle[:] = rng.uniform(-math.pi, math.pi, n)
        if unicycle:
            return np.stack([np.ones(n), angle / 4], axis=1).astype(np.float32)
        return np.stack([np.cos(angle), np.sin(angle)], axis=1).astype(np.float32)
    return actions


@pytest.mark.parametrize("seeds, kwargs", [
    ((0, 5), {"task_sampler": zone_tasks}),
    ((6, 7), {"task_sampler": zone_tasks, "dynamics": "unicycle", "task_obs": "graph"}),
], ids=["integrator", "unicycle-graph"])
def test_zones_match_separate_envs_through_autoresets(seeds, kwargs):
    """4 envs × 250 steps × 2 seeds, 120-step episodes: new layouts at every autoreset, lidar, labels,
    violations and successes, all equal to N single envs."""
    unicycle = kwargs.get("dynamics") == "unicycle"
    counts = [run_both(ZONES, 4, 250, seed, batched=True, max_episode_steps=120,
                       actions=straight_runs(4, seed, unicycle=unicycle), **kwargs) for seed in seeds]
    assert sum(c["episodes"] for c in counts) >= 16
    assert sum(c["violation"] for c in counts) and sum(c["satisfied"] for c in counts), counts


@pytest.mark.parametrize("kwargs", [
    {"task_sampler": "reach_avoid", "labels": "center"},
    {"task_sampler": "eventually", "feasible_only": True, "lidar": {"n_rays": 8, "max_range": 2.0}},
], ids=["reach_avoid-center", "feasible_only-lidar8"])
def test_zones_samplers_match(kwargs):
    counts = run_both(ZONES, 4, 250, 3, batched=True, max_episode_steps=100, actions=straight_runs(4, 3), **kwargs)
    assert counts["episodes"] >= 8 and len(counts["tasks"]) >= 2


def test_a_layouts_callable_falls_back_and_matches():
    kwargs = {"scenario": "zones", "layouts": lambda rng: zones_scenario(rng=rng), "lidar": True}
    counts = run_both(ZONES, 2, 80, 1, batched=False, max_episode_steps=30, **kwargs)
    assert counts["episodes"] >= 4
    envs = gymnasium.make_vec(ZONES, num_envs=2, vectorization_mode="vector_entry_point", **kwargs)
    assert envs.unwrapped.fallback_reason == "per-episode layouts from a callable"
    envs.close()


def test_ray_distances_of_n_robots_are_each_robots_own_bits():
    """The vector env's one call over N layouts (more than one BLOCK) gives every robot the single
    env's ring, bit for bit."""
    rng = np.random.default_rng(0)
    lidar = RegionLidar(COLOURS)
    layouts = [zones_scenario(seed=s) for s in range(BLOCK + 6)]
    arrays = []
    for sc in layouts:
        lidar.use(sc.workspace)
        arrays.append(lidar.arrays())
    pts = rng.uniform(0, 6, (BLOCK + 6, 2)).astype(np.float32).astype(float)
    heading = np.where(rng.random(BLOCK + 6) < 0.5, 0.0, rng.uniform(-math.pi, math.pi, BLOCK + 6).astype(np.float32))
    many = ray_distances(pts, heading, *(np.stack(a) for a in zip(*arrays)), lidar.directions, lidar.max_range)
    for i, sc in enumerate(layouts):
        lidar.use(sc.workspace)
        assert np.array_equal(many[i], lidar.observe(*pts[i], heading[i]))


def test_lidar_against_ray_marching():
    """An independent reference: march each ray in 1 mm steps until it enters a disk of the colour."""
    lidar = RegionLidar(COLOURS, n_rays=8, max_range=3.0)
    sc = zones_scenario(seed=4)
    lidar.use(sc.workspace)
    x, y, h = 1.3, 2.2, 0.4
    ring = lidar.observe(x, y, h)
    steps = np.arange(0, 3.0, 1e-3)
    for p, colour in enumerate(COLOURS):
        disks = [r.shape for r in sc.workspace.regions if colour in r.props]
        for k in range(8):
            a = h + 2 * math.pi * k / 8
            px, py = x + steps * math.cos(a), y + steps * math.sin(a)
            hit = np.zeros(len(steps), dtype=bool)
            for d in disks:
                hit |= np.hypot(px - d.center[0], py - d.center[1]) <= d.radius
            want = steps[hit.argmax()] / 3.0 if hit.any() else 1.0
            assert abs(ring[p, k] - want) <= 1e-3 / 3.0 + 1e-6, (colour, k, ring[p, k], want)


@pytest.mark.parametrize("rule", ["footprint", "center"])
def test_layout_membership_is_each_layouts_region_membership(rule):
    """LayoutMembership over 16 layouts equals RegionMembership.update of each, on random walks."""
    rng = np.random.default_rng(1)
    layouts = [zones_scenario(seed=s) for s in range(16)]
    singles = [RegionMembership(sc.workspace, [0.15], rule=rule) for sc in layouts]
    many = LayoutMembership(16, 8, 0.15, rule)
    for i, m in enumerate(singles):
        many.use(i, m)
    # start near the zones, so the walks cross their borders often
    centres = np.array([sc.workspace.regions[int(rng.integers(8))].shape.center for sc in layouts])
    pts = centres + rng.normal(0, 0.4, (16, 2))
    cur = many.reset_many(np.arange(16), pts)
    assert cur.tolist() == [m.reset([p])[0] for m, p in zip(singles, pts)]
    changes = 0
    for _ in range(300):
        pts = np.clip(pts + rng.normal(0, 0.06, pts.shape), 0, 6)
        new = many.update_many(pts, cur)
        assert new.tolist() == [m.update([p])[0] for m, p in zip(singles, pts)]
        changes += int((new != cur).sum())
        cur = new
    assert changes >= 20
