"""The workspace: bounds, labelled regions, walls and obstacles; labelling and the region graph.

A :class:`Workspace` is the physical side of the thesis's finite transition system (Def. 2.2–2.3):
its regions π_1 … π_N carry atomic propositions, :meth:`Workspace.label_at` is the labelling
function L(x) of a continuous position, and :meth:`Workspace.region_graph` is the FTS graph
(region names as nodes, edges where a robot of a given radius can move directly between two
regions, weights = distances between region centers).

Two kinds of workspace are supported:

- ``partition=True``: the regions tile the bounds without overlapping (office, grids). Two regions
  are adjacent when they share a boundary piece with an *opening*: a part of it whose clearance
  from every wall, obstacle and the outer boundary is at least the robot radius.
- ``partition=False``: regions lie in free space (e.g. disks, thesis Sec. 3.4). Two regions are
  adjacent when the straight segment between their centers keeps the robot radius from walls and
  obstacles and does not touch a third region.
"""

from __future__ import annotations

import math
from collections import defaultdict
from typing import TYPE_CHECKING, Iterable, Sequence

import numpy as np

from ltl_envs.errors import ParameterError, UnknownNameError, WorkspaceError, did_you_mean
from ltl_envs.world.geometry import Circle, Obstacle, Polygon, Rect, Region, Shape, Wall, is_convex

if TYPE_CHECKING:
    import networkx as nx

__all__ = ["Workspace", "Opening", "nonnegative_number"]

_EMPTY: frozenset[str] = frozenset()
#: grid index resolution (cells per axis, at most) used by :meth:`Workspace.region_at`
_GRID_MAX = 64
#: spacing of the clearance samples along a shared boundary (workspace units)
_OPENING_STEP = 0.005
_BOUNDARY_SIDES = 64


def _workspace_error(message: str, field: str | None = None) -> WorkspaceError:
    err = WorkspaceError(message)
    err.field = field  # the loader maps this to a dotted scenario field
    return err


class Opening:
    """A passable piece of the boundary shared by two regions of a partition.

    ``a``–``b`` is the free part of the shared boundary (clearance ≥ robot radius),
    ``midpoint`` its middle and ``normal`` the unit normal pointing from region ``u`` into ``v``.
    """

    __slots__ = ("u", "v", "a", "b", "midpoint", "normal", "width")

    def __init__(self, u: int, v: int, a, b, normal) -> None:
        self.u, self.v = u, v
        self.a, self.b = (float(a[0]), float(a[1])), (float(b[0]), float(b[1]))
        self.midpoint = ((self.a[0] + self.b[0]) / 2, (self.a[1] + self.b[1]) / 2)
        self.normal = (float(normal[0]), float(normal[1]))
        self.width = math.dist(self.a, self.b)

    def reversed(self) -> "Opening":
        return Opening(self.v, self.u, self.a, self.b, (-self.normal[0], -self.normal[1]))

    def __repr__(self) -> str:
        return f"Opening(u={self.u}, v={self.v}, midpoint={self.midpoint}, width={self.width:.3f})"


