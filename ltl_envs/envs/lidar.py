"""A lidar-like ring of distances per proposition to disk regions: ``obs["lidar"]`` (issue 19, Zones).

``RegionLidar(propositions, n_rays=16, max_range=3.0)`` casts ``n_rays`` rays from the robot's
centre, evenly spaced over the full circle (ray k at angle θ₀ + 2πk/n_rays; θ₀ = 0, world frame, for
a single integrator, θ₀ = the heading for a unicycle), and reports for each proposition p and ray
the distance along the ray to the nearest disk region labelled p, divided by ``max_range`` and
clipped to [0, 1]: 1 means no such region within ``max_range`` metres on that ray, 0 that the robot's
centre is inside one. A region is seen where its label turns on: each disk shrunk by ``depth``, the
depth at which the env's membership enters it (:meth:`use`; under the footprint rule r_k of
:mod:`ltl_envs.world.membership`, 0 under the centre rule). So the ring keeps pointing at a region
until the robot is labelled in it (a reading of 0 on every ray of p means the label is on, or about
to be), instead of going blank as soon as the centre crosses the border. The observation is ``Box(0, 1, (len(propositions), n_rays), float32)``, rows in
the order of ``propositions``.

Computed in numpy from the robot's position and the regions' disks (one ray–circle intersection
per region and ray, all at once): t = b − sqrt(b² − |w|² + R²) with w = c − x, b = u·w for the unit
ray u. Only disk regions (``Circle`` shapes) are seen: :meth:`use` refuses others.
:func:`ray_distances` is that computation for N robots each among its own disks; the single env
(:meth:`RegionLidar.observe`, N = 1) and the vector env call it alike.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np
from gymnasium import spaces

from ltl_envs.errors import ParameterError

__all__ = ["RegionLidar", "check_lidar", "ray_distances", "BLOCK"]

#: robots per block of :func:`ray_distances` (each robot's ring is independent of the blocking)
BLOCK = 64


def check_lidar(lidar: Any) -> dict[str, Any] | None:
    """The keywords of a :class:`RegionLidar` from an env's ``lidar=`` (None/False, True or a dict)."""
    if lidar is None or lidar is False:
        return None
    if lidar is True:
        return {}
    if isinstance(lidar, dict) and set(lidar) <= {"n_rays", "max_range"}:
        return dict(lidar)
    raise ParameterError(f"lidar must be None, True or a dict with the keys n_rays, max_range; got {lidar!r:.80}")


