"""The team envs a shared-parameter learner trains and is scored on: one recipe for ``benchmarks marl`` and
the sweeps' ``ppo_team`` agent.

PettingZoo's documented SB3 recipe (the tutorial "SB3: PPO for Knights-Archers-Zombies"): the
parallel env, SuperSuit's ``pettingzoo_env_to_vec_env_v1`` (one vector slot per agent) and
``concat_vec_envs_v1`` (``num_vec_envs`` copies, ``base_class="stable_baselines3"``) into one SB3
``PPO("MlpPolicy")`` whose single network acts for every agent. Before that, per agent:

1. :data:`TEAM_METHODS`' shaping on the team env (``raw``: none; ``automaton``:
   :class:`ltl_envs.multiagent.AutomatonShaping` with ``letters="scenario"``; ``team_product``:
   :class:`planners.shaping.TeamProductShaping`), which reads the env's infos, so it comes first;
2. :class:`FlatTeamObservations`: the Dict observation flattened in Gymnasium's key order
   (``automaton, label, marks, others, others_mask, state``), each Box part scaled to [0, 1] by
   its bounds (positions by the workspace, relative positions by its span);
3. SuperSuit's ``pad_observations_v0`` (zeros up to the widest agent's width: heterogeneous tasks
   have automata and labels of different sizes) and ``agent_indicator_v0`` (the agent-id one-hot
   appended), so heterogeneous tasks share one network;
4. SuperSuit's ``black_death_v3`` (an agent whose task ended early gets zero observations and
   zero rewards until the team's episode ends: the vector env keeps one slot per agent). In
   SuperSuit 3.11 it reports the team's end one step late (it ends an episode when every agent
   is both terminated *and* truncated, so the step after the last one, with zero observations, is
   the ``done`` step): one padded transition per episode, which SB3 sees as a termination.

The team's timesteps are agent-steps (SB3 counts one per vector slot). :func:`evaluation_env` is
the unshaped env with steps 2-3 (no black death: the evaluation loop acts for live agents only).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo.utils.wrappers import BaseParallelWrapper

from ltl_envs.errors import MissingDependencyError, ParameterError

__all__ = ["TEAM_METHODS", "FlatTeamObservations", "require_marl", "make_team_env", "evaluation_env", "team_vec_env",
           "model_actions"]

#: training methods: the shaping of the team env
TEAM_METHODS = ("raw", "automaton", "team_product")


def require_marl() -> None:
    """Raise :class:`~ltl_envs.errors.MissingDependencyError` unless the ``marl`` extra (SuperSuit,
    stable-baselines3, torch, tqdm) is installed."""
    try:
        import stable_baselines3  # noqa: F401
        import supersuit  # noqa: F401
        import tqdm  # noqa: F401
    except ImportError as exc:
        raise MissingDependencyError(
            f"benchmarks marl needs supersuit, stable-baselines3, torch and tqdm ({exc}); install the extra: "
            f'pip install "ltl-envs[marl]"') from exc


class FlatTeamObservations(BaseParallelWrapper):
    """Every agent's Dict observation as one float32 vector in [0, 1] (module docstring, step 2)."""

    def __init__(self, env) -> None:
        super().__init__(env)
        self._parts: dict[str, list[tuple[str, np.ndarray, np.ndarray]]] = {}
        self._spaces: dict[str, spaces.Box] = {}
        for a in env.possible_agents:
            space = env.observation_space(a)
            if not isinstance(space, spaces.Dict):
                raise ParameterError(f"FlatTeamObservations needs Dict observations, agent {a!r} has {space}")
            parts, width = [], 0
            for key, sub in space.spaces.items():
                if isinstance(sub, spaces.Box) and sub.dtype.kind == "f":
                    low = np.asarray(sub.low, np.float64).reshape(-1)
                    span = np.asarray(sub.high, np.float64).reshape(-1) - low
                    span[span <= 0] = 1.0
                else:  # MultiBinary (and the empty Box of a one-robot team's mask)
                    low, span = None, None
                parts.append((key, low, span))
                width += int(np.prod(sub.shape))
            self._parts[a] = parts
            self._spaces[a] = spaces.Box(0.0, 1.0, (width,), np.float32)

    def observation_space(self, agent: str) -> spaces.Space:
        return self._spaces[agent]

    def flatten(self, agent: str, obs: dict) -> np.ndarray:
        """``agent``'s observation ``obs`` as its flat vector."""
        out = []
        for key, low, span in self._parts[agent]:
            x = np.asarray(obs[key], np.float64).reshape(-1)
            out.append(x if low is None else np.clip((x - low) / span, 0.0, 1.0))
        return np.concatenate(out).astype(np.float32) if out else np.zeros(0, np.float32)

    def reset(self, seed: int | None = None, options: dict | None = None):
        obs, infos = self.env.reset(seed=seed, options=options)
        return {a: self.flatten(a, o) for a, o in obs.items()}, infos

    def step(self, actions: dict):
        obs, rewards, terms, truncs, infos = self.env.step(actions)
        return {a: self.flatten(a, o) for a, o in obs.items()}, rewards, terms, truncs, infos


