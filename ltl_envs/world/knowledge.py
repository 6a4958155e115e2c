"""What a robot believes about its workspace and what it senses (thesis Sec. 3.3, eq. 3.17).

A robot plans on a *belief*: the label it believes each region carries and the region pairs it
believes it can move between (its FTS, Def. 2.3). The workspace as it is (the *truth*) may differ:
an unknown obstacle region, a wall across a door, a resource nobody has found. Every step a robot
perceives the regions that meet its sensing disk (radius h) and the passages between them, as one
:class:`Sense` report ``((π, S, S¬), E, E¬)``; :meth:`Belief.apply` folds it in and returns only
what changed, which is what ``info["sensed"]`` carries and what ``planners.online`` consumes.

>>> from ltl_envs.world import Rect, Region, Wall, Workspace
>>> truth = Workspace((0, 0, 4, 2), [Region("a", Rect(0, 0, 2, 2)), Region("b", Rect(2, 0, 4, 2), {"goal"})],
...                   [Wall((2, 0), (2, 2))], partition=True)
>>> spec = KnowledgeSpec(walls=(), labels={"b": frozenset()})   # believes: no wall, b is no goal
>>> belief = spec.belief(truth, robot_radius=0.2)
>>> sorted(belief.edges), sorted(belief.label("b"))
([('a', 'b')], ['b'])
>>> from ltl_envs.world.perception import perceive
>>> true_graph = Belief.from_workspace(truth, 0.2)
>>> seen = belief.apply(perceive(truth, true_graph, (1.5, 1.0), 1.0, believed=belief))
>>> seen.labels, sorted(seen.no_edges)
((('b', frozenset({'goal'}), frozenset()),), [('a', 'b')])
>>> bool(belief.apply(perceive(truth, true_graph, (1.5, 1.0), 1.0, believed=belief)))  # nothing new
False
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Iterable, Mapping, Sequence

import numpy as np

from ltl_envs.errors import ParameterError, UnknownNameError, UnknownPropositionError, did_you_mean

if TYPE_CHECKING:
    import networkx as nx

    from ltl_envs.world.geometry import Obstacle, Wall
    from ltl_envs.world.workspace import Workspace

Pair = tuple[str, str]


def pair(u: str, v: str) -> Pair:
    """The undirected region pair ``{u, v}`` as a sorted tuple (passages work both ways)."""
    return (u, v) if u <= v else (v, u)


def _props(value, where: str) -> frozenset[str]:
    if isinstance(value, frozenset) and all(isinstance(p, str) for p in value):
        return value
    if isinstance(value, (str, bytes)) or not isinstance(value, Iterable):
        raise ParameterError(f"{where} must be a set of proposition names, got {value!r}")
    out = frozenset(value)
    if not all(isinstance(p, str) for p in out):
        raise ParameterError(f"{where} must hold proposition names (str), got {sorted(map(repr, out))}")
    return out


def _pairs(value, where: str) -> frozenset[Pair]:
    if isinstance(value, (str, bytes)) or not isinstance(value, Iterable):
        raise ParameterError(f"{where} must be a set of region pairs, got {value!r}")
    out = set()
    for e in value:
        if not (isinstance(e, tuple) and len(e) == 2 and all(isinstance(r, str) for r in e) and e[0] != e[1]):
            raise ParameterError(f"{where}: {e!r} is not a pair of two different region names")
        out.add(pair(*e))
    return frozenset(out)


@dataclass(frozen=True)
class Sense:
    """One report ``((π, S, S¬), E, E¬)`` of eq. 3.17.

    ``labels``: ``(region, props that hold there, props that do not)`` per perceived region, sorted
    by region; ``edges`` / ``no_edges``: region pairs (sorted tuples, :func:`pair`) found passable /
    blocked. An empty report is falsy. ``source`` names who sensed it (a robot name, or ``""``).
    """

    labels: tuple[tuple[str, frozenset[str], frozenset[str]], ...] = ()
    edges: frozenset[Pair] = frozenset()
    no_edges: frozenset[Pair] = frozenset()
    source: str = ""

    def __post_init__(self) -> None:
        """Normalise (frozensets, sorted labels, :func:`pair` order) and refuse a report that
        contradicts itself or is malformed, with a ``ParameterError`` naming the entry."""
        labels = []
        for k, fact in enumerate(self.labels):
            if not (isinstance(fact, tuple) and len(fact) == 3 and isinstance(fact[0], str)):
                raise ParameterError(f"Sense.labels[{k}] must be (region, holds, fails), got {fact!r}")
            r, holds, fails = fact[0], _props(fact[1], f"Sense.labels[{k}] holds"), \
                _props(fact[2], f"Sense.labels[{k}] fails")
            if holds & fails:
                raise ParameterError(f"Sense.labels[{k}]: {sorted(holds & fails)} both hold and fail in {r!r}")
            if r in fails:
                raise ParameterError(f"Sense.labels[{k}]: a region's own name {r!r} always holds there")
            labels.append((r, holds, fails))
        labels.sort(key=lambda f: f[0])
        for a, b in zip(labels, labels[1:]):
            if a[0] == b[0]:
                raise ParameterError(f"Sense.labels: region {a[0]!r} appears twice")
        object.__setattr__(self, "labels", tuple(labels))
        edges = _pairs(self.edges, "Sense.edges")
        no_edges = _pairs(self.no_edges, "Sense.no_edges")
        if edges & no_edges:
            raise ParameterError(f"Sense: passages {sorted(edges & no_edges)} both open and blocked")
        object.__setattr__(self, "edges", edges)
        object.__setattr__(self, "no_edges", no_edges)
        if not isinstance(self.source, str):
            raise ParameterError(f"Sense.source must be a robot name (str), got {self.source!r}")

    @classmethod
    def _trusted(cls, labels: tuple, edges: frozenset[Pair], no_edges: frozenset[Pair], source: str) -> "Sense":
        """A report from parts already in normal form and consistent (labels sorted by region, each
        ``(str, frozenset, frozenset)`` disjoint and without the region's name in fails; pairs
        sorted, disjoint): no checks. For reports built from checked data (perception, apply)."""
        s = object.__new__(cls)
        object.__setattr__(s, "labels", labels)
        object.__setattr__(s, "edges", edges)
        object.__setattr__(s, "no_edges", no_edges)
        object.__setattr__(s, "source", source)
        return s

    def __bool__(self) -> bool:
        return bool(self.labels or self.edges or self.no_edges)

    def restrict(self, props: Iterable[str]) -> "Sense":
        """The label facts about ``props`` only, without passages (a reply of eq. 4.8)."""
        keep = frozenset(props)
        labels = tuple((r, s & keep, n & keep) for r, s, n in self.labels if (s | n) & keep)
        return Sense(labels, source=self.source)

    def merge(self, other: "Sense") -> "Sense":
        """Both reports in one; where they disagree, ``other`` (the later one) wins."""
        facts: dict[str, tuple[frozenset[str], frozenset[str]]] = {r: (s, n) for r, s, n in self.labels}
        for r, s, n in other.labels:
            s0, n0 = facts.get(r, (frozenset(), frozenset()))
            facts[r] = ((s0 - n) | s, (n0 - s) | n)
        edges = (self.edges - other.no_edges) | other.edges
        no_edges = (self.no_edges - other.edges) | other.no_edges
        return Sense(tuple(sorted((r, s, n) for r, (s, n) in facts.items())), frozenset(edges),
                     frozenset(no_edges), other.source or self.source)


class Belief:
    """A robot's model of the workspace: a label per region and the passable region pairs.

    ``labels[region]`` is a frozenset of propositions (always including the region's name);
    ``edges`` is a set of sorted pairs (:func:`pair`). :meth:`region_graph` gives the FTS it
    plans on, in the form of :meth:`Workspace.region_graph`.
    """

    def __init__(self, labels: Mapping[str, Iterable[str]], edges: Iterable[Pair],
                 centers: Mapping[str, tuple[float, float]], self_loop_weight: float = 0.0) -> None:
        self.regions: tuple[str, ...] = tuple(labels)
        self.labels: dict[str, frozenset[str]] = {r: frozenset(p) | {r} for r, p in labels.items()}
        self.centers: dict[str, tuple[float, float]] = dict(centers)
        self.edges: set[Pair] = set()
        for u, v in edges:
            if u != v:
                self._check(u)
                self._check(v)
                self.edges.add(pair(u, v))
        self.self_loop_weight = float(self_loop_weight)

    @classmethod
    def from_workspace(cls, workspace: "Workspace", robot_radius: float = 0.0,
                       self_loop_weight: float = 0.0) -> "Belief":
        """What ``workspace`` itself says: its labels and its region graph for this radius."""
        g = workspace.region_graph(robot_radius)
        return cls({r.name: r.props for r in workspace.regions}, [(u, v) for u, v in g.edges if u != v],
                   dict(zip(workspace.region_names, workspace.centers)), self_loop_weight)

    def _check(self, region: str) -> None:
        if region not in self.labels:
            raise UnknownNameError(f"no region {region!r} in this belief")

    def label(self, region: str) -> frozenset[str]:
        self._check(region)
        return self.labels[region]

    def has_edge(self, u: str, v: str) -> bool:
        return u == v or pair(u, v) in self.edges

    def copy(self) -> "Belief":
        return Belief(self.labels, self.edges, self.centers, self.self_loop_weight)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Belief) and self.labels == other.labels and self.edges == other.edges

    def __repr__(self) -> str:
        return f"Belief(regions={len(self.labels)}, edges={len(self.edges)})"

    def apply(self, sense: Sense) -> Sense:
        """Fold ``sense`` into this belief; return only the facts that changed it (same source)."""
        for r, _, _ in sense.labels:  # every name first: a bad report changes nothing
            self._check(r)
        for u, v in sense.edges | sense.no_edges:
            self._check(u)
            self._check(v)
        changed = []
        for r, holds, fails in sense.labels:
            old = self.labels[r]
            new_holds = holds - old
            new_fails = fails & old
            if new_holds or new_fails:
                self.labels[r] = (old | new_holds) - new_fails
                changed.append((r, new_holds, new_fails))
        added = frozenset(p for p in sense.edges if p not in self.edges)
        removed = frozenset(p for p in sense.no_edges if p in self.edges)
        self.edges |= added
        self.edges -= removed
        return Sense._trusted(tuple(changed), added, removed, sense.source)  # parts of a checked report

    def difference(self, other: "Belief") -> Sense:
        """The report that turns this belief into ``other`` (``self.copy().apply(it) == other``)."""
        labels = tuple((r, other.labels[r] - self.labels[r], self.labels[r] - other.labels[r])
                       for r in self.regions if other.labels[r] != self.labels[r])
        return Sense(labels, frozenset(other.edges - self.edges), frozenset(self.edges - other.edges))

    def region_graph(self) -> "nx.DiGraph":
        """The believed FTS: nodes with ``label`` and ``center``, both-way edges weighted by the
        distance between centres, a self-loop of ``self_loop_weight`` on every node."""
        import networkx as nx

        g = nx.DiGraph()
        for r in self.regions:
            g.add_node(r, label=self.labels[r], center=self.centers[r])
        for u, v in sorted(self.edges):
            w = math.dist(self.centers[u], self.centers[v])
            g.add_edge(u, v, weight=w)
            g.add_edge(v, u, weight=w)
        for r in self.regions:
            g.add_edge(r, r, weight=self.self_loop_weight)
        return g


@dataclass(frozen=True)
class KnowledgeSpec:
    """What a robot believes at the start, as changes to the workspace it is in.

    ``walls`` / ``obstacles``: the believed ones (``None``: the true ones); ``labels``: the
    believed propositions of some regions (their own name is always added; regions not named keep
    their true label); ``senses``: the propositions its sensor can tell (``None``: all).
    ``KnowledgeSpec()`` is full knowledge.
    """

    walls: "tuple[Wall, ...] | None" = None
    obstacles: "tuple[Obstacle, ...] | None" = None
    labels: Mapping[str, frozenset[str]] = field(default_factory=dict)
    senses: frozenset[str] | None = None

    @property
    def complete(self) -> bool:
        """True if the belief is the workspace itself (nothing unknown, nothing wrong)."""
        return self.walls is None and self.obstacles is None and not self.labels

    def _check_labels(self, truth: "Workspace") -> None:
        known = set(truth.propositions)
        for name, props in self.labels.items():
            if name not in truth.region_names:
                raise UnknownNameError(f"knowledge names region {name!r}, which the workspace does not have"
                                       f"{did_you_mean(name, truth.region_names)}")
            unknown = sorted(set(props) - known)
            if unknown:  # sensing could never correct a proposition the workspace does not define
                raise UnknownPropositionError(f"knowledge labels region {name!r} with {unknown[0]!r}, which the "
                                              f"workspace does not define{did_you_mean(unknown[0], known)}")

    def believed_workspace(self, truth: "Workspace") -> "Workspace":
        """The workspace as the robot believes it (same regions and boundary)."""
        from ltl_envs.world.geometry import Region
        from ltl_envs.world.workspace import Workspace

        if self.complete:
            return truth
        self._check_labels(truth)
        regions = [Region(r.name, r.shape, self.labels.get(r.name, r.props), r.name_is_prop) for r in truth.regions]
        return Workspace(truth.bounds, regions, truth.walls if self.walls is None else self.walls,
                         truth.obstacles if self.obstacles is None else self.obstacles, truth.partition,
                         boundary=truth.boundary, extra_props=truth.extra_props | set(truth.propositions))

    def belief(self, truth: "Workspace", robot_radius: float = 0.0, self_loop_weight: float = 0.0, *,
               true_graph: Belief | None = None) -> Belief:
        """The initial :class:`Belief` of a robot of this radius.

        ``true_graph``: the truth's :class:`Belief` for this radius, if already built; when only
        labels differ the geometry is the truth's, so its passages are reused instead of building
        the believed workspace's region graph again."""
        if true_graph is None or self.walls is not None or self.obstacles is not None:
            return Belief.from_workspace(self.believed_workspace(truth), robot_radius, self_loop_weight)
        self._check_labels(truth)
        labels = {r: self.labels.get(r, true_graph.labels[r]) for r in true_graph.regions}
        return Belief(labels, true_graph.edges, true_graph.centers, self_loop_weight)


@dataclass(frozen=True)
class Request:
    """Robot ``sender`` subscribes to ``props`` at its neighbour ``receiver`` (eq. 4.7, Alg. 16):
    the propositions its own task uses, unqualified as they label regions."""

    sender: str
    receiver: str
    props: frozenset[str]


@dataclass(frozen=True)
class Reply:
    """Robot ``sender`` publishes to ``receiver`` what it knows about the receiver's subscribed
    propositions and has not told it before (eq. 4.8, Alg. 16): label facts only
    (``sense`` is a :meth:`Sense.restrict` of the sender's knowledge, ``sense.source == sender``)."""

    sender: str
    receiver: str
    sense: Sense