class RegionLidar:
    """Per-proposition ray distances to disk regions (module docstring)."""

    def __init__(self, propositions: Sequence[str], *, n_rays: int = 16, max_range: float = 3.0) -> None:
        if isinstance(n_rays, bool) or not isinstance(n_rays, (int, np.integer)) or not 1 <= n_rays <= 4096:
            raise ParameterError(f"lidar n_rays must be an integer in 1..4096, got {n_rays!r}")
        if isinstance(max_range, bool) or not isinstance(max_range, (int, float)) or not (
                math.isfinite(max_range) and max_range > 0):
            raise ParameterError(f"lidar max_range must be a positive finite number of metres, got {max_range!r}")
        self.propositions = tuple(propositions)
        self.n_rays = int(n_rays)
        self.max_range = float(max_range)
        angles = 2 * math.pi * np.arange(self.n_rays) / self.n_rays
        self._angles = angles
        self._dirs = np.stack([np.cos(angles), np.sin(angles)], axis=1)  # (n_rays, 2)
        #: the unit rays at heading 0, (n_rays, 2)
        self.directions = self._dirs
        self.space = spaces.Box(0.0, 1.0, (len(self.propositions), self.n_rays), np.float32)
        self._centres = np.zeros((0, 2))
        self._radii = np.zeros(0)
        self._rows = np.zeros((0, 0), dtype=bool)

    def use(self, workspace: Any, depth: Sequence[float] | None = None) -> None:
        """Take the disk regions of ``workspace`` (called at construction and per layout), each seen
        shrunk by ``depth[k]`` metres (default 0; the env passes its membership's entry depths)."""
        from ltl_envs.world.geometry import Circle

        regions = workspace.regions
        bad = [r.name for r in regions if not isinstance(r.shape, Circle)]
        if bad:
            raise ParameterError(f"lidar sees disk regions only; regions {bad[:5]} are not disks")
        self._centres = np.array([r.shape.center for r in regions], dtype=float).reshape(-1, 2)
        radii = np.array([r.shape.radius for r in regions], dtype=float)
        if depth is not None:
            radii = np.maximum(radii - np.asarray(depth, dtype=float).reshape(-1), 0.0)
        self._radii = radii
        # rows[p, k]: region k is labelled with proposition p
        self._rows = np.array([[p in r.props for r in regions] for p in self.propositions], dtype=bool).reshape(
            len(self.propositions), len(regions))

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The disks seen since the last :meth:`use`: ``(centres (K, 2), radii (K,), rows (n_props, K))``
        (the vector env keeps one set per env for :func:`ray_distances`)."""
        return self._centres, self._radii, self._rows

    def observe(self, x: float, y: float, heading: float = 0.0) -> np.ndarray:
        """The ``(len(propositions), n_rays)`` float32 array at (x, y), rays turned by ``heading``."""
        return ray_distances(np.array([[x, y]]), np.array([heading]), self._centres[None], self._radii[None],
                             self._rows[None], self._dirs, self.max_range)[0]


def ray_distances(points: np.ndarray, headings: np.ndarray, centres: np.ndarray, radii: np.ndarray,
                  rows: np.ndarray, dirs: np.ndarray, max_range: float) -> np.ndarray:
    """The lidar of N robots, each among its own disks (module docstring): ``(N, n_props, n_rays)`` float32.

    ``points`` (N, 2), ``headings`` (N,) (0 for a single integrator), ``centres`` (N, K, 2),
    ``radii`` (N, K), ``rows`` (N, n_props, K) (disk k has proposition p), ``dirs`` (n_rays, 2)
    the unit rays at heading 0. Element-wise arithmetic only (no matrix products), so a robot's
    ring is the same bits whether it is computed alone (:meth:`RegionLidar.observe`, the single
    env) or among N (the vector env).
    """
    n = len(points)
    if n <= BLOCK:
        return _rings(points, headings, centres, radii, rows, dirs, max_range)
    out = np.empty((n, rows.shape[1], len(dirs)), dtype=np.float32)
    for lo in range(0, n, BLOCK):  # blocks that stay in cache (about 2x faster at N = 1,024 than one pass)
        hi = lo + BLOCK
        out[lo:hi] = _rings(points[lo:hi], headings[lo:hi], centres[lo:hi], radii[lo:hi], rows[lo:hi], dirs,
                            max_range)
    return out


def _rings(points, headings, centres, radii, rows, dirs, max_range) -> np.ndarray:
    """:func:`ray_distances` of one block of robots."""
    c, s = np.cos(headings)[:, None], np.sin(headings)[:, None]       # (N, 1); heading 0 turns nothing, exactly
    dx, dy = dirs[:, 0], dirs[:, 1]
    ux = (dx * c - dy * s)[:, None, :]                                  # (N, 1, n_rays)
    uy = (dx * s + dy * c)[:, None, :]
    w = centres - points[:, None, :]                                    # (N, K, 2)
    wx, wy = w[:, :, 0], w[:, :, 1]
    b = wx[:, :, None] * ux + wy[:, :, None] * uy                       # (N, K, n_rays)
    inside = wx * wx + wy * wy - radii * radii                          # |w|² − R²
    disc = b * b - inside[:, :, None]
    t = np.where((disc >= 0) & (b > 0), b - np.sqrt(np.maximum(disc, 0.0)), np.inf)   # the nearer crossing
    t[inside <= 0] = 0.0
    if (rows == rows[:1]).all():  # the same labels in every layout (Zones): a min over each proposition's disks
        per = np.full((len(t), rows.shape[1], t.shape[2]), np.inf)
        for p, which in enumerate(rows[0]):
            k = np.flatnonzero(which)
            if len(k):
                per[:, p] = t[:, k].min(axis=1)
    else:
        per = np.where(rows[:, :, :, None], t[:, None, :, :], np.inf).min(axis=2, initial=np.inf)
    return np.minimum(per / max_range, 1.0).astype(np.float32)
