"""Region membership of a disk robot with hysteresis: the labelling a learner cannot farm.

The labelling function L(x) of thesis Def. 2.2 reads a point. Read at the robot's centre, a
policy jittering ±0.05 m across the border of a ``p0`` cell and a ``p1`` cell switches region every
other step and so earns an accepting visit of ``[]<>p0 && []<>p1`` every two steps. The
*footprint* rule reads the robot's disk D(x, r) instead and keeps the previous region in between:

1. **enter** region k when the footprint lies wholly inside it: depth_k(x) ≥ r_k, where depth_k
   is the distance from x to the boundary of k (negative outside) and r_k = min(r, ρ_k / 2), with
   ρ_k the inradius of k (so a region thinner than the robot — a thin gap or a doorway strip —
   is entered with the centre in its inner half instead of never);
2. **leave** the current region k when the footprint lies wholly outside it: depth_k(x) ≤ −r;
   the robot is then in the region containing its centre if the workspace is a partition, in
   free space (-1) if the regions lie in free space (``partition=False``);
3. otherwise the previous region holds.

Entering is checked first, for the region containing the centre (:meth:`Workspace.region_at`;
in a partition only it can contain the whole footprint). Every change into a region happens with
the centre inside it, so the regions a run of memberships shows are among those its centre
visited: a region-graph edge that the navigation controller realises under the centre rule
without visiting a third region (:func:`~ltl_envs.world.verify_abstraction`) is realised under
this rule too. In a partition two changes are at least ``min_k r_k`` apart (the centre must leave
the new region's depth-r_k core, or travel r out of the old one); in free space a region is left
only after the centre moved at least r + r_k from where it was entered. So a jitter of
amplitude below half that distance changes the region at most once.

``rule="center"`` is today's centre-point labelling (the region containing the centre, or -1).

Examples
--------
>>> from ltl_envs.world import Rect, Region, Workspace
>>> ws = Workspace((0, 0, 2, 1), [Region("a", Rect(0, 0, 1, 1)), Region("b", Rect(1, 0, 2, 1))],
...                partition=True)
>>> m = RegionMembership(ws, [0.2])
>>> m.reset([(0.5, 0.5)])
[0]
>>> [m.update([(x, 0.5)])[0] for x in (1.05, 0.95, 1.05, 1.19, 1.21, 0.9, 0.79)]
[0, 0, 0, 0, 1, 1, 0]
"""

from __future__ import annotations

import functools
import math
from typing import Sequence

import numpy as np

from ltl_envs.errors import ParameterError
from ltl_envs.world.geometry import Circle, Rect, segment_distance_many
from ltl_envs.world.workspace import Workspace

__all__ = ["RegionMembership", "LayoutMembership", "RULES", "region_depth", "region_depth_many", "inradius",
           "footprint_start", "footprint_step"]

#: membership rules (module docstring)
RULES = ("footprint", "center")
_SAMPLES = 64  # per axis, for the inradius of a polygon


def region_depth(shape, x: float, y: float) -> float:
    """Signed distance from (x, y) to the boundary of ``shape``: positive inside, negative outside."""
    if isinstance(shape, Rect):
        inner = min(x - shape.xmin, shape.xmax - x, y - shape.ymin, shape.ymax - y)
        if inner >= 0.0:
            return inner
        dx = max(shape.xmin - x, x - shape.xmax, 0.0)
        dy = max(shape.ymin - y, y - shape.ymax, 0.0)
        return -math.sqrt(dx * dx + dy * dy)  # sqrt, not hypot: region_depth_many computes the same bits
    if isinstance(shape, Circle):
        dx, dy = x - shape.center[0], y - shape.center[1]
        return shape.radius - math.sqrt(dx * dx + dy * dy)
    p = np.array([[x, y]])
    edge = min(float(segment_distance_many(p, a, b)[0]) for a, b in shape.edges())
    return edge if shape.contains(x, y) else -edge


