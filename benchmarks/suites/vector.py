"""Vector env throughput: env-steps/s against N of the single env, Sync/AsyncVectorEnv, the batched env, bare pymunk.

``python -m benchmarks vector [--ids ...] [--n 1 16 256 1024 4096] [--env-steps K] [--quick]`` measures,
in one run, for each id (monitor and labels on, as registered; no render) and each N:

- ``single``: ``gymnasium.make(id)``, one ``step`` per call (independent of N: measured once per id);
- ``sync`` / ``async``: Gymnasium's ``SyncVectorEnv`` / ``AsyncVectorEnv`` of the single env
  (``make_vec(..., vectorization_mode="sync"/"async")`` with
  :class:`~ltl_envs.envs.vector.EpisodeTaskObject`, NextStep autoreset), capped at ``--sync-max``
  (default 1,024: 4,096 envs take minutes to build) and ``--async-max`` (default 16: one process
  per env on 2 cores); a capped cell reads ``capped``;
- ``batched``: ``make_vec(id, N, vectorization_mode="vector_entry_point")`` when the id has a
  vector entry point (``n/a`` otherwise);
- ``pymunk``: bare pymunk, N circle bodies in one space (apart, so they never touch), velocities
  written and positions read with ``pymunk.batch`` each step: bodies-steps/s, the reference of issue 21.

Then the multi-task row :data:`ZONES_ROW` at ``--zones-n`` (default 1, 64, 256, 1,024; ``--no-zones``
skips it): ``ltl_envs/Zones-v0`` with ``task_sampler="reach_avoid"``, ``task_obs="reach_avoid"`` and
its default lidar (a new layout and task at every reset), measured the same way.

Random actions are drawn before each timed loop; episodes end and autoreset inside it. A cell is
the median of ``--repeat`` runs of about ``--env-steps`` env-steps each (at least 2 vector steps).
Then PPO end-to-end (``--ppo-id``, default the first id): SB3 PPO over DummyVecEnv of 2 envs against
SB3 PPO over :class:`~ltl_envs.envs.vector.SB3VecEnv` of 64 envs
(:func:`benchmarks.learning.make_vector_env`: the batched env when registered, else sync), same
hyperparameters apart from n_envs (``MultiInputPolicy``, n_steps 128, 10 epochs, lr 3e-4, torch 1
thread), 2 PPO iterations each; env-steps/s of ``model.learn``'s wall time. With n_envs the rollout
grows, so one of two things is held fixed, each a row (:data:`PPO_RECIPES`): ``minibatch`` (batch
256 on both sides: the same gradient work per sample, so PPO's update caps the gain) and
``rollout`` (4 minibatches per rollout, CleanRL's ``num_minibatches=4``: the minibatch grows with
the rollout, as vectorised PPO is usually run; batch 64 for 2 envs, 2,048 for 64). Prints the
tables; ``--csv``, ``--json`` (the rows) and ``<out>/vector.png`` (steps/s against N, log-log, one
line per method; the ``bench`` extra), each written atomically. Asserts nothing.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import gymnasium
import numpy as np

import ltl_envs  # noqa: F401  (registers the ids)
from benchmarks.harness import Table, atomic_write, check_outputs, header, save_figure
from benchmarks.learning import check_ids, env_id, make_env, make_vector_env, require_sb3
from ltl_envs.envs.vector import EpisodeTaskObject
from ltl_envs.errors import ParameterError

__all__ = ["main", "METHODS", "PPO_RECIPES", "ppo_batch_size", "single_rate", "vector_rate", "pymunk_rate"]

DEFAULT_IDS = ["OfficeDeliver", "Surveillance", "PickDrop", "Grid"]
DEFAULT_N = [1, 16, 256, 1024, 4096]
#: the multi-task row: (label, id, keyword arguments of every env) and its default N
ZONES_ROW = ("Zones+reach_avoid", "ltl_envs/Zones-v0", {"task_sampler": "reach_avoid", "task_obs": "reach_avoid"})
ZONES_N = [1, 64, 256, 1024]
#: the columns of steps/s, in table order
METHODS = ("single", "sync", "async", "batched", "pymunk")
#: the PPO comparison: n_envs of each side, and the hyperparameters they share
PPO_ENVS = (2, 64)
PPO_KW = {"n_steps": 128, "n_epochs": 10, "learning_rate": 3e-4}
#: what is held fixed as n_envs grows: the minibatch (256 samples) or the minibatches per rollout (4)
PPO_RECIPES = ("minibatch", "rollout")


def ppo_batch_size(recipe: str, n_envs: int) -> int:
    """The PPO minibatch of ``recipe`` (:data:`PPO_RECIPES`) at ``n_envs`` envs."""
    if recipe == "minibatch":
        return 256
    if recipe == "rollout":
        return PPO_KW["n_steps"] * n_envs // 4
    raise ParameterError(f"PPO recipe must be one of {PPO_RECIPES}, got {recipe!r}")


def _median_rate(run, steps: int, repeat: int) -> float:
    """Median of ``steps / seconds`` over ``repeat`` calls of ``run()``."""
    rates = []
    for _ in range(max(1, repeat)):
        t0 = time.perf_counter()
        run()
        rates.append(steps / (time.perf_counter() - t0))
    return statistics.median(rates)


def single_rate(name: str, env_steps: int, repeat: int, seed: int, **kwargs) -> float:
    """Env-steps/s of ``gymnasium.make(id, **kwargs)``, one step per call, reset at episode ends."""
    env = gymnasium.make(env_id(name), **kwargs)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(env_steps)]
    env.reset(seed=seed)

    def run() -> None:
        step, reset = env.step, env.reset
        for a in actions:
            _, _, terminated, truncated, _ = step(a)
            if terminated or truncated:
                reset()

    rate = _median_rate(run, env_steps, repeat)
    env.close()
    return rate


def vector_rate(venv: gymnasium.vector.VectorEnv, env_steps: int, repeat: int, seed: int) -> float:
    """Env-steps/s of a vector env (``num_envs`` env-steps per call), autoreset inside."""
    n = venv.num_envs
    calls = max(2, env_steps // n)
    venv.action_space.seed(seed)
    actions = [venv.action_space.sample() for _ in range(calls)]
    venv.reset(seed=seed)
    venv.step(actions[0])  # warm-up

    def run() -> None:
        step = venv.step
        for a in actions:
            step(a)

    return _median_rate(run, calls * n, repeat)


def pymunk_rate(n: int, env_steps: int, repeat: int, seed: int, dt: float = 0.1) -> float:
    """Body-steps/s of bare pymunk: ``n`` circles in one space, 3 m apart (never touching), each step
    velocities written and positions read through ``pymunk.batch``."""
    import pymunk
    from pymunk import batch

    space = pymunk.Space()
    side = int(np.ceil(np.sqrt(n)))
    for k in range(n):
        body = pymunk.Body(1.0, float("inf"))
        body.position = (3.0 * (k % side), 3.0 * (k // side))
        space.add(body, pymunk.Circle(body, 0.2))
    calls = max(2, env_steps // n)
    vel = np.random.default_rng(seed).uniform(-1, 1, size=(calls, n, 2))
    out = batch.Buffer()
    put = batch.Buffer()

    def run() -> None:
        for v in vel:
            put.set_float_buf(v.tobytes())
            batch.set_space_bodies(space, batch.BodyFields.VELOCITY, put)
            space.step(dt)
            out.clear()
            batch.get_space_bodies(space, batch.BodyFields.POSITION, out)
            np.frombuffer(out.float_buf(), dtype=np.float64)

    return _median_rate(run, calls * n, repeat)


def _ppo_rate(name: str, n_envs: int, vector: bool, seed: int, recipe: str = "minibatch") -> tuple[float, str]:
    """Env-steps/s of 2 PPO iterations (``model.learn`` wall time), and what it ran on."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    from ltl_envs.envs.vector import SB3VecEnv

    torch.set_num_threads(1)
    if vector:
        inner, mode = make_vector_env(name, "raw", n_envs)
        venv, how = SB3VecEnv(inner), f"SB3VecEnv({mode}, {n_envs})"
        venv.seed(seed)
    else:
        venv, how = make_vec_env(lambda: make_env(name, "raw"), n_envs=n_envs, seed=seed), f"DummyVecEnv({n_envs})"
    model = PPO("MultiInputPolicy", venv, seed=seed, device="cpu", verbose=0,
                batch_size=ppo_batch_size(recipe, n_envs), **PPO_KW)
    steps = 2 * PPO_KW["n_steps"] * n_envs
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps)
    rate = model.num_timesteps / (time.perf_counter() - t0)
    venv.close()
    return rate, how


