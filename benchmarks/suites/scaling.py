"""Planner scaling on n x n grids, thesis Table 2.1: translate, product, exact optimal lasso.

The FTS is ``grid_csr(n, seed)`` (4-connected, seeded U[0,1) move and stay costs, built as CSR
arrays without networkx; equal to ``compile_fts(grid_fts(n, seed))``) with ``base`` at (0,0),
``p1`` at (n-1,0), ``d1`` at (0,n-1), ``p2`` at (n-1,n-1), ``d2`` at (n//2,n//2); the robot
starts at ``base`` and the task is the thesis's pick-up-and-deliver formula below with γ = 10.

Two modes:

- ``--n N ...`` (Table 2.1): per n, FTS and automaton sizes, product states and edges (the states
  built: all of them for ``--method full``, the reachable ones for ``on-the-fly``), the median time
  of each stage over ``--repeat`` runs after one warm-up (translation with a cleared cache; ``grid``
  is the CSR grid's construction; ``total`` is the end-to-end ``plan()`` of the CSR FTS), the
  ``tracemalloc`` peak of one further run (``peak MB``) and the fresh worker's ``resource.getrusage``
  maxrss (``rss MB``), and the optimal cost.
- ``--states S ...`` (issue 22, up to 10^8): the grid sized so that ``n·n·|Q| >= S``, planned ONCE
  in a fresh worker process per row (grid, translation, product, exact lasso; no warm-up, no
  tracemalloc): states, edges, the seconds of each stage and end to end, the worker's peak RSS,
  RSS bytes per product state and the product arrays' bytes per state (``indptr``, ``indices``,
  ``weights``, ``accepting``, measured from the arrays).

``--json OUT`` writes the rows (each with ``states, edges, seconds, peak_rss_mb, cost``).
``--translator own|spot`` picks the task's translator (the ``translator`` column; Spot's backend
runs in a forked child for this 7-proposition task, so its ``translate s`` includes the fork).

``python -m benchmarks scaling --n 5 10 20 50 100 [200 300] [--method full|on-the-fly] [--stretch K] [--translator own|spot]``
``python -m benchmarks scaling --states 1e7 3e7 1e8 [--json OUT]``
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time
import tracemalloc

import math
from pathlib import Path

from benchmarks.harness import CHECKOUT, Table, add_common_args, header
from ltl_envs.files import atomic_write
from ltl_envs.logic.buchi import Buchi
from ltl_envs.logic.translate import BACKENDS, translate
from planners import plan
from planners.fts import grid_csr
from planners.product import Product, build_product
from planners.search import optimal_lasso

__all__ = ["main", "TASK", "task_cells", "task_fts", "grid_side", "product_bytes", "run_one", "run_states"]

TASK = ("<>(p1 && <>d1) && <>(p2 && <>d2) && [](p1 -> X(!p2 U d1)) && [](p2 -> X(!p1 U d2)) "
        "&& <>[] base")
GAMMA = 10.0


def task_cells(n: int) -> dict:
    """The labelled cells of the n x n grid of Table 2.1 (cell -> propositions)."""
    cells = {(0, 0): {"base"}, (n - 1, 0): {"p1"}, (0, n - 1): {"d1"}, (n - 1, n - 1): {"p2"},
             (n // 2, n // 2): {"d2"}}
    merged: dict = {}
    for c, props in cells.items():
        merged.setdefault(c, set()).update(props)
    return merged


def task_fts(n: int, seed: int):
    """The labelled n x n grid of Table 2.1 as a CompiledFTS, built from arrays (no networkx)."""
    return grid_csr(n, seed=seed, labels=task_cells(n), initial=(0, 0))


def grid_side(states: float, n_q: int) -> int:
    """The least n with ``n * n * n_q >= states`` (the full product's state count).

    >>> grid_side(1e8, 22), 2133 * 2133 * 22 >= 1e8 > 2132 * 2132 * 22
    (2133, True)
    """
    n = max(1, math.isqrt(max(int(math.ceil(states / n_q)) - 1, 0)) + 1)
    while (n - 1) ** 2 * n_q >= states and n > 1:
        n -= 1
    return n


def product_bytes(p: Product) -> int:
    """Bytes of a product's arrays (CSR ``indptr``, ``indices``, ``weights``, the ``dist_part``
    buffer when it is one, ``accepting``, ``initial``), measured from the arrays."""
    arrays = [p.indptr, p.indices, p.weights, p.accepting, p.initial]
    if p.dist_part.base is None and p.dist_part.strides != (0,):
        arrays.append(p.dist_part)
    return int(sum(a.nbytes for a in arrays))


def stretched(buchi, k: int):
    """The automaton times a ``k``-state step counter: same language, ``k`` times the states.

    ltl2ba's automaton for :data:`TASK` has 75 states where ours has 22; ``k = 3`` or ``4``
    puts the product at the size the thesis planner faced (6.75 M states at n = 300).
    """
    if k <= 1:
        return buchi
    nq = buchi.n_states
    edges = [[(t * k + (c + 1) % k, g) for t, g in buchi.edges[q]] for q in range(nq) for c in range(k)]
    return Buchi(buchi.ap, edges, [q * k for q in buchi.initial],
                 [q * k + c for q in buchi.accepting for c in range(k)], formula=buchi.formula)


def _clear_translations() -> None:
    """Empty the translator's caches, so every run times a real translation."""
    translate.cache_clear()


