"""Exact optimal prefix-suffix plans in a product automaton (thesis Alg. 1 step 3, eq. 2.10).

A plan is a lasso of the product: a path from an initial state to an accepting state ``s``
(the prefix) and a cycle through ``s`` (the suffix), of total cost
``prefix_cost + γ·suffix_cost`` (eq. 2.10). The search is exact:

1. one multi-source Dijkstra from the initial states gives every prefix cost;
2. candidates are the accepting states that are reachable and lie on a cycle (a non-trivial
   SCC or a self-loop; ``scipy.sparse.csgraph.connected_components(connection="strong")``);
3. in increasing order of prefix cost, the cheapest cycle through each candidate ``s`` is
   ``min over edges p -> s of d(s, p) + W(p, s)`` (self-loops included), from one Dijkstra
   out of ``s`` restricted to ``s``'s SCC and bounded by ``(best - prefix(s)) / γ``; the scan
   stops at the first candidate whose prefix alone is no better than the best lasso so far.

Products of at least :data:`LAZY_SCC_STATES` states first scan the accepting states that have a
self-loop: such a state lies on a cycle, its cheapest cycle costs at most the self-loop's weight
``w``, and one Dijkstra bounded by ``min(w, (best - prefix(s)) / γ)`` finds any cheaper one (exact,
without the SCCs). The SCCs (step 2) are computed only if candidates without a self-loop, or
more than ``_LAZY_MAX`` self-looped ones, could still beat the best lasso; on the Table 2.1 tasks
they never are, which saves a linear pass over a 10^8-state product.

Shortest paths run in ``scipy.sparse.csgraph.dijkstra`` over the product's CSR arrays, which
treats stored zeros of a sparse matrix as zero-cost edges, so zero weights are exact.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse.csgraph import connected_components, dijkstra

from ltl_envs.errors import InfeasibleTaskError

from .validation import check_gamma
from .product import Product, concat_ranges

__all__ = ["LassoResult", "optimal_lasso"]

_NO_PRED = -9999  # scipy's predecessor sentinel
#: products with at least this many states compute SCCs only when a candidate has no self-loop
LAZY_SCC_STATES = 1 << 22
_LAZY_MAX = 8  # candidates examined by bounded Dijkstras before the SCC route takes over


@dataclass
class LassoResult:
    """An optimal lasso of a product.

    Attributes
    ----------
    prefix : list of int
        Product states from an initial state to the accepting state ``s``, both included.
    suffix : list of int
        The cycle ``s -> ... -> s``, closed (first and last are ``s``; ``[s, s]`` for a self-loop).
    prefix_cost, suffix_cost, cost : float
        ``cost = prefix_cost + gamma * suffix_cost`` (eq. 2.10).
    gamma : float
    accepting_state : int
    stats : dict
        ``reachable_states``, ``candidates`` (the candidates scanned: with ``lazy_scc``, the
        self-looped ones examined plus those the SCC pass found), ``examined``, ``dijkstra_calls``,
        ``seconds``.
    """

    prefix: list
    suffix: list
    prefix_cost: float
    suffix_cost: float
    cost: float
    gamma: float
    accepting_state: int
    stats: dict = field(default_factory=dict)


def _path(pred: np.ndarray, target: int) -> list[int]:
    out = [int(target)]
    while True:
        p = int(pred[out[-1]])
        if p == _NO_PRED or p < 0:
            break
        out.append(p)
    out.reverse()
    return out


def _infeasible(product: Product, why: str) -> InfeasibleTaskError:
    where = ""
    if product.cfts is not None:
        nodes = [product.cfts.nodes[int(i)] for i in product.cfts.initial]
        where = f" from initial state{'s' if len(nodes) != 1 else ''} {', '.join(map(repr, nodes))}"
    return InfeasibleTaskError(
        f"the task is unsatisfiable on this FTS{where}: {why}; no run of the FTS from there "
        f"satisfies it (check the labels the task needs are reachable, or plan with alpha=... "
        f"for the least-violating plan)")


def optimal_lasso(product: Product, *, gamma: float = 1.0) -> LassoResult:
    """Optimal prefix-suffix plan in a product automaton (thesis Alg. 1; cost eq. 2.10).

    Parameters
    ----------
    product : Product
    gamma : float
        Weight of the suffix, ``> 0``.

    Returns
    -------
    LassoResult

    Raises
    ------
    InfeasibleTaskError
        No accepting product state is reachable, or none of the reachable ones lies on a cycle.
    ParameterError
        ``gamma`` not finite and > 0.

    Notes
    -----
    One multi-source Dijkstra (``min_only=True``) for all prefixes; then per candidate one
    Dijkstra inside its SCC, bounded by the best total so far. Worst case
    O(|F|·(E + V log V)); on the Table 2.1 tasks a handful of candidates is examined.

    Examples
    --------
    >>> import networkx as nx
    >>> from ltl_envs.logic.buchi import Buchi
    >>> from ltl_envs.logic.guards import TRUE_GUARD
    >>> from planners.product import build_product
    >>> g = nx.DiGraph([("a", "b", {"weight": 1}), ("b", "a", {"weight": 2}), ("b", "b", {"weight": 5})])
    >>> g.nodes["b"]["label"] = {"goal"}
    >>> gf = Buchi(("goal",), [[(0, ((0, 1),)), (1, ((1, 0),))], [(0, ((0, 1),)), (1, ((1, 0),))]], [0], [1])
    >>> r = optimal_lasso(build_product(g, gf, initial="a"), gamma=1.0)   # G F goal
    >>> r.cost, r.prefix_cost, r.suffix_cost
    (6.0, 3.0, 3.0)
    """
    gamma = check_gamma(gamma)
    t0 = time.perf_counter()
    G = product.csr()
    stats = {"dijkstra_calls": 1}
    if product.initial.shape[0] == 0:
        raise _infeasible(product, "there is no initial product state (no initial FTS or automaton state)")
    d_pre, pred, _ = dijkstra(G, directed=True, indices=product.initial, min_only=True, return_predecessors=True)
    reach = np.isfinite(d_pre)
    stats["reachable_states"] = int(reach.sum())
    stats["prefix_seconds"] = time.perf_counter() - t0
    acc = np.flatnonzero(product.accepting & reach)
    if acc.shape[0] == 0:
        raise _infeasible(product, "no accepting product state is reachable")
    t1 = time.perf_counter()
    indptr, indices = product.indptr, product.indices
    best = math.inf
    best_s = -1
    best_cycle: list[int] = []
    best_cyc_cost = math.inf
    examined = 0
    acc = acc[np.argsort(d_pre[acc], kind="stable")]
    if product.n_states >= LAZY_SCC_STATES:
        # big products: candidates with a self-loop need no SCCs (their cycle costs at most the
        # self-loop's weight, so one Dijkstra bounded by it finds any cheaper one); the SCCs are
        # computed only if the scan reaches a candidate without one
        counts = indptr[acc + 1] - indptr[acc]
        pos = concat_ranges(indptr[acc], counts)
        owner = np.repeat(np.arange(acc.shape[0]), counts)
        loop = np.flatnonzero(indices[pos] == acc[owner])
        w_self = np.full(acc.shape[0], np.inf)
        np.minimum.at(w_self, owner[loop], product.weights[pos[loop]])
        del counts, pos, owner, loop
        looped = np.flatnonzero(np.isfinite(w_self))  # positions in acc, by increasing prefix cost
        k = 0
        while k < looped.shape[0] and examined < _LAZY_MAX:
            s = int(acc[looped[k]])
            pre = float(d_pre[s])
            if pre >= best:
                break
            examined += 1
            ws = float(w_self[looped[k]])
            k += 1
            limit = min(ws, (best - pre) / gamma if math.isfinite(best) else math.inf)
            cyc_cost, cycle = ws, [s, s]
            if limit > 0:
                c2, cyc2 = _cycle_within(product, G, s, limit)
                stats["dijkstra_calls"] += 1
                if c2 < cyc_cost:
                    cyc_cost, cycle = c2, cyc2
            if pre + gamma * cyc_cost < best:
                best = pre + gamma * cyc_cost
                best_s, best_cycle, best_cyc_cost = s, cycle, cyc_cost
        rest = np.ones(acc.shape[0], dtype=bool)
        rest[looped[:k]] = False  # examined exactly
        acc = acc[rest & (d_pre[acc] < best)]
        stats["lazy_scc"] = True
    done = acc.shape[0] == 0 or float(d_pre[acc[0]]) >= best
    stats["candidates"] = examined
    if not done:
        # SCCs of the reachable part only matter; scipy labels all states (linear time).
        n_comp, comp = connected_components(G, directed=True, connection="strong")
        comp_size = np.bincount(comp, minlength=n_comp)
        on_cycle = comp_size[comp[acc]] > 1
        for k in np.flatnonzero(~on_cycle):
            s = acc[k]
            on_cycle[k] = bool(np.any(indices[indptr[s]:indptr[s + 1]] == s))
        cand = acc[on_cycle]
        stats["candidates"] += int(cand.shape[0])
        if cand.shape[0] == 0 and best_s < 0:
            raise _infeasible(product, "no reachable accepting product state lies on a cycle")
        sub_cache: dict[int, tuple] = {}
        for s in cand.tolist():
            pre = float(d_pre[s])
            if pre >= best:
                break
            examined += 1
            limit = (best - pre) / gamma if math.isfinite(best) else np.inf
            c = int(comp[s])
            if comp_size[c] == 1:  # a self-loop is the only cycle
                row = slice(int(indptr[s]), int(indptr[s + 1]))
                hits = indices[row] == s
                cyc_cost = float(np.min(product.weights[row][hits]))
                cycle = [s, s]
            else:
                cyc_cost, cycle = _cheapest_cycle(product, G, comp, c, int(comp_size[c]), s, limit, sub_cache)
                stats["dijkstra_calls"] += 1
            if cycle and pre + gamma * cyc_cost < best:
                best = pre + gamma * cyc_cost
                best_s, best_cycle, best_cyc_cost = s, cycle, cyc_cost
    stats["scc_seconds"] = time.perf_counter() - t1
    stats["examined"] = examined
    stats["seconds"] = time.perf_counter() - t0
    if best_s < 0:  # pragma: no cover - every candidate lies on a cycle
        raise _infeasible(product, "no reachable accepting product state lies on a cycle")
    return LassoResult(_path(pred, best_s), best_cycle, float(d_pre[best_s]), best_cyc_cost, best, gamma,
                       best_s, stats)


def _cycle_within(product: Product, G, s: int, limit: float) -> tuple[float, list[int]]:
    """Cheapest cycle through ``s`` of cost ``< limit`` other than its self-loop, or ``(inf, [])``.

    One Dijkstra out of ``s`` bounded by ``limit``; the in-edges ``p -> s`` are looked up in the
    rows of the states it reached only (O(what the bound lets it explore) beyond the O(V) output).
    """
    d, pred = dijkstra(G, directed=True, indices=s, limit=limit, return_predecessors=True)
    reached = np.flatnonzero(np.isfinite(d))
    starts = product.indptr[reached]
    counts = product.indptr[reached + 1] - starts
    pos = concat_ranges(starts, counts)
    hit = np.flatnonzero(product.indices[pos] == s)
    rows = np.repeat(reached, counts)[hit]
    keep = rows != s  # the self-loop is the caller's
    if not keep.any():
        return math.inf, []
    rows, pos = rows[keep], pos[hit][keep]
    tot = d[rows] + product.weights[pos]
    k = int(np.argmin(tot))
    if not tot[k] < limit:
        return math.inf, []
    path = _path(pred, int(rows[k]))
    path.append(s)
    return float(tot[k]), path


def _cheapest_cycle(product: Product, G, comp: np.ndarray, c: int, size: int, s: int, limit: float,
                    cache: dict) -> tuple[float, list[int]]:
    """Cheapest cycle through ``s`` within its SCC ``c``: min over ``p -> s`` of d(s, p) + W(p, s)."""
    n = product.n_states
    if size * 4 < n:  # extract the SCC once: the Dijkstra then never leaves it
        sub = cache.get(c)
        if sub is None:
            sub = cache[c] = _scc_subgraph(product, comp, c, cache)
        nodes, H = sub
        ls = int(np.searchsorted(nodes, s))
    else:
        nodes, H, ls = None, G, s
    d, pred = dijkstra(H, directed=True, indices=ls, limit=limit, return_predecessors=True)
    pos = np.flatnonzero(H.indices == ls)  # in-edges p -> s
    if pos.shape[0] == 0:
        return math.inf, []
    rows = np.searchsorted(H.indptr, pos, side="right") - 1
    tot = d[rows] + H.data[pos]
    k = int(np.argmin(tot))
    if not math.isfinite(tot[k]):
        return math.inf, []
    p = int(rows[k])
    path = _path(pred, p) if p != ls else [ls]
    path.append(ls)
    if nodes is not None:
        path = [int(nodes[x]) for x in path]
    return float(tot[k]), path


def _scc_subgraph(product: Product, comp: np.ndarray, c: int, cache: dict):
    """``(nodes, H)``: the states of SCC ``c`` (sorted) and the CSR graph they induce.

    Built from the rows of those states only (O(their edges)), so that many small candidate
    SCCs in a large product cost little; explicit zero weights are kept.
    """
    import scipy.sparse as sp

    if "_order" not in cache:  # states grouped by component, computed once per search
        order = np.argsort(comp, kind="stable")
        cache["_order"] = (order, np.searchsorted(comp[order], np.arange(int(comp.max()) + 2)))
    order, bounds = cache["_order"]
    nodes = order[bounds[c]:bounds[c + 1]]  # ascending, the sort being stable
    starts = product.indptr[nodes]
    counts = product.indptr[nodes + 1] - starts
    pos = concat_ranges(starts, counts)
    cols = product.indices[pos]
    keep = comp[cols] == c
    rows = np.repeat(np.arange(nodes.shape[0]), counts)[keep]
    indptr = np.zeros(nodes.shape[0] + 1, dtype=np.int64)
    np.cumsum(np.bincount(rows, minlength=nodes.shape[0]), out=indptr[1:])
    H = sp.csr_matrix((product.weights[pos][keep], np.searchsorted(nodes, cols[keep]), indptr),
                      shape=(nodes.shape[0], nodes.shape[0]))
    return nodes, H
