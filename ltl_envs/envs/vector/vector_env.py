"""N single-robot LTL envs as one Gymnasium vector env, stepped in one batched call.

``gymnasium.make_vec("ltl_envs/X-v0", num_envs=N, vectorization_mode="vector_entry_point", **kwargs)``
builds an :class:`LtlVectorEnv`: the same episodes as N ``gymnasium.make("ltl_envs/X-v0", **kwargs)``
envs reset with seeds s, s+1, …, s+N−1, through autoresets (tested against Gymnasium's
``SyncVectorEnv`` of the single env).

The batched kernel (``env.batched`` is True)
-------------------------------------------
For a one-robot scenario without sensing, with subset or breakpoint tracking (every built-in id's
default but the sensing ids', with ``task=``, ``dynamics=``, ``labels=``, ``tracking=``
"subset"/"breakpoint"/"auto", ``task_sampler=``, ``sampler_kwargs=``, ``task_obs=``,
``feasible_only=``, ``reset(options={"task": F})``, ``lidar=``, the named per-episode ``layouts=``
of :data:`BATCHED_LAYOUTS` (Zones-v0) and action models (PickDrop-v0)), one
:meth:`LtlVectorEnv.step` is a handful of numpy calls over all N worlds, with nothing per env in
Python:

- physics: :class:`~ltl_envs.world.batch_sim.BatchSimulation` (robots in shared pymunk spaces,
  ``pymunk.batch`` reads and writes, the contact projection in numpy);
- labels: :meth:`RegionMembership.update_many <ltl_envs.world.membership.RegionMembership.update_many>`,
  the footprint-hysteresis rule in numpy; under per-episode layouts
  :class:`~ltl_envs.world.membership.LayoutMembership`, the same rule over each env's own disks
  held as (N, K) arrays; env i's region r reads the table column ``region_col[i, r + 1]`` (its
  layout's letter);
- actions (Table 3.1): each env's internal state is an int64 mask; a step checks every env's
  discrete action's precondition against its current letter, applies the effects and the action
  bit, and holds still the robots that acted, in array operations (``LtlEnv._perform``'s rule);
  a letter's table column is then found by a sorted lookup (new letters get a column once);
- lidar: :func:`~ltl_envs.envs.lidar.ray_distances` over every env's own disks at once, the
  function the single env's :meth:`RegionLidar.observe <ltl_envs.envs.lidar.RegionLidar.observe>`
  calls with N = 1 (element-wise, so the same bits);
- task: :class:`~ltl_envs.envs.vector.verdicts.VerdictTable`, integer tables over rows =
  (task, tracker state) (row × letter → row, and per row the reward, termination,
  ``automaton``/``marks`` rows and the ``task`` observation) filled lazily from the single env's
  own :class:`~ltl_envs.envs.monitor.Monitor` and task encoder; each env holds its row, so N envs
  with N different tasks advance in one fancy index;
- task score: :class:`~ltl_envs.envs.score.ScoreArrays` (its summary is the single env's rule).

Python runs per env only where an episode starts or ends: the episode's layout drawn by the
single env's :class:`~ltl_envs.envs.layout_source.LayoutSource` (and rebuilt by its
``_use_layout``), its task drawn by the single env's own
:class:`~ltl_envs.envs.task_source.TaskSource` (with ``feasible_only``'s redraws), then a start
pose sampled by :func:`~ltl_envs.world.start.sample_starts`, all from that env's generator in the
single env's order; the ``episode_task`` summary. A task met for the first time gets a slot in
the table (its automaton and encoder are the single env's, cached by formula text). The physics
of every layout is the first's (a layout that moved walls or obstacles is refused: a named
generator's never do).

The fallback (``env.batched`` is False)
---------------------------------------
Every other configuration steps N single-env kernels through Gymnasium's own ``SyncVectorEnv``:
the same API and results, at the single env's speed. :attr:`LtlVectorEnv.batched` and
:attr:`LtlVectorEnv.fallback_reason` say which path is in use. What still falls back, and why:

- ``tracking="ldba"``: the agent's ε-jump moves the tracker before the letter is read, so a
  batched step needs a (row, jump) → row table besides the letter table, and
  :class:`~ltl_envs.envs.ldba_tracking.LdbaTracker` has no stateless successor (its pre-initial
  verdict shares its index with the initial LDBA state, its sink is −1, where the table keys rows
  by a Monitor's interned index with 0 = Q_0); ``info["jump_candidates"]`` is a tuple per env;
- sensing (``sensing=True``, partial knowledge, ``observe_belief``): each env's sensed belief is a
  :class:`~ltl_envs.world.knowledge.Belief` updated from the regions and passages meeting the
  sensing disk, and ``info["sensed"]`` a :class:`~ltl_envs.world.knowledge.Sense` per env and
  step: Python objects that would need a numpy form of :mod:`ltl_envs.envs.sensing` first;
- several robots per env: :class:`~ltl_envs.world.batch_sim.BatchSimulation` has one robot per
  world (the letter would be the OR over (N, robots) memberships);
- ``layouts=`` given as a callable: its layouts may move walls or obstacles, and the worlds of a
  pymunk space share its static geometry (the named generators' layouts never do);
- an action model over more than 62 propositions (letters are int64 masks).

Conventions
-----------
- ``autoreset_mode`` (keyword; ``metadata["autoreset_mode"]``): Gymnasium's NextStep (default),
  SameStep (``info["final_obs"]``/``info["final_info"]``) or Disabled (reset ended envs with
  ``reset(options={"reset_mask": mask})``).
- ``info``: a dict of arrays with ``_key`` masks, as ``SyncVectorEnv`` builds it. The batched
  kernel gives the single env's per-step scalar keys (``violation``, ``satisfied``,
  ``accepting``, ``accepting_visits``, ``exact``, ``action_failed``, ``task``: the episode's task
  text), not the set-valued ``label`` and ``automaton_states`` (the observation has both). At
  episode ends, masked:
  ``is_success`` (bool) and ``episode_task``, an object array of the single env's summary dicts
  (None where the episode goes on) on both paths — whole dicts, since Gymnasium's field-by-field
  batching cannot hold their int-or-None fields (:class:`~ltl_envs.envs.vector.EpisodeTaskObject`).
- ``reset(seed=s)``: env i is seeded s + i (a list gives one seed per env).
  ``reset(options={"task": F})`` pins F in every env reset (as ``SyncVectorEnv`` passes the options
  to each), for that episode; the autoresets after it draw again.
- ``render()`` draws env 0 (in its episode's layout); ``close()`` frees the spaces.
"""

