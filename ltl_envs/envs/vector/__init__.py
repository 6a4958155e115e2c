"""Vector envs: N single-robot LTL envs stepped as one (issue 21).

Index
-----
LtlVectorEnv       the ids' ``vector_entry_point``: ``gymnasium.make_vec("ltl_envs/X-v0", num_envs=N,
                   vectorization_mode="vector_entry_point")`` (:mod:`.vector_env`)
VerdictTable       the task tracker of N envs as integer tables (:mod:`.verdicts`)
SB3VecEnv          a stable-baselines3 ``VecEnv`` over any Gymnasium vector env (:mod:`.sb3`; the ``rl`` extra)
EpisodeTaskObject  ``info["episode_task"]`` kept whole per env by Gymnasium's Sync/AsyncVectorEnv (:mod:`.sync`)

``SB3VecEnv`` and ``EpisodeTaskObject`` are imported on first use: ``import ltl_envs.envs.vector``
imports neither stable-baselines3 nor torch.
"""

from __future__ import annotations

import importlib

from ltl_envs.envs.vector.vector_env import LtlVectorEnv
from ltl_envs.envs.vector.verdicts import VerdictTable

__all__ = ["LtlVectorEnv", "VerdictTable", "SB3VecEnv", "EpisodeTaskObject"]

_LAZY = {
    "SB3VecEnv": ".sb3",
    "EpisodeTaskObject": ".sync",
}


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'ltl_envs.envs.vector' has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
