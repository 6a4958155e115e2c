"""Trajectory figures with matplotlib (Agg canvas, no pyplot global state).

One PNG per episode: the workspace (regions with their names and propositions, obstacles, walls),
the robot's path coloured from start to end by time (a colour bar gives the step), arrows every so
often for the direction of travel, the actions where they happened, the plan's region sequence,
and the task formula in the title. A relaxed plan (thesis Ch. 3) says so, with its dist_φ.
"""

from __future__ import annotations

import math
import textwrap
from typing import Sequence

import numpy as np

from ltl_envs.errors import MissingDependencyError
from ltl_envs.files import save_figure
from ltl_envs.world.geometry import Circle, Polygon, Rect
from ltl_envs.world.render import region_colors
from ltl_envs.world.workspace import Workspace

__all__ = ["plot_team_trajectories", "plot_trajectory"]

#: direction arrows drawn along the path
_ARROWS = 12


def _patch(shape, **kw):
    from matplotlib import patches

    if isinstance(shape, Circle):
        return patches.Circle(shape.center, shape.radius, **kw)
    if isinstance(shape, (Rect, Polygon)):
        return patches.Polygon(list(shape.vertices()), closed=True, **kw)
    raise TypeError(f"cannot draw {shape!r}")


def _draw_workspace(ax, workspace: Workspace) -> None:
    """Regions (one colour each), obstacles and walls, under everything else."""
    for region, color in zip(workspace.regions, region_colors(len(workspace.regions))):
        ax.add_patch(_patch(region.shape, facecolor=np.array(color) / 255, edgecolor="0.6", lw=0.5, zorder=0))
    for o in workspace.obstacles:
        ax.add_patch(_patch(o.shape, facecolor="0.3", edgecolor="0.1", zorder=1))
    for w in workspace.all_walls:
        ax.plot([w.a[0], w.b[0]], [w.a[1], w.b[1]], color="0.15", lw=2, solid_capstyle="butt", zorder=2)


def _label_regions(ax, workspace: Workspace, *, fontsize: int) -> None:
    """Region names (and extra labels) on a translucent box just above each center, on top."""
    for region, c in zip(workspace.regions, workspace.centers):
        extra = sorted(region.props - {region.name})
        ax.annotate(region.name + (f"\n{{{','.join(extra)}}}" if extra else ""), (c[0], c[1]), xytext=(0, 9),
                    textcoords="offset points", ha="center", va="bottom", fontsize=fontsize, zorder=9,
                    bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="0.7", lw=0.5, alpha=0.75))


