"""Planar shapes for regions and obstacles, plus walls (thesis Sec. 2.2: workspace regions).

Three immutable shapes share one small interface:

- ``contains(x, y) -> bool``: a fast scalar test in pure Python (the labelling hot path);
- ``contains_many(points) -> np.ndarray[bool]``: the same test vectorised over a ``(k, 2)`` array;
- ``distance_many(points)``: Euclidean distance to the closed shape (0 inside);
- ``centroid`` and ``bounds`` (``(xmin, ymin, xmax, ymax)``);
- ``edges()``: the boundary as segments (a circle is approximated by a polygon).

Boundaries are closed: a point on the boundary is contained. :class:`Wall` is a thick segment
(a pymunk static segment of radius ``thickness / 2``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Union

import numpy as np

from ltl_envs.errors import ParameterError

__all__ = [
    "Circle",
    "Rect",
    "Polygon",
    "Shape",
    "Region",
    "Wall",
    "Obstacle",
    "segment_distance_many",
    "segment_segment_distance",
    "is_convex",
    "self_intersection",
    "MAX_POLYGON_VERTICES",
]

_ON_EDGE_TOL = 1e-9
#: number of sides used when a circle must be treated as a polygon (boundaries, shared edges)
CIRCLE_SIDES = 48


def segment_distance_many(points: np.ndarray, a, b) -> np.ndarray:
    """Distance from each of ``points`` (k, 2) to the segment ``a``–``b``."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    ax, ay = float(a[0]), float(a[1])
    dx, dy = float(b[0]) - ax, float(b[1]) - ay
    px, py = p[:, 0] - ax, p[:, 1] - ay
    den = dx * dx + dy * dy
    if den == 0.0:
        return np.hypot(px, py)
    t = np.clip((px * dx + py * dy) / den, 0.0, 1.0)
    return np.hypot(px - t * dx, py - t * dy)


def _point_segment_distance(px: float, py: float, a, b) -> float:
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    den = dx * dx + dy * dy
    t = 0.0 if den == 0.0 else max(0.0, min(1.0, ((px - ax) * dx + (py - ay) * dy) / den))
    return math.hypot(px - ax - t * dx, py - ay - t * dy)


def _cross(o, a, b) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _segments_intersect(p1, p2, q1, q2) -> bool:
    d1, d2 = _cross(q1, q2, p1), _cross(q1, q2, p2)
    d3, d4 = _cross(p1, p2, q1), _cross(p1, p2, q2)
    if ((d1 > 0) != (d2 > 0)) and ((d3 > 0) != (d4 > 0)) and d1 != 0 and d2 != 0 and d3 != 0 and d4 != 0:
        return True
    eps = 1e-12
    return (
        (abs(d1) <= eps and _point_segment_distance(p1[0], p1[1], q1, q2) <= 1e-9)
        or (abs(d2) <= eps and _point_segment_distance(p2[0], p2[1], q1, q2) <= 1e-9)
        or (abs(d3) <= eps and _point_segment_distance(q1[0], q1[1], p1, p2) <= 1e-9)
        or (abs(d4) <= eps and _point_segment_distance(q2[0], q2[1], p1, p2) <= 1e-9)
    )


def segment_segment_distance(p1, p2, q1, q2) -> float:
    """Minimum distance between the segments ``p1``–``p2`` and ``q1``–``q2`` (0 if they cross)."""
    if _segments_intersect(p1, p2, q1, q2):
        return 0.0
    return min(
        _point_segment_distance(p1[0], p1[1], q1, q2),
        _point_segment_distance(p2[0], p2[1], q1, q2),
        _point_segment_distance(q1[0], q1[1], p1, p2),
        _point_segment_distance(q2[0], q2[1], p1, p2),
    )


