"""Per-robot sensing and the subscribe/publish channel of a team env (thesis Sec. 4.2,
eq. 3.17, eq. 4.7–4.8, Alg. 16).

:class:`TeamKnowledge` holds, for every robot, its *sensed belief* (initial belief + its own
sensing, never messages), the facts it knows (what it may publish), and the channel state
(which requests were sent, which facts each receiver was told). :class:`TeamEnv
<ltl_envs.multiagent.team_env.TeamEnv>` calls :meth:`TeamKnowledge.reset` and
:meth:`TeamKnowledge.step` with the robots' positions and puts the results in the infos.

Cheap by construction: a robot's perceived region set is recomputed only when it has moved at
least the distance to the nearest change of that set (the distance to a region is 1-Lipschitz
in the position, so within that margin no region can enter or leave the sensing disk); the
sense report is rebuilt only when the set changes; a reply is built only when the sender has
learnt facts since it last talked to that receiver.
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np

from ltl_envs.errors import UnknownNameError
from ltl_envs.world.geometry import Circle
from ltl_envs.world.knowledge import Belief, KnowledgeSpec, Reply, Request, Sense
from ltl_envs.world.workspace import Workspace

__all__ = ["RegionDistances", "TeamKnowledge", "initial_belief"]

_ON_EDGE = 1e-9


class RegionDistances:
    """Distance from a point to every region of a workspace (0 inside), in one numpy pass.

    Polygon and rectangle regions through their edges (crossing-number containment, nearest
    edge outside), disks in closed form; the same values as ``shape.distance_many`` per region.
    """

    def __init__(self, workspace: Workspace) -> None:
        a, b, owner = [], [], []
        self._disks: list[tuple[int, float, float, float]] = []
        for k, r in enumerate(workspace.regions):
            if isinstance(r.shape, Circle):
                (cx, cy), rad = r.shape.center, r.shape.radius
                self._disks.append((k, cx, cy, rad))
                continue
            for e0, e1 in r.shape.edges():
                a.append(e0)
                b.append(e1)
                owner.append(k)
        self.n = len(workspace.regions)
        self._a = np.asarray(a, dtype=float).reshape(-1, 2)
        self._d = np.asarray(b, dtype=float).reshape(-1, 2) - self._a
        den = np.einsum("ij,ij->i", self._d, self._d)
        self._den = np.where(den == 0.0, 1.0, den)
        owner_arr = np.asarray(owner, dtype=np.int64)
        # edges are grouped by region: one reduceat per quantity
        self._starts = np.flatnonzero(np.diff(owner_arr, prepend=-1)) if len(owner_arr) else owner_arr
        self._edged = owner_arr[self._starts]

    def __call__(self, x: float, y: float) -> np.ndarray:
        out = np.full(self.n, np.inf)
        if len(self._edged):
            a, d, starts = self._a, self._d, self._starts
            qx, qy = x - a[:, 0], y - a[:, 1]
            t = np.clip((qx * d[:, 0] + qy * d[:, 1]) / self._den, 0.0, 1.0)
            edge = np.minimum.reduceat(np.hypot(qx - t * d[:, 0], qy - t * d[:, 1]), starts)
            # crossing number of a horizontal ray to the right of (x, y), per region
            ay, by = a[:, 1], a[:, 1] + d[:, 1]
            straddle = (ay > y) != (by > y)
            with np.errstate(divide="ignore", invalid="ignore"):
                xi = a[:, 0] + (y - ay) / d[:, 1] * d[:, 0]
            crossings = np.add.reduceat((straddle & (x < xi)).astype(np.int64), starts)
            inside = (crossings % 2 == 1) | (edge <= _ON_EDGE)
            out[self._edged] = np.where(inside, 0.0, edge)
        for k, cx, cy, rad in self._disks:
            out[k] = max(math.hypot(x - cx, y - cy) - rad, 0.0)
        return out


def initial_belief(workspace: Workspace, true_graph: Belief, spec: KnowledgeSpec, robot_radius: float,
                   self_loop_weight: float = 0.0) -> Belief:
    """``spec.belief(workspace, robot_radius, self_loop_weight)``, without rebuilding the workspace
    when only labels differ (same geometry, so the same region graph as ``true_graph``)."""
    if spec.walls is not None or spec.obstacles is not None:
        return spec.belief(workspace, robot_radius, self_loop_weight)
    unknown = set(spec.labels) - set(true_graph.regions)
    if unknown:
        raise UnknownNameError(f"knowledge names region(s) {sorted(unknown)}, which the workspace does not have")
    labels = {r: spec.labels.get(r, true_graph.labels[r]) for r in true_graph.regions}
    return Belief(labels, true_graph.edges, true_graph.centers, self_loop_weight)


class TeamKnowledge:
    """Sensed beliefs, known facts and the channel of one team episode.

    ``names``: the robots (PettingZoo agents) in order; ``radii`` their sensing radii;
    ``senses[i]``: the propositions robot i's sensor tells; ``subscribed[i]``: its request
    (eq. 4.7); ``initial[i]``: its initial belief; ``true_graphs[i]``: the truth's belief for its
    radius; ``comm_range[i]`` its communication range, unless ``neighbours`` (robot -> robots)
    fixes N_i.
    """

    def __init__(self, workspace: Workspace, names: Sequence[str], radii: Sequence[float],
                 senses: Sequence[frozenset[str]], subscribed: Sequence[frozenset[str]],
                 initial: Sequence[Belief], true_graphs: Sequence[Belief], comm_range: Sequence[float],
                 neighbours: Mapping[str, Sequence[str]] | None = None) -> None:
        self.names = tuple(names)
        n = len(self.names)
        index = {a: i for i, a in enumerate(self.names)}
        self._ws = workspace
        self._distances = RegionDistances(workspace)
        self._region_names = workspace.region_names
        self._radii = [float(r) for r in radii]
        self._senses = list(senses)
        self.subscribed = tuple(frozenset(s) for s in subscribed)
        self._initial = list(initial)
        self._true = list(true_graphs)
        self._range2 = np.asarray([float(c) ** 2 for c in comm_range])
        self._fixed = None if neighbours is None else [
            frozenset(index[j] for j in neighbours.get(a, ())) for a in self.names]
        # passages a robot can perceive: adjacent in the truth or in its initial belief (a belief
        # only ever gains true passages and loses believed ones, so this set is static)
        self._candidates = []
        for i in range(n):
            adj: dict[str, list[str]] = {}
            for u, v in self._true[i].edges | self._initial[i].edges:
                adj.setdefault(u, []).append(v)
            self._candidates.append(adj)
        self._label_facts = [{r: (frozenset((truth.labels[r] & univ) | {r}), frozenset(univ - truth.labels[r]))
                              for r in truth.regions}
                             for truth, univ in zip(self._true, self._senses)]

    # ------------------------------------------------------------------ episode
    def reset(self, positions: Sequence[Sequence[float]]) -> tuple[list[Sense], list[tuple[Reply, ...]]]:
        """Start an episode: beliefs back to the initial ones, channel empty; sense and talk once."""
        n = len(self.names)
        self.beliefs = [b.copy() for b in self._initial]
        # facts a robot knows (what it may publish): what its initial belief says holds (absence
        # in a belief is not knowledge), then everything its own sensing reports
        self._facts: list[dict[str, tuple[frozenset[str], frozenset[str]]]] = []
        self._log: list[list[tuple[str, str, bool]]] = []
        for b in self.beliefs:
            self._facts.append({r: (b.labels[r], frozenset()) for r in b.regions})
            self._log.append([(r, p, True) for r in b.regions for p in sorted(b.labels[r])])
        self._seen: list[frozenset[str] | None] = [None] * n
        self._anchor = [(math.inf, math.inf)] * n
        self._margin = [0.0] * n
        self._requested: set[tuple[int, int]] = set()      # (i, j): i has sent its request to j
        self._cursor: dict[tuple[int, int], int] = {}      # (j, i): j's log position told to i
        self._told: dict[tuple[int, int], set[tuple[str, str, bool]]] = {}
        self.sent = [0] * n
        self.received = [0] * n
        return self.step(range(n), positions)

    def step(self, live: Sequence[int] | range, positions: Sequence[Sequence[float]]
             ) -> tuple[list[Sense], list[tuple[Reply, ...]]]:
        """One step for the robots ``live`` (indices) at ``positions`` (all robots, x and y
        first): ``(sensed, messages)``, each indexed by robot (``None`` / ``()`` for the others).
        Sensing first, so this step's replies include what was sensed in it."""
        n = len(self.names)
        sensed: list[Sense | None] = [None] * n
        for i in live:
            sensed[i] = self._sense(i, positions[i][0], positions[i][1])
        return sensed, self._talk(list(live), positions)

    # ------------------------------------------------------------------ sensing
    def perceived(self, i: int, x: float, y: float) -> frozenset[str]:
        """Regions meeting robot i's sensing disk at (x, y); updates its recompute margin."""
        d = self._distances(x, y)
        h = self._radii[i]
        self._anchor[i] = (x, y)
        self._margin[i] = float(np.abs(d - h).min()) if len(d) else math.inf
        names = self._region_names
        return frozenset(names[k] for k in np.flatnonzero(d <= h).tolist())

    def _sense(self, i: int, x: float, y: float) -> Sense:
        ax, ay = self._anchor[i]
        if (x - ax) ** 2 + (y - ay) ** 2 < self._margin[i] ** 2:
            return Sense(source=self.names[i])   # the perceived set cannot have changed
        seen = self.perceived(i, x, y)
        if seen == self._seen[i]:
            return Sense(source=self.names[i])
        self._seen[i] = seen
        report = self.report(i, seen)
        self._learn(i, report)
        return self.beliefs[i].apply(report)

    def report(self, i: int, seen: frozenset[str]) -> Sense:
        """Robot i's sense report of the regions ``seen`` (the report of ``knowledge.perceive``)."""
        facts, truth, adj = self._label_facts[i], self._true[i], self._candidates[i]
        labels = tuple((r, *facts[r]) for r in sorted(seen))
        edges, no_edges = set(), set()
        for u in seen:
            for v in adj.get(u, ()):
                if v in seen:
                    (edges if (u, v) in truth.edges else no_edges).add((u, v))
        return Sense(labels, frozenset(edges), frozenset(no_edges), self.names[i])

    def _learn(self, i: int, report: Sense) -> None:
        facts, log = self._facts[i], self._log[i]
        for r, holds, fails in report.labels:
            h0, f0 = facts[r]
            new_h, new_f = holds - h0, fails - f0
            if new_h or new_f:
                facts[r] = ((h0 - fails) | holds, (f0 - holds) | fails)
                log.extend((r, p, True) for p in sorted(new_h))
                log.extend((r, p, False) for p in sorted(new_f))

    # ------------------------------------------------------------------ channel (Alg. 16)
    def neighbours(self, live: Sequence[int], positions: Sequence[Sequence[float]]) -> list[list[int]]:
        """N_i^t for every robot (empty for robots not in ``live``): the live robots within its
        ``comm_range``, or its fixed neighbours that are live."""
        n = len(self.names)
        out: list[list[int]] = [[] for _ in range(n)]
        if self._fixed is not None:
            alive = set(live)
            for i in live:
                out[i] = sorted(j for j in self._fixed[i] if j in alive)
            return out
        if len(live) < 2:
            return out
        idx = np.asarray(live)
        p = np.asarray([positions[i][:2] for i in live], dtype=float)
        d2 = ((p[:, None, :] - p[None, :, :]) ** 2).sum(axis=-1)
        near = d2 <= self._range2[idx][:, None]
        np.fill_diagonal(near, False)
        for a, i in enumerate(live):
            out[i] = idx[near[a]].tolist()
        return out

    def _talk(self, live: list[int], positions) -> list[tuple[Reply, ...]]:
        n = len(self.names)
        inbox: list[list[Reply]] = [[] for _ in range(n)]
        names, subscribed = self.names, self.subscribed
        for i, near in enumerate(self.neighbours(live, positions)):
            for j in near:
                if (i, j) not in self._requested:   # j newly i's neighbour: i subscribes once
                    self._requested.add((i, j))
                    self.sent[i] += 1
                    self.received[j] += 1
                    self._cursor[(j, i)] = 0
                    self._told[(j, i)] = set()
                log = self._log[j]
                start = self._cursor[(j, i)]
                if start == len(log):
                    continue
                self._cursor[(j, i)] = len(log)
                told = self._told[(j, i)]
                sub = subscribed[i]
                new = [f for f in log[start:] if f[1] in sub and f not in told]
                if not new:
                    continue
                told.update(new)
                facts: dict[str, tuple[set, set]] = {}
                for r, p, holds in new:
                    facts.setdefault(r, (set(), set()))[0 if holds else 1].add(p)
                sense = Sense(tuple((r, frozenset(h), frozenset(f)) for r, (h, f) in sorted(facts.items())),
                              source=names[j]).restrict(sub)
                inbox[i].append(Reply(names[j], names[i], sense))
                self.sent[j] += 1
                self.received[i] += 1
        return [tuple(sorted(box, key=lambda m: names.index(m.sender))) for box in inbox]

    def requests_sent(self) -> list[Request]:
        """Every request sent so far this episode, in (sender, receiver) order."""
        return [Request(self.names[i], self.names[j], self.subscribed[i]) for i, j in sorted(self._requested)]
