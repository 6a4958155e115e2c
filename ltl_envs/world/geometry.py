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
    pts = points
    n = len(pts)
    signs = set()
    for k in range(n):
        a, b, c = pts[k], pts[(k + 1) % n], pts[(k + 2) % n]
        cr = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])
        if abs(cr) > 1e-12:
            signs.add(cr > 0)
    return len(signs) <= 1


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
            raise ValueError(f"circle radius must be positive, got {self.radius}")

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
            raise ValueError(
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


@dataclass(frozen=True)
class Polygon:
    """A closed simple polygon given by its vertices (either orientation, at least 3)."""

    points: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        pts = tuple(_pt(p) for p in self.points)
        if len(pts) < 3:
            raise ValueError(f"a polygon needs at least 3 points, got {len(pts)}")
        object.__setattr__(self, "points", pts)
        if abs(self.area) <= 1e-12:
            raise ValueError("polygon has zero area")
        # cached edge arrays for contains_many (not fields: excluded from eq/hash)
        arr = np.asarray(pts, dtype=float)
        object.__setattr__(self, "_arr", arr)
        object.__setattr__(self, "_arr_next", np.roll(arr, -1, axis=0))

    def _on_edge(self, x: float, y: float) -> bool:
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
        return inside | (self._edge_distance(p) <= _ON_EDGE_TOL)

    def _edge_distance(self, p: np.ndarray) -> np.ndarray:
        d = np.full(len(p), np.inf)
        for a, b in self.edges():
            d = np.minimum(d, segment_distance_many(p, a, b))
        return d

    def distance_many(self, points: np.ndarray) -> np.ndarray:
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        d = self._edge_distance(p)
        return np.where(self.contains_many(p), 0.0, d)

    def segment_distance(self, a, b) -> float:
        if self.contains(*a) or self.contains(*b):
            return 0.0
        return min(segment_segment_distance(a, b, e0, e1) for e0, e1 in self.edges())

    @property
    def area(self) -> float:
        """Signed area (positive for counter-clockwise vertices)."""
        pts = self.points
        n = len(pts)
        return 0.5 * sum(pts[i][0] * pts[(i + 1) % n][1] - pts[(i + 1) % n][0] * pts[i][1] for i in range(n))

    @property
    def centroid(self) -> tuple[float, float]:
        pts = self.points
        n = len(pts)
        a = self.area
        cx = cy = 0.0
        for i in range(n):
            x0, y0 = pts[i]
            x1, y1 = pts[(i + 1) % n]
            c = x0 * y1 - x1 * y0
            cx += (x0 + x1) * c
            cy += (y0 + y1) * c
        return (cx / (6 * a), cy / (6 * a))

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        xs = [p[0] for p in self.points]
        ys = [p[1] for p in self.points]
        return (min(xs), min(ys), max(xs), max(ys))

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
    """

    name: str
    shape: Shape
    props: frozenset[str] = frozenset()

    def __post_init__(self) -> None:
        object.__setattr__(self, "props", frozenset(self.props) | {self.name})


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
            raise ValueError(f"wall thickness must be non-negative, got {self.thickness}")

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
