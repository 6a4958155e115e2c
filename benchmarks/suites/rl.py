"""PPO (stable-baselines3) raw, with each shaping wrapper and on the LDBA, against the planner, by the task score.

For every id, method (``raw``, ``automaton``, ``product``, ``product_value``, ``ldba``) and seed, PPO (``MultiInputPolicy``,
``--n-envs`` envs) trains for ``--budget`` steps; every ``--eval-every`` steps the policy (its mean
action, sampled actions or both: ``--eval-mode``) runs ``--eval-episodes`` evaluation episodes on
the *unshaped* env with seeds
``--eval-seed``, ``--eval-seed`` + 1, … and the rows record the episodes' ``info["episode_task"]``
(:class:`ltl_envs.envs.score.TaskScore`): success rate, task cost (prefix + γ·suffix, steps and
metres, mean over the episodes where it is defined), accepting visits. The planner agent
(:class:`planners.agents.PlannerAgent`) runs the same evaluation episodes (same seeds) as the
reference line.

``automaton`` and ``product`` are PPO on :class:`ltl_envs.envs.AutomatonShaping` and
:class:`planners.shaping.ProductShaping` (Φ = −cost-to-go); ``product_value`` on ProductShaping
with ``potential="value"`` (Φ = an estimate of the optimal value, γ^τ/(1 − γ^L)). All shape with
``--shaping-gamma`` (default: PPO's γ, which keeps PPO's optimal policies).

``ldba`` trains on ``tracking="ldba"`` (:mod:`ltl_envs.envs.ldba_tracking`): the observation holds
the one-hot LDBA state and the action a ``jump`` component. SB3's PPO takes no ``Dict`` action,
so every Dict action is flattened by :class:`~ltl_envs.envs.FlatActionWrapper` into one ``Box``:
the move, then one score per discrete choice (argmax = the choice; for ``jump``, 0 = no jump) —
the same flattening the action-model scenarios already use. Its evaluation runs on the unshaped
``ldba`` env (the policy chooses the jumps), so its accepting visits and success are the LDBA's,
exact for every task; violation there includes a wrong jump. Writes ``<out>/rl.csv`` and one learning-curve PNG per id
(``<out>/rl_<id>.png``, the id made a file name by :func:`benchmarks.harness.stems`: ``rl_Grid.png``, and for a
full id such as ``ltl_envs/Grid-v0`` a sanitised stem with a hash)
and prints the final evaluation as a table (every row is also appended to ``<out>/rl.partial.csv`` as it
is made; ``--stop-success 0.9`` ends a run at its first evaluation that reaches 0.9); every file is written
atomically, and none may be a ``--from-csv`` input or another output. Every flag is checked before any
training (registered ids, counts >= 1, a finite positive ``--lr``, ``--from-csv`` columns). Needs the ``rl`` extra:
``pip install "ltl-envs[rl]"``.

``--vector N`` trains over N envs as one Gymnasium vector env (:func:`benchmarks.learning.make_vector_env`,
``--vectorization``: ``auto`` takes the id's batched ``vector_entry_point`` env when the method needs no
per-env wrapper, else a SyncVectorEnv of the same recipe) through :class:`ltl_envs.envs.vector.SB3VecEnv`
instead of SB3's DummyVecEnv of ``--n-envs`` envs; each run's progress bar names the vectorization.

Example (the CI smoke run)::

    python -m benchmarks rl --ids Grid --budget 256 --n-steps 64 --eval-every 128 \\
        --eval-episodes 1 --max-episode-steps 60 --out /tmp/rl
"""

from __future__ import annotations

import argparse
import csv
import math
import time
from pathlib import Path
from typing import Any, Callable

import gymnasium
import numpy as np

import ltl_envs  # noqa: F401  (registers the ids)
from benchmarks.episodes import run_episode
from benchmarks.learning import (METHODS, VECTORIZATION, check_ids, env_id, evaluation_env,  # noqa: F401 - re-exported
                                 evaluate_every, make_env, make_vector_env, require_sb3)
from benchmarks.harness import Table, atomic_path, check_outputs, header, save_figure, stems
from ltl_envs.errors import MissingDependencyError, ParameterError
from planners.agents import PlannerAgent

__all__ = ["main", "check_ids", "make_env", "evaluation_env", "evaluate", "plot_curves", "require_sb3", "METHODS"]

