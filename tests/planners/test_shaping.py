"""ProductShaping (issue 10 item 3b): cost-to-go against networkx on an independently built
product; Φ against that brute force; shaped return = raw return + telescoped potential terms."""

from __future__ import annotations

import gymnasium
import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ltl_envs  # noqa: F401  (registers the ids)
from ltl_envs.errors import InfeasibleTaskError, LtlEnvsError
from ltl_envs.logic import translate
from planners.agents import PlannerAgent
from planners.fts import compile_fts, grid_fts, label_cells
from planners.product import build_product
from planners.shaping import ProductShaping, cost_to_go
from tests.logic.strategies import buchis


def _nx_product(graph: nx.DiGraph, buchi) -> nx.DiGraph:
    """Def. 2.9 by hand: <i,q> -> <j,q'> for i -> j and q' in δ(q, L(i))."""
    p = nx.DiGraph()
    for i, j, w in graph.edges(data="weight"):
        for q in range(buchi.n_states):
            for q2 in buchi.successors(q, graph.nodes[i]["label"]):
                p.add_edge((i, q), (j, q2), weight=w)
    return p


@settings(max_examples=60, deadline=None)
@given(buchis(props=("a", "b"), max_states=4), st.integers(0, 10_000), st.integers(2, 3))
def test_cost_to_go_matches_networkx(buchi, seed, n):
    rng = np.random.default_rng(seed)
    g = grid_fts(n, seed=seed)
    cells = list(g.nodes)
    g = label_cells(g, {cells[int(rng.integers(len(cells)))]: {"a"}, cells[int(rng.integers(len(cells)))]: {"b"}})
    cfts = compile_fts(g, initial=cells[0])
    product = build_product(cfts, buchi)
    target = int(rng.integers(product.n_states))
    got = cost_to_go(product, target)
    ref = _nx_product(g, buchi)
    t_node = (cfts.nodes[target // buchi.n_states], target % buchi.n_states)
    lengths = nx.single_source_dijkstra_path_length(ref.reverse(copy=True), t_node) if t_node in ref else {}
    for s in range(product.n_states):
        node = (cfts.nodes[s // buchi.n_states], s % buchi.n_states)
        expect = 0.0 if s == target else lengths.get(node, np.inf)
        assert got[s] == pytest.approx(expect), (node, got[s], expect)


def _brute_potential(env) -> float:
    """−min over next regions j and q in S_t of [d(x, j) + V(<j, q>)], V by networkx on the hand-built
    product to the optimal lasso's accepting state (taken from the planner); d through the opening's
    midpoint, or straight to j's centre once the robot's centre lies in j."""
    u = env.unwrapped
    ws = u.scenario.workspace
    graph = ws.region_graph(u.scenario.robots[0].radius)
    buchi = u.buchi
    t = env.table.target
    cfts = compile_fts(graph, initial=ws.region_names[0])
    target = (cfts.nodes[t // buchi.n_states], t % buchi.n_states)
    dist = nx.single_source_dijkstra_path_length(_nx_product(graph, buchi).reverse(copy=True), target)
    x, y = u.sim.position(0)
    i = u.membership.current[0]
    name = ws.region_names[i]
    best = np.inf
    for q in u._get_info()["automaton_states"]:
        for j in set(graph.successors(name)) | {name}:
            if j == name or ws.region_at(x, y) == ws.region_index(j):  # straight once the centre is in j
                d = np.hypot(x - ws.center(j)[0], y - ws.center(j)[1])
            else:
                m = ws.openings(u.scenario.robots[0].radius)[(i, ws.region_index(j))].midpoint
                d = np.hypot(x - m[0], y - m[1]) + np.hypot(m[0] - ws.center(j)[0], m[1] - ws.center(j)[1])
            best = min(best, d + dist.get((j, q), np.inf))
    return -best


@pytest.mark.parametrize("env_id", ["ltl_envs/Grid-v0", "ltl_envs/OfficeDeliver-v0", "ltl_envs/Surveillance-v0"])
def test_potential_matches_brute_force_along_the_planner_run(env_id):
    env = ProductShaping(gymnasium.make(env_id), gamma=0.99)
    obs, info = env.reset(seed=0)
    agent = PlannerAgent(env)
    agent.reset(obs, info)
    assert info["potential"] == pytest.approx(_brute_potential(env))
    for t in range(300):
        obs, _, terminated, truncated, info = env.step(agent.act(obs, info))
        if terminated or truncated:
            break
        if t % 10 == 0:
            assert info["potential"] == pytest.approx(_brute_potential(env))
    assert max(-1.0, info["potential"]) <= 0.0
    env.close()


def test_potential_at_start_is_the_plan_cost_of_the_delivery():
    # from r1's centre the cost-to-go is the planner's prefix cost to its accepting state (the
    # start itself is sampled in r1 from the seed, so Φ there is measured at the centre)
    env = ProductShaping(gymnasium.make("ltl_envs/OfficeDeliver-v0"))
    _, info = env.reset(seed=0)
    ws = env.unwrapped.scenario.workspace
    r1 = ws.region_index("r1")
    assert env.unwrapped.membership.current[0] == r1
    assert env.table.value(*ws.centers[r1], r1, info["automaton_states"]) == pytest.approx(
        env.table.lasso.prefix_cost)
    env.close()


def _value_of(env, cost: float, gamma: float) -> float:
    """The value form of the module docstring, from a brute-force cost-to-go."""
    u = env.unwrapped
    step = float(u.scenario.robots[0].max_speed) * float(u.dt)
    lasso = env.table.lasso
    if lasso.accepting_state % u.buchi.n_states in u.buchi.universal:
        return u.success_reward * gamma ** (cost / step)
    return u.accept_reward * gamma ** (cost / step) / (1 - gamma ** max(1.0, lasso.suffix_cost / step))


@pytest.mark.parametrize("potential", ["cost", "value"])
@pytest.mark.parametrize("env_id,seed", [("ltl_envs/Grid-v0", 0), ("ltl_envs/Surveillance-v0", 1),
                                         ("ltl_envs/OfficeDeliver-v0", 2)])
def test_shaped_return_telescopes(env_id, seed, potential):
    # Φ against the brute force (the value form: its formula of the brute-force cost), and the
    # shaped return = raw return + γ^T Φ(s_T) − Φ(s_0) on a random trajectory
    gamma, scale = (0.95, 0.5) if potential == "cost" else (0.99, 1.0)

    def phi(env):
        cost = -_brute_potential(env)
        return scale * (-cost if potential == "cost" else _value_of(env, cost, gamma))

    raw = gymnasium.make(env_id)
    shaped = ProductShaping(gymnasium.make(env_id), gamma=gamma, scale=scale, potential=potential)
    raw.reset(seed=seed)
    _, info = shaped.reset(seed=seed)
    phis = [phi(shaped)]
    assert info["potential"] == pytest.approx(phis[0])
    assert (phis[0] < 0) if potential == "cost" else (phis[0] > 0)
    space = raw.action_space
    space.seed(seed)
    r_raw, r_shaped = [], []
    for _ in range(300):
        a = space.sample()
        _, r1, terminated, truncated, _ = raw.step(a)
        _, r2, t2, _, info = shaped.step(a)
        assert t2 == terminated
        r_raw.append(r1)
        r_shaped.append(r2)
        phis.append(0.0 if terminated else phi(shaped))
        assert info["potential"] == pytest.approx(phis[-1])
        if terminated or truncated:
            break
    T = len(r_raw)
    disc = gamma ** np.arange(T)
    assert float(disc @ np.array(r_shaped)) == pytest.approx(
        float(disc @ np.array(r_raw)) + gamma**T * phis[-1] - phis[0], abs=1e-8)
    raw.close()
    shaped.close()


def test_unsupported_and_infeasible_are_reported():
    with pytest.raises(LtlEnvsError, match="action model"):
        ProductShaping(gymnasium.make("ltl_envs/PickDrop-v0"))
    env = ProductShaping(gymnasium.make("ltl_envs/OfficeInfeasible-v0"))
    with pytest.raises(InfeasibleTaskError):
        env.reset(seed=0)


def test_translate_is_the_env_automaton():
    # the table is built for the env's own automaton (the states of info["automaton_states"])
    env = ProductShaping(gymnasium.make("ltl_envs/Grid-v0", task="[]<>p0 && []<>p2"))
    _, info = env.reset(seed=0)
    assert env.unwrapped.buchi.n_states == translate("[]<>p0 && []<>p2").n_states
    assert env.table.values.shape == (16, env.unwrapped.buchi.n_states)
    env.close()


def test_value_potential_at_the_goal_is_the_discounted_return_of_staying():
    # OfficeDeliver (<>(rball && <>basket) && <>[]r1): once delivered, standing at r1's centre earns
    # an accepting visit every step, so the value there is sum_t gamma^t = 1/(1 - gamma); measured
    # here by driving the planner to the end of its prefix and then standing still
    gamma = 0.99
    env = ProductShaping(gymnasium.make("ltl_envs/OfficeDeliver-v0"), gamma=gamma, potential="value")
    obs, info = env.reset(seed=0)
    agent = PlannerAgent(env)
    agent.reset(obs, info)
    u = env.unwrapped
    r1 = u.scenario.workspace.region_index("r1")
    last = None
    for _ in range(1000):  # until delivered and settled (near r1's centre)
        obs, _, _, _, info = env.step(agent.act(obs, info))
        here = np.array(u.sim.position(0))
        if info["accepting"] and last is not None and np.hypot(*(here - last)) < 1e-6:
            break
        last = here
    else:
        pytest.fail("the planner never settled in r1")
    assert u.membership.current[0] == r1
    phi = info["potential"]
    stay = np.zeros(env.action_space.shape)
    rewards = []
    for _ in range(400):
        _, _, terminated, truncated, info = env.step(stay)
        rewards.append(1.0 if info["accepting"] else 0.0)
        if terminated or truncated:
            break
    measured = float(gamma ** np.arange(len(rewards)) @ np.array(rewards))
    assert len(rewards) == 400 and measured == pytest.approx(phi, rel=0.02)
    env.close()


def test_value_potential_parameters():
    with pytest.raises(LtlEnvsError, match="gamma"):
        ProductShaping(gymnasium.make("ltl_envs/Grid-v0"), gamma=1.0, potential="value")
    with pytest.raises(LtlEnvsError, match="potential"):
        ProductShaping(gymnasium.make("ltl_envs/Grid-v0"), potential="exp")


def test_cost_to_go_keeps_falling_past_the_opening_while_the_label_lags():
    """Under the footprint rule the label changes r past a border; walking from a region's centre
    straight to a neighbour's, the cost-to-go through that neighbour must keep falling after the
    opening's midpoint too (through the midpoint it grew there: Φ peaked at the opening)."""
    env = ProductShaping(gymnasium.make("ltl_envs/Grid-v0"), gamma=0.99)
    _, info = env.reset(seed=0)
    u = env.unwrapped
    ws = u.scenario.workspace
    i = u.membership.current[0]
    states = info["automaton_states"]
    js, _, _ = env.table.next[i]
    checked = 0
    for j in js[1:]:  # every neighbour: the cost through it alone, label held at i
        ci, cj = np.asarray(ws.centers[i]), np.asarray(ws.centers[j])
        v = env.table.values[j, list(states)].min()
        costs = []
        for t in np.linspace(0.0, 0.9, 46):
            x, y = ci + t * (cj - ci)
            d = _next_distance_through(env.table, float(x), float(y), i, int(j))
            costs.append(d + v)
        assert all(b <= a + 1e-9 for a, b in zip(costs, costs[1:])), (i, j, costs)
        checked += 1
    assert checked >= 2
    env.close()


def _next_distance_through(table, x, y, i, j):
    from planners.shaping import _next_distances

    js, pts, tails = table.next[i]
    k = int(np.flatnonzero(js == j)[0])
    return float(_next_distances(table, x, y, i, js, pts, tails)[k])
