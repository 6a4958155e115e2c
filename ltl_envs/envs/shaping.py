"""Potential-based reward shaping (Ng, Harada & Russell 1999), opt-in learning signals.

A shaping wrapper adds F = γ·Φ(s′) − Φ(s) to every reward, with γ the wrapper's discount (use
the learner's). For any potential Φ this leaves the optimal policies of the discounted task
unchanged: along an episode s_0 … s_T the shaped return is

    Σ_t γ^t (r_t + γ Φ(s_{t+1}) − Φ(s_t)) = Σ_t γ^t r_t + γ^T Φ(s_T) − Φ(s_0),

which depends on the policy only through the raw return and the last state.

Terminal handling: at termination (violation or satisfaction) Φ(s_T) = 0, the potential of
an absorbing state (Ng et al. Sec. 3), so a terminated episode's shaped return is the raw return
minus Φ(s_0), a constant of the start. On truncation (time limit) Φ(s_T) is the state's own
potential: the learner bootstraps the value of s_T there, as for an unfinished episode.
``info["shaping"]`` is F and ``info["potential"]`` is Φ(s′) (0 after termination).

Choosing γ: with γ equal to the learner's discount the learner's optimal policies are provably
unchanged. But F = (Φ(s′) − Φ(s)) + (1 − γ)·|Φ(s′)| for Φ ≤ 0: every step spent far from the goal
earns (1 − γ)|Φ|, which with a cost-to-go of ~20 m and γ = 0.99 outweighs the ~0.1 m of progress
a step can make. ``gamma=1`` shapes the undiscounted return instead (F = Φ(s′) − Φ(s), which
telescopes to Φ(s_T) − Φ(s_0) over an episode: harmless for the task score, which is
undiscounted, but no longer exact for a discounted learner). ``python -m benchmarks rl
--shaping-gamma`` chooses it; the README reports what each choice did for PPO on OfficeDeliver.

:class:`AutomatonShaping`: Φ(S) = −min over q ∈ S of d(q), the fewest automaton transitions
from q to an accepting state on a cycle, over live states (those with a non-empty language):
progress through the task's Büchi automaton, no workspace knowledge. S is the env's tracked state
set S_t (``info["automaton_states"]``; Φ is a function of the ``automaton`` observation).
:class:`planners.shaping.ProductShaping` adds the workspace (cost-to-go in the product).
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np

from ltl_envs.errors import ParameterError
from ltl_envs.logic.buchi import Buchi

__all__ = ["PotentialShaping", "AutomatonShaping", "automaton_distances", "check_shaping"]


def check_shaping(gamma: Any, scale: Any) -> tuple[float, float]:
    """``(gamma, scale)`` of a shaping wrapper as floats: γ in (0, 1], scale a positive number
    (else :class:`~ltl_envs.errors.ParameterError`); the team wrappers check theirs here too."""
    if isinstance(gamma, bool) or not (isinstance(gamma, (int, float)) and 0 < gamma <= 1):
        raise ParameterError(f"gamma (the shaping discount) must be in (0, 1], got {gamma!r}; "
                             f"use the learner's discount")
    if isinstance(scale, bool) or not (isinstance(scale, (int, float)) and scale > 0 and np.isfinite(scale)):
        raise ParameterError(f"scale must be a positive number, got {scale!r}")
    return float(gamma), float(scale)


class PotentialShaping(gymnasium.Wrapper, gymnasium.utils.RecordConstructorArgs):
    """Base of the shaping wrappers: r + γ·Φ(s′) − Φ(s) with :meth:`potential` given by a subclass.

    Parameters
    ----------
    env : gymnasium.Env
        An ``ltl_envs`` env (``env.unwrapped`` is an :class:`~ltl_envs.envs.LtlEnv`).
    gamma : float
        The discount of F; use the learner's (SB3 PPO: 0.99). In (0, 1].
    scale : float
        Φ is multiplied by it (> 0).
    """

    def __init__(self, env: gymnasium.Env, gamma: float = 0.99, scale: float = 1.0, **kwargs: Any) -> None:
        gymnasium.utils.RecordConstructorArgs.__init__(self, gamma=gamma, scale=scale, **kwargs)
        gymnasium.Wrapper.__init__(self, env)
        self.gamma, self.scale = check_shaping(gamma, scale)
        self._phi = 0.0

    def potential(self, obs: Any, info: dict) -> float:
        """Φ of the state the env is in now (unscaled), given its observation and info."""
        raise NotImplementedError

    def start_episode(self, obs: Any, info: dict) -> None:
        """Called by :meth:`reset` after the env's reset, before Φ(s_0): a subclass prepares what
        its potential needs for this episode (its task, its start). Does nothing here."""

    def reset(self, **kwargs):
        """The env's reset with ``info["potential"]`` = Φ(s_0) (after :meth:`start_episode`)."""
        obs, info = self.env.reset(**kwargs)
        self.start_episode(obs, info)
        self._phi = self.scale * self.potential(obs, info)
        info = dict(info)
        info["potential"] = self._phi
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        phi = 0.0 if terminated else self.scale * self.potential(obs, info)
        f = self.gamma * phi - self._phi
        self._phi = phi
        info = dict(info)
        info["shaping"] = f
        info["potential"] = phi
        return obs, float(reward) + f, terminated, truncated, info