def run_one(n: int, seed: int, repeat: int, method: str, stretch: int = 1, translator: str = "own") -> dict:
    """Measure one grid size, the task translated by ``translator``; returns the row as a dict."""
    stages = {"translate": [], "grid": [], "build": [], "search": [], "total": []}
    result = None
    for k in range(repeat + 1):  # run 0 is the warm-up
        _clear_translations()
        t0 = time.perf_counter()
        buchi = stretched(translate(TASK, backend=translator), stretch)
        t1 = time.perf_counter()
        g = task_fts(n, seed)
        t2 = time.perf_counter()
        product = build_product(g, buchi, method=method)
        t3 = time.perf_counter()
        lasso = optimal_lasso(product, gamma=GAMMA)
        t4 = time.perf_counter()
        del product
        _clear_translations()
        t5 = time.perf_counter()
        result = plan(g, stretched(translate(TASK, backend=translator), stretch), gamma=GAMMA, method=method)
        t6 = time.perf_counter()
        if k:
            for name, dt in zip(stages, (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t6 - t5)):
                stages[name].append(dt)
    _clear_translations()
    tracemalloc.start()
    plan(g, stretched(translate(TASK, backend=translator), stretch), gamma=GAMMA, method=method)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    st = result.stats
    row = {"n": n, "fts": g.n_nodes, "translator": translator, "q": st["buchi_states"], "states": st["product_states"],
           "edges": st["product_edges"], "peak_mb": peak / 2**20, "cost": result.cost,
           "examined": st.get("examined")}
    row.update({f"{k}_s": statistics.median(v) for k, v in stages.items()})
    row["seconds"] = row["total_s"]
    return row


def run_states(states: float, seed: int, stretch: int = 1, translator: str = "own") -> dict:
    """Plan the grid of ``grid_side(states, |Q|)`` once (grid, translation, product, exact lasso)."""
    t0 = time.perf_counter()
    buchi = stretched(translate(TASK, backend=translator), stretch)
    t1 = time.perf_counter()
    n = grid_side(states, buchi.n_states)
    g = task_fts(n, seed)
    t2 = time.perf_counter()
    product = build_product(g, buchi, method="full")
    t3 = time.perf_counter()
    lasso = optimal_lasso(product, gamma=GAMMA)
    t4 = time.perf_counter()
    n_states, n_edges = product.stats["states"], product.stats["edges"]
    return {"target": states, "n": n, "fts": g.n_nodes, "translator": translator, "q": buchi.n_states,
            "states": n_states, "edges": n_edges, "translate_s": t1 - t0, "grid_s": t2 - t1, "build_s": t3 - t2,
            "search_s": t4 - t3, "seconds": t4 - t0, "cost": lasso.cost, "examined": lasso.stats.get("examined"),
            "array_bytes_per_state": product_bytes(product) / n_states}


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB on Linux


def _worker(n: int, seed: int, repeat: int, method: str, stretch: int, translator: str = "own") -> dict:
    row = run_one(n, seed, repeat, method, stretch, translator)
    row["rss_mb"] = row["peak_rss_mb"] = _rss_mb()
    return row


def _states_worker(states: float, seed: int, stretch: int, translator: str) -> dict:
    row = run_states(states, seed, stretch, translator)
    row["rss_mb"] = row["peak_rss_mb"] = _rss_mb()
    row["rss_bytes_per_state"] = row["peak_rss_mb"] * 2**20 / row["states"]
    return row


def _in_worker(flag: list[str], args) -> dict | None:
    """Run one row in a fresh interpreter (so its RSS high-water mark is the row's own)."""
    cmd = [sys.executable, "-m", "benchmarks.suites.scaling", *flag, "--seed", str(args.seed), "--repeat",
           str(args.repeat), "--method", args.method, "--stretch", str(args.stretch), "--translator", args.translator]
    root = str(CHECKOUT)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [root, os.environ.get("PYTHONPATH")])))
    out = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=root)
    if out.returncode != 0:
        print(f"{' '.join(flag)}: worker failed:\n{out.stderr}", file=sys.stderr)
        return None
    return json.loads(out.stdout.strip().splitlines()[-1])


