"""Vector envs: N single-robot LTL envs stepped as one (issue 21).

- :class:`LtlVectorEnv` — the ids' ``vector_entry_point``: ``gymnasium.make_vec("ltl_envs/X-v0",
  num_envs=N, vectorization_mode="vector_entry_point")`` (:mod:`.vector_env`);
- :class:`~ltl_envs.envs.vector.verdicts.VerdictTable` — the task tracker of N envs as integer tables;
- ``SB3VecEnv`` — a Stable-Baselines3 ``VecEnv`` over a vector env (:mod:`.sb3`; imported on
  first use, so importing this package never imports stable_baselines3).
"""

from __future__ import annotations

from typing import Any

from ltl_envs.envs.vector.vector_env import LtlVectorEnv
from ltl_envs.envs.vector.verdicts import VerdictTable

__all__ = ["LtlVectorEnv", "VerdictTable", "SB3VecEnv"]


def __getattr__(name: str) -> Any:
    if name == "SB3VecEnv":
        from ltl_envs.envs.vector.sb3 import SB3VecEnv

        return SB3VecEnv
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
