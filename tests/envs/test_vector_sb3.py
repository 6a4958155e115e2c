"""``SB3VecEnv`` (issue 21, deliverable 5) against SB3's own ``DummyVecEnv`` of the single env, the reference.

Same seeds and actions must give the same observations, rewards, dones, ``terminal_observation``,
``TimeLimit.truncated``, ``is_success`` and ``episode_task`` — with the vector env in SameStep and in
NextStep autoreset — and PPO must run 2 iterations on it, over a SyncVectorEnv of ``LtlEnv`` and
over ``make_vec`` with the id's ``vector_entry_point`` when it has one (else sync, said in the id).
"""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.env_checker import _check_obs
from stable_baselines3.common.vec_env import DummyVecEnv, VecCheckNan, VecMonitor

import ltl_envs  # noqa: F401  (registers the ids)
from ltl_envs.envs.vector import EpisodeTaskObject, SB3VecEnv
from ltl_envs.errors import ParameterError

GRID = "ltl_envs/Grid-v0"
MODES = [AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP, AutoresetMode.DISABLED]
#: per-env actions of the scripted runs: straight into c1_0 (an end at step 6), slower and
#: diagonally (an end near the time limit, or by it), into the wall (truncation only)
SCRIPT = np.array([[1.0, 0.0], [0.5, 0.2], [-1.0, 0.0]], dtype=np.float32)


def _sync(mode, n, info_keys=("episode_task", "is_success"), **kwargs) -> SB3VecEnv:
    return SB3VecEnv(gymnasium.make_vec(GRID, num_envs=n, vectorization_mode="sync", wrappers=[EpisodeTaskObject],
                                        vector_kwargs={"autoreset_mode": mode}, **kwargs), info_keys=info_keys)


def _dummy(n, **kwargs) -> DummyVecEnv:
    return DummyVecEnv([lambda: gymnasium.make(GRID, **kwargs) for _ in range(n)])


def _equal(a, b) -> bool:
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    return np.array_equal(np.asarray(a), np.asarray(b))


def _actions(steps: int, n: int, seed: int) -> np.ndarray:
    """The script, with a seeded random action in every 4th step (so episodes after resets differ)."""
    rng = np.random.default_rng(seed)
    acts = np.repeat(SCRIPT[None, :n], steps, axis=0)
    noisy = rng.uniform(-1, 1, size=acts.shape).astype(np.float32)
    acts[::4] = noisy[::4]
    return acts


