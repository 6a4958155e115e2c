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

Then the PettingZoo built-ins (``--part builtins``; ``--part synthetic`` for the grid workload
alone): four_robots_v0, two_agents_v0 and team_grid_v0 with ``--team-robots`` robots (4 x 4 grid,
``meet_fraction = --team-meet / (robots - 1)``: about that many meeting partners per robot), each
planned from its start regions (seed ``--seed``) with α = ``--alpha`` (default 100, the
``TeamPlannerAgent`` default), in the same columns; a case with a cluster whose product would exceed ``--central-edges``
(|T_Θ| edges x |Ã_Θ| edges) is not planned (``-``; its |T_Θ| and |Ã_Θ| are shown). Per agent: its cluster, cost_τ and dist_φ.
Last, the four-robot candidates (thesis Sec. 4.1, :func:`planners.team.pareto` over α in
``--alphas`` and β ∈ {(1, 1), β4 = 0}): α, β1, β4, dist_φ1, dist_φ4, cost_τ1, cost_τ4, whether
robots 1 and 4 meet on the joint run, and robot 3's dist_φ3 / cost_τ3 (its least-violating plan).

``python -m benchmarks team [--robots 2 3 4 8 16] [--grid 3] [--pairs 1] [--method full|on-the-fly]
[--part all|synthetic|builtins] [--team-robots 2 4 8 16] [--alpha 100] [--alphas 10 30 100]
[--translator own|spot]``; the last column of the cluster tables is the tasks' translator.
"""

from __future__ import annotations

import argparse
import math
import time
import tracemalloc

from benchmarks.harness import Table, add_common_args, header
from ltl_envs.logic import translate
from ltl_envs.logic.translate import BACKENDS
from ltl_envs.multiagent import parallel_env
from planners.fts import grid_fts, label_cells

__all__ = ["main", "team"]


def team(robots: int, k: int, pairs: int, chain: bool, seed: int):
    """``(ftss, tasks, initial)`` of the workload in the module docstring."""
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


def _central(ftss, tasks, initial, method, alpha=None, translator="own"):
    """Alg. 15 on the whole team as one cluster (the centralised product), same tasks."""
    from planners.team import plan_cluster, validate_inputs

    inp = validate_inputs(ftss, tasks, 10.0 if alpha is None else alpha, None, 1.0, initial, method, translator)
    return plan_cluster(list(ftss), inp, 0)


def _sizes(ftss, tasks, translator="own"):
    """|T_N|, its edges, |Ã_N| and its edges for the whole team as one cluster (eq. 4.3, Def. 4.4)."""
    autos = [translate(getattr(t, "combined", t), backend=translator) for t in tasks.values()]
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


_COLUMNS = ["clusters", "max |T_Θ|", "max |Ã_Θ|", "product st", "product ed", "plan s", "peak MB", "|T_N|",
            "|Ã_N|", "central st", "central s", "cost", "central cost", "translator"]
_WIDTHS = [12, 11, 11, 12, 12, 9, 9, 10, 10, 12, 11, 9, 14, 11]


def _row(ftss, tasks, initial, args, alpha=None):
    """``(plan, cells)`` of one case in the columns of ``_COLUMNS`` (``plan`` None if over budget)."""
    from planners.team import plan_team, validate_inputs

    kw = {} if alpha is None else {"alpha": alpha}
    tr = args.translator
    inp = validate_inputs(ftss, tasks, 10.0 if alpha is None else alpha, None, 1.0, initial, args.method, tr)
    sizes = sorted((len(c) for c in inp.clusters), reverse=True)
    shape = "+".join(f"{sizes.count(s)}x{s}" for s in sorted(set(sizes), reverse=True))
    n_t, e_t, n_q, e_q = _sizes(ftss, tasks, tr)
    central_st = n_t * n_q
    big = [c for c in inp.clusters if len(c) > 1]
    est = [_sizes({a: ftss[a] for a in c}, {a: tasks[a] for a in c}, tr) for c in big]
    if any(e_t1 * e_q1 > args.central_edges for _, e_t1, _, e_q1 in est):  # too big to build here
        return None, [shape, _big(max(n for n, *_ in est)), _big(max(q for _, _, q, _ in est)), None, None,
                      None, None, _big(n_t), _big(n_q), _big(central_st), None, None, None, tr]
    tp, secs, peak = _measure(lambda: plan_team(ftss, tasks, initial=initial, method=args.method, translator=tr, **kw),
                              args.repeat)
    cs = tp.stats["clusters"]
    central_s = central_cost = None
    if central_st <= args.central_budget and e_t * e_q <= args.central_edges:
        out, central_s, _ = _measure(lambda: _central(ftss, tasks, initial, args.method, alpha, tr), 1)
        central_cost = out[2]["cost"]
    return tp, [shape, max(c["joint_states"] for c in cs), max((c.get("intersection_states") or 0) for c in cs),
                sum(c["product_states"] or 0 for c in cs), sum(c["product_edges"] or 0 for c in cs),
                secs, peak, _big(n_t), _big(n_q), _big(central_st), central_s, tp.cost, central_cost, tr]


def builtin_cases(team_robots, meet: float, seed: int):
    """``[(label, env)]``: the PettingZoo built-ins, reset with ``seed``."""
    cases = [("four_robots_v0", parallel_env("four_robots_v0")), ("two_agents_v0", parallel_env("two_agents_v0"))]
    for r in team_robots:
        frac = min(1.0, meet / (r - 1)) if r > 1 else 0.0
        cases.append((f"team_grid_v0 r={r}", parallel_env("team_grid_v0", n=4, n_robots=r, seed=seed,
                                                          meet_fraction=frac)))
    for _, env in cases:
        env.reset(seed=seed)
    return cases


def _planning_inputs(env):
    return env.region_graphs(), env.tasks, env.initial_regions()


def four_robot_candidates(alphas, method: str = "full", seed: int = 0):
    """The thesis's Sec. 4.1 candidates: :func:`planners.team.pareto` on four_robots_v0 over
    ``alphas`` x {β = (1, 1), β4 = 0}."""
    from planners.team import pareto

    env = parallel_env("four_robots_v0")
    env.reset(seed=seed)
    ftss, tasks, initial = _planning_inputs(env)
    return pareto(ftss, tasks, alphas=alphas, betas=[None, {"r4": 0.0}], initial=initial, method=method)


def _meets(tp) -> bool:
    prefix, suffix = tp.joint[tp.agents["r1"].cluster]
    return any(s.get("r1") == "u4p" and s.get("r4") == "u4p" for s in prefix + suffix)


def main(argv: list[str] | None = None) -> int:
    """Run the suite; returns 0 (a suite asserts nothing)."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks team", description=__doc__.splitlines()[0])
    add_common_args(parser, seed=2014)
    parser.add_argument("--robots", type=int, nargs="+", default=[2, 3, 4, 8, 16])
    parser.add_argument("--grid", type=int, default=3, help="grid side k of every robot's workspace")
    parser.add_argument("--pairs", type=int, default=1, help="meeting pairs (clusters of two)")
    parser.add_argument("--chain", action="store_true", help="link every robot to the next: one cluster")
    parser.add_argument("--method", choices=["full", "on-the-fly"], default="full")
    parser.add_argument("--translator", choices=BACKENDS, default="own",
                        help="LTL translator of the tasks (default own; spot needs ltl-envs[spot])")
    parser.add_argument("--central-budget", type=int, default=200_000,
                        help="build the centralised product only up to this many states")
    parser.add_argument("--central-edges", type=int, default=10_000_000,
                        help="... and this many edges (|T_N| edges x |Ã_N| edges, exact for the full product)")
    parser.add_argument("--part", choices=["all", "synthetic", "builtins"], default="all")
    parser.add_argument("--team-robots", type=int, nargs="+", default=[2, 4, 8, 16],
                        help="robots of the team_grid_v0 cases")
    parser.add_argument("--team-meet", type=float, default=0.5,
                        help="expected meeting partners per robot in team_grid_v0")
    parser.add_argument("--alpha", type=float, default=100.0, help="α of the built-in plans")
    parser.add_argument("--alphas", type=float, nargs="+", default=[10.0, 30.0, 100.0],
                        help="α values of the four-robot candidates")
    args = parser.parse_args(argv)
    if any(r < 1 for r in args.robots + args.team_robots):
        parser.error("--robots and --team-robots must be at least 1")

    if args.part in ("all", "synthetic"):
        _synthetic(args)
    if args.part in ("all", "builtins"):
        _builtins(args)
    return 0


