"""Low-level controllers that realise region-graph edges (thesis Sec. 2.4, eq. 2.12).

- :func:`navigate` — one control action toward a target: a saturated proportional controller for
  the single integrator; the turn-and-forward controller of eq. 2.12 for the unicycle.
- :func:`free_point` — the point of a region a controller aims at: its centre when a robot of the
  given radius stands there wholly inside the region and clear of walls and obstacles, else the
  such point nearest the centre (sampled once per region and radius, then cached). A region's
  centre may lie inside an obstacle (a pillar in a room): aiming at it drives into the obstacle.
- :func:`inner_path` — waypoints between two points of one region that keep the robot clear
  (straight when that is clear, else a shortest path on the region's sampled free grid).
- :func:`free_space_path` — waypoints from a point in free space into a region of a workspace whose
  regions lie in free space, entering no other region (a start outside every region, e.g. in Zones).
- :func:`waypoints_between` — the points that lead a robot from region u's free point through the
  opening into region v (the door midpoint, approached perpendicularly) and on to v's free
  point, so that following an edge of :meth:`Workspace.region_graph` does not hit walls.
- :func:`abstraction_problems` — the static soundness check (which regions have no free point,
  which doors cannot be reached from it), cheap enough for every scenario load.
- :class:`WaypointFollower` and :func:`drive_path` — follow a list of waypoints.
"""

from __future__ import annotations

import math
import weakref
from typing import Sequence

import numpy as np

from ltl_envs.errors import WorkspaceError
from ltl_envs.world.geometry import segment_distance_many
from ltl_envs.world.robot import RobotSpec
from ltl_envs.world.workspace import Workspace

__all__ = ["navigate", "free_point", "inner_path", "free_space_path", "segment_clear", "waypoints_between",
           "abstraction_problems", "WaypointFollower", "drive_path", "path_length"]

#: proportional gain of the speed toward the target (1/s)
K_SPEED = 2.0
#: proportional gain of the turn rate on the heading error (1/s)
K_TURN = 4.0
#: heading error (rad) above which the unicycle turns on the spot (eq. 2.12)
TURN_THRESHOLD = 0.35
#: clearance (m) beyond the robot radius wanted at a region's free point, when the region has it
FREE_MARGIN = 0.1
#: samples (at most) of a region's free grid; the spacing is at most half the robot radius
_GRID_SAMPLES = 6000
#: points sampled per metre when checking that a straight move keeps the robot clear
_SAMPLES_PER_M = 20


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


def navigate(
    state: np.ndarray, target: Sequence[float], spec: RobotSpec, *, tolerance: float = 0.05
) -> np.ndarray:
    """One action (float32, shape (2,)) driving a robot in ``state`` (x, y, θ) toward ``target``.

    Single integrator: u = min(max_speed, K·d)·d/|d| with d = target − x (saturated proportional).
    Unicycle (eq. 2.12): with heading error e = ∠d − θ, turn on the spot (v = 0, ω = sat(K_ω e))
    while |e| > TURN_THRESHOLD, otherwise drive forward with v = min(max_speed, K·|d|)·cos e and the
    small correction ω = sat(K_ω e). Returns zeros within ``tolerance`` of the target.

    >>> spec = RobotSpec(dynamics="unicycle", max_speed=1.0, max_turn_rate=2.0)
    >>> navigate(np.array([0.0, 0.0, 0.0]), (0.0, 3.0), spec)  # target to the left: turn first
    array([0., 2.], dtype=float32)
    >>> navigate(np.array([0.0, 0.0, 0.0]), (3.0, 0.0), spec)  # ahead: full speed
    array([1., 0.], dtype=float32)
    """
    x, y = float(state[0]), float(state[1])
    dx, dy = float(target[0]) - x, float(target[1]) - y
    dist = math.hypot(dx, dy)
    if dist <= tolerance:
        return np.zeros(2, dtype=np.float32)
    speed = min(spec.max_speed, K_SPEED * dist)
    if spec.dynamics == "single_integrator":
        return np.array([speed * dx / dist, speed * dy / dist], dtype=np.float32)
    err = _wrap(math.atan2(dy, dx) - float(state[2]))
    w = max(-spec.max_turn_rate, min(spec.max_turn_rate, K_TURN * err))
    if abs(err) > TURN_THRESHOLD:
        return np.array([0.0, w], dtype=np.float32)
    return np.array([speed * math.cos(err), w], dtype=np.float32)


