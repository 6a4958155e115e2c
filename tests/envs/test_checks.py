"""Tests of ltl_envs.envs.checks.check_determinism, including envs built to fail it."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

import ltl_envs  # noqa: F401
from ltl_envs.envs.checks import check_determinism
from ltl_envs.errors import ParameterError


class _Counter(gymnasium.Env):
    """A tiny env; ``leak_at`` makes step ``leak_at`` depend on an unseeded global source."""

    metadata = {"render_modes": []}
    _global = np.random.default_rng()  # shared and unseeded on purpose

    def __init__(self, leak_at: int | None = None, leak_key: str = "obs", episode: int = 7):
        self.leak_at, self.leak_key, self.episode = leak_at, leak_key, episode
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (1,), np.float64)
        self.action_space = gymnasium.spaces.Discrete(3)
        self.t = 0
        self.total = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return np.array([self.np_random.random()]), {}

    def step(self, action):
        self.t += 1
        self.total += 1
        x = float(action) + self.np_random.random()
        info = {"t": self.t}
        if self.total == self.leak_at:
            noise = float(self._global.random())
            if self.leak_key == "obs":
                x += noise
            else:
                info["noise"] = noise
        return np.array([x]), float(action), self.t >= self.episode, False, info


def test_passes_for_a_deterministic_env():
    check_determinism(lambda: _Counter(), steps=50)


@pytest.mark.parametrize("key,pattern", [("obs", r"step 20 \(episode 2\): obs"), ("info", r"step 20 .*info")])
def test_reports_the_first_difference(key, pattern):
    with pytest.raises(AssertionError, match=pattern):
        check_determinism(lambda: _Counter(leak_at=20, leak_key=key), steps=50)


def test_accepts_ids_and_made_envs():
    check_determinism("ltl_envs/PickDrop-v0", steps=50)
    env = gymnasium.make("ltl_envs/Surveillance-v0")
    check_determinism(env, steps=50)
    env.close()
    with pytest.raises(ParameterError, match="factory"):
        check_determinism(_Counter(), steps=5)
    for bad in ({"steps": -1}, {"steps": 2.5}, {"seed": "0"}):
        with pytest.raises(ParameterError, match=next(iter(bad))):
            check_determinism("ltl_envs/PickDrop-v0", **bad)
