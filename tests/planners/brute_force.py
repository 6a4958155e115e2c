"""Independent exhaustive references for the planner, over the FTS itself (no product code).

Two references, neither of which uses ``planners.product`` or ``planners.search``:

* :func:`semantic_optimum` enumerates every lasso of the FTS with bounded lengths — a prefix
  walk ``π0 .. πk`` from an initial node and a closed walk ``πk -> πk+1 -> .. -> πm -> πk`` —
  and checks its trace with the reference LTL evaluator: the word is
  ``L(π0) .. L(πk-1) · (L(πk) .. L(πm))^ω`` (the automaton reads a node's label when leaving
  it). It gives the cheapest *satisfying FTS lasso* within the bounds.
* :func:`run_optimum` is eq. 2.10 itself, computed without a product graph: the cheapest
  prefix walk whose automaton run (subset simulation with ``Buchi.successors``) can be in an
  accepting state ``q`` at ``πk``, plus γ times the cheapest closed walk at ``πk`` along which
  a run leads from ``q`` back to ``q``; both by Bellman-Ford over (node, state set) until no
  cost improves, so without length bounds.

The two differ on purpose: eq. 2.10 charges the product's cycle, which must return to the
*same automaton state*, so it may have to go around the FTS cycle several times (the cheapest
satisfying FTS lasso is a lower bound on eq. 2.10, and feasibility coincides).
"""

from __future__ import annotations

import math
from typing import Any, Iterator

import networkx as nx

from ltl_envs.logic.buchi import Buchi
from ltl_envs.logic.evaluate import evaluate

__all__ = ["walks", "lassos", "semantic_optimum", "run_optimum"]


def walks(fts: nx.DiGraph, start: Any, max_len: int) -> Iterator[tuple[list, float]]:
    """All walks from ``start`` with 0 .. ``max_len`` edges, with their costs."""
    stack = [([start], 0.0)]
    while stack:
        path, cost = stack.pop()
        yield path, cost
        if len(path) - 1 < max_len:
            for _, v, w in fts.out_edges(path[-1], data="weight"):
                stack.append((path + [v], cost + float(w)))


def lassos(fts: nx.DiGraph, initial: list, max_prefix: int, max_cycle: int) -> Iterator[tuple]:
    """``(prefix, cycle, prefix_cost, cycle_cost)``: prefix ``[π0..πk]``, cycle ``[πk..πm]`` closed by ``πm -> πk``."""
    cycles: dict[Any, list] = {}
    for v in fts.nodes:
        out = []
        for path, cost in walks(fts, v, max_cycle - 1):
            w = fts.get_edge_data(path[-1], v)
            if w is not None:
                out.append((path, cost + float(w["weight"])))
        cycles[v] = out
    for s in initial:
        for pre, pc in walks(fts, s, max_prefix):
            for cyc, cc in cycles[pre[-1]]:
                yield pre, cyc, pc, cc


def _label(fts: nx.DiGraph, v: Any) -> set:
    lab = fts.nodes[v].get("label") or ()
    return {lab} if isinstance(lab, str) else set(lab)


def semantic_optimum(fts: nx.DiGraph, formula: Any, initial: list, gamma: float, *,
                     max_prefix: int = 4, max_cycle: int = 4) -> tuple[float, list, list] | None:
    """Cheapest FTS lasso (within the bounds) whose trace satisfies ``formula``; None if none does."""
    best = None
    for pre, cyc, pc, cc in lassos(fts, initial, max_prefix, max_cycle):
        total = pc + gamma * cc
        if best is not None and total >= best[0]:
            continue
        if evaluate(formula, [_label(fts, v) for v in pre[:-1]], [_label(fts, v) for v in cyc]):
            best = (total, pre, cyc)
    return best


def _relax(fts: nx.DiGraph, buchi: Buchi, start: dict) -> dict:
    """Bellman-Ford over (node, automaton state set): least cost of walks of >= 1 edge from ``start``."""
    best: dict = {}
    frontier = dict(start)
    while frontier:
        nxt: dict = {}
        for (v, S), c in frontier.items():
            S2 = buchi.step(S, _label(fts, v))
            if not S2:
                continue
            for _, u, w in fts.out_edges(v, data="weight"):
                key = (u, S2)
                c2 = c + float(w)
                if c2 < best.get(key, math.inf):
                    best[key] = c2
                    nxt[key] = c2
        frontier = nxt
    return best


def run_optimum(fts: nx.DiGraph, buchi: Buchi, initial: list, gamma: float) -> float | None:
    """The optimum of eq. 2.10 over product lassos, computed on the FTS with automaton runs."""
    start = {(s, frozenset(buchi.initial)): 0.0 for s in initial}
    reach = dict(start)
    for k, c in _relax(fts, buchi, start).items():
        reach[k] = min(c, reach.get(k, math.inf))
    best = None
    for (v, S), pc in reach.items():
        for q in S & buchi.accepting:
            loops = _relax(fts, buchi, {(v, frozenset((q,))): 0.0})
            cc = min((c for (u, S2), c in loops.items() if u == v and q in S2), default=math.inf)
            if math.isfinite(cc) and (best is None or pc + gamma * cc < best):
                best = pc + gamma * cc
    return best
