"""The planner entry point: FTS + LTL task -> optimal prefix-suffix plan (thesis Alg. 1, Alg. 4).

``plan(fts, task)`` translates the task (LTL text, a Formula or a ready Büchi automaton),
builds the product with the FTS (Def. 2.9) and returns the exact optimum of eq. 2.10 as a
:class:`Plan`. With ``alpha=`` it plans in the relaxed product (Sec. 3.2,
:mod:`planners.relaxed`), with ``hard=``/``soft=`` in the safety-ensured product (Sec. 3.3,
:mod:`planners.hardsoft`).

The robot executes ``prefix`` and then repeats ``suffix`` forever: ``prefix`` runs from the
initial node to the node of the accepting product state, and ``suffix`` holds the nodes after
it, up to and including it again. The trace is therefore ``prefix + suffix + suffix + ...``
and its word is the labels of those nodes (the automaton reads each node's label when
leaving it).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import networkx as nx

from ltl_envs.errors import InfeasibleTaskError
from ltl_envs.logic.buchi import Buchi
from ltl_envs.logic.formula import Formula

from .fts import CompiledFTS, compile_fts
from .product import build_product
from .search import _check_gamma, optimal_lasso

__all__ = ["Plan", "plan"]

_METHODS = ("full", "on-the-fly")


@dataclass
class Plan:
    """An optimal lasso plan (thesis eq. 2.10).

    Attributes
    ----------
    prefix : list
        FTS nodes from the initial node up to and including the node of the accepting
        product state.
    suffix : list
        FTS nodes after it, up to and including it again (the robot repeats this forever;
        ``[v]`` for a self-loop at ``v``).
    prefix_run, suffix_run : list of (node, q)
        The product states of the same positions.
    prefix_cost, suffix_cost : float
        Summed edge weights of each part (for relaxed plans: motion + α·Dist).
    cost : float
        ``prefix_cost + gamma * suffix_cost``.
    gamma : float
    stats : dict
        Product sizes (``product_states``, ``product_edges``), times (``translate_s``,
        ``build_s``, ``search_s``), search counters, ``unused_props``.
    cost_tau, dist_phi, relaxed_buchi, alpha :
        Relaxed plans only (eq. 3.8-3.9, Alg. 8); None otherwise.
    """

    prefix: list
    suffix: list
    prefix_run: list
    suffix_run: list
    prefix_cost: float
    suffix_cost: float
    cost: float
    gamma: float
    stats: dict = field(default_factory=dict)
    cost_tau: float | None = None
    dist_phi: float | None = None
    relaxed_buchi: Buchi | None = None
    alpha: float | None = None

    def trace(self, repeats: int = 1) -> list:
        """``prefix`` followed by ``repeats`` copies of ``suffix``."""
        return list(self.prefix) + list(self.suffix) * repeats

    def __str__(self) -> str:
        return (f"prefix {self.prefix} (cost {self.prefix_cost:g})\n"
                f"suffix {self.suffix} (cost {self.suffix_cost:g}, repeated)\n"
                f"cost {self.cost:g} = {self.prefix_cost:g} + {self.gamma:g} * {self.suffix_cost:g}")


def _to_buchi(task: Any) -> Buchi:
    if isinstance(task, Buchi):
        return task
    if isinstance(task, (str, Formula)):
        from ltl_envs.logic.translate import translate

        return translate(task)
    raise TypeError(f"a task is LTL text, a Formula or a Buchi, got {type(task).__name__}")


def _compile(fts: Any, initial: Any) -> CompiledFTS:
    if isinstance(fts, CompiledFTS):
        if initial is None:
            return fts
        from dataclasses import replace

        import numpy as np

        return replace(fts, initial=np.asarray(sorted({fts.index[x] for x in _as_list(fts, initial)}), dtype=np.int64))
    if isinstance(fts, nx.DiGraph):
        return compile_fts(fts, initial=initial)
    raise TypeError(f"an FTS is a networkx.DiGraph or a CompiledFTS, got {type(fts).__name__}")


def _as_list(cfts: CompiledFTS, initial: Any) -> list:
    try:
        if initial in cfts.index:
            return [initial]
    except TypeError:
        pass
    items = list(initial)
    for x in items:
        if x not in cfts.index:
            raise ValueError(f"initial node {x!r} is not a node of the FTS")
    return items


def plan(fts: nx.DiGraph | CompiledFTS, task: Any = None, *, gamma: float = 1.0, initial: Any = None,
         method: str = "full", alpha: float | None = None, hard: Any = None, soft: Any = None) -> Plan:
    """Optimal prefix-suffix plan of an FTS for an LTL task (thesis Alg. 1 / Alg. 4, eq. 2.10).

    Parameters
    ----------
    fts : networkx.DiGraph or CompiledFTS
        Nodes carry ``label``, edges ``weight`` (see :mod:`planners.fts`).
    task : str, Formula or Buchi
        The LTL task (translated with :func:`ltl_envs.logic.translate`).
    gamma : float
        Weight of the suffix cost, ``> 0``.
    initial : node or iterable of nodes, optional
        Initial nodes (default ``fts.graph["initial"]``).
    method : {"full", "on-the-fly"}
        Build all product states (Alg. 1) or only the reachable ones (Alg. 4); same optimum.
    alpha : float, optional
        Plan in the relaxed product (:func:`planners.relaxed.plan_relaxed`); with ``hard``/``soft``
        the weight of the soft violation (default 1.0).
    hard, soft : str, Formula or Buchi, optional
        Hard and soft tasks (:func:`planners.hardsoft.plan_hard_soft`); ``task`` must be None.

    Returns
    -------
    Plan

    Raises
    ------
    InfeasibleTaskError
        No run of the FTS from the initial nodes satisfies the task.
    ValueError
        Bad ``gamma``, ``method``, FTS or initial node.

    Examples
    --------
    >>> import networkx as nx
    >>> g = nx.DiGraph()
    >>> g.add_weighted_edges_from([("base", "a", 1), ("a", "base", 1), ("a", "b", 2), ("b", "base", 2),
    ...                            ("base", "base", 0.5)])
    >>> g.nodes["a"]["label"] = {"a"}; g.nodes["b"]["label"] = {"b"}
    >>> p = plan(g, "GF b", initial="base")
    >>> p.prefix, p.suffix, p.cost
    (['base'], ['a', 'b', 'base'], 5.0)
    >>> q = plan(g, "F b", initial="base")     # reach b once, then stay (self-loop at base)
    >>> q.prefix, q.suffix, q.cost
    (['base', 'a', 'b', 'base'], ['base'], 5.5)
    """
    gamma = _check_gamma(gamma)
    if method not in _METHODS:
        import difflib

        hint = difflib.get_close_matches(str(method), _METHODS, n=1)
        raise ValueError(f"method must be 'full' or 'on-the-fly', got {method!r}"
                         + (f"; did you mean {hint[0]!r}?" if hint else ""))
    t0 = time.perf_counter()
    cfts = _compile(fts, initial)
    t_compile = time.perf_counter() - t0
    if hard is not None or soft is not None:
        if task is not None:
            raise ValueError("pass either task or hard=/soft=, not both")
        from planners.hardsoft import plan_hard_soft

        a = 1.0 if alpha is None else alpha
        hb = None if hard is None else _to_buchi(hard)
        sb = None if soft is None else _to_buchi(soft)
        return plan_hard_soft(cfts, hb, sb, alpha=a, gamma=gamma)
    if task is None:
        raise ValueError("no task: pass LTL text, a Formula or a Buchi (or hard=/soft=)")
    t1 = time.perf_counter()
    buchi = _to_buchi(task)
    t_translate = time.perf_counter() - t1
    used = set().union(*cfts.labels) if cfts.labels else set()
    unused = sorted(p for p in buchi.ap if p not in used)
    if alpha is not None:
        from planners.relaxed import plan_relaxed

        p = plan_relaxed(cfts, buchi, alpha=alpha, gamma=gamma)
        p.stats.setdefault("unused_props", unused)
        p.stats.setdefault("translate_s", t_translate)
        return p
    t2 = time.perf_counter()
    product = build_product(cfts, buchi, method=method)
    t_build = time.perf_counter() - t2
    t3 = time.perf_counter()
    try:
        lasso = optimal_lasso(product, gamma=gamma)
    except InfeasibleTaskError as exc:
        if not unused:
            raise
        raise InfeasibleTaskError(f"{exc}; note that the task uses {unused}, which no FTS label "
                                  f"contains (they are always false here)") from exc
    t_search = time.perf_counter() - t3
    return _assemble(product, buchi, lasso, gamma, {
        "method": method, "unused_props": unused, "buchi_states": buchi.n_states,
        "buchi_edges": buchi.n_edges, "product_states": product.stats["states"],
        "product_edges": product.stats["edges"], "compile_s": t_compile, "translate_s": t_translate,
        "build_s": t_build, "search_s": t_search, "total_s": time.perf_counter() - t0})


def _assemble(product, buchi: Buchi, lasso, gamma: float, stats: dict) -> Plan:
    nodes = product.cfts.nodes
    n_q = product.n_q
    pre, cyc = lasso.prefix, lasso.suffix[1:]
    run = lambda xs: [(nodes[s // n_q], s % n_q) for s in xs]  # noqa: E731
    st = dict(stats)
    st.update({k: v for k, v in lasso.stats.items() if k not in ("seconds",)})
    return Plan(prefix=[nodes[s // n_q] for s in pre], suffix=[nodes[s // n_q] for s in cyc],
                prefix_run=run(pre), suffix_run=run(cyc), prefix_cost=lasso.prefix_cost,
                suffix_cost=lasso.suffix_cost, cost=lasso.cost, gamma=gamma, stats=st)