def is_convex(points) -> bool:
    """Whether the polygon with vertices ``points`` (either orientation) is convex."""
    a = np.asarray(points, dtype=float).reshape(-1, 2)
    b, c = np.roll(a, -1, axis=0), np.roll(a, -2, axis=0)
    cr = (b[:, 0] - a[:, 0]) * (c[:, 1] - b[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - b[:, 0])
    cr = cr[np.abs(cr) > 1e-12]
    return bool((cr > 0).all() or (cr < 0).all())


def _pt(value) -> tuple[float, float]:
    x, y = value
    return (float(x), float(y))


@dataclass(frozen=True)
class Circle:
    """A closed disk with ``center`` (x, y) and ``radius`` > 0."""

    center: tuple[float, float]
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _pt(self.center))
        object.__setattr__(self, "radius", float(self.radius))
        if not self.radius > 0:
            raise ParameterError(f"circle radius must be positive, got {self.radius}")

    def contains(self, x: float, y: float) -> bool:
        dx = x - self.center[0]
        dy = y - self.center[1]
        return dx * dx + dy * dy <= self.radius * self.radius

    def contains_many(self, points: np.ndarray) -> np.ndarray:
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        d = p - np.asarray(self.center)
        return np.einsum("ij,ij->i", d, d) <= self.radius * self.radius

    def distance_many(self, points: np.ndarray) -> np.ndarray:
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        return np.maximum(np.hypot(p[:, 0] - self.center[0], p[:, 1] - self.center[1]) - self.radius, 0.0)

    def segment_distance(self, a, b) -> float:
        """Distance from the segment ``a``–``b`` to the disk (0 if it enters it)."""
        return max(0.0, _point_segment_distance(self.center[0], self.center[1], a, b) - self.radius)

    @property
    def centroid(self) -> tuple[float, float]:
        return self.center

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        (cx, cy), r = self.center, self.radius
        return (cx - r, cy - r, cx + r, cy + r)

    @property
    def area(self) -> float:
        return math.pi * self.radius * self.radius

    def vertices(self, sides: int = CIRCLE_SIDES) -> tuple[tuple[float, float], ...]:
        """Counter-clockwise vertices of the inscribed regular polygon."""
        (cx, cy), r = self.center, self.radius
        return tuple(
            (cx + r * math.cos(2 * math.pi * k / sides), cy + r * math.sin(2 * math.pi * k / sides))
            for k in range(sides)
        )

    def edges(self) -> list[tuple[tuple[float, float], tuple[float, float]]]:
        v = self.vertices()
        return [(v[k], v[(k + 1) % len(v)]) for k in range(len(v))]


@dataclass(frozen=True)
class Rect:
    """A closed axis-aligned rectangle ``[xmin, xmax] × [ymin, ymax]``."""

    xmin: float
    ymin: float
    xmax: float
    ymax: float

    def __post_init__(self) -> None:
        for f in ("xmin", "ymin", "xmax", "ymax"):
            object.__setattr__(self, f, float(getattr(self, f)))
        if not (self.xmax > self.xmin and self.ymax > self.ymin):
            raise ParameterError(
                f"rectangle needs xmin < xmax and ymin < ymax, got "
                f"({self.xmin}, {self.ymin}, {self.xmax}, {self.ymax})"
            )

    def contains(self, x: float, y: float) -> bool:
        return self.xmin <= x <= self.xmax and self.ymin <= y <= self.ymax

    def contains_many(self, points: np.ndarray) -> np.ndarray:
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        x, y = p[:, 0], p[:, 1]
        return (x >= self.xmin) & (x <= self.xmax) & (y >= self.ymin) & (y <= self.ymax)

    def distance_many(self, points: np.ndarray) -> np.ndarray:
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        dx = np.maximum(np.maximum(self.xmin - p[:, 0], p[:, 0] - self.xmax), 0.0)
        dy = np.maximum(np.maximum(self.ymin - p[:, 1], p[:, 1] - self.ymax), 0.0)
        return np.hypot(dx, dy)

    def segment_distance(self, a, b) -> float:
        if self.contains(*a) or self.contains(*b):
            return 0.0
        return min(segment_segment_distance(a, b, e0, e1) for e0, e1 in self.edges())

    @property
    def centroid(self) -> tuple[float, float]:
        return ((self.xmin + self.xmax) / 2, (self.ymin + self.ymax) / 2)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        return (self.xmin, self.ymin, self.xmax, self.ymax)

    @property
    def area(self) -> float:
        return (self.xmax - self.xmin) * (self.ymax - self.ymin)

    def vertices(self) -> tuple[tuple[float, float], ...]:
        return ((self.xmin, self.ymin), (self.xmax, self.ymin), (self.xmax, self.ymax), (self.xmin, self.ymax))

    def edges(self) -> list[tuple[tuple[float, float], tuple[float, float]]]:
        v = self.vertices()
        return [(v[k], v[(k + 1) % 4]) for k in range(4)]


#: the most vertices a polygon may have (a 100k-vertex polygon loads in well under a second)
MAX_POLYGON_VERTICES = 100_000
#: candidate edge pairs the simple-polygon check may examine before giving up
_MAX_EDGE_PAIRS = 20_000_000


