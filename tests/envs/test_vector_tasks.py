"""LtlVectorEnv's batched kernel with per-episode tasks (task samplers, task observations,
feasible_only, reset(options={"task": ...})) against Gymnasium's SyncVectorEnv of the single env."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

from ltl_envs.errors import ParameterError, UnknownPropositionError
from tests.envs.vector_reference import run_both

#: short tasks over Grid-v0's propositions: random walks both satisfy and violate them
SHORT = ("F c1_0", "G !c0_1", "!c1_0 U c0_1", "F (c1_1 | c0_1)", "G F c1_0 && G !c2_0", "F G !p1")


def short_tasks(rng: np.random.Generator) -> str:
    """A callable task sampler (``sampler(rng) -> str``)."""
    return SHORT[int(rng.integers(len(SHORT)))]


@pytest.mark.parametrize("kwargs", [
    {"task_sampler": short_tasks},                                        # task_obs="reach_avoid" by default
    {"task_sampler": short_tasks, "task_obs": "graph"},
    {"task_sampler": "reach_avoid", "sampler_kwargs": {"depth": (1, 2)}, "task_obs": "tokens"},
    {"task_sampler": "reach_avoid", "feasible_only": True},
    {"task_sampler": "recurrence", "task_obs": None},
    {"task": "F p0 && G !p1", "task_obs": "reach_avoid"},                 # a fixed task observed
], ids=["callable-reach_avoid", "callable-graph", "reach_avoid-tokens", "feasible_only", "recurrence", "fixed-obs"])
def test_sampled_tasks_match_separate_envs_through_autoresets(kwargs):
    """4 envs × 250 steps × 2 seeds (2,000 env-steps), 40-step episodes: batched and equal to N single envs."""
    counts = [run_both("ltl_envs/Grid-v0", 4, 250, seed, batched=True, max_episode_steps=40, **kwargs)
              for seed in (3, 11)]
    assert sum(c["episodes"] for c in counts) >= 2 * 4 * 6
    tasks = set().union(*(c["tasks"] for c in counts))
    assert len(tasks) >= (1 if "task" in kwargs else 2), tasks  # episodes of different tasks side by side
    if kwargs.get("task_sampler") is short_tasks:
        assert sum(c["violation"] for c in counts) and sum(c["satisfied"] for c in counts), counts


@pytest.mark.parametrize("mode", ["SameStep", "Disabled"])
def test_sampled_tasks_in_the_other_autoreset_modes(mode):
    counts = run_both("ltl_envs/Grid-v0", 3, 200, 5, mode=mode, batched=True, max_episode_steps=30,
                      task_sampler=short_tasks)
    assert counts["episodes"] >= 3 * 6 and len(counts["tasks"]) >= 2


@pytest.mark.parametrize("kwargs", [{}, {"task_sampler": short_tasks}], ids=["fixed", "sampler"])
def test_a_pinned_task_matches_and_lasts_one_episode(kwargs):
    """reset(options={"task": F}) pins F in every env for that episode (a sampler still draws)."""
    counts = run_both("ltl_envs/Grid-v0", 3, 150, 2, batched=True, max_episode_steps=30,
                      reset_options={"task": "F c1_1"}, automaton_size=8, **kwargs)
    assert "F c1_1" in counts["tasks"] and len(counts["tasks"]) >= 2


def test_reset_options_are_checked_like_the_single_env():
    envs = gymnasium.make_vec("ltl_envs/Grid-v0", num_envs=2, vectorization_mode="vector_entry_point",
                              task_sampler=short_tasks)
    assert envs.unwrapped.batched and envs.unwrapped.fallback_reason is None
    with pytest.raises(ParameterError, match="unknown key"):
        envs.reset(seed=0, options={"tsk": "F p0"})
    obs, info = envs.reset(seed=0)
    with pytest.raises(UnknownPropositionError):  # an unknown proposition: refused before anything changes
        envs.reset(options={"task": "F nowhere"})
    with pytest.raises(ParameterError, match="automaton_size"):  # too big for the `automaton` observation
        envs.reset(options={"task": "F c0_1 && F c1_0 && F c1_1 && F c2_2 && F c3_3"})
    again, info2 = envs.reset(seed=0)
    assert info2["task"].tolist() == info["task"].tolist() and again["task"].tolist() == obs["task"].tolist()
    envs.close()
