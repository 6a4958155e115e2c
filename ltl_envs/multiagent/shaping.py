"""Potential-based reward shaping for team envs, one potential per agent (Ng, Harada & Russell 1999).

The single env's mechanism (:mod:`ltl_envs.envs.shaping`) on a PettingZoo parallel env: every agent
``a`` gets F_a = γ·Φ_a(s′) − Φ_a(s) added to its reward, with Φ_a a function of the team's state.
Per agent the shaped return telescopes as in the single env,

    Σ_{t<T_a} γ^t (r_t + γ Φ_a(s_{t+1}) − Φ_a(s_t)) = Σ_t γ^t r_t + γ^{T_a} Φ_a(s_{T_a}) − Φ_a(s_0),

with T_a the agent's own last step; shaping every agent's reward by a potential of the state
leaves the Nash equilibria of the stochastic game unchanged (Devlin & Kudenko 2011, the
multi-agent form of Ng et al.'s theorem), so the optimal joint policies of a shared-reward or
independent team too.

Agents that finish early. An agent whose task is violated or satisfied terminates and leaves
``agents``; its last F uses Φ_a(s_T) = 0 (an absorbing state, as in the single env), and it gets
no reward and no F afterwards (PettingZoo gives a departed agent nothing). On truncation (the
time limit) Φ_a(s_T) is the state's own potential. ``infos[a]["shaping"]`` is F_a and
``infos[a]["potential"]`` is Φ_a(s′) (0 after termination; at reset, Φ_a(s_0)).

:class:`AutomatonShaping`: Φ_a(S) = −min over q ∈ S of d_a(q), the single env's automaton
distance (:func:`ltl_envs.envs.shaping.automaton_distances`) in agent a's task automaton, S its
tracked state set (``infos[a]["automaton_states"]``). :class:`planners.shaping.TeamProductShaping`
adds the workspace and the dependency clusters (the team product's cost-to-go).
"""

from __future__ import annotations

from itertools import product as cartesian

import numpy as np
from pettingzoo.utils.wrappers import BaseParallelWrapper

from ltl_envs.envs.shaping import automaton_distances, check_shaping
from ltl_envs.errors import ParameterError

__all__ = ["TeamPotentialShaping", "AutomatonShaping", "team_letters"]


class TeamPotentialShaping(BaseParallelWrapper):
    """Base of the team shaping wrappers: r_a + γ·Φ_a(s′) − Φ_a(s) with :meth:`potentials` given by a subclass.

    Parameters
    ----------
    env : pettingzoo.ParallelEnv
        A team env of :mod:`ltl_envs.multiagent` (``env.unwrapped`` is a
        :class:`~ltl_envs.multiagent.TeamEnv`), possibly wrapped.
    gamma : float
        The discount of F, in (0, 1]; use the learner's.
    scale : float
        Every Φ_a is multiplied by it (> 0).
    """

    def __init__(self, env, gamma: float = 0.99, scale: float = 1.0) -> None:
        super().__init__(env)
        u = env.unwrapped
        if not all(hasattr(u, k) for k in ("possible_agents", "scenario", "automaton", "tasks")):
            raise ParameterError(f"{type(self).__name__} needs a team env of ltl_envs.multiagent (a TeamEnv), "
                                 f"got {type(u).__name__}; for a single-robot Gymnasium env use "
                                 f"ltl_envs.envs.AutomatonShaping / planners.shaping.ProductShaping")
        self.gamma, self.scale = check_shaping(gamma, scale)
        self._phi: dict[str, float] = {}

    def potentials(self, observations: dict, infos: dict, agents: list[str]) -> dict[str, float]:
        """Φ_a (unscaled) of the state the env is in now, for each of ``agents`` (live agents)."""
        raise NotImplementedError

    def start_episode(self, observations: dict, infos: dict) -> None:
        """Called by :meth:`reset` after the env's reset, before Φ(s_0): prepare this episode's
        potentials (tasks, start regions). Does nothing here."""

    def reset(self, seed: int | None = None, options: dict | None = None):
        """The env's reset with ``infos[a]["potential"]`` = Φ_a(s_0) (after :meth:`start_episode`)."""
        obs, infos = self.env.reset(seed=seed, options=options)
        self.start_episode(obs, infos)
        agents = list(obs)
        phi = self.potentials(obs, infos, agents)
        self._phi = {a: self.scale * float(phi[a]) for a in agents}
        infos = {a: dict(i) for a, i in infos.items()}
        for a in agents:
            infos[a]["potential"] = self._phi[a]
        return obs, infos

    def step(self, actions: dict):
        obs, rewards, terms, truncs, infos = self.env.step(actions)
        stepped = list(rewards)
        going = [a for a in stepped if not terms.get(a, False)]
        phi = self.potentials(obs, infos, going) if going else {}
        rewards = dict(rewards)
        infos = {a: dict(i) for a, i in infos.items()}
        for a in stepped:
            new = self.scale * float(phi[a]) if a in phi else 0.0  # Φ(s_T) = 0 at termination
            f = self.gamma * new - self._phi.get(a, 0.0)
            rewards[a] = float(rewards[a]) + f
            infos[a]["shaping"] = f
            infos[a]["potential"] = new
            if terms.get(a, False) or truncs.get(a, False):
                self._phi.pop(a, None)  # it has left: no more shaping
            else:
                self._phi[a] = new
        return obs, rewards, terms, truncs, infos