def _frame(ax, workspace: Workspace) -> None:
    xmin, ymin, xmax, ymax = workspace.bounds
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def plot_trajectory(
    workspace: Workspace,
    xy: np.ndarray,
    path: str,
    *,
    title: str = "",
    task: str | None = None,
    plan_regions: Sequence[str] | None = None,
    actions: Sequence[tuple[float, float, str]] = (),
    dist_phi: float | None = None,
) -> None:
    """Write a PNG of ``workspace`` with the (T, 2) trajectory ``xy`` to ``path``.

    Parameters
    ----------
    title : str
        First title line (e.g. env, agent, seed, outcome).
    task : str, optional
        The task formula, shown under the title.
    plan_regions : sequence of str, optional
        Region names of the plan (prefix, then one round of the suffix), drawn as a dashed
        polyline through the region centers.
    actions : sequence of (x, y, name)
        Actions performed, marked where they happened.
    dist_phi : float, optional
        For a relaxed plan: its violation distance dist_φ (eq. 3.9), stated in the title and the
        legend.

    Raises
    ------
    MissingDependencyError
        matplotlib is not installed (``pip install "ltl-envs[plots]"``).
    """
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.collections import LineCollection
        from matplotlib.figure import Figure
        from matplotlib.lines import Line2D
        from matplotlib.patches import Patch
    except ImportError as exc:
        raise MissingDependencyError('matplotlib is needed for plots: pip install "ltl-envs[plots]"') from exc

    xmin, ymin, xmax, ymax = workspace.bounds
    aspect = (ymax - ymin) / (xmax - xmin)
    width = 9.0
    fig = Figure(figsize=(width, max(3.5, 0.72 * width * aspect + 1.6)))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    _draw_workspace(ax, workspace)
    handles: list = []
    if plan_regions:
        pts = np.array([workspace.center(name) for name in plan_regions])
        ax.plot(pts[:, 0], pts[:, 1], "--", color="tab:orange", lw=1.2, alpha=0.8, zorder=3)
        label = "plan (region centers)" if dist_phi is None else f"relaxed plan, dist_φ = {dist_phi:g}"
        handles.append(Line2D([], [], ls="--", color="tab:orange", label=label))
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    n = len(xy)
    if n >= 2:
        seg = np.stack([xy[:-1], xy[1:]], axis=1)
        lc = LineCollection(seg, cmap="viridis", lw=2.0, zorder=4)
        lc.set_array(np.arange(n - 1, dtype=float))
        moving = np.flatnonzero(np.hypot(*np.diff(xy, axis=0).T) > 1e-6)
        if moving.size:  # the ramp spans the steps in which the robot moves (not a final stay)
            lc.set_clim(0, max(1, int(moving[-1])))
        ax.add_collection(lc)
        cbar = fig.colorbar(lc, ax=ax, fraction=0.035, pad=0.02)
        cbar.set_label("step (colour of the path)")
        # arrows at evenly spaced arc lengths, in the path's colour at that time
        d = np.r_[0.0, np.cumsum(np.hypot(*np.diff(xy, axis=0).T))]
        if d[-1] > 0:
            cmap = lc.get_cmap()
            for s in np.linspace(0, d[-1], _ARROWS + 2)[1:-1]:
                k = int(np.searchsorted(d, s))
                k = min(max(k, 1), n - 1)
                j = max(0, k - 3)
                if np.hypot(*(xy[k] - xy[j])) < 1e-9:
                    continue
                ax.annotate("", xy=xy[k], xytext=xy[j], zorder=5,
                            arrowprops=dict(arrowstyle="-|>", color=cmap(lc.norm(k)), lw=1.2, mutation_scale=12))
        handles.append(Line2D([], [], color=lc.get_cmap()(0.6), lw=2, label="trajectory (colour = time)"))
    if n:
        ax.plot(*xy[0], "o", mfc="none", mec="tab:green", mew=2.5, ms=13, zorder=6)  # a ring: end shows inside
        ax.plot(*xy[-1], "s", color="tab:red", ms=7, mec="k", zorder=6)
        handles += [Line2D([], [], marker="o", mfc="none", mec="tab:green", mew=2.5, ls="", label="start"),
                    Line2D([], [], marker="s", color="tab:red", mec="k", ls="", label="end")]
    if actions:  # one mark per region where actions happened: the first place, names with counts
        groups: dict[int, tuple[tuple[float, float], dict[str, int]]] = {}
        for x, y, name in actions:
            k = workspace.region_at(float(x), float(y))
            place, counts = groups.setdefault(k, ((float(x), float(y)), {}))
            counts[name] = counts.get(name, 0) + 1
        for (x, y), counts in groups.values():
            text = "\n".join(name if c == 1 else f"{name} ×{c}" for name, c in counts.items())
            ax.plot(x, y, marker="*", color="crimson", ms=14, mec="k", zorder=7)
            ax.annotate(text, (x, y), xytext=(9, -9), textcoords="offset points", fontsize=8, color="crimson",
                        fontweight="bold", va="top", zorder=10,
                        bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="crimson", lw=0.5, alpha=0.85))
        handles.append(Line2D([], [], marker="*", color="crimson", mec="k", ms=12, ls="", label="action (× times)"))
    if workspace.obstacles:
        handles.append(Patch(facecolor="0.3", edgecolor="0.1", label="obstacle"))
    if workspace.all_walls:
        handles.append(Line2D([], [], color="0.15", lw=2, label="wall"))
    # region names last, on a translucent box just above the center (where plans and starts are drawn)
    _label_regions(ax, workspace, fontsize=8)
    _frame(ax, workspace)
    lines = [title] if title else []
    if task:
        lines += textwrap.wrap(f"task: {task}", 100)
    if dist_phi is not None:
        lines.append(f"infeasible task: relaxed plan, dist_φ = {dist_phi:g} (eq. 3.9)")
    if lines:
        ax.set_title("\n".join(lines), fontsize=9)
    if handles:  # below the axes, so it hides no region or label
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=min(4, len(handles)),
                  fontsize=8, frameon=False)
    fig.tight_layout()
    save_figure(fig, path, dpi=100)


#: matplotlib's tab20 colours (a team of more than 10 robots)
_TAB20 = ["#1f77b4", "#aec7e8", "#ff7f0e", "#ffbb78", "#2ca02c", "#98df8a", "#d62728", "#ff9896", "#9467bd",
          "#c5b0d5", "#8c564b", "#c49c94", "#e377c2", "#f7b6d2", "#7f7f7f", "#c7c7c7", "#bcbd22", "#dbdb8d",
          "#17becf", "#9edae5"]

