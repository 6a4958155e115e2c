"""Figures of ``benchmarks report`` (matplotlib, Agg), each drawn only when the store has its data.

- :func:`metric_bars` — per env configuration, one panel per metric, one bar per agent
  configuration: the mean over the seeds with its 95% interval as error bar: Wilson for rates
  (``is_success``, ``violation``, ``*_rate``; within [0, 1]), Student t otherwise (none for a
  single seed).
- :func:`pareto_figures` — per env configuration and planner family (an agent's kwargs other than
  α and β), the mean (cost_τ, dist_φ) of each α/β configuration (eq. 3.8–3.9; summed over a team's
  robots), the non-dominated ones joined: the candidates of thesis Fig. 3.x / 4.4. Needs at least
  two α/β configurations.
- :func:`plan_history_figures` — per env configuration, the total plan cost of every online job
  over time (``metrics.plan_history``, thesis Fig. 4.9), a step line per job.
- :func:`scaling_figures` — per env (id or name, any kwargs) and agent configuration, plan
  seconds and peak memory against product states, log-log, each job a dot and the per
  configuration means joined. Needs at least two distinct product sizes. ``peak_mem_mb`` is what
  the sweep stores: the worker process's RSS high-water mark, which includes the worker's
  earlier jobs (``benchmarks.sweep.jobs``).

Every function returns the paths it wrote, each written atomically
(:func:`benchmarks.harness.atomic_path`). A figure's file name is made from its group's label by
:func:`benchmarks.harness.stems`: the label itself (spaces as ``_``) when it holds only ``[A-Za-z0-9_.=+ -]``, is
short and no other group of the figure kind reads the same; otherwise a sanitised stem plus a
hash of the full label (:func:`benchmarks.harness.safe_stem`), so names are unique per group
whatever the keys hold, and never embed a path.
"""

from __future__ import annotations

import hashlib
import re
from collections import defaultdict
from pathlib import Path
from typing import Iterable, Mapping, Sequence

from benchmarks.harness import check_outputs, save_figure, stems
from benchmarks.report.stats import Summary, config_label, is_rate, mean_ci, natural_key, pareto_front, short_value
from benchmarks.report.store import Job

__all__ = ["metric_bars", "pareto_figures", "plan_history_figures", "scaling_figures", "slug", "PARETO_KEYS"]



#: the agent kwargs a Pareto sweep varies
PARETO_KEYS = ("alpha", "beta")


def slug(text: str, limit: int = 80) -> str:
    """A file-name-safe form of a label; long labels are cut and keep a short hash.

    >>> slug('planner alpha=10 beta={"r4":0.0}')
    'planner_alpha=10_beta=_r4_0.0'
    """
    s = re.sub(r"[^A-Za-z0-9_.=+-]+", "_", text).strip("_") or "x"
    if len(s) > limit:
        s = s[:limit].rstrip("_") + "-" + hashlib.sha1(text.encode()).hexdigest()[:8]
    return s


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path, protect: Mapping[str, Path]) -> Path:
    """Write ``fig`` to ``path`` atomically, unless ``path`` is one of ``protect`` (the command's
    inputs and other outputs, by option name)."""
    try:
        check_outputs(protect, {"figure": path})
        fig.tight_layout()
        save_figure(fig, path)
    finally:
        _pyplot().close(fig)
    return path


def _done(jobs: Iterable[Job]) -> list[Job]:
    return [j for j in jobs if j.status == "done"]


def _by(jobs: Iterable[Job], key) -> dict:
    out: dict = defaultdict(list)
    for j in jobs:
        out[key(j)].append(j)
    return out


def env_label(j: Job) -> str:
    return j.env_label


def agent_label(j: Job) -> str:
    return j.agent_label


def _err(summaries: Sequence[Summary]) -> list[list[float]]:
    """Matplotlib's ``[[below...], [above...]]`` error lengths (Wilson intervals are asymmetric)."""
    below = [0.0 if s.low is None else s.mean - s.low for s in summaries]
    above = [0.0 if s.high is None else s.high - s.mean for s in summaries]
    return [below, above]