def region_depth_many(shape, points: np.ndarray) -> np.ndarray:
    """:func:`region_depth` at each row of ``points`` (k × 2), bit for bit (polygons: per point)."""
    x, y = points[:, 0], points[:, 1]
    if isinstance(shape, Rect):
        inner = np.minimum(np.minimum(x - shape.xmin, shape.xmax - x), np.minimum(y - shape.ymin, shape.ymax - y))
        dx = np.maximum(np.maximum(shape.xmin - x, x - shape.xmax), 0.0)
        dy = np.maximum(np.maximum(shape.ymin - y, y - shape.ymax), 0.0)
        return np.where(inner >= 0.0, inner, -np.sqrt(dx * dx + dy * dy))
    if isinstance(shape, Circle):
        dx, dy = x - shape.center[0], y - shape.center[1]
        return shape.radius - np.sqrt(dx * dx + dy * dy)
    return np.array([region_depth(shape, float(a), float(b)) for a, b in zip(x.tolist(), y.tolist())])


@functools.lru_cache(maxsize=4096)   # shapes are immutable; every robot's membership asks again
def inradius(shape) -> float:
    """Radius of the largest disk inside ``shape`` (exact for rectangles and disks, sampled for polygons)."""
    if isinstance(shape, Rect):
        return min(shape.xmax - shape.xmin, shape.ymax - shape.ymin) / 2
    if isinstance(shape, Circle):
        return shape.radius
    x0, y0, x1, y1 = shape.bounds
    xs = np.linspace(x0, x1, _SAMPLES)
    ys = np.linspace(y0, y1, _SAMPLES)
    # region_depth at every sample in one pass (a per-sample loop took ~0.2 s per polygon)
    pts = np.column_stack([np.repeat(xs, _SAMPLES), np.tile(ys, _SAMPLES)])
    edge = shape.edge_distance_many(pts)
    return max(0.0, float(np.where(shape.contains_many(pts), edge, -edge).max()))


def footprint_start(c: np.ndarray, depth, enter) -> np.ndarray:
    """The footprint rule's start in regions lying in free space, on arrays (module docstring):
    the region ``c[j]`` containing robot j's centre if its footprint is wholly inside it, else -1.
    ``depth(regions, idx)`` / ``enter(regions, idx)``: depth_k and r_k of region ``regions[m]``
    for robot ``idx[m]``."""
    out = np.full(len(c), -1, dtype=np.int64)
    inside = np.flatnonzero(c >= 0)
    if len(inside):
        ok = depth(c[inside], inside) >= enter(c[inside], inside)
        out[inside[ok]] = c[inside[ok]]
    return out


def footprint_step(c: np.ndarray, current: np.ndarray, depth, enter, radius: float, partition: bool) -> np.ndarray:
    """One step of the footprint rule on arrays (module docstring), for robots of ``radius``: the
    new regions from ``current`` and the regions ``c`` containing the new centres. ``depth`` and
    ``enter`` as in :func:`footprint_start`. The one copy of the rule's batched form
    (:meth:`RegionMembership.update_many`, :class:`LayoutMembership`)."""
    k = current
    out = k.copy()
    cand = np.flatnonzero((c >= 0) & (c != k))
    entered = np.zeros(len(c), dtype=bool)
    if len(cand):  # rule 1: the footprint is wholly inside c
        ok = depth(c[cand], cand) >= enter(c[cand], cand)
        entered[cand[ok]] = True
    rest = np.flatnonzero(~entered)
    leave = np.zeros(len(c), dtype=bool)
    if len(rest):  # rule 2: wholly outside k (or in free space)
        free = k[rest] < 0
        leave[rest[free]] = True
        held = rest[~free]
        if len(held):
            leave[held] = depth(k[held], held) <= -radius
    out[entered] = c[entered]
    out[leave] = c[leave] if partition else -1
    return out


