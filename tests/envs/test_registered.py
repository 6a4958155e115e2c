"""Every registered ``ltl_envs/`` id: Gymnasium's check_env, our determinism check, time limits
that follow the loaded scenario, seeded starts, and ``register_scenario``."""

from __future__ import annotations

import math

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import ltl_envs
from ltl_envs.envs.checks import check_determinism
from ltl_envs.envs.registration import BUILTIN_ENVS, ENTRY_POINT, GENERATOR_ENVS, VECTOR_ENTRY_POINT, env_ids
from ltl_envs.errors import ParameterError, ScenarioError
from ltl_envs.scenarios import builtin_names, grid_scenario, load_scenario, random_partition, zones_scenario

SPECS = [gymnasium.spec(i) for i in env_ids()]
OFFICE = """\
extends = "OfficeDeliver"
name = "Longer"
max_episode_steps = 3210
"""


@pytest.fixture
def registered():
    """Ids registered by a test, removed afterwards (the registry is global)."""
    ids: list[str] = []
    yield ids
    for i in ids:
        gymnasium.registry.pop(i, None)


def test_every_builtin_scenario_and_generator_is_registered():
    registered = {i for i in gymnasium.registry if i.startswith("ltl_envs/")}
    assert registered >= set(env_ids())
    assert set(builtin_names()) == set(BUILTIN_ENVS)
    assert set(env_ids()) == {f"ltl_envs/{n}-v0" for n in [*builtin_names(), "Grid", "RandomPartition", "Zones",
                                                           "Scenario"]}
    for spec in SPECS:
        assert spec.entry_point == ENTRY_POINT  # a string: importing ltl_envs stays light
        assert spec.vector_entry_point == VECTOR_ENTRY_POINT and spec.additional_wrappers == ()


def _wrapper_names(env) -> list[str]:
    """The wrapper stack of ``env``, outermost first."""
    names = []
    while isinstance(env, gymnasium.Wrapper):
        names.append(type(env).__name__)
        env = env.env
    return names


def _expected_scenario(spec):
    kwargs = dict(spec.kwargs)
    if spec.id == "ltl_envs/Grid-v0":
        return grid_scenario(**kwargs["scenario_kwargs"])
    if spec.id == "ltl_envs/RandomPartition-v0":
        return random_partition(**kwargs["scenario_kwargs"])
    if spec.id == "ltl_envs/Zones-v0":
        return zones_scenario()
    return load_scenario(kwargs.get("scenario", "OfficeDeliver"))


@pytest.mark.parametrize("spec", SPECS, ids=[s.id for s in SPECS])
def test_time_limit_is_the_scenarios(spec):
    expected = _expected_scenario(spec).max_episode_steps
    env = gymnasium.make(spec.id)
    try:
        assert env.spec.max_episode_steps == expected
        # the limit is the env's own (no additional wrappers, so make_vec's vector_entry_point works)
        assert _wrapper_names(env) == ["OrderEnforcing", "PassiveEnvChecker"]
        assert env.unwrapped.max_episode_steps == expected
    finally:
        env.close()


def test_time_limit_follows_another_scenario_and_grid_size(tmp_path):
    assert load_scenario("OfficePatrol").max_episode_steps == 3000
    env = gymnasium.make("ltl_envs/OfficeDeliver-v0", scenario="OfficePatrol")
    assert env.spec.max_episode_steps == 3000  # not OfficeDeliver's 1500
    big = grid_scenario(12)
    assert big.max_episode_steps == 1440
    assert gymnasium.make("ltl_envs/Grid-v0", scenario_kwargs={"n": 12}).spec.max_episode_steps == 1440
    path = tmp_path / "longer.toml"
    path.write_text(OFFICE)
    env = gymnasium.make("ltl_envs/Scenario-v0", scenario=str(path))
    assert env.spec.max_episode_steps == 3210
    # the limit truncates at exactly that step
    env.reset(seed=0)
    zero = np.zeros(2, np.float32)
    for t in range(1, 3211):
        _, _, terminated, truncated, _ = env.step(zero)
        assert not terminated and truncated == (t == 3210)
    # a caller's max_episode_steps wins, and a spec remakes the same env
    env = gymnasium.make("ltl_envs/Scenario-v0", scenario=str(path), max_episode_steps=7)
    assert env.spec.max_episode_steps == 7
    again = gymnasium.make(env.spec)
    assert again.spec.max_episode_steps == 7 and again.unwrapped.scenario.name == "Longer"
    assert _wrapper_names(again) == _wrapper_names(env)
    assert _wrapper_names(again) == ["TimeLimit", "OrderEnforcing", "PassiveEnvChecker"]
    assert again.unwrapped.max_episode_steps == env.unwrapped.max_episode_steps == 7  # the env truncates there too


@pytest.mark.parametrize("max_episode_steps", [None, 9])
def test_truncated_episodes_end_with_the_task_score(tmp_path, max_episode_steps):
    """The env truncates at the limit in force, whichever sets it (the scenario's or the caller's),
    so the truncating step carries info["episode_task"]; a rebuilt spec does too."""
    path = tmp_path / "short.toml"
    path.write_text(OFFICE.replace("3210", "6"))
    kwargs = {} if max_episode_steps is None else {"max_episode_steps": max_episode_steps}
    limit = max_episode_steps or 6
    env = gymnasium.make("ltl_envs/Scenario-v0", scenario=str(path), **kwargs)
    zero = np.zeros(2, np.float32)
    for e in (env, gymnasium.make(env.spec)):
        e.reset(seed=0)
        for t in range(1, limit + 1):
            _, _, terminated, truncated, info = e.step(zero)
            assert not terminated and truncated == (t == limit)
            assert ("episode_task" in info) == (t == limit)
        assert info["episode_task"]["steps"] == limit
        assert info["is_success"] is False and info["episode_task"]["first_accept_step"] is None
        e.close()