#: at most this many robots' tasks are listed under a team figure's title
TITLE_TASKS = 4


def team_title_lines(title: str, tasks: dict[str, str]) -> list[str]:
    """The title lines of a team figure: ``title``, then each robot's task when there are at most
    :data:`TITLE_TASKS`, else one line counting them (a 15-robot title stays two lines).

    >>> team_title_lines("t", {f"r{i}": "[]<>a" for i in range(15)})
    ['t', '15 robots, 1 distinct tasks (see the scenario file)']
    """
    lines = [title] if title else []
    if len(tasks) <= TITLE_TASKS:
        for name, formula in tasks.items():
            lines += textwrap.wrap(f"{name}: {formula}", 110)
    else:
        lines.append(f"{len(tasks)} robots, {len(set(tasks.values()))} distinct tasks (see the scenario file)")
    return lines


def plot_team_trajectories(
    workspace: Workspace,
    xys: dict[str, np.ndarray],
    path: str,
    *,
    title: str = "",
    tasks: dict[str, str] | None = None,
    outcomes: dict[str, str] | None = None,
) -> None:
    """Write a PNG of ``workspace`` with one (T, 2) trajectory per robot (a colour each, arrows
    for the direction of travel, a ring at the start and a square at the end). ``tasks`` (robot ->
    formula) are listed under the title when there are at most :data:`TITLE_TASKS` of them (else
    the title says how many, so a large team's title stays short); ``outcomes`` (robot -> e.g.
    ``"12 accepting visits"`` or ``"violated"``) label each robot in the legend below the axes.
    Raises MissingDependencyError without matplotlib."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.lines import Line2D
        from matplotlib.patches import Patch
    except ImportError as exc:
        raise MissingDependencyError('matplotlib is needed for plots: pip install "ltl-envs[plots]"') from exc

    xmin, ymin, xmax, ymax = workspace.bounds
    width = 9.0
    legend_rows = math.ceil((len(xys) + 3) / (3 if outcomes else 6))
    title_rows = 1 + min(len(tasks or {}), TITLE_TASKS)
    fig = Figure(figsize=(width, max(3.5, 0.72 * width * (ymax - ymin) / (xmax - xmin) + 1.2
                                     + 0.2 * legend_rows + 0.15 * title_rows)))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    _draw_workspace(ax, workspace)
    handles: list = []
    # tab10 up to 10 robots, tab20 beyond (a colour each up to 20)
    palette = [f"C{i}" for i in range(10)] if len(xys) <= 10 else _TAB20
    for i, (name, xy) in enumerate(xys.items()):
        color = palette[i % len(palette)]
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        ax.plot(xy[:, 0], xy[:, 1], color=color, lw=1.8, alpha=0.9, zorder=4)
        d = np.r_[0.0, np.cumsum(np.hypot(*np.diff(xy, axis=0).T))] if len(xy) > 1 else np.zeros(1)
        if d[-1] > 0:
            for s in np.linspace(0, d[-1], _ARROWS + 2)[1:-1]:
                k = min(max(int(np.searchsorted(d, s)), 1), len(xy) - 1)
                j = max(0, k - 3)
                if np.hypot(*(xy[k] - xy[j])) > 1e-9:
                    ax.annotate("", xy=xy[k], xytext=xy[j], zorder=5,
                                arrowprops=dict(arrowstyle="-|>", color=color, lw=1.2, mutation_scale=12))
        if len(xy):
            ax.plot(*xy[0], "o", mfc="none", mec=color, mew=2.5, ms=13, zorder=6)
            ax.plot(*xy[-1], "s", color=color, ms=7, mec="k", zorder=6)
        label = f"{name}: {outcomes[name]}" if outcomes and name in outcomes else name
        handles.append(Line2D([], [], color=color, lw=2, label=label))
    handles += [Line2D([], [], marker="o", mfc="none", mec="0.3", mew=2.5, ls="", label="start"),
                Line2D([], [], marker="s", color="0.6", mec="k", ls="", label="end")]
    if workspace.obstacles:
        handles.append(Patch(facecolor="0.3", edgecolor="0.1", label="obstacle"))
    _label_regions(ax, workspace, fontsize=7)
    _frame(ax, workspace)
    lines = team_title_lines(title, tasks or {})
    if lines:
        ax.set_title("\n".join(lines), fontsize=8)
    ncol = min(3 if outcomes else 6, len(handles))
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=ncol,
              fontsize=7 if len(handles) > 8 else 8, frameon=False)
    fig.tight_layout()
    save_figure(fig, path, dpi=100, tight=True)  # the legend below the axes included
