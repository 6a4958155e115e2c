"""The constructors every built-in module shares (PettingZoo's ``env`` / ``parallel_env`` / ``raw_env``)."""

from __future__ import annotations

import functools
from typing import Any, Callable

from pettingzoo.utils.conversions import parallel_to_aec

from ltl_envs.multiagent.team_env import TeamEnv

__all__ = ["make_builtin"]


def make_builtin(name: str, scenario: Callable[..., Any], max_cycles: int, scenario_keys: tuple[str, ...] = ()):
    """``(raw_env, parallel_env, env)`` of a built-in called ``name`` (e.g. ``"four_robots_v0"``).

    ``scenario(**kw)`` builds its TeamScenario from the keyword arguments named in
    ``scenario_keys``; the others go to :class:`TeamEnv`.
    """
    scenario = functools.lru_cache(maxsize=16)(scenario)  # TeamScenarios are immutable

    class raw_env(TeamEnv):
        metadata = dict(TeamEnv.metadata, name=name)

        def __init__(self, **kwargs: Any) -> None:
            skw = {k: kwargs.pop(k) for k in scenario_keys if k in kwargs}
            kwargs.setdefault("max_cycles", max_cycles)
            super().__init__(scenario(**skw), **kwargs)

    raw_env.__name__ = raw_env.__qualname__ = "raw_env"
    raw_env.__module__ = f"ltl_envs.multiagent.{name}"  # where the class is importable (pickle)

    def parallel_env(**kwargs: Any) -> TeamEnv:
        """The parallel env (PettingZoo ``ParallelEnv``)."""
        return raw_env(**kwargs)

    def env(**kwargs: Any):
        """The AEC env: ``parallel_to_aec(parallel_env(**kwargs))``."""
        return parallel_to_aec(parallel_env(**kwargs))

    return raw_env, parallel_env, env
