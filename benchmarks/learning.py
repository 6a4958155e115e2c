"""The envs a learner trains and is scored on: one recipe for ``benchmarks rl`` and the sweeps' ``ppo`` agent.

:data:`METHODS` names the training variants — ``raw``; :class:`ltl_envs.envs.AutomatonShaping`
(``automaton``); :class:`planners.shaping.ProductShaping` with Φ = −cost-to-go (``product``) or
the value potential (``product_value``); ``tracking="ldba"`` (``ldba``) — and :func:`make_env` builds
one (a Dict action flattened by :class:`~ltl_envs.envs.FlatActionWrapper`, since SB3's PPO takes
no Dict action). :func:`make_vector_env` is the same recipe over N envs as one Gymnasium vector env
(for :class:`ltl_envs.envs.vector.SB3VecEnv`): the id's batched ``vector_entry_point`` env where the
method needs no per-env wrapper, else a ``SyncVectorEnv`` of :func:`make_env`'s stack, both in SameStep
autoreset where the env allows it. :func:`evaluation_env` is the unshaped env a policy is scored on;
:func:`require_sb3` checks the ``rl`` extra, :func:`check_ids` the ``--ids`` of a suite.
"""

from __future__ import annotations

import inspect
from typing import Any, Callable, Mapping

import gymnasium
from gymnasium.envs.registration import load_env_creator
from gymnasium.vector import AutoresetMode

import ltl_envs  # noqa: F401  (registers the ids)
from ltl_envs.envs import AutomatonShaping, FlatActionWrapper
from ltl_envs.envs.registration import ENTRY_POINT
from ltl_envs.envs.vector import EpisodeTaskObject
from ltl_envs.errors import MissingDependencyError, ParameterError, UnknownNameError, did_you_mean
from planners.shaping import ProductShaping

__all__ = ["METHODS", "VECTORIZATION", "env_id", "check_ids", "make_env", "make_vector_env", "evaluation_env",
           "require_sb3", "evaluate_every"]

#: training methods: the wrapper applied to the training envs
METHODS = ("raw", "automaton", "product", "product_value", "ldba")
#: how :func:`make_vector_env` builds N envs; ``auto``: the batched env when the id has a
#: ``vector_entry_point`` and the method needs no per-env wrapper, else ``sync``
VECTORIZATION = ("auto", "vector_entry_point", "sync", "async")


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


def check_ids(ids: list[str]) -> None:
    """Every ``--ids`` entry names a registered ltl_envs id (``Grid`` or ``ltl_envs/Grid-v0``),
    else an :class:`~ltl_envs.errors.UnknownNameError` with a suggestion."""
    known = sorted(i for i, s in gymnasium.registry.items() if s.entry_point == ENTRY_POINT)
    short = [i.split("/", 1)[-1].rsplit("-v", 1)[0] for i in known]
    for name in ids:
        full = env_id(name)
        spec = gymnasium.registry.get(full)
        if spec is None or spec.entry_point != ENTRY_POINT:
            raise UnknownNameError(f"--ids: {name!r} is not a registered ltl_envs id"
                                   f"{did_you_mean(name, short + known)} (ids: {', '.join(short)}, "
                                   f"or the full ltl_envs/NAME-v0)")


def _make_kwargs(method: str, max_episode_steps: int | None, env_kwargs: Mapping[str, Any] | None = None) -> dict:
    kw = dict(env_kwargs or {})
    if max_episode_steps is not None:
        kw["max_episode_steps"] = max_episode_steps
    if method == "ldba":
        kw["tracking"] = "ldba"
    return kw


def _wrappers(method: str, gamma: float, letters: str, scale: float) -> list[Callable[[gymnasium.Env], gymnasium.Env]]:
    """The per-env wrappers of ``method`` (its shaping, then a flat action for a Dict action)."""
    if method == "automaton":
        shaping = [lambda env: AutomatonShaping(env, gamma=gamma, letters=letters, scale=scale)]
    elif method in ("product", "product_value"):
        potential = "value" if method == "product_value" else "cost"
        shaping = [lambda env: ProductShaping(env, gamma=gamma, scale=scale, potential=potential)]
    elif method in ("raw", "ldba"):
        shaping = []
    else:
        raise ParameterError(f"method must be one of {METHODS}, got {method!r}")
    return shaping + [_flat_action]


def _flat_action(env: gymnasium.Env) -> gymnasium.Env:
    return FlatActionWrapper(env) if isinstance(env.action_space, gymnasium.spaces.Dict) else env


