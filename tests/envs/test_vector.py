"""LtlVectorEnv (issue 21) against Gymnasium's SyncVectorEnv of the single env, the independent
reference: every built-in id, autoreset modes, masks, seeding, spaces, hostile actions."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

from ltl_envs.envs.registration import env_ids
from ltl_envs.envs.vector import LtlVectorEnv
from ltl_envs.errors import InvalidActionError, ParameterError
from tests.envs.vector_reference import run_both

#: ids stepped by single-env kernels (the fallback), and why
FALLBACK = {"ltl_envs/SurveillanceUnknown-v0": "sensing",
            "ltl_envs/OfficeBlockedDoor-v0": "sensing"}


@pytest.mark.parametrize("env_id", env_ids())
def test_every_id_matches_separate_envs_through_autoresets(env_id):
    """4 envs × 500 steps, two seeds, 60-step episodes: everything equal to N separate envs."""
    counts = [run_both(env_id, 4, 250, seed, max_episode_steps=60) for seed in (0, 7)]
    assert sum(c["episodes"] for c in counts) >= 8 * 4  # autoresets happened in every env
    envs = gymnasium.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point")
    assert envs.unwrapped.batched == (env_id not in FALLBACK)
    assert envs.unwrapped.fallback_reason == FALLBACK.get(env_id)
    envs.close()


@pytest.mark.parametrize("env_id, kwargs", [
    ("ltl_envs/OfficeDeliver-v0", {"task": "[] !c1"}),
    ("ltl_envs/OfficeDeliver-v0", {"task": "<> c1", "dynamics": "unicycle", "labels": "center"}),
    ("ltl_envs/Surveillance-v0", {"task": "<> s5", "tracking": "breakpoint"}),
    ("ltl_envs/Surveillance-v0", {"task": "[] !s5", "tracking": "subset"}),
])
def test_violations_and_successes_match(env_id, kwargs):
    counts = run_both(env_id, 4, 300, 1, max_episode_steps=100, **kwargs)
    assert counts["violation"] + counts["satisfied"] >= 1, counts
    test_violations_and_successes_match.seen.update(k for k in ("violation", "satisfied") if counts[k])


test_violations_and_successes_match.seen = set()


def test_both_kinds_of_termination_occurred():
    if len(test_violations_and_successes_match.seen) < 2:  # run standalone: do the two that show them
        for env_id, kwargs in [("ltl_envs/OfficeDeliver-v0", {"task": "[] !c1"}),
                               ("ltl_envs/OfficeDeliver-v0", {"task": "<> c1"})]:
            c = run_both(env_id, 4, 300, 1, max_episode_steps=100, **kwargs)
            test_violations_and_successes_match.seen.update(k for k in ("violation", "satisfied") if c[k])
    assert test_violations_and_successes_match.seen == {"violation", "satisfied"}


@pytest.mark.parametrize("mode", ["NextStep", "SameStep", "Disabled"])
@pytest.mark.parametrize("env_id", ["ltl_envs/OfficeDeliver-v0", "ltl_envs/PickDrop-v0"])
def test_autoreset_modes(env_id, mode):
    counts = run_both(env_id, 3, 150, 2, mode=mode, max_episode_steps=40, task=None if "Pick" in env_id else "[] !c1")
    assert counts["episodes"] >= 9


def test_info_masks_and_episode_task_at_ends():
    envs = gymnasium.make_vec("ltl_envs/OfficeDeliver-v0", num_envs=3, vectorization_mode="vector_entry_point",
                              max_episode_steps=5)
    envs.reset(seed=0)
    zero = np.zeros((3, 2), np.float32)
    for t in range(1, 6):
        _, reward, terminated, truncated, info = envs.step(zero)
        assert info["_violation"].all() and info["accepting_visits"].dtype.kind == "i"
        assert ("episode_task" in info) == (t == 5)
    assert truncated.all() and not terminated.any()
    assert info["_episode_task"].all() and [d["steps"] for d in info["episode_task"]] == [5, 5, 5]
    assert info["is_success"].tolist() == [False] * 3
    # NextStep: the next step resets, ignoring the action, with reward 0
    obs, reward, terminated, truncated, info = envs.step(np.full((3, 2), 0.5, np.float32))
    assert reward.tolist() == [0.0] * 3 and not (terminated | truncated).any() and "episode_task" not in info
    envs.close()


def test_seeds_follow_gymnasium_rule():
    """reset(seed=s): env i starts as a single env reset with seed s + i; the same seed repeats."""
    envs = gymnasium.make_vec("ltl_envs/Surveillance-v0", num_envs=4, vectorization_mode="vector_entry_point")
    obs, _ = envs.reset(seed=11)
    single = gymnasium.make("ltl_envs/Surveillance-v0")
    for i in range(4):
        assert single.reset(seed=11 + i)[0]["state"].tolist() == obs["state"][i].tolist()
    again, _ = envs.reset(seed=11)
    assert again["state"].tolist() == obs["state"].tolist()
    listed, _ = envs.reset(seed=[11, 12, 13, 14])
    assert listed["state"].tolist() == obs["state"].tolist()
    with pytest.raises(ParameterError, match="list of 4 seeds"):
        envs.reset(seed=[1, 2])
    envs.close()
    single.close()


def test_spaces_are_the_single_envs_batched():
    envs = gymnasium.make_vec("ltl_envs/OfficeDeliver-v0", num_envs=5, vectorization_mode="vector_entry_point")
    single = gymnasium.make("ltl_envs/OfficeDeliver-v0")
    assert envs.single_observation_space == single.observation_space
    assert envs.single_action_space == single.action_space
    assert envs.observation_space == gymnasium.vector.utils.batch_space(single.observation_space, 5)
    obs, _ = envs.reset(seed=0)
    assert envs.observation_space.contains(obs)
    for key, space in envs.single_observation_space.spaces.items():
        assert obs[key].dtype == space.dtype and obs[key].shape == (5, *space.shape)
    assert isinstance(envs.unwrapped, LtlVectorEnv) and envs.unwrapped.sim is not None
    envs.close()
    assert envs.unwrapped.sim is None  # close() frees the spaces
    single.close()


@pytest.mark.parametrize("env_id", ["ltl_envs/OfficeDeliver-v0", "ltl_envs/PickDrop-v0"])
@pytest.mark.parametrize("bad", [np.zeros((2, 2)), np.zeros(3), "left", np.array([[0, 0], [np.nan, 0], [0, 0]]),
                                 np.array([[0, 0], [0, 0], [np.inf, 0]]), np.array([["a", "b"]] * 3)],
                         ids=["shape22", "shape3", "str", "nan", "inf", "strings"])
def test_bad_actions_are_refused_and_the_env_goes_on(env_id, bad):
    envs = gymnasium.make_vec(env_id, num_envs=3, vectorization_mode="vector_entry_point")
    envs.reset(seed=0)
    if "Pick" in env_id:
        bad = {"move": bad, "action": np.zeros(3, dtype=np.int64)}
    with pytest.raises((InvalidActionError, ValueError, TypeError) if "Pick" in env_id else InvalidActionError):
        envs.step(bad)
    envs.step(envs.action_space.sample())
    envs.close()


def test_batched_nan_names_the_env_and_changes_nothing():
    kwargs = dict(num_envs=3, vectorization_mode="vector_entry_point")
    a = gymnasium.make_vec("ltl_envs/OfficeDeliver-v0", **kwargs)
    b = gymnasium.make_vec("ltl_envs/OfficeDeliver-v0", **kwargs)
    a.reset(seed=3)
    b.reset(seed=3)
    with pytest.raises(InvalidActionError, match="env 1 must be finite"):
        a.step(np.array([[0.1, 0.0], [np.nan, 0.0], [0.0, 0.0]]))
    move = np.full((3, 2), 0.3)
    assert a.step(move)[0]["state"].tolist() == b.step(move)[0]["state"].tolist()


def test_bad_constructor_arguments():
    with pytest.raises(ParameterError, match="num_envs"):
        LtlVectorEnv(0)
    with pytest.raises(ParameterError, match="autoreset_mode"):
        LtlVectorEnv(2, autoreset_mode="Later")
    with pytest.raises(ParameterError, match="max_episode_steps"):
        LtlVectorEnv(2, max_episode_steps=0)


def test_render_draws_env_0():
    envs = gymnasium.make_vec("ltl_envs/Grid-v0", num_envs=2, vectorization_mode="vector_entry_point",
                              render_mode="rgb_array")
    envs.reset(seed=0)
    frame = envs.render()
    assert frame.ndim == 3 and frame.shape[2] == 3
    envs.close()


def test_membership_update_many_is_update():
    """The batched footprint rule equals the single env's scalar one on random walks (polygons too)."""
    from ltl_envs.scenarios import load_scenario, random_partition
    from ltl_envs.world.membership import RegionMembership

    rng = np.random.default_rng(0)
    for sc in (load_scenario("OfficeDeliver"), random_partition(8, seed=1), load_scenario("Surveillance")):
        m = RegionMembership(sc.workspace, [0.2])
        x0, y0, x1, y1 = sc.workspace.bounds
        pts = rng.uniform([x0, y0], [x1, y1], (64, 2))
        scalar = [m.reset([p])[0] for p in pts]
        many = m.reset_many(pts)
        assert many.tolist() == scalar
        for _ in range(60):
            pts = np.clip(pts + rng.normal(0, 0.15, pts.shape), [x0, y0], [x1, y1])
            expected = []
            for p, k in zip(pts, scalar):
                m.current = [k]
                expected.append(m.update([p])[0])
            many = m.update_many(pts, many)
            assert many.tolist() == expected
            scalar = expected


