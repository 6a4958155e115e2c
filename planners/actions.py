"""Motion and action models: the composed FTS of regions, internal states and actions (thesis Sec. 3.4).

A robot that can act (pick, drop, open a door) is modelled by an *action model*
(thesis Table 3.1): each action has a cost, a precondition over the propositions of the
region it is performed in and over *internal* propositions (``has_a``), and effects on the
internal propositions. Composing it with the motion FTS gives a new FTS (eq. 3.29) whose
states are ``(region, internal_state, last_action)``:

* motion edges ``(r, s, a) -> (r', s, None)`` for every motion edge ``r -> r'``, with the
  motion weight (a motion self-loop ``r -> r`` is "stay put");
* action edges ``(r, s, a) -> (r, s', b)`` whenever ``b``'s precondition holds in
  ``L(r) ∪ s``, with ``s'`` = ``s`` updated by ``b``'s effects and weight ``cost(b)``;
* the label of ``(r, s, a)`` is ``L(r) ∪ s ∪ {a}``: the action proposition holds in the state
  reached by performing it, so a task such as ``<>(pick_a && <>drop_a)`` speaks of actions.

Self-loops are the motion self-loops ``(r, s, None) -> (r, s, None)`` and the repetitions of an
action without effect, ``(r, s, b) -> (r, s, b)`` (taking a photo again): the env lets a robot
perform an enabled action at every step, and each such step's letter holds ``b``, so a task
such as ``<>[] photo`` is feasible and the composed FTS must have that run. The composed FTS is
an ordinary ``networkx.DiGraph`` and is planned on like any other region graph.

References
----------
[1] M. Guo, K. H. Johansson, D. V. Dimarogonas, "Motion and action planning under LTL
    specifications using navigation functions and action description language", IROS 2013.
[2] M. Guo, "Motion and Task Planning under LTL Specifications", licentiate thesis, KTH 2014,
    Sec. 3.4, Table 3.1, eq. 3.29.
"""

from __future__ import annotations

import math
import re
from collections import deque
from dataclasses import dataclass, field
from typing import Any, Hashable, Iterable, Mapping, NamedTuple, Sequence

import networkx as nx

from ltl_envs.errors import ParameterError, UnknownNameError, UnknownPropositionError, did_you_mean

__all__ = ["Action", "ActionModel", "Step", "compose", "actions_of"]

_PROP = re.compile(r"^[A-Za-z_][A-Za-z0-9_.]*$")


def _parse_requires(requires: str | Iterable[str] | None, where: str) -> tuple[str, ...]:
    """Normalise a precondition to a tuple of literals ``"p"`` / ``"!p"``.

    Accepts a sequence of literals or one conjunction string (``"a && !has_a"``, ``"a & !b"``,
    ``"a, !b"``); ``""``, ``"true"`` and ``()`` mean no precondition.
    """
    if requires is None:
        return ()
    if isinstance(requires, str):
        text = requires.strip()
        if text in ("", "true", "1"):
            return ()
        parts = [p for p in re.split(r"\s*(?:&&|&|,)\s*", text)]
    else:
        parts = list(requires)
    out = []
    for lit in parts:
        if not isinstance(lit, str):
            raise TypeError(f"{where}: a precondition literal is a string like 'a' or '!has_a', "
                            f"got {lit!r}")
        s = lit.strip()
        if s.startswith("!"):
            s = "!" + s[1:].strip()
        name = s[1:] if s.startswith("!") else s
        if not _PROP.match(name):
            raise ParameterError(f"{where}: malformed precondition literal {lit!r}; expected a "
                             f"proposition or its negation, e.g. 'a' or '!has_a'")
        out.append(s)
    return tuple(out)