class LayoutMembership:
    """:class:`RegionMembership` of N one-robot worlds, each with its own layout of K disk regions
    (the vector env's per-episode layouts): the same rule (:func:`footprint_start`,
    :func:`footprint_step`) and the same arithmetic as :func:`region_depth` and
    :meth:`Circle.contains <ltl_envs.world.geometry.Circle.contains>`, on (N, K) arrays.

    :meth:`use` takes world i's layout from that layout's own :class:`RegionMembership` (the single
    env's, so r_k is its rule's).

    >>> from ltl_envs.world import Circle, Region, Workspace
    >>> ws = Workspace((0, 0, 4, 2), [Region("a", Circle((1, 1), 0.5)), Region("b", Circle((3, 1), 0.5))])
    >>> m = LayoutMembership(1, 2, 0.2)
    >>> m.use(0, RegionMembership(ws, [0.2]))
    >>> cur = m.reset_many(np.array([0]), np.array([[1.0, 1.0]]))
    >>> [int(m.update_many(np.array([[x, 1.0]]), cur)[0]) for x in (1.25, 1.45, 1.75)]
    [0, 0, -1]
    """

    def __init__(self, n: int, k: int, radius: float, rule: str = "footprint", partition: bool = False) -> None:
        if rule not in RULES:
            raise ParameterError(f"labels must be one of {RULES}, got {rule!r}")
        self.rule, self.radius, self.partition = rule, float(radius), bool(partition)
        self.centres = np.zeros((n, k, 2))
        self.radii = np.full((n, k), -np.inf)  # no region until use()
        self.enter = np.zeros((n, k))
        self._rows = np.arange(n)

    def use(self, i: int, membership: "RegionMembership") -> None:
        """World ``i``'s layout: the disk regions of ``membership``'s workspace (one robot of this radius)."""
        shapes = [reg.shape for reg in membership.workspace.regions]
        if len(shapes) != self.radii.shape[1] or not all(isinstance(sh, Circle) for sh in shapes):
            raise ParameterError(f"a batched layout has {self.radii.shape[1]} disk regions; this one has "
                                 f"{len(shapes)} regions of shapes {sorted({type(sh).__name__ for sh in shapes})}")
        if membership.radii != (self.radius,) or membership.rule != self.rule \
                or membership.workspace.partition != self.partition:
            raise ParameterError("a batched layout must keep the robot's radius, the labels rule and partition")
        self.centres[i] = [sh.center for sh in shapes]
        self.radii[i] = [sh.radius for sh in shapes]
        self.enter[i] = membership.enter_radius[0]

    def regions_many(self, points: np.ndarray, idx: np.ndarray | None = None) -> np.ndarray:
        """The first region of each world (or of worlds ``idx``) containing its robot's centre, or -1."""
        idx = self._rows if idx is None else idx
        dx = points[:, 0, None] - self.centres[idx, :, 0]
        dy = points[:, 1, None] - self.centres[idx, :, 1]
        r = self.radii[idx]
        inside = dx * dx + dy * dy <= r * r
        return np.where(inside.any(axis=1), inside.argmax(axis=1), -1)

    def _depth(self, points: np.ndarray, worlds: np.ndarray):
        def depth(regions: np.ndarray, m: np.ndarray) -> np.ndarray:
            w = worlds[m]
            dx, dy = points[m, 0] - self.centres[w, regions, 0], points[m, 1] - self.centres[w, regions, 1]
            return self.radii[w, regions] - np.sqrt(dx * dx + dy * dy)
        return depth

    def reset_many(self, idx: np.ndarray, points: np.ndarray) -> np.ndarray:
        """The regions of worlds ``idx`` whose robots start at ``points`` (len(idx) × 2)."""
        c = self.regions_many(points, idx)
        if self.rule == "center" or self.partition:
            return c
        return footprint_start(c, self._depth(points, idx), lambda regions, m: self.enter[idx[m], regions])

    def update_many(self, points: np.ndarray, current: np.ndarray) -> np.ndarray:
        """Every world's new region from ``current`` (N,) and the new ``points`` (N × 2)."""
        c = self.regions_many(points)
        if self.rule == "center":
            return c
        return footprint_step(c, current, self._depth(points, self._rows), lambda regions, m: self.enter[m, regions],
                              self.radius, self.partition)


