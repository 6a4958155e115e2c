"""Zero-shot generalisation: PPO trained on a task sampler, scored on held-out formulas beside the planner.

``python -m benchmarks zeroshot --env ID --sampler NAME --budget STEPS --seeds S... --heldout FILE...
--episodes E --json OUT`` (issue 19, the protocol of LTL2Action, GCRL-LTL and DeepLTL):

1. **Train.** For each seed, SB3 PPO (``MultiInputPolicy``) on ``--n-envs`` copies of the env made
   by :func:`benchmarks.learning.make_env` (the one recipe of ``benchmarks rl``) with
   ``task_sampler=NAME``, ``sampler_kwargs=--sampler-kwargs``, ``task_obs=--task-obs`` and
   ``feasible_only=True``: a new task (and, on ``Zones``, a new layout) every episode, optionally
   shaped by :class:`planners.shaping.ProductShaping` (``--method product``, recomputed per task and
   layout). The policy sees :data:`OBS_KEYS` only (``FilterObservation``): the ``automaton``/``marks``
   indicators number one automaton's states and mean nothing across tasks. Training progress
   (steps, steps/s, success of the training episodes so far) goes to ``<out>/zeroshot_s<seed>.log``
   and the model is saved to ``<models>/zeroshot_s<seed>.zip`` every ``--checkpoint-every`` steps.
2. **Evaluate zero-shot.** Every formula of every ``--heldout`` file (one per line, ``#`` comments)
   for ``--episodes`` episodes with the reset seeds :func:`benchmarks.episodes.episode_seeds` of the
   run's seed: the task pinned (``task=F``), so the layout of an episode depends on its seed only;
   the planner baseline (:class:`planners.agents.PlannerAgent`) runs the *same* episodes (seeds and
   layouts). Per (seed, file, formula) one row of :data:`ROW_KEYS`: success rate, mean steps of the
   successful episodes, accepting visits per 1,000 steps, violation rate, the planner's success rate
   and mean task cost (steps, eq. 2.10, :mod:`ltl_envs.envs.score`) and the cost ratio learner/planner
   (mean task cost of each over the episodes where both have one; null when none).
3. **Outputs.** ``--json OUT`` (the rows), ``<out>/zeroshot.csv``, ``<out>/zeroshot_curves.png``
   (training success against steps per seed) and ``<out>/zeroshot_success.png`` (success per formula).

``--planner-only`` trains nothing: the planner on ``--episodes`` tasks drawn by the sampler
(``feasible_only=True``), one row per seed with file ``"<sampler>"`` (the Done-when check of issue 19).
``--eval-only`` loads ``<models>/zeroshot_s<seed>.zip`` instead of training (and the learning curve
from ``<out>/zeroshot_s<seed>.log`` if there is one).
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

from benchmarks.episodes import episode_seeds, run_episode
from benchmarks.harness import atomic_path, check_outputs, header, save_figure
from benchmarks.learning import env_id, make_env, require_sb3
from ltl_envs.errors import ParameterError

__all__ = ["main", "read_formulas", "read_curve", "OBS_KEYS", "ROW_KEYS", "env_kwargs", "score_rows", "TaskLidar",
           "task_lidar"]

#: the observation keys the policy sees
OBS_KEYS = ("state", "label", "lidar", "task")
#: the keys of a ``--json`` row, in order
ROW_KEYS = ("seed", "file", "formula", "episodes", "success_rate", "steps_mean", "visits_per_1000",
            "violation_rate", "planner_success_rate", "planner_cost", "cost_ratio")


def read_formulas(path: Path) -> list[str]:
    """The formulas of a held-out file: one per line, blank lines and ``#`` comments skipped."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as err:
        raise ParameterError(f"--heldout {path}: cannot read it ({err.strerror or err})") from err
    out = []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            out.append(line)
    if not out:
        raise ParameterError(f"--heldout {path}: no formula in it (one per line, # comments)")
    return out


def read_curve(log: Path) -> list[tuple[int, float]]:
    """``(steps, success of the last 200 training episodes)`` from a training log (empty if none)."""
    out = []
    if Path(log).exists():
        for line in Path(log).read_text(encoding="utf-8").splitlines():
            words = line.split()
            fields = dict(zip(words[::2], words[1::2]))
            if "steps" in fields and "success_last200" in fields:
                out.append((int(fields["steps"]), float(fields["success_last200"])))
    return out


