"""Scenario data types and the scenario file format.

A scenario bundles a workspace, robots, a task, an action model (thesis Table 3.1) and the
initial internal state. Files are TOML (or JSON with the same structure) and are read by
:func:`ltl_envs.scenarios.load_scenario`, which reports every problem as a
:class:`~ltl_envs.errors.ScenarioError` naming the file and the dotted field.

File format
-----------
A worked example (a two-room partition with a pick-up action)::

    name = "TwoRooms"                     # required; letters, digits, _ and -
    description = "Fetch the key and bring it home."
    max_episode_steps = 1500              # default 1000
    dt = 0.1                              # seconds per env step, default 0.1

    [workspace]
    bounds = [0.0, 0.0, 8.0, 4.0]         # xmin, ymin, xmax, ymax (required)
    partition = true                      # regions tile the bounds, no overlap (default false)
    extra_props = []                      # declared propositions that label no region

    [[workspace.regions]]                 # at least one region
    name = "home"                         # the region's proposition; lowercase identifier
    rect = [0.0, 0.0, 4.0, 4.0]           # exactly one of rect / circle / polygon

    [[workspace.regions]]
    name = "store"
    rect = [4.0, 0.0, 8.0, 4.0]
    props = ["key"]                       # extra labels; the region also has "store"

    [[workspace.walls]]                   # thick segments; thickness default 0.05
    a = [4.0, 0.0]
    b = [4.0, 1.5]

    [[workspace.walls]]
    a = [4.0, 2.5]
    b = [4.0, 4.0]

    [[workspace.obstacles]]               # solid shapes robots collide with
    name = "desk"
    circle = { center = [6.5, 3.0], radius = 0.4 }

    [[robots]]                            # at least one robot
    name = "robot"                        # default "robot", then "robot1", ...
    start = "home"                        # [x, y] or a region name (its center)
    heading = 0.0                         # rad
    radius = 0.2                          # m
    max_speed = 1.0                       # m/s
    max_turn_rate = 2.0                   # rad/s (unicycle)
    dynamics = "single_integrator"        # or "unicycle"
    sensing_radius = 1.0
    comm_range = 5.0

    [internal]                            # internal-state propositions (Sec. 3.4)
    props = ["has_key"]
    initial = []                          # which of them hold at reset

    [[actions]]                           # Table 3.1: name, cost, requires, effects
    name = "pick_key"                     # also the proposition of the step it is performed
    cost = 1.0
    requires = ["key", "!has_key"]        # conjunction of literals over region/internal props
    effects = { has_key = true }          # internal props set (true) or cleared (false)

    [task]                                # either formula, or hard and/or soft (Sec. 3.3)
    formula = "<>(pick_key && <>home)"

Other shapes: ``circle = { center = [x, y], radius = r }`` and
``polygon = [[x0, y0], [x1, y1], [x2, y2], ...]``. A non-rectangular outer boundary is a shape
table, e.g. ``boundary = { circle = { center = [0, 0], radius = 5 } }`` (its edges become walls).

Inheritance: ``extends = "base.toml"`` (relative to the file) loads that file first and merges
this one into it: tables merge key by key, every other value (arrays included) is replaced.
The built-in office scenarios share ``builtin/_office.toml`` this way.

Infeasible tasks: a task may only use propositions that a region, ``workspace.extra_props``,
``internal.props`` or an action defines, so that typos are caught (``did you mean 'kitchen'?``).
To state a task that cannot be satisfied because nothing carries a proposition, declare the
proposition in ``workspace.extra_props`` (see the built-in ``OfficeInfeasible``).
"""

from __future__ import annotations

import dataclasses
import difflib
from dataclasses import dataclass, field

from ltl_envs.world.robot import RobotSpec
from ltl_envs.world.workspace import Workspace

__all__ = ["ActionSpec", "TaskSpec", "StartSpec", "Scenario"]


