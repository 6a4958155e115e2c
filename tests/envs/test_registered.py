"""Every registered ``ltl_envs/`` id: Gymnasium's check_env, our determinism check, the table."""

from __future__ import annotations

import gymnasium
import pytest
from gymnasium.utils.env_checker import check_env

import ltl_envs  # noqa: F401
from ltl_envs.envs.checks import check_determinism
from ltl_envs.envs.registration import BUILTIN_ENVS, ENTRY_POINT, env_ids
from ltl_envs.scenarios import builtin_names, grid_scenario, load_scenario

SPECS = [gymnasium.spec(i) for i in env_ids()]


def test_every_builtin_scenario_is_registered():
    registered = {i for i in gymnasium.registry if i.startswith("ltl_envs/")}
    assert registered >= set(env_ids())
    assert set(builtin_names()) <= set(BUILTIN_ENVS)
    for spec in SPECS:
        assert spec.entry_point == ENTRY_POINT  # a string: importing ltl_envs stays light


@pytest.mark.parametrize("spec", SPECS, ids=[s.id for s in SPECS])
def test_time_limit_matches_the_scenario(spec):
    kwargs = dict(spec.kwargs)
    if kwargs["scenario"] == "Grid":
        scenario = grid_scenario(**kwargs["scenario_kwargs"])
    else:
        scenario = load_scenario(kwargs["scenario"])
    assert spec.max_episode_steps == scenario.max_episode_steps


@pytest.mark.parametrize("spec", SPECS, ids=[s.id for s in SPECS])
def test_check_env(spec):
    env = gymnasium.make(spec.id, render_mode="rgb_array")
    check_env(env.unwrapped)  # render checks on: every declared render mode is made and rendered
    env.close()


@pytest.mark.parametrize("spec", SPECS, ids=[s.id for s in SPECS])
def test_determinism(spec):
    check_determinism(spec.id, steps=1000, seed=0)