@dataclass(frozen=True)
class Action:
    """One action of an action model (thesis Table 3.1).

    Parameters
    ----------
    name : str
        The action proposition, e.g. ``"pick_a"``; it labels the composed state reached by
        performing the action.
    cost : float
        Non-negative cost, the weight of the action edges.
    requires : tuple of str
        The precondition: a conjunction of literals over region and internal propositions,
        ``("a", "!has_a")``. A conjunction string ``"a && !has_a"`` is accepted too.
    effects : dict of str to bool
        Internal propositions set (``True``) or cleared (``False``) by the action.

    Examples
    --------
    >>> pick = Action("pick_a", 1.0, ("a", "!has_a"), {"has_a": True})
    >>> pick.enabled({"a"}), pick.enabled({"a", "has_a"})
    (True, False)
    >>> sorted(pick.apply(frozenset()))
    ['has_a']
    """

    name: str
    cost: float
    requires: tuple[str, ...] = ()
    effects: Mapping[str, bool] = field(default_factory=dict)

    def __post_init__(self) -> None:
        where = f"action {self.name!r}"
        if not isinstance(self.name, str) or not _PROP.match(self.name):
            raise ParameterError(f"an action name must be a proposition name like 'pick_a', got {self.name!r}")
        cost = float(self.cost)
        if not math.isfinite(cost) or cost < 0:
            raise ParameterError(f"{where}: cost must be finite and non-negative, got {self.cost!r}")
        object.__setattr__(self, "cost", cost)
        object.__setattr__(self, "requires", _parse_requires(self.requires, where))
        effects = dict(self.effects or {})
        for k, v in effects.items():
            if not isinstance(k, str) or not _PROP.match(k):
                raise ParameterError(f"{where}: effect keys are internal proposition names, got {k!r}")
            if not isinstance(v, bool):
                raise TypeError(f"{where}: effect {k!r} must be True or False, got {v!r}")
        object.__setattr__(self, "effects", effects)
        object.__setattr__(self, "_pos", frozenset(x for x in self.requires if not x.startswith("!")))
        object.__setattr__(self, "_neg", frozenset(x[1:] for x in self.requires if x.startswith("!")))
        object.__setattr__(self, "_set", frozenset(k for k, v in effects.items() if v))
        object.__setattr__(self, "_clear", frozenset(k for k, v in effects.items() if not v))

    def __hash__(self) -> int:
        return hash((self.name, self.cost, self.requires, tuple(sorted(self.effects.items()))))

    @property
    def props(self) -> frozenset[str]:
        """Propositions the precondition and the effects mention."""
        return self._pos | self._neg | frozenset(self.effects)

    def enabled(self, props: Iterable[str]) -> bool:
        """True when the precondition holds against the set ``props`` (``L(r) ∪ s``)."""
        p = props if isinstance(props, (set, frozenset)) else frozenset(props)
        return self._pos <= p and not (self._neg & p)

    def apply(self, internal: frozenset[str]) -> frozenset[str]:
        """The internal state after performing the action."""
        return (internal - self._clear) | self._set


@dataclass(frozen=True)
class ActionModel:
    """Actions, internal propositions and their initial values (thesis Sec. 3.4).

    Parameters
    ----------
    actions : sequence of Action
    internal_props : sequence of str
        Propositions of the robot's internal state (e.g. ``"has_a"``); every effect must be
        one of them.
    initial_internal : iterable of str
        The internal propositions true at the start.

    Examples
    --------
    >>> m = ActionModel([Action("pick_a", 1, ("a", "!has_a"), {"has_a": True})], ("has_a",))
    >>> m.names
    ('pick_a',)
    """

    actions: tuple[Action, ...]
    internal_props: tuple[str, ...] = ()
    initial_internal: frozenset[str] = frozenset()

    def __post_init__(self) -> None:
        actions = tuple(self.actions)
        for a in actions:
            if not isinstance(a, Action):
                raise TypeError(f"ActionModel.actions holds Action objects, got {a!r}; "
                                f"use ActionModel.from_specs for other records")
        object.__setattr__(self, "actions", actions)
        internal = tuple(self.internal_props)
        object.__setattr__(self, "internal_props", internal)
        object.__setattr__(self, "initial_internal", frozenset(self.initial_internal))
        names = [a.name for a in actions]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ParameterError(f"action names must be unique; repeated: {dup}")
        clash = sorted(set(names) & set(internal))
        if clash:
            raise ParameterError(f"{clash} are both action names and internal propositions")
        known = set(internal)
        for a in actions:
            for k in a.effects:
                if k not in known:
                    raise UnknownPropositionError(
                        f"action {a.name!r} has an effect on {k!r}, which is not an internal "
                        f"proposition {tuple(internal)}{_did_you_mean(k, known)}; add it to internal_props")
        bad = sorted(self.initial_internal - known)
        if bad:
            raise UnknownPropositionError(
                f"initial_internal {bad} are not internal propositions {tuple(internal)}")

    @classmethod
    def from_specs(cls, action_specs: Iterable[Any], internal_props: Sequence[str] = (),
                   initial_internal: Iterable[str] = ()) -> "ActionModel":
        """Build from records with ``name, cost, requires, effects`` attributes or keys
        (e.g. ``ltl_envs.scenarios.ActionSpec``, or plain dicts)."""
        actions = []
        for spec in action_specs:
            if isinstance(spec, Action):
                actions.append(spec)
                continue
            get = spec.get if isinstance(spec, Mapping) else (lambda k, d=None, s=spec: getattr(s, k, d))
            name = get("name")
            if name is None:
                raise ParameterError(f"action spec {spec!r} has no name")
            actions.append(Action(name, get("cost", 0.0), get("requires", ()) or (),
                                  dict(get("effects", {}) or {})))
        return cls(tuple(actions), tuple(internal_props), frozenset(initial_internal))

    @property
    def names(self) -> tuple[str, ...]:
        """Action names, in order."""
        return tuple(a.name for a in self.actions)

    def __getitem__(self, name: str) -> Action:
        for a in self.actions:
            if a.name == name:
                return a
        raise UnknownNameError(f"no action {name!r}; actions are {self.names}{_did_you_mean(str(name), self.names)}")