def _seg_dist_edges(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(k,) distance from each point of ``p`` (k, 2) to the nearest of the segments a[i]–b[i]."""
    d = b - a
    den = np.einsum("ij,ij->i", d, d)
    den = np.where(den == 0.0, 1.0, den)
    out = np.empty(len(p))
    step = max(1, 1_000_000 // max(1, len(a)))  # bound the (points × edges) temporaries
    for s in range(0, len(p), step):
        q = p[s:s + step, None, :] - a[None, :, :]
        t = np.clip(np.einsum("kij,ij->ki", q, d) / den, 0.0, 1.0)
        r = q - t[..., None] * d[None, :, :]
        out[s:s + step] = np.sqrt(np.einsum("kij,kij->ki", r, r).min(axis=1))
    return out


def _orient(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (a[:, 0] - o[:, 0]) * (b[:, 1] - o[:, 1]) - (a[:, 1] - o[:, 1]) * (b[:, 0] - o[:, 0])


def self_intersection(points) -> tuple[int, int] | None:
    """Two edges ``(i, j)`` of the closed polygon ``points`` that cross or touch, or None if simple.

    Edge i runs from vertex i to vertex i+1. Adjacent edges may only share their common vertex
    (not fold back along each other). Sweep and prune over the edges' x-extents, vectorised: about
    linear for ordinary polygons; raises :class:`~ltl_envs.errors.ParameterError` (a ValueError)
    past a bounded number of candidate pairs.
    """
    a = np.asarray(points, dtype=float)
    n = len(a)
    b = np.roll(a, -1, axis=0)
    # adjacent edges i, i+1 meet at b[i]: a fold-back is collinear with opposite directions
    nxt = np.roll(b, -1, axis=0)
    fold = (_orient(a, b, nxt) == 0.0) & (np.einsum("ij,ij->i", b - a, nxt - b) < 0.0)
    if n > 3 and fold.any():
        i = int(np.flatnonzero(fold)[0])
        return i, (i + 1) % n
    xlo, xhi = np.minimum(a[:, 0], b[:, 0]), np.maximum(a[:, 0], b[:, 0])
    ylo, yhi = np.minimum(a[:, 1], b[:, 1]), np.maximum(a[:, 1], b[:, 1])
    order = np.argsort(xlo, kind="stable")
    xs = xlo[order]
    end = np.searchsorted(xs, xhi[order], side="right")
    counts = np.maximum(end - np.arange(n) - 1, 0)
    total = int(counts.sum())
    if total > _MAX_EDGE_PAIRS:
        raise ParameterError(f"polygon with {n} vertices is too intricate to check for self-intersection "
                         f"({total} overlapping edge pairs, limit {_MAX_EDGE_PAIRS}); simplify it")
    return _first_crossing(a, b, order, counts, ylo, yhi)


def _first_crossing(a, b, order, counts, ylo, yhi, chunk: int = 2_000_000):
    """The candidate pairs of :func:`self_intersection`, tested in chunks of at most ``chunk``."""
    n = len(a)
    cum = np.cumsum(counts)
    s = 0
    while s < n:
        e = int(np.searchsorted(cum, cum[s] - counts[s] + chunk, side="right"))
        e = min(max(e, s + 1), n)
        c = counts[s:e]
        m = int(c.sum())
        if m:
            ii = np.repeat(np.arange(s, e), c)
            jj = ii + 1 + (np.arange(m) - np.repeat(np.cumsum(c) - c, c))
            ei, ej = order[ii], order[jj]
            gap = np.abs(ei - ej)
            keep = (gap != 1) & (gap != n - 1) & (ylo[ei] <= yhi[ej]) & (ylo[ej] <= yhi[ei])
            ei, ej = ei[keep], ej[keep]
            if ei.size:
                p1, p2, q1, q2 = a[ei], b[ei], a[ej], b[ej]
                d1, d2 = _orient(q1, q2, p1), _orient(q1, q2, p2)
                d3, d4 = _orient(p1, p2, q1), _orient(p1, p2, q2)
                hit = np.flatnonzero((d1 * d2 <= 0.0) & (d3 * d4 <= 0.0))
                if hit.size:
                    i, j = sorted((int(ei[hit[0]]), int(ej[hit[0]])))
                    return i, j
        s = e
    return None


@dataclass(frozen=True)
class Polygon:
    """A closed simple polygon given by its vertices (either orientation, at least 3).

    Rejected with :class:`~ltl_envs.errors.ParameterError` (a ValueError): fewer than 3 or more
    than :data:`MAX_POLYGON_VERTICES` vertices, a vertex repeated consecutively (do not repeat the first point at the end), zero area, or edges
    that cross or touch (:func:`self_intersection`). Area, centroid and bounds are computed once.
    """

    points: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        if len(self.points) > MAX_POLYGON_VERTICES:
            raise ParameterError(f"a polygon may have at most {MAX_POLYGON_VERTICES} vertices, got "
                             f"{len(self.points)}; simplify it")
        pts = tuple(_pt(p) for p in self.points)
        if len(pts) < 3:
            raise ParameterError(f"a polygon needs at least 3 points, got {len(pts)}")
        object.__setattr__(self, "points", pts)
        # cached edge arrays (not fields: excluded from eq/hash)
        arr = np.asarray(pts, dtype=float)
        nxt = np.roll(arr, -1, axis=0)
        if not np.isfinite(arr).all():
            raise ParameterError("polygon vertices must be finite numbers")
        same = np.flatnonzero((arr == nxt).all(axis=1))
        if same.size:
            k = int(same[0])
            raise ParameterError(f"vertex {(k + 1) % len(pts)} repeats vertex {k} ({pts[k][0]:g}, {pts[k][1]:g}); "
                             "list each vertex once (the polygon closes itself)")
        cross = arr[:, 0] * nxt[:, 1] - nxt[:, 0] * arr[:, 1]
        area = 0.5 * float(cross.sum())
        if abs(area) <= 1e-12:
            raise ParameterError("polygon has zero area")
        bad = self_intersection(arr)
        if bad is not None:
            i, j = bad
            n = len(pts)
            raise ParameterError(f"polygon is not simple: edge {i} ({pts[i][0]:g}, {pts[i][1]:g})-"
                             f"({pts[(i + 1) % n][0]:g}, {pts[(i + 1) % n][1]:g}) and edge {j} "
                             f"({pts[j][0]:g}, {pts[j][1]:g})-({pts[(j + 1) % n][0]:g}, {pts[(j + 1) % n][1]:g}) "
                             "cross or touch; list the vertices in order around the boundary")
        cx = float(((arr[:, 0] + nxt[:, 0]) * cross).sum()) / (6 * area)
        cy = float(((arr[:, 1] + nxt[:, 1]) * cross).sum()) / (6 * area)
        object.__setattr__(self, "_arr", arr)
        object.__setattr__(self, "_arr_next", nxt)
        object.__setattr__(self, "_area", area)
        object.__setattr__(self, "_centroid", (cx, cy))
        lo, hi = arr.min(axis=0), arr.max(axis=0)
        object.__setattr__(self, "_bounds", (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])))

    @property
    def convex(self) -> bool:
        """Whether the polygon is convex (computed once)."""
        c = self.__dict__.get("_convex")
        if c is None:
            c = is_convex(self._arr)
            object.__setattr__(self, "_convex", c)
        return c

    def box_in_interior(self, x0: float, y0: float, x1: float, y1: float) -> bool:
        """Whether the box [x0, x1] × [y0, y1] lies in the interior of this *convex* polygon
        (False for a non-convex one: the exact test is not needed where this is used)."""
        if not self.convex:
            return False
        bx0, by0, bx1, by1 = self._bounds
        if not (bx0 < x0 and x1 < bx1 and by0 < y0 and y1 < by1):
            return False
        fan = self.__dict__.get("_fan")
        if fan is None:
            v = self._arr if self._area > 0 else self._arr[::-1]  # counter-clockwise
            e = np.roll(v, -1, axis=0) - v
            nrm = np.column_stack([-e[:, 1], e[:, 0]])  # inward normal of edge k: v[k] -> v[k+1]
            off = -np.einsum("ij,ij->i", nrm, v)
            rel = v[1:] - v[0]
            ang = np.arctan2(rel[0, 0] * rel[:, 1] - rel[0, 1] * rel[:, 0], rel @ rel[0])
            fan = (v[0], rel[0], np.maximum.accumulate(ang), nrm, off)
            object.__setattr__(self, "_fan", fan)
        v0, r0, ang, nrm, off = fan
        n = len(nrm)
        corners = np.array([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], dtype=float)
        d = corners - v0
        a = np.arctan2(r0[0] * d[:, 1] - r0[1] * d[:, 0], d @ r0)
        if not ((a > 0) & (a < ang[-1])).all():
            return False  # outside the fan of v0 (or on its boundary rays): not in the interior
        # fan sector k is the triangle v0, v[k+1], v[k+2]; test its outer edge k+1 and, against
        # rounding in the angle search, the edges on either side (all are left of an interior point)
        k = np.searchsorted(ang, a, side="right") - 1
        edges = np.clip(np.concatenate([k, k + 1, k + 2]), 1, n - 2)
        pts = np.concatenate([corners, corners, corners])
        return bool(((np.einsum("ij,ij->i", nrm[edges], pts) + off[edges]) > 1e-12).all())

    def _on_edge(self, x: float, y: float) -> bool:
        if len(self.points) > 32:
            return bool(self.edge_distance_many(np.array([[x, y]]))[0] <= _ON_EDGE_TOL)
        pts = self.points
        n = len(pts)
        return any(_point_segment_distance(x, y, pts[i], pts[(i + 1) % n]) <= _ON_EDGE_TOL for i in range(n))

    def contains(self, x: float, y: float) -> bool:
        # crossing number, with points on the boundary counted as inside
        pts = self.points
        inside = False
        j = pts[-1]
        for i in pts:
            if (i[1] > y) != (j[1] > y):
                xi = (j[0] - i[0]) * (y - i[1]) / (j[1] - i[1]) + i[0]
                if x < xi:
                    inside = not inside
            j = i
        return inside or self._on_edge(x, y)

    def contains_many(self, points: np.ndarray) -> np.ndarray:
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        x, y = p[:, 0:1], p[:, 1:2]
        a, b = self._arr, self._arr_next  # edges a -> b, but mirror the scalar loop (j -> i)
        ix, iy = b[:, 0][None, :], b[:, 1][None, :]
        jx, jy = a[:, 0][None, :], a[:, 1][None, :]
        straddle = (iy > y) != (jy > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xi = (jx - ix) * (y - iy) / (jy - iy) + ix
        crossings = np.count_nonzero(straddle & (x < xi), axis=1)
        inside = (crossings % 2) == 1
        return inside | (self.edge_distance_many(p) <= _ON_EDGE_TOL)

    def edge_distance_many(self, points: np.ndarray) -> np.ndarray:
        """Distance from each point to the polygon's boundary (its edges), inside or out."""
        return _seg_dist_edges(np.asarray(points, dtype=float).reshape(-1, 2), self._arr, self._arr_next)


    def distance_many(self, points: np.ndarray) -> np.ndarray:
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        d = self.edge_distance_many(p)
        return np.where(self.contains_many(p), 0.0, d)

    def segment_distance(self, a, b) -> float:
        if self.contains(*a) or self.contains(*b):
            return 0.0
        return min(segment_segment_distance(a, b, e0, e1) for e0, e1 in self.edges())

    @property
    def area(self) -> float:
        """Signed area (positive for counter-clockwise vertices)."""
        return self._area

    @property
    def centroid(self) -> tuple[float, float]:
        return self._centroid

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        return self._bounds

    def vertices(self) -> tuple[tuple[float, float], ...]:
        return self.points

    def edges(self) -> list[tuple[tuple[float, float], tuple[float, float]]]:
        pts = self.points
        return [(pts[k], pts[(k + 1) % len(pts)]) for k in range(len(pts))]


Shape = Union[Circle, Rect, Polygon]


@dataclass(frozen=True)
class Region:
    """A named region π_i of the workspace with its labels (thesis Def. 2.2).

    ``props`` always contains ``name`` itself; extra labels (e.g. ``"rball"``) are added to it.
    With ``name_is_prop=False`` the name only names the region and ``props`` are its labels alone
    (the zones of :func:`ltl_envs.scenarios.zones_scenario`: ``blue_0`` and ``blue_1`` are both
    labelled ``blue``, and the task alphabet is the colours).
    """

    name: str
    shape: Shape
    props: frozenset[str] = frozenset()
    name_is_prop: bool = True

    def __post_init__(self) -> None:
        own = {self.name} if self.name_is_prop else set()
        object.__setattr__(self, "props", frozenset(self.props) | own)


@dataclass(frozen=True)
class Wall:
    """A straight wall from ``a`` to ``b`` of the given ``thickness`` (a thick segment)."""

    a: tuple[float, float]
    b: tuple[float, float]
    thickness: float = 0.05

    def __post_init__(self) -> None:
        object.__setattr__(self, "a", _pt(self.a))
        object.__setattr__(self, "b", _pt(self.b))
        object.__setattr__(self, "thickness", float(self.thickness))
        if not self.thickness >= 0:
            raise ParameterError(f"wall thickness must be non-negative, got {self.thickness}")

    def distance_many(self, points: np.ndarray) -> np.ndarray:
        """Distance from ``points`` to the wall's surface (0 inside the wall)."""
        return np.maximum(segment_distance_many(points, self.a, self.b) - self.thickness / 2, 0.0)

    def segment_distance(self, a, b) -> float:
        return max(0.0, segment_segment_distance(a, b, self.a, self.b) - self.thickness / 2)


@dataclass(frozen=True)
class Obstacle:
    """A named solid obstacle; robots collide with it (a static pymunk shape)."""

    name: str
    shape: Shape
