"""The team planner's plans executed in a PettingZoo parallel env, in step per cluster (thesis Ch. 4.1).

:class:`TeamPlannerAgent` plans the whole team with :func:`planners.team.plan_team` (clusters,
balanced runs, Alg. 15) from the regions the robots stand in and drives every robot with the
single-robot hybrid controller (:class:`planners.agents.control.RegionController`: waypoints through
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
synchronised among themselves. Its robot no longer blocks anyone: ``TeamEnv`` takes a finished
robot out of the physics where it stopped (the others pass through it, so a robot parked on a
path or in a shared goal region costs nothing; the controllers need no detour around it). A robot *holding* in place (live, waiting for its
cluster or staying in its region) still blocks: a robot whose straight move to its next waypoint
passes through one inserts a waypoint beside it (:meth:`RegionController.pass_by`), if the moves
there stay within the edge's two regions clear of walls. Their plans stay the projections of the joint run, so what they
needed from the departed agent (a meeting) no longer happens; their other obligations still do.

Online (thesis Sec. 4.2, Alg. 17). In a partially-known env (one that senses: its infos carry
``"sensed"``), every agent alone in its dependency cluster plans on its own belief
(``env.initial_belief(agent)``) with one :class:`planners.online.OnlinePlanner`, revises as it
senses and, with ``transfer=True``, as the ``Reply`` messages of its neighbours arrive
(eq. 4.7-4.8, Alg. 16): the per-robot loop of :mod:`planners.online.loop`, which PlannerAgent
runs too. ``plan_history[agent]`` lists (simulated time s, plan cost) for every plan it adopted;
an agent whose hard part becomes impossible on its belief holds in place (``infeasible``). Agents of a cluster with dependencies are
not planned online in this version: forcing ``online=True`` on them is a ``ParameterError``, and
with ``online=None`` they keep the offline team plan, which is made on the scenario's workspace
(the truth, as in a full-knowledge env), listed in ``stats["offline_agents"]``.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any, Hashable, Mapping

import numpy as np

from ltl_envs.errors import ParameterError

from ..validation import check_alpha, check_calls, check_gamma, check_method
from ..online.loop import EpisodeClock, OnlineMember, unqualify
from ..scenario_fts import start_region
from ..team import dependency_graph, plan_team
from .control import RegionController, format_move

if TYPE_CHECKING:  # pragma: no cover
    from ltl_envs.world.knowledge import Belief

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
        Online agents pass ``alpha``, ``gamma`` and ``method`` to their ``OnlinePlanner``.
    online : bool or None
        Plan the independent agents online on their beliefs. None (default): online iff the env
        senses (its reset infos carry ``"sensed"``; without infos, its ``sensing`` attribute).
        True on an env without ``initial_belief``, or on an env where some agent depends on
        another, is a ``ParameterError``.
    transfer : bool
        Online agents also learn from the ``Reply`` messages they receive (knowledge transfer,
        Alg. 16); False: from their own sensing only (to compare).
    n_call, t_call : int / float, or a mapping agent -> value
        The re-optimisation rule of Alg. 17 (lines 13-15): N_call belief changes, or T_call
        simulated seconds since the last optimal search if the belief changed since (an integer
        >= 1 and a number > 0, ``inf``: no time rule; checked as PlannerAgent's).

    Attributes
    ----------
    plan : TeamPlan or None
        The team's plan (after :meth:`reset`).
    stats : dict
        ``plan_s`` (planning wall time, s), ``initial`` (agent -> initial region), ``replans``;
        ``online_agents`` and ``offline_agents`` (lists of agent names).
    plan_history : dict
        agent -> list of (simulated time s, plan cost), one entry per plan the agent adopted
        (online agents; an offline agent has its one plan at time 0).
    online : bool
        Whether the last :meth:`reset` planned some agent online.
    members : dict
        agent -> :class:`planners.online.loop.OnlineMember` (online agents): the per-robot loop
        PlannerAgent runs too (observe every step, every region entered told to the planner).
    infeasible : dict
        agent -> :class:`planners.online.loop.Infeasibility` for the online agents whose hard
        part became impossible on their belief mid-episode: each holds in its region until the
        next reset while the others go on.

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

    #: builds an agent's online planner: ``factory(belief, task, initial, **kw)`` (None: OnlinePlanner)
    _planner_factory = None

    def __init__(self, env, *, alpha: float = 100.0, beta: Mapping[Any, float] | None = None,
                 gamma: float = 1.0, method: str = "full", online: bool | None = None, transfer: bool = True,
                 n_call: int | Mapping[str, int] = 3, t_call: float | Mapping[str, float] = 60.0) -> None:
        u = getattr(env, "unwrapped", env)
        if not all(hasattr(u, k) for k in ("region_graphs", "tasks", "scenario", "possible_agents")):
            raise ParameterError(f"TeamPlannerAgent needs a team env of ltl_envs.multiagent (a TeamEnv), "
                                 f"got {type(env).__name__}; for a single-robot Gymnasium env use PlannerAgent")
        self.env = env
        self.alpha = check_alpha(alpha)
        self.gamma = check_gamma(gamma)
        self.method = check_method(method)
        self.beta = dict(beta) if beta is not None else None
        if online is not None and not isinstance(online, bool):
            raise ParameterError(f"online must be True, False or None, got {online!r}")
        self.online_mode = online
        self.transfer = bool(transfer)
        agents = list(u.possible_agents)
        calls = _per_agent_calls(n_call, t_call, agents)
        self.n_call = {a: c[0] for a, c in calls.items()}
        self.t_call = {a: c[1] for a, c in calls.items()}
        self.plan = None
        self.online = False
        self.members: dict[str, Any] = {}
        self.plan_history: dict[str, list[tuple[float, float]]] = {}
        self.stats: dict[str, Any] = {"replans": 0}
        self._plan_key = None
        self._clock = EpisodeClock(getattr(self._u, "dt", 1.0))

    @property
    def _u(self):
        return getattr(self.env, "unwrapped", self.env)

    # ------------------------------------------------------------------ planning
    def reset(self, observations: Mapping[str, Any], infos: Mapping[str, Any] | None = None) -> None:
        """Plan the team from the regions the robots stand in (the nearest one in free space).

        Offline, the plan is cached: a reset from the same regions with the same parameters
        reuses it. Online agents get a fresh planner on their initial belief, which then takes
        in the sensing of ``reset`` (``infos[agent]["sensed"]``); without ``infos``, the first
        :meth:`act` takes in its infos as step 0.
        """
        u = self._u
        ws = u.scenario.workspace
        names = ws.region_names
        agents = list(u.possible_agents)
        missing = [a for a in agents if a not in observations]
        if missing:
            raise ParameterError(f"reset needs every agent's observation (from env.reset()); missing {missing!r}")
        # the first act takes in its infos at step 0 unless the reset took some (``sensed`` reports
        # only what is new: the reset's report never comes again)
        self._clock.reset(took_infos=bool(infos))
        infos = infos or {}
        states = {a: np.asarray(observations[a]["state"], dtype=float).reshape(-1)[:3] for a in agents}
        initial = {a: names[start_region(ws, states[a][:2])] for a in agents}
        online = self._online_agents(infos)
        offline = [a for a in agents if a not in online]
        self.online = bool(online)
        self.stats["initial"] = initial
        # the switch follows the env's region membership rule (team envs: the centre point)
        rule = getattr(getattr(u, "membership", None), "rule", "center")
        self._specs = {r.name: r.spec for r in u.scenario.robots}
        self._ctl = {a: RegionController(ws, self._specs[a], rule=rule) for a in agents}
        inside = {a: self._ctl[a].start(states[a]) >= 0 for a in agents}
        self._offline = offline
        self._cluster_of, self._members, self._runs = {}, [], {}
        if offline:
            self._plan_offline(offline, initial)
        else:
            self.plan, self._plan_key = None, None
        self._reached = {a: (0 if inside[a] else -1) for a in offline}  # -1: drive into the first region
        self._target = [0] * len(self._members)
        self.plan_history = {a: [(0.0, float(self.plan.agents[a].cost))] for a in offline}
        self.members = {}
        self.stats["online_agents"], self.stats["offline_agents"] = list(online), list(offline)
        if online:
            t0 = time.perf_counter()
            for a in online:
                self.members[a] = self._member(a, initial[a], inside[a])
                self.plan_history[a] = self.members[a].history
            if infos:
                for a in online:
                    self.members[a].observe(infos.get(a, {}), 0)
            self.stats["online_plan_s"] = time.perf_counter() - t0
        self._ready = True

    def _plan_offline(self, offline: list, initial: Mapping[str, str]) -> None:
        """:func:`planners.team.plan_team` for the ``offline`` agents (cached per start regions)."""
        u = self._u
        agents = list(u.possible_agents)
        key = (tuple(sorted((a, initial[a]) for a in offline)), self.alpha,
               tuple(sorted((self.beta or {}).items())), self.gamma, self.method, id(u.scenario))
        if key != self._plan_key:
            t0 = time.perf_counter()
            graphs = u.region_graphs()
            beta = None if self.beta is None else {a: b for a, b in self.beta.items() if a in offline}
            self.plan = plan_team({a: graphs[a] for a in offline}, {a: u.tasks[a] for a in offline},
                                  alpha=self.alpha, beta=beta, gamma=self.gamma,
                                  initial={a: initial[a] for a in offline}, method=self.method,
                                  translator=getattr(u, "translator", "own"))
            self.stats["plan_s"] = time.perf_counter() - t0
            if self._plan_key is not None:
                self.stats["replans"] += 1
            self._plan_key = key
        self._cluster_of = {a: p.cluster for a, p in self.plan.agents.items()}
        self._members = [sorted(c, key=agents.index) for c in self.plan.clusters]
        for a, p in self.plan.agents.items():
            prefix, suffix = list(p.prefix), list(p.suffix)
            if not prefix or prefix[0] != initial[a]:
                if len(self._members[p.cluster]) > 1:  # pragma: no cover - plan_team starts joint runs there
                    raise RuntimeError(f"internal: the joint run of {a!r} does not start at {initial[a]!r}")
                prefix.insert(0, initial[a])
            self._runs[a] = (prefix, suffix)

    # ------------------------------------------------------------------ online agents
    def _online_agents(self, infos: Mapping[str, Any]) -> list[str]:
        """The agents planned online: the independent ones, when the env senses (or ``online``)."""
        u = self._u
        agents = list(u.possible_agents)
        senses = any(isinstance(i, Mapping) and "sensed" in i for i in infos.values()) if infos \
            else bool(getattr(u, "sensing", False))  # reset(observations) alone: ask the env
        if self.online_mode is False or (self.online_mode is None and not senses):
            return []
        if not hasattr(u, "initial_belief"):
            raise ParameterError(f"online=True needs a team env with initial_belief(agent) (a partially-known "
                                 f"TeamEnv); {type(u).__name__} has none")
        deps = dependency_graph({a: u.scenario.robot(a).propositions for a in agents}, u.tasks)
        dependent = [a for a in agents if deps.degree(a) > 0]
        if dependent and self.online_mode:
            raise ParameterError(f"online planning is for independent agents only in this version; "
                                 f"{dependent} depend on other agents (thesis Def. 4.1-4.3): use "
                                 f"online=None to keep them on the offline team plan, or online=False")
        return [a for a in agents if a not in dependent]

    def _member(self, agent: str, initial: str, inside: bool):
        from ltl_envs.scenarios import TaskSpec

        task = self._u.tasks[agent]
        own = TaskSpec(**{k: (unqualify(v, agent) if v else v) for k, v in
                          (("formula", task.formula), ("hard", task.hard), ("soft", task.soft))})
        m = OnlineMember(agent, own, self._u.initial_belief(agent), initial, self._ctl[agent],
                         transfer=self.transfer, clock=self.sim_time, factory=self._planner_factory,
                         alpha=self.alpha, gamma=self.gamma, method=self.method,
                         n_call=self.n_call[agent], t_call=self.t_call[agent],
                         translator=getattr(self._u, "translator", "own"))
        m.entered_first = inside
        return m

    @property
    def infeasible(self) -> dict:
        """agent -> Infeasibility for the online agents that stopped (see the class docstring)."""
        return {a: m.infeasible for a, m in self.members.items() if m.infeasible is not None}

    def sim_time(self) -> float:
        """Simulated seconds since :meth:`reset` (env steps acted on x ``dt``)."""
        return self._clock.seconds()

    def belief(self, agent: str) -> "Belief":
        """A copy of online ``agent``'s current belief (initial belief + what it took in)."""
        if agent not in self.members:
            raise ParameterError(f"agent {agent!r} is not planned online (online agents: {sorted(self.members)})")
        return self.members[agent].belief.copy()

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
        """``{agent: action}`` for every agent still in ``env.agents``, each in its action space.

        Online agents first take in ``infos`` (the infos of the step that produced
        ``observations``); at the first call after a :meth:`reset` that took infos they were taken
        in by reset, after ``reset(observations)`` alone they are taken in here as step 0.
        """
        if not getattr(self, "_ready", False):
            raise RuntimeError("TeamPlannerAgent.act called before reset(observations, infos)")
        u = self._u
        ws = u.scenario.workspace
        live = [a for a in u.agents if a in observations]
        states = {a: np.asarray(observations[a]["state"], dtype=float).reshape(-1)[:3] for a in live}
        here = {a: self._ctl[a].region(states[a]) for a in live}
        out = {}
        if self.members:
            step = self._clock.advance()  # None: the reset took these infos in
            if step is not None:
                infos = infos or {}
                for a in live:
                    m = self.members.get(a)
                    if m is not None:
                        m.observe(infos.get(a, {}), step)
            for a in live:
                m = self.members.get(a)
                if m is not None:
                    out[a] = format_move(u.action_space(a), m.act(states[a], here[a]))
        target, reached = self._target, self._reached
        offline = [a for a in live if a in reached]
        for a in offline:  # arrivals: entering the target step's region
            t = target[self._cluster_of[a]]
            if reached[a] < t and here[a] == ws.region_index(self.node(a, t)):
                reached[a] = t
                self._ctl[a].route = None
        live_set = set(offline)
        for c, members in enumerate(self._members):  # a cluster heads on when all live members are there
            present = [a for a in members if a in live_set]
            if present and all(reached[a] >= target[c] for a in present):
                target[c] += 1
                for a in present:
                    if self.node(a, target[c]) == self.node(a, reached[a]):  # a stay: reached at once
                        reached[a] = target[c]
        holding = [a for a in offline if reached[a] >= target[self._cluster_of[a]]]
        for a in offline:
            t, k, ctl = target[self._cluster_of[a]], reached[a], self._ctl[a]
            if k >= t:
                move = ctl.hold(states[a], self.node(a, k))
            elif k < 0:
                move = ctl.enter(states[a], ws.region_index(self.node(a, 0)))
            else:  # pass beside the robots holding in place (a finished robot is no obstacle at all)
                standing = [(states[b][0], states[b][1], self._specs[b].radius) for b in holding if b != a]
                move = ctl.move(states[a], self.node(a, k), self.node(a, t), standing)
            out[a] = format_move(u.action_space(a), move)
        return {a: out[a] for a in live}


def _per_agent_calls(n_call, t_call, agents: list) -> dict[str, tuple[int, float]]:
    """``{agent: (N_call, T_call)}`` (checked by :func:`planners.validation.check_calls`) from one value
    or a mapping naming every agent, for each of the two."""
    from ltl_envs.errors import did_you_mean

    for name, value in (("n_call", n_call), ("t_call", t_call)):
        if isinstance(value, Mapping):
            unknown = [a for a in value if a not in agents]
            if unknown:
                raise ParameterError(f"{name} names unknown agent(s) {unknown}{did_you_mean(str(unknown[0]), agents)}")
            absent = [a for a in agents if a not in value]
            if absent:
                raise ParameterError(f"{name} gives no value for agent(s) {absent}")

    def pick(value, a):
        return value[a] if isinstance(value, Mapping) else value

    if not isinstance(n_call, Mapping) and not isinstance(t_call, Mapping):
        one = check_calls(n_call, t_call)
        return {a: one for a in agents}
    return {a: check_calls(pick(n_call, a), pick(t_call, a), where=f" for agent {a!r}") for a in agents}