_SHAPED = ("automaton", "product", "product_value")
_COLUMNS = ["env_id", "method", "seed", "timesteps", "wall_s", "episodes", "success_rate", "task_cost_steps",
            "task_cost_m", "cost_defined", "accepting_visits", "violation_rate", "eval_mode", "gamma",
            "shaping_gamma", "shaping_scale"]
#: evaluation modes: PPO's mean action, or sampled actions (torch seeded with the episode's seed)
EVAL_MODES = ("deterministic", "stochastic")


def evaluate(policy: Callable[[Any, dict], Any] | None, name: str, seeds: list[int], *,
             max_episode_steps: int | None = None, agent_factory=None, on_reset=None,
             method: str = "raw") -> list[dict]:
    """``info["episode_task"]`` of one episode per seed (:func:`benchmarks.episodes.run_episode`),
    on the unshaped env (``tracking="ldba"`` for ``method="ldba"``, whose policies choose jumps).

    ``policy(obs, info) -> action`` (e.g. a PPO model's prediction), or ``agent_factory(env)``
    returning an agent with ``reset(obs, info)`` / ``act(obs, info)``; ``on_reset(seed)`` runs before
    each episode (e.g. to seed a stochastic policy).
    """
    env = evaluation_env(name, method, max_episode_steps=max_episode_steps)
    out = []
    try:
        agent = agent_factory(env) if agent_factory is not None else _PolicyAgent(policy)
        for seed in seeds:
            hook = None if on_reset is None else (lambda s=int(seed): on_reset(s))
            out.append(run_episode(env, agent, int(seed), on_reset=hook)["score"])
    finally:
        env.close()
    return out


class _PolicyAgent:
    """A policy ``(obs, info) -> action`` as an agent of :func:`benchmarks.episodes.run_episode`."""

    def __init__(self, policy: Callable[[Any, dict], Any]) -> None:
        self.policy = policy

    def reset(self, obs, info=None) -> None:
        """Nothing to prepare."""

    def act(self, obs, info=None):
        return self.policy(obs, info)


def _row(env_name: str, method: str, seed: Any, timesteps: int, wall: float, episodes: list[dict],
         mode: str = "-", config: tuple = ("-", "-", "-")) -> list:
    def mean(key):
        vals = [e[key] for e in episodes if e[key] is not None]
        return float(np.mean(vals)) if vals else math.nan

    n = len(episodes)
    return [env_name, method, seed, int(timesteps), round(wall, 1), n,
            float(np.mean([e["is_success"] for e in episodes])) if n else math.nan,
            mean("task_cost_steps"), mean("task_cost_m"),
            float(np.mean([e["task_cost_steps"] is not None for e in episodes])) if n else math.nan,
            mean("accepting_visits"), float(np.mean([e["violation"] for e in episodes])) if n else math.nan, mode,
            *config]


def _config(args, method: str) -> tuple:
    """``(gamma, shaping_gamma, shaping_scale)`` of a run's rows ("-" where a method has no shaping)."""
    shaped = method in _SHAPED
    sg = args.gamma if args.shaping_gamma is None else args.shaping_gamma
    return (str(args.gamma), str(sg) if shaped else "-", str(args.shaping_scale) if shaped else "-")


def _variants(rows: list, name: str) -> list[tuple]:
    """The distinct ``(method, eval mode, gamma, shaping gamma, scale)`` of ``name``'s PPO rows, in
    :data:`METHODS` order: runs that differ in γ or Φ's scale are told apart, never averaged."""
    keys = {(r[1], r[12], *r[13:16]) for r in rows if r[0] == name and r[1] != "planner"}
    order = {m: k for k, m in enumerate(METHODS)}
    return sorted(keys, key=lambda k: (order.get(k[0], len(order)), EVAL_MODES.index(k[1]) if k[1] in EVAL_MODES
                                       else 9, str(k[2:])))


def _label(key: tuple, keys: list[tuple]) -> str:
    """``product`` or, where runs of one method differ in configuration, ``product γ=0.9999 ×50``."""
    method, _, gamma, sg, scale = key
    if len({k[2:] for k in keys if k[0] == method}) <= 1:
        return method
    extra = f" γ={gamma}"
    if sg not in ("-", "", gamma):
        extra += f" γF={sg}"
    if scale not in ("-", "", "1.0"):
        extra += f" ×{scale}"
    return method + extra