def env_kwargs(args, *, task: str | None = None) -> dict[str, Any]:
    """``gymnasium.make`` keywords of a training env (``task=None``) or of an evaluation env pinned to ``task``."""
    if task is None:
        return {"task_sampler": args.sampler, "sampler_kwargs": args.sampler_kwargs, "task_obs": args.task_obs,
                "feasible_only": True}
    return {"task": task, "task_obs": args.task_obs}


def _filtered(env, keys=OBS_KEYS):
    import gymnasium

    have = [k for k in keys if k in env.observation_space.spaces]
    return gymnasium.wrappers.FilterObservation(env, have)


class TaskLidar:
    """The learner's input prior ``--features task_lidar``: ``obs["task_lidar"]``, the lidar rows
    (``RegionLidar``, one per proposition) pooled by the first ``steps`` reach-avoid steps of
    ``obs["task"]`` — per step the ray-wise minimum over the propositions to reach, then over those
    to avoid (1 = nothing on that ray; all ones for an empty set or a padding step), shape
    ``(2·steps, n_rays)``. Parameter-free and task-agnostic (it reads only the observation), so the
    held-out evaluation sees exactly what training saw; the raw ``lidar`` and ``task`` stay in the
    observation. Built by :func:`task_lidar`, a ``gymnasium.wrappers.TransformObservation``."""

    def __init__(self, space, steps: int = 2) -> None:
        n_props, self.n_rays = space["lidar"].shape
        width = space["task"].shape[0]
        per = 2 * n_props + 2  # reach, avoid, valid, all (ltl_envs.tasks.ReachAvoidEncoder)
        if (width - 3) % per:
            raise ParameterError(f"--features task_lidar needs task_obs='reach_avoid' over the lidar's "
                                 f"{n_props} propositions; the task observation has {width} entries")
        self.n_props, self.per, self.steps = n_props, per, min(steps, (width - 3) // per)

    def __call__(self, obs: dict) -> dict:
        lidar = np.asarray(obs["lidar"], np.float32)
        task = np.asarray(obs["task"])
        rows = []
        for k in range(self.steps):
            part = task[k * self.per:(k + 1) * self.per]
            for mask in (part[:self.n_props], part[self.n_props:2 * self.n_props]):
                sel = lidar[mask.astype(bool)]
                rows.append(sel.min(axis=0) if len(sel) else np.ones(self.n_rays, np.float32))
        return {**obs, "task_lidar": np.stack(rows).astype(np.float32)}


def task_lidar(env, steps: int = 2):
    """``env`` (Dict observation with ``lidar`` and a ``reach_avoid`` ``task``) with :class:`TaskLidar`."""
    import gymnasium
    from gymnasium import spaces

    pool = TaskLidar(env.observation_space, steps)
    space = spaces.Dict({**env.observation_space.spaces,
                         "task_lidar": spaces.Box(0.0, 1.0, (2 * pool.steps, pool.n_rays), np.float32)})
    return gymnasium.wrappers.TransformObservation(env, pool, space)


def _learner_env(args, method: str, task: str | None = None):
    env = _filtered(make_env(args.env, method, gamma=args.shaping_gamma, max_episode_steps=args.max_episode_steps,
                             env_kwargs=env_kwargs(args, task=task)))
    return task_lidar(env) if args.features == "task_lidar" else env


def _mean(vals) -> float | None:
    vals = [float(v) for v in vals if v is not None]
    return float(np.mean(vals)) if vals else None


def score_rows(seed: int, file: str, formula: str, learner: list[dict], planner: list[dict] | None) -> dict:
    """One ``--json`` row from the task scores of the learner's and the planner's episodes (same seeds)."""
    n = len(learner)
    steps = [e["steps"] for e in learner if e["is_success"] and e["first_accept_step"] is not None]
    visits = sum(e["accepting_visits"] for e in learner)
    total = sum(e["steps"] for e in learner)
    row = {"seed": int(seed), "file": file, "formula": formula, "episodes": n,
           "success_rate": float(np.mean([e["is_success"] for e in learner])) if n else None,
           "steps_mean": _mean(steps),
           "visits_per_1000": 1000.0 * visits / total if total else None,
           "violation_rate": float(np.mean([e["violation"] for e in learner])) if n else None,
           "planner_success_rate": None, "planner_cost": None, "cost_ratio": None}
    if planner is not None:
        row["planner_success_rate"] = float(np.mean([e["is_success"] for e in planner])) if planner else None
        row["planner_cost"] = _mean(e["task_cost_steps"] for e in planner)
        both = [(a["task_cost_steps"], b["task_cost_steps"]) for a, b in zip(learner, planner)
                if a["task_cost_steps"] is not None and b["task_cost_steps"] is not None]
        if both and sum(b for _, b in both) > 0:
            row["cost_ratio"] = float(sum(a for a, _ in both) / sum(b for _, b in both))
    return row


# ---------------------------------------------------------------------------------------------- training
def _train(args, seed: int, curves: dict) -> Any:
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.env_util import make_vec_env
    from tqdm import tqdm

    torch.set_num_threads(args.threads)
    venv = make_vec_env(lambda: _learner_env(args, args.method), n_envs=args.n_envs, seed=seed)
    model = PPO("MultiInputPolicy", venv, n_steps=args.n_steps, batch_size=args.batch_size, gamma=args.gamma,
                n_epochs=args.n_epochs, ent_coef=args.ent_coef, learning_rate=args.lr, seed=seed, device="cpu",
                policy_kwargs={"net_arch": list(args.net_arch)}, verbose=0)
    path = args.models / f"zeroshot_s{seed}.zip"
    log = args.out / f"zeroshot_s{seed}.log"
    t0 = time.perf_counter()
    curve: list[tuple[int, float]] = curves.setdefault(seed, [])

    def save() -> None:
        with atomic_path(path) as tmp:
            model.save(str(tmp.with_suffix(".zip")))
            tmp.with_suffix(".zip").replace(tmp)

    class _Progress(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.results: list[float] = []
            self.violations: list[float] = []
            self.next_log = args.log_every
            self.next_save = args.checkpoint_every

        def _on_step(self) -> bool:
            bar.update(self.training_env.num_envs)
            for done, info in zip(self.locals["dones"], self.locals["infos"]):
                if done:
                    self.results.append(float(bool(info.get("is_success", False))))
                    self.violations.append(float(bool(info.get("violation", False))))
            if self.num_timesteps >= self.next_log:
                self.next_log += args.log_every
                recent = self.results[-200:]
                rate = float(np.mean(recent)) if recent else math.nan
                viol = float(np.mean(self.violations[-200:])) if recent else math.nan
                curve.append((self.num_timesteps, rate))
                wall = time.perf_counter() - t0
                with open(log, "a", encoding="utf-8") as fh:
                    fh.write(f"steps {self.num_timesteps} wall_s {wall:.0f} steps_per_s {self.num_timesteps / wall:.0f} "
                             f"episodes {len(self.results)} success_last200 {rate:.3f} violation_last200 {viol:.3f}\n")
                bar.set_postfix(success=f"{rate:.2f}")
            if self.num_timesteps >= self.next_save:
                self.next_save += args.checkpoint_every
                save()
            return True

    with tqdm(total=args.budget, desc=f"zeroshot {args.env} {args.sampler} s{seed}", unit="step",
              dynamic_ncols=True, mininterval=5.0) as bar:
        model.learn(total_timesteps=args.budget, callback=_Progress())
    save()
    venv.close()
    return model


# ---------------------------------------------------------------------------------------------- evaluation
def _episodes(env, agent, seeds: list[int], bar) -> list[dict]:
    out = []
    for s in seeds:
        out.append(run_episode(env, agent, s)["score"])
        bar.update(1)
    return out


class _PolicyAgent:
    """A PPO model as an agent of :func:`benchmarks.episodes.run_episode` (deterministic actions)."""

    def __init__(self, model) -> None:
        self.model = model

    def reset(self, obs, info=None) -> None:
        """Nothing to prepare."""

    def act(self, obs, info=None):
        return self.model.predict(obs, deterministic=True)[0]


def _planner_scores(args, formula: str | None, seeds: list[int], bar, cache: dict) -> list[dict]:
    from planners.agents import PlannerAgent

    key = (formula, tuple(seeds))
    if key not in cache:
        kw = {"task": formula} if formula is not None else {"task_sampler": args.sampler,
                                                             "sampler_kwargs": args.sampler_kwargs,
                                                             "feasible_only": True}
        env = make_env(args.env, "raw", max_episode_steps=args.max_episode_steps, env_kwargs=kw)
        try:
            cache[key] = _episodes(env, PlannerAgent(env), seeds, bar)
        finally:
            env.close()
    return cache[key]


def _evaluate(args, seed: int, model, heldout: dict[str, list[str]], planner_cache: dict) -> list[dict]:
    from tqdm import tqdm

    seeds = episode_seeds(seed, args.episodes)
    rows = []
    total = sum(len(v) for v in heldout.values()) * args.episodes * (2 if args.planner else 1)
    with tqdm(total=total, desc=f"evaluate s{seed}", unit="episode", dynamic_ncols=True, mininterval=5.0) as bar:
        for name, formulas in heldout.items():
            for formula in formulas:
                env = _learner_env(args, "raw", task=formula)
                try:
                    learner = _episodes(env, _PolicyAgent(model), seeds, bar)
                finally:
                    env.close()
                planner = _planner_scores(args, formula, seeds, bar, planner_cache) if args.planner else None
                rows.append(score_rows(seed, name, formula, learner, planner))
    return rows


# ---------------------------------------------------------------------------------------------- outputs
def _write(args, rows: list[dict], curves: dict) -> None:
    with atomic_path(args.json) as tmp:
        tmp.write_text(json.dumps(rows, indent=1), encoding="utf-8")
    with atomic_path(args.out / "zeroshot.csv") as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=list(ROW_KEYS))
        w.writeheader()
        w.writerows(rows)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if curves:
        fig, ax = plt.subplots(figsize=(6, 4))
        for seed, pts in sorted(curves.items()):
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], label=f"seed {seed}")
        ax.set_xlabel("training steps")
        ax.set_ylabel("success (last 200 training episodes)")
        ax.set_ylim(0, 1)
        ax.legend()
        ax.set_title(f"PPO on {args.sampler} ({args.env})")
        save_figure(fig, args.out / "zeroshot_curves.png", dpi=100, tight=True)
        plt.close(fig)
    formulas = list(dict.fromkeys((r["file"], r["formula"]) for r in rows))
    if formulas:
        fig, ax = plt.subplots(figsize=(8, 0.3 * len(formulas) + 1.5))
        ys = np.arange(len(formulas))
        learner = [np.mean([r["success_rate"] for r in rows if (r["file"], r["formula"]) == f]) for f in formulas]
        ax.barh(ys, learner, height=0.4, label="PPO")
        if any(r["planner_success_rate"] is not None for r in rows):
            plan = [np.mean([r["planner_success_rate"] or 0.0 for r in rows if (r["file"], r["formula"]) == f])
                    for f in formulas]
            ax.barh(ys + 0.4, plan, height=0.4, label="planner")
        ax.set_yticks(ys + 0.2, [f"{Path(f).stem}: {g}"[:70] for f, g in formulas], fontsize=6)
        ax.set_xlabel("success rate (mean over seeds)")
        ax.set_xlim(0, 1)
        ax.legend()
        save_figure(fig, args.out / "zeroshot_success.png", dpi=100, tight=True)
        plt.close(fig)


