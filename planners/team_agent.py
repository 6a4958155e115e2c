"""The team planner's plans executed in a PettingZoo parallel env, in step per cluster (thesis Ch. 4.1).

:class:`TeamPlannerAgent` plans the whole team with :func:`planners.team.plan_team` (clusters,
balanced runs, Alg. 15) from the regions the robots stand in and drives every robot with the
single-robot hybrid controller (:class:`planners._control.RegionController`: waypoints through
doors, eq. 2.12), as :class:`planners.agents.PlannerAgent` does for one robot.

Synchronisation. For the members of one cluster the plans are projections of one joint run:
index k of every member's prefix · suffix^ω is joint step k. Each agent keeps the step it has
*reached* (it stands in that step's region) and its cluster the step it is *heading to*; an
agent that has reached the target holds in its region, the others drive toward their target
region, and only when every member has reached the target does the cluster head to the next
step. A step whose region is the agent's current one (a stay) is reached at once, so every
joint step lasts at least one env step, and a meeting (two members' regions at one joint step)
is realised at the env step the last member arrives: then all members are in place together.

Departed agents. An agent that has left ``env.agents`` (terminated: its task was violated or
satisfied) gets no action and no longer holds its cluster back: the remaining members go on
synchronised among themselves. Their plans stay the projections of the joint run, so what they
needed from the departed agent (a meeting) no longer happens; their other obligations still do.
"""

from __future__ import annotations

import time
from typing import Any, Hashable, Mapping

import numpy as np

from ltl_envs.errors import ParameterError

from ._control import RegionController, format_move
from ._plan import _check_alpha, _check_gamma, _check_method
from .scenario_fts import start_region

__all__ = ["TeamPlannerAgent"]