def _train(args, name: str, method: str, seed: int, eval_seeds: list[int], rows: list, position: int) -> None:
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize
    from tqdm import tqdm

    torch.set_num_threads(args.threads)
    shaping_gamma = args.gamma if args.shaping_gamma is None else args.shaping_gamma
    if args.vector is None:
        venv = make_vec_env(lambda: make_env(name, method, gamma=shaping_gamma, max_episode_steps=args.max_episode_steps,
                                             scale=args.shaping_scale),
                            n_envs=args.n_envs, seed=seed)
        how = f"{args.n_envs} DummyVecEnv"
    else:
        from ltl_envs.envs.vector import SB3VecEnv

        vector, mode = make_vector_env(name, method, args.vector, gamma=shaping_gamma, scale=args.shaping_scale,
                                       max_episode_steps=args.max_episode_steps, vectorization=args.vectorization)
        venv = SB3VecEnv(vector)
        venv.seed(seed)
        venv.action_space.seed(seed)
        how = f"{args.vector} {mode}"
    if args.norm_obs:  # running mean/std of the continuous state (the binary keys stay as they are)
        venv = VecNormalize(venv, norm_obs=True, norm_reward=False, norm_obs_keys=["state"], gamma=args.gamma)
    model = PPO("MultiInputPolicy", venv, n_steps=args.n_steps, batch_size=args.batch_size, gamma=args.gamma,
                ent_coef=args.ent_coef, learning_rate=args.lr, seed=seed, device="cpu", verbose=0)
    t0 = time.perf_counter()

    modes = EVAL_MODES if args.eval_mode == "both" else (args.eval_mode,)

    def record(steps: int) -> None:
        post = {}
        rng = torch.get_rng_state()  # stochastic evaluation seeds torch: training resumes from its own state
        for mode in modes:
            det = mode == "deterministic"

            def policy(obs, info):
                if args.norm_obs:
                    obs = venv.normalize_obs(obs)
                return model.predict(obs, deterministic=det)[0]

            episodes = evaluate(policy, name, eval_seeds, max_episode_steps=args.max_episode_steps,
                                on_reset=None if det else torch.manual_seed, method=method)
            row = _row(name, method, seed, steps, time.perf_counter() - t0, episodes, mode, _config(args, method))
            rows.append(row)
            _append_partial(args, row)
            post[f"succ_{mode[:3]}"] = f"{row[6]:.2f}"
        torch.set_rng_state(rng)
        bar.set_postfix(**post)

    def evaluation_due(timesteps: int) -> bool:
        record(timesteps)  # False: reached the target success rate, the run stops here
        return args.stop_success is None or rows[-1][6] < args.stop_success

    with tqdm(total=args.budget, desc=f"{name} {method} s{seed} ({how})", unit="step", position=position,
              leave=True, dynamic_ncols=True, mininterval=2.0) as bar:
        record(0)
        model.learn(total_timesteps=args.budget, callback=evaluate_every(bar, args.eval_every, evaluation_due))
        if rows[-1][3] < model.num_timesteps:
            record(model.num_timesteps)
    if args.save:
        stem = stems([name])[name]
        with atomic_path(args.out / f"ppo_{stem}_{method}_s{seed}.zip") as tmp:
            model.save(str(tmp.with_suffix(".zip")))
            tmp.with_suffix(".zip").replace(tmp)
        if args.norm_obs:
            with atomic_path(args.out / f"vecnormalize_{stem}_{method}_s{seed}.pkl") as tmp:
                venv.save(str(tmp))
    venv.close()


def _append_partial(args, row: list) -> None:
    """Append ``row`` to ``<out>/rl.partial.csv`` at once, so a run stopped midway keeps its evaluations."""
    path = args.out / "rl.partial.csv"
    old = path.read_text(encoding="utf-8") if path.exists() else ""
    with atomic_path(path) as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
        fh.write(old)
        w = csv.writer(fh)
        if not old:
            w.writerow(_COLUMNS)
        w.writerow(row)


