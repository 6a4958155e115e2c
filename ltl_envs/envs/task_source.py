"""Where an env's task comes from, episode by episode: a fixed task or a seeded task distribution.

:class:`TaskSource` is the per-episode task mechanism of :class:`~ltl_envs.envs.ltl_env.LtlEnv`
(issue 19). It owns

- the *sampler* (``task_sampler=NAME_OR_CALLABLE``, ``sampler_kwargs={...}``, made with
  :func:`ltl_envs.tasks.as_sampler`). A name is a family of :data:`ltl_envs.tasks.SAMPLERS` over
  the scenario's **region propositions** (:func:`region_propositions`: the propositions that label
  at least one region, sorted; not ``workspace.extra_props``, not internal propositions, not
  action names); a callable ``sampler(rng) -> str`` is used as it is;
- the cache by formula text of (automaton, monitor, task encoder): the env's translator
  (``translate(text) -> (buchi, monitor)``, itself cached by text) is called once per text and
  the encoder is built once per text, so a reset with a task seen before costs no translation;
- the task observation (``task_obs=``, ``task_obs_kwargs={...}``): one space for every task,
  :func:`ltl_envs.tasks.observation_space` of the env's propositions and the caps.

At every reset :meth:`episode` draws the task from the episode's generator (the env's
``np_random`` after ``super().reset(seed=...)``), *always*, also when ``reset(options={"task": F})``
pins a task (the pinned task wins): so the draws of the generator, and with them the start
layout sampled after it, are the same for a seed whether a task is pinned or not.

Sizes. The ``automaton``/``marks`` observations (``automaton_size``) and, under
``tracking="ldba"``, the ``jump`` action must have room for every task the sampler draws. The
source probes the sampler at construction with :data:`PROBE_DRAWS` draws from its own generator
``numpy.random.default_rng(PROBE_SEED)`` (not the env's: the episodes' draws are unchanged); every
probe task is translated (which also checks the sampler's output and the encoder's caps early, and
warms the cache). The default ``automaton_size`` is the next power of two at or above
:data:`PROBE_MARGIN` (2) times the largest need of the fixed task and the probe tasks (e.g. 8 for
``reach_avoid``'s defaults, 128 for ``eventually``'s, whose automata have up to about 65 states),
and the ``jump`` action has room for twice the probe's most ε-candidates; an explicit
``automaton_size`` smaller than a probe task's need is refused. The probe is a sample, not a proof: a task drawn later that needs more
raises a :class:`~ltl_envs.errors.ParameterError` naming the task, its need and the
``automaton_size`` to pass (never an IndexError).
"""

from __future__ import annotations

from typing import Any, Callable, Mapping, NamedTuple

import numpy as np

from ltl_envs.errors import LtlSyntaxError, ParameterError, UnknownPropositionError
from ltl_envs.logic.buchi import Buchi

__all__ = ["TaskSource", "TaskEntry", "region_propositions", "TASK_OBS_AUTO", "PROBE_DRAWS", "PROBE_SEED",
           "PROBE_MARGIN"]

#: ``task_obs``'s default: ``"reach_avoid"`` under a sampler, no task observation otherwise
TASK_OBS_AUTO = "auto"
#: sampler draws probed at construction, from ``numpy.random.default_rng(PROBE_SEED)``
PROBE_DRAWS = 32
PROBE_SEED = 0
#: under a sampler the default sizes are this many times the probe's largest need (then a power of two)
PROBE_MARGIN = 2


class TaskEntry(NamedTuple):
    """One task, cached by its text: automaton, monitor (or LDBA tracker), task encoder (or None)."""

    text: str
    buchi: Buchi
    monitor: Any
    encoder: Any


def region_propositions(scenario: Any) -> tuple[str, ...]:
    """The propositions that label at least one region of ``scenario``'s workspace, sorted."""
    props: set[str] = set()
    for region in scenario.workspace.regions:
        props.update(region.props)
    return tuple(sorted(props))


def task_text(task: Any) -> str:
    """LTL text of a task given as text, a Formula or a TaskSpec (as ``LtlEnv``'s ``task``)."""
    from ltl_envs.logic.formula import Formula
    from ltl_envs.scenarios.schema import TaskSpec

    if isinstance(task, TaskSpec):
        if not task.combined:
            raise ParameterError(f"the task {task!r} has no formula, hard or soft part")
        return task.combined
    if isinstance(task, Formula):
        return str(task)
    if isinstance(task, str):
        return task
    raise ParameterError(f"a task is LTL text, a Formula or a TaskSpec, got {type(task).__name__} {task!r}")


def _check_caps(kind: Any, caps: dict[str, Any]) -> None:
    """The caps must be keywords of the encoder ``kind`` (an unknown kind: UnknownNameError)."""
    import inspect

    from ltl_envs.tasks import TASK_ENCODERS, observation_space

    if kind not in TASK_ENCODERS:
        observation_space(kind, ("a",))  # raises UnknownNameError with a suggestion
    params = inspect.signature(TASK_ENCODERS[kind].space_for).parameters
    allowed = [n for n, p in params.items() if p.kind is p.KEYWORD_ONLY]
    unknown = sorted(str(k) for k in caps if k not in allowed)
    if unknown:
        raise ParameterError(f"task_obs_kwargs {unknown} are not caps of task_obs={kind!r} "
                             f"(it takes: {', '.join(allowed)})")