@pytest.mark.parametrize("task", ["G !c1_0", "F c1_0"], ids=["violation", "success"])
@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
def test_steps_exactly_as_dummy_vec_env_through_episode_ends(mode, task):
    kw = {"task": task, "max_episode_steps": 12}
    ours, ref = _sync(mode, 3, **kw), _dummy(3, **kw)
    assert ours.seed(7) == ref.seed(7) == [7, 8, 9]
    assert _equal(ours.reset(), ref.reset())
    ends = {"terminated": 0, "truncated": 0, "terminated_success": 0}
    for step, a in enumerate(_actions(60, 3, seed=1)):
        obs, rew, done, infos = ours.step(a)
        r_obs, r_rew, r_done, r_infos = ref.step(a)
        assert _equal(obs, r_obs), step  # at an end: the next episode's reset observation, in both
        assert np.array_equal(rew, r_rew) and np.array_equal(done, r_done) and rew.dtype == np.float32
        for i in np.flatnonzero(done):
            mine, theirs = infos[i], r_infos[i]
            assert _equal(mine["terminal_observation"], theirs["terminal_observation"]), (step, i)
            _check_obs(mine["terminal_observation"], ours.observation_space, "step")
            assert mine["TimeLimit.truncated"] == theirs["TimeLimit.truncated"]
            assert mine["is_success"] == theirs["is_success"] and mine["episode_task"] == theirs["episode_task"]
            assert type(mine["is_success"]) is bool
            ends["truncated" if mine["TimeLimit.truncated"] else "terminated"] += 1
            ends["terminated_success"] += mine["is_success"] and not mine["TimeLimit.truncated"]
        for i in np.flatnonzero(~done):
            assert infos[i] == {}  # nothing per env but what SB3 reads
            with pytest.raises(TypeError, match="shared empty info"):
                infos[i]["x"] = 1  # one dict shared by the envs without news: writes are refused
            assert dict(infos[i]) == {} and infos[i].copy() == {}
    assert ends["terminated"] >= 3 and ends["truncated"] >= 3, ends  # both kinds of end were checked
    # terminations are by violation under G !c1_0, by success under F c1_0
    assert ends["terminated_success"] == (ends["terminated"] if task == "F c1_0" else 0), ends
    ours.close()
    ref.close()


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
def test_info_keys_of_every_step_are_the_single_envs(mode):
    """``info_keys`` present at every step reach every env's dict; at an end, the ending step's."""
    keys = ("accepting", "violation", "label")
    kw = {"task": "G !c1_0", "max_episode_steps": 9}
    ours, ref = _sync(mode, 3, info_keys=keys, **kw), _dummy(3, **kw)
    ours.seed(2)
    ref.seed(2)
    ours.reset()
    ref.reset()
    ends = 0
    for a in _actions(30, 3, seed=4):
        _, _, done, infos = ours.step(a)
        _, _, _, r_infos = ref.step(a)
        ends += done.sum()
        for i in range(3):
            assert set(infos[i]) - {"terminal_observation", "TimeLimit.truncated"} == set(keys)
            assert all(np.array_equal(infos[i][k], r_infos[i][k]) for k in keys), (i, infos[i], r_infos[i])
    assert ends >= 6
    ours.close()
    ref.close()


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
def test_terminal_observation_is_the_single_envs_final_obs(mode):
    """Env 0 enters c1_0 at step 6 under ``G !c1_0``: its terminal observation is the single env's
    final observation, and the returned one is its reset observation (the single env's reset after it)."""
    venv = _sync(mode, 2, task="G !c1_0")
    single = gymnasium.make(GRID, task="G !c1_0")
    venv.seed(0)  # env 0 starts at (0.64, 0.27) in c0_0
    first = venv.reset()
    s_obs, _ = single.reset(seed=0)
    assert _equal({k: v[0] for k, v in first.items()}, s_obs)
    for t in range(1, 20):
        obs, _, done, infos = venv.step(SCRIPT[:2])
        s_obs, _, terminated, truncated, s_info = single.step(SCRIPT[0])
        assert bool(done[0]) == (terminated or truncated)
        if done[0]:
            break
        assert _equal({k: v[0] for k, v in obs.items()}, s_obs)
    assert t == 6 and terminated and s_info["violation"]
    assert _equal(infos[0]["terminal_observation"], s_obs)
    assert infos[0]["TimeLimit.truncated"] is False and infos[0]["is_success"] is False
    reset_obs, _ = single.reset()  # the single env's next episode, from its own generator
    assert _equal({k: v[0] for k, v in obs.items()}, reset_obs)
    assert not done[1] and "terminal_observation" not in infos[1]
    venv.close()


def test_sb3_wrappers_monitor_check_nan_and_wrapper_queries():
    venv = VecCheckNan(VecMonitor(_sync(AutoresetMode.SAME_STEP, 2, max_episode_steps=5)), raise_exception=True)
    venv.seed(0)
    venv.reset()
    episodes = []
    for _ in range(10):
        _, _, done, infos = venv.step(np.zeros((2, 2), dtype=np.float32))
        episodes += [infos[i]["episode"] for i in np.flatnonzero(done)]
    assert [e["l"] for e in episodes] == [5, 5, 5, 5]  # VecMonitor read the ends
    inner = venv.unwrapped
    assert inner.env_is_wrapped(gymnasium.wrappers.OrderEnforcing) == [True, True]  # gymnasium.make adds it
    assert inner.env_is_wrapped(gymnasium.wrappers.RecordEpisodeStatistics) == [False, False]
    assert inner.get_attr("render_mode") == [None, None]
    assert len(inner.get_attr("scenario", indices=[1])) == 1
    inner.set_attr("marker", 5, indices=[1])
    assert inner.get_attr("marker", indices=[1]) == [5] and not inner.has_attr("marker")  # env 0 has none
    assert inner.env_method("get_wrapper_attr", "marker", indices=[1]) == [5]
    assert inner.env_method("get_wrapper_attr", "dt") == [0.1, 0.1]
    venv.close()


