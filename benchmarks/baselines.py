"""Planner baseline vs random policy on every built-in env: satisfaction, violations, acceptance.

The main job of the README's quick start (``./dev bench``). For each registered ``ltl_envs/`` id
it runs :class:`planners.agents.PlannerAgent` (the thesis's model-checking planner executed by the
hybrid controller, Alg. 5–6; relaxed plan of Ch. 3 when the task is infeasible) and
:class:`planners.agents.RandomAgent` for a few seeded episodes each, prints one row per (env,
agent) and writes one PNG per planner trajectory (``--out``, default ``results/``).

Columns: ``sat rate`` / ``viol rate`` — fraction of episodes that ended satisfied (good prefix)
or violated (bad prefix); ``acc/1k steps`` — accepting visits per 1,000 steps (the recurrence
signal); ``1st acc steps`` — mean steps to the first accepting visit or satisfaction over the
episodes that had one (``-`` if none); ``ep steps`` — mean episode length; ``plan cost`` — the
plan's prefix + γ·suffix cost (eq. 2.10); ``dist_phi`` — the relaxed plan's violation distance
(eq. 3.9), ``-`` when the task is feasible; ``wall s`` — wall time of the row's episodes,
planning included.

Episode k uses seed ``--seed + k``. The built-in scenarios start the robot at a fixed pose and
their dynamics are deterministic, so the planner's episodes coincide; the random policy's differ
(one RNG per row, seeded with ``--seed``). ``--repeat`` is not used by this suite.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

from benchmarks._harness import Table, add_common_args, header

__all__ = ["main", "run_episode", "env_ids"]

COLUMNS = ["env id", "agent", "episodes", "sat rate", "viol rate", "acc/1k steps", "1st acc steps",
           "ep steps", "plan cost", "dist_phi", "wall s"]
WIDTHS = [36, 9, 10, 10, 11, 14, 15, 10, 11, 10, 9]


def env_ids() -> list[str]:
    """Every registered ``ltl_envs/`` Gymnasium id, sorted."""
    import gymnasium

    import ltl_envs  # noqa: F401  (registers the ids)

    return sorted(k for k in gymnasium.registry if k.startswith("ltl_envs/"))


def run_episode(env, agent, seed: int, *, max_steps: int | None = None) -> dict:
    """One episode of ``agent`` in ``env``: outcome, accepting visits, first acceptance, xy trace."""
    obs, info = env.reset(seed=seed)
    agent.reset(obs, info)
    xy = [np.asarray(obs["state"], dtype=float).reshape(-1)[:2].copy()]
    steps, visits, first = 0, 0, None
    satisfied = violation = False
    while True:
        obs, _reward, terminated, truncated, info = env.step(agent.act(obs, info))
        steps += 1
        xy.append(np.asarray(obs["state"], dtype=float).reshape(-1)[:2].copy())
        visits = int(info.get("accepting_visits", visits))
        satisfied = satisfied or bool(info.get("satisfied", False))
        violation = violation or bool(info.get("violation", False))
        if first is None and (info.get("accepting", False) or satisfied):
            first = steps
        if terminated or truncated or (max_steps is not None and steps >= max_steps):
            break
    return {"steps": steps, "visits": visits, "first": first, "satisfied": satisfied,
            "violation": violation, "xy": np.array(xy)}


def _short(env_id: str) -> str:
    return env_id.split("/", 1)[-1].replace("-v", "_v")


def _plot(env, agent, ep: dict, path: Path, title: str) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    from ltl_envs.world.plot import plot_trajectory

    plot_trajectory(env.unwrapped.scenario.workspace, ep["xy"], path, title=title,
                    plan_regions=getattr(agent, "plan_regions", None))
    return path


def _row(env_id: str, name: str, eps: list[dict], agent, wall: float) -> list:
    n = len(eps)
    total = sum(e["steps"] for e in eps)
    firsts = [e["first"] for e in eps if e["first"] is not None]
    plan = getattr(agent, "plan", None)
    cost = float(plan.cost) if plan is not None else None
    dist_phi = None
    if plan is not None and getattr(agent, "relaxed", False):
        dist_phi = float(getattr(plan, "dist_phi", float("nan")))
    return [env_id, name, n, sum(e["satisfied"] for e in eps) / n, sum(e["violation"] for e in eps) / n,
            1000.0 * sum(e["visits"] for e in eps) / max(total, 1),
            float(np.mean(firsts)) if firsts else None, total / n, cost, dist_phi, wall]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks baselines", description=__doc__.splitlines()[0])
    add_common_args(parser, seed=2014)
    parser.add_argument("--episodes", type=int, default=3, help="episodes per agent and env (default 3)")
    parser.add_argument("--ids", nargs="+", default=None, metavar="ID",
                        help="env ids to run (full 'ltl_envs/Name-v0' or just 'Name'); default: all")
    parser.add_argument("--max-steps", type=int, default=None, help="cap on episode length (default: the env's)")
    parser.add_argument("--no-plots", action="store_true", help="do not write trajectory PNGs")
    parser.add_argument("--dynamics", default=None, help="robot dynamics override, e.g. 'unicycle'")
    args = parser.parse_args(argv)
    os.environ.setdefault("MPLBACKEND", "Agg")
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

    import gymnasium

    from planners.agents import PlannerAgent, RandomAgent

    ids = env_ids()
    if args.ids:
        chosen = []
        for name in args.ids:
            full = name if name.startswith("ltl_envs/") else f"ltl_envs/{name}"
            if full not in ids and "-v" not in full:
                full = f"{full}-v0"
            if full not in ids:
                import difflib

                hint = difflib.get_close_matches(full, ids, n=1)
                extra = f"; did you mean {hint[0]!r}?" if hint else ""
                print(f"unknown env id {name!r}{extra} (registered: {', '.join(ids)})", file=sys.stderr)
                return 2
            chosen.append(full)
        ids = chosen
    if not ids:
        print("no ltl_envs/ ids are registered", file=sys.stderr)
        return 1

    print(header("baselines", args.seed))
    table = Table(COLUMNS, WIDTHS)
    table.print_header()
    written: list[Path] = []
    failures: list[str] = []
    t_all = time.perf_counter()
    kwargs = {"dynamics": args.dynamics} if args.dynamics else {}
    for env_id in ids:
        for name in ("planner", "random"):
            env = gymnasium.make(env_id, **kwargs)
            try:
                t0 = time.perf_counter()
                agent = PlannerAgent(env) if name == "planner" else RandomAgent(env, seed=args.seed)
                eps = [run_episode(env, agent, args.seed + k, max_steps=args.max_steps)
                       for k in range(args.episodes)]
                wall = time.perf_counter() - t0
            except Exception as exc:  # report and go on: one broken env must not hide the others
                failures.append(f"{env_id} {name}: {type(exc).__name__}: {exc}")
                print(f"{env_id:>36}{name:>9}   failed: {type(exc).__name__}: {exc}", flush=True)
                env.close()
                continue
            table.add(_row(env_id, name, eps, agent, wall))
            if name == "planner" and not args.no_plots:
                for k, ep in enumerate(eps):
                    path = args.out / f"{_short(env_id)}_planner_seed{args.seed + k}.png"
                    path.parent.mkdir(parents=True, exist_ok=True)
                    outcome = "satisfied" if ep["satisfied"] else "violated" if ep["violation"] else \
                        f"{ep['visits']} accepting visits"
                    try:
                        title = f"{env_id.split('/')[-1]} planner, seed {args.seed + k}: {outcome}, {ep['steps']} steps"
                        written.append(_plot(env, agent, ep, path, title))
                    except Exception as exc:
                        failures.append(f"{env_id} plot: {type(exc).__name__}: {exc}")
            env.close()
    table.write_csv(args.csv)
    print(f"total wall time {time.perf_counter() - t_all:.1f} s")
    if written:
        print(f"wrote {len(written)} trajectory figures:")
        for p in written:
            print(f"  {p}")
    if args.csv:
        print(f"wrote {args.csv}")
    if failures:
        print(f"{len(failures)} failures:", file=sys.stderr)
        for f in failures:
            print(f"  {f}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
