"""Step an LtlVectorEnv and Gymnasium's SyncVectorEnv of the single env side by side (the tests' reference)."""

from __future__ import annotations

import gymnasium
import numpy as np

import ltl_envs  # noqa: F401  (registers the ids)
from ltl_envs.envs.vector import EpisodeTaskObject


def _equal(a, b, path: str) -> None:
    if isinstance(a, dict):
        assert isinstance(b, dict), path
        for key in a:
            assert key in b, f"{path}.{key} missing from the reference"
            _equal(a[key], b[key], f"{path}.{key}")
        return
    if isinstance(a, np.ndarray) and a.dtype == object and any(isinstance(x, dict) for x in a.tolist()):
        assert isinstance(b, np.ndarray) and a.shape == b.shape, path
        # EpisodeTaskObject's cells; Gymnasium fills the envs that did not end with 0
        cells = [y.item() if isinstance(y, np.ndarray) else (y if isinstance(y, dict) else None) for y in b.tolist()]
        for j, (x, y) in enumerate(zip(a.tolist(), cells)):
            assert (x is None) == (y is None), (path, j)
            if x is not None:
                _equal(x, y, f"{path}[{j}]")
        return
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, (path, a.shape, b.shape)
    if a.dtype.kind == "f" and b.dtype.kind == "f":
        assert np.allclose(a, b, rtol=0, atol=1e-9), (path, np.abs(a - b).max())
    else:
        assert a.tolist() == b.tolist(), (path, a, b)


def run_both(env_id: str, num_envs: int, steps: int, seed: int, *, mode: str = "NextStep", vec_kwargs=None,
             reset_options=None, batched=None, actions=None, **kwargs):
    """Same seeds and actions into both; every step's outputs compared; returns counts of what happened.

    ``reset_options``: given to both first resets (e.g. ``{"task": ...}``); ``batched``: if not None,
    whether the vector env must run its batched kernel; ``actions``: ``actions(t, obs) -> batch of
    actions`` (``obs``: the last batched observation) instead of the action space's samples."""
    autoreset = gymnasium.vector.AutoresetMode(mode)
    # EpisodeTaskObject: Gymnasium's SyncVectorEnv cannot batch episode_task's int-or-None fields
    ref = gymnasium.make_vec(env_id, num_envs=num_envs, vectorization_mode="sync", wrappers=[EpisodeTaskObject],
                             vector_kwargs={"autoreset_mode": autoreset}, **kwargs)
    vec = gymnasium.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point",
                             autoreset_mode=autoreset, **(vec_kwargs or {}), **kwargs)
    assert vec.metadata["autoreset_mode"] == autoreset
    if batched is not None:
        assert vec.unwrapped.batched == batched, vec.unwrapped.fallback_reason
    assert vec.single_observation_space == ref.single_observation_space
    assert vec.single_action_space == ref.single_action_space
    counts = {"violation": 0, "satisfied": 0, "truncated": 0, "episodes": 0, "tasks": set(), "action_failed": 0,
              "held": np.zeros(vec.single_observation_space["label"].shape, dtype=bool)}
    try:
        obs_v, info_v = vec.reset(seed=seed, options=reset_options)
        obs_r, info_r = ref.reset(seed=seed, options=reset_options)
        assert set(obs_v) == set(obs_r), (sorted(obs_v), sorted(obs_r))
        _equal(obs_v, obs_r, "reset obs")
        _equal(info_v, info_r, "reset info")
        space = ref.action_space
        space.seed(seed)
        for t in range(steps):
            action = space.sample() if actions is None else actions(t, obs_v)
            out_v = vec.step(action)
            obs_v = out_v[0]
            out_r = ref.step(action)
            for name, a, b in zip(("obs", "reward", "terminated", "truncated", "info"), out_v, out_r):
                _equal(a, b, f"step {t} {name}")
            assert vec.observation_space.contains(out_v[0]), t
            _, _, term, trunc, info = out_v
            counts["tasks"].update(info["task"].tolist())
            counts["action_failed"] += int(np.sum(info["action_failed"]))
            counts["held"] |= out_v[0]["label"].astype(bool).any(axis=0)  # the propositions that held
            ended = term | trunc
            if mode == "Disabled" and ended.any():
                vec.reset(options={"reset_mask": ended.copy()})
                ref.reset(options={"reset_mask": ended.copy()})
            where = info.get("final_info", info) if mode == "SameStep" else info
            if ended.any():
                counts["episodes"] += int(ended.sum())
                counts["truncated"] += int((trunc & ~term).sum())
                task = where["episode_task"]
                m = where["_episode_task"]
                ends = [task[i] for i in np.flatnonzero(m)]
                counts["violation"] += sum(bool(d["violation"]) for d in ends)
                counts["satisfied"] += sum(bool(d["satisfied"]) for d in ends)
    finally:
        vec.close()
        ref.close()
    return counts
