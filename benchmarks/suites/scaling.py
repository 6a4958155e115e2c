"""Planner scaling on n x n grids, thesis Table 2.1: translate, product, exact optimal lasso.

The FTS is ``grid_fts(n, seed)`` (4-connected, seeded U[0,1) move and stay costs) with
``base`` at (0,0), ``p1`` at (n-1,0), ``d1`` at (0,n-1), ``p2`` at (n-1,n-1), ``d2`` at
(n//2,n//2); the robot starts at ``base`` and the task is the thesis's pick-up-and-deliver
formula below with γ = 10. Per n: FTS and automaton sizes, product states and edges (the
states built: all of them for ``--method full``, the reachable ones for ``on-the-fly``), the
median time of each stage over ``--repeat`` runs after one warm-up (translation with a
cleared cache; ``compile`` is networkx -> CSR; ``total`` is the end-to-end ``plan()`` from
the networkx graph), the peak memory of one further run, and the optimal cost.

Peak memory: ``peak MB`` is ``tracemalloc``'s peak of traced allocations (Python objects and
numpy buffers) during one ``plan()`` call; ``rss MB`` is ``resource.getrusage`` maxrss of a
fresh worker process per n (interpreter, numpy/scipy/networkx, the graph and the planner).

``--translator own|spot`` picks the task's translator (the ``translator`` column; Spot's backend
runs in a forked child for this 7-proposition task, so its ``translate s`` includes the fork).

``python -m benchmarks scaling --n 5 10 20 50 100 [200 300] [--method full|on-the-fly] [--stretch K] [--translator own|spot]``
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

from benchmarks.harness import CHECKOUT, Table, add_common_args, header
from ltl_envs.logic.buchi import Buchi
from ltl_envs.logic.translate import BACKENDS, translate
from planners import plan
from planners.fts import compile_fts, grid_fts, label_cells
from planners.product import build_product
from planners.search import optimal_lasso

__all__ = ["main", "TASK", "task_fts", "run_one"]

TASK = ("<>(p1 && <>d1) && <>(p2 && <>d2) && [](p1 -> X(!p2 U d1)) && [](p2 -> X(!p1 U d2)) "
        "&& <>[] base")
GAMMA = 10.0


def task_fts(n: int, seed: int):
    """The labelled n x n grid of Table 2.1."""
    g = grid_fts(n, seed=seed)
    cells = {(0, 0): {"base"}, (n - 1, 0): {"p1"}, (0, n - 1): {"d1"}, (n - 1, n - 1): {"p2"},
             (n // 2, n // 2): {"d2"}}
    merged: dict = {}
    for c, props in cells.items():
        merged.setdefault(c, set()).update(props)
    label_cells(g, merged)
    g.graph["initial"] = (0, 0)
    return g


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
    g = task_fts(n, seed)
    stages = {"translate": [], "compile": [], "build": [], "search": [], "total": []}
    result = None
    for k in range(repeat + 1):  # run 0 is the warm-up
        _clear_translations()
        t0 = time.perf_counter()
        buchi = stretched(translate(TASK, backend=translator), stretch)
        t1 = time.perf_counter()
        cfts = compile_fts(g)
        t2 = time.perf_counter()
        product = build_product(cfts, buchi, method=method)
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
    row = {"n": n, "fts": g.number_of_nodes(), "translator": translator, "q": st["buchi_states"], "states": st["product_states"],
           "edges": st["product_edges"], "peak_mb": peak / 2**20, "cost": result.cost,
           "examined": st.get("examined")}
    row.update({f"{k}_s": statistics.median(v) for k, v in stages.items()})
    return row


def _worker(n: int, seed: int, repeat: int, method: str, stretch: int, translator: str = "own") -> dict:
    row = run_one(n, seed, repeat, method, stretch, translator)
    row["rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB on Linux
    return row


def main(argv: list[str] | None = None) -> int:
    """Run the suite; returns 0 (a suite asserts nothing)."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks scaling", description=__doc__.splitlines()[0])
    add_common_args(parser, seed=2014)
    parser.add_argument("--n", type=int, nargs="+", default=[5, 10, 20, 50, 100], help="grid sizes")
    parser.add_argument("--method", choices=["full", "on-the-fly"], default="full")
    parser.add_argument("--stretch", type=int, default=1,
                        help="multiply the automaton by a K-state step counter (same language) to "
                             "reach ltl2ba's 75 states: K=3 -> 66, K=4 -> 88 (default 1)")
    parser.add_argument("--translator", choices=BACKENDS, default="own",
                        help="LTL translator of the task (default own; spot needs ltl-envs[spot])")
    parser.add_argument("--in-process", action="store_true",
                        help="measure in this process (rss MB is then the maximum so far)")
    parser.add_argument("--worker", type=int, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker is not None:
        print(json.dumps(_worker(args.worker, args.seed, args.repeat, args.method, args.stretch, args.translator)))
        return 0
    print(header("scaling", seed=args.seed) + f"   method {args.method}   gamma {GAMMA:g}   stretch {args.stretch}"
          f"   translator {args.translator}")
    table = Table(["n", "|FTS|", "translator", "|Q|", "product st", "product ed", "translate s", "compile s", "build s",
                   "search s", "total s", "peak MB", "rss MB", "cost"],
                  widths=[5, 9, 11, 5, 12, 12, 13, 11, 9, 10, 9, 9, 8, 10])
    table.print_header()
    for n in args.n:
        if args.in_process:
            row = _worker(n, args.seed, args.repeat, args.method, args.stretch, args.translator)
        else:
            cmd = [sys.executable, "-m", "benchmarks.suites.scaling", "--worker", str(n), "--seed", str(args.seed),
                   "--repeat", str(args.repeat), "--method", args.method, "--stretch", str(args.stretch), "--translator", args.translator]
            root = str(CHECKOUT)
            env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [root, os.environ.get("PYTHONPATH")])))
            out = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=root)
            if out.returncode != 0:
                print(f"n={n}: worker failed:\n{out.stderr}", file=sys.stderr)
                return 1
            row = json.loads(out.stdout.strip().splitlines()[-1])
        table.add([row["n"], row["fts"], row["translator"], row["q"], row["states"], row["edges"], row["translate_s"],
                   row["compile_s"], row["build_s"], row["search_s"], row["total_s"], row["peak_mb"],
                   row["rss_mb"], row["cost"]])
    table.write_csv(args.csv)
    return 0


if __name__ == "__main__":
    sys.exit(main())
