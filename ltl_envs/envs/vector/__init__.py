"""Vector environments: many envs stepped in one call (issue 21).

Index
-----
SB3VecEnv          a stable-baselines3 ``VecEnv`` over any Gymnasium vector env (:mod:`.sb3`; the ``rl`` extra)
EpisodeTaskObject  ``info["episode_task"]`` kept whole per env by Gymnasium's Sync/AsyncVectorEnv (:mod:`.sync`)

Everything is imported lazily: ``import ltl_envs.envs.vector`` imports neither stable-baselines3 nor torch.
"""

from __future__ import annotations

import importlib

__all__ = ["SB3VecEnv", "EpisodeTaskObject"]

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