def _synthetic(args) -> None:
    print(header("team", seed=args.seed) + f"   grid {args.grid}x{args.grid}   method {args.method}   "
          f"{'chain' if args.chain else f'pairs {args.pairs}'}")
    table = Table(["robots"] + _COLUMNS, widths=[7] + _WIDTHS)
    table.print_header()
    for r in args.robots:
        ftss, tasks, initial = team(r, args.grid, args.pairs, args.chain, args.seed)
        _, cells = _row(ftss, tasks, initial, args)
        table.add([r] + cells)
    table.write_csv(args.csv)


def _builtins(args) -> None:
    print()
    print(f"team built-ins   seed {args.seed}   alpha {args.alpha:g}   method {args.method}   "
          f"team_grid_v0 4x4, meet_fraction {args.team_meet:g}/(robots-1)")
    table = Table(["env", "robots"] + _COLUMNS, widths=[20, 7] + _WIDTHS)
    table.print_header()
    per_agent = []
    for label, env in builtin_cases(args.team_robots, args.team_meet, args.seed):
        ftss, tasks, initial = _planning_inputs(env)
        tp, cells = _row(ftss, tasks, initial, args, alpha=args.alpha)
        table.add([label, len(ftss)] + cells)
        if tp is not None:
            per_agent += [(label, a, p.cluster, p.cost_tau, p.dist_phi) for a, p in tp.agents.items()]
    print()
    agents = Table(["env", "agent", "cluster", "cost_τ", "dist_φ"], widths=[20, 7, 8, 9, 8])
    agents.print_header()
    for row in per_agent:
        agents.add(list(row))
    print()
    print("four_robots_v0 candidates (thesis Sec. 4.1; planners.team.pareto over alpha x {beta=(1,1), beta4=0})")
    cand = Table(["α", "β1", "β4", "dist_φ1", "dist_φ4", "cost_τ1", "cost_τ4", "meet", "dist_φ3", "cost_τ3"],
                 widths=[6, 5, 5, 9, 9, 9, 9, 6, 9, 9])
    cand.print_header()
    for row in four_robot_candidates(args.alphas, args.method, args.seed):
        cand.add([row.alpha, row.beta["r1"], row.beta["r4"], row.dist_phi["r1"], row.dist_phi["r4"],
                  row.cost_tau["r1"], row.cost_tau["r4"], "yes" if _meets(row.plan) else "no",
                  row.dist_phi["r3"], row.cost_tau["r3"]])


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
