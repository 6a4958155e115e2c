"""LtlVectorEnv's batched kernel with an action model (PickDrop's pick/drop/photo, Table 3.1)
against Gymnasium's SyncVectorEnv of the single env."""

from __future__ import annotations

import dataclasses

import gymnasium
import numpy as np
import pytest

from ltl_envs.errors import InvalidActionError
from ltl_envs.scenarios import load_scenario
from ltl_envs.scenarios.schema import StartSpec
from tests.envs.vector_reference import run_both

PICKDROP = "ltl_envs/PickDrop-v0"
#: tasks over the internal state that random actions at the shelf satisfy (pick_a) and violate (pick_b)
ERRANDS = ("<> has_a", "[] !has_b", "<> (has_b && X !b)", "[] (has_a -> <> office)")


def at_the_shelf():
    """PickDrop with the robot starting in r1, where ``a`` and ``b`` can be picked."""
    return dataclasses.replace(load_scenario("PickDrop"), starts=(StartSpec(("r1",)),))


def errands(rng: np.random.Generator) -> str:
    return ERRANDS[int(rng.integers(len(ERRANDS)))]


@pytest.mark.parametrize("mode", ["NextStep", "SameStep"])
def test_actions_performed_and_failed_match_separate_envs(mode):
    """4 envs × 250 steps × 2 seeds of random moves and actions: picks succeed (has_a/has_b hold,
    the action names are in the letter) and fail, episodes are satisfied and violated; all equal."""
    counts = [run_both(PICKDROP, 4, 250, seed, mode=mode, batched=True, max_episode_steps=50, scenario=at_the_shelf,
                       task="<> has_a", task_sampler=errands) for seed in (0, 7)]
    env = gymnasium.make(PICKDROP)
    held = {p for c in counts for p, h in zip(env.unwrapped.propositions, c["held"]) if h}
    env.close()
    assert {"has_a", "has_b", "pick_a", "pick_b"} <= held, held
    assert all(c["action_failed"] > 0 for c in counts)
    assert sum(c["satisfied"] for c in counts) and sum(c["violation"] for c in counts), counts


def test_bad_discrete_actions_name_the_env():
    envs = gymnasium.make_vec(PICKDROP, num_envs=3, vectorization_mode="vector_entry_point")
    assert envs.unwrapped.batched
    envs.reset(seed=0)
    move = np.zeros((3, 2), np.float32)
    with pytest.raises(InvalidActionError, match="env 2 must be an integer in 0..5, got 6"):
        envs.step({"move": move, "action": np.array([0, 1, 6])})
    with pytest.raises(InvalidActionError, match="integer array of shape"):
        envs.step({"move": move, "action": np.array([0.0, 1.0, 2.0])})
    with pytest.raises(InvalidActionError, match="exactly the keys"):
        envs.step({"move": move})
    with pytest.raises(InvalidActionError, match="expected a dict"):
        envs.step(move)
    envs.step({"move": move, "action": np.array([0, 1, 5])})  # and it goes on
    envs.close()