class RegionMembership:
    """The region each robot is in, by the footprint rule with hysteresis (module docstring).

    Parameters
    ----------
    workspace : Workspace
    radii : sequence of float
        The robots' radii (m), one per robot.
    rule : {"footprint", "center"}

    Attributes
    ----------
    current : list of int
        The region index of each robot (-1 = free space), as of the last :meth:`reset` / :meth:`update`.
    enter_radius : tuple of tuple of float
        r_k per robot and region: the depth at which the footprint counts as inside.
    """

    def __init__(self, workspace: Workspace, radii: Sequence[float], rule: str = "footprint") -> None:
        if rule not in RULES:
            raise ParameterError(f"labels must be one of {RULES}, got {rule!r}: 'footprint' reads the "
                                 f"robot's disk with hysteresis, 'center' the centre point")
        self.workspace = workspace
        self.rule = rule
        self.radii = tuple(float(r) for r in radii)
        half_in = [inradius(reg.shape) / 2 for reg in workspace.regions]
        self.enter_radius = tuple(tuple(min(r, h) for h in half_in) for r in self.radii)
        self._shapes = [reg.shape for reg in workspace.regions]
        self._partition = workspace.partition
        self._numpy_regions = all(isinstance(sh, (Rect, Circle)) for sh in self._shapes)
        self.current: list[int] = [-1] * len(self.radii)

    def _fresh(self, i: int, x: float, y: float) -> int:
        """Membership without history: the region wholly containing the footprint, else the fallback."""
        c = self.workspace.region_at(x, y)
        if c >= 0 and (self._partition or region_depth(self._shapes[c], x, y) >= self.enter_radius[i][c]):
            return c
        return -1

    def reset(self, positions) -> list[int]:
        """Start afresh at ``positions`` ((x, y) per robot)."""
        at = self.workspace.region_at
        if self.rule == "center":
            self.current = [at(float(p[0]), float(p[1])) for p in positions]
        else:
            self.current = [self._fresh(i, float(p[0]), float(p[1])) for i, p in enumerate(positions)]
        return self.current

    # ---- the batched rule: many robots of the same radius (the vector env's worlds), numpy arrays
    def regions_many(self, points: np.ndarray) -> np.ndarray:
        """:meth:`Workspace.region_at` at each row of ``points`` (k × 2): numpy for rectangles and
        disks, the scalar lookup per point when the workspace has polygons."""
        if self._numpy_regions:
            return self.workspace.regions_at_many(points)
        at = self.workspace.region_at
        return np.array([at(a, b) for a, b in points.tolist()], dtype=np.int64)

    def _depth_many(self, regions: np.ndarray, points: np.ndarray) -> np.ndarray:
        """region_depth of region ``regions[j]`` at ``points[j]`` (regions >= 0)."""
        out = np.empty(len(regions))
        for k in np.unique(regions).tolist():
            sel = regions == k
            out[sel] = region_depth_many(self._shapes[k], points[sel])
        return out

    def reset_many(self, points: np.ndarray, robot: int = 0) -> np.ndarray:
        """:meth:`reset` of many robots of robot ``robot``'s radius at ``points`` (k × 2): their regions."""
        c = self.regions_many(points)
        if self.rule == "center" or self._partition:
            return c
        enter_radius = np.array(self.enter_radius[robot])
        return footprint_start(c, lambda regions, idx: self._depth_many(regions, points[idx]),
                               lambda regions, idx: enter_radius[regions])

    def update_many(self, points: np.ndarray, current: np.ndarray, robot: int = 0) -> np.ndarray:
        """:meth:`update` of many robots of robot ``robot``'s radius: their new regions, from
        ``current`` (k,) and the new ``points`` (k × 2); the same rule, in numpy (tested equal)."""
        c = self.regions_many(points)
        if self.rule == "center":
            return c
        enter_radius = np.array(self.enter_radius[robot])
        return footprint_step(c, current, lambda regions, idx: self._depth_many(regions, points[idx]),
                              lambda regions, idx: enter_radius[regions], self.radii[robot], self._partition)

    def update(self, positions) -> list[int]:
        """Advance every robot to its new position; returns :attr:`current` (updated in place).

        The single env's scalar fast path of :meth:`update_many` (a few numpy calls on one row cost
        more than this loop): the same rule and arithmetic, tested equal on random walks."""
        at = self.workspace.region_at
        cur = self.current
        if self.rule == "center":
            for i, p in enumerate(positions):
                cur[i] = at(float(p[0]), float(p[1]))
            return cur
        shapes = self._shapes
        for i, p in enumerate(positions):
            x, y = float(p[0]), float(p[1])
            k = cur[i]
            c = at(x, y)
            if c >= 0 and c != k and region_depth(shapes[c], x, y) >= self.enter_radius[i][c]:
                cur[i] = c  # rule 1: the footprint is wholly inside c
            elif k < 0 or region_depth(shapes[k], x, y) <= -self.radii[i]:
                cur[i] = c if self._partition else -1  # rule 2: wholly outside k (or in free space)
        return cur