class Workspace:
    """A bounded planar workspace with labelled regions (thesis Def. 2.2).

    Parameters
    ----------
    bounds : (xmin, ymin, xmax, ymax)
        The outer rectangle; unless ``boundary`` is given, its edges are walls.
    regions : sequence of Region
        Named regions; their ``props`` always include their own name.
    walls, obstacles : sequences of Wall / Obstacle
        Static geometry robots collide with.
    partition : bool
        Whether the regions must tile ``bounds`` without overlap (see module docstring).
    boundary : Circle or Polygon, optional
        A non-rectangular outer boundary inside ``bounds`` (e.g. a disk workspace); its edges
        become walls of thickness ``boundary_thickness``.
    extra_props : iterable of str
        Declared propositions that label no region (e.g. a task asks for ``basket`` but the
        workspace has none: the task is infeasible, not malformed).

    Raises
    ------
    WorkspaceError
        Duplicate region names, a region outside the bounds, overlapping regions or uncovered
        space in a partition. The error's ``field`` attribute names the offending entry,
        e.g. ``"regions[3]"``.

    Examples
    --------
    Two rooms with a 1 m door in the wall between them:

    >>> from ltl_envs.world import Rect, Region, Wall, Workspace
    >>> ws = Workspace((0, 0, 4, 2), [Region("a", Rect(0, 0, 2, 2)), Region("b", Rect(2, 0, 4, 2), {"goal"})],
    ...                [Wall((2, 0), (2, 0.5)), Wall((2, 1.5), (2, 2))], partition=True)
    >>> ws.propositions
    ('a', 'b', 'goal')
    >>> sorted(ws.label_at(3.0, 1.0)), ws.label_at(5.0, 1.0)
    (['b', 'goal'], frozenset())
    >>> g = ws.region_graph(robot_radius=0.2)
    >>> sorted(g.edges(data="weight"))
    [('a', 'a', 0.0), ('a', 'b', 2.0), ('b', 'a', 2.0), ('b', 'b', 0.0)]
    >>> Workspace((0, 0, 4, 2), ws.regions, [Wall((2, 0), (2, 2))], partition=True).region_graph().has_edge("a", "b")
    False
    """

    def __init__(
        self,
        bounds: Sequence[float],
        regions: Sequence[Region],
        walls: Sequence[Wall] = (),
        obstacles: Sequence[Obstacle] = (),
        partition: bool = False,
        *,
        boundary: Circle | Polygon | None = None,
        boundary_thickness: float = 0.05,
        extra_props: Iterable[str] = (),
    ) -> None:
        if len(bounds) != 4:
            raise _workspace_error(f"bounds must be (xmin, ymin, xmax, ymax), got {tuple(bounds)}", "bounds")
        xmin, ymin, xmax, ymax = (float(v) for v in bounds)
        if not (xmax > xmin and ymax > ymin):
            raise _workspace_error(f"bounds need xmin < xmax and ymin < ymax, got {tuple(bounds)}", "bounds")
        self.bounds = (xmin, ymin, xmax, ymax)
        self.regions: tuple[Region, ...] = tuple(regions)
        self.walls: tuple[Wall, ...] = tuple(walls)
        self.obstacles: tuple[Obstacle, ...] = tuple(obstacles)
        self.partition = bool(partition)
        self.boundary = boundary
        self.extra_props: frozenset[str] = frozenset(extra_props)
        self._validate()

        if boundary is None:
            corners = [(xmin, ymin), (xmax, ymin), (xmax, ymax), (xmin, ymax)]
        elif isinstance(boundary, Circle):
            corners = list(boundary.vertices(_BOUNDARY_SIDES))
        else:
            corners = list(boundary.points)
        self.boundary_walls: tuple[Wall, ...] = tuple(
            Wall(corners[k], corners[(k + 1) % len(corners)], boundary_thickness) for k in range(len(corners))
        )

        self.region_names: tuple[str, ...] = tuple(r.name for r in self.regions)
        self._index = {name: i for i, name in enumerate(self.region_names)}
        self.centers: tuple[tuple[float, float], ...] = tuple(r.shape.centroid for r in self.regions)
        props: set[str] = set(self.extra_props)
        for r in self.regions:
            props |= r.props
        self.propositions: tuple[str, ...] = tuple(sorted(props))
        # labels[-1] is the empty label, so labels[region_at(x, y)] works for free space too
        self._labels: list[frozenset[str]] = [r.props for r in self.regions] + [_EMPTY]
        self._contains = [r.shape.contains for r in self.regions]
        self._build_grid()
        self._shared: list[tuple[int, int, tuple, tuple]] | None = None
        self._openings: dict[float, dict[tuple[int, int], Opening]] = {}

    # ------------------------------------------------------------------ validation
    def _validate(self) -> None:
        xmin, ymin, xmax, ymax = self.bounds
        tol = 1e-9
        seen: dict[str, int] = {}
        for i, r in enumerate(self.regions):
            if r.name in seen:
                raise _workspace_error(
                    f"region name {r.name!r} is used twice (regions[{seen[r.name]}] and regions[{i}])",
                    f"regions[{i}].name",
                )
            seen[r.name] = i
            bx0, by0, bx1, by1 = r.shape.bounds
            if bx0 < xmin - tol or by0 < ymin - tol or bx1 > xmax + tol or by1 > ymax + tol:
                raise _workspace_error(
                    f"region {r.name!r} with bounds ({bx0:g}, {by0:g}, {bx1:g}, {by1:g}) "
                    f"extends outside the workspace bounds ({xmin:g}, {ymin:g}, {xmax:g}, {ymax:g})",
                    f"regions[{i}]",
                )
        for i, o in enumerate(self.obstacles):
            bx0, by0, bx1, by1 = o.shape.bounds
            if bx0 < xmin - tol or by0 < ymin - tol or bx1 > xmax + tol or by1 > ymax + tol:
                raise _workspace_error(
                    f"obstacle {o.name!r} extends outside the workspace bounds", f"obstacles[{i}]"
                )
        for i, w in enumerate(self.walls):
            for p in (w.a, w.b):
                if not (xmin - tol <= p[0] <= xmax + tol and ymin - tol <= p[1] <= ymax + tol):
                    raise _workspace_error(
                        f"wall end point {list(p)} lies outside the workspace bounds", f"walls[{i}]"
                    )
        if self.boundary is not None:
            bx0, by0, bx1, by1 = self.boundary.bounds
            if bx0 < xmin - tol or by0 < ymin - tol or bx1 > xmax + tol or by1 > ymax + tol:
                raise _workspace_error("the boundary extends outside the workspace bounds", "boundary")
        if self.partition and self.regions:
            self._validate_partition()

    def _validate_partition(self) -> None:
        """Every point of the bounds must lie in exactly one region (up to shared boundaries).

        Rectangles are checked exactly (sweep over x for overlaps, then total area); other
        shapes by sampling the bounds on an offset grid.
        """
        xmin, ymin, xmax, ymax = self.bounds
        if self.boundary is None and all(isinstance(r.shape, Rect) for r in self.regions):
            self._validate_rect_partition()
            return
        n = 200
        # offsets by irrational fractions keep samples off axis-aligned region boundaries
        xs = xmin + (np.arange(n) + 0.5 + 0.1180339887) / (n + 0.25) * (xmax - xmin)
        ys = ymin + (np.arange(n) + 0.5 + 0.0527864045) / (n + 0.25) * (ymax - ymin)
        gx, gy = np.meshgrid(xs, ys)
        pts = np.column_stack([gx.ravel(), gy.ravel()])
        if self.boundary is not None:
            pts = pts[self.boundary.contains_many(pts)]
        inside = np.stack([r.shape.contains_many(pts) for r in self.regions])
        count = inside.sum(axis=0)
        if (count > 1).any():
            k = int(np.argmax(count > 1))
            i, j = (int(v) for v in np.flatnonzero(inside[:, k])[:2])
            x, y = pts[k]
            raise _workspace_error(
                f"region {self.regions[j].name!r} overlaps region {self.regions[i].name!r} "
                f"near ({x:.3g}, {y:.3g}); the regions of a partition must not overlap",
                f"regions[{j}]",
            )
        if (count == 0).any():
            k = int(np.argmax(count == 0))
            x, y = pts[k]
            raise _workspace_error(
                f"point ({x:.3g}, {y:.3g}) lies in no region; the regions of a partition must "
                f"cover the workspace bounds (or set partition = false)",
                "regions",
            )

    def _validate_rect_partition(self) -> None:
        eps = 1e-9
        order = sorted(range(len(self.regions)), key=lambda k: self.regions[k].shape.xmin)
        active: list[int] = []
        for k in order:
            a = self.regions[k].shape
            active = [m for m in active if self.regions[m].shape.xmax > a.xmin + eps]
            for m in active:
                b = self.regions[m].shape
                if min(a.ymax, b.ymax) - max(a.ymin, b.ymin) > eps and min(a.xmax, b.xmax) - a.xmin > eps:
                    i, j = min(k, m), max(k, m)
                    x = (max(a.xmin, b.xmin) + min(a.xmax, b.xmax)) / 2
                    y = (max(a.ymin, b.ymin) + min(a.ymax, b.ymax)) / 2
                    raise _workspace_error(
                        f"region {self.regions[j].name!r} overlaps region {self.regions[i].name!r} "
                        f"near ({x:.3g}, {y:.3g}); the regions of a partition must not overlap",
                        f"regions[{j}]",
                    )
            active.append(k)
        xmin, ymin, xmax, ymax = self.bounds
        total = (xmax - xmin) * (ymax - ymin)
        covered = sum(r.shape.area for r in self.regions)
        if covered < total * (1 - 1e-9):
            # find an uncovered point to name in the message
            xs = xmin + (np.arange(200) + 0.5 + 0.118) / 200.25 * (xmax - xmin)
            ys = ymin + (np.arange(200) + 0.5 + 0.053) / 200.25 * (ymax - ymin)
            gx, gy = np.meshgrid(xs, ys)
            pts = np.column_stack([gx.ravel(), gy.ravel()])
            hit = np.zeros(len(pts), bool)
            for r in self.regions:
                hit |= r.shape.contains_many(pts)
            x, y = pts[int(np.argmin(hit))] if not hit.all() else (xmin, ymin)
            raise _workspace_error(
                f"point ({x:.3g}, {y:.3g}) lies in no region; the regions of a partition must cover the "
                f"workspace bounds (they cover an area of {covered:g} of {total:g}; or set partition = false)",
                "regions",
            )

    # ------------------------------------------------------------------ labelling
    def _build_grid(self) -> None:
        xmin, ymin, xmax, ymax = self.bounds
        w, h = xmax - xmin, ymax - ymin
        cell = max(w, h) / _GRID_MAX
        nx, ny = max(1, math.ceil(w / cell)), max(1, math.ceil(h / cell))
        cw, ch = w / nx, h / ny
        # bucket regions by the cells their bounding boxes touch (closed boxes, closed cells)
        buckets: list[list[int]] = [[] for _ in range(nx * ny)]
        for k, r in enumerate(self.regions):
            bx0, by0, bx1, by1 = r.shape.bounds
            i0 = max(0, min(nx - 1, math.floor((bx0 - xmin) / cw) - 1))
            i1 = max(0, min(nx - 1, math.floor((bx1 - xmin) / cw) + 1))
            j0 = max(0, min(ny - 1, math.floor((by0 - ymin) / ch) - 1))
            j1 = max(0, min(ny - 1, math.floor((by1 - ymin) / ch) + 1))
            for iy in range(j0, j1 + 1):
                y0, y1 = ymin + iy * ch, ymin + (iy + 1) * ch
                if by0 > y1 or by1 < y0:
                    continue
                for ix in range(i0, i1 + 1):
                    x0, x1 = xmin + ix * cw, xmin + (ix + 1) * cw
                    if bx0 <= x1 and bx1 >= x0:
                        buckets[iy * nx + ix].append(k)
        grid: list[int | tuple[int, ...]] = []
        for c, cand in enumerate(buckets):
            iy, ix = divmod(c, nx)
            x0, y0 = xmin + ix * cw, ymin + iy * ch
            if not cand:
                grid.append(-1)
            elif len(cand) == 1 and _strictly_inside(self.regions[cand[0]].shape, x0, y0, x0 + cw, y0 + ch):
                grid.append(cand[0])
            else:
                grid.append(tuple(cand))
        self._grid = grid
        self._gx0, self._gy0 = xmin, ymin
        self._gsx, self._gsy = nx / w, ny / h
        self._gnx, self._gny = nx, ny

    def region_at(self, x: float, y: float) -> int:
        """Index of the first region containing (x, y), or -1 in free space. Pure Python, O(1)."""
        fx = (x - self._gx0) * self._gsx
        fy = (y - self._gy0) * self._gsy
        if fx >= 0.0 and fy >= 0.0:
            ix = int(fx)
            iy = int(fy)
            if ix < self._gnx and iy < self._gny:
                cell = self._grid[iy * self._gnx + ix]
                if cell.__class__ is int:
                    return cell
                for k in cell:
                    if self._contains[k](x, y):
                        return k
                return -1
        for k, contains in enumerate(self._contains):
            if contains(x, y):
                return k
        return -1

    def label_at(self, x: float, y: float) -> frozenset[str]:
        """The label L(x, y): the props of the region containing the point (empty in free space)."""
        return self._labels[self.region_at(x, y)]

    def regions_at_many(self, points: np.ndarray) -> np.ndarray:
        """Vectorised :meth:`region_at` over a ``(k, 2)`` array (brute force over regions)."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        out = np.full(len(p), -1, dtype=np.int64)
        for k in range(len(self.regions) - 1, -1, -1):
            out[self.regions[k].shape.contains_many(p)] = k
        return out

    def region_index(self, name: str) -> int:
        """Index of the region called ``name``; UnknownNameError (a KeyError) with a suggestion otherwise."""
        try:
            return self._index[name]
        except KeyError:
            raise UnknownNameError(f"no region named {name!r}{did_you_mean(name, self.region_names)}") from None

    def center(self, name_or_index: str | int) -> tuple[float, float]:
        i = name_or_index if isinstance(name_or_index, int) else self.region_index(name_or_index)
        return self.centers[i]

    # ------------------------------------------------------------------ clearance
    @property
    def all_walls(self) -> tuple[Wall, ...]:
        """Interior walls followed by the boundary walls."""
        return self.walls + self.boundary_walls

    def clearance_many(self, points: np.ndarray) -> np.ndarray:
        """Distance from each point to the nearest wall, boundary or obstacle surface."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        d = np.full(len(p), np.inf)
        for w in self.all_walls:
            d = np.minimum(d, w.distance_many(p))
        for o in self.obstacles:
            d = np.minimum(d, o.shape.distance_many(p))
        return d

    def clearance(self, x: float, y: float) -> float:
        return float(self.clearance_many(np.array([[x, y]]))[0])

    def inside(self, x: float, y: float) -> bool:
        """Whether (x, y) lies within the bounds (and the boundary shape, if any)."""
        xmin, ymin, xmax, ymax = self.bounds
        if not (xmin <= x <= xmax and ymin <= y <= ymax):
            return False
        return self.boundary is None or self.boundary.contains(x, y)

    def obstacle_at(self, x: float, y: float, radius: float = 0.0) -> int:
        """Index of the first obstacle within ``radius`` of (x, y), or -1."""
        p = np.array([[x, y]])
        for k, o in enumerate(self.obstacles):
            if o.shape.distance_many(p)[0] <= radius:
                return k
        return -1

    # ------------------------------------------------------------------ region graph
    def _shared_boundaries(self) -> list[tuple[int, int, tuple, tuple]]:
        """Collinear overlapping edge pieces of pairs of regions (bucketed by supporting line)."""
        if self._shared is not None:
            return self._shared
        buckets: dict[tuple[int, int], list] = defaultdict(list)
        for k, r in enumerate(self.regions):
            for a, b in r.shape.edges():
                dx, dy = b[0] - a[0], b[1] - a[1]
                length = math.hypot(dx, dy)
                if length <= 1e-12:
                    continue
                ux, uy = dx / length, dy / length
                if ux < -1e-12 or (abs(ux) <= 1e-12 and uy < 0):
                    ux, uy = -ux, -uy
                offset = -uy * a[0] + ux * a[1]
                key = (round(math.atan2(uy, ux) * 1e6), round(offset * 1e6))
                ta, tb = ux * a[0] + uy * a[1], ux * b[0] + uy * b[1]
                buckets[key].append((min(ta, tb), max(ta, tb), k, (ux, uy), offset))
        pieces = []
        for items in buckets.values():
            items.sort()
            for i, (t0, t1, k, u, off) in enumerate(items):
                for s0, s1, m, _, _ in items[i + 1:]:
                    if s0 >= t1 - 1e-9:
                        break
                    if m == k:
                        continue
                    lo, hi = max(t0, s0), min(t1, s1)
                    if hi - lo > 1e-9:
                        # point on the line at parameter t: t*u + off*n, with n = (-uy, ux)
                        n = (-u[1], u[0])
                        pa = (lo * u[0] + off * n[0], lo * u[1] + off * n[1])
                        pb = (hi * u[0] + off * n[0], hi * u[1] + off * n[1])
                        pieces.append((min(k, m), max(k, m), pa, pb))
        self._shared = pieces
        return pieces

    def openings(self, robot_radius: float = 0.0) -> dict[tuple[int, int], Opening]:
        """The widest opening for each ordered pair of adjacent regions of a partition."""
        r = float(robot_radius)
        if r in self._openings:
            return self._openings[r]
        result: dict[tuple[int, int], Opening] = {}
        walls, obstacles = self.all_walls, self.obstacles
        for i, j, pa, pb in self._shared_boundaries():
            length = math.dist(pa, pb)
            # only geometry within the robot radius of this piece can block it
            near_w = [w for w in walls if w.segment_distance(pa, pb) <= r + 1e-9]
            near_o = [o for o in obstacles if o.shape.segment_distance(pa, pb) <= r + 1e-9]
            if not near_w and not near_o:
                a, b = pa, pb
            else:
                n = max(3, math.ceil(length / _OPENING_STEP) + 1)
                t = np.linspace(0.0, 1.0, n)
                pts = np.column_stack([pa[0] + t * (pb[0] - pa[0]), pa[1] + t * (pb[1] - pa[1])])
                clear = np.full(n, np.inf)
                for w in near_w:
                    clear = np.minimum(clear, w.distance_many(pts))
                for o in near_o:
                    clear = np.minimum(clear, o.shape.distance_many(pts))
                free = clear > r + 1e-9
                if not free.any():
                    continue
                # longest run of consecutive free samples
                edges = np.diff(np.concatenate([[0], free.astype(np.int8), [0]]))
                starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
                k = int(np.argmax(ends - starts))
                a, b = tuple(pts[starts[k]]), tuple(pts[ends[k]])
            width = math.dist(a, b)
            dx, dy = pb[0] - pa[0], pb[1] - pa[1]
            normal = (-dy / length, dx / length)
            mid = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
            eps = 1e-4
            probe_j = self.regions[j].shape.contains(mid[0] + eps * normal[0], mid[1] + eps * normal[1])
            probe_i = self.regions[i].shape.contains(mid[0] - eps * normal[0], mid[1] - eps * normal[1])
            if not (probe_i and probe_j):
                ci, cj = self.centers[i], self.centers[j]
                if (cj[0] - ci[0]) * normal[0] + (cj[1] - ci[1]) * normal[1] < 0:
                    normal = (-normal[0], -normal[1])
            op = Opening(i, j, a, b, normal)
            if (i, j) not in result or width > result[(i, j)].width:
                result[(i, j)] = op
                result[(j, i)] = op.reversed()
        self._openings[r] = result
        return result

    def _free_space_pairs(self, robot_radius: float) -> list[tuple[int, int]]:
        """Pairs i < j whose centres' segment keeps ``robot_radius`` from every wall and obstacle and
        touches no third region (the non-partition adjacency of the module docstring).

        Not all pairs checked exactly: from each centre c_i, every convex region k ≠ i *occludes* the
        directions of its angular interval beyond its farthest point d_max(k) — a segment from c_i in
        such a direction that is longer than d_max(k) enters k, so it is no edge. One vectorised pass
        per centre (angles binned, :data:`_ANGLE_BINS`) gives the nearest full occlusion of every
        direction; only the unoccluded candidates are checked exactly, against the walls, obstacles
        and regions that a uniform grid finds in the cells their segment crosses.
        """
        n = len(self.regions)
        if n < 2:
            return []
        r = float(robot_radius)
        grid = _Grid(self.bounds, n)
        # boxes: walls, then obstacles, then regions; items[m] is the index within its kind
        items: list[int] = []
        for k, w in enumerate(self.all_walls):
            pad = r + w.thickness / 2 + 1e-9
            grid.add_box(len(items), (min(w.a[0], w.b[0]) - pad, min(w.a[1], w.b[1]) - pad,
                                      max(w.a[0], w.b[0]) + pad, max(w.a[1], w.b[1]) + pad))
            items.append(k)
        n_walls = len(items)
        for k, o in enumerate(self.obstacles):
            x0, y0, x1, y1 = o.shape.bounds
            grid.add_box(len(items), (x0 - r - 1e-9, y0 - r - 1e-9, x1 + r + 1e-9, y1 + r + 1e-9))
            items.append(k)
        n_solid = len(items)
        for k, reg in enumerate(self.regions):
            x0, y0, x1, y1 = reg.shape.bounds
            grid.add_box(len(items), (x0 - 1e-9, y0 - 1e-9, x1 + 1e-9, y1 + 1e-9))
            items.append(k)
        walls, obstacles, regions, centers = self.all_walls, self.obstacles, self.regions, self.centers

        def clear(i: int, j: int) -> bool:
            a, b = centers[i], centers[j]
            for m in grid.along(a, b):
                idx = items[m]
                if m < n_walls:
                    if walls[idx].segment_distance(a, b) < r:
                        return False
                elif m < n_solid:
                    if obstacles[idx].shape.segment_distance(a, b) < r:
                        return False
                elif idx != i and idx != j and regions[idx].shape.segment_distance(a, b) <= 0.0:
                    return False
            return True

        occ = _Occluders(regions)
        c = np.asarray(centers, dtype=float)
        pairs: list[tuple[int, int]] = []
        for i in range(n):
            later = np.arange(i + 1, n)
            if not len(later):
                break
            nearest = occ.nearest_occlusion(c[i], skip=i)
            rel = c[later] - c[i]
            dist = np.hypot(rel[:, 0], rel[:, 1])
            bins = np.minimum(((np.arctan2(rel[:, 1], rel[:, 0]) + math.pi) / _BIN_WIDTH).astype(np.int64),
                              _ANGLE_BINS - 1)
            for j in later[nearest[bins] >= dist * (1.0 - 1e-12)].tolist():
                if clear(i, j):
                    pairs.append((i, j))
        return pairs

    def region_pairs(self, robot_radius: float = 0.0) -> list[tuple[int, int]]:
        """The adjacent regions ``(i, j)``, ``i < j``, sorted, for a robot of radius ``robot_radius``:
        the moves of :meth:`region_graph` (one edge each way, weighted by the distance between the
        centers), for planners that build the FTS as arrays without a graph."""
        robot_radius = nonnegative_number("region_pairs: robot_radius (m)", robot_radius)
        if self.partition:
            return sorted((i, j) for (i, j) in self.openings(robot_radius) if i < j)
        return sorted(self._free_space_pairs(robot_radius))

    def region_graph(self, robot_radius: float = 0.0, self_loop_weight: float = 0.0) -> nx.DiGraph:
        """The region graph (FTS) of the workspace for a robot of radius ``robot_radius`` (Def. 2.3).

        Returns a fresh ``networkx.DiGraph``: nodes are region names with attributes ``label``
        (frozenset of props) and ``center`` (x, y); edges go both ways between adjacent regions
        with ``weight`` = distance between centers; every node has a self-loop of weight
        ``self_loop_weight`` (staying put). ``G.graph["initial"]`` is not set.
        """
        import networkx as nx

        robot_radius = nonnegative_number("region_graph: robot_radius (m)", robot_radius)
        self_loop_weight = nonnegative_number("region_graph: self_loop_weight", self_loop_weight)
        g = nx.DiGraph()
        for r, c in zip(self.regions, self.centers):
            g.add_node(r.name, label=r.props, center=c)
        names = self.region_names
        for i, j in self.region_pairs(robot_radius):
            w = math.dist(self.centers[i], self.centers[j])
            g.add_edge(names[i], names[j], weight=w)
            g.add_edge(names[j], names[i], weight=w)
        for name in names:
            g.add_edge(name, name, weight=float(self_loop_weight))
        return g

    def __repr__(self) -> str:
        return (
            f"Workspace(bounds={self.bounds}, regions={len(self.regions)}, walls={len(self.walls)}, "
            f"obstacles={len(self.obstacles)}, partition={self.partition})"
        )


