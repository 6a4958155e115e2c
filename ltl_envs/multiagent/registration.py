"""Registration of the built-in team envs in PettingZoo's registry (PettingZoo >= 1.28).

``pettingzoo.make("parallel", "ltl_envs/FourRobots-v0")`` (or ``"aec"``) after ``import ltl_envs``;
the ids share the ``ltl_envs/`` namespace of the Gymnasium ids. String entry points: nothing is
loaded at import time.
"""

from __future__ import annotations

import pettingzoo

__all__ = ["BUILTIN_TEAM_ENVS", "team_env_ids", "register_team_envs"]

#: id name -> (module, max_cycles = the module's MAX_CYCLES; a test checks they agree)
BUILTIN_TEAM_ENVS: dict[str, tuple[str, int]] = {
    "AerialGround": ("aerial_ground_v0", 3000),
    "FourRobots": ("four_robots_v0", 2000),
    "TeamGrid": ("team_grid_v0", 1000),
    "TwoAgents": ("two_agents_v0", 1000),
}


def team_env_ids() -> tuple[str, ...]:
    """The PettingZoo ids this module registers (in both the AEC and the parallel registry)."""
    return tuple(f"ltl_envs/{name}-v0" for name in BUILTIN_TEAM_ENVS)


def register_team_envs() -> None:
    """Register every built-in (idempotent)."""
    for name, (module, cycles) in BUILTIN_TEAM_ENVS.items():
        env_id = f"ltl_envs/{name}-v0"
        for kind, attr in (("aec", "env"), ("parallel", "parallel_env")):
            registry = pettingzoo.aec_registry if kind == "aec" else pettingzoo.parallel_registry
            if env_id not in registry:
                pettingzoo.register(kind, env_id, f"ltl_envs.multiagent.{module}:{attr}", max_cycles=cycles)


register_team_envs()