def _summary(rows: list[dict]) -> None:
    by = {}
    for r in rows:
        by.setdefault((r["seed"], r["file"]), []).append(r)
    print(f"{'seed':>4} {'file':<28} {'formulas':>8} {'success':>7} {'steps':>7} {'visits/1k':>9} {'viol':>5} "
          f"{'plan succ':>9} {'plan cost':>9} {'ratio':>6}")

    def m(rs, k):
        v = [r[k] for r in rs if r[k] is not None]
        return f"{np.mean(v):.3g}" if v else "-"
    for (seed, file), rs in by.items():
        print(f"{seed:>4} {Path(file).name:<28} {len(rs):>8} {m(rs, 'success_rate'):>7} {m(rs, 'steps_mean'):>7} "
              f"{m(rs, 'visits_per_1000'):>9} {m(rs, 'violation_rate'):>5} {m(rs, 'planner_success_rate'):>9} "
              f"{m(rs, 'planner_cost'):>9} {m(rs, 'cost_ratio'):>6}")


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m benchmarks zeroshot", description=__doc__.splitlines()[0])
    p.add_argument("--env", required=True, help="scenario name or full id (e.g. Zones)")
    p.add_argument("--sampler", required=True, help="a family of ltl_envs.tasks.SAMPLERS")
    p.add_argument("--sampler-kwargs", type=json.loads, default=None, help='JSON, e.g. \'{"depth": [1, 3]}\'')
    p.add_argument("--budget", type=int, default=100_000, help="PPO training steps per seed")
    p.add_argument("--seeds", type=int, nargs="+", default=[0])
    p.add_argument("--heldout", type=Path, nargs="+", default=[], help="held-out formula files")
    p.add_argument("--episodes", type=int, default=20, help="episodes per held-out formula (and seed)")
    p.add_argument("--json", type=Path, required=True, help="the rows as a JSON list")
    p.add_argument("--out", type=Path, default=Path("results/zeroshot"), help="CSV, figures, logs")
    p.add_argument("--models", type=Path, default=None, help="model folder (default --out)")
    p.add_argument("--task-obs", default="reach_avoid", choices=("reach_avoid", "graph", "tokens"))
    p.add_argument("--method", default="product", choices=("raw", "automaton", "product", "product_value"),
                   help="raw rewards, AutomatonShaping, or ProductShaping (planners.shaping, per task and layout) "
                        "with Φ = −cost-to-go (product) or the value estimate (product_value, needs "
                        "--shaping-gamma < 1)")
    p.add_argument("--features", default="raw", choices=("raw", "task_lidar"),
                   help="the policy's input: the observation (raw) or also the lidar pooled by the task's "
                        "reach/avoid sets (task_lidar, TaskLidar; needs lidar and --task-obs reach_avoid)")
    p.add_argument("--n-envs", type=int, default=8)
    p.add_argument("--n-steps", type=int, default=512)
    p.add_argument("--batch-size", type=int, default=512)
    p.add_argument("--n-epochs", type=int, default=10)
    p.add_argument("--lr", type=float, default=3e-4)
    p.add_argument("--ent-coef", type=float, default=0.0)
    p.add_argument("--gamma", type=float, default=0.99, help="PPO discount")
    p.add_argument("--shaping-gamma", type=float, default=1.0,
                   help="γ of F = γΦ(s')−Φ(s) (default 1: F is the progress in metres; with γ < 1 the cost form "
                        "pays (1−γ)|Φ| per step spent far from the goal, ltl_envs.envs.shaping)")
    p.add_argument("--net-arch", type=int, nargs="+", default=[128, 128])
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--max-episode-steps", type=int, default=None)
    p.add_argument("--log-every", type=int, default=10_000)
    p.add_argument("--checkpoint-every", type=int, default=100_000)
    p.add_argument("--no-planner", dest="planner", action="store_false", help="skip the planner baseline")
    p.add_argument("--planner-only", action="store_true", help="only the planner on sampled tasks (no PPO)")
    p.add_argument("--eval-only", action="store_true", help="load <models>/zeroshot_s<seed>.zip, no training")
    return p


