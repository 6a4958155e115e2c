"""Checking and repairing the current run in the adjusted product (thesis Alg. 12-14).

A run is a lasso of product states: ``prefix`` (from the robot's current product state to the
accepting state ``s``) and ``cycle`` (``s -> ... -> s``, closed). Its transitions, in order, are
those of ``prefix`` and then those of ``cycle``; a transition is named by ``(part, k)``: the step
``part[k] -> part[k+1]`` with ``part`` ``"prefix"`` or ``"cycle"``.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np

from ._online_product import IncrementalProduct

__all__ = ["RunCheck", "validate_run", "corresponding_states", "revise"]

Step = tuple[str, int]


@dataclass(frozen=True)
class RunCheck:
    """What :func:`validate_run` found (Alg. 12).

    ``invalid``: steps whose FTS transition is gone (the believed FTS no longer has the edge);
    ``unsafe``: steps whose FTS transition is still there but whose automaton transition the new
    label of the state left no longer allows (for the safety product: the hard guard fails there).
    """

    invalid: tuple[Step, ...] = ()
    unsafe: tuple[Step, ...] = ()

    @property
    def valid(self) -> bool:
        return not (self.invalid or self.unsafe)

    @property
    def broken(self) -> tuple[Step, ...]:
        """All broken steps, in run order (prefix first)."""
        return tuple(sorted(set(self.invalid) | set(self.unsafe), key=lambda x: (x[0] != "prefix", x[1])))


def validate_run(product: IncrementalProduct, prefix: Sequence[int], cycle: Sequence[int]) -> RunCheck:
    """ValidRun (thesis Alg. 12): the invalid and the unsafe transitions of the run in ``product``."""
    invalid: list[Step] = []
    unsafe: list[Step] = []
    fts, nodes, n_q = product.fts, product.nodes, product.n_q
    for part, seq in (("prefix", prefix), ("cycle", cycle)):
        for k in range(len(seq) - 1):
            s, t = int(seq[k]), int(seq[k + 1])
            if product.edge(s, t) is not None:
                continue
            if not fts.has_edge(nodes[s // n_q], nodes[t // n_q]):
                invalid.append((part, k))
            else:
                unsafe.append((part, k))
    return RunCheck(tuple(invalid), tuple(unsafe))


def corresponding_states(product: IncrementalProduct, fts_nodes: Iterable) -> np.ndarray:
    """CorProd (thesis Alg. 13): the product states ``<π, q>`` (every q) of the given FTS nodes,
    sorted; these are the states whose out-edges a change at those nodes can alter."""
    idx = np.asarray(sorted({product.index[u] for u in fts_nodes}), dtype=np.int64)
    return (idx[:, None] * product.n_q + np.arange(product.n_q, dtype=np.int64)[None, :]).reshape(-1)


def _path_cost(product: IncrementalProduct, seq: Sequence[int]) -> list[float]:
    """Per step the current weight (0 for a broken step, repaired later) of ``seq``."""
    out = []
    for s, t in zip(seq, seq[1:]):
        e = product.edge(s, t)
        out.append(0.0 if e is None else e[0])
    return out


def _tails(steps: Sequence[float]) -> list[float]:
    """``tail[m]`` = sum of ``steps[m:]`` (cost from position m to the end)."""
    out = [0.0] * (len(steps) + 1)
    for m in range(len(steps) - 1, -1, -1):
        out[m] = out[m + 1] + steps[m]
    return out


def bridge(product: IncrementalProduct, source: int, targets: dict[int, float],
           max_pops: int | None = None) -> tuple[list[int], float] | None:
    """The cheapest non-empty path ``source -> t`` plus ``targets[t]`` over the targets ``t``.

    A Dijkstra from ``source`` over the product's blocks that stops as soon as the cheapest
    unexplored state costs no less than the best target found (tails are >= 0), so it explores
    only the neighbourhood the bridge needs (Alg. 14). Returns ``(path, value)`` (path from
    ``source`` to the target, both included) or None if no target is reachable.
    """
    dist: dict[int, float] = {}
    pred: dict[int, int] = {}
    heap: list[tuple[float, int]] = []
    dst, w, _ = product.out(source)
    for t, c in zip(dst.tolist(), w.tolist()):
        if c < dist.get(t, math.inf):
            dist[t] = c
            pred[t] = source
            heapq.heappush(heap, (c, t))
    best, best_t = math.inf, -1
    done: set[int] = set()
    pops = 0
    while heap:
        d, s = heapq.heappop(heap)
        if d >= best:
            break
        if s in done:
            continue
        done.add(s)
        pops += 1
        if max_pops is not None and pops > max_pops:
            break
        tail = targets.get(s)
        if tail is not None and d + tail < best:
            best, best_t = d + tail, s
        dst, w, _ = product.out(s)
        for t, c in zip(dst.tolist(), w.tolist()):
            c2 = d + c
            if c2 < dist.get(t, math.inf):
                dist[t] = c2
                pred[t] = s
                heapq.heappush(heap, (c2, t))
    if best_t < 0:
        return None
    path = [best_t]
    while True:
        p = pred[path[-1]]
        path.append(p)
        if p == source:
            break
    path.reverse()
    return path, best


def _first_break(product: IncrementalProduct, seq: Sequence[int]) -> int:
    for k in range(len(seq) - 1):
        if product.edge(seq[k], seq[k + 1]) is None:
            return k
    return -1


def _repair_cycle(product: IncrementalProduct, cycle: list[int]) -> list[int] | None:
    """Bridge every broken step of the cycle to a later state of it; its ends (s) stay."""
    while True:
        k = _first_break(product, cycle)
        if k < 0:
            return cycle
        tails = _tails(_path_cost(product, cycle))
        targets: dict[int, float] = {}
        for m in range(k + 1, len(cycle)):
            t = cycle[m]
            targets[t] = min(targets.get(t, math.inf), tails[m])
        found = bridge(product, cycle[k], targets)
        if found is None:
            return None
        path, _ = found
        t = path[-1]
        m = min((m for m in range(k + 1, len(cycle)) if cycle[m] == t), key=lambda m: tails[m])
        cycle = cycle[:k] + path + cycle[m + 1:]


def _repair_prefix(product: IncrementalProduct, prefix: list[int], cycle: list[int],
                   gamma: float) -> list[int] | None:
    """Bridge every broken step of the prefix to a later state of the prefix or of the cycle."""
    cyc_cost = sum(_path_cost(product, cycle))
    while True:
        k = _first_break(product, prefix)
        if k < 0:
            return prefix
        pre_tails = _tails(_path_cost(product, prefix))
        cyc_tails = _tails(_path_cost(product, cycle))
        # target -> (value, where, position)
        options: dict[int, tuple[float, str, int]] = {}
        for m in range(k + 1, len(prefix)):
            v = pre_tails[m] + gamma * cyc_cost
            if v < options.get(prefix[m], (math.inf,))[0]:
                options[prefix[m]] = (v, "prefix", m)
        for m in range(1, len(cycle) - 1):
            v = cyc_tails[m] + gamma * cyc_cost
            if v < options.get(cycle[m], (math.inf,))[0]:
                options[cycle[m]] = (v, "cycle", m)
        found = bridge(product, prefix[k], {t: v[0] for t, v in options.items()})
        if found is None:
            return None
        path, _ = found
        _, where, m = options[path[-1]]
        rest = prefix[m + 1:] if where == "prefix" else cycle[m + 1:]
        prefix = prefix[:k] + path + rest


def revise(product: IncrementalProduct, prefix: Sequence[int], cycle: Sequence[int], *,
           gamma: float = 1.0) -> tuple[list[int], list[int]] | None:
    """Local revision (thesis Alg. 14): repair the broken steps of the run by bridges.

    Each broken step ``x_k -> x_{k+1}`` is replaced by the cheapest bridge from ``x_k`` to a
    later state ``x_m`` of the run (cheapest counting the rest of the run from ``x_m``): in the
    cycle, a later state of the cycle (so the cycle keeps its accepting state ``s``); in the
    prefix, a later state of the prefix or any state of the (repaired) cycle, after which the run
    follows the cycle to ``s``. Returns the repaired ``(prefix, cycle)``, or None if some broken
    step has no bridge (the caller then searches the whole product).
    """
    cyc = _repair_cycle(product, [int(x) for x in cycle])
    if cyc is None:
        return None
    pre = _repair_prefix(product, [int(x) for x in prefix], cyc, gamma)
    if pre is None:
        return None
    return pre, cyc