class TeamPlannerAgent:
    """Every agent of a team env driven by its ``plan_team`` plan, synchronised per cluster.

    Parameters
    ----------
    env : ltl_envs.multiagent.TeamEnv
        A parallel env of :mod:`ltl_envs.multiagent` (``region_graphs()``, ``tasks``, ``scenario``,
        ``agents``, ``action_space(agent)``).
    alpha, beta, gamma, method
        As for :func:`planners.team.plan_team` (α weighs violations, β_i the agents' priorities,
        γ the suffix); ``alpha`` defaults to 100 like :class:`planners.agents.PlannerAgent`.

    Attributes
    ----------
    plan : TeamPlan or None
        The team's plan (after :meth:`reset`).
    stats : dict
        ``plan_s`` (planning wall time, s), ``initial`` (agent -> initial region), ``replans``.

    Examples
    --------
    >>> from ltl_envs.multiagent import parallel_env
    >>> env = parallel_env("two_agents_v0")
    >>> obs, infos = env.reset(seed=0)
    >>> agent = TeamPlannerAgent(env, alpha=10)
    >>> agent.reset(obs, infos)
    >>> agent.plan.agents["agent2"].dist_phi, agent.plan.agents["agent1"].dist_phi
    (0.0, 1.0)
    >>> while env.agents:
    ...     obs, rewards, terms, truncs, infos = env.step(agent.act(obs, infos))
    >>> env.close()
    """

    def __init__(self, env, *, alpha: float = 100.0, beta: Mapping[Any, float] | None = None,
                 gamma: float = 1.0, method: str = "full") -> None:
        u = getattr(env, "unwrapped", env)
        if not all(hasattr(u, k) for k in ("region_graphs", "tasks", "scenario", "possible_agents")):
            raise ParameterError(f"TeamPlannerAgent needs a team env of ltl_envs.multiagent (a TeamEnv), "
                                 f"got {type(env).__name__}; for a single-robot Gymnasium env use PlannerAgent")
        self.env = env
        self.alpha = _check_alpha(alpha)
        self.gamma = _check_gamma(gamma)
        self.method = _check_method(method)
        self.beta = dict(beta) if beta is not None else None
        self.plan = None
        self.stats: dict[str, Any] = {"replans": 0}
        self._plan_key = None

    @property
    def _u(self):
        return getattr(self.env, "unwrapped", self.env)

    # ------------------------------------------------------------------ planning
    def reset(self, observations: Mapping[str, Any], infos: Mapping[str, Any] | None = None) -> None:
        """Plan the team from the regions the robots stand in (the nearest one in free space).

        The plan is cached: a reset from the same regions with the same parameters reuses it.
        """
        from .team import plan_team

        u = self._u
        ws = u.scenario.workspace
        names = ws.region_names
        agents = list(u.possible_agents)
        missing = [a for a in agents if a not in observations]
        if missing:
            raise ParameterError(f"reset needs every agent's observation (from env.reset()); missing {missing!r}")
        states = {a: np.asarray(observations[a]["state"], dtype=float).reshape(-1)[:3] for a in agents}
        initial = {a: names[start_region(ws, states[a][:2])] for a in agents}
        key = (tuple(sorted(initial.items())), self.alpha, tuple(sorted((self.beta or {}).items())),
               self.gamma, self.method, id(u.scenario))
        if key != self._plan_key:
            t0 = time.perf_counter()
            self.plan = plan_team(u.region_graphs(), u.tasks, alpha=self.alpha, beta=self.beta,
                                  gamma=self.gamma, initial=initial, method=self.method)
            self.stats["plan_s"] = time.perf_counter() - t0
            if self._plan_key is not None:
                self.stats["replans"] += 1
            self._plan_key = key
        self.stats["initial"] = initial
        self._cluster_of = {a: p.cluster for a, p in self.plan.agents.items()}
        self._members = [sorted(c, key=agents.index) for c in self.plan.clusters]
        self._runs: dict[str, tuple[list, list]] = {}
        for a, p in self.plan.agents.items():
            prefix, suffix = list(p.prefix), list(p.suffix)
            if not prefix or prefix[0] != initial[a]:
                if len(self._members[p.cluster]) > 1:  # pragma: no cover - plan_team starts joint runs there
                    raise RuntimeError(f"internal: the joint run of {a!r} does not start at {initial[a]!r}")
                prefix.insert(0, initial[a])
            self._runs[a] = (prefix, suffix)
        self._specs = {r.name: r.spec for r in u.scenario.robots}
        # the switch follows the env's region membership rule (team envs: the centre point)
        rule = getattr(getattr(u, "membership", None), "rule", "center")
        self._ctl = {a: RegionController(ws, self._specs[a], rule=rule) for a in agents}
        inside = {a: self._ctl[a].start(states[a]) >= 0 for a in agents}
        self._reached = {a: (0 if inside[a] else -1) for a in agents}  # -1: drive into the first region
        self._target = [0] * len(self._members)

    # ------------------------------------------------------------------ the runs
    def node(self, agent: str, k: int) -> Hashable:
        """The k-th node of ``agent``'s run prefix · suffix^ω (k = joint step in its cluster)."""
        prefix, suffix = self._runs[agent]
        if k < len(prefix):
            return prefix[k]
        if not suffix:
            return prefix[-1]
        return suffix[(k - len(prefix)) % len(suffix)]

    def joint_step(self, agent: str) -> int:
        """The joint step ``agent``'s cluster is heading to (all members have reached the one before)."""
        return self._target[self._cluster_of[agent]]

    def reached(self, agent: str) -> int:
        """The last joint step ``agent`` has reached (-1 before it enters its first region)."""
        return self._reached[agent]

    # ------------------------------------------------------------------ control
    def act(self, observations: Mapping[str, Any], infos: Mapping[str, Any] | None = None) -> dict:
        """``{agent: action}`` for every agent still in ``env.agents``, each in its action space."""
        if self.plan is None:
            raise RuntimeError("TeamPlannerAgent.act called before reset(observations, infos)")
        u = self._u
        ws = u.scenario.workspace
        live = [a for a in u.agents if a in observations]
        states = {a: np.asarray(observations[a]["state"], dtype=float).reshape(-1)[:3] for a in live}
        here = {a: self._ctl[a].region(states[a]) for a in live}
        target, reached = self._target, self._reached
        for a in live:  # arrivals: entering the target step's region
            t = target[self._cluster_of[a]]
            if reached[a] < t and here[a] == ws.region_index(self.node(a, t)):
                reached[a] = t
                self._ctl[a].route = None
        live_set = set(live)
        for c, members in enumerate(self._members):  # a cluster heads on when all live members are there
            present = [a for a in members if a in live_set]
            if present and all(reached[a] >= target[c] for a in present):
                target[c] += 1
                for a in present:
                    if self.node(a, target[c]) == self.node(a, reached[a]):  # a stay: reached at once
                        reached[a] = target[c]
        out = {}
        for a in live:
            t, k, ctl = target[self._cluster_of[a]], reached[a], self._ctl[a]
            if k >= t:
                move = ctl.hold(states[a], self.node(a, k))
            elif k < 0:
                move = ctl.enter(states[a], ws.region_index(self.node(a, 0)))
            else:
                move = ctl.move(states[a], self.node(a, k), self.node(a, t))
            out[a] = format_move(u.action_space(a), move)
        return out