@dataclass(frozen=True)
class ActionSpec:
    """An action of the robot's action model (thesis Table 3.1).

    ``requires`` is a conjunction of literals over region and internal propositions (``"rball"``,
    ``"!has_a"``); ``effects`` sets internal propositions (``{"has_a": True}``). The action's
    proposition is its ``name``: it is in the trace letter of the step it is performed.
    """

    name: str
    cost: float = 1.0
    requires: tuple[str, ...] = ()
    effects: dict[str, bool] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "requires", tuple(self.requires))
        object.__setattr__(self, "effects", dict(self.effects))
        object.__setattr__(self, "cost", float(self.cost))

    def __hash__(self) -> int:
        return hash((self.name, self.cost, self.requires, tuple(sorted(self.effects.items()))))

    @property
    def positive(self) -> frozenset[str]:
        """Propositions that must hold."""
        return frozenset(r for r in self.requires if not r.startswith("!"))

    @property
    def negative(self) -> frozenset[str]:
        """Propositions that must not hold."""
        return frozenset(r[1:] for r in self.requires if r.startswith("!"))

    def enabled(self, letter: frozenset[str] | set[str]) -> bool:
        """Whether ``letter`` (region label ∪ internal state) satisfies ``requires``."""
        return self.positive <= letter and not (self.negative & letter)

    def apply(self, internal: frozenset[str]) -> frozenset[str]:
        """The internal state after performing the action."""
        add = {p for p, v in self.effects.items() if v}
        remove = {p for p, v in self.effects.items() if not v}
        return (frozenset(internal) - remove) | add


@dataclass(frozen=True)
class TaskSpec:
    """The task: one LTL ``formula``, or a ``hard`` and a ``soft`` part (thesis Sec. 3.3)."""

    formula: str | None = None
    hard: str | None = None
    soft: str | None = None

    @property
    def texts(self) -> dict[str, str]:
        """The non-empty parts by field name."""
        return {k: v for k, v in (("formula", self.formula), ("hard", self.hard), ("soft", self.soft)) if v}

    @property
    def combined(self) -> str | None:
        """``formula``, or ``(hard) && (soft)`` for a hard/soft task."""
        if self.formula:
            return self.formula
        parts = [f"({t})" for t in (self.hard, self.soft) if t]
        return " && ".join(parts) if parts else None


@dataclass(frozen=True)
class StartSpec:
    """How a robot starts: at its fixed ``RobotSpec.start`` (``regions`` empty), or at a pose
    sampled on every reset uniformly in the free part of ``regions``
    (:func:`ltl_envs.world.start.sample_start`), with the fixed ``heading`` (rad) or, if None, a
    uniform one."""

    regions: tuple[str, ...] = ()
    heading: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "regions", tuple(self.regions))


@dataclass(frozen=True, eq=False)
class Scenario:
    """A complete scenario: workspace, robots, task, action model and initial internal state."""

    name: str
    description: str
    workspace: Workspace
    robots: tuple[RobotSpec, ...]
    task: TaskSpec
    actions: tuple[ActionSpec, ...] = ()
    internal_props: tuple[str, ...] = ()
    initial_internal: frozenset[str] = frozenset()
    max_episode_steps: int = 1000
    dt: float = 0.1
    #: ``starts[i]``: how robot i starts; robots past the end of ``starts`` (all, if it is empty)
    #: start at their fixed ``RobotSpec.start``
    starts: tuple[StartSpec, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "starts", tuple(self.starts))

    @property
    def random_start(self) -> bool:
        """Whether some robot's start pose is sampled on reset (its start names regions)."""
        return any(s.regions for s in self.starts[:len(self.robots)])

    @property
    def propositions(self) -> tuple[str, ...]:
        """Workspace props ∪ internal props ∪ action names, sorted."""
        return tuple(sorted(set(self.workspace.propositions) | set(self.internal_props)
                            | {a.name for a in self.actions}))

    @property
    def robot(self) -> RobotSpec:
        """The first robot (single-robot scenarios)."""
        return self.robots[0]

    def action(self, name: str) -> ActionSpec:
        for a in self.actions:
            if a.name == name:
                return a
        from ltl_envs.errors import UnknownNameError

        names = [a.name for a in self.actions]
        close = difflib.get_close_matches(name, names, n=1) if isinstance(name, str) else []
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise UnknownNameError(f"scenario {self.name!r} has no action {name!r}{hint} "
                               f"(actions: {', '.join(names) or 'none'})")

    def with_task(self, formula: str | TaskSpec) -> "Scenario":
        """A copy with another task; raises UnknownPropositionError for undefined propositions."""
        task = formula if isinstance(formula, TaskSpec) else TaskSpec(formula=formula)
        from ltl_envs.scenarios.loader import check_task

        check_task(task, self.propositions, scenario=self.name)
        return dataclasses.replace(self, task=task)

    def __repr__(self) -> str:
        return (f"Scenario(name={self.name!r}, regions={len(self.workspace.regions)}, "
                f"robots={len(self.robots)}, actions={len(self.actions)}, task={self.task.combined!r})")