def test_a_batched_env_without_per_env_access_and_one_that_ignores_reset_mask():
    """Gymnasium's own batched CartPoleVectorEnv (NextStep autoreset) has no get_attr/call and ignores
    ``reset_mask``: SB3VecEnv says so rather than reset envs that had not ended."""
    venv = SB3VecEnv(gymnasium.make_vec("CartPole-v1", num_envs=3, vectorization_mode="vector_entry_point"))
    assert venv.autoreset_mode is AutoresetMode.NEXT_STEP
    assert venv.env_is_wrapped(gymnasium.wrappers.TimeLimit) == [False] * 3  # one kernel: no per-env wrappers
    assert venv.get_attr("render_mode") == [None] * 3
    with pytest.raises(AttributeError, match="no per-env attributes"):
        venv.get_attr("gravity")
    with pytest.raises(ParameterError, match="no per-env methods"):
        venv.env_method("render")
    venv.seed(0)
    venv.reset()
    with pytest.raises(ParameterError, match="ignored reset"):
        for _ in range(200):  # a random CartPole episode ends within ~30 steps
            venv.step(np.ones(3, dtype=np.int64))


def test_seed_and_options_follow_sb3():
    a, b = _sync(AutoresetMode.SAME_STEP, 2), _sync(AutoresetMode.SAME_STEP, 2)
    a.seed(11)
    b.seed(11)
    assert _equal(a.reset(), b.reset())
    assert a._seeds == [None, None]  # seeds are used once, as SB3's own VecEnvs do
    assert _equal(a.reset(), b.reset())  # unseeded resets continue each env's generator, alike
    a.set_options([{"x": 1}, {"x": 2}])
    with pytest.raises(ParameterError, match="same options"):
        a.reset()
    with pytest.raises(ParameterError, match="gymnasium.vector.VectorEnv"):
        SB3VecEnv(gymnasium.make(GRID))
    a.close()
    b.close()


def _vector_mode(env_id: str) -> str:
    return "vector_entry_point" if gymnasium.spec(env_id).vector_entry_point else "sync"


@pytest.mark.parametrize("how", ["sync", f"make_vec-{_vector_mode(GRID)}"])
def test_ppo_runs_two_iterations(how):
    """PPO (2 iterations of n_steps=16 over 4 envs) on SB3VecEnv; the second case is the id's
    vector_entry_point (the batched LtlVectorEnv) when registered, else sync (as the test id says)."""
    from stable_baselines3 import PPO

    if how == "sync":
        venv = _sync(AutoresetMode.SAME_STEP, 4, max_episode_steps=20)
    else:
        mode = how.split("-", 1)[1]
        extra = {"wrappers": [EpisodeTaskObject]} if mode == "sync" else {}
        venv = SB3VecEnv(gymnasium.make_vec(GRID, num_envs=4, vectorization_mode=mode, max_episode_steps=20, **extra))
    model = PPO("MultiInputPolicy", venv, n_steps=16, batch_size=32, n_epochs=1, seed=0, device="cpu", verbose=0)
    model.learn(total_timesteps=128)
    assert model.num_timesteps == 128 and model._n_updates == 2
    assert len(model.ep_success_buffer) >= 4  # is_success reached SB3 at the episode ends (20-step limit)
    venv.close()


@pytest.mark.parametrize("mode", MODES[:2], ids=lambda m: m.value)
def test_ppo_learns_the_same_weights_as_over_dummy_vec_env(mode):
    """2 PPO iterations with episodes truncated (bootstrapped from terminal_observation) and
    terminated inside the rollout: the same weights, to the bit, as over SB3's DummyVecEnv."""
    import torch
    from stable_baselines3 import PPO

    kw = {"task": "G !c1_0", "max_episode_steps": 7}
    weights = []
    for venv in (_dummy(3, **kw), _sync(mode, 3, **kw)):
        venv.seed(5)
        model = PPO("MultiInputPolicy", venv, n_steps=16, batch_size=24, n_epochs=2, seed=0, device="cpu", verbose=0)
        model.learn(total_timesteps=96)
        weights.append(torch.cat([p.detach().flatten() for p in model.policy.parameters()]))
        venv.close()
    assert torch.equal(weights[0], weights[1])


def test_readme_vector_block_runs():
    import re
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
    section = re.search(r"^## Vector environments\n(.*?)(?=^## )", readme, re.S | re.M).group(1)
    ns: dict = {}
    for code in re.findall(r"```python\n(.*?)```", section, re.S):
        exec(compile(code, "README:Vector environments", "exec"), ns)  # noqa: S102
    assert ns["model"].num_timesteps == 256