def nonnegative_number(name: str, value: object) -> float:
    """``value`` as a finite float >= 0 (numpy reals too, never a bool or a str), else ParameterError naming ``name``."""
    import numbers

    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} must be a finite number >= 0, got {type(value).__name__} {value!r:.60}")
    v = float(value)
    if not (math.isfinite(v) and v >= 0):
        raise ParameterError(f"{name} must be a finite number >= 0, got {value!r}")
    return v


def _strictly_inside(shape: Shape, x0: float, y0: float, x1: float, y1: float) -> bool:
    """Whether the closed cell [x0, x1] × [y0, y1] lies in the interior of ``shape``."""
    if isinstance(shape, Rect):
        return shape.xmin < x0 and x1 < shape.xmax and shape.ymin < y0 and y1 < shape.ymax
    corners = ((x0, y0), (x1, y0), (x1, y1), (x0, y1))
    if isinstance(shape, Circle):
        (cx, cy), r2 = shape.center, shape.radius * shape.radius
        return all((x - cx) ** 2 + (y - cy) ** 2 < r2 for x, y in corners)
    if isinstance(shape, Polygon):
        return shape.box_in_interior(x0, y0, x1, y1)  # vectorised; False unless convex
    return False



# ---------------------------------------------------------------- spatial index of the region graph
#: angular resolution of the occlusion test of :meth:`Workspace._free_space_pairs`
_ANGLE_BINS = 1024
_BIN_WIDTH = 2.0 * math.pi / _ANGLE_BINS
#: angular margin (rad) kept inside an occluder's interval against rounding
_ANGLE_MARGIN = 1e-6
#: polygons with more vertices do not occlude (keeps the vectorised pass small)
_MAX_OCCLUDER_VERTICES = 64