@pytest.mark.parametrize("kwargs, reason", [
    ({"tracking": "ldba"}, "tracking='ldba'"),
    ({"observe_belief": True}, "sensing"),
], ids=["ldba", "belief"])
def test_fallback_configurations_match_too(kwargs, reason):
    counts = run_both("ltl_envs/Grid-v0", 3, 120, 4, max_episode_steps=40, **kwargs)
    assert counts["episodes"] >= 6
    envs = gymnasium.make_vec("ltl_envs/Grid-v0", num_envs=2, vectorization_mode="vector_entry_point", **kwargs)
    assert not envs.unwrapped.batched and envs.unwrapped.fallback_reason == reason
    envs.close()


def test_batched_reset_refuses_unknown_options():
    """The single env's options (``task``; tests/envs/test_vector_tasks.py) and ``reset_mask``, nothing else."""
    envs = gymnasium.make_vec("ltl_envs/Grid-v0", num_envs=2, vectorization_mode="vector_entry_point")
    with pytest.raises(ParameterError, match="unknown key.*'reset_mask'"):
        envs.reset(seed=0, options={"mask": np.ones(2, dtype=bool)})
    envs.close()


def test_small_shards_and_threads_change_nothing():
    counts = run_both("ltl_envs/OfficeDeliver-v0", 6, 150, 7, max_episode_steps=50, task="[] !c1",
                      vec_kwargs={"shard_size": 2, "threads": 2})
    assert counts["episodes"] >= 12
