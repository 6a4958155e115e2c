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

import heapq
import itertools
import math
from typing import Any, Iterator

import networkx as nx

from ltl_envs.logic.buchi import Buchi
from ltl_envs.logic.evaluate import evaluate

__all__ = ["walks", "lassos", "semantic_optimum", "run_optimum", "team_run_optimum", "team_generalized_optimum"]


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


# ---- teams (thesis Ch. 4.1) ---------------------------------------------------------------------------
# A team is ``ftss[i]`` (one networkx FTS per member, in cluster order), ``automata[i]`` (the Büchi
# automaton of member i's task) and ``initial[i]``. The references below enumerate the joint moves
# of eq. 4.3 and the automaton moves of Def. 4.4 explicitly (dicts and tuples, itertools and heapq)
# from ``Buchi.edges`` and ``Buchi.distance``; they share no code with planners.


def _joint_label(ftss: list, nodes: tuple) -> set:
    out: set = set()
    for g, v in zip(ftss, nodes):
        out |= _label(g, v)
    return out


def _team_moves(ftss: list, automata: list, beta: list, alpha: float, exact: bool, state: tuple):
    """Successors ``(state2, weight)`` of a state ``(nodes, qs)`` (no counter): W_Θ + α Σ β_i Dist_i."""
    nodes, qs = state
    letter = _joint_label(ftss, nodes)
    auto_moves = []
    for b, q in zip(automata, qs):
        opts = []
        for t, _ in b.edges[q]:
            d = b.distance(letter, q, t)
            if d is not None and (d == 0 or not exact):
                opts.append((t, d))
        auto_moves.append(opts)
    motion = [[(v, float(w)) for _, v, w in g.out_edges(u, data="weight")] for g, u in zip(ftss, nodes)]
    for mv in itertools.product(*motion):
        w = sum(x[1] for x in mv)
        for am in itertools.product(*auto_moves):
            d = sum(bi * x[1] for bi, x in zip(beta, am))
            yield (tuple(x[0] for x in mv), tuple(x[0] for x in am)), w + alpha * d


def _next_counter(automata: list, qs: tuple, k: int) -> int:
    """Def. 4.4's counter (0-based), passing every member accepting at ``qs`` and stopping at the wrap."""
    for _ in range(len(automata)):
        if qs[k] not in automata[k].accepting:
            return k
        k += 1
        if k == len(automata):
            return 0
    return k


def _min_costs(pairs) -> dict:
    out: dict = {}
    for t, w in pairs:
        if w < out.get(t, math.inf):
            out[t] = w
    return out


def _memo(succ):
    cache: dict = {}

    def f(s):
        out = cache.get(s)
        if out is None:
            out = cache[s] = list(succ(s))
        return out

    return f


def _dijkstra(succ, sources: dict, limit: float = math.inf) -> dict:
    """Least costs from ``sources`` (costs above ``limit`` are not expanded)."""
    dist = dict(sources)
    heap = [(c, n, s) for n, (s, c) in enumerate(sources.items())]
    heapq.heapify(heap)
    tie = len(heap)
    while heap:
        c, _, s = heapq.heappop(heap)
        if c > dist.get(s, math.inf) or c > limit:
            continue
        for t, w in succ(s):
            c2 = c + w
            if c2 < dist.get(t, math.inf):
                dist[t] = c2
                tie += 1
                heapq.heappush(heap, (c2, tie, t))
    return dist


def team_run_optimum(ftss: list, automata: list, initial: list, *, alpha: float, beta: list, gamma: float,
                     exact: bool = False) -> float | None:
    """Optimum of eq. 2.10 over the lassos of the team's relaxed product (Def. 4.5), without product code.

    States are ``(joint nodes, automaton states, counter)``; a lasso is a path from
    ``(π0, q0, 0)`` to an accepting state (counter 0, member 0 accepting) and a cycle back to it.
    ``exact=True`` keeps only moves whose guards hold (Dist 0): feasibility of the whole team.
    """
    @_memo
    def succ(s):
        nodes, qs, k = s
        k2 = _next_counter(automata, qs, k)
        for (n2, q2), w in _team_moves(ftss, automata, beta, alpha, exact, (nodes, qs)):
            yield (n2, q2, k2), w

    starts = {(tuple(initial), q0, 0): 0.0 for q0 in itertools.product(*[sorted(b.initial) for b in automata])}
    reach = _dijkstra(succ, starts)
    best = None
    for s, pc in sorted(reach.items(), key=lambda x: x[1]):
        if best is not None and pc >= best:
            break
        if s[2] != 0 or s[1][0] not in automata[0].accepting:
            continue
        limit = math.inf if best is None else (best - pc) / gamma
        loop = _dijkstra(succ, _min_costs(succ(s)), limit)
        cc = loop.get(s, math.inf)
        if math.isfinite(cc) and (best is None or pc + gamma * cc < best):
            best = pc + gamma * cc
    return best


def team_generalized_optimum(ftss: list, automata: list, initial: list, *, alpha: float, beta: list,
                             gamma: float) -> float | None:
    """Cheapest lasso of (joint nodes, automaton states) whose cycle visits every member's F_i.

    A lower bound on :func:`team_run_optimum`, strictly lower where the product's cycle has to
    go round more than once to return to the same automaton states and counter.
    """
    m = len(automata)
    full = (1 << m) - 1

    def marks(qs):
        return sum(1 << i for i, (b, q) in enumerate(zip(automata, qs)) if q in b.accepting)

    @_memo
    def succ(s):
        yield from _team_moves(ftss, automata, beta, alpha, False, s)

    starts = {(tuple(initial), q0): 0.0 for q0 in itertools.product(*[sorted(b.initial) for b in automata])}
    reach = _dijkstra(succ, starts)
    best = None
    for s, pc in sorted(reach.items(), key=lambda x: x[1]):
        if best is not None and pc >= best:
            break

        def succ_m(x):
            st, mk = x
            for t, w in succ(st):
                yield (t, mk | marks(t[1])), w

        limit = math.inf if best is None else (best - pc) / gamma
        loop = _dijkstra(succ_m, _min_costs(((t, marks(s[1]) | marks(t[1])), w) for t, w in succ(s)), limit)
        cc = loop.get((s, full), math.inf)
        if math.isfinite(cc) and (best is None or pc + gamma * cc < best):
            best = pc + gamma * cc
    return best