@pytest.mark.parametrize("spec", SPECS, ids=[s.id for s in SPECS])
def test_check_env(spec):
    env = gymnasium.make(spec.id, render_mode="rgb_array")
    check_env(env.unwrapped)  # render checks on: every declared render mode is made and rendered
    env.close()


@pytest.mark.parametrize("spec", SPECS, ids=[s.id for s in SPECS])
def test_determinism(spec):
    check_determinism(spec.id, steps=1000, seed=0)


@pytest.mark.parametrize("spec", SPECS, ids=[s.id for s in SPECS])
def test_seeds_vary_the_start(spec):
    """Every id whose start names a region: reset(seed=k) gives a different pose for each k, each
    one free and inside the start region; the same k gives the same pose."""
    sc = _expected_scenario(spec)
    if spec.id == "ltl_envs/Zones-v0":  # a new layout per seed, its start in free space (tests/envs/test_zones.py)
        env = gymnasium.make(spec.id)
        poses = [tuple(env.reset(seed=k)[0]["state"].tolist()) for k in range(8)]
        assert len(set(poses)) == 8 and tuple(env.reset(seed=3)[0]["state"].tolist()) == poses[3]
        return
    assert sc.random_start  # every built-in and generated scenario starts in a region
    env = gymnasium.make(spec.id)
    region = sc.starts[0].regions
    shape = sc.workspace.regions[sc.workspace.region_names.index(region[0])].shape
    r = sc.robot.radius
    poses = []
    for k in range(8):
        x, y, h = (float(v) for v in env.reset(seed=k)[0]["state"])
        poses.append((x, y, h))
        xmin, ymin, xmax, ymax = shape.bounds
        assert xmin + r - 1e-5 <= x <= xmax - r + 1e-5 and ymin + r - 1e-5 <= y <= ymax - r + 1e-5
        assert sc.workspace.clearance(x, y) >= r - 1e-5
        assert -math.pi <= h <= math.pi
    assert len({(round(x, 4), round(y, 4)) for x, y, _ in poses}) == 8
    assert len({round(h, 4) for *_, h in poses}) == 8  # no heading given: sampled too
    assert tuple(float(v) for v in env.reset(seed=3)[0]["state"]) == poses[3]
    env.close()


def test_generators_by_name_through_the_generic_id():
    a = gymnasium.make("ltl_envs/Scenario-v0", scenario="random_partition",
                       scenario_kwargs={"n_regions": 6, "seed": 2}).unwrapped.scenario
    b = random_partition(6, seed=2)
    assert a.name == b.name == "RandomPartition6"
    assert [r.shape for r in a.workspace.regions] == [r.shape for r in b.workspace.regions]
    g = gymnasium.make("ltl_envs/Scenario-v0", scenario="grid", scenario_kwargs={"n": 5}).unwrapped.scenario
    assert g.name == "Grid5x5" and len(g.workspace.regions) == 25
    assert GENERATOR_ENVS["RandomPartition"][0] == "random_partition"
    with pytest.raises(ParameterError, match=r"\['nn'\] are not arguments of generator 'grid'.*n, seed"):
        gymnasium.make("ltl_envs/Grid-v0", scenario_kwargs={"nn": 3})


def test_register_scenario_from_a_path(tmp_path, registered):
    path = tmp_path / "longer.toml"
    path.write_text(OFFICE)
    env_id = ltl_envs.register_scenario("H4Longer", path, task="<>r2")
    registered.append(env_id)
    assert env_id == "ltl_envs/H4Longer-v0"
    env = gymnasium.make(env_id)
    assert env.unwrapped.scenario.name == "Longer" and env.spec.max_episode_steps == 3210
    assert env.unwrapped.scenario.task.formula == "<>r2"
    with pytest.raises(ScenarioError, match=r"ltl_envs/H4Longer-v0 is already registered .*choose another name"):
        ltl_envs.register_scenario("H4Longer", path)
    with pytest.raises(ScenarioError, match="OfficeDeliver-v0 is already registered"):
        ltl_envs.register_scenario("OfficeDeliver", path)


def test_register_scenario_object_and_factory(registered):
    sc = load_scenario("Surveillance")
    registered.append(ltl_envs.register_scenario("H4Obj", sc, max_episode_steps=77))
    env = gymnasium.make("ltl_envs/H4Obj-v0")
    assert env.unwrapped.scenario.name == "Surveillance" and env.spec.max_episode_steps == 77

    def small(k: int = 2):
        return grid_scenario(k, n_labels=1)

    registered.append(ltl_envs.register_scenario("H4Factory", small))
    env = gymnasium.make("ltl_envs/H4Factory-v0", scenario_kwargs={"k": 3})
    assert env.unwrapped.scenario.name == "Grid3x3"
    assert env.spec.max_episode_steps == grid_scenario(3, n_labels=1).max_episode_steps
    check_determinism("ltl_envs/H4Factory-v0", steps=50, seed=1)


@pytest.mark.parametrize("name, source, error, match", [
    ("bad name", "x.toml", ScenarioError, "not a valid scenario id name"),
    ("H4X", 42, ParameterError, "source must be a .toml/.json path, a Scenario or a factory"),
    ("H4Y", "OfficeDeliver", ParameterError, "is not a .toml or .json path"),
    ("H4Z", "no/such/file.toml", ScenarioError, "no such scenario file"),
])
def test_register_scenario_rejects(name, source, error, match):
    with pytest.raises(error, match=match):
        ltl_envs.register_scenario(name, source)
    assert f"ltl_envs/{name}-v0" not in gymnasium.registry
