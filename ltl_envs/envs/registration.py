"""Registration of the built-in scenarios as Gymnasium ids ``ltl_envs/<Scenario>-v0``.

Plain data, as Gymnasium's own ``gymnasium/envs/__init__.py``: string entry points, so importing
``ltl_envs`` imports neither pymunk nor pygame, and the episode limits are in the table (a test
checks them against the scenario files) so nothing is loaded at import time.
"""

from __future__ import annotations

import gymnasium

__all__ = ["ENTRY_POINT", "BUILTIN_ENVS", "register_envs", "env_ids"]

ENTRY_POINT = "ltl_envs.envs.ltl_env:LtlEnv"
#: applied after TimeLimit, so truncated episodes end with info["episode_task"] (:mod:`.score`)
EPISODE_TASK_WRAPPER = gymnasium.envs.registration.WrapperSpec(
    "EpisodeTaskInfo", "ltl_envs.envs.score:EpisodeTaskInfo", {})

#: name -> (default LtlEnv kwargs, max_episode_steps = the scenario's ``max_episode_steps``)
BUILTIN_ENVS: dict[str, tuple[dict, int]] = {
    "OfficeDeliver": ({"scenario": "OfficeDeliver"}, 1500),
    "OfficeDeliverTwo": ({"scenario": "OfficeDeliverTwo"}, 2500),
    "OfficeDeliverAssigned": ({"scenario": "OfficeDeliverAssigned"}, 2500),
    "OfficePatrol": ({"scenario": "OfficePatrol"}, 3000),
    "OfficeInfeasible": ({"scenario": "OfficeInfeasible"}, 1500),
    "Surveillance": ({"scenario": "Surveillance"}, 3000),
    "PickDrop": ({"scenario": "PickDrop"}, 3000),
    # a 4 x 4 grid_scenario(n=4, seed=0); make(..., scenario_kwargs={"n": 8}) for others
    "Grid": ({"scenario": "Grid", "scenario_kwargs": {"n": 4, "seed": 0}}, 1000),
}


def env_ids() -> tuple[str, ...]:
    """The Gymnasium ids this module registers."""
    return tuple(f"ltl_envs/{name}-v0" for name in BUILTIN_ENVS)


def register_envs() -> None:
    """Register every built-in env (idempotent: ids already registered are left alone)."""
    registry = gymnasium.envs.registration.registry
    for name, (kwargs, steps) in BUILTIN_ENVS.items():
        env_id = f"ltl_envs/{name}-v0"
        if env_id in registry:
            continue
        gymnasium.register(id=env_id, entry_point=ENTRY_POINT, kwargs=dict(kwargs), max_episode_steps=steps,
                           additional_wrappers=(EPISODE_TASK_WRAPPER,))  # info["episode_task"] on truncation


register_envs()