def plot_curves(rows: list, planner: dict[str, list], out: Path) -> list[Path]:
    """One learning-curve PNG per env id of ``rows`` in ``out`` (the planner's figures as reference
    lines), named from a sanitised id (:func:`benchmarks.harness.stems`); the paths written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    names_of = stems(sorted({r[0] for r in rows}))
    for name in sorted({r[0] for r in rows}):
        fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
        keys = _variants(rows, name)
        for key in keys:
            mode = key[1]
            sel = [r for r in rows if r[0] == name and (r[1], r[12], *r[13:16]) == key]
            steps = sorted({r[3] for r in sel})
            for ax, col, label in zip(axes, (7, 6, 10), ("task cost (steps)", "success rate", "accepting visits")):
                ys = [_mean([r[col] for r in sel if r[3] == s]) for s in steps]
                ax.plot(steps, ys, marker="o" if mode == "deterministic" else "x", ms=3,
                        ls="-" if mode == "deterministic" else ":", label=f"PPO {_label(key, keys)} ({mode[:5]})")
                ax.set_xlabel("timesteps")
                ax.set_title(label)
        ref = planner.get(name)
        if ref:
            for ax, col in zip(axes, (7, 6, 10)):
                if not math.isnan(ref[col]):
                    ax.axhline(ref[col], color="k", ls="--", lw=1, label="planner")
        from matplotlib.ticker import EngFormatter

        for ax in axes:
            ax.xaxis.set_major_formatter(EngFormatter())  # 150k, 1M
        axes[0].legend(fontsize=8)
        fig.suptitle(f"{name}: PPO vs the planner (evaluation on the unshaped env)")
        fig.tight_layout()
        path = out / f"rl_{names_of[name]}.png"
        save_figure(fig, path)
        plt.close(fig)
        paths.append(path)
    return paths


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m benchmarks rl", description=__doc__.splitlines()[0])
    p.add_argument("--ids", nargs="+", default=["OfficeDeliver", "Grid", "Surveillance"],
                   help="scenario names or full ids (default %(default)s)")
    p.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    p.add_argument("--budget", type=int, default=100_000, help="training steps per run (default %(default)s)")
    p.add_argument("--seeds", type=int, nargs="+", default=[0])
    p.add_argument("--n-envs", type=int, default=2, help="envs of SB3's DummyVecEnv (without --vector)")
    p.add_argument("--vector", type=int, default=None, metavar="N",
                   help="train over N envs as one Gymnasium vector env through SB3VecEnv (instead of --n-envs)")
    p.add_argument("--vectorization", choices=VECTORIZATION, default="auto",
                   help="with --vector: the id's batched vector_entry_point env, sync or async (default %(default)s: "
                        "the batched env when the id has one and the method needs no per-env wrapper, else sync)")
    p.add_argument("--n-steps", type=int, default=1024, help="PPO rollout length per env")
    p.add_argument("--batch-size", type=int, default=256)
    p.add_argument("--lr", type=float, default=3e-4)
    p.add_argument("--ent-coef", type=float, default=0.0)
    p.add_argument("--gamma", type=float, default=0.99, help="PPO discount (default %(default)s)")
    p.add_argument("--shaping-gamma", type=float, default=None,
                   help="γ of F = γΦ(s')−Φ(s) (default: --gamma, which keeps PPO's optimal policies)")
    p.add_argument("--shaping-scale", type=float, default=1.0,
                   help="Φ is multiplied by it (any scale keeps the optimal policies; it sets F against the task's rewards)")
    p.add_argument("--eval-every", type=int, default=25_000)
    p.add_argument("--eval-episodes", type=int, default=5)
    p.add_argument("--eval-seed", type=int, default=1000, help="seed of the first evaluation episode")
    p.add_argument("--eval-mode", choices=EVAL_MODES + ("both",), default="deterministic",
                   help="PPO's mean action, or sampled actions (torch seeded with the episode's seed), or both")
    p.add_argument("--stop-success", type=float, default=None,
                   help="stop a run at the first evaluation whose success rate reaches this (e.g. 0.9)")
    p.add_argument("--save", action="store_true", help="save the final models (and VecNormalize) in --out")
    p.add_argument("--max-episode-steps", type=int, default=None, help="override the registered limit")
    p.add_argument("--threads", type=int, default=1, help="torch threads")
    p.add_argument("--no-norm-obs", dest="norm_obs", action="store_false",
                   help="do not normalise the state observation (VecNormalize on 'state')")
    p.add_argument("--out", type=Path, default=Path("results"))
    p.add_argument("--csv", type=Path, default=None, help="CSV path (default <out>/rl.csv)")
    p.add_argument("--from-csv", type=Path, nargs="+", default=None,
                   help="no training: merge the CSVs of earlier runs into one table and set of curves")
    return p


def _read_csv(paths: list[Path]) -> list:
    """Rows of earlier runs (``--from-csv``), typed as :func:`_row` makes them; a file without the
    columns ``env_id`` .. ``violation_rate`` (the later ones are optional: older files lack them) or
    with a value of the wrong type is a :class:`~ltl_envs.errors.ParameterError` naming it."""
    rows = []
    for path in paths:
        try:
            with open(path, newline="", encoding="utf-8") as fh:
                reader = csv.DictReader(fh)
                missing = [c for c in _COLUMNS[:12] if c not in (reader.fieldnames or [])]
                if missing:
                    raise ParameterError(f"--from-csv {str(path)!r}: not an rl CSV: it lacks the column(s) "
                                         f"{', '.join(missing)} (columns of benchmarks rl: {', '.join(_COLUMNS)})")
                for line, rec in enumerate(reader, start=2):
                    try:
                        rows.append([rec["env_id"], rec["method"], rec["seed"], int(rec["timesteps"]),
                                     float(rec["wall_s"]), int(rec["episodes"])]
                                    + [float(rec[c]) for c in _COLUMNS[6:12]]
                                    + [rec.get("eval_mode") or "deterministic"]
                                    + [rec.get(c) or "-" for c in _COLUMNS[13:16]])  # files from before these columns
                    except (TypeError, ValueError) as exc:
                        raise ParameterError(f"--from-csv {str(path)!r}, line {line}: {exc}") from None
        except OSError as exc:
            raise ParameterError(f"--from-csv {str(path)!r}: cannot be read ({exc.strerror or exc})") from None
        except UnicodeDecodeError:
            raise ParameterError(f"--from-csv {str(path)!r}: not UTF-8 text") from None
    return rows


def _mean(vals) -> float:
    vals = [v for v in vals if not math.isnan(v)]
    return float(np.mean(vals)) if vals else math.nan


def _report(rows: list, out: Path, csv_path: Path | None) -> None:
    """Write the CSV, the curves, and print the table: final evaluation (mean over seeds), the best
    success rate of any evaluation and the first timestep at which it reached 0.9."""
    if csv_path is not None:
        with atomic_path(csv_path) as tmp, open(tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(_COLUMNS)
            w.writerows(rows)
    planner = {r[0]: r for r in rows if r[1] == "planner"}
    pngs = plot_curves([r for r in rows if r[1] != "planner"], planner, out)
    table = Table(["env", "method", "eval", "seeds", "steps", "success", "cost steps", "cost m", "visits", "best succ",
                   "first >=0.9", "wall s"], widths=[15, 26, 7, 7, 11, 9, 12, 9, 9, 11, 13, 9])
    print()
    table.print_header()
    for name in dict.fromkeys(r[0] for r in rows):
        if name in planner:
            p = planner[name]
            table.add([name, "planner", "-", "-", 0, p[6], p[7], p[8], p[10], p[6], None, p[4]])
        keys = _variants(rows, name)
        for key in keys:
            mode = key[1]
            sel = [r for r in rows if r[0] == name and (r[1], r[12], *r[13:16]) == key]
            last = max(r[3] for r in sel)
            fin = [r for r in sel if r[3] == last]
            by_step = {s: _mean([r[6] for r in sel if r[3] == s]) for s in sorted({r[3] for r in sel})}
            reached = [s for s, v in by_step.items() if v >= 0.9]
            table.add([name, _label(key, keys), mode[:5], len(fin), last, _mean([r[6] for r in fin]), _mean([r[7] for r in fin]),
                       _mean([r[8] for r in fin]), _mean([r[10] for r in fin]), max(by_step.values()),
                       reached[0] if reached else None, float(max(r[4] for r in sel))])
    print(f"\nCSV {csv_path}; curves {', '.join(str(p) for p in pngs)}")


def _check_args(args) -> None:
    """Refuse every bad flag before any run trains (not when the first env or model is built)."""
    for flag, value, low in (("--budget", args.budget, 1), ("--n-envs", args.n_envs, 1), ("--n-steps", args.n_steps, 1),
                             ("--batch-size", args.batch_size, 1), ("--eval-every", args.eval_every, 1),
                             ("--eval-episodes", args.eval_episodes, 1), ("--eval-seed", args.eval_seed, 0),
                             ("--threads", args.threads, 1)):
        if value < low:
            raise ParameterError(f"{flag} must be >= {low}, got {value}")
    if args.vector is not None and args.vector < 1:
        raise ParameterError(f"--vector must be >= 1, got {args.vector}")
    if args.vectorization != "auto" and args.vector is None:
        raise ParameterError(f"--vectorization {args.vectorization} needs --vector N")
    if args.vectorization == "vector_entry_point":  # refused before any training, as every flag
        for name in args.ids:
            spec = gymnasium.registry.get(env_id(name))
            if spec is not None and spec.vector_entry_point is None:
                raise ParameterError(f"--vectorization vector_entry_point: {env_id(name)} has no vector_entry_point; "
                                     f"use --vectorization sync (or auto)")
        shaped = [m for m in args.methods if m in _SHAPED]
        if shaped:
            raise ParameterError(f"--vectorization vector_entry_point: the batched env takes no per-env wrapper, so "
                                 f"not the shaping of {', '.join(shaped)}; use --vectorization auto or sync")
    if args.max_episode_steps is not None and args.max_episode_steps < 1:
        raise ParameterError(f"--max-episode-steps must be >= 1, got {args.max_episode_steps}")
    for seed in args.seeds:
        if seed < 0:
            raise ParameterError(f"--seeds must be >= 0, got {seed}")
    if len(set(args.seeds)) != len(args.seeds):
        raise ParameterError(f"--seeds lists a seed twice: {args.seeds}")
    if not (math.isfinite(args.lr) and args.lr > 0):
        raise ParameterError(f"--lr must be a finite number > 0, got {args.lr}")
    if not (math.isfinite(args.ent_coef) and args.ent_coef >= 0):
        raise ParameterError(f"--ent-coef must be a finite number >= 0, got {args.ent_coef}")
    if args.stop_success is not None and not 0 <= args.stop_success <= 1:
        raise ParameterError(f"--stop-success must be in [0, 1], got {args.stop_success}")
    sg = args.gamma if args.shaping_gamma is None else args.shaping_gamma
    for flag, value in (("--gamma", args.gamma), ("--shaping-gamma", sg)):
        if not (math.isfinite(value) and 0 < value <= 1):
            raise ParameterError(f"{flag} must be in (0, 1], got {value}")
    if not (math.isfinite(args.shaping_scale) and args.shaping_scale > 0):
        raise ParameterError(f"--shaping-scale must be a finite number > 0, got {args.shaping_scale}")
    if "product_value" in args.methods and not sg < 1:
        raise ParameterError(f"method product_value discounts its potential by the shaping γ, which must be < 1 "
                             f"(got {sg})")


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    csv_path = args.csv if args.from_csv else (args.csv or args.out / "rl.csv")
    outputs = {"--csv": csv_path, "--out": args.out}
    if not args.from_csv:
        outputs["<out>/rl.partial.csv"] = args.out / "rl.partial.csv"
    froms = args.from_csv or []
    check_outputs({"--from-csv" if len(froms) == 1 else f"--from-csv #{k + 1}": p for k, p in enumerate(froms)}, outputs, folders=["--out"])
    if args.from_csv:
        rows = _read_csv(args.from_csv)
        try:
            args.out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ParameterError(f"--out {str(args.out)!r}: cannot create it ({exc.strerror or exc})") from None
        print(header("rl"))
        _report(rows, args.out, csv_path)
        return 0
    _check_args(args)
    check_ids(args.ids)
    require_sb3()
    try:
        args.out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ParameterError(f"--out {str(args.out)!r}: cannot create it ({exc.strerror or exc})") from None
    print(header("rl", seed=args.seeds[0]))
    envs = f"{args.n_envs} envs" if args.vector is None else f"{args.vector} envs ({args.vectorization} vector env)"
    print(f"budget {args.budget} steps, seeds {args.seeds}, {envs}, methods {args.methods}, "
          f"gamma {args.gamma}, shaping gamma {args.shaping_gamma or args.gamma} scale {args.shaping_scale}, "
          f"eval every {args.eval_every} steps on {args.eval_episodes} {args.eval_mode} episodes", flush=True)
    eval_seeds = [args.eval_seed + k for k in range(args.eval_episodes)]
    rows: list = []
    t_all = time.perf_counter()
    for name in args.ids:
        t0 = time.perf_counter()
        episodes = evaluate(None, name, eval_seeds, max_episode_steps=args.max_episode_steps,
                            agent_factory=PlannerAgent)
        rows.append(_row(name, "planner", "-", 0, time.perf_counter() - t0, episodes))
        _append_partial(args, rows[-1])
        for method in args.methods:
            for seed in args.seeds:
                _train(args, name, method, seed, eval_seeds, rows, 0)
    _report(rows, args.out, csv_path)
    print(f"total {time.perf_counter() - t_all:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
