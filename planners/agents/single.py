"""Agents that drive a single-robot ``ltl_envs`` env: the planner baseline and a random policy (thesis Alg. 5–6).

:class:`PlannerAgent` is the thesis's hybrid controller (Alg. 5–6): the model-checking planner
(:func:`planners.plan`, Alg. 1–3) computes a discrete plan — a lasso of region-graph nodes, with
action steps when the scenario has an action model (Sec. 3.4) — and the continuous navigation
controller of :mod:`ltl_envs.world.control` (eq. 2.12 for unicycles) executes it:

- the robot drives toward the next region of the plan, through the door between the regions
  (:func:`~ltl_envs.world.control.waypoints_between`);
- a robot that starts in free space among regions that lie in it (``partition=False``, e.g.
  ``ltl_envs/Zones-v0``) plans from the node :data:`FREE_START` (label ∅, the env's first letter)
  with an edge into every region it can reach entering no other region
  (:func:`~ltl_envs.world.control.free_space_path`, weight = the path's length), and drives along
  that path into the plan's first region;
- it switches to the following step as soon as the env labels it in that region (with footprint
  membership, once its whole disk is inside; the region-graph edge is
  realised, Def. 2.3);
- when the next step is an action at the current region, it performs the action;
- after the prefix it loops the suffix forever.

The agent plans exactly first. When the task is infeasible it plans in the relaxed product
(Ch. 3, Def. 3.1) with ``alpha`` and executes the least-violating plan; an infeasible hard/soft
task goes to the safety-ensured product (Def. 3.3–3.4), which never relaxes the hard part.

On an env that senses (a partially-known workspace, Sec. 3.3: ``info["sensed"]`` is present) the
agent plans *online* (:class:`planners.online.OnlinePlanner`) on the robot's initial belief
(``env.unwrapped.initial_belief()``) with the same per-robot loop :class:`TeamPlannerAgent` runs
per agent (:class:`planners.online.loop.OnlineMember`): the planner observes every step (so the
T_call rule of Alg. 17 fires on quiet steps too), revises locally or re-optimises (Alg. 11–14,
17), is told every region the robot enters (off the plan: it re-plans from there), and the robot
follows its ``next_goal()``; a hard part that becomes impossible on the belief stops the robot
where it is (:attr:`PlannerAgent.infeasible`).

:class:`RandomAgent` samples the env's action space (the baseline a learner must beat).

Both have ``reset(obs, info)`` and ``act(obs, info) -> action``. The continuous controller is
:class:`planners.agents.control.RegionController`, shared with
:class:`~planners.agents.team.TeamPlannerAgent`, which drives a PettingZoo team env.
"""

from __future__ import annotations

import copy
import time
from typing import Any, Hashable

import numpy as np

from ltl_envs.errors import AbstractionError, ParameterError, UnknownNameError

from ..validation import check_alpha, check_calls, check_gamma, check_method
from ..online.loop import EpisodeClock, OnlineMember
from ..scenario_fts import env_task, initial_node, plan_or_relax, scenario_fts, start_region
from .control import RegionController, format_move

__all__ = ["PlannerAgent", "RandomAgent", "FREE_START"]

#: the FTS node of a start in free space (regions in free space; module docstring)
FREE_START = "free space (start)"

#: times a refused action (``info["action_failed"]``) is retried before the plan moves on
_ACTION_RETRIES = 3


