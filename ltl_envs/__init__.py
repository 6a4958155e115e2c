"""ltl-envs: LTL motion and task planning (M. Guo, KTH 2014) as RL environments.

Index
-----
ltl_envs.logic                     LTL -> Büchi automata, in-process
ltl_envs.world                     pymunk workspaces, robots, start sampling
ltl_envs.scenarios                 scenario files (format: ltl_envs.scenarios.schema) and generators
ltl_envs.envs                      single-robot Gymnasium envs (ids ``ltl_envs/<Name>-v0``)
ltl_envs.multiagent                multi-robot PettingZoo envs
register_scenario(name, source)    your own scenario as the id ``ltl_envs/<name>-v0``

Importing the package registers the ``ltl_envs/`` env ids (no pymunk or pygame import).
"""

from __future__ import annotations

__version__ = "0.1.0"

from . import errors as _errors  # noqa: E402
from .errors import *  # noqa: E402,F401,F403 - the whole LtlEnvsError family (errors.__all__)

# registration is plain data (string entry points): cheap, no pymunk/pygame import
from .envs import registration as _registration  # noqa: E402,F401
from .multiagent import registration as _team_registration  # noqa: E402,F401
from .envs.registration import register_scenario  # noqa: E402

__all__ = ["__version__", "register_scenario", *_errors.__all__]
