"""Multi-robot PettingZoo envs: a team with local LTL tasks (thesis Ch. 4.1).

Index
-----
TeamEnv                        the ParallelEnv of a :class:`~ltl_envs.scenarios.team.TeamScenario` (:mod:`.team_env`)
aerial_ground_v0               the thesis's Sec. 4.2 case (5 aerial + 10 ground robots, unknown disk, knowledge transfer)
four_robots_v0                 the thesis's Sec. 4.1 case study (4 robots, 26 regions)
team_grid_v0                   n_robots on an n x n grid, random tasks with meetings (scaling)
two_agents_v0                  Example 4.1 (two agents with conflicting tasks)
NAMES                          the built-ins' module names
parallel_env(name, **kw)       ``import_module(name).parallel_env(**kw)``
env(name, **kw)                the AEC env: ``import_module(name).env(**kw)``
AutomatonShaping               per-agent potential-based shaping by automaton distance (:mod:`.shaping`)
TeamPotentialShaping           the base: F_a = γΦ_a(s′) − Φ_a(s) per agent, a PettingZoo parallel wrapper
check_parallel_determinism     same seed, same joint actions => same everything, every step (:mod:`.checks`)

Make them with PettingZoo's registry, ``pettingzoo.make("parallel", "ltl_envs/FourRobots-v0")``
(or ``"aec"``) after ``import ltl_envs`` (:mod:`.registration`). Each built-in module also has
PettingZoo 1.28's constructors, as its own env modules: ``raw_env`` (the unwrapped AEC env class),
``env()`` (``raw_env`` in the order-enforcing wrapper) and ``parallel_env`` (the parallel env, a
``TeamEnv``), made by :mod:`._builtin`.
"""

from __future__ import annotations

import importlib
from typing import Any

from ltl_envs.errors import UnknownNameError, did_you_mean

__all__ = ["NAMES", "parallel_env", "env", "TeamEnv", "check_parallel_determinism", "AutomatonShaping",
           "TeamPotentialShaping"]

NAMES: tuple[str, ...] = ("aerial_ground_v0", "four_robots_v0", "team_grid_v0", "two_agents_v0")


def _module(name: str):
    if name not in NAMES:
        raise UnknownNameError(f"no multi-robot env named {name!r}{did_you_mean(name, NAMES)} "
                               f"(one of {', '.join(NAMES)})")
    return importlib.import_module(f"ltl_envs.multiagent.{name}")


def parallel_env(name: str, **kwargs: Any):
    """The built-in ``name``'s parallel env (a PettingZoo ``ParallelEnv``)."""
    return _module(name).parallel_env(**kwargs)


def env(name: str, **kwargs: Any):
    """The built-in ``name``'s AEC env (its ``raw_env`` in PettingZoo's order-enforcing wrapper)."""
    return _module(name).env(**kwargs)


def __getattr__(name: str):
    if name == "TeamEnv":
        from ltl_envs.multiagent.team_env import TeamEnv

        return TeamEnv
    if name in ("AutomatonShaping", "TeamPotentialShaping"):
        from ltl_envs.multiagent import shaping

        return getattr(shaping, name)
    if name == "check_parallel_determinism":
        from ltl_envs.multiagent.checks import check_parallel_determinism

        return check_parallel_determinism
    raise AttributeError(f"module 'ltl_envs.multiagent' has no attribute {name!r}")