def _check(args) -> dict[str, list[str]]:
    for flag, value in (("--budget", args.budget), ("--episodes", args.episodes), ("--n-envs", args.n_envs),
                        ("--n-steps", args.n_steps), ("--batch-size", args.batch_size), ("--threads", args.threads)):
        if value < 1:
            raise ParameterError(f"{flag} must be at least 1, got {value}")
    from ltl_envs.tasks import SAMPLERS

    if args.sampler not in SAMPLERS:
        from ltl_envs.errors import UnknownNameError, did_you_mean

        raise UnknownNameError(f"--sampler {args.sampler!r} is not a sampler{did_you_mean(args.sampler, SAMPLERS)} "
                               f"(known: {', '.join(SAMPLERS)})")
    if not args.planner_only and not args.heldout:
        raise ParameterError("--heldout: give at least one formula file (or --planner-only)")
    args.env = env_id(args.env)
    args.models = args.models or args.out
    check_outputs({f"--heldout {k}": path for k, path in enumerate(args.heldout)},
                  {"--json": args.json, "zeroshot.csv": args.out / "zeroshot.csv", "--out": args.out},
                  folders=("--out",))
    return {str(path): read_formulas(path) for path in args.heldout}


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    heldout = _check(args)
    require_sb3()
    args.out.mkdir(parents=True, exist_ok=True)
    args.models.mkdir(parents=True, exist_ok=True)
    print(header("zeroshot"))
    rows: list[dict] = []
    curves: dict = {}
    planner_cache: dict = {}
    if args.planner_only:
        from tqdm import tqdm

        for seed in args.seeds:
            seeds = episode_seeds(seed, args.episodes)
            with tqdm(total=len(seeds), desc=f"planner {args.sampler} s{seed}", unit="episode",
                      mininterval=5.0) as bar:
                scores = _planner_scores(args, None, seeds, bar, planner_cache)
            row = score_rows(seed, args.sampler, "<sampled>", scores, scores)
            row["cost_ratio"] = None
            rows.append(row)
    else:
        from stable_baselines3 import PPO

        for seed in args.seeds:
            if args.eval_only:
                path = args.models / f"zeroshot_s{seed}.zip"
                if not path.exists():
                    raise ParameterError(f"--eval-only: no model {path}")
                model = PPO.load(str(path), device="cpu")
                curves[seed] = read_curve(args.out / f"zeroshot_s{seed}.log")
            else:
                model = _train(args, seed, curves)
            rows.extend(_evaluate(args, seed, model, heldout, planner_cache))
    _write(args, rows, curves)
    _summary(rows)
    return 0
