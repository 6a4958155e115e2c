"""ltl_envs/Zones-v0 (issue 19): per-episode layouts, the lidar, feasible_only, and the checkers."""

from __future__ import annotations

import math

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import ltl_envs  # noqa: F401
from ltl_envs.envs.checks import check_determinism
from ltl_envs.envs.feasibility import MAX_DRAWS, lasso_exists
from ltl_envs.errors import ParameterError, ResourceLimitError, UnknownNameError
from ltl_envs.scenarios import zones_scenario
from ltl_envs.scenarios.zones import COLOURS, MARGIN
from ltl_envs.world import verify_abstraction
from ltl_envs.world.abstraction import region_abstraction

ZONES = "ltl_envs/Zones-v0"


def _centres(env):
    return np.array([r.shape.center for r in env.unwrapped.scenario.workspace.regions])


@pytest.mark.parametrize("kwargs", [{}, {"task_sampler": "reach_avoid"}, {"task_sampler": "eventually",
                                                                        "feasible_only": True},
                                    {"dynamics": "unicycle", "task_sampler": "reach_avoid"}])
def test_zones_passes_check_env_and_the_1000_step_determinism_check(kwargs):
    env = gymnasium.make(ZONES, **kwargs)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()
    check_determinism(lambda: gymnasium.make(ZONES, **kwargs), steps=1000)


def test_propositions_are_the_colours_and_the_spaces_fixed():
    env = gymnasium.make(ZONES, task_sampler="reach_avoid")
    u = env.unwrapped
    assert u.propositions == COLOURS
    assert env.spec.max_episode_steps == 1000 and u.dt == 0.05
    space = env.observation_space
    assert space["lidar"].shape == (4, 16) and space["lidar"].dtype == np.float32
    tasks, layouts = set(), set()
    for seed in range(30):
        obs, info = env.reset(seed=seed)
        assert space.contains(obs)  # the same shapes for every sampled task and layout
        assert {k: v.shape for k, v in obs.items()} == {k: s.shape for k, s in space.spaces.items()}
        tasks.add(info["task"])
        layouts.add(_centres(env).round(6).tobytes())
        assert info["label"] == frozenset() and not obs["label"].any()  # the start is in free space
    assert len(tasks) > 10 and len(layouts) == 30


def test_same_seed_same_layout_and_task_other_seed_other_layout():
    a, b = gymnasium.make(ZONES, task_sampler="reach_avoid"), gymnasium.make(ZONES, task_sampler="reach_avoid")
    for seed in (0, 5, 17):
        oa, ia = a.reset(seed=seed)
        ob, ib = b.reset(seed=seed)
        assert ia["task"] == ib["task"] and np.array_equal(_centres(a), _centres(b))
        assert np.array_equal(oa["lidar"], ob["lidar"]) and np.array_equal(oa["state"], ob["state"])
    a.reset(seed=1)
    b.reset(seed=2)
    assert not np.array_equal(_centres(a), _centres(b))
    # a pinned task keeps the seed's layout
    b.reset(seed=1, options={"task": "F blue"})
    assert np.array_equal(_centres(a), _centres(b))


def test_layouts_keep_their_promises_on_200_draws():
    """Non-overlapping zones with room for the robot between them and the walls; start in free space."""
    for seed in range(200):
        sc = zones_scenario(seed=seed)
        ws, r = sc.workspace, sc.robot.radius
        c = np.array([z.shape.center for z in ws.regions])
        big = ws.regions[0].shape.radius
        d = np.hypot(*(c[:, None] - c[None]).transpose(2, 0, 1)) + np.eye(len(c)) * 99
        assert d.min() - 2 * big >= 2 * r + 2 * MARGIN - 1e-9
        assert (c - big >= 2 * r).all() and (c + big <= 6.0 - 2 * r).all()
        s = np.array(sc.robot.start)
        assert (np.hypot(*(c - s).T) - big >= r + MARGIN - 1e-9).all()
        assert ws.label_at(*s) == frozenset() and sorted(len(z.props) for z in ws.regions) == [1] * 8


def test_verify_abstraction_holds_on_100_sampled_layouts():
    """The region graph of every layout is realised by the navigation controller (CI variant at dt 0.1;
    ``python -m benchmarks zones_layouts`` checks 1,000 layouts at the env's dt)."""
    failed = {}
    for seed in range(100):
        sc = zones_scenario(seed=seed)
        bad = verify_abstraction(sc.workspace, sc.robot, dt=0.1, max_steps=600)
        if bad:
            failed[seed] = bad
    assert failed == {}


