"""Start poses sampled in regions (issue 7.4: seeds vary the episode).

A robot whose scenario ``start`` names regions starts at a pose drawn uniformly from the *free
part* of their union: the points where the robot's disk lies inside one of the regions, inside the
workspace, clear of every wall, boundary and obstacle, and clear of the robots already placed. The
heading is uniform in [-π, π) unless the scenario fixes it.

Sampling is exact rejection sampling: a region is picked with probability proportional to its
bounding-box area, a point uniformly in that box, and the point is kept if the disk is free in that
region, then with probability 1/m where m is the number of listed regions in which it is free
(so overlapping regions are not counted twice). Candidates are drawn in vectorised batches, at
most :data:`MAX_TRIES` in all; :func:`check_start_regions` (run when a scenario is loaded) rejects
free parts so small that this bound could be reached.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Sequence

import numpy as np

from ltl_envs.errors import WorkspaceError
from ltl_envs.world.geometry import Circle, Polygon, Rect, Shape

if TYPE_CHECKING:
    from ltl_envs.world.robot import RobotSpec
    from ltl_envs.world.workspace import Workspace

__all__ = ["sample_start", "sample_starts", "check_start_regions", "footprint_inside_many", "MAX_TRIES",
           "MIN_FREE_FRACTION"]

#: candidates drawn per call before :func:`sample_start` gives up
MAX_TRIES = 65_536
_FIRST_BATCH, _MAX_BATCH = 32, 4096  # batches grow 4x: small for roomy regions, big for tight ones
#: the smallest acceptance rate a region start may have (checked at load time on
#: :data:`_CHECK_SAMPLES` candidates); with it a sample fails with probability < (1 - 1e-3)^65536 ≈ 1e-28
MIN_FREE_FRACTION = 1e-3
_CHECK_SAMPLES = 16_384

#: an (x, y, radius) disk already placed
Disk = tuple[float, float, float]


def footprint_inside_many(shape: Shape, points: np.ndarray, radius: float) -> np.ndarray:
    """Whether a disk of ``radius`` centred at each of ``points`` (k, 2) lies inside ``shape``."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    x, y = p[:, 0], p[:, 1]
    if isinstance(shape, Rect):
        return ((x >= shape.xmin + radius) & (x <= shape.xmax - radius)
                & (y >= shape.ymin + radius) & (y <= shape.ymax - radius))
    if isinstance(shape, Circle):
        return np.hypot(x - shape.center[0], y - shape.center[1]) <= shape.radius - radius
    if isinstance(shape, Polygon):
        return shape.contains_many(p) & (shape.edge_distance_many(p) >= radius)
    raise TypeError(f"unsupported shape {type(shape).__name__}")


def _free(workspace, shapes: Sequence[Shape], pts: np.ndarray, radius: float,
          occupied: Sequence[Disk]) -> np.ndarray:
    """(k, len(shapes)) bool: the disk at each point is free and inside each shape."""
    inside = np.stack([footprint_inside_many(s, pts, radius) for s in shapes], axis=1)
    ok = inside.any(axis=1)
    if ok.any():
        q = pts[ok]
        good = workspace.clearance_many(q) >= radius
        xmin, ymin, xmax, ymax = workspace.bounds
        good &= (q[:, 0] >= xmin) & (q[:, 0] <= xmax) & (q[:, 1] >= ymin) & (q[:, 1] <= ymax)
        if workspace.boundary is not None:
            good &= workspace.boundary.contains_many(q)
        for ox, oy, orad in occupied:
            good &= np.hypot(q[:, 0] - ox, q[:, 1] - oy) >= orad + radius
        ok[np.flatnonzero(ok)[~good]] = False
    return inside & ok[:, None]


def _shapes(workspace, regions: Sequence[str]) -> list[Shape]:
    names = workspace.region_names
    out = []
    for r in regions:
        if r not in names:
            raise WorkspaceError(f"start region {r!r} is not a region of the workspace "
                                 f"(regions: {', '.join(names)})")
        out.append(workspace.regions[names.index(r)].shape)
    if not out:
        raise WorkspaceError("a region start needs at least one region")
    return out


