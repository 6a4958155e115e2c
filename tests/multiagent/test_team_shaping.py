"""Team shaping (issue 20, part 3): per-agent potential-based F, its telescoping identity on random
joint trajectories (against the unshaped env stepped in lockstep), early finishers, PettingZoo's checkers."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

from ltl_envs.errors import ParameterError
from ltl_envs.envs.shaping import automaton_distances
from ltl_envs.multiagent import AutomatonShaping, parallel_env
from ltl_envs.multiagent.team_env import TeamEnv
from ltl_envs.scenarios.team import team_from_dict
from planners.shaping import TeamProductShaping

_CELLS = {"bounds": [0.0, 0.0, 6.0, 2.0], "partition": True,
          "regions": [{"name": "a", "rect": [0.0, 0.0, 2.0, 2.0], "props": ["a"]},
                      {"name": "b", "rect": [2.0, 0.0, 4.0, 2.0], "props": ["b"]},
                      {"name": "c", "rect": [4.0, 0.0, 6.0, 2.0], "props": ["c"]}]}


def _early_finisher(collisions=True):
    """r1 (``<>b``) starts inside b and finishes at once; r2 (``[]<>a && []<>c``) runs on."""
    robots = [{"name": "r1", "start": [3.0, 1.0], "heading": 0.0, "radius": 0.2, "task": {"formula": "<> r1.b"}},
              {"name": "r2", "start": [1.0, 1.0], "heading": 0.0, "radius": 0.2,
               "task": {"formula": "[]<> r2.a && []<> r2.c"}}]
    return TeamEnv(team_from_dict({"name": "Cells", "max_episode_steps": 60, "dt": 0.1,
                                   "workspace": copy.deepcopy(_CELLS), "team": {"collisions": collisions},
                                   "robots": robots}))


_WRAPPERS = [
    ("product", lambda env, g: TeamProductShaping(env, gamma=g)),
    ("automaton", lambda env, g: AutomatonShaping(env, gamma=g, letters="scenario")),
    ("automaton_any", lambda env, g: AutomatonShaping(env, gamma=g, scale=2.5)),
]
_ENVS = [
    ("team_grid_v0", lambda: parallel_env("team_grid_v0", max_cycles=60, n_robots=2, seed=1)),  # r0 meets r1
    ("four_robots_v0", lambda: parallel_env("four_robots_v0", max_cycles=40)),  # cluster {r1, r4} + singletons
    ("early_finisher", _early_finisher),
]


@pytest.mark.parametrize("wrap_name,wrap", _WRAPPERS, ids=[w[0] for w in _WRAPPERS])
@pytest.mark.parametrize("env_name,make", _ENVS, ids=[e[0] for e in _ENVS])
@pytest.mark.parametrize("gamma", [1.0, 0.9])
def test_telescoping_identity_per_agent(env_name, make, wrap_name, wrap, gamma):
    """Σ_t γ^t (r'_t − r_t) = γ^T Φ(s_T) − Φ(s_0) for every agent, T its own last step, with r_t the
    reward of an unshaped copy stepped with the same seed and joint actions (a drift to the right
    plus noise, so agents finish, accept and violate)."""
    shaped, plain = wrap(make(), gamma), make()
    rng = np.random.default_rng(7)
    for seed in (0, 1):
        obs, infos = shaped.reset(seed=seed)
        obs2, _ = plain.reset(seed=seed)
        phi0 = {a: infos[a]["potential"] for a in shaped.possible_agents}
        total = {a: 0.0 for a in phi0}
        steps = {a: 0 for a in phi0}
        last = dict(phi0)
        ended = set()
        while shaped.agents:
            assert shaped.agents == plain.agents
            acts = {a: np.clip(rng.normal([0.4, 0.0], 0.8), -1, 1).astype(np.float32) for a in shaped.agents}
            _, r, terms, truncs, infos = shaped.step(acts)
            _, r2, terms2, truncs2, _ = plain.step(acts)
            assert terms == terms2 and truncs == truncs2 and set(r) == set(r2)
            assert not ended & set(r)  # an agent that has left gets nothing more, shaping included
            for a in r:
                f = r[a] - r2[a]
                assert f == pytest.approx(infos[a]["shaping"], abs=1e-9)
                total[a] += gamma ** steps[a] * f
                steps[a] += 1
                last[a] = infos[a]["potential"]
                if terms[a]:
                    assert last[a] == 0.0  # Φ(s_T) = 0 at termination
                if terms[a] or truncs[a]:
                    ended.add(a)
        assert ended == set(phi0)
        for a in phi0:
            assert math.isfinite(phi0[a]) and phi0[a] <= 0.0
            assert total[a] == pytest.approx(gamma ** steps[a] * last[a] - phi0[a], abs=1e-9), (a, seed)
        if env_name == "early_finisher":
            assert steps["r1"] == 1 < steps["r2"]


def test_cluster_members_share_the_team_products_potential():
    env = TeamProductShaping(parallel_env("four_robots_v0", max_cycles=30), gamma=0.99)
    _, infos = env.reset(seed=0)
    assert [sorted(c) for c in env.clusters] == [["r1", "r4"], ["r2"], ["r3"]]
    assert infos["r1"]["potential"] == infos["r4"]["potential"] != infos["r2"]["potential"]


def test_product_potential_is_the_distance_along_the_plan():
    """A one-cell trip: r1 in a with ``<>b``: Φ = −(distance to the door + door to b's centre)."""
    robots = [{"name": "r1", "start": [1.0, 1.0], "heading": 0.0, "radius": 0.2, "task": {"formula": "<> r1.b"}}]
    env = TeamProductShaping(TeamEnv(team_from_dict({"name": "C", "max_episode_steps": 10, "dt": 0.1,
                                                     "workspace": copy.deepcopy(_CELLS), "robots": robots})))
    _, infos = env.reset(seed=0)
    assert infos["r1"]["potential"] == pytest.approx(-2.0, abs=1e-6)  # (1,1) -> door (2,1) -> b's centre (3,1)


def test_automaton_potential_is_the_single_envs_distance():
    env = AutomatonShaping(parallel_env("team_grid_v0"), letters="any")
    _, infos = env.reset(seed=0)
    d = automaton_distances(env.unwrapped.automaton("r0"))
    assert infos["r0"]["potential"] == -min(d[q] for q in infos["r0"]["automaton_states"])
    assert infos["r0"]["potential"] == -1.0  # "any": the letter {c0_0, c1_0} would take one step
    assert AutomatonShaping(parallel_env("team_grid_v0"), letters="scenario").reset(seed=0)[1]["r0"]["potential"] == -2


@pytest.mark.parametrize("wrap", [TeamProductShaping, AutomatonShaping])
def test_shaped_envs_pass_pettingzoo_checkers(wrap):
    from pettingzoo.test import parallel_seed_test

    parallel_api_test(wrap(parallel_env("four_robots_v0", max_cycles=60)), num_cycles=60)
    parallel_api_test(wrap(_early_finisher()), num_cycles=60)
    parallel_seed_test(lambda: wrap(parallel_env("team_grid_v0", max_cycles=40)), num_cycles=40)


def test_a_too_large_team_product_is_refused_before_it_is_built():
    from ltl_envs.errors import ResourceLimitError

    env = TeamProductShaping(parallel_env("team_grid_v0", meet_fraction=1.0))  # one 3-robot cluster
    with pytest.raises(ResourceLimitError, match="737280 states, above max_states=200000"):
        env.reset(seed=0)
    env = TeamProductShaping(parallel_env("team_grid_v0", n_robots=2, seed=1), max_states=10)
    with pytest.raises(ResourceLimitError, match="max_states=10"):
        env.reset(seed=0)


def test_bad_arguments():
    with pytest.raises(ParameterError, match="gamma"):
        TeamProductShaping(parallel_env("two_agents_v0"), gamma=0.0)
    with pytest.raises(ParameterError, match="scale"):
        AutomatonShaping(parallel_env("two_agents_v0"), scale=-1)
    with pytest.raises(ParameterError, match="letters"):
        AutomatonShaping(parallel_env("two_agents_v0"), letters="all")
    with pytest.raises(ParameterError, match="team env"):
        AutomatonShaping(_NotATeam())


class _NotATeam:
    possible_agents = ["x"]
    unwrapped = property(lambda self: self)