def team_letters(env, agent: str) -> set[int]:
    """Bitmasks over ``agent``'s automaton propositions of the letters the team can produce: one
    region of its own (or free space, outside a partition) for every robot its task reads, each
    carrying that robot's qualified propositions there."""
    from ltl_envs.logic.guards import label_mask
    from ltl_envs.scenarios.team import qualify

    u = env.unwrapped
    sc = u.scenario
    ap = u.automaton(agent).ap
    readers = [r for r in sc.robots if any(p.startswith(f"{r.name}.") for p in ap)]
    places = []
    for r in readers:
        here = [frozenset(qualify(r.name, p) for p in r.labels[k]) for k in r.regions]
        places.append(here + ([] if sc.workspace.partition else [frozenset()]))
    return {label_mask(frozenset().union(*combo), ap) for combo in cartesian(*places)}


class AutomatonShaping(TeamPotentialShaping):
    """Φ_a = −(fewest transitions of agent a's automaton from its tracked states to an accepting cycle).

    The single env's :class:`ltl_envs.envs.AutomatonShaping` per agent (module docstring), no
    workspace knowledge. ``letters="any"`` counts every transition with a satisfiable guard;
    ``letters="scenario"`` only those some letter of the team enables (:func:`team_letters`: one
    region per robot the task reads), so ``[]<>a && []<>b`` rewards a, then b, not the one
    transition a letter {a, b} would take, which no robot in one cell produces.

    Examples
    --------
    >>> from ltl_envs.multiagent import parallel_env, AutomatonShaping
    >>> env = AutomatonShaping(parallel_env("team_grid_v0"), gamma=0.99, letters="scenario")
    >>> obs, infos = env.reset(seed=0)
    >>> infos["r0"]["potential"]   # two cells to visit
    -2.0
    >>> env.close()
    """

    def __init__(self, env, gamma: float = 0.99, scale: float = 1.0, letters: str = "any") -> None:
        super().__init__(env, gamma=gamma, scale=scale)
        if letters not in ("any", "scenario"):
            raise ParameterError(f"letters must be 'any' or 'scenario', got {letters!r}")
        self.letters = letters
        u = env.unwrapped
        self.distances = {a: automaton_distances(u.automaton(a), None if letters == "any" else team_letters(env, a))
                          for a in u.possible_agents}

    def potentials(self, observations: dict, infos: dict, agents: list[str]) -> dict[str, float]:
        out = {}
        for a in agents:
            states = infos[a]["automaton_states"]
            d = self.distances[a]
            out[a] = -float(min(d[q] for q in states)) if states else 0.0
            if not np.isfinite(out[a]):  # no accepting cycle reachable from S: the farthest finite + 1
                finite = d[np.isfinite(d)]
                out[a] = -(float(finite.max()) + 1.0 if finite.size else 0.0)
        return out