def _progress(total: int, quiet: bool):
    try:
        from tqdm import tqdm
    except ImportError:
        tqdm = None
    if tqdm is None or quiet:
        class _Null:
            def update(self, k=1): ...
            def set_description(self, d): ...
            def close(self): ...
        return _Null()
    return tqdm(total=total, desc="vector", unit="cell", file=sys.stderr, leave=False, dynamic_ncols=True)


def _figure(rows: list[dict], path: Path) -> None:
    """Steps/s against N, log-log, one line per method, one panel per id."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ids = list(dict.fromkeys(r["id"] for r in rows))
    fig, axes = plt.subplots(1, len(ids), figsize=(4.2 * len(ids), 3.6), squeeze=False)
    for ax, name in zip(axes[0], ids):
        sel = [r for r in rows if r["id"] == name]
        for method in METHODS:
            pts = [(r["n"], r[method]) for r in sel if isinstance(r[method], float)]
            if pts:
                ax.plot(*zip(*pts), marker="o", ms=3, label=method)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("N (envs)")
        ax.set_title(name)
    axes[0][0].set_ylabel("env-steps/s (pymunk: body-steps/s)")
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m benchmarks vector", description=__doc__.splitlines()[0])
    p.add_argument("--ids", nargs="+", default=DEFAULT_IDS, help="scenario names or full ids (default %(default)s)")
    p.add_argument("--n", type=int, nargs="+", default=DEFAULT_N, help="numbers of envs (default %(default)s)")
    p.add_argument("--env-steps", type=int, default=100_000, help="env-steps per timed run (default %(default)s)")
    p.add_argument("--repeat", type=int, default=3, help="runs per cell, the median is shown (default %(default)s)")
    p.add_argument("--sync-max", type=int, default=1024, help="largest N for SyncVectorEnv (default %(default)s)")
    p.add_argument("--async-max", type=int, default=16, help="largest N for AsyncVectorEnv (default %(default)s)")
    p.add_argument("--zones-n", type=int, nargs="+", default=ZONES_N,
                   help=f"numbers of envs of the {ZONES_ROW[0]} row (default %(default)s)")
    p.add_argument("--no-zones", action="store_true", help=f"skip the {ZONES_ROW[0]} row")
    p.add_argument("--ppo-id", default=None, help="id of the PPO comparison (default: the first --ids)")
    p.add_argument("--no-ppo", action="store_true", help="skip the PPO comparison")
    p.add_argument("--quick", action="store_true",
                   help="smoke run: N 1 and 4 (Zones too), 200 env-steps, 1 run, Sync/Async up to 4, no PPO")
    p.add_argument("--seed", type=int, default=2014)
    p.add_argument("--csv", type=Path, default=None, help="also write the rows as CSV")
    p.add_argument("--json", type=Path, default=None, metavar="OUT", help="also write the rows as JSON")
    p.add_argument("--out", type=Path, default=Path("results"), help="folder of vector.png (default %(default)s)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.quick:
        args.n, args.zones_n, args.env_steps, args.repeat, args.no_ppo = [1, 4], [1, 4], 200, 1, True
        args.sync_max, args.async_max = min(args.sync_max, 4), min(args.async_max, 4)
    for flag, value in (("--env-steps", args.env_steps), ("--repeat", args.repeat)):
        if value < 1:
            raise ParameterError(f"{flag} must be >= 1, got {value}")
    for flag, ns in (("--n", args.n), ("--zones-n", args.zones_n)):
        if min(ns) < 1:
            raise ParameterError(f"{flag} must be >= 1, got {min(ns)}")
    check_ids(args.ids + ([args.ppo_id] if args.ppo_id else []))
    if not args.no_ppo:
        require_sb3()
    check_outputs({}, {"--csv": args.csv, "--json": args.json, "--out": args.out}, folders=["--out"])
    print(header("vector", seed=args.seed))
    print(f"env-steps per run ~{args.env_steps:,}, median of {args.repeat}; sync up to N={args.sync_max}, "
          f"async up to N={args.async_max}", flush=True)
    table = Table(["id", "N", "single /s", "sync /s", "async /s", "batched /s", "pymunk body/s", "batched x single"],
                  widths=[16, 7, 12, 12, 12, 13, 15, 18])
    configs = [(name, env_id(name), {}, args.n) for name in args.ids]
    if not args.no_zones:
        configs.append((*ZONES_ROW, args.zones_n))
    bar = _progress(sum(1 + len(set(ns)) for *_, ns in configs), args.quiet)
    rows: list[dict] = []
    table.print_header()
    for name, full, kwargs, ns in configs:
        bar.set_description(f"{name} single")
        single = single_rate(full, args.env_steps, args.repeat, args.seed, **kwargs)
        bar.update()
        has_batched = gymnasium.spec(full).vector_entry_point is not None
        for n in sorted(set(ns)):
            row = {"id": name, "n": n, "single": single}
            for mode, cap in (("sync", args.sync_max), ("async", args.async_max)):
                if n > cap:
                    row[mode] = "capped"
                    continue
                bar.set_description(f"{name} {mode} N={n}")
                venv = gymnasium.make_vec(full, num_envs=n, vectorization_mode=mode, wrappers=[EpisodeTaskObject],
                                          **kwargs)
                row[mode] = vector_rate(venv, args.env_steps, args.repeat, args.seed)
                venv.close()
            if has_batched:
                bar.set_description(f"{name} batched N={n}")
                venv = gymnasium.make_vec(full, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)
                row["batched"] = vector_rate(venv, args.env_steps, args.repeat, args.seed)
                row["batched_kernel"] = bool(venv.unwrapped.batched)
                venv.close()
            else:
                row["batched"] = "n/a"
            row["pymunk"] = pymunk_rate(n, args.env_steps, args.repeat, args.seed)
            row["batched_x_single"] = row["batched"] / single if has_batched else None
            rows.append(row)
            bar.update()
            table.add([name, n, single, row["sync"], row["async"], row["batched"], row["pymunk"],
                       row["batched_x_single"]])
    bar.close()
    ppo_rows = []
    if not args.no_ppo:
        name = args.ppo_id or args.ids[0]
        print(f"\nPPO end-to-end on {env_id(name)}: MultiInputPolicy, {PPO_KW}, 2 iterations, torch 1 thread", flush=True)
        ppo = Table(["recipe", "on", "batch", "env-steps", "env-steps/s", "x DummyVecEnv"],
                    widths=[10, 34, 6, 11, 13, 15])
        ppo.print_header()
        for recipe in PPO_RECIPES:
            base = None
            for n_envs, vector in ((PPO_ENVS[0], False), (PPO_ENVS[1], True)):
                rate, how = _ppo_rate(name, n_envs, vector, args.seed, recipe)
                base = base or rate
                batch = ppo_batch_size(recipe, n_envs)
                ppo_rows.append({"id": name, "recipe": recipe, "on": how, "n_envs": n_envs, "batch_size": batch,
                                 "ppo_steps_per_s": rate, "x_dummy": rate / base})
                ppo.add([recipe, how, batch, 2 * PPO_KW["n_steps"] * n_envs, rate, rate / base])
    table.write_csv(args.csv)
    if args.json is not None:
        atomic_write(args.json, json.dumps({"rows": rows, "ppo": ppo_rows}, indent=1) + "\n")
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        print('no figure: matplotlib is missing (pip install "ltl-envs[bench]")')
    else:
        args.out.mkdir(parents=True, exist_ok=True)
        _figure(rows, args.out / "vector.png")
        print(f"figure {args.out / 'vector.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
