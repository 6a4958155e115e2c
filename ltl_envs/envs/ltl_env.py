"""The single-agent Gymnasium env: a pymunk robot whose reward follows its task's Büchi automaton."""

from __future__ import annotations

import copy
import dataclasses
import math
import os
from collections import deque
from typing import TYPE_CHECKING, Any, Mapping

import gymnasium
import numpy as np
from gymnasium import spaces

from ltl_envs.envs.rendering import ENV_METADATA, WorldRendering
from ltl_envs.envs.validation import (INTEGER_KINDS, check_action_dict, check_discrete, check_move, check_render_mode, check_reset_arguments,
                                       check_render_size, check_substeps_needed, check_tracking, finite_number,
                                       check_episode_steps)
from ltl_envs.envs.monitor import Monitor
from ltl_envs.envs.progress import TaskProgress, TaskRewards
from ltl_envs.envs.score import TaskScore, is_cosafe
from ltl_envs.envs.task_source import TASK_OBS_AUTO, TaskSource, region_propositions
from ltl_envs.errors import InvalidActionError, LtlEnvsError, ParameterError
from ltl_envs.logic.buchi import Buchi

if TYPE_CHECKING:
    from ltl_envs.scenarios.schema import Scenario
    from ltl_envs.world.knowledge import Belief

__all__ = ["LtlEnv", "load_env_scenario", "GENERATORS"]

#: procedural generators by name (``scenario="grid"``, ``scenario_kwargs`` are passed to them);
#: ``"Grid"`` is the name v0 used. See :data:`ltl_envs.scenarios.generators.GENERATORS`.
GENERATORS = {
    "grid": "ltl_envs.scenarios.generators:grid_scenario",
    "random_partition": "ltl_envs.scenarios.generators:random_partition",
    "Grid": "ltl_envs.scenarios.generators:grid_scenario",
    "zones": "ltl_envs.scenarios.zones:zones_scenario",
}

_TWO_PI = 2.0 * math.pi
#: keys ``reset(options=...)`` understands
RESET_OPTIONS = ("task",)


def _budget(value: Mapping[str, Any] | None, name: str, keys: tuple[str, ...]) -> dict[str, Any]:
    """A budget dict with only ``keys`` (the values are checked by the function they go to)."""
    if value is None:
        return {}
    if not isinstance(value, Mapping) or set(value) - set(keys):
        raise ParameterError(f"{name} takes a dict with the keys {', '.join(keys)}; got {value!r:.80}")
    return dict(value)


