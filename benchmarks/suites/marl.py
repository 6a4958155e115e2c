"""Shared-parameter PPO (SuperSuit + stable-baselines3) on a team env, raw and shaped, against the team planner.

``python -m benchmarks marl --env NAME --budget AGENT_STEPS --seeds S... --episodes E --json OUT``

For every method (``--methods``: ``raw``, ``team_product`` = :class:`planners.shaping.TeamProductShaping`,
``automaton`` = :class:`ltl_envs.multiagent.AutomatonShaping`) and seed, one SB3 ``PPO("MlpPolicy")``
network acts for every agent, trained by PettingZoo's documented recipe
(:mod:`benchmarks.team_learning`: SuperSuit's ``pettingzoo_env_to_vec_env_v1`` and
``concat_vec_envs_v1`` with ``--num-vec-envs`` copies, the observation flattened, padded and
given the agent-id one-hot) for ``--budget`` agent-steps. Every ``--eval-every`` agent-steps its
mean action runs ``--episodes`` evaluation episodes on the unshaped env with seeds ``--eval-seed``,
``--eval-seed`` + 1, …; each episode's ``team_task`` (the env's score, issue 20) gives team
success, per-agent success (the fraction of agents that succeeded), the task cost
(``task_cost_steps_sum``, mean over the episodes where every agent's cost is defined) and
robot-robot collisions (contact onsets). :class:`planners.agents.TeamPlannerAgent` runs the same
episodes (same seeds) as the reference line.

Outputs: ``--json`` (one row per (seed, method) with ``seed, method, team_success, agent_success,
task_cost, collisions, planner_team_success`` and the run's figures, from its last evaluation),
``<out>/marl.csv`` (every evaluation: the learning curves; also appended to
``<out>/marl.partial.csv`` as they are made) and ``<out>/marl_<env>.png`` (team success,
per-agent success, task cost and collisions over agent-steps, the planner dashed); tqdm
progress bars. All files are written atomically. ``--from-csv A.csv B.csv ...`` trains nothing: it
merges the curve CSVs of earlier runs (``marl.csv`` or ``marl.partial.csv``, e.g. one run per
seed or method) into one table of each run's last evaluation and one PNG per env in ``--out``. Needs the ``marl`` extra:
``pip install "ltl-envs[marl]"``.

Example (the CI smoke run)::

    python -m benchmarks marl --env team_grid_v0 --budget 96 --n-steps 8 --eval-every 96 \\
        --episodes 1 --max-cycles 20 --json /tmp/marl/marl.json --out /tmp/marl
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.harness import Table, atomic_path, atomic_write, check_outputs, header, save_figure, stems
from benchmarks.learning import evaluate_every
from benchmarks.team_learning import TEAM_METHODS, evaluation_env, model_actions, require_marl, team_vec_env
from ltl_envs.errors import ParameterError, UnknownNameError, did_you_mean

__all__ = ["main", "evaluate_team", "team_figures", "plot_team_curves", "read_curves", "COLUMNS"]

#: the CSV's columns (one row per evaluation)
COLUMNS = ["env", "method", "seed", "timesteps", "wall_s", "episodes", "team_success", "agent_success", "task_cost",
           "cost_defined", "collisions", "gamma", "shaping_gamma", "shaping_scale", "agent_success_by"]
#: columns a ``--from-csv`` file may lack (written by later versions)
_OPTIONAL = ("agent_success_by",)
_FIGS = ("team_success", "agent_success", "task_cost", "collisions")


def evaluate_team(name: str, seeds: list[int], *, model=None, planner: bool = False,
                  max_cycles: int | None = None, env_kwargs: dict | None = None) -> list[dict]:
    """The ``team_task`` of one episode per seed on the unshaped env: the shared-parameter
    ``model``'s mean actions, or (``planner=True``) :class:`planners.agents.TeamPlannerAgent`'s."""
    from planners.agents import TeamPlannerAgent

    env = evaluation_env(name, max_cycles=max_cycles, **(env_kwargs or {}))
    raw = env.unwrapped
    out = []
    try:
        agent = TeamPlannerAgent(raw) if planner else None
        for seed in seeds:
            succeeded: dict[str, bool] = {}
            if planner:
                obs, infos = raw.reset(seed=int(seed))
                agent.reset(obs, infos)
                while raw.agents:
                    obs, _r, _te, _tr, infos = raw.step(agent.act(obs, infos))
                    succeeded.update({a: bool(i["is_success"]) for a, i in infos.items() if "is_success" in i})
            else:
                obs, infos = env.reset(seed=int(seed))
                while env.agents:
                    obs, _r, _te, _tr, infos = env.step(model_actions(model, env, obs))
                    succeeded.update({a: bool(i["is_success"]) for a, i in infos.items() if "is_success" in i})
            out.append({**raw.team_task(),
                        "agent_succeeded": {a: succeeded.get(a, False) for a in raw.possible_agents}})
    finally:
        env.close()
    return out


def team_figures(episodes: list[dict]) -> dict[str, float]:
    """Means over episodes: ``team_success``, ``agent_success`` (fraction of agents), ``task_cost``
    (``task_cost_steps_sum`` where defined, NaN if never), ``cost_defined``, ``collisions``, and
    ``agent_success_by`` (each agent's success rate, ``"r0=1.00 r1=0.00"``: which agent fails)."""
    costs = [e["task_cost_steps_sum"] for e in episodes if e["task_cost_steps_sum"] is not None]
    n = len(episodes)
    return {"team_success": float(np.mean([e["team_success"] for e in episodes])) if n else math.nan,
            "agent_success": float(np.mean([e["agents_succeeded"] / e["n_agents"] for e in episodes])) if n else math.nan,
            "task_cost": float(np.mean(costs)) if costs else math.nan,
            "cost_defined": len(costs) / n if n else math.nan,
            "collisions": float(np.mean([e["collisions"] for e in episodes])) if n else math.nan,
            "agent_success_by": " ".join(f"{a}={np.mean([e['agent_succeeded'][a] for e in episodes]):.2f}"
                                         for a in (episodes[0].get("agent_succeeded") or {})) if n else ""}


def _row(args, method: str, seed: Any, steps: int, wall: float, episodes: list[dict]) -> dict:
    shaped = method not in ("raw", "planner")
    sg = args.gamma if args.shaping_gamma is None else args.shaping_gamma
    return {"env": args.env, "method": method, "seed": seed, "timesteps": int(steps), "wall_s": round(wall, 1),
            "episodes": len(episodes), **team_figures(episodes),
            "gamma": args.gamma if method != "planner" else "-", "shaping_gamma": sg if shaped else "-",
            "shaping_scale": args.shaping_scale if shaped else "-"}


def _append_partial(args, row: dict) -> None:
    path = args.out / "marl.partial.csv"
    old = path.read_text(encoding="utf-8") if path.exists() else ""
    with atomic_path(path) as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
        fh.write(old)
        w = csv.DictWriter(fh, COLUMNS)
        if not old:
            w.writeheader()
        w.writerow(row)


def _train(args, method: str, seed: int, eval_seeds: list[int], rows: list) -> dict:
    """One PPO run; its evaluations are appended to ``rows``; returns its last one."""
    import torch
    from stable_baselines3 import PPO
    from tqdm import tqdm

    torch.set_num_threads(args.threads)
    sg = args.gamma if args.shaping_gamma is None else args.shaping_gamma
    venv = team_vec_env(args.env, method, num_vec_envs=args.num_vec_envs, gamma=sg, scale=args.shaping_scale,
                        max_cycles=args.max_cycles, **args.env_kwargs)
    batch = min(args.batch_size, args.n_steps * venv.num_envs)
    model = PPO("MlpPolicy", venv, n_steps=args.n_steps, batch_size=batch, gamma=args.gamma, ent_coef=args.ent_coef,
                learning_rate=args.lr, seed=seed, device="cpu", verbose=0)
    t0 = time.perf_counter()

    def record(steps: int) -> None:
        eps = evaluate_team(args.env, eval_seeds, model=model, max_cycles=args.max_cycles, env_kwargs=args.env_kwargs)
        row = _row(args, method, seed, steps, time.perf_counter() - t0, eps)
        rows.append(row)
        _append_partial(args, row)
        bar.set_postfix(team=f"{row['team_success']:.2f}", agent=f"{row['agent_success']:.2f}")

    def evaluation_due(timesteps: int) -> bool:
        record(timesteps)
        return args.stop_success is None or rows[-1]["team_success"] < args.stop_success

    with tqdm(total=args.budget, desc=f"{args.env} {method} s{seed}", unit="agent-step", dynamic_ncols=True,
              mininterval=5.0) as bar:
        record(0)
        model.learn(total_timesteps=args.budget, callback=evaluate_every(bar, args.eval_every, evaluation_due))
        if rows[-1]["timesteps"] < model.num_timesteps:
            record(model.num_timesteps)
    venv.close()
    return rows[-1]


def plot_team_curves(rows: list[dict], out: Path) -> list[Path]:
    """One PNG per env of ``rows`` (``<out>/marl_<env>.png``): the four figures over agent-steps,
    per method the mean over the seeds evaluated at that step (a run stopped early contributes up
    to its last evaluation), the planner's as dashed lines; the paths written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import EngFormatter

    paths = []
    envs = sorted({r["env"] for r in rows})
    names = stems(envs)
    for env in envs:
        fig, axes = plt.subplots(1, 4, figsize=(16, 3.8))
        sel = [r for r in rows if r["env"] == env]
        methods = [m for m in TEAM_METHODS if any(r["method"] == m for r in sel)]
        for m in methods:
            mine = [r for r in sel if r["method"] == m]
            steps = sorted({r["timesteps"] for r in mine})
            for ax, key in zip(axes, _FIGS):
                ys = [_mean([r[key] for r in mine if r["timesteps"] == s]) for s in steps]
                seeds = ",".join(sorted({str(r["seed"]) for r in mine}))
                ax.plot(steps, ys, marker="o", ms=3, label=f"PPO {m} (seeds {seeds})")
        ref = [r for r in sel if r["method"] == "planner"]
        for ax, key in zip(axes, _FIGS):
            if ref and not math.isnan(ref[0][key]):
                ax.axhline(ref[0][key], color="k", ls="--", lw=1, label="team planner")
            ax.set_title(key.replace("_", " "))
            ax.set_xlabel("agent-steps")
            ax.xaxis.set_major_formatter(EngFormatter())
        axes[0].legend(fontsize=8)
        fig.suptitle(f"{env}: shared-parameter PPO vs the team planner (evaluation on the unshaped env)")
        fig.tight_layout()
        path = out / f"marl_{names[env]}.png"
        save_figure(fig, path)
        plt.close(fig)
        paths.append(path)
    return paths


def _mean(vals) -> float:
    vals = [v for v in vals if not (isinstance(v, float) and math.isnan(v))]
    return float(np.mean(vals)) if vals else math.nan


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m benchmarks marl", description=__doc__.splitlines()[0])
    p.add_argument("--env", default="team_grid_v0", help="a built-in team env (ltl_envs.multiagent.NAMES)")
    p.add_argument("--env-kwargs", type=json.loads, default={},
                   help='JSON keyword arguments of the env, e.g. \'{"n_robots": 3}\' (default none)')
    p.add_argument("--methods", nargs="+", default=["raw", "team_product"], choices=TEAM_METHODS)
    p.add_argument("--budget", type=int, default=200_000, help="agent-steps per run (default %(default)s)")
    p.add_argument("--seeds", type=int, nargs="+", default=[0])
    p.add_argument("--episodes", type=int, default=10, help="evaluation episodes (default %(default)s)")
    p.add_argument("--eval-every", type=int, default=50_000, help="agent-steps between evaluations")
    p.add_argument("--eval-seed", type=int, default=1000, help="seed of the first evaluation episode")
    p.add_argument("--num-vec-envs", type=int, default=4, help="copies of the team env (SuperSuit concat)")
    p.add_argument("--n-steps", type=int, default=256, help="PPO rollout length per vector slot")
    p.add_argument("--batch-size", type=int, default=256)
    p.add_argument("--lr", type=float, default=3e-4)
    p.add_argument("--ent-coef", type=float, default=0.0)
    p.add_argument("--gamma", type=float, default=0.99, help="PPO discount (default %(default)s)")
    p.add_argument("--shaping-gamma", type=float, default=None, help="γ of F (default: --gamma)")
    p.add_argument("--shaping-scale", type=float, default=1.0, help="Φ is multiplied by it")
    p.add_argument("--stop-success", type=float, default=None,
                   help="stop a run at its first evaluation whose team success reaches this")
    p.add_argument("--max-cycles", type=int, default=None, help="override the env's episode limit (reported)")
    p.add_argument("--threads", type=int, default=1, help="torch threads")
    p.add_argument("--json", type=Path, default=None, help="the rows' JSON (default <out>/marl.json)")
    p.add_argument("--out", type=Path, default=Path("results"))
    p.add_argument("--from-csv", type=Path, nargs="+", default=None,
                   help="no training: merge the curve CSVs of earlier runs into one table and set of curves")
    return p


def read_curves(paths: list[Path]) -> list[dict]:
    """The rows of earlier runs' curve CSVs (:data:`COLUMNS`), typed; a file without those columns
    is a :class:`~ltl_envs.errors.ParameterError` naming it. A planner row repeated across files
    (every run evaluates it on the same seeds) is kept once per env."""
    rows, planners = [], set()
    for path in paths:
        try:
            with open(path, newline="", encoding="utf-8") as fh:
                reader = csv.DictReader(fh)
                missing = [c for c in COLUMNS if c not in (reader.fieldnames or []) and c not in _OPTIONAL]
                if missing:
                    raise ParameterError(f"--from-csv {str(path)!r}: not a marl CSV: it lacks {', '.join(missing)}")
                for line, rec in enumerate(reader, start=2):
                    try:
                        row = {"agent_success_by": "", **rec, "timesteps": int(rec["timesteps"]), "wall_s": float(rec["wall_s"]),
                               "episodes": int(rec["episodes"]),
                               **{k: float(rec[k]) for k in (*_FIGS, "cost_defined")}}
                    except ValueError as exc:
                        raise ParameterError(f"--from-csv {str(path)!r}, line {line}: {exc}") from None
                    if row["method"] == "planner":
                        if row["env"] in planners:
                            continue
                        planners.add(row["env"])
                    rows.append(row)
        except OSError as exc:
            raise ParameterError(f"--from-csv {str(path)!r}: cannot be read ({exc.strerror or exc})") from None
    return rows


def _summary(rows: list[dict]) -> None:
    """Print each run's last evaluation (and the planner's) as a table."""
    table = Table(["env", "method", "seed", "steps", "team succ", "agent succ", "task cost", "collisions", "wall s"],
                  widths=[16, 14, 6, 10, 10, 11, 11, 11, 8])
    print()
    table.print_header()
    runs: dict[tuple, dict] = {}
    for r in rows:
        key = (r["env"], r["method"], str(r["seed"]))
        if key not in runs or r["timesteps"] >= runs[key]["timesteps"]:
            runs[key] = r
    order = {m: k for k, m in enumerate(("planner",) + TEAM_METHODS)}
    for key in sorted(runs, key=lambda k: (k[0], order.get(k[1], 9), k[2])):
        r = runs[key]
        table.add([r["env"], r["method"], r["seed"], r["timesteps"], r["team_success"], r["agent_success"],
                   r["task_cost"], r["collisions"], r["wall_s"]])


def _check_args(args) -> None:
    from ltl_envs.multiagent import NAMES

    if args.env not in NAMES:
        raise UnknownNameError(f"--env: no team env {args.env!r}{did_you_mean(args.env, NAMES)} "
                               f"(one of {', '.join(NAMES)})")
    if not isinstance(args.env_kwargs, dict):
        raise ParameterError(f"--env-kwargs must be a JSON object, got {args.env_kwargs!r}")
    for flag, value, low in (("--budget", args.budget, 1), ("--episodes", args.episodes, 1),
                             ("--eval-every", args.eval_every, 1), ("--eval-seed", args.eval_seed, 0),
                             ("--num-vec-envs", args.num_vec_envs, 1), ("--n-steps", args.n_steps, 2),
                             ("--batch-size", args.batch_size, 2), ("--threads", args.threads, 1)):
        if value < low:
            raise ParameterError(f"{flag} must be >= {low}, got {value}")
    if args.max_cycles is not None and args.max_cycles < 1:
        raise ParameterError(f"--max-cycles must be >= 1, got {args.max_cycles}")
    if any(s < 0 for s in args.seeds) or len(set(args.seeds)) != len(args.seeds):
        raise ParameterError(f"--seeds must be distinct integers >= 0, got {args.seeds}")
    if not (math.isfinite(args.lr) and args.lr > 0):
        raise ParameterError(f"--lr must be a finite number > 0, got {args.lr}")
    if not (math.isfinite(args.ent_coef) and args.ent_coef >= 0):
        raise ParameterError(f"--ent-coef must be a finite number >= 0, got {args.ent_coef}")
    sg = args.gamma if args.shaping_gamma is None else args.shaping_gamma
    for flag, value in (("--gamma", args.gamma), ("--shaping-gamma", sg)):
        if not (math.isfinite(value) and 0 < value <= 1):
            raise ParameterError(f"{flag} must be in (0, 1], got {value}")
    if not (math.isfinite(args.shaping_scale) and args.shaping_scale > 0):
        raise ParameterError(f"--shaping-scale must be a finite number > 0, got {args.shaping_scale}")
    if args.stop_success is not None and not 0 <= args.stop_success <= 1:
        raise ParameterError(f"--stop-success must be in [0, 1], got {args.stop_success}")


def _jsonable(x):
    return None if isinstance(x, float) and not math.isfinite(x) else x


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.from_csv:
        check_outputs({f"--from-csv #{k + 1}": p for k, p in enumerate(args.from_csv)}, {"--out": args.out},
                      folders=["--out"])
        rows = read_curves(args.from_csv)
        print(header("marl"))
        _summary(rows)
        print(f"\ncurves {', '.join(str(p) for p in plot_team_curves(rows, args.out))}")
        return 0
    _check_args(args)
    json_path = args.json or args.out / "marl.json"
    csv_path = args.out / "marl.csv"
    check_outputs({}, {"--json": json_path, "<out>/marl.csv": csv_path,
                       "<out>/marl.partial.csv": args.out / "marl.partial.csv", "--out": args.out}, folders=["--out"])
    require_marl()
    from ltl_envs.multiagent import parallel_env

    parallel_env(args.env, **args.env_kwargs).close()  # the env's own keywords, checked by the env
    for p in (args.out, json_path.parent):
        try:
            p.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ParameterError(f"{str(p)!r}: cannot create it ({exc.strerror or exc})") from None
    print(header("marl", seed=args.seeds[0]))
    print(f"env {args.env} {json.dumps(args.env_kwargs) if args.env_kwargs else ''}, budget {args.budget} agent-steps, seeds {args.seeds}, "
          f"methods {args.methods}, {args.num_vec_envs} vector copies, n_steps {args.n_steps}, gamma {args.gamma}, "
          f"shaping gamma {args.shaping_gamma or args.gamma} scale {args.shaping_scale}, eval every "
          f"{args.eval_every} on {args.episodes} episodes", flush=True)
    eval_seeds = [args.eval_seed + k for k in range(args.episodes)]
    rows: list[dict] = []
    t0 = time.perf_counter()
    planner = _row(args, "planner", "-", 0, 0.0, evaluate_team(args.env, eval_seeds, planner=True,
                                                                max_cycles=args.max_cycles,
                                                                env_kwargs=args.env_kwargs))
    planner["wall_s"] = round(time.perf_counter() - t0, 1)
    rows.append(planner)
    _append_partial(args, planner)
    results = []
    for method in args.methods:
        for seed in args.seeds:
            last = _train(args, method, seed, eval_seeds, rows)
            results.append({"env": args.env, "seed": seed, "method": method,
                            **{k: _jsonable(last[k]) for k in _FIGS}, "cost_defined": _jsonable(last["cost_defined"]),
                            "agent_success_by": last["agent_success_by"],
                            "planner_team_success": planner["team_success"],
                            "planner_agent_success": planner["agent_success"],
                            "planner_task_cost": _jsonable(planner["task_cost"]),
                            "planner_collisions": planner["collisions"], "timesteps": last["timesteps"],
                            "episodes": args.episodes, "eval_seeds": eval_seeds, "wall_s": last["wall_s"],
                            "max_cycles": args.max_cycles})
            atomic_write(json_path, json.dumps(results, indent=1))
    with atomic_path(csv_path) as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, COLUMNS)
        w.writeheader()
        w.writerows(rows)
    atomic_write(json_path, json.dumps(results, indent=1))
    pngs = plot_team_curves(rows, args.out)
    _summary(rows)
    print(f"\nJSON {json_path}; CSV {csv_path}; curves {', '.join(str(p) for p in pngs)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