from __future__ import annotations

import copy
import math
from typing import Any, Mapping

import gymnasium
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ltl_envs.envs.layout_source import LAYOUTS
from ltl_envs.envs.lidar import ray_distances
from ltl_envs.envs.ltl_env import RESET_OPTIONS, LtlEnv
from ltl_envs.envs.score import ScoreArrays, is_cosafe
from ltl_envs.envs.validation import INTEGER_KINDS, check_action_dict, check_move, check_reset_arguments
from ltl_envs.envs.vector.sync import EpisodeTaskObject
from ltl_envs.envs.vector.verdicts import VerdictTable
from ltl_envs.errors import InvalidActionError, LtlEnvsError, ParameterError

__all__ = ["LtlVectorEnv", "DEFAULT_SHARD", "BATCHED_LAYOUTS"]

#: robots per pymunk space in the batched kernel (measured: :mod:`ltl_envs.world.batch_sim`)
DEFAULT_SHARD = 64
#: the layout generators (by name) the batched kernel steps: their layouts keep the first's walls
#: and obstacles (its physics) and have the same number of disk regions (checked at every draw)
BATCHED_LAYOUTS = tuple(LAYOUTS)
_TWO_PI = 2.0 * math.pi
_MODES = {m.value: m for m in AutoresetMode}


def _autoreset_mode(mode: Any) -> AutoresetMode:
    if isinstance(mode, AutoresetMode):
        return mode
    if isinstance(mode, str) and mode in _MODES:
        return _MODES[mode]
    raise ParameterError(f"autoreset_mode must be a gymnasium.vector.AutoresetMode or one of {sorted(_MODES)}, "
                         f"got {mode!r:.80}")