def metric_bars(jobs: Sequence[Job], metrics: Sequence[str], out: Path, protect: Mapping[str, Path] = {}) -> list[Path]:
    """``bars_<env>.png`` for every env configuration with at least one done job having one of
    ``metrics`` (module docstring)."""
    written = []
    by_env = _by(_done(jobs), env_label)
    names_of = stems(by_env)
    for env, env_jobs in sorted(by_env.items(), key=lambda kv: natural_key(kv[0])):
        agents = _by(env_jobs, agent_label)
        names = sorted(agents, key=natural_key)
        panels = []
        for m in metrics:
            sums = [mean_ci((j.metrics.get(m) for j in agents[a]), rate=is_rate(m)) for a in names]
            if any(s.n for s in sums):
                panels.append((m, sums))
        if not panels:
            continue
        plt = _pyplot()
        cols = min(3, len(panels))
        rows = -(-len(panels) // cols)
        fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.6 * rows), squeeze=False)
        x = list(range(len(names)))
        for ax, (m, sums) in zip(axes.flat, panels):
            heights = [0.0 if s.mean is None else s.mean for s in sums]
            ax.bar(x, heights, yerr=_err(sums), capsize=4, color="tab:blue", alpha=0.8)
            for k, s in enumerate(sums):
                if s.n == 0:
                    ax.annotate("n/a", (k, 0), ha="center", va="bottom", fontsize=7)
                elif s.n == 1:
                    ax.annotate("n=1", (k, heights[k]), ha="center", va="bottom", fontsize=7)
            ax.set_xticks(x)
            ax.set_xticklabels(names, rotation=30, ha="right", fontsize=7)
            ax.set_title(m, fontsize=9)
        for ax in list(axes.flat)[len(panels):]:
            ax.axis("off")
        fig.suptitle(f"{env}: mean over seeds, 95% CI (rates: Wilson; others: Student t)", fontsize=10)
        written.append(_save(fig, out / f"bars_{names_of[env]}.png", protect))
    return written


def _pareto_family(j: Job) -> tuple[str, str]:
    rest = {k: v for k, v in j.agent_kwargs.items() if k not in PARETO_KEYS}
    return env_label(j), config_label(j.agent, rest)


def _ab_label(j: Job) -> str:
    parts = []
    if "alpha" in j.agent_kwargs:
        parts.append(f"α={short_value(j.agent_kwargs['alpha'])}")
    if "beta" in j.agent_kwargs:
        beta = j.agent_kwargs["beta"]
        text = ",".join(f"{k}:{short_value(v)}" for k, v in sorted(beta.items())) if isinstance(beta, dict) \
            else short_value(beta)
        parts.append(f"β={{{text}}}")
    return " ".join(parts)


def pareto_points(jobs: Sequence[Job]) -> dict[tuple[str, str], list[tuple[str, Summary, Summary]]]:
    """Family -> ``[(α/β label, cost_τ summary, dist_φ summary)]`` of the done jobs with both
    metrics and an ``alpha`` or ``beta`` kwarg; only families with at least two configurations."""
    fams: dict = defaultdict(lambda: defaultdict(list))
    for j in _done(jobs):
        if not any(k in j.agent_kwargs for k in PARETO_KEYS):
            continue
        if j.metrics.get("cost_tau") is None or j.metrics.get("dist_phi") is None:
            continue
        fams[_pareto_family(j)][_ab_label(j)].append(j)
    out = {}
    for fam, configs in fams.items():
        if len(configs) < 2:
            continue
        out[fam] = [(lab, mean_ci(j.metrics["cost_tau"] for j in js), mean_ci(j.metrics["dist_phi"] for j in js))
                    for lab, js in sorted(configs.items(), key=lambda kv: natural_key(kv[0]))]
    return out


def pareto_figures(jobs: Sequence[Job], out: Path, protect: Mapping[str, Path] = {}) -> list[Path]:
    """``pareto_<env>_<agent>.png`` per family of :func:`pareto_points`."""
    written = []
    points = pareto_points(jobs)
    names_of = stems(f"{env} {agent}" for env, agent in points)
    for (env, agent), pts in sorted(points.items()):
        plt = _pyplot()
        xy = [(c.mean, d.mean) for _, c, d in pts]
        front = pareto_front(xy)
        fig, ax = plt.subplots(figsize=(6.5, 5))
        ax.errorbar([p[0] for p in xy], [p[1] for p in xy], xerr=_err([c for _, c, _ in pts]),
                    yerr=_err([d for _, _, d in pts]), fmt="o", color="0.6", ecolor="0.8", capsize=3,
                    label="α/β configurations")
        ax.plot([xy[i][0] for i in front], [xy[i][1] for i in front], "o-", color="tab:red", zorder=3,
                label="non-dominated (Pareto front)")
        ax.margins(0.15)
        at: dict = defaultdict(list)  # configurations with the same means share one annotation
        for (lab, _, _), p in zip(pts, xy):
            at[p].append(lab)
        for (x, y), labs in at.items():
            text = "\n".join(labs[:4] + ([f"+{len(labs) - 4} more"] if len(labs) > 4 else []))
            ax.annotate(text, (x, y), textcoords="offset points", xytext=(4, 4), fontsize=6)
        ax.set_xlabel("cost_τ (plan cost, eq. 3.8)")
        ax.set_ylabel("dist_φ (violation distance, eq. 3.9)")
        ax.set_title(f"{env}\n{agent}: cost_τ vs dist_φ over α/β", fontsize=9)
        ax.legend(fontsize=7)
        written.append(_save(fig, out / f"pareto_{names_of[env + ' ' + agent]}.png", protect))
    return written


