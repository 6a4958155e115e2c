"""ltl-envs: LTL motion and task planning (M. Guo, KTH 2014) as RL environments.

Subpackages: :mod:`ltl_envs.logic` (LTL -> Büchi), :mod:`ltl_envs.world` (pymunk
workspaces), :mod:`ltl_envs.scenarios` (scenario files), :mod:`ltl_envs.envs`
(Gymnasium / PettingZoo envs). Importing the package registers the ``ltl_envs/`` env ids.
"""

from __future__ import annotations

__version__ = "0.1.0"

from .errors import (  # noqa: E402
    InfeasibleTaskError,
    InvalidActionError,
    LtlEnvsError,
    LtlSyntaxError,
    MissingDependencyError,
    ParameterError,
    ResourceLimitError,
    ScenarioError,
    ScenarioPropositionError,
    UnknownNameError,
    UnknownPropositionError,
    WorkspaceError,
)

# registration is plain data (string entry points): cheap, no pymunk/pygame import
from .envs import registration as _registration  # noqa: E402,F401
from .multiagent import registration as _team_registration  # noqa: E402,F401

__all__ = [
    "__version__",
    "LtlEnvsError",
    "LtlSyntaxError",
    "UnknownPropositionError",
    "ScenarioError",
    "WorkspaceError",
    "InfeasibleTaskError",
    "ScenarioPropositionError",
    "UnknownNameError",
    "ParameterError",
    "InvalidActionError",
    "ResourceLimitError",
    "MissingDependencyError",
]