class _Occluders:
    """The convex regions as occluders: circles by centre and radius, convex polygons (at most
    :data:`_MAX_OCCLUDER_VERTICES` vertices) by their vertices; other regions never occlude."""

    def __init__(self, regions: Sequence[Region]) -> None:
        circles, polys = [], []
        for k, reg in enumerate(regions):
            sh = reg.shape
            if isinstance(sh, Circle):
                circles.append((k, sh.center[0], sh.center[1], sh.radius))
            elif isinstance(sh, Rect) or (isinstance(sh, Polygon) and is_convex(sh.points)
                                          and len(sh.points) <= _MAX_OCCLUDER_VERTICES):
                polys.append((k, tuple(sh.vertices()), sh.centroid))
        self.shapes = [reg.shape for reg in regions]
        self.circle_index = np.array([t[0] for t in circles], dtype=np.int64)
        self.circles = np.array([t[1:] for t in circles], dtype=float).reshape(-1, 3)
        self.poly_index = np.array([t[0] for t in polys], dtype=np.int64)
        m = max((len(t[1]) for t in polys), default=1)
        # pad each polygon by repeating its first vertex (does not change its angular interval)
        self.vertices = np.array([list(t[1]) + [t[1][0]] * (m - len(t[1])) for t in polys], dtype=float).reshape(-1, m, 2)
        self.poly_centroids = np.array([t[2] for t in polys], dtype=float).reshape(-1, 2)

    def nearest_occlusion(self, p: np.ndarray, skip: int) -> np.ndarray:
        """Per angle bin around ``p``, the least d_max(k) over occluders k ≠ ``skip`` whose angular
        interval (seen from ``p``) contains the whole bin; ``inf`` where none does."""
        out = np.full(_ANGLE_BINS, np.inf)
        index, lo, hi, far, full = [], [], [], [], []
        if len(self.circles):
            dx, dy, rad = self.circles[:, 0] - p[0], self.circles[:, 1] - p[1], self.circles[:, 2]
            d = np.hypot(dx, dy)
            outside = d > rad * (1.0 + 1e-9)  # near the rim (neither): no reliable interval, no occlusion
            mid = np.arctan2(dy, dx)
            half = np.arcsin(np.minimum(1.0, rad / np.where(d > 0, d, 1.0)))
            index.append(self.circle_index[outside])
            lo.append((mid - half)[outside])
            hi.append((mid + half)[outside])
            far.append((d + rad)[outside])
            full.extend(int(k) for k in self.circle_index[~outside] if self.shapes[k].contains(p[0], p[1]))
        if len(self.vertices):
            rel = self.vertices - p
            ang = np.arctan2(rel[..., 1], rel[..., 0])
            cen = self.poly_centroids - p
            mid = np.arctan2(cen[:, 1], cen[:, 0])
            dev = (ang - mid[:, None] + math.pi) % (2 * math.pi) - math.pi
            dlo, dhi = dev.min(axis=1), dev.max(axis=1)
            reliable = dhi - dlo < math.pi - 1e-6  # p is well outside: the interval is what the shape spans
            index.append(self.poly_index[reliable])
            lo.append((mid + dlo)[reliable])
            hi.append((mid + dhi)[reliable])
            far.append(np.hypot(rel[..., 0], rel[..., 1]).max(axis=1)[reliable])
            full.extend(int(k) for k in self.poly_index[~reliable] if self.shapes[k].contains(p[0], p[1]))
        for k in full:  # p inside region k: every segment from p touches k
            if k != skip:
                out = np.minimum(out, _farthest_point(self.shapes[k], p))
        if index:
            idx, lo_, hi_, far_ = (np.concatenate(v) for v in (index, lo, hi, far))
            keep = idx != skip
            first = np.ceil((lo_[keep] + _ANGLE_MARGIN + math.pi) / _BIN_WIDTH).astype(np.int64)
            last = np.floor((hi_[keep] - _ANGLE_MARGIN + math.pi) / _BIN_WIDTH).astype(np.int64) - 1
            count = np.maximum(last - first + 1, 0)
            total = int(count.sum())
            if total:
                start = np.repeat(first, count)
                offset = np.arange(total) - np.repeat(np.cumsum(count) - count, count)
                np.minimum.at(out, (start + offset) % _ANGLE_BINS, np.repeat(far_[keep], count))
        return out