def _call_factory(factory, kwargs: dict, what: str):
    """``factory(**kwargs)``, with unknown keywords reported as a ParameterError naming the allowed ones."""
    import inspect

    try:
        params = inspect.signature(factory).parameters
    except (TypeError, ValueError):  # builtins without a signature: let the call decide
        params = None
    if params is not None and not any(p.kind is p.VAR_KEYWORD for p in params.values()):
        allowed = [n for n, p in params.items() if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)]
        unknown = sorted(set(kwargs) - set(allowed))
        if unknown:
            raise ParameterError(f"scenario_kwargs {unknown} are not arguments of {what} "
                                 f"(it takes: {', '.join(allowed) or 'none'})")
    if params is not None:
        missing = [n for n, p in params.items() if p.default is p.empty and n not in kwargs
                   and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
        if missing:
            how = ("give them in scenario_kwargs" if all(params[n].kind is not params[n].POSITIONAL_ONLY
                                                       for n in missing)
                   else "positional-only ones cannot be given by scenario_kwargs: wrap the factory")
            raise ParameterError(f"{what} needs the arguments {missing}: {how}")
    sc = factory(**kwargs)
    from ltl_envs.scenarios.schema import Scenario

    if not isinstance(sc, Scenario):
        raise ParameterError(f"{what} returned {type(sc).__name__}, not a Scenario")
    return sc


def load_env_scenario(scenario: Any, scenario_kwargs: Mapping[str, Any] | None = None) -> Scenario:
    """A Scenario from a built-in name, a generator name (``"grid"``, ``"random_partition"``), a file
    path, a Scenario, or a factory (a callable returning a Scenario, given ``scenario_kwargs``)."""
    from ltl_envs.scenarios import Scenario, load_scenario

    if scenario_kwargs is not None and not isinstance(scenario_kwargs, Mapping):
        raise ParameterError(f"scenario_kwargs must be a dict of keyword arguments or None, got "
                             f"{type(scenario_kwargs).__name__} {scenario_kwargs!r:.80}")
    kwargs = dict(scenario_kwargs or {})
    bad = [k for k in kwargs if not isinstance(k, str)]
    if bad:
        raise ParameterError(f"scenario_kwargs keys are argument names (str), got {bad[0]!r:.80}")
    if isinstance(scenario, str) and scenario in GENERATORS:
        module, func = GENERATORS[scenario].split(":")
        import importlib

        return _call_factory(getattr(importlib.import_module(module), func), kwargs, f"generator {scenario!r}")
    if callable(scenario) and not isinstance(scenario, Scenario):
        return _call_factory(scenario, kwargs, f"scenario factory {getattr(scenario, '__name__', scenario)!r}")
    if kwargs:
        raise ParameterError(f"scenario_kwargs {sorted(kwargs)} are only accepted by generated scenarios "
                             f"({', '.join(g for g in GENERATORS if g != 'Grid')} or a factory), not by "
                             f"{scenario!r:.80}")
    if isinstance(scenario, (str, os.PathLike)):
        return load_scenario(scenario)
    if isinstance(scenario, Scenario):
        return scenario
    raise ParameterError(f"scenario must be a built-in name, a generator name, a path, a Scenario or a "
                         f"factory, got {type(scenario).__name__} {scenario!r:.80}")


class LtlEnv(WorldRendering, gymnasium.Env):
    """
    ## Description

    A disk robot simulated with pymunk moves in a workspace of labelled regions (thesis Sec. 2.2)
    and must satisfy an LTL task (Def. 2.4). Its trace is one letter per step: the propositions of
    the region it stands in, the internal propositions that hold (e.g. ``has_a``) and the action
    just performed (e.g. ``drop_a``), Sec. 3.4.

    The region it stands in is read with hysteresis (``labels="footprint"``, default;
    :mod:`ltl_envs.world.membership`): a region's propositions start to hold when the robot's whole
    disk is inside the region and stop when the disk is wholly outside it; in between the previous
    region holds (so jittering across a border earns nothing). Once wholly outside, the robot is in
    the region containing its centre (a partition) or in free space (regions in free space).
    ``labels="center"`` reads the region containing the centre point instead.

    The trace is read by the task's Büchi automaton (Def. 2.6) through
    :class:`~ltl_envs.envs.monitor.Monitor`, which tracks the set S_t of live automaton states the
    trace can be in; reward, termination, the ``automaton``/``marks`` observations and the info
    follow S_t through :class:`~ltl_envs.envs.progress.TaskProgress` (``self.progress``), as in
    the team env.

    ## Task

    The scenario's task (``task.formula``, or ``(hard) && (soft)``), translated once to a Büchi
    automaton ``self.buchi`` with |Q| states. Accepting visits come from subset tracking
    (S_t ∩ F ≠ ∅) or, when only that is exact, from breakpoint tracking (``self.monitor.tracking``;
    see :mod:`ltl_envs.envs.monitor`). ``info["exact"]`` says whether they are an exact Büchi
    signal for this task: True for co-safe tasks and recurrence tasks such as ``GF a & GF b``,
    False for persistence such as ``F G p`` (no deterministic tracker can be exact there), None
    when undecided. Violation and satisfaction are always exact.

    ``tracking="ldba"`` reads the trace with the task's limit-deterministic automaton instead
    (:mod:`ltl_envs.envs.ldba_tracking`): the agent chooses its ε-jumps through a ``jump`` action
    component, accepting visits are exact for every task (``info["exact"]`` is True), and a wrong
    jump is a violation (the LDBA's rejecting sink).

    ## Observation Space

    A ``Dict`` (fresh arrays every step); with n robots ``state`` is ``(n, 3)``:

    | key         | space                             | meaning                                         |
    |-------------|-----------------------------------|-------------------------------------------------|
    | `state`     | `Box(3,)` float32                 | x (m), y (m) within the workspace bounds (the true position: robots cannot leave, see :mod:`ltl_envs.world.sim`), heading (rad) in [-π, π] |
    | `label`     | `MultiBinary(len(propositions))`  | the current letter over `scenario.propositions` (sorted) |
    | `automaton` | `MultiBinary(automaton_size)`     | S_t as an indicator over automaton states (the one-hot LDBA state under `tracking="ldba"`) |
    | `marks`     | `MultiBinary(automaton_size)`     | O_t of breakpoint tracking (zeros under subset tracking): with S_t and the label it makes the reward Markov |
    | `belief`    | `MultiBinary((n_regions, n_props))` | only with `observe_belief=True`: the robot's believed labels, rows = `workspace.region_names`, columns = `workspace.propositions` |
    | `perceived` | `MultiBinary(n_regions)`          | only with `observe_belief=True`: the regions meeting the sensing disk now |
    | `task`      | `observation_space(task_obs, propositions, **task_obs_kwargs)` | only with a `task_obs` (the default under a `task_sampler`): the episode's task at S_t, one space for every task (:mod:`ltl_envs.tasks.observations`) |
    | `lidar`     | `Box(0, 1, (n_props, n_rays))` float32 | only with `lidar=`: per region proposition (rows: the sorted propositions labelling a region) the distance along each ray to the nearest disk region with it, / `max_range`, 1 = none in range (:mod:`ltl_envs.envs.lidar`) |

    ## Action Space

    ``Box(action_low, action_high, (2,), float32)``: velocity (vx, vy) in m/s for a single
    integrator, (v m/s, ω rad/s) for a unicycle (eq. 2.11); values outside are clipped. With n
    robots the box is ``(n, 2)``. When the scenario defines actions (Table 3.1) the space is
    ``Dict({"move": Box, "action": Discrete(1 + len(actions))})`` (``MultiDiscrete`` with n robots):
    0 is no action, k performs ``scenario.actions[k-1]`` if its precondition holds in the
    current letter; the robot then stays put that step, the effects update the internal state and
    the action's name is in that step's letter. A failed precondition is a no-op with
    ``info["action_failed"] = True``.

    Under ``tracking="ldba"`` the action is a ``Dict`` with also ``"jump": Discrete(1 + max_jumps)``
    (``{"move", "jump"}``, or ``{"move", "action", "jump"}``): 0 is no jump, k jumps into the k-th
    ε-candidate of the current LDBA state (``info["jump_candidates"]``: the accepting Büchi states
    they track) before the step's letter is read; a k without a candidate is a no-op with
    ``info["jump_failed"] = True``. ``info["ldba_state"]`` is the LDBA state (−1 at its sink).

    ## Rewards

    ``violation_reward`` (−1) when S_t = ∅ (bad prefix); else ``success_reward`` (+1) when S_t
    holds a universal state (good prefix); else ``accept_reward`` (+1) on an accepting visit
    (S_t ∩ F ≠ ∅, or a breakpoint under breakpoint tracking; ``info["accepting_visits"]`` counts
    them); plus ``step_reward`` (0) every step. E.g. for ``F goal`` a robot that enters ``goal`` at
    step 12 gets 0 for steps 1–11 and +1 at step 12, where the episode terminates; for
    Surveillance (``[]<>a1 && []<>a2 && []<>a3 && []!a4``) a patrol through a1, a2 and a3 keeps
    earning +1 (every round or two, depending on the order), standing still in a1 soon earns
    nothing, and entering a4 ends the episode with −1.

    ## Starting State

    Every robot at its scenario ``start`` and ``heading``; a start that names regions is sampled
    from the reset's seed, uniformly in the free part of the regions (heading uniform unless the
    scenario gives one; :mod:`ltl_envs.world.start`). Internal state ``initial_internal``,
    S_0 = Post(Q_0, σ_0) ∩ Live for the letter σ_0 at the start. A task already violated or
    satisfied by σ_0 shows in the reset info and terminates at the first step.

    ## Sensing (partially-known workspaces, thesis Sec. 3.3)

    A scenario's ``[knowledge]`` is what the robot believes at the start; the trace, rewards and
    termination always follow the true workspace. When the env senses (``sensing=True``, or by
    default when the knowledge is partial), every step and at reset the robot perceives the regions
    meeting its disk of radius ``sensing_radius`` and the passages between them, folds that into its
    *sensed belief* (initial belief + own sensing) and ``info["sensed"]`` holds the
    :class:`~ltl_envs.world.knowledge.Sense` of only the changes (falsy when nothing is new; see
    :mod:`ltl_envs.envs.sensing`). ``initial_belief()`` is a fresh copy of the initial belief.
    Without sensing the key is absent and nothing is computed.

    ## Episode End

    At the last step of every episode ``info["episode_task"]`` holds the task score of
    :class:`~ltl_envs.envs.score.TaskScore` (prefix, suffix, ``task_cost`` = prefix + γ·suffix in
    steps and metres, violation, ``is_success``) and ``info["is_success"]`` its success flag
    (co-safe task: satisfied; other tasks: an accepting visit and no violation), also at a truncation.

    - Termination: violation (S_t = ∅) or satisfaction (S_t holds a universal state).
    - Truncation: at ``max_episode_steps`` steps (registered ids: the loaded scenario's, or the
      ``max_episode_steps`` given to ``gymnasium.make``; :mod:`ltl_envs.envs.registration`);
      without a limit (``LtlEnv(...)`` built directly) ``truncated`` is always False.

    ## Arguments

    | argument           | default          | meaning                                                     |
    |--------------------|------------------|-------------------------------------------------------------|
    | `scenario`         | `"OfficeDeliver"`| built-in name, generator name (`"grid"`, `"random_partition"`), file path, Scenario or factory |
    | `scenario_kwargs`  | `None`           | keyword arguments of a generator or factory (`{"n": 8, "seed": 1}`) |
    | `task`             | `None`           | an LTL formula replacing the scenario's task                |
    | `dynamics`         | `None`           | `"unicycle"` or `"single_integrator"` for every robot       |
    | `render_mode`      | `None`           | `"rgb_array"` or `"human"`                                  |
    | `violation_reward` | `-1.0`           | reward on violation                                         |
    | `success_reward`   | `1.0`            | reward on satisfaction                                      |
    | `accept_reward`    | `1.0`            | reward on an accepting visit                                |
    | `step_reward`      | `0.0`            | reward added every step                                     |
    | `dt`               | scenario's `dt`  | seconds per step, in [1e-4, 10]                             |
    | `substeps`         | `1`              | least physics steps per step; raised automatically so robots cannot tunnel (:func:`~ltl_envs.world.sim.required_substeps`) |
    | `tracking`         | `"auto"`         | accepting visits by `"subset"` or `"breakpoint"` tracking; `"auto"` picks an exact one; `"ldba"`: the task's LDBA with a `jump` action (exact for every task) |
    | `automaton_size`   | `|Q|` (LDBA states under ldba) | length of the `automaton` observation (room for other tasks given in `reset(options={"task": ...})`) |
    | `render_size`      | `(480, 480)`     | frame size in pixels                                        |
    | `translate_budget` | `None`           | budgets of the task's LTL → Büchi translation, a dict with any of `max_states` (`DEFAULT_MAX_STATES`, 20,000) and `timeout` (`DEFAULT_TIMEOUT`, 10 s) of :func:`~ltl_envs.logic.translate`; past them `ResourceLimitError` |
    | `translator`       | `"own"`          | LTL → Büchi backend of :func:`~ltl_envs.logic.translate`: `"own"` (in-process) or `"spot"` (Spot 2.13, extra `ltl-envs[spot]`; same budgets, errors and caching); recorded in `env.spec.kwargs` when given to `gymnasium.make` |
    | `monitor_budget`   | `None`           | budgets of the monitor's exactness test, a dict with any of `max_states` (50,000), `max_product` (200,000), `timeout` (10 s; past it `info["exact"]` is None, undecided, with a warning; `monitor.exact_reason`), see :class:`~ltl_envs.envs.monitor.Monitor`; under `tracking="ldba"` only `max_states`, the LDBA's (:func:`~ltl_envs.logic.ldba.to_ldba`) |
    | `labels`           | `"footprint"`    | region membership: `"footprint"` (whole disk, hysteresis) or `"center"` (centre point) |
    | `task_gamma`       | `1.0`            | γ of `info["episode_task"]["task_cost_*"]` = prefix + γ·suffix (eq. 2.10) |
    | `sensing`          | `None`           | report `info["sensed"]` (True/False); None: iff the scenario's knowledge is partial or `observe_belief` |
    | `observe_belief`   | `False`          | add the `belief` and `perceived` observation keys (needs sensing) |
    | `task_sampler`     | `None`           | a task per episode, drawn from the episode's `np_random` at every reset: a family name of :data:`ltl_envs.tasks.SAMPLERS` over the scenario's region propositions, or a callable `sampler(rng) -> str` (:mod:`ltl_envs.envs.task_source`) |
    | `sampler_kwargs`   | `None`           | the family's keywords (`{"depth": (1, 3)}`); only with a sampler name |
    | `task_obs`         | `"auto"`         | `obs["task"]`: `"reach_avoid"`, `"graph"`, `"tokens"` or None; `"auto"`: `"reach_avoid"` under a sampler, else None |
    | `task_obs_kwargs`  | `None`           | the encoder's caps (`steps`/`max_true`, `max_states`/`max_edges`, `max_len`) |
    | `max_episode_steps`| `None`           | truncate after this many steps; `"scenario"`: the scenario's `max_episode_steps`; None: never (the registered ids pass the limit `gymnasium.make` resolved) |
    | `feasible_only`    | `False`          | with a sampler: redraw tasks until one is satisfiable in the episode's layout (its region abstraction × the task's Büchi automaton has an accepting lasso, :mod:`ltl_envs.envs.feasibility`); after 100 infeasible draws `ResourceLimitError` |
    | `layouts`          | `None`           | a new layout every reset, drawn from the episode's seed before the task: a generator name (`"zones"`, called with `scenario_kwargs`) or a callable `layouts(rng) -> Scenario` with the same propositions and bounds (:mod:`ltl_envs.envs.layout_source`) |
    | `lidar`            | `None`           | `True` or `{"n_rays": 16, "max_range": 3.0}`: add `obs["lidar"]`, `Box(0, 1, (n_props, n_rays))`, per region proposition the ray distance to the nearest disk region with it / max_range (:mod:`ltl_envs.envs.lidar`) |

    ``reset(options={"task": "F r3"})`` changes the task for that episode (translation cached); the
    task may be LTL text, a Formula or a TaskSpec, as for the constructor; it wins over a sampler
    (which still draws, so the seed's start layout is the same). ``info["task"]`` is the episode's
    task text, at reset and every step. Under a sampler the automaton, monitor and task encoder of
    a task are built once per formula text; ``automaton_size`` defaults to room for the sampler's
    probe draws, and a drawn task needing more raises ParameterError naming ``automaton_size``. ``options`` must be a
    mapping with keys among :data:`RESET_OPTIONS` (ParameterError otherwise). Out-of-range
    arguments raise :class:`~ltl_envs.errors.ParameterError` in the constructor.

    ## Version History

    - v0: initial version.

    ## Example

    >>> import gymnasium, ltl_envs
    >>> env = gymnasium.make("ltl_envs/OfficeDeliver-v0")
    >>> obs, info = env.reset(seed=0)
    >>> sorted(obs)
    ['automaton', 'label', 'marks', 'state']
    >>> info["violation"], info["satisfied"]
    (False, False)
    >>> env.close()
    """

    metadata = ENV_METADATA

    def __init__(
        self,
        scenario: Any = "OfficeDeliver",
        *,
        scenario_kwargs: Mapping[str, Any] | None = None,
        task: str | None = None,
        dynamics: str | None = None,
        render_mode: str | None = None,
        violation_reward: float = -1.0,
        success_reward: float = 1.0,
        accept_reward: float = 1.0,
        step_reward: float = 0.0,
        dt: float | None = None,
        substeps: int = 1,
        tracking: str = "auto",
        automaton_size: int | None = None,
        render_size: tuple[int, int] = (480, 480),
        monitor_budget: Mapping[str, Any] | None = None,
        translate_budget: Mapping[str, Any] | None = None,
        translator: str = "own",
        labels: str = "footprint",
        task_gamma: float = 1.0,
        sensing: bool | None = None,
        observe_belief: bool = False,
        task_sampler: Any = None,
        sampler_kwargs: Mapping[str, Any] | None = None,
        task_obs: str | None = TASK_OBS_AUTO,
        task_obs_kwargs: Mapping[str, Any] | None = None,
        max_episode_steps: int | str | None = None,
        feasible_only: bool = False,
        layouts: Any = None,
        lidar: Any = None,
    ) -> None:
        # every argument is checked before anything is built, in the order of the signature's groups
        rewards = self._check_arguments(render_mode, dynamics, tracking, violation_reward,
                                        success_reward, accept_reward, step_reward)
        self.render_size = check_render_size(render_size)
        self._check_automaton_size_type(automaton_size)
        from ltl_envs.world.sim import check_substeps

        self.substeps = check_substeps(substeps)
        self.scenario = sc = self._load(scenario, scenario_kwargs, dt, dynamics, task)
        self.render_mode = render_mode
        self.max_episode_steps = check_episode_steps(max_episode_steps, sc.max_episode_steps)
        self.metadata = dict(self.metadata, render_fps=max(1, int(round(1.0 / self.dt))))
        self._compile_letters(sc)
        self.n_robots = len(sc.robots)
        from ltl_envs.world.membership import RegionMembership  # issue 10: region membership, task score

        self.membership = RegionMembership(sc.workspace, [r.radius for r in sc.robots], rule=labels)
        self.task_score = TaskScore(finite_number(task_gamma, "task_gamma"))
        self.tracking = tracking
        self._translate_budget = _budget(translate_budget, "translate_budget", ("max_states", "timeout"))
        from ltl_envs.logic.translate import check_backend

        self.translator = check_backend(translator, "translator")
        self._monitor_budget = _budget(monitor_budget, "monitor_budget", ("max_states", "max_product", "timeout"))
        self._task_cache: dict[str, tuple[Buchi, Monitor]] = {}
        self._default_task = sc.task.combined
        if not self._default_task:
            raise ParameterError(f"scenario {sc.name!r} has no task; pass task='...'")
        self.buchi, self.monitor = self._task(self._default_task)
        # issue 19: the episode's task (fixed or drawn), its cache and obs["task"] (ltl_envs.envs.task_source)
        self.tasks = TaskSource(self._task, self.propositions, region_propositions(sc), self._default_task,
                                task_sampler=task_sampler, sampler_kwargs=sampler_kwargs, task_obs=task_obs,
                                task_obs_kwargs=task_obs_kwargs, tracking=tracking)
        self.automaton_size = self._automaton_size(automaton_size)
        self.progress = TaskProgress(rewards, self.automaton_size, one_hot=tracking == "ldba", score=self.task_score)
        from ltl_envs.envs.sensing import make_sensing  # issue 11: truth vs belief, what the robot senses

        self._sensing = make_sensing(sc, sensing, observe_belief)
        self._observe_belief = bool(observe_belief)
        self._episode_hooks(layouts, scenario_kwargs, dynamics, lidar, feasible_only)
        self._make_spaces()
        self._clear_episode()

    # ------------------------------------------------------------------ construction steps
    def _episode_hooks(self, layouts, scenario_kwargs, dynamics, lidar, feasible_only) -> None:
        """Issue 19's hooks: per-episode layouts (:mod:`.layout_source`), the lidar (:mod:`.lidar`)
        and ``feasible_only`` (:mod:`.feasibility`)."""
        from ltl_envs.envs.lidar import RegionLidar, check_lidar

        self.layouts = None
        if layouts is not None:
            if self._sensing is not None:
                raise ParameterError("layouts and sensing cannot be combined: a sensed belief is of one workspace")
            from ltl_envs.envs.layout_source import LayoutSource

            self.layouts = LayoutSource(layouts, scenario_kwargs, self.scenario, dynamics)
        kw = check_lidar(lidar)
        self.lidar = None if kw is None else RegionLidar(region_propositions(self.scenario), **kw)
        if self.lidar is not None:
            self.lidar.use(self.scenario.workspace, self._lidar_depth())
        if not isinstance(feasible_only, (bool, np.bool_)):
            raise ParameterError(f"feasible_only must be True or False, got {feasible_only!r}")
        if feasible_only and self.tasks.sampler is None:
            raise ParameterError("feasible_only=True keeps the satisfiable draws of a task_sampler; pass one")
        if feasible_only and self.n_robots != 1:
            raise ParameterError("feasible_only=True decides feasibility for one robot; the scenario has "
                                 f"{self.n_robots}")
        from ltl_envs.envs.feasibility import FeasibleTasks

        self.feasible = FeasibleTasks() if feasible_only else None

    def _lidar_depth(self) -> tuple[float, ...] | None:
        """The depth at which robot 0's label turns on, per region (the lidar sees the disks shrunk by it)."""
        return self.membership.enter_radius[0] if self.membership.rule == "footprint" else None

    def _use_layout(self, sc: "Scenario") -> None:
        """Make ``sc`` (a layout of :attr:`layouts`) the episode's scenario: rebuild the region
        masks, the membership and the lidar; spaces and automata stay."""
        from ltl_envs.world.membership import RegionMembership

        self.scenario = sc
        self._compile_letters(sc)
        self.membership = RegionMembership(sc.workspace, [r.radius for r in sc.robots], rule=self.membership.rule)
        if self.lidar is not None:
            self.lidar.use(sc.workspace, self._lidar_depth())

    def _feasible_task(self, entry) -> bool:
        """``feasible_only``'s test of a drawn task in this episode's layout and start."""
        return self.feasible.feasible(entry.text, entry.buchi)

    def _start_nodes(self) -> tuple[int, ...]:
        """The regions the robot may start in (-1: free space): a sampled start's regions, else where
        its fixed start stands."""
        sc = self.scenario
        if sc.random_start:
            return tuple(sc.workspace.region_index(r) for r in sc.starts[0].regions)
        from ltl_envs.world.membership import RegionMembership

        return tuple(RegionMembership(sc.workspace, [sc.robot.radius], rule=self.membership.rule)
                     .reset([sc.robot.start]))

    def _check_arguments(self, render_mode, dynamics, tracking, *rewards: float) -> TaskRewards:
        """The arguments checked before the scenario is loaded; the four rewards as TaskRewards."""
        from ltl_envs.world.robot import DYNAMICS

        check_render_mode(render_mode, self.metadata["render_modes"])
        if dynamics is not None and dynamics not in DYNAMICS:
            raise ParameterError(f"dynamics must be one of {DYNAMICS} or None, got {dynamics!r}")
        check_tracking(tracking, extra=("ldba",))
        return TaskRewards.checked(*rewards)

    @staticmethod
    def _check_automaton_size_type(automaton_size: Any) -> None:
        if automaton_size is not None and (isinstance(automaton_size, bool)
                                           or not isinstance(automaton_size, (int, np.integer))):
            raise ParameterError(f"automaton_size must be an integer or None, got {automaton_size!r}")
        from ltl_envs.envs.tracker import MAX_STATES
        from ltl_envs.errors import ResourceLimitError

        if automaton_size is not None and automaton_size > MAX_STATES:  # checked before any array is sized by it
            raise ResourceLimitError(f"automaton_size={automaton_size} is more than {MAX_STATES} "
                                     f"(ltl_envs.envs.tracker.MAX_STATES), the most automaton states an env tracks; "
                                     f"a larger `automaton` observation could never be filled",
                                     limit="automaton_size", value=MAX_STATES, reached=int(automaton_size))

    def _load(self, scenario: Any, scenario_kwargs, dt, dynamics, task) -> "Scenario":
        """The scenario with the caller's ``dynamics`` and ``task``; sets ``self.dt`` (checked, and
        checked against tunnelling)."""
        from ltl_envs.world.sim import check_dt

        sc = load_env_scenario(scenario, scenario_kwargs)
        self.dt = check_dt(sc.dt if dt is None else dt)  # s per step
        if dynamics is not None:
            sc = dataclasses.replace(sc, robots=tuple(dataclasses.replace(r, dynamics=dynamics) for r in sc.robots))
        check_substeps_needed(sc.robots, self.dt, sc.name)
        if task is not None:
            sc = sc.with_task(task)  # UnknownPropositionError (with did-you-mean) for unknown props
        return sc

    def _compile_letters(self, sc: "Scenario") -> None:
        """The letter masks over the scenario's sorted propositions: per region (index -1 = free
        space = the empty letter), the initial internal state, and per action (Table 3.1)
        (pos mask, neg mask, set mask, clear mask, action bit)."""
        from ltl_envs.envs.letters import Letters

        self.propositions: tuple[str, ...] = sc.propositions
        mask = Letters((), self.propositions, owner="scenario").letter
        self._region_masks = [mask(r.props) for r in sc.workspace.regions] + [0]
        self._initial_internal = mask(sc.initial_internal)
        self._actions = tuple(sc.actions)
        self._action_masks = tuple(
            (mask(a.positive), mask(a.negative), mask(p for p, v in a.effects.items() if v),
             mask(p for p, v in a.effects.items() if not v), mask((a.name,)))
            for a in self._actions)

    def _automaton_size(self, automaton_size: int | None) -> int:
        """The length of the ``automaton`` and ``marks`` observations (default: the task's; under a
        sampler room for its probe draws, :mod:`ltl_envs.envs.task_source`)."""
        return self.tasks.sized(automaton_size, self._automaton_states_needed)

    def _make_spaces(self) -> None:
        """``observation_space`` and ``action_space`` (class docstring), and the action checks' shapes."""
        sc, n = self.scenario, self.n_robots
        xmin, ymin, xmax, ymax = sc.workspace.bounds
        low = np.array([xmin, ymin, -math.pi], dtype=np.float32)
        high = np.array([xmax, ymax, math.pi], dtype=np.float32)
        if n == 1:
            state_space = spaces.Box(low, high, (3,), np.float32)
            r = sc.robots[0]
            move = spaces.Box(r.action_low, r.action_high, (2,), np.float32)
        else:
            state_space = spaces.Box(np.tile(low, (n, 1)), np.tile(high, (n, 1)), (n, 3), np.float32)
            move = spaces.Box(np.stack([r.action_low for r in sc.robots]),
                              np.stack([r.action_high for r in sc.robots]), (n, 2), np.float32)
        self.observation_space = spaces.Dict({
            "state": state_space,
            "label": spaces.MultiBinary(len(self.propositions)),
            "automaton": spaces.MultiBinary(self.automaton_size),
            "marks": spaces.MultiBinary(self.automaton_size),
        })
        if self._observe_belief:
            self.observation_space = spaces.Dict({**self.observation_space.spaces,
                                                  **self._sensing.observation_spaces()})
        if self.tasks.space is not None:  # task_obs=: one space for every task
            self.observation_space = spaces.Dict({**self.observation_space.spaces, "task": self.tasks.space})
        if self.lidar is not None:
            self.observation_space = spaces.Dict({**self.observation_space.spaces, "lidar": self.lidar.space})
        self._n_choice = 1 + len(self._actions)
        if self._actions:
            choice = (spaces.Discrete(self._n_choice) if n == 1 else spaces.MultiDiscrete([self._n_choice] * n))
            self.action_space = spaces.Dict({"move": move, "action": choice})
        else:
            self.action_space = move
        # tracking="ldba": the ε-jump is a discrete action component (ltl_envs.envs.ldba_tracking)
        self._n_jump = 1 + self.tasks.max_jumps() if self.tracking == "ldba" else 0
        if self._n_jump:
            parts = dict(self.action_space.spaces) if self._actions else {"move": move}
            self.action_space = spaces.Dict({**parts, "jump": spaces.Discrete(self._n_jump)})
        self._zero_move = np.zeros(2) if n == 1 else np.zeros((n, 2))
        self._move_shape = move.shape
        self._choice_text = (f"integer in 0..{len(self._actions)}" if n == 1
                             else f"{n} integers in 0..{len(self._actions)}")

    def _clear_episode(self) -> None:
        """No world before the first reset; empty per-step caches (filled lazily)."""
        self._label_arrays: dict[int, np.ndarray] = {}
        self._label_sets: dict[int, frozenset] = {}
        self.sim = None  # built on reset: no pymunk objects before that
        self._renderer = None  # an EnvRenderer on the first render()
        self._trail: deque | None = None
        self._letter = 0
        self._region = 0
        self._internal = self._initial_internal
        self._action_failed = False
        self._jump_failed = False

    @property
    def spec(self):
        """The EnvSpec ``gymnasium.make`` set, with ``max_episode_steps`` the limit in force."""
        spec = self._spec
        if spec is not None and spec.max_episode_steps is None and self.max_episode_steps is not None:
            spec = dataclasses.replace(spec, max_episode_steps=self.max_episode_steps)
        return spec

    @spec.setter
    def spec(self, value) -> None:
        self._spec = value

    _spec = None

    # ------------------------------------------------------------------ rewards (TaskProgress holds them)
    def _reward(field: str, doc: str):  # noqa: N805 - a property factory used in the class body only
        """A reward attribute read from and written to ``self.progress.rewards`` (checked finite)."""
        def get(self) -> float:
            return getattr(self.progress.rewards, field)

        def set_(self, value: float) -> None:
            rewards = self.progress.rewards._replace(**{field: value})
            self.progress.rewards = TaskRewards.checked(*rewards)
        return property(get, set_, doc=doc)

    violation_reward = _reward("violation", "reward on violation")
    success_reward = _reward("success", "reward on satisfaction")
    accept_reward = _reward("accept", "reward on an accepting visit")
    step_reward = _reward("step", "reward added every step")
    del _reward

    # ------------------------------------------------------------------ tasks
    def _task(self, text: Any) -> tuple[Buchi, Monitor]:
        """Translate ``text`` (cached per env) and build its monitor over the scenario's letters.

        ``text`` is LTL text, a Formula or a TaskSpec (as the ``task`` argument of the constructor).
        """
        from ltl_envs.logic.formula import Formula
        from ltl_envs.scenarios.schema import TaskSpec

        if isinstance(text, TaskSpec):
            if not text.combined:
                raise ParameterError(f"the task {text!r} has no formula, hard or soft part")
            text = text.combined
        elif isinstance(text, Formula):
            text = str(text)
        elif not isinstance(text, str):
            raise ParameterError(f"a task is LTL text, a Formula or a TaskSpec, got {type(text).__name__} {text!r}")
        hit = self._task_cache.get(text)
        if hit is None:
            from ltl_envs.logic import parse, translate

            formula = parse(text)
            unknown = sorted(formula.props - set(self.propositions))
            if unknown:
                self.scenario.with_task(text)  # raises UnknownPropositionError with a suggestion
            buchi = translate(formula, backend=self.translator, **self._translate_budget)
            if self.tracking == "ldba":
                from ltl_envs.envs.ldba_tracking import LdbaTracker

                budget = {k: v for k, v in self._monitor_budget.items() if k == "max_states"}
                hit = (buchi, LdbaTracker(buchi, self.propositions, **budget))
            else:
                hit = (buchi, Monitor(buchi, self.propositions, formula=formula, tracking=self.tracking,
                                       **self._monitor_budget))
            self._task_cache[text] = hit
        return hit

    # ------------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Rebuild the world (fresh pymunk space), reset the internal state and the monitor with σ_0."""
        from ltl_envs.world.sim import Simulation

        options = check_reset_arguments(seed, options, RESET_OPTIONS)  # before anything changes
        before = (copy.deepcopy(self._np_random), self._np_random_seed, self.tasks.current)
        layout = (self.scenario, self.membership, self._region_masks)
        super().reset(seed=seed)  # the episode's generator: a sampled task is drawn from it
        try:  # the episode's task: pinned, else drawn from this episode's np_random, else the fixed one
            if self.layouts is not None:  # the episode's layout first, from the same generator
                self._use_layout(self.layouts.draw(self.np_random, self.scenario.task))
            accept = None
            if self.feasible is not None:
                self.feasible.use(self.scenario, self._start_nodes())
                accept = self._feasible_task
            from ltl_envs.envs.feasibility import MAX_DRAWS

            entry = self.tasks.episode(self.np_random, options.get("task"), accept=accept, max_draws=MAX_DRAWS)
            buchi, monitor = entry.buchi, entry.monitor
            self.tasks.check_room(entry, self._automaton_states_needed(buchi, monitor), self.automaton_size,
                                  self._n_jump)
        except LtlEnvsError:  # a refused reset leaves the env as it was, its generator included
            self._np_random, self._np_random_seed, self.tasks.current = before
            if self.scenario is not layout[0]:
                self.scenario, self.membership, self._region_masks = layout
                if self.lidar is not None:
                    self.lidar.use(self.scenario.workspace, self._lidar_depth())
            raise
        self.buchi, self.monitor = buchi, monitor
        robots = self.scenario.robots
        if self.scenario.random_start:  # starts that name regions: a pose sampled from the seed
            from ltl_envs.world.start import sample_starts

            robots = sample_starts(self.scenario.workspace, robots, self.scenario.starts, self.np_random)
        self.sim = Simulation(self.scenario.workspace, robots, dt=self.dt,
                              substeps=self.substeps)
        self._internal = self._initial_internal
        self.membership.reset(self._positions())
        self._region = self._region_letter(update=False)
        self._letter = self._region | self._internal
        self.progress.reset(monitor, self._letter, self._positions(), cosafe=is_cosafe(buchi))
        self._action_failed = False
        self._jump_failed = False
        self._elapsed = 0
        self._frames_reset()
        sensed = None if self._sensing is None else self._sensing.reset(self._positions()[0])
        info = self._get_info()
        if sensed is not None:
            info["sensed"] = sensed
        return self._get_obs(), info

    def step(self, action):
        """Apply the action for ``dt``, read the new letter, advance the monitor, reward."""
        sim = self.sim
        if sim is None:
            raise RuntimeError("call reset() before step()")
        # ---- action: motion, or one discrete action of the action model (and the LDBA's jump)
        performed = 0
        failed = False
        if self._n_jump:
            action, jump = self._split_jump(action)
        if self._actions:
            check_action_dict(action, f"{{'move': array of shape {self._move_shape}, 'action': {self._choice_text}}}")
            move = action["move"]
            if not (move.__class__ is np.ndarray and move.shape == self._move_shape and move.dtype.kind == "f"):
                move = self._coerce_move(move)
            choice = action["action"]
            if self.n_robots == 1:
                k = check_discrete(choice, self._n_choice, "the discrete action")
                if k:
                    performed, failed = self._perform(k)
                    if performed:
                        move = self._zero_move
            else:
                choices = self._coerce_choices(choice)
                if any(choices):
                    move = np.array(move, dtype=float)
                for i, k in enumerate(choices):
                    if k:
                        done, bad = self._perform(k, i)
                        performed |= done
                        failed |= bad
                        if done:
                            move[i] = 0.0
        else:
            move = action
            if not (move.__class__ is np.ndarray and move.shape == self._move_shape and move.dtype.kind == "f"):
                move = self._coerce_move(move)
        # ---- dynamics (the Simulation clips to each robot's bounds)
        sim.step(move)
        positions = self._positions()  # read once: membership and the task score use them
        # ---- the trace letter and the automaton
        region = self._region_letter(positions=positions)
        self._region = region
        letter = region | self._internal | performed
        self._letter = letter
        if self._n_jump:  # the ε-jump, before the step's letter is read
            self._jump_failed = bool(jump) and not self.monitor.jump(jump)
        reward, terminated = self.progress.advance(letter)  # termination and reward
        self._elapsed += 1
        limit = self.max_episode_steps
        truncated = limit is not None and self._elapsed >= limit
        self._action_failed = failed
        self._frames_step()
        info = self._get_info()
        if self._sensing is not None:  # issue 11: the changes of the robot's sensed belief
            info["sensed"] = self._sensing.update(positions[0])
        self.progress.record(info, positions, terminated or truncated)  # issue 10: the episode's task score
        return self._get_obs(), reward, terminated, truncated, info

    def _split_jump(self, action: Any) -> tuple[Any, int]:
        """tracking="ldba": the action without its ``jump`` part (a move, or the move/action dict), and the jump."""
        keys = "'move', 'action' and 'jump'" if self._actions else "'move' and 'jump'"
        if not isinstance(action, Mapping) or "jump" not in action or "move" not in action \
                or len(action) != 2 + bool(self._actions):
            shown = f"keys {sorted(map(str, action))}" if isinstance(action, Mapping) else type(action).__name__
            raise InvalidActionError(f"tracking='ldba' expects a dict with exactly the keys {keys} "
                                     f"(jump: 0 = none, k = the k-th ε-candidate), got {shown}")
        jump = check_discrete(action["jump"], self._n_jump, "the jump")
        if self._actions:
            return {"move": action["move"], "action": action["action"]}, jump
        return action["move"], jump

    @staticmethod
    def _automaton_states_needed(buchi: Buchi, monitor: Any) -> int:
        """Length of the ``automaton`` observation a task needs: |Q|, or the LDBA's states under ldba."""
        return monitor.n_states if getattr(monitor, "tracking", None) == "ldba" else buchi.n_states

    def _coerce_move(self, move: Any) -> np.ndarray:
        """The slow path of an action's motion part: a float array of the move shape, or InvalidActionError."""
        return check_move(move, self._move_shape)

    def _coerce_choices(self, choice: Any) -> list[int]:
        """The per-robot discrete choices (MultiDiscrete) as a list of ints, or InvalidActionError."""
        n = self.n_robots
        arr = np.asarray(choice) if not isinstance(choice, (str, bytes, Mapping)) else None
        if arr is None or arr.shape != (n,) or arr.dtype.kind not in INTEGER_KINDS:
            shown = f"{arr.dtype} array of shape {arr.shape}" if arr is not None else type(choice).__name__
            raise InvalidActionError(f"expected {n} integer choices (one per robot, each in 0..{self._n_choice - 1}), "
                                     f"got {shown} {choice!r:.60}")
        return [check_discrete(k, self._n_choice, f"the discrete action of robot {i}") for i, k in enumerate(arr.tolist())]

    def _perform(self, k: int, robot: int = 0) -> tuple[int, bool]:
        """Try action k (1-based) where ``robot`` stands; returns (action bit or 0, failed)."""
        if not 1 <= k <= len(self._actions):
            raise InvalidActionError(f"action index must be in 0..{len(self._actions)}, got {k}")
        pos, neg, set_, clear, abit = self._action_masks[k - 1]
        here = self.membership.update(self._positions())[robot]  # where it stands now (issue 10 membership)
        cur = self._region_masks[here] | self._internal
        if cur & pos != pos or cur & neg:
            return 0, True
        self._internal = (self._internal & ~clear) | set_
        return abit, False

    def _region_letter(self, update: bool = True, positions: list[tuple[float, float]] | None = None) -> int:
        """The region part of the letter; the one hook of region membership (``labels``)."""
        masks = self._region_masks
        if update:
            regions = self.membership.update(self._positions() if positions is None else positions)
        else:
            regions = self.membership.current
        if self.n_robots == 1:
            return masks[regions[0]]
        out = 0
        for k in regions:
            out |= masks[k]
        return out

    def _positions(self) -> list[tuple[float, float]]:
        sim = self.sim
        return [sim.position(i) for i in range(self.n_robots)]

    # ------------------------------------------------------------------ observation / info
    def _get_obs(self) -> dict[str, np.ndarray]:
        letter = self._letter
        arr = self._label_arrays.get(letter)
        if arr is None:
            arr = np.array([(letter >> i) & 1 for i in range(len(self.propositions))], dtype=np.int8)
            self._label_arrays[letter] = arr
        auto, marks = self.progress.observation()
        # the true state: robots cannot leave the bounds (ltl_envs.world.sim), so nothing is clipped
        if self.n_robots == 1:  # plain floats: cheaper than numpy ufuncs on 3 numbers
            x, y, h = self.sim.state(0).tolist()
            state = np.array((x, y, (h + math.pi) % _TWO_PI - math.pi), dtype=np.float32)
        else:
            st = self.sim.states()
            st[:, 2] = (st[:, 2] + math.pi) % _TWO_PI - math.pi
            state = st.astype(np.float32)
        obs = {"state": state, "label": arr.copy(), "automaton": auto, "marks": marks}
        if self._observe_belief:
            obs.update(self._sensing.observation())
        if self.tasks.space is not None:
            obs["task"] = self.tasks.observation(self.progress.verdict)
        if self.lidar is not None:
            x, y, h = state.tolist() if self.n_robots == 1 else state[0].tolist()
            unicycle = self.sim.robots[0].dynamics == "unicycle"
            obs["lidar"] = self.lidar.observe(x, y, h if unicycle else 0.0)
        return obs

    def _get_info(self) -> dict[str, Any]:
        letter = self._letter
        labels = self._label_sets.get(letter)
        if labels is None:
            labels = frozenset(p for i, p in enumerate(self.propositions) if letter >> i & 1)
            self._label_sets[letter] = labels
        info = self.progress.info(labels, self._action_failed)
        info["task"] = self.tasks.current.text
        if self._n_jump:
            v = self.progress.verdict
            info.update(ldba_state=v.index, jump_candidates=self.monitor.candidates(v), jump_failed=self._jump_failed)
        return info

    def initial_belief(self) -> "Belief":
        """A fresh copy of the robot's initial :class:`~ltl_envs.world.knowledge.Belief` (the
        scenario's ``[knowledge]``, before any sensing; the workspace itself under full knowledge)."""
        if self._sensing is not None:
            return self._sensing.initial.copy()
        if self.n_robots != 1:
            raise ParameterError(f"initial_belief() is a single robot's; {self.scenario.name!r} has "
                                 f"{self.n_robots} robots (team envs: TeamEnv.initial_belief(agent))")
        return self.scenario.knowledge.belief(self.scenario.workspace, self.scenario.robot.radius)

    # ------------------------------------------------------------------ rendering
    def _render_robots(self):
        return self.scenario.robots

    def close(self) -> None:
        """Close the window, if any; safe to call more than once."""
        self._close_renderer()
        self.sim = None