def _shaped(env, method: str, gamma: float, scale: float):
    if method == "raw":
        return env
    if method == "automaton":
        from ltl_envs.multiagent import AutomatonShaping

        return AutomatonShaping(env, gamma=gamma, scale=scale, letters="scenario")
    if method == "team_product":
        from planners.shaping import TeamProductShaping

        return TeamProductShaping(env, gamma=gamma, scale=scale)
    raise ParameterError(f"method must be one of {TEAM_METHODS}, got {method!r}")


def _flat(env):
    """Steps 2-3 of the module docstring."""
    import supersuit as ss

    actions = [env.action_space(a) for a in env.possible_agents]
    if any(x != actions[0] for x in actions):
        raise ParameterError(f"shared-parameter PPO needs one action space for every agent, got {actions}")
    env = FlatTeamObservations(env)
    env = ss.pad_observations_v0(env)
    return ss.agent_indicator_v0(env, type_only=False)


def make_team_env(name: str, method: str = "raw", *, gamma: float = 0.99, scale: float = 1.0,
                  max_cycles: int | None = None, **kwargs: Any):
    """The parallel env ``name`` (a :mod:`ltl_envs.multiagent` built-in) as the learner sees it:
    shaped by ``method``, flat, padded, with the agent indicator and black death (steps 1-4)."""
    import supersuit as ss

    from ltl_envs.multiagent import parallel_env

    if method not in TEAM_METHODS:
        raise ParameterError(f"method must be one of {TEAM_METHODS}, got {method!r}")
    env = parallel_env(name, **({} if max_cycles is None else {"max_cycles": max_cycles}), **kwargs)
    return ss.black_death_v3(_flat(_shaped(env, method, gamma, scale)))


def evaluation_env(name: str, *, max_cycles: int | None = None, **kwargs: Any):
    """The unshaped env a team policy is scored on, with the learner's observations (steps 2-3)."""
    from ltl_envs.multiagent import parallel_env

    return _flat(parallel_env(name, **({} if max_cycles is None else {"max_cycles": max_cycles}), **kwargs))


def team_vec_env(name: str, method: str, *, num_vec_envs: int, gamma: float = 0.99, scale: float = 1.0,
                 max_cycles: int | None = None, **kwargs: Any):
    """The SB3 vector env of the recipe: ``concat_vec_envs_v1(pettingzoo_env_to_vec_env_v1(env),
    num_vec_envs, num_cpus=0, base_class="stable_baselines3")`` (one process: the machine is shared)."""
    import supersuit as ss

    env = make_team_env(name, method, gamma=gamma, scale=scale, max_cycles=max_cycles, **kwargs)
    vec = ss.pettingzoo_env_to_vec_env_v1(env)
    out = ss.concat_vec_envs_v1(vec, num_vec_envs, num_cpus=0, base_class="stable_baselines3")
    inner = out.venv  # SuperSuit 3.11's ConcatVecEnv has no seed(), which SB3 2.x's PPO(seed=...) calls:

    def seed(seed: int | None = None) -> list:
        """Reset copy i with ``seed + i`` (ConcatVecEnv's own rule); later resets continue its generators."""
        inner.reset(seed=seed)
        return [None if seed is None else seed + i for i in range(len(inner.vec_envs))]

    out.seed = seed
    return out


def model_actions(model, env, obs: dict, *, deterministic: bool = True) -> dict:
    """A shared-parameter SB3 model's actions for the live agents of ``obs`` (one batched predict)."""
    agents = [a for a in env.agents if a in obs]
    if not agents:
        return {}
    acts, _ = model.predict(np.stack([obs[a] for a in agents]), deterministic=deterministic)
    return {a: np.asarray(x, np.float32) for a, x in zip(agents, acts)}