def _candidates(shapes: Sequence[Shape], rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    boxes = np.array([s.bounds for s in shapes], dtype=float)
    areas = (boxes[:, 2] - boxes[:, 0]) * (boxes[:, 3] - boxes[:, 1])
    k = rng.choice(len(shapes), size=n, p=areas / areas.sum()) if len(shapes) > 1 else np.zeros(n, dtype=int)
    u = rng.random((n, 3))
    b = boxes[k]
    pts = np.column_stack([b[:, 0] + u[:, 0] * (b[:, 2] - b[:, 0]), b[:, 1] + u[:, 1] * (b[:, 3] - b[:, 1])])
    return pts, np.column_stack([k, u[:, 2]])


def _accepted(workspace, shapes, pts, meta, radius, occupied) -> np.ndarray:
    free = _free(workspace, shapes, pts, radius, occupied)
    k = meta[:, 0].astype(int)
    mine = free[np.arange(len(pts)), k]
    m = free.sum(axis=1)
    return mine & (meta[:, 1] * np.maximum(m, 1) < 1.0)


def sample_start(workspace: Workspace, robot: RobotSpec, regions: Sequence[str], rng: np.random.Generator,
                 occupied: Sequence[Disk] = (), *, heading: float | None = None,
                 max_tries: int = MAX_TRIES) -> tuple[float, float, float]:
    """A start pose ``(x, y, heading)`` uniform in the free part of ``regions`` for ``robot``.

    ``robot`` is a :class:`~ltl_envs.world.robot.RobotSpec` (its ``radius`` is used), ``occupied``
    the ``(x, y, radius)`` of robots already placed, ``heading`` a fixed heading (rad) or None for
    a uniform one. All randomness comes from ``rng``, so the same generator state gives the same pose.

    Raises
    ------
    WorkspaceError
        An unknown region, or no free pose found in ``max_tries`` candidates.
    """
    shapes = _shapes(workspace, regions)
    radius = float(robot.radius)
    tried, batch = 0, _FIRST_BATCH
    while tried < max_tries:
        n = min(batch, max_tries - tried)
        batch = min(4 * batch, _MAX_BATCH)
        pts, meta = _candidates(shapes, rng, n)
        hit = np.flatnonzero(_accepted(workspace, shapes, pts, meta, radius, occupied))
        tried += n
        if hit.size:
            x, y = pts[hit[0]]
            h = float(rng.uniform(-math.pi, math.pi)) if heading is None else float(heading)
            return float(x), float(y), h
    raise WorkspaceError(
        f"no free start pose for robot {robot.name!r} (radius {radius:g}) in {', '.join(map(repr, regions))} "
        f"after {max_tries} candidates (other robots at {[tuple(round(v, 3) for v in d[:2]) for d in occupied]}); "
        f"enlarge the region, shrink the robot, or give the start as [x, y]")


def check_start_regions(workspace, robot, regions: Sequence[str], occupied: Sequence[Disk] = ()) -> float:
    """The free fraction of ``regions``' bounding boxes for ``robot`` (estimated with a fixed seed).

    Raises WorkspaceError when it is below :data:`MIN_FREE_FRACTION`, where :func:`sample_start`
    could run out of tries.
    """
    shapes = _shapes(workspace, regions)
    pts, meta = _candidates(shapes, np.random.default_rng(0), _CHECK_SAMPLES)
    frac = float(np.count_nonzero(_accepted(workspace, shapes, pts, meta, float(robot.radius), occupied))
                 / _CHECK_SAMPLES)
    if frac < MIN_FREE_FRACTION:
        raise WorkspaceError(
            f"the free part of {', '.join(map(repr, regions))} for a robot of radius {robot.radius:g} is "
            f"too small to sample a start in ({frac:.2%} of the bounding box{'es' if len(regions) > 1 else ''}, "
            f"need at least {MIN_FREE_FRACTION:.1%}); enlarge the region, shrink the robot, move obstacles "
            f"or walls away, or give the start as [x, y]")
    return frac


def sample_starts(workspace, robots: Sequence, starts: Sequence, rng: np.random.Generator) -> list:
    """Robot specs with sampled ``start``/``heading`` for the robots whose start names regions.

    ``starts[i]`` is the :class:`~ltl_envs.scenarios.schema.StartSpec` of ``robots[i]``; robots
    past the end of ``starts`` keep their fixed start. Fixed robots are placed first; region robots
    are sampled in order, each clear of those placed before it.
    """
    import dataclasses

    out = list(robots)
    spec = [starts[i] if i < len(starts) else None for i in range(len(out))]
    occupied: list[Disk] = [(r.start[0], r.start[1], r.radius) for r, s in zip(out, spec)
                            if s is None or not s.regions]
    for i, (r, s) in enumerate(zip(robots, spec)):
        if s is not None and s.regions:
            x, y, h = sample_start(workspace, r, s.regions, rng, occupied, heading=s.heading)
            out[i] = dataclasses.replace(r, start=(x, y), heading=h)
            occupied.append((x, y, r.radius))
    return out