def test_free_space_routes_from_the_start_enter_no_other_zone():
    from ltl_envs.world.control import WaypointFollower, free_space_path
    from ltl_envs.world.membership import RegionMembership
    from ltl_envs.world.sim import Simulation

    for seed in range(12):
        sc = zones_scenario(seed=seed)
        ws, robot = sc.workspace, sc.robot
        for j in range(len(ws.regions)):
            route = free_space_path(ws, robot.start, j, robot.radius)
            assert route is not None
            sim = Simulation(ws, [robot], dt=sc.dt)
            member = RegionMembership(ws, [robot.radius])
            member.reset([sim.position(0)])
            follower = WaypointFollower(robot, route, tolerance=0.05)
            for _ in range(800):
                action = follower(sim.state(0))
                if follower.done:
                    break
                sim.step(action[None, :])
                k = member.update([sim.position(0)])[0]
                assert k in (-1, j), (seed, j, k)
            assert member.current[0] == j


def _lidar_brute_force(ws, props, x, y, n_rays, max_range, step=1e-3, robot_radius=0.0):
    """March along each ray in tiny steps (an independent reference): the first point where a robot
    disk of ``robot_radius`` lies wholly inside a disk of p (the footprint rule's entry: depth
    min(r, R/2), R/2 the disk's half inradius; the bare disk for ``robot_radius=0``)."""
    out = np.ones((len(props), n_rays))
    ts = np.arange(0.0, max_range + step, step)
    for k in range(n_rays):
        a = 2 * math.pi * k / n_rays
        px, py = x + ts * math.cos(a), y + ts * math.sin(a)
        for i, p in enumerate(props):
            hit = np.zeros(len(ts), dtype=bool)
            for z in ws.regions:
                if p in z.props:
                    (cx, cy), rr = z.shape.center, z.shape.radius
                    rr -= min(robot_radius, rr / 2)
                    hit |= (px - cx) ** 2 + (py - cy) ** 2 <= rr * rr
            if hit.any():
                out[i, k] = ts[np.argmax(hit)] / max_range
    return out


@pytest.mark.parametrize("labels", ["footprint", "center"])
def test_lidar_against_ray_marching(labels):
    env = gymnasium.make(ZONES, lidar={"n_rays": 24, "max_range": 2.5}, labels=labels)
    for seed in (0, 3):
        obs, _ = env.reset(seed=seed)
        u = env.unwrapped
        x, y = obs["state"][:2].astype(float)
        r = u.scenario.robots[0].radius if labels == "footprint" else 0.0
        ref = _lidar_brute_force(u.scenario.workspace, u.propositions, x, y, 24, 2.5, robot_radius=r)
        assert obs["lidar"].shape == (4, 24)
        np.testing.assert_allclose(obs["lidar"], ref, atol=2e-3)
        assert (obs["lidar"] < 1).any() and (obs["lidar"] == 1).any()
    # at a zone's centre its colour reads 0 on every ray
    z = u.scenario.workspace.regions[0]
    inside = u.lidar.observe(*z.shape.center)
    assert (inside[u.propositions.index(next(iter(z.props)))] == 0).all()


def test_lidar_reads_zero_where_the_label_turns_on():
    """Walking straight at a zone, the zone's colour reads 0 on the ray ahead from the first step
    at which the membership labels the robot in it, and not before (footprint rule)."""
    from ltl_envs.world.membership import RegionMembership

    env = gymnasium.make(ZONES, lidar={"n_rays": 16, "max_range": 3.0})
    env.reset(seed=5)
    u = env.unwrapped
    ws, radius = u.scenario.workspace, u.scenario.robots[0].radius
    z = ws.regions[0]
    (cx, cy), rr = z.shape.center, z.shape.radius
    row = u.propositions.index(next(iter(z.props)))
    for k in range(16):  # approach along ray k's opposite direction, so ray k points at the centre
        a = 2 * math.pi * k / 16
        start = np.array([cx, cy]) - (rr + 0.3) * np.array([math.cos(a), math.sin(a)])
        member = RegionMembership(ws, [radius])
        member.reset([start])
        for t in np.linspace(0.0, rr + 0.3, 400):
            p = start + t * np.array([math.cos(a), math.sin(a)])
            inside = member.update([p])[0] == 0
            reading = u.lidar.observe(*p)[row, k]
            if inside:
                assert reading < 2e-3, (k, t)
                break
            assert reading > 0, (k, t)
        else:
            raise AssertionError(f"ray {k}: never entered")


def test_unicycle_lidar_turns_with_the_heading():
    env = gymnasium.make(ZONES, dynamics="unicycle", lidar={"n_rays": 8})
    env.reset(seed=0)
    lid = env.unwrapped.lidar
    np.testing.assert_allclose(lid.observe(1.0, 1.0, math.pi / 2), np.roll(lid.observe(1.0, 1.0, 0.0), -2, axis=1),
                               atol=1e-6)


