"""The PettingZoo parallel env of a robot team with local LTL tasks (thesis Ch. 4.1).

One pymunk world (:class:`~ltl_envs.world.sim.Simulation`, all robots in one space, fresh on
every reset) and one :class:`~ltl_envs.envs.monitor.Monitor` per agent over the letters its own
task reads: its own region's propositions and, for a dependent task, the other robots'
propositions it mentions (the trace of T_Θ, eq. 4.3, restricted to those names).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
from collections import deque
from typing import Any, Mapping

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from ltl_envs.envs.rendering import WorldRendering
from ltl_envs.envs.validation import (check_move, check_render_mode, check_render_size, check_reset_arguments,
                                       check_substeps_needed, check_tracking)
from ltl_envs.envs.letters import Letters
from ltl_envs.envs.monitor import Monitor
from ltl_envs.envs.progress import TaskProgress, TaskRewards
from ltl_envs.envs.score import TaskScore, is_cosafe
from ltl_envs.envs.validation import finite_number
from ltl_envs.errors import InvalidActionError, ParameterError, did_you_mean
from ltl_envs.scenarios.team import TeamScenario
from ltl_envs.world.knowledge import Belief
from ltl_envs.world.membership import RegionMembership

__all__ = ["TeamEnv", "start_poses"]

_TWO_PI = 2.0 * math.pi
_EMPTY = frozenset()
_MOVE_SHAPE = (2,)
#: keys ``reset(options=...)`` understands: none
RESET_OPTIONS: tuple[str, ...] = ()


def start_poses(scenario: TeamScenario, rng: np.random.Generator) -> list[tuple[float, float, float]]:
    """The (x, y, heading) of every robot at reset.

    A robot whose ``start`` names regions is placed uniformly in their free part, clear of the
    robots placed before it (:func:`ltl_envs.world.start.sample_starts`: fixed starts first, then
    the sampled ones in order), with its fixed heading or a uniform one; all randomness from
    ``rng`` (the env's seeded generator), so the same seed gives the same poses. Fixed starts
    keep the scenario's ``start`` and ``heading``.
    """
    specs = list(scenario.specs)
    if any(s.regions for s in scenario.starts):
        from ltl_envs.world.start import sample_starts

        specs = sample_starts(scenario.workspace, specs, scenario.starts, rng)
    return [(r.start[0], r.start[1], r.heading) for r in specs]


@functools.lru_cache(maxsize=256)
def _automaton(text: str, tracking: str, translator: str = "own"):
    """(Buchi, tracking, exact) of a task text, translated (``backend=translator``) and tested once per process."""
    from ltl_envs.logic import parse, translate

    formula = parse(text)
    buchi = translate(formula, backend=translator)
    probe = Monitor(buchi, formula=formula, tracking=tracking)
    return buchi, probe.tracking, probe.exact


_SELF = "_."  # stands for "this robot." in a task over its own propositions only


def _robot_automaton(robot: str, text: str, tracking: str, translator: str = "own"):
    """:func:`_automaton` of robot ``robot``'s task; a task over its own propositions only is
    translated once per team for all robots with the same task up to the robot's name (the
    15 robots of ``aerial_ground_v0`` have 3 tasks), and its automaton renamed to ``robot``."""
    from ltl_envs.logic import parse
    from ltl_envs.logic.buchi import Buchi
    from ltl_envs.logic.formula import rename_propositions

    head = f"{robot}."
    formula = parse(text)
    if not formula.props or not all(p.startswith(head) for p in formula.props):
        return _automaton(text, tracking, translator)
    canonical = str(rename_propositions(formula, {p: _SELF + p[len(head):] for p in formula.props}))
    buchi, trk, exact = _automaton(canonical, tracking, translator)
    ap = tuple(head + p[len(_SELF):] for p in buchi.ap)
    return Buchi(ap, buchi.edges, buchi.initial, buchi.accepting, names=buchi.names, formula=text), trk, exact


class TeamEnv(WorldRendering, ParallelEnv):
    """
    ## Description

    Robots of a :class:`~ltl_envs.scenarios.team.TeamScenario` move in one pymunk workspace;
    agent i (its robot's name) has its own task φ_i over robot-qualified propositions
    (``r1.c1``, ``r4.u4p``; thesis eq. 4.1–4.2). Its trace is one letter per step: its own
    label (the propositions its region carries for it) plus the other robots' propositions its
    task mentions. The region a robot stands in is read by the single env's rule
    (:class:`~ltl_envs.world.membership.RegionMembership`, :attr:`membership`): with ``labels="footprint"``
    (default) a region's propositions start to hold when the robot's whole disk is inside it and
    stop when the disk is wholly outside (hysteresis); ``labels="center"`` reads the centre point.
    Robot–robot collisions are on unless the scenario or ``collisions=False``
    turns them off; a confined robot's move that would leave its regions is undone.

    ## Observation space (per agent, fresh arrays every step)

    | key           | space                          | meaning                                           |
    |---------------|--------------------------------|---------------------------------------------------|
    | `state`       | `Box(3,)` float32              | its x, y (m), heading (rad)                       |
    | `label`       | `MultiBinary(len(AP_i))`       | its own label over :meth:`propositions` (AP_i)    |
    | `automaton`   | `MultiBinary(|Q_i|)`           | S_t of its task's automaton                       |
    | `marks`       | `MultiBinary(|Q_i|)`           | O_t of breakpoint tracking (zeros under subset)   |
    | `others`      | `Box((n-1, 2))` float32        | positions of the other robots relative to it, zero when out of sensing range |
    | `others_mask` | `MultiBinary(n-1)`             | 1 where that robot is within its ``sensing_radius`` |

    The other robots are in ``possible_agents`` order without the agent itself; a one-robot team
    has ``others`` of shape (0, 2) and ``others_mask`` an empty ``Box((0,), int8)`` (Gymnasium has
    no ``MultiBinary(0)``).

    ## Global state (PettingZoo ``state()``)

    :meth:`state` is a float32 vector in :attr:`state_space` (a ``Box``): per agent, in
    ``possible_agents`` order, its pose (3: x, y, heading), ``done`` (1), ``label``
    (``len(AP_i)``), ``automaton`` and ``marks`` (``|Q_i|`` each); :meth:`state_layout` gives
    the slices.

    ## Action space (per agent)

    ``Box(low, high, (2,), float32)`` of its robot: (vx, vy) for a single integrator, (v, ω)
    for a unicycle; clipped to the bounds. ``step(actions)`` takes a dict with an action for
    every agent in ``agents`` and no other key (a missing live agent is an error, not a no-op:
    a zero array stops its robot); a key that is not a live agent, a non-dict, a wrong shape or a
    non-finite value raise :class:`~ltl_envs.errors.InvalidActionError` and leave the env unchanged.

    ## Rewards, termination, infos

    Per agent, from its own monitor by the single-robot env's
    :class:`~ltl_envs.envs.progress.TaskProgress` (one per agent): ``violation_reward`` when its task is violated,
    ``success_reward`` when satisfied, else ``accept_reward`` on an accepting visit, plus
    ``step_reward``. An agent whose task is violated or satisfied terminates and leaves
    ``agents``; its robot stops where it is and leaves the physics: its body stays there (pose,
    label and :meth:`state` still report it, renders show it) but collides with nothing, so the
    others pass through it and no contact with it is counted (issue 20). At ``max_cycles`` steps
    every remaining agent is truncated. ``infos[agent]`` has the single-robot env's keys:
    ``violation``, ``satisfied``, ``accepting``, ``accepting_visits``, ``automaton_states``,
    ``label`` (its own label, qualified), ``exact``, ``action_failed`` (always False: team
    scenarios have no action model). At an agent's last step (termination or truncation) it also
    has the single env's ``episode_task`` (its :class:`~ltl_envs.envs.score.TaskScore` summary,
    suffix weight ``task_gamma``) and ``is_success``; at the step that empties ``agents`` every
    agent of that step has ``team_task`` (:meth:`team_task`: ``team_success``,
    ``agents_succeeded``, the sum and max of the task costs, ``collisions``).

    ## Sensing and communication (thesis Sec. 4.2, eq. 3.17, eq. 4.7–4.8, Alg. 16)

    When some robot's knowledge is partial (:attr:`TeamScenario.partial_knowledge`) or
    ``sensing=True``, every agent's infos (at reset and every step) also have ``sensed`` (the
    :class:`~ltl_envs.world.knowledge.Sense` of the changes to its sensed belief: initial belief +
    its own sensing of the regions within its ``sensing_radius``), ``messages`` (the
    :class:`~ltl_envs.world.knowledge.Reply` tuples delivered to it this step), and
    ``messages_sent`` / ``messages_received`` (episode totals of Requests and Replies). Neighbours
    are the live robots within its ``comm_range``, or the scenario's fixed ``neighbours``.
    :meth:`initial_belief`, :meth:`sensed_belief` and :meth:`subscribed` give the beliefs and the
    request of an agent, :meth:`belief_graph` its FTS on a belief (as :meth:`region_graph`). Full-knowledge envs without ``sensing=True`` have none of these keys.

    ## Planner accessors

    :meth:`region_graph` (agent's FTS with qualified labels and the scenario's weights),
    :meth:`region_graphs` (all of them), :attr:`tasks` (agent -> TaskSpec over qualified names),
    :meth:`initial_regions` (agent -> the region it is in now), :meth:`automaton` (agent -> the
    Büchi automaton its monitor tracks).

    ## Translator

    ``translator="own"`` (default) or ``"spot"`` (extra ``ltl-envs[spot]``): the backend of
    :func:`~ltl_envs.logic.translate` for every agent's task, as in :class:`~ltl_envs.envs.LtlEnv`.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "name": "team_v0", "render_fps": 10,
                "is_parallelizable": True}

    def __init__(
        self,
        scenario: TeamScenario | str,
        *,
        max_cycles: int | None = None,
        render_mode: str | None = None,
        collisions: bool | None = None,
        violation_reward: float = -1.0,
        success_reward: float = 1.0,
        accept_reward: float = 1.0,
        step_reward: float = 0.0,
        tracking: str = "auto",
        dt: float | None = None,
        substeps: int = 1,
        render_size: tuple[int, int] = (480, 480),
        sensing: bool | None = None,
        labels: str = "footprint",
        task_gamma: float = 1.0,
        translator: str = "own",
    ) -> None:
        if isinstance(scenario, (str, os.PathLike)):
            from ltl_envs.scenarios.team import load_team_scenario

            scenario = load_team_scenario(scenario)
        elif not isinstance(scenario, TeamScenario):
            raise ParameterError(f"scenario must be a TeamScenario or the name or path of a team scenario file, "
                                 f"got {type(scenario).__name__} {scenario!r:.60}")
        check_render_mode(render_mode, self.metadata["render_modes"])
        from ltl_envs.world.sim import check_dt, check_substeps

        check_tracking(tracking)
        from ltl_envs.logic.translate import check_backend

        self.translator = check_backend(translator, "translator")
        self.rewards_of = TaskRewards.checked(violation_reward, success_reward, accept_reward, step_reward)
        self.render_size = check_render_size(render_size)
        self.substeps = check_substeps(substeps)
        sc = scenario
        self.scenario = sc
        self.render_mode = render_mode
        cycles = sc.max_episode_steps if max_cycles is None else max_cycles
        if isinstance(cycles, bool) or not isinstance(cycles, (int, np.integer)):
            raise ParameterError(f"max_cycles must be an integer of at least 1 or None, got "
                                 f"{type(cycles).__name__} {cycles!r}")
        self.max_cycles = int(cycles)
        if self.max_cycles < 1:
            raise ParameterError(f"max_cycles must be at least 1, got {max_cycles}")
        if collisions is not None and not isinstance(collisions, (bool, np.bool_)):
            raise ParameterError(f"collisions must be True, False or None (the scenario's setting), got "
                                 f"{type(collisions).__name__} {collisions!r:.60}")
        self.collisions = sc.collisions if collisions is None else bool(collisions)
        self.dt = check_dt(sc.dt if dt is None else dt)
        check_substeps_needed(sc.specs, self.dt, sc.name)
        self.metadata = dict(self.metadata, render_fps=max(1, int(round(1.0 / self.dt))))

        self.possible_agents = list(sc.agents)
        n = self.n_robots = len(self.possible_agents)
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self.propositions_all: tuple[str, ...] = sc.propositions  # AP_N: bit order of the letters
        mask = Letters((), self.propositions_all, owner="team").letter  # label set -> letter bits
        ws = sc.workspace
        nreg = len(ws.regions)
        # issue 20: the single env's region membership (ltl_envs.world.membership, the same object
        # LtlEnv keeps): footprint hysteresis by default, or the centre point with labels="center"
        self.membership = RegionMembership(ws, [r.spec.radius for r in sc.robots], rule=labels)
        self.labels = labels

        self.tasks = {r.name: r.task for r in sc.robots}
        self._monitors: list[Monitor] = []
        self._progress: list[TaskProgress] = []   # robot -> its task progress (ltl_envs.envs.progress)
        self._region_bits: list[list[int]] = []    # robot -> region (index -1 = free) -> letter bits
        self._label_arrays: list[list[np.ndarray]] = []
        self._label_sets: list[list[frozenset]] = []
        self._read_masks: list[int] = []
        self._allowed: list[frozenset[int] | None] = []
        obs_spaces, act_spaces = {}, {}
        gamma = finite_number(task_gamma, "task_gamma")
        self._cosafe: list[bool] = []
        xmin, ymin, xmax, ymax = ws.bounds
        span = max(xmax - xmin, ymax - ymin)
        for r in sc.robots:
            own_index = {p: k for k, p in enumerate(r.propositions)}
            bits, arrays, sets = [], [], []
            for k in list(range(nreg)) + [-1]:
                props = frozenset(f"{r.name}.{p}" for p in r.labels[k]) if k >= 0 else _EMPTY
                bits.append(mask(props))
                arr = np.zeros(len(r.propositions), dtype=np.int8)
                arr[[own_index[p] for p in props]] = 1
                arrays.append(arr)
                sets.append(props)
            self._region_bits.append(bits)
            self._label_arrays.append(arrays)
            self._label_sets.append(sets)
            text = r.task.combined
            buchi, trk, exact = _robot_automaton(r.name, text, tracking, self.translator)
            self._monitors.append(Monitor(buchi, self.propositions_all, tracking=trk, exact=exact))
            q = buchi.n_states
            self._progress.append(TaskProgress(self.rewards_of, q, score=TaskScore(gamma)))
            self._cosafe.append(is_cosafe(buchi))
            self._read_masks.append(mask(buchi.ap))
            self._allowed.append(frozenset(r.regions) if r.confined else None)
            obs_spaces[r.name] = spaces.Dict({
                "state": spaces.Box(np.array([xmin, ymin, -math.pi], np.float32),
                                    np.array([xmax, ymax, math.pi], np.float32), (3,), np.float32),
                "label": spaces.MultiBinary(len(r.propositions)),
                "automaton": spaces.MultiBinary(q),
                "marks": spaces.MultiBinary(q),
                "others": spaces.Box(-span, span, (n - 1, 2), np.float32),
                # a one-robot team: an empty mask (MultiBinary(0) is refused by Gymnasium)
                "others_mask": spaces.MultiBinary(n - 1) if n > 1 else spaces.Box(0, 1, (0,), np.int8),
            })
            act_spaces[r.name] = spaces.Box(r.spec.action_low, r.spec.action_high, (2,), np.float32)
        self.observation_spaces = obs_spaces
        self.action_spaces = act_spaces
        self._others = [tuple(j for j in range(n) if j != i) for i in range(n)]
        self._sense2 = [r.spec.sensing_radius ** 2 for r in sc.robots]
        self._bounds = (xmin, ymin, xmax, ymax)
        self._region_at = ws.region_at
        self._moves = np.zeros((n, 2))
        self._bounds_any_confined = any(a is not None for a in self._allowed)
        if sensing is not None and not isinstance(sensing, (bool, np.bool_)):
            raise ParameterError(f"sensing must be True, False or None (sense when some robot's knowledge is "
                                 f"partial), got {type(sensing).__name__} {sensing!r}")
        self.sensing = sc.partial_knowledge if sensing is None else bool(sensing)
        self._knowledge = self._make_knowledge() if self.sensing else None
        self._state_layout, self.state_space = self._make_state_space()
        self.collision_count = 0

        self.agents: list[str] = []
        self.sim = None
        self._np_random = None
        self._renderer = None  # an EnvRenderer on the first render()
        self._trail: deque | None = None

    # ------------------------------------------------------------------ PettingZoo API
    def observation_space(self, agent: str) -> spaces.Space:
        """``agent``'s observation space; :class:`~ltl_envs.errors.UnknownNameError` for no such agent."""
        space = self.observation_spaces.get(agent) if isinstance(agent, str) else None
        if space is None:
            self._agent_index(agent)
        return space

    def action_space(self, agent: str) -> spaces.Space:
        """``agent``'s action space; :class:`~ltl_envs.errors.UnknownNameError` for no such agent."""
        space = self.action_spaces.get(agent) if isinstance(agent, str) else None
        if space is None:
            self._agent_index(agent)
        return space

    def reset(self, seed: int | None = None, options: dict | None = None):
        """Rebuild the world (fresh pymunk space) and every agent's monitor with σ_0.

        ``seed``: None or an integer >= 0; ``options``: None or a dict (else
        :class:`~ltl_envs.errors.ParameterError`). The team env has no reset options: a key is
        reported by a ``UserWarning`` and not used (PettingZoo's API test resets with
        ``options={"options": 1}``, so a refusal would fail PettingZoo's own conformance test).
        """
        from ltl_envs.world.sim import Simulation

        check_reset_arguments(seed, options, RESET_OPTIONS, unknown="warn")
        if seed is not None or self._np_random is None:
            self._np_random, _ = seeding.np_random(seed)
        sc = self.scenario
        poses = start_poses(sc, self._np_random)
        specs = [dataclasses.replace(r.spec, start=(x, y), heading=h) for r, (x, y, h) in zip(sc.robots, poses)]
        self.sim = Simulation(sc.workspace, specs, dt=self.dt, substeps=self.substeps)
        self.collision_count = 0
        self._robot_shapes = self._shapes_of_robots()
        if not self.collisions:
            import pymunk

            no_robot_contacts = pymunk.ShapeFilter(group=1)  # shapes of one group never collide
            for shape in self.sim.space.shapes:
                if shape.body.body_type == pymunk.Body.DYNAMIC:
                    shape.filter = no_robot_contacts
        else:  # issue 20: count robot-robot contacts (team_task["collisions"])
            self._watch_contacts()
        self.agents = list(self.possible_agents)
        self._live = [True] * self.n_robots
        self._cycles = 0
        self._read_poses()
        self._regions = self.membership.reset([(x, y) for x, y, _ in self._poses])
        if self.sensing:
            self._sensed, self._inbox = self._knowledge.reset(self._poses)
        letter = self._letter()
        for progress, monitor, mask, cosafe, (x, y, _) in zip(self._progress, self._monitors, self._read_masks,
                                                              self._cosafe, self._poses):
            progress.reset(monitor, letter & mask, (x, y), cosafe=cosafe)
        self._frames_reset()
        agents = self.agents
        obs = self._observations(agents)
        infos = {a: self._info(self._index[a]) for a in agents}
        if self.sensing:
            self._knowledge_infos(infos)
        return obs, infos

    def step(self, actions: dict[str, Any]):
        """Move every live robot by its action for ``dt``; each agent's monitor reads its letter."""
        sim = self.sim
        if sim is None:
            raise RuntimeError("call reset() before step()")
        agents = self.agents
        if not agents:
            return {}, {}, {}, {}, {}
        index, live = self._index, self._live
        if actions.__class__ is not dict and not isinstance(actions, Mapping):
            raise InvalidActionError(f"expected a dict {{agent: action}} over the live agents {agents}, got "
                                     f"{type(actions).__name__} {actions!r:.80}")
        moves = self._moves
        moves.fill(0.0)
        for agent, a in actions.items():
            i = index.get(agent)
            if i is None or not live[i]:
                hint = did_you_mean(agent, agents) if i is None else ""
                raise InvalidActionError(f"action for {agent!r}, which is not a live agent{hint} (agents: {agents})")
            if not (a.__class__ is np.ndarray and a.shape == _MOVE_SHAPE and a.dtype.kind == "f"):
                a = check_move(a, _MOVE_SHAPE, f"the action of {agent!r}")
            moves[i] = a
        if len(actions) != len(agents):  # every key is a distinct live agent: some are missing
            missing = [a for a in agents if a not in actions]
            raise InvalidActionError(f"no action for the live agent(s) {missing}; step() needs one for every "
                                     f"agent in env.agents (a zero array stops its robot)")
        before = self._poses
        if self.collisions:
            self._touched = set(self._touching)
        try:
            sim.step(moves)
        except InvalidActionError:  # a non-finite float array (the fast path above does not look)
            bad = next((a for a in agents if not np.isfinite(moves[index[a]]).all()), None)
            if bad is None:
                raise
            raise InvalidActionError(f"the action of {bad!r} must be finite, got {moves[index[bad]].tolist()}") from None
        if self.collisions:  # a pair counts once when it touches in a step after a step it did not
            self.collision_count += len(self._touched - self._touched_before)
            self._touched_before = self._touched
        self._read_poses()
        poses = self._poses
        if self._bounds_any_confined:  # confinement is physical: the centre's region, whatever ``labels``
            allowed, region_at = self._allowed, self._region_at
            for i in range(self.n_robots):
                ok = allowed[i]
                if ok is not None and region_at(poses[i][0], poses[i][1]) not in ok:  # undo the move out
                    x, y, _ = before[i]
                    sim.set_state(i, x, y)
                    poses[i] = before[i]
        self._regions = self.membership.update([(x, y) for x, y, _ in poses])
        if self.sensing:
            self._sensed, self._inbox = self._knowledge.step([index[a] for a in agents], self._poses)
        letter = self._letter()
        self._cycles += 1
        truncate = self._cycles >= self.max_cycles
        rewards, terms, truncs, infos = {}, {}, {}, {}
        progress, masks = self._progress, self._read_masks
        for agent in agents:
            i = index[agent]
            rewards[agent], done = progress[i].advance(letter & masks[i])
            terms[agent] = done
            truncs[agent] = truncate and not done
            infos[agent] = info = self._info(i)
            x, y, _ = poses[i]
            progress[i].record(info, (x, y), done or truncate)  # its task score; the summary at its last step
            if done:
                live[i] = False
                self._retire(i)
        if self.sensing:
            self._knowledge_infos(infos)
        obs = self._observations(agents)
        self.agents = [] if truncate else [a for a in agents if live[index[a]]]
        if not self.agents:  # the last live agents' final step: the team's score
            team = self.team_task()
            for agent in agents:
                infos[agent]["team_task"] = team
        self._frames_step()
        return obs, rewards, terms, truncs, infos

    # ------------------------------------------------------------------ internals
    def _retire(self, i: int) -> None:
        """Robot ``i``'s episode has ended: its body stays where it stopped but collides with nothing
        (shape filter without categories), so the others pass through it (issue 20)."""
        import pymunk

        retired = pymunk.ShapeFilter(categories=0)  # in no category: no shape's mask lets it collide
        for shape in self._robot_shapes[i]:
            shape.filter = retired

    def _read_poses(self) -> None:
        """Poses (x, y, heading wrapped to [-π, π)) of every robot, as Python floats (the regions are
        :attr:`membership`'s, updated by the caller)."""
        poses = self.sim.states().tolist()
        for p in poses:
            p[2] = (p[2] + math.pi) % _TWO_PI - math.pi
        self._poses = poses

    def _shapes_of_robots(self) -> list[list]:
        """The pymunk shapes of every robot of the new world, in robot order (the space's dynamic
        bodies, in the order the Simulation added them)."""
        import pymunk

        bodies = [b for b in self.sim.space.bodies if b.body_type == pymunk.Body.DYNAMIC]
        if len(bodies) != self.n_robots or any(
                tuple(b.position) != self.sim.position(i) for i, b in enumerate(bodies)):  # pragma: no cover
            raise RuntimeError("internal: the pymunk space's dynamic bodies are not the robots in order")
        return [list(b.shapes) for b in bodies]

    def _watch_contacts(self) -> None:
        """pymunk callbacks on contacts between robot shapes of the new world: the robots' bodies are
        the space's dynamic bodies, in the order the Simulation added them (robot order)."""
        space = self.sim.space
        shapes = [s[0] for s in self._robot_shapes]
        self._robot_of = {id(sh): i for i, sh in enumerate(shapes)}
        self._touching: set = set()      # robot pairs in contact now (begin adds, separate removes)
        self._touched: set = set()       # pairs in contact at some time during this step
        self._touched_before: set = set()
        kind = shapes[0].collision_type  # every robot shape has the Simulation's robot collision type
        space.on_collision(kind, kind, begin=self._contact_begins, separate=self._contact_ends)

    def _pair(self, arbiter, space) -> frozenset | None:
        """The robot indices of a contact in the current world (None for a previous episode's space)."""
        if self.sim is None or space is not self.sim.space:
            return None
        a, b = arbiter.shapes
        return frozenset((self._robot_of[id(a)], self._robot_of[id(b)]))

    def _contact_begins(self, arbiter, space, data) -> None:
        """pymunk's ``begin`` callback of robot-robot contacts (every substep's)."""
        pair = self._pair(arbiter, space)
        if pair is not None:
            self._touching.add(pair)
            self._touched.add(pair)

    def _contact_ends(self, arbiter, space, data) -> None:
        """pymunk's ``separate`` callback of robot-robot contacts."""
        pair = self._pair(arbiter, space)
        if pair is not None:
            self._touching.discard(pair)

    # ------------------------------------------------------------------ scores (issue 20)
    def task_scores(self) -> dict[str, dict[str, Any]]:
        """Every agent's :class:`~ltl_envs.envs.score.TaskScore` summary of the episode so far
        (an agent that has left: its final one), in ``possible_agents`` order."""
        return {a: p.score.summary() for a, p in zip(self.possible_agents, self._progress)}

    def team_task(self) -> dict[str, Any]:
        """The team's score of the episode so far: ``infos[a]["team_task"]`` at the last step.

        ``team_success`` (every agent's ``is_success``), ``agents_succeeded`` (how many),
        ``agent_success`` (agent -> bool), ``n_agents``, ``task_cost_steps_sum`` /
        ``task_cost_steps_max`` and ``task_cost_m_sum`` / ``task_cost_m_max`` over the agents'
        ``task_cost_steps`` / ``task_cost_m`` (None when some agent has none: it never accepted,
        or a recurrence task accepted once), ``collisions`` (robot-robot contact begins this
        episode; 0 with collisions off) and ``steps`` (env steps so far).
        """
        scores = self.task_scores()
        ok = {a: bool(s["is_success"]) for a, s in scores.items()}
        out: dict[str, Any] = {
            "team_success": all(ok.values()),
            "agents_succeeded": sum(ok.values()),
            "agent_success": ok,
            "n_agents": self.n_robots,
        }
        for key in ("task_cost_steps", "task_cost_m"):
            costs = [s[key] for s in scores.values()]
            missing = None in costs
            out[f"{key}_sum"] = None if missing else float(sum(costs))
            out[f"{key}_max"] = None if missing else float(max(costs))
        out["collisions"] = self.collision_count
        out["steps"] = self._cycles
        return out

    # ------------------------------------------------------------------ global state (issue 20)
    def _make_state_space(self):
        """The layout of :meth:`state` (agent -> slices) and its Box."""
        xmin, ymin, xmax, ymax = self._bounds
        low, high, layout, k = [], [], {}, 0
        for r, progress in zip(self.scenario.robots, self._progress):
            n_ap, q = len(r.propositions), progress.size
            parts = {}
            for name, size, lo, hi in (("pose", 3, [xmin, ymin, -math.pi], [xmax, ymax, math.pi]),
                                       ("done", 1, [0.0], [1.0]),
                                       ("label", n_ap, [0.0] * n_ap, [1.0] * n_ap),
                                       ("automaton", q, [0.0] * q, [1.0] * q),
                                       ("marks", q, [0.0] * q, [1.0] * q)):
                parts[name] = slice(k, k + size)
                low += lo
                high += hi
                k += size
            layout[r.name] = parts
        space = spaces.Box(np.array(low, np.float32), np.array(high, np.float32), (k,), np.float32)
        return layout, space

    def state_layout(self) -> dict[str, dict[str, slice]]:
        """``{agent: {"pose", "done", "label", "automaton", "marks": slice}}`` into :meth:`state`."""
        return {a: dict(parts) for a, parts in self._state_layout.items()}

    def state(self) -> np.ndarray:
        """The global state (PettingZoo's ``state()``, for centralised critics): a fresh float32
        array in :attr:`state_space`, per agent in ``possible_agents`` order its robot's pose
        (x, y clipped to the bounds, heading in [-π, π]), ``done`` (1 once it has left ``agents``),
        its ``label`` (over :meth:`propositions`), ``automaton`` and ``marks`` (its observation's
        parts); :meth:`state_layout` gives the slices."""
        if self.sim is None:
            raise RuntimeError("call reset() before state()")
        out = np.zeros(self.state_space.shape, np.float32)
        xmin, ymin, xmax, ymax = self._bounds
        for i, (agent, parts) in enumerate(self._state_layout.items()):
            x, y, h = self._poses[i]
            out[parts["pose"]] = (min(max(x, xmin), xmax), min(max(y, ymin), ymax), h)
            out[parts["done"]] = 0.0 if self._live[i] else 1.0
            out[parts["label"]] = self._label_arrays[i][self._regions[i]]
            auto, marks = self._progress[i].observation()
            out[parts["automaton"]] = auto
            out[parts["marks"]] = marks
        return out

    def _letter(self) -> int:
        out = 0
        for bits, k in zip(self._region_bits, self._regions):
            out |= bits[k]
        return out

    def _observations(self, agents: list[str]) -> dict[str, dict[str, np.ndarray]]:
        """Fresh arrays for every agent (pure-Python arithmetic: n is small, numpy calls are not free)."""
        poses, regions = self._poses, self._regions
        xmin, ymin, xmax, ymax = self._bounds
        f32, i8, array = np.float32, np.int8, np.array
        out = {}
        for agent in agents:
            i = self._index[agent]
            x, y, h = poses[i]
            rel, seen = [], []
            r2 = self._sense2[i]
            for j in self._others[i]:
                xj, yj, _ = poses[j]
                dx, dy = xj - x, yj - y
                if dx * dx + dy * dy <= r2:
                    rel.append((dx, dy))
                    seen.append(1)
                else:
                    rel.append((0.0, 0.0))
                    seen.append(0)
            auto, marks = self._progress[i].observation()
            out[agent] = {
                "state": array((xmin if x < xmin else (xmax if x > xmax else x),
                                ymin if y < ymin else (ymax if y > ymax else y), h), f32),
                "label": self._label_arrays[i][regions[i]].copy(),
                "automaton": auto,
                "marks": marks,
                "others": array(rel, f32).reshape(-1, 2),
                "others_mask": array(seen, i8),
            }
        return out

    def _info(self, i: int) -> dict[str, Any]:
        return self._progress[i].info(self._label_sets[i][self._regions[i]])

    def _make_knowledge(self):
        """The sensing and communication state (:mod:`._team_knowledge`), built once per env."""
        from ltl_envs.multiagent._team_knowledge import TeamKnowledge
        from ltl_envs.world.knowledge import Belief

        sc = self.scenario
        ws = sc.workspace
        truths: dict[float, Belief] = {}
        true_graphs, initial, senses = [], [], []
        universe = frozenset(ws.propositions)
        for r in sc.robots:
            radius = r.spec.radius
            if radius not in truths:
                truths[radius] = Belief.from_workspace(ws, radius, sc.stay_weight)
            true_graphs.append(truths[radius])
            initial.append(r.knowledge.belief(ws, radius, sc.stay_weight, true_graph=truths[radius]))
            senses.append((universe if r.knowledge.senses is None else r.knowledge.senses) - r.blind_to)
        return TeamKnowledge(ws, self.possible_agents, [r.spec.sensing_radius for r in sc.robots], senses,
                             [r.subscribed for r in sc.robots], initial, true_graphs,
                             [r.spec.comm_range for r in sc.robots], sc.neighbours)

    def _knowledge_infos(self, infos: dict[str, dict]) -> None:
        k, sensed, inbox = self._knowledge, self._sensed, self._inbox
        for agent, info in infos.items():
            i = self._index[agent]
            info["sensed"] = sensed[i]
            info["messages"] = inbox[i]
            info["messages_received"] = k.received[i]
            info["messages_sent"] = k.sent[i]

    # ------------------------------------------------------------------ beliefs (Sec. 3.3, 4.2)
    def initial_belief(self, agent: str):
        """A fresh copy of ``agent``'s initial :class:`~ltl_envs.world.knowledge.Belief` (before
        reset's sensing), over the workspace's regions and unqualified propositions."""
        i = self._agent_index(agent)
        if self._knowledge is None:
            self._knowledge = self._make_knowledge()  # built on demand; the env still does not sense
        return self._knowledge._initial[i].copy()

    def sensed_belief(self, agent: str):
        """A copy of ``agent``'s sensed belief now (initial belief + its own sensing; no messages)."""
        i = self._agent_index(agent)
        if not self.sensing or self.sim is None:
            raise ParameterError("sensed_belief needs a sensing env (sensing=True or partial knowledge) after reset()")
        return self._knowledge.beliefs[i].copy()

    def belief_graph(self, agent: str, belief=None):
        """``agent``'s FTS on a belief, in the form of :meth:`region_graph`: its regions only,
        labels qualified (``r1.goal``) minus its ``blind_to``, the scenario's ``edge_weight`` /
        ``stay_weight`` (else centre distances), ``graph["initial"]`` its region now (its start
        region before reset). ``belief`` defaults to its sensed belief (its initial one before
        reset); on the true workspace's belief it is :meth:`region_graph`."""
        from ltl_envs.scenarios.team import qualify

        sc = self.scenario
        r = sc.robot(agent)
        if belief is None:
            belief = self.sensed_belief(agent) if self.sensing and self.sim is not None else self.initial_belief(agent)
        ws = sc.workspace
        keep = [ws.region_names[k] for k in r.regions]
        if not isinstance(belief, Belief):
            raise ParameterError(f"belief_graph: belief must be a Belief, got {type(belief).__name__}")
        missing = [name for name in keep if name not in belief.labels]
        if missing:
            raise ParameterError(f"belief_graph: the belief has no region(s) {missing[:5]} of agent {agent!r}")
        g = belief.region_graph().subgraph(keep).copy()
        for name in keep:
            g.nodes[name]["label"] = frozenset(qualify(agent, p) for p in belief.labels[name] - r.blind_to)
        if sc.edge_weight is not None:
            for u, v, d in g.edges(data=True):
                d["weight"] = sc.stay_weight if u == v else sc.edge_weight
        else:
            for u in keep:
                g.edges[u, u]["weight"] = sc.stay_weight
        here = self.initial_regions()[agent] if self.sim is not None else sc.region_graph(agent).graph["initial"]
        g.graph["initial"] = here
        g.graph["agent"] = agent
        return g

    def subscribed(self, agent: str) -> frozenset[str]:
        """The propositions ``agent`` requests from its neighbours (its task's own, unqualified)."""
        return self.scenario.robot(agent).subscribed

    def _agent_index(self, agent: str) -> int:
        try:
            i = self._index.get(agent)
        except TypeError:  # unhashable
            i = None
        if i is None:
            from ltl_envs.errors import UnknownNameError

            raise UnknownNameError(f"no agent {agent!r}{did_you_mean(agent, self.possible_agents)} "
                                   f"(agents: {', '.join(self.possible_agents)})")
        return i

    # ------------------------------------------------------------------ planner accessors
    def automaton(self, agent: str):
        """The Büchi automaton ``agent``'s monitor tracks (states numbered as its ``automaton``
        observation and ``infos[agent]["automaton_states"]``; propositions qualified)."""
        return self._monitors[self._agent_index(agent)].buchi

    def propositions(self, agent: str) -> tuple[str, ...]:
        """AP_i of ``agent``: the order of its ``label`` observation."""
        return self.scenario.robot(agent).propositions

    def region_graph(self, agent: str, robot_radius: float | None = None):
        """``agent``'s FTS with qualified labels (see :meth:`TeamScenario.region_graph`)."""
        return self.scenario.region_graph(agent, robot_radius)

    def region_graphs(self, robot_radius: float | None = None) -> dict:
        """``{agent: region_graph(agent)}``: the FTSs of ``planners.team.plan_team``."""
        return {a: self.region_graph(a, robot_radius) for a in self.possible_agents}

    def initial_regions(self) -> dict[str, str | None]:
        """The region each robot is labelled in now (:attr:`membership`; None in free space)."""
        names = self.scenario.workspace.region_names
        if self.sim is None:
            return {a: self.scenario.region_graph(a).graph["initial"] for a in self.possible_agents}
        return {a: (names[k] if k >= 0 else None) for a, k in zip(self.possible_agents, self._regions)}

    # ------------------------------------------------------------------ rendering
    def _render_robots(self):
        return self.scenario.specs

    def close(self) -> None:
        """Close the window, if any; safe to call more than once."""
        self._close_renderer()
