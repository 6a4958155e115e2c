"""Gymnasium environments whose reward follows the task's Büchi automaton.

Index
-----
LtlEnv                     the single-agent env, ``gymnasium.make("ltl_envs/<Scenario>-v0")`` (:mod:`.ltl_env`)
LtlVectorEnv               N envs in one batched step, ``gymnasium.make_vec(id, N, vectorization_mode="vector_entry_point")`` (:mod:`.vector`)
Monitor, Verdict           run tracking of a trace through a Büchi automaton (:mod:`.monitor`)
LdbaTracker                ``tracking="ldba"``: the task's LDBA with agent-chosen ε-jumps (:mod:`.ldba_tracking`)
FlatActionWrapper          a flat ``Box`` action for Box-only learners (:mod:`.wrappers`)
DiscreteActionWrapper      a ``Discrete`` action: stop, n headings, each scenario action (:mod:`.wrappers`)
AutomatonShaping           potential-based shaping by automaton progress (:mod:`.shaping`)
TaskScore                  per-episode task score, ``info["episode_task"]`` (:mod:`.score`; ``ScoreArrays``: N at once)
TaskProgress, TaskRewards  one robot's verdicts -> reward, termination, observation parts, info (:mod:`.progress`)
check_determinism          same seed, same actions => same everything, every step (:mod:`.checks`)
env_ids()                  the registered ids (:mod:`.registration`)

Internal modules: :mod:`.tracker` (the tracker step), :mod:`.exactness` (the offline exactness
test), :mod:`.letters`, :mod:`.validation` (argument and action checks), :mod:`.rendering`
(``render()`` of both envs), :mod:`.sensing`, :mod:`.task_source` (per-episode tasks: the
sampler, the cache by formula, ``obs["task"]``), :mod:`.layout_source` (per-episode layouts,
``layouts=``), :mod:`.feasibility` (``feasible_only=``: an accepting lasso in abstraction × automaton),
:mod:`.lidar` (``obs["lidar"]``; ``ray_distances``: the rings of N robots at once, the vector env's).

Everything is imported lazily: ``import ltl_envs`` only runs :mod:`.registration` (plain data)
and :mod:`.rendering` (for the envs' ``metadata``).
"""

from __future__ import annotations

import importlib

__all__ = ["LtlEnv", "LtlVectorEnv", "Monitor", "Verdict", "LdbaTracker", "FlatActionWrapper", "DiscreteActionWrapper",
           "AutomatonShaping", "TaskScore", "TaskProgress", "TaskRewards", "check_determinism", "env_ids"]

_LAZY = {
    "LtlEnv": ".ltl_env",
    "LtlVectorEnv": ".vector",
    "Monitor": ".monitor",
    "Verdict": ".monitor",
    "LdbaTracker": ".ldba_tracking",
    "FlatActionWrapper": ".wrappers",
    "DiscreteActionWrapper": ".wrappers",
    "AutomatonShaping": ".shaping",
    "TaskScore": ".score",
    "TaskProgress": ".progress",
    "TaskRewards": ".progress",
    "check_determinism": ".checks",
    "env_ids": ".registration",
}


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'ltl_envs.envs' has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