def _farthest_point(shape: Shape, p) -> float:
    if isinstance(shape, Circle):
        return math.hypot(shape.center[0] - p[0], shape.center[1] - p[1]) + shape.radius
    return max(math.hypot(x - p[0], y - p[1]) for x, y in shape.vertices())


class _Grid:
    """A uniform grid over the bounds (about one cell per region) bucketing bounding boxes."""

    def __init__(self, bounds, n: int) -> None:
        xmin, ymin, xmax, ymax = bounds
        w, h = xmax - xmin, ymax - ymin
        side = math.sqrt(w * h / max(1, n))
        self.nx, self.ny = max(1, min(1024, math.ceil(w / side))), max(1, min(1024, math.ceil(h / side)))
        self.x0, self.y0 = xmin, ymin
        self.cw, self.ch = w / self.nx, h / self.ny
        self.boxes: dict[tuple[int, int], list[int]] = defaultdict(list)

    def cell_of(self, p) -> tuple[int, int]:
        ix = int((p[0] - self.x0) / self.cw)
        iy = int((p[1] - self.y0) / self.ch)
        return min(max(ix, 0), self.nx - 1), min(max(iy, 0), self.ny - 1)

    def add_box(self, k: int, box) -> None:
        ix0, iy0 = self.cell_of((box[0], box[1]))
        ix1, iy1 = self.cell_of((box[2], box[3]))
        for ix in range(ix0, ix1 + 1):
            for iy in range(iy0, iy1 + 1):
                self.boxes[(ix, iy)].append(k)

    def along(self, a, b) -> list[int]:
        """The boxes bucketed in the cells the segment a–b crosses (column by column, padded)."""
        pad = 1e-9
        (ax, ay), (bx, by) = (a, b) if a[0] <= b[0] else (b, a)
        ix0, _ = self.cell_of((ax - pad, ay))
        ix1, _ = self.cell_of((bx + pad, by))
        slope = (by - ay) / (bx - ax) if bx > ax else None
        found: dict[int, None] = {}
        boxes = self.boxes
        for ix in range(ix0, ix1 + 1):
            if slope is None:
                ylo, yhi = min(ay, by), max(ay, by)
            else:
                xa = max(ax, self.x0 + ix * self.cw)
                xb = min(bx, self.x0 + (ix + 1) * self.cw)
                ya, yb = ay + (xa - ax) * slope, ay + (xb - ax) * slope
                ylo, yhi = min(ya, yb), max(ya, yb)
            _, iy0 = self.cell_of((ax, ylo - pad))
            _, iy1 = self.cell_of((ax, yhi + pad))
            for iy in range(iy0, iy1 + 1):
                for m in boxes.get((ix, iy), ()):
                    found[m] = None
        return list(found)
