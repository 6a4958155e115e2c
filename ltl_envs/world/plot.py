"""Trajectory figures with matplotlib (Agg canvas, no pyplot global state)."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ltl_envs.world.geometry import Circle, Polygon, Rect
from ltl_envs.world.render import region_colors
from ltl_envs.world.workspace import Workspace

__all__ = ["plot_trajectory"]


def _patch(shape, **kw):
    from matplotlib import patches

    if isinstance(shape, Circle):
        return patches.Circle(shape.center, shape.radius, **kw)
    if isinstance(shape, (Rect, Polygon)):
        return patches.Polygon(list(shape.vertices()), closed=True, **kw)
    raise TypeError(f"cannot draw {shape!r}")


def plot_trajectory(
    workspace: Workspace,
    xy: np.ndarray,
    path: str,
    *,
    title: str = "",
    plan_regions: Sequence[str] | None = None,
) -> None:
    """Write a PNG of ``workspace`` with the (T, 2) trajectory ``xy`` to ``path``.

    ``plan_regions`` (region names, e.g. a plan's prefix and suffix) are drawn as a dashed
    polyline through the region centers.
    """
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as exc:  # pragma: no cover
        from gymnasium.error import DependencyNotInstalled

        raise DependencyNotInstalled('matplotlib is needed for plots: pip install "ltl-envs[plots]"') from exc

    xmin, ymin, xmax, ymax = workspace.bounds
    aspect = (ymax - ymin) / (xmax - xmin)
    fig = Figure(figsize=(7, max(2.5, 7 * aspect)))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    for region, color in zip(workspace.regions, region_colors(len(workspace.regions))):
        ax.add_patch(_patch(region.shape, facecolor=np.array(color) / 255, edgecolor="0.6", lw=0.5))
    for region, c in zip(workspace.regions, workspace.centers):
        extra = sorted(region.props - {region.name})
        ax.text(c[0], c[1], region.name + (f"\n{{{','.join(extra)}}}" if extra else ""),
                ha="center", va="center", fontsize=8)
    for o in workspace.obstacles:
        ax.add_patch(_patch(o.shape, facecolor="0.3", edgecolor="0.1"))
    for w in workspace.all_walls:
        ax.plot([w.a[0], w.b[0]], [w.a[1], w.b[1]], color="0.15", lw=2, solid_capstyle="butt")
    if plan_regions:
        pts = np.array([workspace.center(name) for name in plan_regions])
        ax.plot(pts[:, 0], pts[:, 1], "--", color="tab:orange", lw=1, label="plan")
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    if len(xy):
        ax.plot(xy[:, 0], xy[:, 1], color="tab:blue", lw=1.5, label="trajectory")
        ax.plot(*xy[0], "o", color="tab:green", ms=6, label="start")
        ax.plot(*xy[-1], "s", color="tab:red", ms=6, label="end")
        ax.legend(loc="upper right", fontsize=7)
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal")
    if title:
        ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
