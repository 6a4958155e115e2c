"""Tests of ltl_envs.envs.wrappers: the flat Box and the Discrete action wrappers."""

from __future__ import annotations

import dataclasses
import math

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import ltl_envs  # noqa: F401
from ltl_envs.envs.ltl_env import LtlEnv
from ltl_envs.envs.wrappers import DiscreteActionWrapper, FlatActionWrapper
from ltl_envs.scenarios import load_scenario

CASES = [("OfficeDeliver", {}), ("PickDrop", {}), ("OfficeDeliver", {"dynamics": "unicycle"})]
IDS = ["OfficeDeliver", "PickDrop", "OfficeDeliver-unicycle"]


@pytest.mark.filterwarnings("ignore:.*different from the unwrapped")
@pytest.mark.parametrize("wrapper", [FlatActionWrapper, DiscreteActionWrapper])
@pytest.mark.parametrize("name,kwargs", CASES, ids=IDS)
def test_check_env(wrapper, name, kwargs):
    env = wrapper(gymnasium.make(f"ltl_envs/{name}-v0", **kwargs).unwrapped)
    check_env(env, skip_render_check=True)


def test_flat_box_maps_to_the_move_bounds():
    sc = load_scenario("OfficeDeliver")  # fixed start (heading 0): region starts sample the heading
    base = LtlEnv(dataclasses.replace(sc, starts=()), dynamics="unicycle")
    env = FlatActionWrapper(base)
    assert env.action_space == gymnasium.spaces.Box(-1.0, 1.0, (2,), np.float32)
    high = base.action_space.high
    np.testing.assert_allclose(env.action(np.array([1.0, -1.0])), [high[0], -high[1]])
    np.testing.assert_allclose(env.action(np.array([0.0, 0.5])), [0.0, 0.5 * high[1]])
    np.testing.assert_allclose(env.action(np.array([7.0, -7.0])), [high[0], -high[1]])  # clipped


def test_flat_scores_pick_the_discrete_action():
    base = gymnasium.make("ltl_envs/PickDrop-v0").unwrapped
    env = FlatActionWrapper(base)
    n = base.action_space["action"].n
    assert env.action_space.shape == (2 + n,)
    for k in range(n):
        a = np.full(2 + n, -1.0, dtype=np.float32)
        a[2 + k] = 0.5
        out = env.action(a)
        assert out["action"] == k
        assert out in base.action_space


def test_discrete_headings_and_actions():
    base = gymnasium.make("ltl_envs/PickDrop-v0").unwrapped
    env = DiscreteActionWrapper(base, n_directions=4)
    n_actions = base.action_space["action"].n - 1
    assert env.action_space.n == 1 + 4 + n_actions
    speed = base.scenario.robot.max_speed
    np.testing.assert_allclose(env.action(0)["move"], [0.0, 0.0])
    for k in range(4):
        t = 2 * math.pi * k / 4
        out = env.action(1 + k)
        np.testing.assert_allclose(out["move"], [speed * math.cos(t), speed * math.sin(t)], atol=1e-6)
        assert out["action"] == 0
    for j in range(n_actions):
        out = env.action(5 + j)
        assert out["action"] == j + 1 and not out["move"].any()
    with pytest.raises(ValueError):
        env.action(env.action_space.n)


def test_discrete_unicycle_turns_then_drives():
    sc = load_scenario("OfficeDeliver")  # fixed start (heading 0): region starts sample the heading
    base = LtlEnv(dataclasses.replace(sc, starts=()), dynamics="unicycle")
    env = DiscreteActionWrapper(base, n_directions=4)
    env.reset(seed=0)
    heading = base.sim.state(0)[2]
    ahead = env.action(1 + int(round((heading % (2 * math.pi)) / (math.pi / 2))) % 4)
    assert ahead[0] > 0 and abs(ahead[1]) < 1e-6
    behind = env.action(1 + (int(round((heading % (2 * math.pi)) / (math.pi / 2))) + 2) % 4)
    assert behind[0] == 0 and abs(behind[1]) > 0
    env.reset(seed=0)
    for _ in range(40):  # heading north: y grows
        y0 = base.sim.state(0)[1]
        env.step(2)
    assert base.sim.state(0)[1] > y0 - 1e-9


def test_wrappers_reject_bad_actions():
    from ltl_envs.errors import InvalidActionError

    flat = FlatActionWrapper(gymnasium.make("ltl_envs/PickDrop-v0"))
    flat.reset(seed=0)
    for bad in (np.zeros(7), np.zeros((1, 8)), np.full(8, np.nan), "x"):
        with pytest.raises(InvalidActionError):
            flat.step(bad)
    disc = DiscreteActionWrapper(gymnasium.make("ltl_envs/PickDrop-v0"), n_directions=4)
    disc.reset(seed=0)
    for bad in (1.7, -1, disc.action_space.n, "1", None):
        with pytest.raises(InvalidActionError):
            disc.step(bad)
    obs, *_ = disc.step(np.int64(1))
    assert obs in disc.observation_space