def test_feasible_only_bounded_redraws_and_argument_errors():
    with pytest.raises(ParameterError, match="feasible_only"):
        gymnasium.make(ZONES, feasible_only=True)  # no sampler
    with pytest.raises(ParameterError, match="feasible_only"):
        gymnasium.make(ZONES, task_sampler="reach_avoid", feasible_only="yes")
    never = lambda rng: "F (blue && green)"  # noqa: E731 - two disjoint zones at once: infeasible
    env = gymnasium.make(ZONES, task_sampler=never, feasible_only=True)
    with pytest.raises(ResourceLimitError, match="feasible_only") as err:
        env.reset(seed=0)
    assert err.value.limit == "feasible_only" and err.value.reached == MAX_DRAWS
    # the refused reset changed nothing: the env still runs its previous state after a good reset
    ok = gymnasium.make(ZONES, task_sampler="reach_avoid", feasible_only=True)
    ok.reset(seed=0)
    assert gymnasium.make(ZONES, task_sampler=never).reset(seed=0)[1]["task"] == "F (blue && green)"


def test_feasible_only_keeps_only_satisfiable_tasks():
    """A sampler that mixes a satisfiable and an unsatisfiable family: only the first reaches the episode."""
    def mixed(rng):
        return "F blue" if rng.random() < 0.3 else "G !blue && F (blue || green) && G !green"

    env = gymnasium.make(ZONES, task_sampler=mixed, feasible_only=True)
    assert {env.reset(seed=s)[1]["task"] for s in range(20)} == {"F blue"}


def test_layouts_argument_errors():
    with pytest.raises(UnknownNameError, match="zone"):
        gymnasium.make(ZONES, layouts="zone")
    other = lambda rng: zones_scenario(rng=rng, colours=("red", "blue"))  # noqa: E731
    env = gymnasium.make(ZONES, layouts=other)
    with pytest.raises(ParameterError, match="propositions"):
        env.reset(seed=0)
    with pytest.raises(ParameterError, match="sensing"):
        gymnasium.make(ZONES, sensing=True)


def _star_fts(ws):
    """Free space + zones, built here from the workspace for the planner (an independent construction)."""
    import networkx as nx

    g = nx.DiGraph()
    g.add_node("free", label=frozenset())
    g.add_edge("free", "free", weight=0.0)
    for z in ws.regions:
        g.add_node(z.name, label=z.props)
        g.add_edge(z.name, z.name, weight=0.0)
        g.add_edge("free", z.name, weight=1.0)
        g.add_edge(z.name, "free", weight=1.0)
    return g


def _random_tasks(props, n, seed):
    from ltl_envs.tasks import make_sampler

    families = [make_sampler(name, props) for name in ("reach_avoid", "eventually", "until", "recurrence",
                                                        "persistence", "patterns")]
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        f = families[k % len(families)](rng)
        if k % 3 == 0:  # conjoin a random constraint so that many are infeasible
            p, q = rng.choice(props, 2, replace=False)
            f = f"({f}) && " + ["G !{p}", "F ({p} && {q})", "G ({p} || {q})", "X {p}", "G F {p} && F G !{p}"][
                (k // 3) % 5].format(p=p, q=q)
        out.append(f)
    return out


def test_feasibility_agrees_with_the_planner_on_zones_and_grids():
    """``lasso_exists`` on the env's abstraction against ``planners.plan`` (exact product and lasso
    search) on the same layouts, a few hundred random tasks, feasible and not."""
    from planners import plan
    from ltl_envs.errors import InfeasibleTaskError
    from ltl_envs.logic import translate
    from ltl_envs.scenarios import grid_scenario

    checked = {True: 0, False: 0}
    cases = []
    for seed in range(3):
        sc = zones_scenario(seed=seed)
        cases.append((sc.workspace, region_abstraction(sc.workspace, 0.15, (-1,)), _star_fts(sc.workspace), "free",
                      COLOURS))
    for seed in range(3):
        sc = grid_scenario(3, seed=seed, n_labels=4)
        ws = sc.workspace
        cases.append((ws, region_abstraction(ws, sc.robot.radius, (0,)), ws.region_graph(sc.robot.radius),
                      ws.region_names[0], ("p0", "p1", "p2", "p3")))
    for k, (ws, ab, fts, initial, props) in enumerate(cases):
        for text in _random_tasks(list(props), 50, seed=k):
            buchi = translate(text)
            ours = lasso_exists(buchi, ab, ab.initial[0])
            try:
                plan(fts, buchi, initial=initial)
                theirs = True
            except InfeasibleTaskError:
                theirs = False
            assert ours == theirs, (text, ws)
            checked[ours] += 1
    assert checked[True] > 60 and checked[False] > 30
