"""Per-robot sensing and the subscribe/publish channel of a team env (thesis Sec. 4.2,
eq. 3.17, eq. 4.7–4.8, Alg. 16).

:class:`TeamKnowledge` holds, for every robot, its *sensed belief* (initial belief + its own
sensing, never messages), the facts it knows (what it may publish), and the channel state
(which requests were sent, which facts each receiver was told). :class:`TeamEnv
<ltl_envs.multiagent.team_env.TeamEnv>` calls :meth:`TeamKnowledge.reset` and
:meth:`TeamKnowledge.step` with the robots' positions and puts the results in the infos.

Cheap by construction: the distance from a robot to a region is 1-Lipschitz in its position, so
after a move of δ from the point where all distances were last computed (its anchor) only the
regions whose gap |d_k − h| to the sensing circle is at most δ can have entered or left the disk;
those few are re-tested in pure Python, and when there are more than :data:`_MAX_RETESTS` the
robot is re-anchored by one numpy pass shared by all such robots. The sense report is rebuilt only
when the seen set changes, and a reply only when the sender has learnt facts since it last talked
to that receiver.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from typing import Mapping, Sequence

import numpy as np

from ltl_envs.world.geometry import Circle
from ltl_envs.world.knowledge import Belief, Reply, Request, Sense
from ltl_envs.world.workspace import Workspace

__all__ = ["RegionDistances", "TeamKnowledge"]

_ON_EDGE = 1e-9
#: re-test at most this many regions one by one after a move; more: one numpy pass from a new anchor
_MAX_RETESTS = 6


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
        # per region, for one point at a time: ("disk", cx, cy, r) or its edges (ax, ay, dx, dy, |d|²)
        self._one: list[tuple] = []
        for k, r in enumerate(workspace.regions):
            if isinstance(r.shape, Circle):
                self._one.append(("disk", r.shape.center[0], r.shape.center[1], r.shape.radius))
            else:
                self._one.append(tuple((e0[0], e0[1], e1[0] - e0[0], e1[1] - e0[1],
                                        (e1[0] - e0[0]) ** 2 + (e1[1] - e0[1]) ** 2 or 1.0)
                                       for e0, e1 in r.shape.edges()))
        self._a = np.asarray(a, dtype=float).reshape(-1, 2)
        self._d = np.asarray(b, dtype=float).reshape(-1, 2) - self._a
        den = np.einsum("ij,ij->i", self._d, self._d)
        self._den = np.where(den == 0.0, 1.0, den)
        owner_arr = np.asarray(owner, dtype=np.int64)
        # edges are grouped by region: one reduceat per quantity
        self._starts = np.flatnonzero(np.diff(owner_arr, prepend=-1)) if len(owner_arr) else owner_arr
        self._edged = owner_arr[self._starts]

    def __call__(self, x: float, y: float) -> np.ndarray:
        """``(n_regions,)`` distances from (x, y)."""
        return self.many(np.array([[x, y]], dtype=float))[0]

    def one(self, k: int, x: float, y: float) -> float:
        """Distance from (x, y) to region k, in pure Python (for a few regions: no numpy call)."""
        edges = self._one[k]
        if edges[0] == "disk":
            _, cx, cy, rad = edges
            return max(math.hypot(x - cx, y - cy) - rad, 0.0)
        best, inside = math.inf, False
        for ax, ay, dx, dy, den in edges:
            qx, qy = x - ax, y - ay
            t = (qx * dx + qy * dy) / den
            t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
            ex, ey = qx - t * dx, qy - t * dy
            e2 = ex * ex + ey * ey
            if e2 < best:
                best = e2
            by = ay + dy
            if (ay > y) != (by > y) and x < ax + (y - ay) / dy * dx:
                inside = not inside
        d = math.sqrt(best)
        return 0.0 if inside or d <= _ON_EDGE else d

    def many(self, points: np.ndarray) -> np.ndarray:
        """``(len(points), n_regions)`` distances from each of ``points`` (an ``(m, 2)`` array)."""
        m = len(points)
        out = np.full((m, self.n), np.inf)
        if len(self._edged):
            a, d, starts = self._a, self._d, self._starts
            x, y = points[:, 0:1], points[:, 1:2]
            qx, qy = x - a[:, 0], y - a[:, 1]
            t = np.clip((qx * d[:, 0] + qy * d[:, 1]) / self._den, 0.0, 1.0)
            edge = np.minimum.reduceat(np.hypot(qx - t * d[:, 0], qy - t * d[:, 1]), starts, axis=1)
            # crossing number of a horizontal ray to the right of each point, per region
            ay, by = a[:, 1], a[:, 1] + d[:, 1]
            straddle = (ay > y) != (by > y)
            with np.errstate(divide="ignore", invalid="ignore"):
                xi = a[:, 0] + (y - ay) / d[:, 1] * d[:, 0]
            crossings = np.add.reduceat((straddle & (x < xi)).astype(np.int64), starts, axis=1)
            inside = (crossings % 2 == 1) | (edge <= _ON_EDGE)
            out[:, self._edged] = np.where(inside, 0.0, edge)
        for k, cx, cy, rad in self._disks:
            out[:, k] = np.maximum(np.hypot(points[:, 0] - cx, points[:, 1] - cy) - rad, 0.0)
        return out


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
        self._range2 = [float(c) ** 2 for c in comm_range]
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
        self._nothing = [Sense(source=a) for a in self.names]   # the (immutable) empty report
        self._label_facts = [{r: (frozenset((truth.labels[r] & univ) | {r}), frozenset(univ - truth.labels[r]))
                              for r in truth.regions}
                             for truth, univ in zip(self._true, self._senses)]

    # ------------------------------------------------------------------ episode
    def reset(self, positions: Sequence[Sequence[float]]) -> tuple[list[Sense], list[tuple[Reply, ...]]]:
        """Start an episode: beliefs back to the initial ones, channel empty; sense and talk once."""
        n = len(self.names)
        self.beliefs = [b.copy() for b in self._initial]
        # facts a robot knows (what it may publish): the scenario's knowledge — the propositions its
        # initial belief puts where they really are (absence in a belief is not knowledge, and a
        # wrong initial belief is an assumption, never passed on) — then everything its own
        # sensing reports (always true: the workspace is static). So every published fact is
        # true, and no reply can contradict what the receiver senses.
        self._facts: list[dict[str, tuple[frozenset[str], frozenset[str]]]] = []
        self._log: list[list[tuple[str, str, bool]]] = []
        for b, truth in zip(self.beliefs, self._true):
            known = {r: b.labels[r] & truth.labels[r] for r in b.regions}
            self._facts.append({r: (known[r], frozenset()) for r in b.regions})
            self._log.append([(r, p, True) for r in b.regions for p in sorted(known[r])])
        self._seen: list[frozenset[int] | None] = [None] * n   # region indices seen last step
        self._anchor = [(math.inf, math.inf)] * n            # where the distances were last computed
        self._gaps: list[list[float]] = [[] for _ in range(n)]   # sorted |d_k - h| at the anchor
        self._order: list[list[int]] = [[] for _ in range(n)]    # the regions in that order
        self._at_anchor: list[frozenset[int]] = [frozenset()] * n
        # cursor[j][i]: how far into j's log j has told i (-1: i has not sent j its request yet)
        self._cursor = [[-1] * n for _ in range(n)]
        self._told = [[set() for _ in range(n)] for _ in range(n)]   # [j][i]: facts j told i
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
        moved = []
        for i in live:
            seen = self._candidate_update(i, positions[i][0], positions[i][1])
            if seen is None:
                moved.append(i)
            else:
                sensed[i] = self._sensed(i, seen)
        if moved:   # one vectorised pass for the robots whose anchor is stale
            points = np.array([positions[i][:2] for i in moved], dtype=float)
            for i, p, d in zip(moved, points, self._distances.many(points)):
                sensed[i] = self._sensed(i, self._anchor_at(i, float(p[0]), float(p[1]), d))
        return sensed, self._talk(list(live), positions)

    # ------------------------------------------------------------------ sensing
    def _anchor_at(self, i: int, x: float, y: float, d: np.ndarray) -> frozenset[int]:
        """Robot i's seen regions from the distances ``d`` at (x, y); (x, y) becomes its anchor.

        Region k can change sides of the sensing circle only after the robot has moved
        |d_k − h| from the anchor (distance to a set is 1-Lipschitz), so the gaps, sorted, say which
        regions to re-test after a move of δ: those with gap ≤ δ."""
        h = self._radii[i]
        gaps = np.abs(d - h)
        order = np.argsort(gaps, kind="stable")
        self._anchor[i] = (x, y)
        self._gaps[i] = gaps[order].tolist()
        self._order[i] = order.tolist()
        seen = frozenset(np.flatnonzero(d <= h).tolist())
        self._at_anchor[i] = seen
        return seen

    def _candidate_update(self, i: int, x: float, y: float) -> frozenset[int] | None:
        """Robot i's seen regions at (x, y) from its anchor, re-testing only the regions whose gap
        is within the move; None when the anchor is stale (moved far, or too many to re-test)."""
        ax, ay = self._anchor[i]
        delta = math.hypot(x - ax, y - ay)
        gaps = self._gaps[i]
        if not gaps:            # not anchored yet this episode
            return None
        if delta < gaps[0]:
            return self._at_anchor[i]
        m = bisect_right(gaps, delta)
        if m > _MAX_RETESTS:
            return None
        h, one, base = self._radii[i], self._distances.one, self._at_anchor[i]
        cand = self._order[i][:m]
        inside = {k for k in cand if one(k, x, y) <= h}
        return (base - set(cand)) | inside

    def _sensed(self, i: int, seen: frozenset[int]) -> Sense:
        """The changes to robot i's sensed belief now that it sees the regions ``seen``."""
        if seen == self._seen[i]:
            return self._nothing[i]
        self._seen[i] = seen
        names = self._region_names
        report = self.report(i, frozenset(names[k] for k in seen))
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
        range2 = self._range2
        for a, i in enumerate(live):   # pure Python: n is small, numpy calls are not free
            xi, yi = positions[i][0], positions[i][1]
            for j in live[a + 1:]:
                d2 = (positions[j][0] - xi) ** 2 + (positions[j][1] - yi) ** 2
                if d2 <= range2[i]:
                    out[i].append(j)
                if d2 <= range2[j]:
                    out[j].append(i)
        for near in out:
            near.sort()
        return out

    def _talk(self, live: list[int], positions) -> list[tuple[Reply, ...]]:
        n = len(self.names)
        inbox: list[list[Reply]] = [[] for _ in range(n)]
        names, subscribed, cursor, logs = self.names, self.subscribed, self._cursor, self._log
        for i, near in enumerate(self.neighbours(live, positions)):
            for j in near:
                start = cursor[j][i]
                if start < 0:   # j newly i's neighbour: i subscribes, once per episode
                    self.sent[i] += 1
                    self.received[j] += 1
                    start = 0
                log = logs[j]
                if start == len(log):
                    cursor[j][i] = start
                    continue
                cursor[j][i] = len(log)
                told = self._told[j][i]
                sub = subscribed[i]
                new = [f for f in log[start:] if f[1] in sub and f not in told]
                if not new:
                    continue
                told.update(new)
                facts: dict[str, tuple[set, set]] = {}
                for r, p, holds in new:
                    facts.setdefault(r, (set(), set()))[0 if holds else 1].add(p)
                # already only i's subscribed propositions: what Sense.restrict(sub) would keep
                sense = Sense(tuple((r, frozenset(h), frozenset(f)) for r, (h, f) in sorted(facts.items())),
                              source=names[j])
                inbox[i].append(Reply(names[j], names[i], sense))
                self.sent[j] += 1
                self.received[i] += 1
        return [tuple(box) for box in inbox]   # senders in agent order (neighbour lists are sorted)

    def requests_sent(self) -> list[Request]:
        """Every request sent so far this episode, in (sender, receiver) order."""
        n = len(self.names)
        return [Request(self.names[i], self.names[j], self.subscribed[i])
                for i in range(n) for j in range(n) if self._cursor[j][i] >= 0]