Point = tuple[float, float]


def _depth_many(shape, pts: np.ndarray) -> np.ndarray:
    """Signed distance of each point to the boundary of ``shape`` (positive inside), vectorised
    :func:`ltl_envs.world.membership.region_depth`."""
    from ltl_envs.world.geometry import Circle, Rect

    if isinstance(shape, Rect):
        inner = np.minimum.reduce([pts[:, 0] - shape.xmin, shape.xmax - pts[:, 0],
                                   pts[:, 1] - shape.ymin, shape.ymax - pts[:, 1]])
        return np.where(shape.contains_many(pts), inner, -np.abs(inner))
    if isinstance(shape, Circle):
        return shape.radius - np.hypot(pts[:, 0] - shape.center[0], pts[:, 1] - shape.center[1])
    edge = np.full(len(pts), np.inf)
    for a, b in shape.edges():  # a running minimum: memory O(points), whatever the vertex count
        edge = np.minimum(edge, segment_distance_many(pts, a, b))
    return np.where(shape.contains_many(pts), edge, -edge)


class _RegionGrid:
    """A region's interior sampled once for one robot radius: the samples where the robot's centre
    may be (in the region, clearance ≥ radius) and an 8-neighbour graph of them (:func:`inner_path`)."""

    def __init__(self, workspace: Workspace, i: int, radius: float) -> None:
        shape = workspace.regions[i].shape
        x0, y0, x1, y1 = shape.bounds
        area = max((x1 - x0) * (y1 - y0), 1e-12)
        # spacing: √(area / _GRID_SAMPLES), finer down to radius / 2 but never above 4 × _GRID_SAMPLES samples
        h = min(math.sqrt(area / _GRID_SAMPLES), max(radius / 2, math.sqrt(area / (4 * _GRID_SAMPLES))))
        cap = 4 * _GRID_SAMPLES  # a long thin region (its area ~ 0) must not ask for ~unbounded samples
        nx = max(2, min(int((x1 - x0) / h), cap // 2))
        ny = max(2, min(int((y1 - y0) / h), cap // nx))
        xs = x0 + (np.arange(nx) + 0.5) * (x1 - x0) / nx
        ys = y0 + (np.arange(ny) + 0.5) * (y1 - y0) / ny
        gx, gy = np.meshgrid(xs, ys)  # row = y index
        pts = np.column_stack([gx.ravel(), gy.ravel()])
        inside = workspace.regions_at_many(pts) == i
        clear = np.full(len(pts), -np.inf)
        clear[inside] = workspace.clearance_many(pts[inside])
        depth = _depth_many(shape, pts)
        self.nx, self.ny = nx, ny
        self.points = pts
        self.free = inside & (clear >= radius)       # the robot's centre may be here
        self.clear = clear
        self.score = np.where(inside, np.minimum(clear - radius, depth), -np.inf)
        self.depth = depth
        self._graph = None

    def graph(self):
        """The CSR graph of 8-neighbour free samples, weighted by distance (built on first use)."""
        if self._graph is None:
            from scipy.sparse import coo_matrix

            idx = np.arange(self.nx * self.ny).reshape(self.ny, self.nx)
            rows, cols, w = [], [], []
            for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
                a = idx[:self.ny - dy, max(0, -dx):self.nx - max(0, dx)].ravel()
                b = idx[dy:, max(0, dx):self.nx - max(0, -dx)].ravel()
                ok = self.free[a] & self.free[b]
                rows.append(a[ok])
                cols.append(b[ok])
                w.append(np.hypot(*(self.points[b[ok]] - self.points[a[ok]]).T))
            r, c, ww = np.concatenate(rows), np.concatenate(cols), np.concatenate(w)
            n = len(self.points)
            self._graph = coo_matrix((np.concatenate([ww, ww]), (np.concatenate([r, c]), np.concatenate([c, r]))),
                                     shape=(n, n)).tocsr()
        return self._graph

    def nearest_free(self, p) -> int:
        """Index of the free sample nearest ``p`` (-1 if the region has none)."""
        if not self.free.any():
            return -1
        d = np.hypot(self.points[:, 0] - p[0], self.points[:, 1] - p[1])
        d[~self.free] = np.inf
        return int(np.argmin(d))


#: workspace → {(region, radius): _RegionGrid}; workspaces are immutable, so the samples never go stale
_GRIDS: "weakref.WeakKeyDictionary[Workspace, dict]" = weakref.WeakKeyDictionary()
#: workspace → {(u, v, radius): (the point before the door, the rest of the way to v's free point)}
_LEGS: "weakref.WeakKeyDictionary[Workspace, dict]" = weakref.WeakKeyDictionary()
#: workspace → {(region, radius): free point}
_FREE: "weakref.WeakKeyDictionary[Workspace, dict]" = weakref.WeakKeyDictionary()


def _grid(workspace: Workspace, i: int, radius: float) -> _RegionGrid:
    cache = _GRIDS.setdefault(workspace, {})
    key = (i, float(radius))
    if key not in cache:
        cache[key] = _RegionGrid(workspace, i, float(radius))
    return cache[key]


def _enter_depth(workspace: Workspace, i: int, radius: float) -> float:
    """The depth at which the env's footprint rule labels the robot in region i (r_k of
    :mod:`ltl_envs.world.membership`)."""
    from ltl_envs.world.membership import inradius

    return min(float(radius), inradius(workspace.regions[i].shape) / 2)


def _index(workspace: Workspace, region: str | int) -> int:
    return region if isinstance(region, (int, np.integer)) else workspace.region_index(region)


def free_point(workspace: Workspace, region: str | int, robot_radius: float = 0.0) -> Point:
    """The point of ``region`` a controller aims at for a robot of ``robot_radius`` (computed once).

    The region's centre if there the robot's disk is wholly inside the region (to the depth at
    which the env labels it, :mod:`ltl_envs.world.membership`) and ``FREE_MARGIN`` beyond its
    radius clear of walls and obstacles; otherwise, on a sampled grid of the region, the sample
    nearest the centre whose margin is at least min(``FREE_MARGIN``, the best margin of any
    sample). When no sample is free (:func:`abstraction_problems` reports the region), the sample
    of the best margin. So a centre inside a pillar is never a target.

    >>> from ltl_envs.world import Circle, Obstacle, Rect, Region, Workspace
    >>> ws = Workspace((0, 0, 3, 3), [Region("b", Rect(0, 0, 3, 3))],
    ...                obstacles=[Obstacle("pillar", Circle((1.5, 1.5), 0.4))])
    >>> x, y = free_point(ws, "b", 0.2)
    >>> round(math.dist((x, y), (1.5, 1.5)) - 0.4 - 0.2, 1)   # just clear of the pillar
    0.1
    """
    i = _index(workspace, region)
    r = float(robot_radius)
    cache = _FREE.setdefault(workspace, {})
    if (i, r) in cache:
        return cache[(i, r)]
    c = workspace.centers[i]
    cp = np.array([c], dtype=float)
    if workspace.regions_at_many(cp)[0] == i and _depth_many(workspace.regions[i].shape, cp)[0] >= r \
            and workspace.clearance_many(cp)[0] >= r + FREE_MARGIN:  # depth r ≥ r_k: no inradius needed
        point = (float(c[0]), float(c[1]))
    else:
        need_depth = _enter_depth(workspace, i, r)
        g = _grid(workspace, i, r)
        margin = np.minimum(g.clear - r, g.depth - need_depth)
        margin[~g.free] = -np.inf
        if not np.isfinite(margin).any():
            margin = g.score
        best = float(margin.max())
        want = min(best, FREE_MARGIN)
        d = np.hypot(g.points[:, 0] - c[0], g.points[:, 1] - c[1])
        d[margin < want - 1e-12] = np.inf
        k = int(np.argmin(d))
        point = (float(g.points[k, 0]), float(g.points[k, 1]))
    cache[(i, r)] = point
    return point


def segment_clear(workspace: Workspace, a, b, robot_radius: float, regions=None) -> bool:
    """Whether the straight move a→b keeps 0.9 × ``robot_radius`` from walls and obstacles and, if
    ``regions`` (a set of indices; -1 = free space) is given, stays within them."""
    length = math.hypot(b[0] - a[0], b[1] - a[1])
    n = max(2, int(length * _SAMPLES_PER_M) + 1)
    t = np.linspace(0.0, 1.0, n)[1:]
    pts = np.column_stack([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])])
    if regions is not None and not np.isin(workspace.regions_at_many(pts), list(regions)).all():
        return False
    return bool((workspace.clearance_many(pts) >= robot_radius * 0.9).all())


def inner_path(workspace: Workspace, region: str | int, a, b, robot_radius: float = 0.0,
               regions=None) -> list[Point]:
    """Waypoints from ``a`` to ``b`` (``a`` excluded, ``b`` last) within ``region`` for a robot of
    ``robot_radius``: ``[b]`` when the straight move is clear (:func:`segment_clear`, within
    ``regions``, default the region itself), else a shortest path on the region's free grid,
    shortened to the samples where it must turn. ``[b]`` too when the grid joins no path (the
    controller's stuck rule and :func:`verify_abstraction` then see the failure)."""
    i = _index(workspace, region)
    r = float(robot_radius)
    allowed = {i} if regions is None else set(regions)
    b = (float(b[0]), float(b[1]))
    if segment_clear(workspace, a, b, r, allowed):
        return [b]
    g = _grid(workspace, i, r)
    s, t = g.nearest_free(a), g.nearest_free(b)
    if s < 0 or t < 0 or s == t:
        return [b]
    from scipy.sparse.csgraph import dijkstra

    dist, pred = dijkstra(g.graph(), indices=s, return_predecessors=True)
    if not np.isfinite(dist[t]):
        return [b]
    chain = [t]
    while chain[-1] != s:
        chain.append(int(pred[chain[-1]]))
    pts = [tuple(map(float, g.points[k])) for k in reversed(chain)] + [b]
    out: list[Point] = []
    here, k = (float(a[0]), float(a[1])), 0
    allowed = allowed | {i}
    while k < len(pts):  # shortcut: go on along the path while the straight move stays clear (O(path) checks)
        far = k
        while far + 1 < len(pts) and segment_clear(workspace, here, pts[far + 1], r, allowed):
            far += 1
        out.append(pts[far])
        here, k = pts[far], far + 1
    return out


#: workspace → {(region, radius): (grid points, free mask, CSR graph)} of :func:`free_space_path`
_FREE_GRIDS: "weakref.WeakKeyDictionary[Workspace, dict]" = weakref.WeakKeyDictionary()
#: samples per axis (at most) of the free-space grid of :func:`free_space_path`
_FREE_GRID_AXIS = 96


def _free_grid(workspace: Workspace, j: int, r: float):
    cache = _FREE_GRIDS.setdefault(workspace, {})
    if (j, r) not in cache:
        from scipy.sparse import coo_matrix

        x0, y0, x1, y1 = workspace.bounds
        nx = ny = _FREE_GRID_AXIS
        xs = x0 + (np.arange(nx) + 0.5) * (x1 - x0) / nx
        ys = y0 + (np.arange(ny) + 0.5) * (y1 - y0) / ny
        gx, gy = np.meshgrid(xs, ys)
        pts = np.column_stack([gx.ravel(), gy.ravel()])
        at = workspace.regions_at_many(pts)
        free = ((at == -1) | (at == j)) & (workspace.clearance_many(pts) >= r)
        idx = np.arange(nx * ny).reshape(ny, nx)
        rows, cols, w = [], [], []
        for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
            a = idx[:ny - dy, max(0, -dx):nx - max(0, dx)].ravel()
            b = idx[dy:, max(0, dx):nx - max(0, -dx)].ravel()
            ok = free[a] & free[b]
            rows.append(a[ok])
            cols.append(b[ok])
            w.append(np.hypot(*(pts[b[ok]] - pts[a[ok]]).T))
        rr, cc, ww = np.concatenate(rows), np.concatenate(cols), np.concatenate(w)
        n = len(pts)
        graph = coo_matrix((np.concatenate([ww, ww]), (np.concatenate([rr, cc]), np.concatenate([cc, rr]))),
                           shape=(n, n)).tocsr()
        cache[(j, r)] = (pts, free, graph)
    return cache[(j, r)]


def free_space_path(workspace: Workspace, a, region: str | int, robot_radius: float = 0.0) -> list[Point] | None:
    """Waypoints from the point ``a`` (in free space) to ``region``'s :func:`free_point` that keep the
    robot's centre out of every other region (so the env never labels it there) and clear of walls
    and obstacles (``a`` excluded, the free point last); None when there is no such path.

    The straight move when it is clear (:func:`segment_clear` within free space and the region),
    else a shortest path on a grid of the bounds (:data:`_FREE_GRID_AXIS` samples per axis, cached
    per workspace, region and radius), shortened to the samples where it must turn. Only for
    regions in free space (``partition=False``).
    """
    j = _index(workspace, region)
    r = float(robot_radius)
    b = free_point(workspace, j, r)
    allowed = {-1, j}
    if segment_clear(workspace, a, b, r, allowed):
        return [b]
    pts, free, graph = _free_grid(workspace, j, r)

    def nearest(p) -> int:
        d = np.hypot(pts[:, 0] - p[0], pts[:, 1] - p[1])
        d[~free] = np.inf
        k = int(np.argmin(d))
        return k if np.isfinite(d[k]) else -1

    s, t = nearest(a), nearest(b)
    if s < 0 or t < 0:
        return None
    from scipy.sparse.csgraph import dijkstra

    dist, pred = dijkstra(graph, indices=s, return_predecessors=True)
    if not np.isfinite(dist[t]):
        return None
    chain = [t]
    while chain[-1] != s:
        chain.append(int(pred[chain[-1]]))
    path = [tuple(map(float, pts[k])) for k in reversed(chain)] + [b]
    out: list[Point] = []
    here, k = (float(a[0]), float(a[1])), 0
    while k < len(path):
        far = k
        while far + 1 < len(path) and segment_clear(workspace, here, path[far + 1], r, allowed):
            far += 1
        out.append(path[far])
        here, k = path[far], far + 1
    return out


def path_length(a, waypoints: Sequence[Point]) -> float:
    """Length of the polyline from ``a`` through ``waypoints`` (m)."""
    total, here = 0.0, (float(a[0]), float(a[1]))
    for p in waypoints:
        total += math.hypot(p[0] - here[0], p[1] - here[1])
        here = p
    return total


def _approach(workspace: Workspace, i: int, j: int, robot_radius: float):
    """(the point before the door in i, the door midpoint, the point after it in j) for edge i→j."""
    op = workspace.openings(robot_radius).get((i, j))
    if op is None:
        raise WorkspaceError(
            f"regions {workspace.region_names[i]!r} and {workspace.region_names[j]!r} share no opening "
            f"wide enough for a robot of radius {robot_radius}"
        )
    (mx, my), (nx, ny) = op.midpoint, op.normal
    ri, rj = workspace.regions[i].shape, workspace.regions[j].shape
    d = robot_radius + 0.2

    def ok(d: float) -> bool:
        p, q = (mx - d * nx, my - d * ny), (mx + d * nx, my + d * ny)
        return ri.contains(*p) and rj.contains(*q) and \
            bool((workspace.clearance_many(np.array([p, q])) >= robot_radius).all())

    while d > 1e-3 and not ok(d):
        d /= 2
    return (mx - d * nx, my - d * ny), (mx, my), (mx + d * nx, my + d * ny)


def waypoints_between(
    workspace: Workspace, u: str | int, v: str | int, *, robot_radius: float = 0.0, start=None
) -> list[tuple[float, float]]:
    """Waypoints from region ``u``'s free point (or ``start``) into region ``v``, ending at ``v``'s
    :func:`free_point` (its centre when that is free).

    For a partition the path goes through the midpoint of the widest opening of the shared
    boundary (for a robot of ``robot_radius``), approached and left perpendicular to it, and within
    each region around obstacles (:func:`inner_path`); for regions in free space it is the straight
    segment between the free points. The start is not included. Raises
    :class:`~ltl_envs.errors.WorkspaceError` (a ValueError) if the regions are not adjacent.
    """
    i, j = _index(workspace, u), _index(workspace, v)
    r = float(robot_radius)
    fv = free_point(workspace, j, r)
    if not workspace.partition:
        return [fv]
    legs = _LEGS.setdefault(workspace, {})
    if (i, j, r) not in legs:  # the door and the way on to v's free point depend on the edge only
        before, mid, after = _approach(workspace, i, j, r)
        legs[(i, j, r)] = (before, [mid, after] + inner_path(workspace, j, after, fv, r))
    before, rest = legs[(i, j, r)]
    s = free_point(workspace, i, r) if start is None else (float(start[0]), float(start[1]))
    return inner_path(workspace, i, s, before, r, {i, j, -1}) + list(rest)


def abstraction_problems(workspace: Workspace, robot_radius: float = 0.0) -> list[tuple[str, str]]:
    """Why the region graph for a robot of ``robot_radius`` is not a sound abstraction, statically:
    ``(region, reason)`` for each region where no point holds the robot wholly inside it and clear
    of walls and obstacles, and for each opening of the region graph whose approach cannot be
    reached from the region's free point. Empty when sound (the dynamic check is
    :func:`~ltl_envs.world.verify_abstraction`). Cheap when the region centres are free.
    """
    r = float(robot_radius)
    out: list[tuple[str, str]] = []
    names = workspace.region_names
    bad: set[int] = set()
    for i, name in enumerate(names):
        p = free_point(workspace, i, r)
        pa = np.array([p])
        clear = float(workspace.clearance_many(pa)[0])
        depth = float(_depth_many(workspace.regions[i].shape, pa)[0])
        need = r if depth >= r else _enter_depth(workspace, i, r)  # r_k ≤ r: the inradius only when it matters
        if workspace.regions_at_many(pa)[0] != i or clear < r or depth < need - 1e-9:
            bad.add(i)
            out.append((name, f"no point of {name!r} holds a robot of radius {r:g} wholly inside it "
                              f"(depth {need:.3g}) and clear of walls and obstacles (best: depth {depth:.3g}, "
                              f"clearance {clear:.3g})"))
    if workspace.partition:
        for (i, j) in sorted(workspace.openings(r)):
            if i in bad:
                continue
            before, _, _ = _approach(workspace, i, j, r)
            fi = free_point(workspace, i, r)
            path = inner_path(workspace, i, fi, before, r, {i, j, -1})
            legs = zip([fi] + path[:-1], path)
            if not all(segment_clear(workspace, a, b, r, {i, j, -1}) for a, b in legs):
                out.append((names[i], f"the door from {names[i]!r} to {names[j]!r} cannot be reached from "
                                      f"{names[i]!r}'s free point {tuple(round(x, 3) for x in fi)} by a robot "
                                      f"of radius {r:g}"))
    return out


class WaypointFollower:
    """Follows ``waypoints`` with :func:`navigate`: intermediate points are passed within
    ``pass_tolerance``, the last one is reached within ``tolerance``; ``done`` once reached."""

    def __init__(
        self,
        spec: RobotSpec,
        waypoints: Sequence[Sequence[float]],
        *,
        tolerance: float = 0.05,
        pass_tolerance: float = 0.1,
    ) -> None:
        self.spec = spec
        self.waypoints = [(float(p[0]), float(p[1])) for p in waypoints]
        self.tolerance = tolerance
        self.pass_tolerance = max(pass_tolerance, tolerance)
        self.index = 0

    @property
    def done(self) -> bool:
        return self.index >= len(self.waypoints)

    def __call__(self, state: np.ndarray) -> np.ndarray:
        while not self.done:
            target = self.waypoints[self.index]
            last = self.index == len(self.waypoints) - 1
            tol = self.tolerance if last else self.pass_tolerance
            if math.hypot(target[0] - state[0], target[1] - state[1]) <= tol:
                self.index += 1
                continue
            return navigate(state, target, self.spec, tolerance=tol)
        return np.zeros(2, dtype=np.float32)


def drive_path(
    workspace: Workspace,
    spec: RobotSpec,
    waypoints: Sequence[Sequence[float]],
    *,
    dt: float = 0.1,
    max_steps: int = 2000,
    tolerance: float = 0.05,
) -> np.ndarray:
    """Simulate one robot from ``spec.start`` along ``waypoints``; returns the (T, 3) states."""
    from ltl_envs.world.sim import Simulation

    sim = Simulation(workspace, [spec], dt=dt)
    follower = WaypointFollower(spec, waypoints, tolerance=tolerance)
    states = [sim.state(0)]
    for _ in range(max_steps):
        if follower.done:
            break
        sim.step(follower(states[-1])[None, :])
        states.append(sim.state(0))
    return np.array(states)