def make_env(name: str, method: str = "raw", *, gamma: float = 0.99, max_episode_steps: int | None = None,
             letters: str = "scenario", scale: float = 1.0, env_kwargs: Mapping[str, Any] | None = None) -> gymnasium.Env:
    """The env of ``name`` with ``method``'s shaping wrapper (and a flat action for Dict actions);
    ``env_kwargs`` go to ``gymnasium.make`` (e.g. ``task_sampler``, ``task_obs``, ``feasible_only``
    of ``benchmarks zeroshot``)."""
    wrappers = _wrappers(method, gamma, letters, scale)
    env = gymnasium.make(env_id(name), **_make_kwargs(method, max_episode_steps, env_kwargs))
    for wrap in wrappers:
        env = wrap(env)
    return env


def make_vector_env(name: str, method: str = "raw", num_envs: int = 2, *, gamma: float = 0.99,
                    max_episode_steps: int | None = None, letters: str = "scenario", scale: float = 1.0,
                    vectorization: str = "auto") -> tuple[gymnasium.vector.VectorEnv, str]:
    """``num_envs`` envs of :func:`make_env`'s recipe as one vector env, and the vectorization used.

    ``vector_entry_point``: ``gymnasium.make_vec(id, vectorization_mode="vector_entry_point")``, the
    batched env; it takes no per-env wrapper, so a shaping method or a Dict action (which needs
    :class:`~ltl_envs.envs.FlatActionWrapper`) is a :class:`~ltl_envs.errors.ParameterError`
    (``auto`` takes ``sync`` for them instead). ``sync``/``async``: Gymnasium's Sync/AsyncVectorEnv
    of make_env's stack plus :class:`~ltl_envs.envs.vector.EpisodeTaskObject`, in SameStep autoreset.
    """
    if vectorization not in VECTORIZATION:
        raise ParameterError(f"vectorization must be one of {VECTORIZATION}, got {vectorization!r}")
    wrappers = _wrappers(method, gamma, letters, scale)
    full = env_id(name)
    kw = _make_kwargs(method, max_episode_steps)
    batched = gymnasium.spec(full).vector_entry_point
    mode = vectorization
    if mode in ("auto", "vector_entry_point"):
        why = (f"{full} has no vector_entry_point" if batched is None else
               f"method {method!r} shapes each env with a wrapper, which the batched env cannot take"
               if len(wrappers) > 1 else None)
        if why is None:
            creator = batched if callable(batched) else load_env_creator(batched)
            try:
                accepts = "autoreset_mode" in inspect.signature(creator).parameters
            except (TypeError, ValueError):
                accepts = False
            extra = {"autoreset_mode": AutoresetMode.SAME_STEP} if accepts else {}
            venv = gymnasium.make_vec(full, num_envs=num_envs, vectorization_mode="vector_entry_point", **kw, **extra)
            if isinstance(venv.single_action_space, gymnasium.spaces.Dict):
                venv.close()
                why = f"{full}'s Dict action needs FlatActionWrapper on each env, which the batched env cannot take"
            else:
                return venv, "vector_entry_point"
        if mode == "vector_entry_point":
            raise ParameterError(f"vectorization 'vector_entry_point' is not possible: {why}; use 'sync' (or "
                                 f"'auto', which falls back to it)")
        mode = "sync"
    venv = gymnasium.make_vec(full, num_envs=num_envs, vectorization_mode=mode,
                              vector_kwargs={"autoreset_mode": AutoresetMode.SAME_STEP},
                              wrappers=wrappers + [EpisodeTaskObject], **kw)
    return venv, mode


def evaluation_env(name: str, method: str, *, max_episode_steps: int | None = None,
                   env_kwargs: Mapping[str, Any] | None = None):
    """The unshaped env a policy trained with ``method`` is scored on: ``tracking="ldba"`` for
    ``"ldba"`` (its policies choose jumps, so its spaces differ), the raw env otherwise."""
    return make_env(name, "ldba" if method == "ldba" else "raw", max_episode_steps=max_episode_steps,
                    env_kwargs=env_kwargs)


def evaluate_every(bar, every: int, evaluate: Callable[[int], bool]):
    """An SB3 callback that advances the tqdm ``bar`` by the envs stepped and calls
    ``evaluate(num_timesteps)`` every ``every`` timesteps; training stops when it returns False
    (the learners of ``benchmarks rl`` and ``benchmarks marl``)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class EvaluateEvery(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.next_eval = every

        def _on_step(self) -> bool:
            bar.update(self.training_env.num_envs)
            if self.num_timesteps >= self.next_eval:
                self.next_eval += every
                return evaluate(self.num_timesteps)
            return True

    return EvaluateEvery()