class PlannerAgent:
    """The model-checking planner's plan executed by the hybrid controller (thesis Alg. 5–6).

    Parameters
    ----------
    env : gymnasium.Env
        An ``ltl_envs`` env (``env.unwrapped`` exposes ``scenario``, ``sim``, ``buchi``).
    gamma : float
        Weight of the suffix cost in the plan cost prefix + γ·suffix (eq. 2.10).
    alpha : float
        Weight of the violation distance in the relaxed product (eq. 3.4) or of the soft part's
        in the hard/soft product (eq. 3.14), used only when the task is infeasible (exact
        planning raised :class:`~ltl_envs.errors.InfeasibleTaskError`). The default, 100, makes
        one flipped proposition dearer than crossing the built-in workspaces, so the agent
        satisfies as much of an infeasible task as it can rather than idling (in
        OfficeInfeasible it still fetches the red ball: dist_φ = 1, against 2 for α = 10).
    method : str
        Passed to :func:`planners.plan` (``"full"`` builds the whole product).
    online : bool or None
        Plan on the robot's belief and revise as it senses (:mod:`planners.online`). None (the
        default): online iff the env senses (``info["sensed"]`` at reset; without an ``info``, iff
        the scenario's knowledge is partial). Offline planning on a full-knowledge env is as before.
    n_call, t_call : int, float
        The online planner's re-optimisation rule (Alg. 17 lines 13-15): after ``n_call`` belief
        changes, or ``t_call`` seconds since the last optimal search if the belief changed since
        (an integer >= 1 and a number > 0; ``t_call=inf`` switches the time rule off).
    clock : callable, optional
        The online planner's time source; default: the episode's simulated time (steps × ``dt``,
        :meth:`sim_time`), so runs are reproducible and ``plan_history`` is in episode seconds.

    Attributes
    ----------
    plan : Plan or None
        The current plan (after :meth:`reset`).
    stats : dict
        ``plan_s`` (planning wall time, s), ``relaxed`` (bool), ``replans`` (plans after the
        first), ``initial`` (the initial FTS node), ``fts_nodes``, ``fts_edges``, ``composed``
        (whether the action model was composed in) and ``planner`` (the plan's own ``stats``:
        product sizes, times); online also ``online`` (True) and the planner's counters
        (``revisions``, ``reoptimisations``, ...).
    planner : OnlinePlanner or None
        The online planner of the episode (online mode only).
    member : OnlineMember or None
        The online loop driving it (online mode only): ``events`` (changes of belief and
        re-optimisations), ``strays`` (regions entered off the plan), ``belief``.
    infeasible : Infeasibility or None
        Set when the hard part became impossible on the belief mid-episode; the robot then holds
        in its region until the next reset (``stats["infeasible"]``). See :mod:`planners.online.loop`.
    plan_history : list of (float, float)
        ``(time s, plan cost)`` per plan adopted: online, the planner's history; offline, the one plan.

    Notes
    -----
    Every plan step is realised by at least one env step: a move by the steps it takes to enter
    the next region, a stay (self-loop) by one step holding still, an action by one step with
    the discrete action. A refused action (``info["action_failed"]``) is retried up to
    ``_ACTION_RETRIES`` times. If the robot does not reach the next region within
    ``_STUCK_STEPS`` steps, the route is recomputed through the current region's free point.

    Examples
    --------
    >>> import gymnasium, ltl_envs
    >>> env = gymnasium.make("ltl_envs/OfficeDeliver-v0")
    >>> obs, info = env.reset(seed=0)
    >>> agent = PlannerAgent(env)
    >>> agent.reset(obs, info)
    >>> agent.plan_regions
    ['r1', 'c1', 'c2', 'r5', 'c2', 'r2', 'c2', 'c1', 'r1']
    >>> for _ in range(300):
    ...     obs, reward, terminated, truncated, info = env.step(agent.act(obs, info))
    >>> info["accepting_visits"] > 0, info["violation"]
    (True, False)
    >>> env.close()
    """

    def __init__(self, env, *, gamma: float = 1.0, alpha: float = 100.0, method: str = "full",
                 online: bool | None = None, n_call: int = 3, t_call: float = 60.0, clock=None) -> None:
        self.env = env
        if getattr(getattr(env, "unwrapped", env), "tracking", None) == "ldba":
            raise ParameterError("PlannerAgent does not drive tracking='ldba' envs yet (it would never choose "
                                 "the ε-jump, so it would get no accepting visits); use tracking='auto'")
        self.gamma = check_gamma(gamma)
        self.alpha = check_alpha(alpha)
        self.method = check_method(method)
        if online is not None and not isinstance(online, (bool, np.bool_)):
            raise ParameterError(f"online must be True, False or None (online iff the env senses), got {online!r}")
        self._online_arg = online
        self.online = False
        self.n_call, self.t_call = check_calls(n_call, t_call)
        if clock is not None and not callable(clock):
            raise ParameterError(f"clock must be None (simulated time) or a callable returning seconds, got {clock!r}")
        self.clock = clock
        self.planner = None
        self.member = None
        self._clock = None  # the episode's EpisodeClock (online)
        self.plan = None
        self.stats: dict[str, Any] = {"replans": 0}
        self._fts = None
        self._fts_key = None
        self._composed = False
        self._action_index: dict[str, int] = {}
        self._plan_key = None
        self._sound_key = None
        self._prefix: list[Hashable] = []
        self._suffix: list[Hashable] = []

    # ------------------------------------------------------------------ properties
    @property
    def _u(self):
        return self.env.unwrapped

    @property
    def workspace(self):
        return self._u.scenario.workspace

    @property
    def robot(self):
        """The spec of the controlled robot as simulated (dynamics may be overridden by the env)."""
        sim = getattr(self._u, "sim", None)
        if sim is not None and getattr(sim, "robots", None):
            return sim.robots[0]
        return self._u.scenario.robots[0]

    @property
    def relaxed(self) -> bool:
        return bool(self.stats.get("relaxed", False))

    # ------------------------------------------------------------------ abstraction
    def _check_sound(self) -> None:
        """Refuse a region graph that is not a sound abstraction of the robot (Def. 2.3; once per
        scenario and radius): :class:`~ltl_envs.errors.AbstractionError` naming the regions and why."""
        from ltl_envs.world.control import abstraction_problems

        scen = self._u.scenario
        radius = float(self.robot.radius)
        key = (id(scen), radius)
        if getattr(self, "_sound_key", None) == key and getattr(self, "_sound_owner", None) is scen:
            return
        problems = abstraction_problems(scen.workspace, radius)
        if problems:
            raise AbstractionError(
                f"PlannerAgent: the region graph of scenario {scen.name!r} is not a sound abstraction for its "
                f"robot (radius {radius:g}), so a plan on it would not be executed: "
                + "; ".join(why for _, why in problems)
                + ". Widen the free space there or remove the region")
        self._sound_key = key
        self._sound_owner = scen  # held, so that a later scenario (a new layout) never reuses its id

    def _build_fts(self):
        """Region graph for the robot's radius (Def. 2.3), composed with the action model
        (:func:`planners.scenario_fts.scenario_fts`)."""
        scen = self._u.scenario
        radius = float(self.robot.radius)
        key = (id(scen), radius)
        if self._fts_key == key and getattr(self, "_fts_owner", None) is scen:
            return self._base_fts
        fts = scenario_fts(scen, radius)
        self._composed = bool(fts.graph["composed"])
        actions = tuple(getattr(scen, "actions", ()) or ()) if self._composed else ()
        self._action_index = {a.name: k + 1 for k, a in enumerate(actions)}
        self._fts, self._fts_key = fts, key
        self._base_fts = fts  # self._fts is the FTS planned on (with a FREE_START node, see reset)
        self._fts_owner = scen
        self.stats["fts_nodes"] = fts.number_of_nodes()
        self.stats["fts_edges"] = fts.number_of_edges()
        self.stats["composed"] = self._composed
        return fts

    # ------------------------------------------------------------------ planning
    def _task(self, spec):
        """What to plan: the scenario's hard/soft ``TaskSpec`` when it has parts, else the env's Büchi automaton."""
        return spec if getattr(spec, "combined", None) else self._u.buchi

    def _solve(self, fts, initial, spec):
        """(plan, relaxed) of :func:`planners.scenario_fts.plan_or_relax` for the env's task."""
        return plan_or_relax(fts, initial, self._task(spec), gamma=self.gamma, alpha=self.alpha, method=self.method,
                             translator=getattr(self._u, "translator", "own"))

    @property
    def plan_history(self) -> list[tuple[float, float]]:
        if self.planner is not None:
            return list(self.planner.history)
        return [] if self.plan is None else [(0.0, float(self.plan.cost))]

    def _senses(self, info: dict | None) -> bool:
        if self._online_arg is not None:
            return bool(self._online_arg)
        if info is not None:
            return "sensed" in info
        knowledge = getattr(self._u.scenario, "knowledge", None)
        return knowledge is not None and not knowledge.complete

    def reset(self, obs: dict, info: dict | None = None) -> None:
        """Plan for the env's current task from the region the robot stands in (or the nearest).

        Offline, the plan is cached: a reset with the same task and initial region reuses it.
        Online, every episode starts again from the initial belief, which takes in the reset's
        ``info["sensed"]``; without ``info``, the first :meth:`act` takes in its info as step 0.
        """
        self.online = self._senses(info)
        if self.online:
            return self._reset_online(obs, info)
        self.planner = self.member = None
        self._check_sound()
        fts = self._build_fts()
        state = np.asarray(obs["state"] if isinstance(obs, dict) else self._u.sim.state(0), dtype=float)
        state = state.reshape(-1)[:3]
        k0 = start_region(self.workspace, state[:2])
        region = self.workspace.region_names[k0]
        # the switch follows the env's region membership rule (footprint hysteresis, issue 10)
        rule = getattr(getattr(self._u, "membership", None), "rule", "center")
        self._ctl = RegionController(self.workspace, self.robot, rule=rule)
        inside = self._ctl.start(state) >= 0
        self._free_routes = {}
        start_key = None
        if not inside and not self.workspace.partition and not self._composed:
            fts, self._free_routes = self._free_start_fts(fts, state[:2])
            self._fts = fts
            initial = FREE_START
            start_key = (round(float(state[0]), 9), round(float(state[1]), 9))
        else:
            self._fts = fts
            initial = initial_node(fts, self._u.scenario, region)
        spec = env_task(self.env)
        key = (spec, self._fts_key, initial, start_key, self.gamma, self.alpha, self.method)
        if key != self._plan_key:
            t0 = time.perf_counter()
            self.plan, relaxed = self._solve(fts, initial, spec)
            self.stats["plan_s"] = time.perf_counter() - t0
            self.stats["relaxed"] = relaxed
            self.stats["initial"] = initial
            if self._plan_key is not None:
                self.stats["replans"] += 1
            self._plan_key = key
            self.stats["planner"] = dict(getattr(self.plan, "stats", None) or {})
        self._prefix = list(self.plan.prefix)
        self._suffix = list(self.plan.suffix)
        if not self._prefix or self._prefix[0] != initial:
            self._prefix.insert(0, initial)
        self._k = 0
        self._pending_action = None
        self._retries = 0
        # in free space (a partition's gap) the plan starts at the nearest region: drive into it first
        self._enter_first = None if inside or initial == FREE_START else k0

    def _free_start_fts(self, fts, xy):
        """``fts`` with the node :data:`FREE_START` (label ∅, a self-loop) and an edge into every
        region reachable from ``xy`` entering no other region; and those routes by region name."""
        from ltl_envs.world.control import free_space_path, path_length

        ws, r = self.workspace, float(self.robot.radius)
        g = fts.copy()
        g.add_node(FREE_START, label=frozenset(), center=(float(xy[0]), float(xy[1])))
        g.add_edge(FREE_START, FREE_START, weight=0.0)
        routes = {}
        for k, name in enumerate(ws.region_names):
            route = free_space_path(ws, xy, k, r)
            if route is not None:
                routes[name] = route
                g.add_edge(FREE_START, name, weight=path_length(xy, route))
        return g, routes

    # ------------------------------------------------------------------ online (Sec. 3.3)
    def _reset_online(self, obs: dict, info: dict | None) -> None:
        """A fresh :class:`planners.online.loop.OnlineMember` (the loop TeamPlannerAgent runs per
        agent) on the initial belief, which takes in the reset's ``info`` as step 0."""
        from ltl_envs.world.knowledge import Belief

        u = self._u
        self._check_sound()
        if tuple(getattr(u.scenario, "actions", ()) or ()):
            raise ParameterError(f"online planning does not handle action models yet, and "
                                 f"{u.scenario.name!r} has actions; pass online=False")
        belief = u.initial_belief() if hasattr(u, "initial_belief") else \
            Belief.from_workspace(self.workspace, float(self.robot.radius))
        state = np.asarray(obs["state"] if isinstance(obs, dict) else u.sim.state(0), dtype=float).reshape(-1)[:3]
        k0 = start_region(self.workspace, state[:2])
        region = self.workspace.region_names[k0]
        task = self._task(env_task(self.env))
        # the first act takes in its info at step 0 unless the reset took one (``info["sensed"]``
        # reports only what is new: the reset's report never comes again)
        if self._clock is None:
            self._clock = EpisodeClock(getattr(u, "dt", 1.0))
        self._clock.reset(took_infos=bool(info))
        clock = self.clock if self.clock is not None else self.sim_time
        rule = getattr(getattr(u, "membership", None), "rule", "center")
        self._ctl = RegionController(self.workspace, self.robot, rule=rule)
        inside = self._ctl.start(state) >= 0
        t0 = time.perf_counter()
        self.member = OnlineMember(str(getattr(self.robot, "name", "robot")), task, belief, region, self._ctl,
                                   transfer=False, clock=clock, qualified=False, alpha=self.alpha,
                                   gamma=self.gamma, method=self.method, n_call=self.n_call, t_call=self.t_call,
                                   translator=getattr(u, "translator", "own"))
        self.member.entered_first = inside
        self.planner = self.member.planner
        self.plan = self.planner.plan  # the initial plan (kept if the reset's report stops the robot)
        if info:
            self.member.observe(info, 0)
        self.stats.update({"plan_s": time.perf_counter() - t0, "initial": region, "online": True,
                           "fts_nodes": self.planner.fts.number_of_nodes(),
                           "fts_edges": self.planner.fts.number_of_edges(), "composed": False})
        self._fts, self._fts_key = self.planner.fts, None  # the believed FTS (kept up to date)
        self._composed = False
        self._sync_online()
        self._prefix, self._suffix = list(self.plan.prefix), list(self.plan.suffix)
        self._k = 0
        self._pending_action = None
        self._retries = 0
        self._enter_first = None

    def sim_time(self) -> float:
        """Simulated seconds of the episode: the steps acted on since :meth:`reset` x ``dt``
        (the online planner's default clock)."""
        return 0.0 if self._clock is None else self._clock.seconds()

    def _sync_online(self) -> None:
        m, p = self.member, self.planner
        if m.infeasible is None:  # a stopped planner's run is stale: keep the last plan
            self.plan = p.plan
            self.stats["planner"] = dict(self.plan.stats)
        self.stats["relaxed"] = p.mode != "exact"
        self.stats.update(p.stats)
        self.stats["strays"] = m.strays
        self.stats["infeasible"] = m.infeasible is not None

    def _act_online(self, obs: dict, info: dict | None):
        """The member's step: take in ``info``, then move. The first act after a reset that took
        an info skips it (the same report, taken in by reset); after ``reset(obs)`` alone it is
        taken in as step 0."""
        state = np.asarray(obs["state"] if isinstance(obs, dict) else obs, dtype=float).reshape(-1)[:3]
        step = self._clock.advance()
        if step is not None:
            self.member.observe(info or {}, step)
        move = self.member.act(state, self._ctl.region(state))
        self._sync_online()
        return self._format(move)

    @property
    def infeasible(self):
        """Online: the :class:`~planners.online.loop.Infeasibility` record if the planner found the
        hard part impossible on the belief mid-episode (the robot then holds where it is until the
        next reset), else None. Always None offline (an infeasible hard part raises at reset)."""
        return None if self.member is None else self.member.infeasible

    # ------------------------------------------------------------------ run of the plan
    def node(self, k: int) -> Hashable:
        """The k-th node of the infinite run prefix · suffix^ω."""
        n = len(self._prefix)
        if k < n:
            return self._prefix[k]
        if not self._suffix:
            return self._prefix[-1]
        return self._suffix[(k - n) % len(self._suffix)]

    def _region(self, node) -> str:
        return node[0] if self._composed else node

    def _action(self, node):
        return node[2] if self._composed else None

    @property
    def plan_regions(self) -> list[str]:
        """Region names of the prefix then one round of the suffix (consecutive repeats merged)."""
        out: list[str] = []
        nodes = (list(self.plan.prefix) + list(self.plan.suffix)) if self.online \
            else list(self._prefix) + list(self._suffix)
        for node in nodes:
            r = self._region(node)
            if not out or out[-1] != r:
                out.append(r)
        return out

    # ------------------------------------------------------------------ control
    def _format(self, move: np.ndarray, action: int = 0):
        return format_move(self.env.action_space, move, action)

    def act(self, obs: dict, info: dict | None = None) -> np.ndarray | dict:
        """The next action, in the form of ``env.action_space`` (float32 ``(2,)`` or the Dict).

        A move toward the plan's next region, one step of holding still for a stay, or the
        plan's next action (with zero motion).
        """
        if self.plan is None:
            raise RuntimeError("PlannerAgent.act called before reset(obs, info)")
        if self.online:
            return self._act_online(obs, info)
        state = np.asarray(obs["state"] if isinstance(obs, dict) else obs, dtype=float).reshape(-1)[:3]
        ws = self.workspace
        if self._pending_action is not None:  # the env refused the last action: retry it a few times
            if info and info.get("action_failed", False) and self._retries < _ACTION_RETRIES:
                self._retries += 1
                self._k -= 1
            else:
                self._retries = 0
            self._pending_action = None
        here = self._ctl.region(state)  # the region the env labels (issue 10)
        if self._enter_first is not None:
            if here != self._enter_first:
                return self._format(self._ctl.enter(state, self._enter_first))
            self._enter_first = None
        # walk the run: switch on entering the next region, else act, stay or move
        budget = len(self._prefix) + len(self._suffix) + 2
        for _ in range(budget):
            cur, nxt = self.node(self._k), self.node(self._k + 1)
            rc, rn = self._region(cur), self._region(nxt)
            a = self._action(nxt)
            if rc == FREE_START:  # the start in free space: along the free-space route into the first region
                if rn == rc:
                    self._k += 1
                    return self._format(np.zeros(2))
                if here == ws.region_index(rn):
                    self._k += 1
                    self._ctl.route = None
                    continue
                return self._format(self._ctl.follow_route(state, self._free_routes[rn]))
            if rn == rc:
                if a is not None:  # an action, or its repetition (an action self-loop, e.g. photo again)
                    self._k += 1
                    self._ctl.route = None
                    self._pending_action = a
                    if a not in self._action_index:
                        raise UnknownNameError(f"the plan performs action {a!r}, which the env does not "
                                               f"have (actions: {sorted(self._action_index)})")
                    return self._format(np.zeros(2), self._action_index[a])
                # a stay (motion self-loop): one step holding in the region
                self._k += 1
                self._ctl.route = None
                return self._format(self._ctl.hold(state, rc))
            if here == ws.region_index(rn):  # entered the next region of the plan: switch
                self._k += 1
                self._ctl.route = None
                continue
            return self._format(self._ctl.move(state, rc, rn))
        return self._format(self._ctl.hold(state, self._region(self.node(self._k))))


class RandomAgent:
    """Uniformly random actions from the env's action space, seeded (``reset``/``act`` like PlannerAgent)."""

    def __init__(self, env, seed: int | None = None) -> None:
        self.env = env
        self.space = copy.deepcopy(env.action_space)  # own RNG: do not reseed the env's space
        self.space.seed(seed)
        self.plan = None
        self.stats: dict[str, Any] = {}

    def reset(self, obs: dict, info: dict | None = None) -> None:
        """Nothing to prepare (kept for the common agent interface)."""

    def act(self, obs: dict, info: dict | None = None) -> np.ndarray | dict:
        """A uniform sample of the action space."""
        return self.space.sample()