def _next_power_of_two(n: int) -> int:
    return 1 << max(0, int(n) - 1).bit_length()


class TaskSource:
    """The tasks of an env's episodes (module docstring).

    Parameters
    ----------
    translate : callable
        ``translate(text) -> (buchi, monitor)``: the env's translator (its budgets and tracking).
    propositions : tuple of str
        The env's propositions (the task observation's proposition axis).
    sampler_propositions : tuple of str
        What a sampler given by name draws over (the scenario's region propositions).
    default_task : str
        The fixed task (the scenario's, or the env's ``task=``).
    task_sampler, sampler_kwargs, task_obs, task_obs_kwargs
        The env's arguments of the same names.
    tracking : str
        The env's tracking (``"ldba"``: the tracker is an LDBA tracker).
    """

    def __init__(self, translate: Callable[[str], tuple[Buchi, Any]], propositions: tuple[str, ...],
                 sampler_propositions: tuple[str, ...], default_task: str, *, task_sampler: Any = None,
                 sampler_kwargs: Mapping[str, Any] | None = None, task_obs: Any = TASK_OBS_AUTO,
                 task_obs_kwargs: Mapping[str, Any] | None = None, tracking: str = "auto") -> None:
        from ltl_envs.tasks import as_sampler, observation_space

        self._translate = translate
        self.propositions = tuple(propositions)
        self.tracking = tracking
        if task_sampler is None:
            if sampler_kwargs:
                raise ParameterError(f"sampler_kwargs={sampler_kwargs!r:.80} needs a task_sampler "
                                     f"(a name such as 'reach_avoid' or a callable sampler(rng) -> str)")
            self.sampler = None
        else:
            self.sampler = as_sampler(task_sampler, tuple(sampler_propositions), sampler_kwargs)
        if task_obs is not None and not isinstance(task_obs, str):
            raise ParameterError(f"task_obs must be 'reach_avoid', 'graph', 'tokens', 'auto' or None, "
                                 f"got {type(task_obs).__name__} {task_obs!r:.60}")
        if task_obs == TASK_OBS_AUTO:
            task_obs = "reach_avoid" if self.sampler is not None else None
        if task_obs_kwargs is not None and not isinstance(task_obs_kwargs, Mapping):
            raise ParameterError(f"task_obs_kwargs must be a dict of the encoder's caps, got {task_obs_kwargs!r:.80}")
        if task_obs is None and task_obs_kwargs:
            raise ParameterError(f"task_obs_kwargs={dict(task_obs_kwargs)!r} needs a task_obs "
                                 f"('reach_avoid', 'graph' or 'tokens')")
        self.task_obs = task_obs
        self.task_obs_kwargs = dict(task_obs_kwargs or {})
        if task_obs is not None:
            _check_caps(task_obs, self.task_obs_kwargs)
        # one space for every task (UnknownNameError for an unknown kind, ParameterError for bad caps)
        self.space = (None if task_obs is None
                      else observation_space(task_obs, self.propositions, **dict(self.task_obs_kwargs)))
        self._cache: dict[str, TaskEntry] = {}
        self.default = self.entry(default_task)
        self.current = self.default
        self.probe = self._probe()

    # ------------------------------------------------------------------ tasks
    @property
    def name(self) -> str:
        """The sampler as named in messages."""
        s = self.sampler
        return f"task_sampler {getattr(s, 'name', None) or getattr(s, '__name__', None) or s!r}"

    def entry(self, task: Any, drawn: bool = False) -> TaskEntry:
        """The cached (automaton, monitor, encoder) of ``task`` (text, Formula or TaskSpec); built
        once per text. ``drawn``: the text came from the sampler (its faults are then named so)."""
        if drawn:
            if not isinstance(task, str):
                raise ParameterError(f"{self.name} returned {type(task).__name__} {task!r:.80}, not "
                                     f"formula text (a sampler is sampler(rng) -> str)")
            text = task
        else:
            text = task_text(task)
        hit = self._cache.get(text)
        if hit is None:
            try:
                buchi, monitor = self._translate(text)
            except (LtlSyntaxError, UnknownPropositionError) as err:
                if not drawn:
                    raise
                raise ParameterError(f"{self.name} returned {text!r:.120}, which is not a task of this env: "
                                     f"{err}") from err
            encoder = None
            if self.task_obs is not None:
                self._check_tracker(monitor)
                from ltl_envs.tasks import make_task_encoder

                encoder = make_task_encoder(self.task_obs, buchi, self.propositions, **dict(self.task_obs_kwargs))
            hit = self._cache[text] = TaskEntry(text, buchi, monitor, encoder)
        return hit

    def _check_tracker(self, monitor: Any) -> None:
        """``reach_avoid``/``graph`` read Büchi state sets off the tracker's verdicts: refuse a
        tracker that gives none (an LDBA tracker gives the tracked Büchi states of each LDBA state)."""
        if self.task_obs not in ("reach_avoid", "graph"):
            return
        ldba = getattr(monitor, "ldba", None)
        gives = (hasattr(monitor.verdict, "states") if ldba is None
                 else len(getattr(ldba, "tracked", ())) == ldba.n_states)
        if not gives:
            raise ParameterError(f"task_obs={self.task_obs!r} reads the tracked Büchi states, which "
                                 f"tracking={self.tracking!r} does not give; use task_obs='tokens' or "
                                 f"another tracking")

    def draw(self, rng: np.random.Generator) -> str:
        """One task text from the sampler and ``rng``."""
        return self.sampler(rng)

    def episode(self, rng: np.random.Generator, pinned: Any = None,
                accept: Callable[[TaskEntry], bool] | None = None, max_draws: int = 1) -> TaskEntry:
        """The task of the episode starting now: ``pinned`` if given (a reset's ``options["task"]``),
        else a draw from ``rng`` under a sampler, else the fixed task. Under a sampler ``rng`` is
        drawn from in every case (module docstring). Sets :attr:`current`.

        ``accept`` (``feasible_only``): drawn tasks are redrawn until ``accept(entry)``, at most
        ``max_draws`` draws, then :class:`~ltl_envs.errors.ResourceLimitError` naming
        ``feasible_only``. A pinned task is not checked (drawn once, as always, then it wins)."""
        drawn = self.draw(rng) if self.sampler is not None else None
        if pinned is not None:
            entry = self.entry(pinned)
        elif drawn is not None:
            entry = self.entry(drawn, drawn=True)
            draws = 1
            while accept is not None and not accept(entry):
                if draws >= max_draws:
                    from ltl_envs.errors import ResourceLimitError

                    raise ResourceLimitError(
                        f"feasible_only=True: {draws} draws of the {self.name} in a row were infeasible in "
                        f"this episode's layout (the last: {entry.text!r:.100}); the sampler's tasks "
                        f"cannot be satisfied here: change the sampler or pass feasible_only=False",
                        limit="feasible_only", value=max_draws, reached=draws)
                entry = self.entry(self.draw(rng), drawn=True)
                draws += 1
        else:
            entry = self.default
        self.current = entry
        return entry

    def _probe(self) -> list[TaskEntry]:
        if self.sampler is None:
            return []
        rng = np.random.default_rng(PROBE_SEED)
        return [self.entry(self.draw(rng), drawn=True) for _ in range(PROBE_DRAWS)]

    # ------------------------------------------------------------------ sizes
    def sized(self, automaton_size: int | None, needed: Callable[[Buchi, Any], int]) -> int:
        """The ``automaton`` observation's length: ``automaton_size`` checked against the fixed and
        the probe tasks' ``needed(buchi, monitor)``, or the default (module docstring)."""
        entries = [self.default, *self.probe]
        worst = max(entries, key=lambda e: needed(e.buchi, e.monitor))
        most = needed(worst.buchi, worst.monitor)
        if automaton_size is None:
            return most if self.sampler is None else _next_power_of_two(PROBE_MARGIN * most)
        size = int(automaton_size)
        if size < most:
            which = "task automaton's" if worst is self.default else f"task {worst.text!r} (a draw of the {self.name})"
            raise ParameterError(f"automaton_size={size} is smaller than the {which} {most} states")
        return size

    def max_jumps(self) -> int:
        """Under ``tracking="ldba"``: the most ε-candidates of an LDBA state over the fixed and probe tasks."""
        most = max(e.monitor.max_jumps for e in [self.default, *self.probe])
        return most if self.sampler is None else PROBE_MARGIN * most

    def check_room(self, entry: TaskEntry, needed: int, automaton_size: int, n_jump: int) -> None:
        """A drawn or pinned task must fit the spaces built by the constructor (ParameterError)."""
        if needed > automaton_size:
            src = f"a draw of the {self.name}" if self.sampler is not None else "the task"
            raise ParameterError(f"task {entry.text!r} ({src}) has {needed} automaton states but the "
                                 f"`automaton` observation has room for {automaton_size}; create the env "
                                 f"with automaton_size={needed} or more")
        if n_jump and entry.monitor.max_jumps >= n_jump:
            raise ParameterError(f"task {entry.text!r} has LDBA states with {entry.monitor.max_jumps} jump "
                                 f"candidates but the `jump` action has room for {n_jump - 1}; the jump space "
                                 f"is sized by the constructor's task (and the sampler's probe draws)")

    # ------------------------------------------------------------------ observation
    def observation(self, verdict: Any) -> np.ndarray:
        """``obs["task"]`` of the current task at the tracker's ``verdict`` (a fresh array)."""
        return self.current.encoder(verdict)
