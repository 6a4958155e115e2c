"""Per-episode tasks (issue 19) under LDBA tracking, with both shaping wrappers, and the task score."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

import ltl_envs  # noqa: F401  (registers the ids)
from ltl_envs.envs.checks import check_determinism
from ltl_envs.envs.shaping import AutomatonShaping
from ltl_envs.errors import ParameterError

GRID, SURV = "ltl_envs/Grid-v0", "ltl_envs/Surveillance-v0"


@pytest.mark.parametrize("kind", ["reach_avoid", "graph", "tokens"])
def test_ldba_tracking_follows_the_task(kind):
    caps = {"graph": {"max_states": 32, "max_edges": 256}}.get(kind, {})
    make = lambda: gymnasium.make(GRID, task_sampler="recurrence", tracking="ldba",  # noqa: E731
                                  task_obs=kind, task_obs_kwargs=caps)
    env = make()
    u = env.unwrapped
    for k in range(5):
        obs, info = env.reset(seed=k)
        assert u.monitor is u.tasks.current.monitor and u.monitor.buchi is u.buchi
        assert info["task"] == u.tasks.current.text and info["ldba_state"] == u.progress.verdict.index
        assert obs["automaton"].shape == (u.automaton_size,) and obs["automaton"].sum() == 1  # one-hot LDBA state
        assert env.observation_space.contains(obs)
        # reach_avoid/graph read the tracked Büchi states of the LDBA state
        assert np.array_equal(obs["task"], u.tasks.current.encoder(u.progress.verdict))
    check_determinism(make, steps=150)


def test_ldba_without_buchi_state_sets_is_refused():
    """An LDBA tracker whose LDBA gives no Büchi state sets cannot feed reach_avoid/graph."""
    from ltl_envs.envs.task_source import TaskSource

    class Ldba:
        n_states = 2
        tracked = ()

    class Tracker:
        ldba = Ldba()
        verdict = None
        max_jumps = 0

    from ltl_envs.logic import translate

    buchi = translate("<> a")
    with pytest.raises(ParameterError, match="tracked Büchi states"):
        TaskSource(lambda text: (buchi, Tracker()), ("a",), ("a",), "<> a", task_obs="reach_avoid",
                   tracking="ldba")
    TaskSource(lambda text: (buchi, Tracker()), ("a",), ("a",), "<> a", task_obs="tokens", tracking="ldba")


def test_task_score_follows_the_task():
    env = gymnasium.make(SURV, task_sampler="reach_avoid", sampler_kwargs={"depth": 1, "avoid_size": 0})
    u = env.unwrapped
    for k in range(3):
        _, info = env.reset(seed=k)
        goal = next(iter(u.buchi.ap))  # '<> goal' (depth 1, no avoid): reach the goal region
        x, y = u.scenario.workspace.center(next(r.name for r in u.scenario.workspace.regions if goal in r.props))
        u.sim.set_state(0, x, y)
        for _ in range(30):
            _, r, term, trunc, info = env.step(np.zeros(2, dtype=np.float32))
            if term or trunc:
                break
        assert term and info["satisfied"] and info["episode_task"]["is_success"]


def test_automaton_shaping_distances_follow_the_task():
    env = AutomatonShaping(gymnasium.make(GRID, task_sampler="mixture",
                                          sampler_kwargs={"samplers": ["reach_avoid", "eventually"],
                                                          "weights": [0.5, 0.5]}))
    sizes = set()
    for k in range(8):
        env.reset(seed=k)
        assert env.distances().shape == (env.unwrapped.buchi.n_states,)
        sizes.add(env.unwrapped.buchi.n_states)
    assert len(sizes) > 1


def test_product_shaping_follows_the_task():
    from ltl_envs.errors import InfeasibleTaskError
    from planners.shaping import ProductShaping

    env = ProductShaping(gymnasium.make(SURV, task_sampler="reach_avoid", sampler_kwargs={"depth": (1, 2)}))
    built = 0
    for k in range(6):
        try:
            env.reset(seed=k)
        except InfeasibleTaskError:
            continue
        u = env.unwrapped
        key = (id(u.buchi), id(u.scenario.workspace), u.membership.current[0])
        assert env.table is env._tables[key][2]  # noqa: SLF001
        env.step(np.zeros(2, dtype=np.float32))
        built += 1
    assert built >= 3 and len({key[0] for key in env._tables}) >= 2  # noqa: SLF001