def automaton_distances(buchi: Buchi, letters: Any = None) -> np.ndarray:
    """d(q): the fewest transitions from q to an accepting state on a cycle, over live states.

    Edges are the automaton's transitions between live states whose guard has a satisfiable
    cube (with ``letters``, a collection of label bitmasks over ``buchi.ap``: whose guard one of
    them satisfies, and the cycles are those of these edges); d is 0 on accepting states on a
    cycle and ``inf`` on states that are not live (or cannot reach one). One multi-source breadth-first search (``scipy.sparse.csgraph``)
    on the reversed graph.

    >>> from ltl_envs.logic import translate
    >>> b = translate("F (a && F b)")
    >>> int(automaton_distances(b)[min(b.initial)])               # the letter {a, b} does it at once
    1
    >>> int(automaton_distances(b, letters=[0, 1, 2])[min(b.initial)])  # {}, {a}, {b}: two steps
    2
    """
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components, shortest_path

    from ltl_envs.logic.guards import satisfies

    n = buchi.n_states
    live = buchi.live
    src, dst = [], []
    for q, out in enumerate(buchi.edges):
        if q not in live:
            continue
        for t, guard in out:
            if t not in live:
                continue
            if (any(not (pos & neg) for pos, neg in guard) if letters is None
                    else any(satisfies(x, guard) for x in letters)):
                src.append(q)
                dst.append(t)
    if letters is None:
        targets = sorted(buchi.accepting_cycles & live)
    else:  # accepting states on a cycle of the usable edges
        g = sp.csr_matrix((np.ones(len(src)), (src, dst)), shape=(n, n))
        _, comp = connected_components(g, directed=True, connection="strong")
        size = np.bincount(comp, minlength=n)
        loops = {q for q, t in zip(src, dst) if q == t}
        targets = sorted(q for q in buchi.accepting & live if size[comp[q]] > 1 or q in loops)
    d = np.full(n, np.inf)
    if not targets:
        return d
    # reversed graph plus a super-source n -> every target (weight 1, subtracted below)
    rows = dst + [n] * len(targets)
    cols = src + targets
    g = sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(n + 1, n + 1))
    dist = shortest_path(g, directed=True, unweighted=True, indices=n)
    d[:] = dist[:n] - 1.0
    return d


class AutomatonShaping(PotentialShaping):
    """Φ = −(fewest automaton transitions from the tracked state set to an accepting cycle).

    Φ(S_t) = −min_{q ∈ S_t} d(q) with d of :func:`automaton_distances`; 0 after termination (module
    docstring). No workspace knowledge: it rewards progress through the task automaton.

    ``letters="any"`` (default) counts every transition with a satisfiable guard. Automata often
    jump on letters no place in the world produces (``rball && basket && r1`` takes the initial
    state of OfficeDeliver's task to acceptance in one transition, so Φ = −1 until the end);
    ``letters="scenario"`` counts only transitions some letter of the scenario enables (a region's
    propositions, optionally other robots', with any internal state and at most one action), which
    rewards the red ball, then a basket, then r1.

    Examples
    --------
    >>> import gymnasium, ltl_envs
    >>> from ltl_envs.envs import AutomatonShaping
    >>> env = AutomatonShaping(gymnasium.make("ltl_envs/OfficeDeliver-v0"), gamma=0.99)
    >>> obs, info = env.reset(seed=0)
    >>> info["potential"] < 0
    True
    >>> env.close()
    """

    def __init__(self, env: gymnasium.Env, gamma: float = 0.99, scale: float = 1.0, letters: str = "any") -> None:
        super().__init__(env, gamma=gamma, scale=scale, letters=letters)
        if letters not in ("any", "scenario"):
            raise ParameterError(f"letters must be 'any' or 'scenario', got {letters!r}")
        self.letters = letters
        self._dist: dict[int, tuple[Buchi, np.ndarray]] = {}

    def _scenario_letters(self, ap) -> set[int]:
        """Bitmasks over ``ap`` of the letters the scenario can produce (class docstring)."""
        from itertools import combinations, combinations_with_replacement

        from ltl_envs.logic.guards import label_mask

        sc = self.env.unwrapped.scenario
        ws = sc.workspace
        places = [r.props for r in ws.regions] + ([] if ws.partition else [frozenset()])
        internal = tuple(sc.internal_props) if getattr(sc, "internal_props", None) else ()
        subsets = [frozenset(c) for k in range(len(internal) + 1) for c in combinations(internal, k)]
        actions = [frozenset()] + [frozenset([a.name]) for a in sc.actions]
        out = set()
        for combo in combinations_with_replacement(places, len(sc.robots)):
            where = frozenset().union(*combo)
            for inner in subsets:
                for act in actions:
                    out.add(label_mask(where | inner | act, ap))
        return out

    def distances(self) -> np.ndarray:
        """d(q) for the automaton of the env's current task (cached per automaton)."""
        buchi = self.env.unwrapped.buchi
        hit = self._dist.get(id(buchi))
        if hit is None or hit[0] is not buchi:
            letters = None if self.letters == "any" else self._scenario_letters(buchi.ap)
            hit = self._dist[id(buchi)] = (buchi, automaton_distances(buchi, letters))
        return hit[1]

    def potential(self, obs: Any, info: dict) -> float:
        states = info["automaton_states"]
        if not states:
            return 0.0  # S = ∅ only at a violation, which terminates
        d = self.distances()
        return -float(min(d[q] for q in states))