def plan_history_figures(jobs: Sequence[Job], out: Path, protect: Mapping[str, Path] = {}) -> list[Path]:
    """``plan_history_<env>.png`` per env configuration with online jobs (a non-empty
    ``plan_history``)."""
    written = []
    online = _by([j for j in _done(jobs) if j.plan_history], env_label)
    names_of = stems(online)
    for env, env_jobs in sorted(online.items()):
        plt = _pyplot()
        fig, ax = plt.subplots(figsize=(6, 4))
        colors = {a: f"C{k % 10}" for k, a in enumerate(sorted({agent_label(j) for j in env_jobs}, key=natural_key))}
        labelled = set()
        for j in sorted(env_jobs, key=lambda j: (agent_label(j), j.seed if j.seed is not None else -1, j.key)):
            a = agent_label(j)
            ts, cs = zip(*j.plan_history)
            ax.step(ts, cs, where="post", marker=".", color=colors[a], alpha=0.7,
                    label=None if a in labelled else a)
            labelled.add(a)
        ax.set_xlabel("time since start (s)")
        ax.set_ylabel("total plan cost")
        ax.set_title(f"{env}: plan cost over time (online, Fig. 4.9)", fontsize=9)
        ax.legend(fontsize=7)
        written.append(_save(fig, out / f"plan_history_{names_of[env]}.png", protect))
    return written


SCALING_METRICS = (("plan_seconds", "plan time (s)"), ("peak_mem_mb", "peak memory (MB)"))


def scaling_series(jobs: Sequence[Job]) -> dict[str, dict[str, dict[str, list[tuple[float, float]]]]]:
    """env -> agent label -> metric -> sorted ``[(mean product states, mean metric)]`` per env
    configuration, for the done jobs with positive values (log axes); kept only where a series
    has at least two distinct product sizes."""
    out: dict = {}
    done = [j for j in _done(jobs) if (j.metrics.get("product_states") or 0) > 0]
    for env, env_jobs in _by(done, lambda j: j.env).items():
        for agent, ajobs in _by(env_jobs, agent_label).items():
            for m, _ in SCALING_METRICS:
                pts = []
                for _cfg, cjobs in _by([j for j in ajobs if (j.metrics.get(m) or 0) > 0], env_label).items():
                    pts.append((mean_ci(j.metrics["product_states"] for j in cjobs).mean,
                                mean_ci(j.metrics[m] for j in cjobs).mean))
                if len({x for x, _ in pts}) >= 2:
                    out.setdefault(env, {}).setdefault(agent, {})[m] = sorted(pts)
    return out


def _label_short_log_axis(ax) -> None:
    """Five labelled, evenly spaced (in log) ticks on a log y axis spanning less than a decade,
    which matplotlib would leave with one label or none."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator

    low, high = ax.get_ylim()
    if low > 0 and high / low < 10:
        ax.yaxis.set_major_locator(FixedLocator([low * (high / low) ** (k / 4) for k in range(5)]))
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:.3g}"))
        ax.yaxis.set_minor_locator(NullLocator())


def scaling_figures(jobs: Sequence[Job], out: Path, protect: Mapping[str, Path] = {}) -> list[Path]:
    """``scaling_<env>.png`` per env of :func:`scaling_series`: one log-log panel per metric."""
    written = []
    series = scaling_series(jobs)
    done = [j for j in _done(jobs) if (j.metrics.get("product_states") or 0) > 0]
    names_of = stems(series)
    for env, agents in sorted(series.items()):
        plt = _pyplot()
        panels = [(m, lab) for m, lab in SCALING_METRICS if any(m in s for s in agents.values())]
        fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 4), squeeze=False)
        for ax, (m, lab) in zip(axes.flat, panels):
            for k, (agent, per) in enumerate(sorted(agents.items(), key=lambda kv: natural_key(kv[0]))):
                if m not in per:
                    continue
                dots = [j for j in done if j.env == env and agent_label(j) == agent and (j.metrics.get(m) or 0) > 0]
                ax.scatter([j.metrics["product_states"] for j in dots], [j.metrics[m] for j in dots],
                           s=10, color=f"C{k % 10}", alpha=0.4)
                ax.plot([x for x, _ in per[m]], [y for _, y in per[m]], "o-", color=f"C{k % 10}", label=agent)
            ax.set_xscale("log")
            ax.set_yscale("log")
            _label_short_log_axis(ax)
            ax.set_xlabel("product states")
            ax.set_ylabel(lab)
            ax.legend(fontsize=7)
            ax.grid(True, which="both", alpha=0.3)
        fig.suptitle(f"{env.split('/', 1)[-1]}: scaling (log-log)", fontsize=10)
        written.append(_save(fig, out / f"scaling_{names_of[env]}.png", protect))
    return written
