"""The envs a learner trains and is scored on: one recipe for ``benchmarks rl`` and the sweeps' ``ppo`` agent.

:data:`METHODS` names the training variants — ``raw``; :class:`ltl_envs.envs.AutomatonShaping`
(``automaton``); :class:`planners.shaping.ProductShaping` with Φ = −cost-to-go (``product``) or
the value potential (``product_value``); ``tracking="ldba"`` (``ldba``) — and :func:`make_env` builds
one (a Dict action flattened by :class:`~ltl_envs.envs.FlatActionWrapper`, since SB3's PPO takes
no Dict action). :func:`evaluation_env` is the unshaped env a policy is scored on;
:func:`require_sb3` checks the ``rl`` extra.
"""

from __future__ import annotations

from typing import Any, Mapping

import gymnasium

import ltl_envs  # noqa: F401  (registers the ids)
from ltl_envs.envs import AutomatonShaping, FlatActionWrapper
from ltl_envs.errors import MissingDependencyError, ParameterError
from planners.shaping import ProductShaping

__all__ = ["METHODS", "env_id", "make_env", "evaluation_env", "require_sb3"]

#: training methods: the wrapper applied to the training envs
METHODS = ("raw", "automaton", "product", "product_value", "ldba")


def require_sb3() -> None:
    """Raise :class:`~ltl_envs.errors.MissingDependencyError` unless the ``rl`` extra
    (stable-baselines3, torch, tqdm) is installed."""
    try:
        import stable_baselines3  # noqa: F401
        import tqdm  # noqa: F401
    except ImportError as exc:
        raise MissingDependencyError(
            f"benchmarks rl needs stable-baselines3, torch and tqdm ({exc}); install the extra: "
            f'pip install "ltl-envs[rl]"') from exc


def env_id(name: str) -> str:
    """``OfficeDeliver`` -> ``ltl_envs/OfficeDeliver-v0`` (full ids pass through)."""
    return name if "/" in name else f"ltl_envs/{name}-v0"


def make_env(name: str, method: str = "raw", *, gamma: float = 0.99, max_episode_steps: int | None = None,
             letters: str = "scenario", scale: float = 1.0, env_kwargs: Mapping[str, Any] | None = None) -> gymnasium.Env:
    """The env of ``name`` with ``method``'s shaping wrapper (and a flat action for Dict actions);
    ``env_kwargs`` go to ``gymnasium.make`` (e.g. ``task_sampler``, ``task_obs``, ``feasible_only``
    of ``benchmarks zeroshot``)."""
    kw = dict(env_kwargs or {})
    if max_episode_steps is not None:
        kw["max_episode_steps"] = max_episode_steps
    if method == "ldba":
        kw["tracking"] = "ldba"
    env = gymnasium.make(env_id(name), **kw)
    if method == "automaton":
        env = AutomatonShaping(env, gamma=gamma, letters=letters, scale=scale)
    elif method in ("product", "product_value"):
        env = ProductShaping(env, gamma=gamma, scale=scale, potential="value" if method == "product_value" else "cost")
    elif method not in ("raw", "ldba"):
        raise ParameterError(f"method must be one of {METHODS}, got {method!r}")
    if isinstance(env.action_space, gymnasium.spaces.Dict):
        env = FlatActionWrapper(env)
    return env


def evaluation_env(name: str, method: str, *, max_episode_steps: int | None = None,
                   env_kwargs: Mapping[str, Any] | None = None):
    """The unshaped env a policy trained with ``method`` is scored on: ``tracking="ldba"`` for
    ``"ldba"`` (its policies choose jumps, so its spaces differ), the raw env otherwise."""
    return make_env(name, "ldba" if method == "ldba" else "raw", max_episode_steps=max_episode_steps,
                    env_kwargs=env_kwargs)
