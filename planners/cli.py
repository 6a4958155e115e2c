"""``ltl-envs plan``: plan from an FTS file and an LTL formula on the command line (thesis Alg. 1).

``ltl-envs plan FTS.json FORMULA [--gamma G] [--alpha A] [--hard H --soft S]
[--method full|on-the-fly] [--initial NODE]`` reads networkx node-link JSON
(:func:`planners.fts.fts_from_json`), plans, and prints the prefix, the suffix (repeated
forever), the actions (for composed FTS whose nodes are ``(region, action)`` or
``(region, internal, action)`` tuples), the costs and the statistics. Errors go to stderr
with exit status 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any, Sequence

from ltl_envs.errors import LtlEnvsError

__all__ = ["plan_main"]


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="ltl-envs plan", description="Optimal prefix-suffix plan of an FTS for an LTL task.")
    p.add_argument("fts", help="FTS as networkx node-link JSON (nodes with 'label' lists, links with 'weight')")
    p.add_argument("formula", nargs="?", default=None, help="LTL task (Spot or ltl2ba syntax)")
    p.add_argument("--gamma", type=float, default=1.0, help="suffix weight of eq. 2.10 (default %(default)s)")
    p.add_argument("--alpha", type=float, default=None, help="plan in the relaxed product with this α (Sec. 3.2)")
    p.add_argument("--hard", default=None, help="hard task (never relaxed, Sec. 3.3)")
    p.add_argument("--soft", default=None, help="soft task (relaxed with --alpha, Sec. 3.3)")
    p.add_argument("--method", default="full", choices=["full", "on-the-fly"], help="product construction")
    p.add_argument("--initial", default=None,
                   help="initial node as JSON (e.g. '[0, 0]' or '\"base\"'); default: the file's graph.initial")
    return p


def _node_text(x: Any) -> str:
    return repr(x) if not isinstance(x, str) else x


def _action(x: Any) -> str | None:
    if isinstance(x, tuple) and len(x) in (2, 3) and (x[-1] is None or isinstance(x[-1], str)):
        return x[-1]
    return None


def _print_plan(p: Any) -> None:
    print("prefix: " + " -> ".join(_node_text(x) for x in p.prefix))
    print("suffix: " + " -> ".join(_node_text(x) for x in p.suffix) + "   (repeated)")
    nodes = list(p.prefix) + list(p.suffix)
    if nodes and all(isinstance(x, tuple) and len(x) in (2, 3) for x in nodes):
        acts = [(k, _action(x)) for k, x in enumerate(nodes)]
        if any(a for _, a in acts):
            print("actions:")
            n_pre = len(p.prefix)
            for k, a in acts:
                if a:
                    part = "prefix" if k < n_pre else "suffix"
                    print(f"  {part:<6} at {_node_text(nodes[k][0])}: {a}")
    print(f"prefix cost: {p.prefix_cost:.6g}")
    print(f"suffix cost: {p.suffix_cost:.6g}")
    print(f"cost: {p.cost:.6g} = prefix + {p.gamma:g} * suffix")
    if p.alpha is not None:
        print(f"cost_tau: {p.cost_tau:.6g}   dist_phi: {p.dist_phi:.6g}   alpha: {p.alpha:g}")
    print("stats: " + ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                                for k, v in p.stats.items()))


def plan_main(argv: Sequence[str] | None = None) -> int:
    """Run ``ltl-envs plan``; returns the exit status (0 ok, 2 error)."""
    parser = _parser()
    try:
        ns = parser.parse_args(list(sys.argv[1:] if argv is None else argv))
    except SystemExit as exc:  # argparse already printed the usage error
        return int(exc.code or 0) if exc.code in (0, None) else 2
    from .fts import fts_from_json
    from .plan import plan

    try:
        fts = fts_from_json(ns.fts)
        initial = None
        if ns.initial is not None:
            try:
                initial = json.loads(ns.initial)
            except json.JSONDecodeError:
                initial = ns.initial  # a bare node name
            if isinstance(initial, list):
                initial = tuple(initial) if tuple(initial) in fts else [tuple(x) if isinstance(x, list) else x
                                                                        for x in initial]
        if (ns.hard or ns.soft) and ns.formula:
            raise ValueError("give either FORMULA or --hard/--soft, not both")
        if not (ns.hard or ns.soft or ns.formula):
            raise ValueError("no task: give FORMULA or --hard/--soft")
        p = plan(fts, ns.formula, gamma=ns.gamma, initial=initial, method=ns.method, alpha=ns.alpha,
                 hard=ns.hard, soft=ns.soft)
    except (LtlEnvsError, ValueError, TypeError) as exc:
        print(f"ltl-envs plan: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2
    _print_plan(p)
    return 0
