"""Shared-parameter PPO on team envs (issue 20, part 4): the learner's observations, the ``benchmarks marl``
smoke run, the sweeps' ``ppo_team`` agent."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

from benchmarks.sweep.jobs import run_job
from benchmarks.sweep.spec import SpecError, parse_spec, validate_spec
from benchmarks.team_learning import FlatTeamObservations, evaluation_env, make_team_env, team_vec_env
from ltl_envs.multiagent import parallel_env


@pytest.mark.parametrize("name", ["four_robots_v0", "two_agents_v0"])
def test_learner_observations_are_one_width_with_the_agent_one_hot(name):
    """Flat, padded to the widest agent, then the agent-id one-hot (SuperSuit's agent_indicator_v0);
    PettingZoo's parallel API test passes on the learner's env (shaped or not)."""
    raw = parallel_env(name, max_cycles=40)
    widths = [FlatTeamObservations(raw).observation_space(a).shape[0] for a in raw.possible_agents]
    env = evaluation_env(name, max_cycles=40)
    n = len(env.possible_agents)
    obs, _ = env.reset(seed=0)
    raw_obs, _ = raw.reset(seed=0)
    for i, a in enumerate(env.possible_agents):
        space = env.observation_space(a)
        assert space.shape == (max(widths) + n,) and space.contains(obs[a])
        assert obs[a][-n:].tolist() == [1.0 if j == i else 0.0 for j in range(n)]
        assert not obs[a][widths[i]:max(widths)].any()  # the padding
        x, y = raw_obs[a]["state"][:2]  # the position, scaled by the workspace bounds, is in there
        x0, y0, x1, y1 = raw.scenario.workspace.bounds
        head = widths[i] - 3
        assert obs[a][head:head + 2] == pytest.approx([(x - x0) / (x1 - x0), (y - y0) / (y1 - y0)], abs=1e-6)
    parallel_api_test(env, num_cycles=40)
    parallel_api_test(make_team_env(name, "team_product", max_cycles=40).env, num_cycles=40)  # under black death


def test_vector_env_has_one_slot_per_agent_and_counts_agent_steps():
    venv = team_vec_env("two_agents_v0", "automaton", num_vec_envs=2, max_cycles=10)
    assert venv.num_envs == 4
    venv.seed(3)
    obs = venv.reset()
    assert obs.shape == (4, venv.observation_space.shape[0])
    for _ in range(12):  # through an episode end: SuperSuit resets and black death pads finished agents
        obs, rew, dones, infos = venv.step(np.zeros((4, 2), np.float32))
        assert obs.shape[0] == 4 and np.isfinite(rew).all()
    venv.close()


def test_marl_smoke_run(tmp_path):
    from benchmarks.__main__ import main

    out = tmp_path / "m"
    code = main(["marl", "--env", "two_agents_v0", "--budget", "64", "--n-steps", "8", "--eval-every", "64",
                 "--episodes", "2", "--max-cycles", "20", "--seeds", "0", "1", "--methods", "raw", "team_product",
                 "--num-vec-envs", "2", "--json", str(out / "rows.json"), "--out", str(out)])
    assert code == 0
    rows = json.loads((out / "rows.json").read_text())
    assert [(r["seed"], r["method"]) for r in rows] == [(0, "raw"), (1, "raw"), (0, "team_product"),
                                                        (1, "team_product")]
    for r in rows:
        assert {"seed", "method", "team_success", "agent_success", "task_cost", "collisions",
                "planner_team_success"} <= set(r)
        assert 0 <= r["team_success"] <= r["agent_success"] <= 1 or r["team_success"] == 0
        assert r["timesteps"] >= 64 and r["eval_seeds"] == [1000, 1001]
        by = dict(part.split("=") for part in r["agent_success_by"].split())  # which agent succeeds
        assert set(by) == set(parallel_env("two_agents_v0").possible_agents) and all(0 <= float(v) <= 1 for v in by.values())
        assert np.mean([float(v) for v in by.values()]) == pytest.approx(r["agent_success"], abs=0.01)
    with open(out / "marl.csv", newline="") as fh:
        curve = list(csv.DictReader(fh))
    planner_row = next(c for c in curve if c["method"] == "planner")
    assert planner_row["agent_success_by"].startswith("agent1=")
    assert [c["method"] for c in curve].count("planner") == 1
    assert {c["timesteps"] for c in curve if c["method"] == "raw"} >= {"0", "64"}
    assert (out / "marl_two_agents_v0.png").stat().st_size > 1000
    merged = tmp_path / "merged"
    assert main(["marl", "--from-csv", str(out / "marl.csv"), str(out / "marl.partial.csv"), "--out", str(merged)]) == 0
    assert (merged / "marl_two_agents_v0.png").stat().st_size > 1000
    assert main(["marl", "--from-csv", str(out / "rows.json"), "--out", str(merged)]) == 1  # not a CSV of marl


def test_marl_refuses_bad_flags_before_training(tmp_path):
    from benchmarks.__main__ import main

    assert main(["marl", "--env", "team_grid", "--out", str(tmp_path)]) == 1
    assert main(["marl", "--budget", "0", "--out", str(tmp_path)]) == 1
    assert main(["marl", "--env-kwargs", '{"n_robot": 3}', "--out", str(tmp_path)]) == 1
    assert not list(tmp_path.iterdir())


def test_ppo_team_sweep_job_trains_and_is_reproducible():
    params = {"env": {"name": "two_agents_v0", "kwargs": {"max_cycles": 15}},
              "agent": {"name": "ppo_team", "kwargs": {"budget": 32, "n_steps": 8, "num_vec_envs": 1,
                                                       "method": "team_product"}},
              "seed": 1, "episodes": 1}
    a, b = run_job(params), run_job(params)
    assert a["steps"] == 15.0 or a["all_success"] == 1.0
    assert {k: v for k, v in a.items() if k != "peak_mem_mb"} == {k: v for k, v in b.items() if k != "peak_mem_mb"}


@pytest.mark.parametrize("agents, envs, field, words", [
    ([{"name": "ppo_team"}], [{"id": "ltl_envs/Grid-v0"}], "agents[0].name", "multi-robot envs only"),
    ([{"name": "ppo_team", "kwargs": {"method": "team_prodcut"}}], [{"name": "two_agents_v0"}],
     "agents[0].kwargs.method", "did you mean 'team_product'?"),
    ([{"name": "ppo_team", "kwargs": {"n_step": 8}}], [{"name": "two_agents_v0"}], "agents[0].kwargs.n_step",
     "the ppo_team agent"),
    ([{"name": "ppo_team", "kwargs": {"budget": 0}}], [{"name": "two_agents_v0"}], "agents[0].kwargs.budget",
     "must be an integer >= 1"),
])
def test_ppo_team_spec_errors(agents, envs, field, words):
    spec = parse_spec({"name": "t", "seeds": [0], "envs": envs, "agents": agents}, path="s.toml")
    with pytest.raises(SpecError) as info:
        validate_spec(spec)
    assert info.value.field == field, str(info.value)
    assert words in str(info.value)
