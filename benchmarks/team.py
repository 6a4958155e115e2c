"""Team planner (thesis Ch. 4.1): clusters vs the centralised product of all agents.

Workload: ``R`` robots, each on its own ``k x k`` grid (``planners.fts.grid_fts``, unit moves,
stay cost 1) with its own propositions ``ri.g1`` (corner (0,0)), ``ri.g2`` (opposite corner)
and ``ri.m`` (centre). Robot ``i``'s task is ``[]<> ri.g1 && []<> ri.g2``; for ``--pairs P``
the robots 0..2P-1 are paired, robot ``2j`` also asking ``[]<>(r2j.m && r2j+1.m)`` (meet its
partner at the centres), which makes ``{2j, 2j+1}`` a dependency cluster (Def. 4.3) and the
others singletons. ``--chain`` instead links every robot to the next (one cluster of ``R``).

Per case: the clusters' sizes, the largest composed FTS |T_Θ| (eq. 4.3) and relaxed
intersection |Ã_Θ| (Def. 4.4), the product states and edges built (summed over clusters),
the median ``plan_team`` time over ``--repeat`` runs, its ``tracemalloc`` peak, and for
comparison the centralised product of *all* agents as one cluster: |T_N|, |Ã_N| and
``|T_N|·|Ã_N|`` (computed, not built). The centralised plan is built and timed (once, by
``planners.team``'s Alg. 15 on the whole team) only when it has at most ``--central-budget``
states and ``--central-edges`` edges (|T_N| edges x |Ã_N| edges); ``-`` otherwise. ``cost`` is
the sum of the clusters' balanced-run costs, ``central cost`` the centralised run's.

``python -m benchmarks team [--robots 2 3 4 8 16] [--grid 3] [--pairs 1] [--method full|on-the-fly]``
"""

from __future__ import annotations

import argparse
import time
import tracemalloc

from benchmarks._harness import Table, add_common_args, header

__all__ = ["main", "team"]


def team(robots: int, k: int, pairs: int, chain: bool, seed: int):
    """``(ftss, tasks, initial)`` of the workload in the module docstring."""
    from planners.fts import grid_fts, label_cells

    ftss, tasks, initial = {}, {}, {}
    for i in range(robots):
        r = f"r{i}"
        g = grid_fts(k, seed=seed + i, weights="unit", self_loop_weight=1.0)
        label_cells(g, {(0, 0): {f"{r}.g1"}, (k - 1, k - 1): {f"{r}.g2"}, (k // 2, k // 2): {f"{r}.m"}})
        ftss[r], initial[r] = g, (0, k - 1)
        tasks[r] = f"[]<> {r}.g1 && []<> {r}.g2"
    links = [(i, i + 1) for i in range(robots - 1)] if chain else \
        [(2 * j, 2 * j + 1) for j in range(min(pairs, robots // 2))]
    for i, j in links:
        tasks[f"r{i}"] += f" && []<> (r{i}.m && r{j}.m)"
    return ftss, tasks, initial


def _central(ftss, tasks, initial, method):
    """Alg. 15 on the whole team as one cluster (the centralised product), same tasks."""
    from planners.team import _cluster_fb, _validate

    inp = _validate(ftss, tasks, 10.0, None, 1.0, initial, method)
    return _cluster_fb(list(ftss), inp, 0)


def _sizes(ftss, tasks):
    """|T_N|, its edges, |Ã_N| and its edges for the whole team as one cluster (eq. 4.3, Def. 4.4)."""
    import math

    from ltl_envs.logic import translate

    autos = [translate(t) for t in tasks.values()]
    return (math.prod(g.number_of_nodes() for g in ftss.values()),
            math.prod(g.number_of_edges() for g in ftss.values()),
            math.prod(b.n_states for b in autos) * len(autos),
            math.prod(b.n_edges for b in autos) * len(autos))


def _big(n: int):
    """Exact below 10^7, else ``1.2e+18`` (the centralised sizes explode)."""
    return n if n < 10**7 else f"{float(n):.1e}"


def _measure(fn, repeat):
    times = []
    out = None
    for _ in range(max(1, repeat)):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    times.sort()
    tracemalloc.start()
    fn()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return out, times[len(times) // 2], peak / 2**20


def main(argv: list[str] | None = None) -> int:
    """Run the suite; returns 0 (a suite asserts nothing)."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks team", description=__doc__.splitlines()[0])
    add_common_args(parser, seed=2014)
    parser.add_argument("--robots", type=int, nargs="+", default=[2, 3, 4, 8, 16])
    parser.add_argument("--grid", type=int, default=3, help="grid side k of every robot's workspace")
    parser.add_argument("--pairs", type=int, default=1, help="meeting pairs (clusters of two)")
    parser.add_argument("--chain", action="store_true", help="link every robot to the next: one cluster")
    parser.add_argument("--method", choices=["full", "on-the-fly"], default="full")
    parser.add_argument("--central-budget", type=int, default=200_000,
                        help="build the centralised product only up to this many states")
    parser.add_argument("--central-edges", type=int, default=10_000_000,
                        help="... and this many edges (|T_N| edges x |Ã_N| edges, exact for the full product)")
    args = parser.parse_args(argv)
    from planners.team import plan_team

    print(header("team", seed=args.seed) + f"   grid {args.grid}x{args.grid}   method {args.method}   "
          f"{'chain' if args.chain else f'pairs {args.pairs}'}")
    table = Table(["robots", "clusters", "max |T_Θ|", "max |Ã_Θ|", "product st", "product ed", "plan s",
                   "peak MB", "|T_N|", "|Ã_N|", "central st", "central s", "cost",
                   "central cost"], widths=[7, 12, 11, 11, 12, 12, 9, 9, 10, 10, 12, 11, 9, 14])
    table.print_header()
    for r in args.robots:
        ftss, tasks, initial = team(r, args.grid, args.pairs, args.chain, args.seed)
        tp, secs, peak = _measure(lambda: plan_team(ftss, tasks, initial=initial, method=args.method),
                                  args.repeat)
        cs = tp.stats["clusters"]
        sizes = sorted((len(c) for c in tp.clusters), reverse=True)
        shape = "+".join(f"{sizes.count(s)}x{s}" for s in sorted(set(sizes), reverse=True))
        n_t, e_t, n_q, e_q = _sizes(ftss, tasks)
        central_st = n_t * n_q
        central_s = central_cost = None
        if central_st <= args.central_budget and e_t * e_q <= args.central_edges:
            out, central_s, _ = _measure(lambda: _central(ftss, tasks, initial, args.method), 1)
            central_cost = out[2]["cost"]
        table.add([r, shape, max(c["joint_states"] for c in cs),
                   max((c.get("intersection_states") or 0) for c in cs),
                   sum(c["product_states"] or 0 for c in cs), sum(c["product_edges"] or 0 for c in cs),
                   secs, peak, _big(n_t), _big(n_q), _big(central_st), central_s, tp.cost, central_cost])
    table.write_csv(args.csv)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