def _did_you_mean(word: str, choices: Iterable[str]) -> str:
    choices = sorted(choices)
    same = [c for c in choices if c.lower() == word.lower()]
    return f"; did you mean {same[0]!r}?" if same else did_you_mean(word, choices)


def _label(value: Any) -> frozenset[str]:
    """A node label as a frozenset (a single string is one proposition, as in ``compile_fts``)."""
    if value is None:
        return frozenset()
    if isinstance(value, str):
        return frozenset((value,))
    return frozenset(value)


def _initial_regions(fts: nx.DiGraph) -> list[Hashable]:
    init = fts.graph.get("initial")
    if init is None:
        return []
    try:
        single = init in fts
    except TypeError:  # unhashable: a list or set of nodes
        single = False
    if single:
        init = [init]
    regions = list(init)
    for r in regions:
        if r not in fts:
            raise ParameterError(f"motion FTS initial region {r!r} is not a node of the FTS")
    return regions


def compose(motion_fts: nx.DiGraph, model: ActionModel, *, strict: bool = True) -> nx.DiGraph:
    """The motion-and-action FTS of eq. 3.29 (thesis Sec. 3.4).

    Parameters
    ----------
    motion_fts : networkx.DiGraph
        The region graph: nodes carry ``label`` (set of propositions), edges ``weight``;
        ``graph["initial"]`` (a node or an iterable of nodes) gives the start regions.
    model : ActionModel
    strict : bool
        Reject preconditions on propositions that are neither internal nor in any region
        label (most likely a typo). Pass False when such a proposition is declared but labels
        no region (a scenario's ``extra_props``): the literal is then simply false.

    Returns
    -------
    networkx.DiGraph
        Nodes ``(region, internal_state, last_action)`` with attributes ``label``
        (``L(r) ∪ s ∪ {a}``, a frozenset), ``region``, ``internal``, ``action`` and, when the
        region has one, ``center``; edges with ``weight``, ``kind`` (``"move"`` or
        ``"action"``) and ``action`` (the action name or None). ``graph["initial"]`` lists
        ``(r0, initial_internal, None)`` for the motion FTS's initial regions (unset when it
        has none). Only states reachable from the initial states are built (from every region,
        with the initial internal state, when the motion FTS has no ``initial``).

    Raises
    ------
    UnknownPropositionError
        An action name is also a region proposition, or (``strict``) a precondition names a
        proposition that is neither internal nor in any region label.

    Examples
    --------
    >>> import networkx as nx
    >>> g = nx.DiGraph(initial=["r0"])
    >>> g.add_node("r0", label={"a"}); g.add_node("r1", label={"b"})
    >>> g.add_edge("r0", "r1", weight=1.0); g.add_edge("r1", "r0", weight=1.0)
    >>> m = ActionModel([Action("pick_a", 1, ("a", "!has_a"), {"has_a": True}),
    ...                  Action("drop_a", 1, ("b", "has_a"), {"has_a": False})], ("has_a",))
    >>> c = compose(g, m)
    >>> c.number_of_nodes(), c.number_of_edges()
    (6, 8)
    >>> sorted(c.nodes[("r0", frozenset({"has_a"}), "pick_a")]["label"])
    ['a', 'has_a', 'pick_a']
    """
    if not isinstance(model, ActionModel):
        raise TypeError(f"compose expects an ActionModel, got {type(model).__name__}")
    region_label = {r: _label(d.get("label")) for r, d in motion_fts.nodes(data=True)}
    region_props = frozenset().union(*region_label.values()) if region_label else frozenset()
    internal = frozenset(model.internal_props)
    for a in model.actions:
        if a.name in region_props:
            raise UnknownPropositionError(
                f"action {a.name!r} has the name of a region proposition; rename the action")
        for p in a._pos | a._neg:
            if strict and p not in internal and p not in region_props:
                raise UnknownPropositionError(
                    f"action {a.name!r} requires {p!r}, which is neither an internal proposition "
                    f"{tuple(model.internal_props)} nor the label of any region"
                    f"{_did_you_mean(p, internal | region_props)} (pass strict=False if it is "
                    f"declared but labels no region)")

    g = nx.DiGraph(action_model=model)
    s0 = model.initial_internal
    init_regions = _initial_regions(motion_fts)
    starts = [(r, s0, None) for r in (init_regions or list(motion_fts.nodes))]
    if init_regions:
        g.graph["initial"] = [(r, s0, None) for r in init_regions]

    def add(node) -> None:
        r, s, a = node
        data = motion_fts.nodes[r]
        attrs = {"label": region_label[r] | s | ({a} if a is not None else frozenset()),
                 "region": r, "internal": s, "action": a}
        if "center" in data:
            attrs["center"] = data["center"]
        g.add_node(node, **attrs)

    seen = set(starts)
    queue = deque(starts)
    for n in starts:
        add(n)
    while queue:
        node = queue.popleft()
        r, s, a = node
        for r2, ed in motion_fts[r].items():
            tgt = (r2, s, None)
            if tgt not in seen:
                seen.add(tgt)
                add(tgt)
                queue.append(tgt)
            g.add_edge(node, tgt, weight=float(ed.get("weight", 1.0)), kind="move", action=None)
        here = region_label[r] | s
        for b in model.actions:
            if not b.enabled(here):
                continue
            tgt = (r, b.apply(s), b.name)
            if tgt not in seen:
                seen.add(tgt)
                add(tgt)
                queue.append(tgt)
            g.add_edge(node, tgt, weight=b.cost, kind="action", action=b.name)
    return g