def _states_arg(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--states takes numbers such as 1e7, got {text!r}") from None
    if not (math.isfinite(x) and x >= 1):
        raise argparse.ArgumentTypeError(f"--states must be >= 1, got {text!r}")
    return x


def main(argv: list[str] | None = None) -> int:
    """Run the suite; returns 0 (a suite asserts nothing), 1 if a worker failed."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks scaling", description=__doc__.splitlines()[0])
    add_common_args(parser, seed=2014)
    parser.add_argument("--n", type=int, nargs="+", default=None, help="grid sizes (default 5 10 20 50 100)")
    parser.add_argument("--states", type=_states_arg, nargs="+", default=None,
                        help="product state counts to reach, e.g. 1e7 3e7 1e8 (one fresh worker and one run each)")
    parser.add_argument("--json", type=Path, default=None, metavar="OUT", help="also write the rows as JSON")
    parser.add_argument("--method", choices=["full", "on-the-fly"], default="full")
    parser.add_argument("--stretch", type=int, default=1,
                        help="multiply the automaton by a K-state step counter (same language) to "
                             "reach ltl2ba's 75 states: K=3 -> 66, K=4 -> 88 (default 1)")
    parser.add_argument("--translator", choices=BACKENDS, default="own",
                        help="LTL translator of the task (default own; spot needs ltl-envs[spot])")
    parser.add_argument("--in-process", action="store_true",
                        help="measure in this process (rss MB is then the maximum so far)")
    parser.add_argument("--worker", type=int, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--states-worker", type=float, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker is not None:
        print(json.dumps(_worker(args.worker, args.seed, args.repeat, args.method, args.stretch, args.translator)))
        return 0
    if args.states_worker is not None:
        print(json.dumps(_states_worker(args.states_worker, args.seed, args.stretch, args.translator)))
        return 0
    rows: list[dict] = []
    status = 0
    if args.states is None or args.n is not None:
        print(header("scaling", seed=args.seed) + f"   method {args.method}   gamma {GAMMA:g}   stretch {args.stretch}"
              f"   translator {args.translator}")
        table = Table(["n", "|FTS|", "translator", "|Q|", "product st", "product ed", "translate s", "grid s", "build s",
                       "search s", "total s", "peak MB", "rss MB", "cost"],
                      widths=[5, 10, 11, 5, 12, 12, 12, 10, 10, 10, 10, 9, 8, 10])
        table.print_header()
        for n in args.n or [5, 10, 20, 50, 100]:
            row = (_worker(n, args.seed, args.repeat, args.method, args.stretch, args.translator) if args.in_process
                   else _in_worker(["--worker", str(n)], args))
            if row is None:
                return 1
            rows.append(row)
            table.add([row["n"], row["fts"], row["translator"], row["q"], row["states"], row["edges"], row["translate_s"],
                       row["grid_s"], row["build_s"], row["search_s"], row["total_s"], row["peak_mb"],
                       row["rss_mb"], row["cost"]])
        table.write_csv(args.csv)
    if args.states is not None:
        print(header("scaling", seed=args.seed) + f"   method full   gamma {GAMMA:g}   stretch {args.stretch}"
              f"   translator {args.translator}   one run per row")
        big = Table(["target", "n", "|Q|", "states", "edges", "grid s", "build s", "search s", "total s", "peak RSS MB",
                     "RSS B/state", "arrays B/state", "cost"],
                    widths=[8, 6, 5, 13, 14, 10, 9, 10, 9, 12, 12, 15, 10])
        big.print_header()
        for x in args.states:
            row = (_states_worker(x, args.seed, args.stretch, args.translator) if args.in_process
                   else _in_worker(["--states-worker", repr(x)], args))
            if row is None:
                status = 1
                break
            rows.append(row)
            big.add([f"{x:.3g}", row["n"], row["q"], row["states"], row["edges"], row["grid_s"], row["build_s"],
                     row["search_s"], row["seconds"], row["peak_rss_mb"], row["rss_bytes_per_state"],
                     row["array_bytes_per_state"], row["cost"]])
        if args.n is None:
            big.write_csv(args.csv)
    if args.json is not None:
        atomic_write(args.json, json.dumps(rows, indent=1) + "\n")
    return status


if __name__ == "__main__":
    sys.exit(main())