class LtlVectorEnv(VectorEnv):
    """``num_envs`` copies of :class:`~ltl_envs.envs.ltl_env.LtlEnv` (module docstring).

    Parameters
    ----------
    num_envs : int
    autoreset_mode : AutoresetMode or str
        ``"NextStep"`` (default), ``"SameStep"`` or ``"Disabled"``.
    max_episode_steps : int, optional
        The time limit; default the scenario's (as the registered ids).
    shard_size : int
        Robots per pymunk space in the batched kernel.
    threads : int
        Threads stepping those spaces (:class:`~ltl_envs.world.batch_sim.BatchSimulation`).
    **env_kwargs
        The single env's arguments (``scenario=``, ``task=``, ``dynamics=``, ...).

    Examples
    --------
    >>> import gymnasium, numpy as np, ltl_envs
    >>> envs = gymnasium.make_vec("ltl_envs/OfficeDeliver-v0", num_envs=4, vectorization_mode="vector_entry_point")
    >>> envs.unwrapped.batched, envs.single_action_space.shape, envs.action_space.shape
    (True, (2,), (4, 2))
    >>> obs, info = envs.reset(seed=0)
    >>> obs["state"].shape, info["violation"].tolist()
    ((4, 3), [False, False, False, False])
    >>> obs, reward, terminated, truncated, info = envs.step(np.zeros((4, 2), np.float32))
    >>> reward.tolist(), terminated.tolist()
    ([0.0, 0.0, 0.0, 0.0], [False, False, False, False])
    >>> envs.close()
    """

    metadata = {"render_modes": ["rgb_array"], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, *, autoreset_mode: Any = AutoresetMode.NEXT_STEP,
                 max_episode_steps: int | None = None, shard_size: int = DEFAULT_SHARD, threads: int = 1,
                 **env_kwargs: Any) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ParameterError(f"num_envs must be a positive integer, got {num_envs!r}")
        if isinstance(shard_size, bool) or not isinstance(shard_size, (int, np.integer)) or shard_size < 1:
            raise ParameterError(f"shard_size must be a positive integer, got {shard_size!r}")
        self.num_envs = n = int(num_envs)
        self.autoreset_mode = _autoreset_mode(autoreset_mode)
        self.metadata = dict(self.metadata, autoreset_mode=self.autoreset_mode)
        limit = "scenario" if max_episode_steps is None else max_episode_steps
        self._env_kwargs = dict(env_kwargs, max_episode_steps=limit)
        self.render_mode = env_kwargs.get("render_mode")
        kernel = LtlEnv(**self._env_kwargs)  # the single env: spaces, scenario, task, monitor, letters
        self.kernel = kernel
        self.single_observation_space = kernel.observation_space
        self.single_action_space = kernel.action_space
        self.observation_space = batch_space(self.single_observation_space, n)
        self.action_space = batch_space(self.single_action_space, n)
        self.max_episode_steps = kernel.max_episode_steps
        self.fallback_reason = self._fallback_reason(kernel)
        self.batched = self.fallback_reason is None
        self._renderer = None
        if self.batched:
            self._build(int(shard_size), threads)
        else:
            kwargs = self._env_kwargs
            # each summary as one object cell: Gymnasium would batch its int-or-None fields into
            # typed arrays and fail (EpisodeTaskObject); _whole_summaries turns the cells into dicts
            self._sync = gymnasium.vector.SyncVectorEnv([lambda: EpisodeTaskObject(LtlEnv(**kwargs)) for _ in range(n)],
                                                        autoreset_mode=self.autoreset_mode)
        self._ready = False

    @staticmethod
    def _fallback_reason(env: LtlEnv) -> str | None:
        """Why ``env``'s configuration is stepped by single-env kernels, or None when it is batched."""
        if env.n_robots != 1:
            return f"{env.n_robots} robots"
        if env._actions and len(env.propositions) > 62:
            return "an action model over more than 62 propositions (letters are int64 masks)"
        if env.tracking == "ldba":
            return "tracking='ldba'"
        if env._sensing is not None:
            return "sensing"
        if env.layouts is not None and env.layouts.name not in BATCHED_LAYOUTS:
            return "per-episode layouts from a callable"
        return None

    # ------------------------------------------------------------------ batched kernel: construction
    def _build(self, shard: int, threads: int) -> None:
        from ltl_envs.world.batch_sim import BatchSimulation

        k, n = self.kernel, self.num_envs
        sc = k.scenario
        self._robot = sc.robots[0]
        self.sim = BatchSimulation(sc.workspace, self._robot, n, dt=k.dt, substeps=k.substeps, shard=shard,
                                   threads=threads)
        # the tasks: one slot of the verdict table per task text (its tracker, encoder, score class)
        first = k.tasks.default
        self._table = VerdictTable(first.monitor, [], k.progress.rewards, k.automaton_size,
                                   encoder=first.encoder, obs_space=k.tasks.space)
        # letters: env i in region r (-1 = free space) reads column region_col[i, r + 1] of the table
        # (no actions: the internal state is fixed); label_rows[column] is obs["label"]
        self._label_rows = np.zeros((0, len(k.propositions)), dtype=np.int8)
        n_regions = len(sc.workspace.regions)
        self._region_col = np.tile(self._columns(k._region_masks), (n, 1))
        self._env_index = np.arange(n)
        self._col = np.zeros(n, dtype=np.int64)  # each env's current column
        # an action model (Table 3.1): each env's internal state and action bit; letters -> columns
        self._action_masks = None
        if k._actions:
            self._action_masks = np.array(k._action_masks, dtype=np.int64).reshape(-1, 5)  # pos, neg, set, clear, bit
            self._region_letters = np.tile(self._letters_of(k._region_masks), (n, 1))
            self._internal = np.full(n, k._initial_internal, dtype=np.int64)
            self._performed = np.zeros(n, dtype=np.int64)
            self._letter_keys = np.zeros(0, dtype=np.int64)  # known letters, sorted, and their columns
            self._letter_cols = np.zeros(0, dtype=np.int64)
        # per-episode layouts (BATCHED_LAYOUTS): each env's disks as arrays; the physics is the first's
        self._layouts: list[Any] = [sc] * n
        self._membership = None
        if k.layouts is not None:
            from ltl_envs.world.membership import LayoutMembership

            self._membership = LayoutMembership(n, n_regions, self._robot.radius, k.membership.rule,
                                                sc.workspace.partition)
            self._walls = (sc.workspace.all_walls, sc.workspace.obstacles)
        # the lidar: every env's disks as (N, K, ...) arrays, one ray_distances call for all N
        self._lidar = None
        if k.lidar is not None:
            centres, radii, rows = k.lidar.arrays()  # the disks the single env's lidar sees
            self._lidar = [np.tile(centres, (n, 1, 1)), np.tile(radii, (n, 1)), np.tile(rows, (n, 1, 1))]
            self._unicycle = self._robot.dynamics == "unicycle"
        self._slots: dict[str, int] = {first.text: 0}
        self._slot_text = np.array([first.text], dtype=object)
        self._slot_cosafe = [is_cosafe(first.buchi)]
        self._slot_exact = np.array([first.monitor.exact], dtype=object)
        self._exact_decided = first.monitor.exact is not None
        self._task = np.zeros(n, dtype=np.int64)  # each env's slot
        self._failed = np.zeros(n, dtype=bool)  # info["action_failed"]
        if k.feasible is not None and k.layouts is None:  # feasible_only: one layout, one abstraction
            k.feasible.use(k.scenario, k._start_nodes())
        self._score = ScoreArrays(n, k.task_score.gamma)
        self._rngs: list[np.random.Generator | None] = [None] * n
        self._region = np.full(n, -1, dtype=np.int64)
        self._verdict = np.zeros(n, dtype=np.int64)
        self._visits = np.zeros(n, dtype=np.int64)
        self._elapsed = np.zeros(n, dtype=np.int64)
        self._pending = np.zeros(n, dtype=bool)
        self._states = np.zeros((n, 3))

    # ------------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        """Reset every env (or those of ``options["reset_mask"]``); seed s gives env i the seed s + i."""
        if not self.batched:
            self._ready = True
            obs, info = self._sync.reset(seed=seed, options=options)
            return obs, _whole_summaries(info)
        n = self.num_envs
        if seed is None:
            seeds: list = [None] * n
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            seeds = [int(seed) + i for i in range(n)]
        elif isinstance(seed, (list, tuple)) and len(seed) == n:
            seeds = list(seed)
        else:
            raise ParameterError(f"seed must be None, an int or a list of {n} seeds, got {seed!r:.80}")
        options = check_reset_arguments(None, options, ("reset_mask", *RESET_OPTIONS))
        mask = options.pop("reset_mask", None)
        if mask is None:
            mask = np.ones(n, dtype=bool)
        elif not (isinstance(mask, np.ndarray) and mask.shape == (n,) and mask.dtype == np.bool_ and mask.any()):
            raise ParameterError(f"options['reset_mask'] must be a bool array of shape ({n},) with a True, got "
                                 f"{mask!r:.80}")
        from gymnasium.utils import seeding

        pinned = options.get("task")
        if pinned is not None:  # a bad task is refused before anything changes
            self.kernel.tasks.entry(pinned)
        before = list(self._rngs)
        for i in np.flatnonzero(mask).tolist():
            if seeds[i] is not None or self._rngs[i] is None:
                self._rngs[i], _ = seeding.np_random(seeds[i])
            else:  # the generator goes on; a refused reset (feasible_only, a task too big) restores it
                self._rngs[i] = copy.deepcopy(self._rngs[i])
        try:
            self._reset_worlds(mask, pinned)
        except LtlEnvsError:
            self._rngs = before
            raise
        self._pending &= ~mask
        self._ready = True
        obs = self._obs()
        info = self._info()
        if not mask.all():  # only the reset envs' info (as SyncVectorEnv gives it)
            info = {key: (np.where(mask, value, False) if key.startswith("_") else _blank_outside(value, mask))
                    for key, value in info.items()}
        return obs, info

    def _reset_worlds(self, mask: np.ndarray, pinned: Any = None) -> None:
        """New episodes in the worlds of ``mask``: each env's task and start pose from its generator
        (the single env's draws, in its order), σ_0, S_0. Nothing changes before every draw is done."""
        from ltl_envs.envs.feasibility import MAX_DRAWS

        k = self.kernel
        sc = k.scenario
        idx = np.flatnonzero(mask)
        poses = np.empty((len(idx), 3))
        slots = np.empty(len(idx), dtype=np.int64)
        accept = None if k.feasible is None else k._feasible_task
        layouts: list[tuple] = []
        for j, i in enumerate(idx.tolist()):  # per episode start: the single env's own samplers
            rng = self._rngs[i]
            if k.layouts is not None:  # the layout first: the single env's draw and rebuild (LtlEnv._use_layout)
                k._use_layout(k.layouts.draw(rng, k.scenario.task))
                sc = k.scenario
                if (sc.workspace.all_walls, sc.workspace.obstacles) != self._walls:
                    raise ParameterError(f"layouts {k.layouts.name!r} moved walls or obstacles, which the batched "
                                         f"vector env's physics keeps; use vectorization_mode='sync'")
                if k.feasible is not None:
                    k.feasible.use(sc, k._start_nodes())
                layouts.append((i, sc, k.membership, self._columns(k._region_masks), k._region_masks,
                                None if k.lidar is None else k.lidar.arrays()))
            entry = k.tasks.episode(rng, pinned, accept=accept, max_draws=MAX_DRAWS)  # then the task
            k.tasks.check_room(entry, k._automaton_states_needed(entry.buchi, entry.monitor), k.automaton_size,
                               k._n_jump)
            slots[j] = self._slot(entry)
            robots = sc.robots
            if sc.random_start:
                from ltl_envs.world.start import sample_starts

                robots = sample_starts(sc.workspace, robots, sc.starts, rng)
            r = robots[0]
            poses[j] = (r.start[0], r.start[1], r.heading)
        self.sim.teleport(mask, poses)
        self._states = self.sim.states()
        pts = poses[:, :2]
        self._task[idx] = slots
        for i, layout, membership, cols, masks, seen in layouts:
            self._layouts[i] = layout
            self._membership.use(i, membership)
            self._region_col[i] = cols
            if self._action_masks is not None:
                self._region_letters[i] = self._letters_of(masks)
            if self._lidar is not None:
                for array, value in zip(self._lidar, seen):
                    array[i] = value
        if self._membership is None:
            self._region[idx] = k.membership.reset_many(pts)
        else:
            self._region[idx] = self._membership.reset_many(idx, pts)
        self._failed[idx] = False
        if self._action_masks is None:
            self._col[idx] = self._region_col[idx, self._region[idx] + 1]
        else:
            self._internal[idx] = k._initial_internal
            self._performed[idx] = 0
            self._col[idx] = self._letter_columns(self._region_letters[idx, self._region[idx] + 1]
                                                  | self._internal[idx])
        self._verdict[idx] = self._table.reset(self._col[idx], slots)
        self._visits[idx] = 0
        self._elapsed[idx] = 0
        self._score.reset(mask, pts)

    @staticmethod
    def _letters_of(region_masks: list[int]) -> np.ndarray:
        """Free space's and each region's letter (``LtlEnv``'s region masks have free space last)."""
        return np.array([region_masks[-1], *region_masks[:-1]], dtype=np.int64)

    def _columns(self, region_masks: list[int]) -> np.ndarray:
        """The table columns of free space and of each region with the initial internal state."""
        return self._add_letters([int(m) | self.kernel._initial_internal for m in self._letters_of(region_masks)])

    def _letter_columns(self, letters: np.ndarray) -> np.ndarray:
        """The columns of ``letters`` (int64 masks; an action model's), by a sorted lookup; letters
        not seen before get a column (once each)."""
        keys = self._letter_keys
        at = np.minimum(np.searchsorted(keys, letters), max(len(keys) - 1, 0))
        if len(keys) == 0 or not (keys[at] == letters).all():
            new = np.unique(letters if len(keys) == 0 else letters[keys[at] != letters])
            cols = self._add_letters(new.tolist())
            keys = np.concatenate([keys, new])
            order = np.argsort(keys, kind="stable")
            self._letter_keys, self._letter_cols = keys[order], np.concatenate([self._letter_cols, cols])[order]
            keys = self._letter_keys
            at = np.searchsorted(keys, letters)
        return self._letter_cols[at]

    def _add_letters(self, letters: list[int]) -> np.ndarray:
        """The table columns of ``letters``, adding columns and ``label`` rows for letters not seen before."""
        k = self.kernel
        cols = [self._table.column(x) for x in letters]
        have = len(self._label_rows)
        if len(self._table.letters) > have:
            n_props = len(k.propositions)
            new = [[(x >> b) & 1 for b in range(n_props)] for x in self._table.letters[have:]]
            self._label_rows = np.concatenate([self._label_rows, np.array(new, dtype=np.int8).reshape(-1, n_props)])
        return np.array(cols, dtype=np.int64)

    def _slot(self, entry: Any) -> int:
        """The verdict-table slot of a task (a :class:`~ltl_envs.envs.task_source.TaskEntry`), added
        the first time the task is drawn."""
        slot = self._slots.get(entry.text)
        if slot is None:
            slot = self._slots[entry.text] = self._table.add(entry.monitor, entry.encoder)
            self._slot_text = np.append(self._slot_text, np.array([entry.text], dtype=object))
            self._slot_cosafe.append(is_cosafe(entry.buchi))
            self._slot_exact = np.append(self._slot_exact, np.array([entry.monitor.exact], dtype=object))
            self._exact_decided &= entry.monitor.exact is not None
        return slot

    def step(self, actions: Any):
        """One step of every env (module docstring for autoreset and info)."""
        if not self.batched:
            obs, reward, terminated, truncated, info = self._sync.step(actions)
            return obs, reward, terminated, truncated, _whole_summaries(info)
        if not self._ready:
            raise RuntimeError("call reset() before step()")
        n = self.num_envs
        pending = self._pending
        active = ~pending
        if self._action_masks is None:
            a, choice = actions, None
        else:
            a, choice = self._split_action(actions, active)
        if not (a.__class__ is np.ndarray and a.shape == (n, 2) and a.dtype.kind == "f"):
            a = check_move(a, (n, 2), f"the moves of the {n} envs" if choice is not None else
                           f"the actions of the {n} envs")
        bad = ~np.isfinite(a).all(axis=1) & active
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise InvalidActionError(f"action of env {i} must be finite, got {a[i].tolist()}")
        if choice is not None:  # the discrete actions, where the robots stand (they stay put that step)
            a = self._perform(choice, active, a)
        # ---- physics, labels, automaton: every active world at once
        self.sim.step(a, active)
        self._states = self.sim.states()
        pos = self.sim.positions
        membership = self.kernel.membership if self._membership is None else self._membership
        region = membership.update_many(pos, self._region)
        self._region = np.where(active, region, self._region)
        table = self._table
        if self._action_masks is None:
            self._col = self._region_col[self._env_index, self._region + 1]
        else:
            self._col = self._letter_columns(self._region_letters[self._env_index, self._region + 1]
                                             | self._internal | self._performed)
        verdict = np.where(active, table.advance(self._verdict, self._col), self._verdict)
        self._verdict = verdict
        reward = np.where(active, table.reward[verdict], 0.0)
        terminated = active & table.terminal[verdict]
        accepting = table.accepting[verdict]
        self._visits += active & accepting
        self._elapsed += active
        truncated = active & (self._elapsed >= self.max_episode_steps) if self.max_episode_steps else \
            np.zeros(n, dtype=bool)
        self._score.record(active, pos, table.violation[verdict], table.satisfied[verdict], accepting)
        ended = terminated | truncated
        mode = self.autoreset_mode
        if mode == AutoresetMode.SAME_STEP and ended.any():
            final_obs, final_info = self._obs(), self._info(ended, only=ended)
        if pending.any():  # NextStep: the envs that ended last step start anew instead of stepping
            self._reset_worlds(pending)
        if mode == AutoresetMode.SAME_STEP:
            if ended.any():
                self._reset_worlds(ended)
            info = self._info()
            if ended.any():
                info["final_obs"] = np.array([None] * n, dtype=object)
                for i in np.flatnonzero(ended).tolist():
                    info["final_obs"][i] = {key: value[i] for key, value in final_obs.items()}
                info["_final_obs"] = ended.copy()
                info["final_info"] = final_info
                info["_final_info"] = ended.copy()
            self._pending = np.zeros(n, dtype=bool)
        else:
            info = self._info(ended)
            self._pending = ended if mode == AutoresetMode.NEXT_STEP else np.zeros(n, dtype=bool)
        return self._obs(), reward, terminated, truncated, info

    def _split_action(self, actions: Any, active: np.ndarray) -> tuple[Any, np.ndarray]:
        """An action model's ``{"move": (N, 2), "action": (N,) ints}``: the moves and the checked choices."""
        n, k = self.num_envs, len(self.kernel._actions)
        check_action_dict(actions, f"{{'move': array of shape ({n}, 2), 'action': {n} integers in 0..{k}}}")
        choice = actions["action"]
        if not (isinstance(choice, np.ndarray) and choice.shape == (n,) and choice.dtype.kind in INTEGER_KINDS):
            shown = (f"{choice.dtype} array of shape {choice.shape}" if isinstance(choice, np.ndarray)
                     else type(choice).__name__)
            raise InvalidActionError(f"the discrete actions of the {n} envs must be an integer array of shape "
                                     f"({n},), got {shown}")
        out = active & ((choice < 0) | (choice > k))
        if out.any():
            i = int(np.flatnonzero(out)[0])
            raise InvalidActionError(f"the discrete action of env {i} must be an integer in 0..{k}, got "
                                     f"{int(choice[i])}")
        return actions["move"], choice.astype(np.int64)

    def _perform(self, choice: np.ndarray, active: np.ndarray, move: np.ndarray) -> np.ndarray:
        """Each env's action ``choice`` (1-based; 0: none) where its robot stands, as ``LtlEnv._perform``:
        if the precondition holds in the current letter the effects update the internal state,
        the action's bit joins this step's letter and the robot stays put; else
        ``info["action_failed"]``. Returns the moves. (The single env re-reads the membership at the
        unchanged position first, which leaves it as it is: the region is the last step's.)"""
        go = active & (choice > 0)
        self._performed = np.zeros(self.num_envs, dtype=np.int64)
        self._failed = np.zeros(self.num_envs, dtype=bool)
        if not go.any():
            return move
        m = self._action_masks[choice - 1]  # rows of choice 0 are read but never used
        pos, neg, set_, clear, bit = m[:, 0], m[:, 1], m[:, 2], m[:, 3], m[:, 4]
        cur = self._region_letters[self._env_index, self._region + 1] | self._internal
        ok = go & ((cur & pos) == pos) & ((cur & neg) == 0)
        self._internal = np.where(ok, (self._internal & ~clear) | set_, self._internal)
        self._performed = np.where(ok, bit, 0)
        self._failed = go & ~ok
        return np.where((ok & (bit != 0))[:, None], 0.0, move)  # as LtlEnv.step: `if performed`

    # ------------------------------------------------------------------ observation / info
    def _obs(self) -> dict[str, np.ndarray]:
        st = self._states.copy()
        st[:, 2] = (st[:, 2] + math.pi) % _TWO_PI - math.pi
        state = st.astype(np.float32)
        v = self._verdict
        obs = {"state": state, "label": self._label_rows[self._col],
               "automaton": self._table.auto[v], "marks": self._table.marks[v]}
        if self._table.task_obs is not None:  # the episode's task at S_t: one row per (task, tracker state)
            obs["task"] = self._table.task_obs[v]
        if self._lidar is not None:  # read from the float32 state, as the single env does
            at = state.astype(float)
            heading = at[:, 2] if self._unicycle else np.zeros(len(at))
            lidar = self.kernel.lidar
            obs["lidar"] = ray_distances(at[:, :2], heading, *self._lidar, lidar.directions, lidar.max_range)
        return obs

    def _info(self, ended: np.ndarray | None = None, only: np.ndarray | None = None) -> dict[str, Any]:
        """The per-step keys of every env (or those of ``only``), and ``episode_task``/``is_success``
        of the ``ended`` ones."""
        n, v, t = self.num_envs, self._verdict, self._table
        every = np.ones(n, dtype=bool) if only is None else only
        info: dict[str, Any] = {}
        exact = self._slot_exact[self._task]  # the single env's types: bool, or None when undecided
        if self._exact_decided:
            exact = exact.astype(bool)
        for key, value in (("violation", t.violation[v]), ("satisfied", t.satisfied[v]),
                           ("accepting", t.accepting[v]), ("accepting_visits", self._visits.copy()),
                           ("exact", exact), ("action_failed", self._failed.copy()),
                           ("task", self._slot_text[self._task])):
            info[key] = value if only is None else _blank_outside(value, only)
            info["_" + key] = every.copy()
        if ended is not None and ended.any():
            summaries = np.full(n, None, dtype=object)
            success = np.zeros(n, dtype=bool)
            for i in np.flatnonzero(ended).tolist():
                summaries[i] = self._score.summary(i, self._slot_cosafe[self._task[i]])
                success[i] = summaries[i]["is_success"]
            info.update(episode_task=summaries, _episode_task=ended.copy(), is_success=success,
                        _is_success=ended.copy())
        return info

    # ------------------------------------------------------------------ rendering / closing
    def render(self) -> np.ndarray | None:
        """An RGB frame of env 0 (``render_mode="rgb_array"``)."""
        if not self.batched:
            frames = self._sync.call("render")
            return frames[0]
        if self.render_mode is None:
            gymnasium.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        if not self._ready:
            raise RuntimeError("call reset() before render()")
        if self._renderer is None:
            from ltl_envs.world.render import EnvRenderer

            k = self.kernel
            self._renderer = EnvRenderer("rgb_array", title=f"ltl_envs {k.scenario.name}",
                                         fps=k.metadata["render_fps"], size=k.render_size)
        sc = self._layouts[0]
        return self._renderer.render(sc.workspace, self._states[:1].copy(), sc.robots, None)

    def close_extras(self, **kwargs: Any) -> None:
        """Free the pymunk spaces (and the fallback's envs)."""
        if self.batched:
            if self.sim is not None:
                self.sim.close()
            self.sim = None
        else:
            self._sync.close()
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self.kernel.close()
        self._ready = False


def _blank_outside(value: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """``value`` where ``mask``, elsewhere what Gymnasium's info batching leaves (None, or 0 / False)."""
    if value.dtype == object:
        return np.where(mask, value, None)
    return np.where(mask, value, np.zeros((), dtype=value.dtype))


def _whole_summaries(info: dict[str, Any]) -> dict[str, Any]:
    """``info["episode_task"]`` (and its ``final_info``'s) as an object array of summary dicts,
    the batched path's layout, from EpisodeTaskObject's 0-d cells."""
    cells = info.get("episode_task")
    if cells is not None:
        info["episode_task"] = np.empty(len(cells), dtype=object)
        # Gymnasium fills the envs that did not end with 0
        info["episode_task"][:] = [c.item() if isinstance(c, np.ndarray) else (c if isinstance(c, dict) else None) for c in cells]
    final = info.get("final_info")
    if isinstance(final, dict):
        _whole_summaries(final)
    return info