class Step(NamedTuple):
    """One step of a plan over a composed FTS: a move to ``region``, a stay, or an action."""

    kind: str  # "move" | "stay" | "action"
    region: Hashable  # the region after the step
    action: str | None  # the action performed (kind "action")
    part: str  # "prefix" | "suffix"


def _step(u, v, part: str) -> Step:
    if v[2] is not None and (v[0] == u[0]):
        return Step("action", v[0], v[2], part)
    if v[0] != u[0]:
        return Step("move", v[0], None, part)
    return Step("stay", v[0], None, part)


def actions_of(plan: Any) -> list[Step]:
    """The interleaved moves and actions of a plan over a composed FTS.

    Parameters
    ----------
    plan : planners.Plan
        A plan whose ``prefix`` and ``suffix`` are composed states ``(r, s, a)``; as in
        :func:`planners.plan`, the run is ``prefix`` then ``suffix`` repeated, the suffix ending
        at the prefix's last state.

    Returns
    -------
    list of Step
        One step per transition: ``len(prefix) - 1`` prefix steps, then ``len(suffix)`` steps
        of one round of the suffix; ``part`` says which.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> e = frozenset()
    >>> p = SimpleNamespace(prefix=[("r0", e, None), ("r0", frozenset({"h"}), "pick")],
    ...                     suffix=[("r1", frozenset({"h"}), None), ("r0", frozenset({"h"}), None),
    ...                             ("r0", frozenset({"h"}), "pick")])
    >>> [(s.kind, s.region, s.action, s.part) for s in actions_of(p)]  # doctest: +NORMALIZE_WHITESPACE
    [('action', 'r0', 'pick', 'prefix'), ('move', 'r1', None, 'suffix'),
     ('move', 'r0', None, 'suffix'), ('action', 'r0', 'pick', 'suffix')]
    """
    prefix, suffix = list(plan.prefix), list(plan.suffix)
    for x in prefix + suffix:
        if not (isinstance(x, tuple) and len(x) == 3):
            raise ParameterError(f"actions_of needs a plan over a composed FTS (states (region, "
                             f"internal, action)); found state {x!r}")
    if not prefix or not suffix:
        raise ParameterError("a plan has a non-empty prefix and suffix")
    steps = [_step(u, v, "prefix") for u, v in zip(prefix, prefix[1:])]
    steps += [_step(u, v, "suffix") for u, v in zip([prefix[-1]] + suffix[:-1], suffix)]
    return steps
