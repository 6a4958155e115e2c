"""The planner entry point: FTS + LTL task -> optimal prefix-suffix plan (thesis Alg. 1, Alg. 4).

Reached as :func:`planners.plan`; the module is ``planning``, not ``plan``, so that
``planners.plan`` is always the function (a ``planners/plan.py`` made the name resolve to either,
by import order).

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
from typing import Hashable, Iterable

import networkx as nx

from ltl_envs.errors import InfeasibleTaskError, ParameterError
from ltl_envs.scenarios.schema import TaskSpec

from .validation import check_alpha, check_gamma, check_method, check_translator
from .fts import CompiledFTS, used_props
from .hardsoft import plan_hard_soft
from .plans import (Plan, TaskLike, as_compiled, assemble_plan, cost_scale, scale_value, scale_weights, to_buchi,
                    unscale_plan)
from .product import build_product
from .relaxed import plan_relaxed
from .search import optimal_lasso

__all__ = ["plan"]


def plan(fts: nx.DiGraph | CompiledFTS, task: TaskLike | TaskSpec | None = None, *, gamma: float = 1.0,
         initial: Hashable | Iterable[Hashable] | None = None, method: str = "full",
         alpha: float | None = None, hard: TaskLike | None = None, soft: TaskLike | None = None,
         max_states: int | None = None, timeout: float | None = None, translator: str = "own") -> Plan:
    """Optimal prefix-suffix plan of an FTS for an LTL task (thesis Alg. 1 / Alg. 4, eq. 2.10).

    Parameters
    ----------
    fts : networkx.DiGraph or CompiledFTS
        Nodes carry ``label``, edges ``weight`` (see :mod:`planners.fts`).
    task : str, Formula, Buchi or TaskSpec
        The LTL task (translated with :func:`ltl_envs.logic.translate`). A scenario's
        ``TaskSpec`` plans its ``formula``; a hard/soft ``TaskSpec`` is planned exactly as
        ``(hard) && (soft)``, or, with ``alpha``, in the safety-ensured product (as ``hard=``,
        ``soft=``).
    gamma : float
        Weight of the suffix cost, ``> 0``.
    initial : node or iterable of nodes, optional
        Initial nodes (default ``fts.graph["initial"]``).
    method : {"full", "on-the-fly"}
        Build all product states (Alg. 1) or only the reachable ones (Alg. 4); same optimum.
        Honoured by the exact, relaxed and hard/soft planners alike.
    alpha : float, optional
        Plan in the relaxed product (:func:`planners.relaxed.plan_relaxed`); with ``hard``/``soft``
        the weight of the soft violation (default 1.0).
    hard, soft : str, Formula or Buchi, optional
        Hard and soft tasks (:func:`planners.hardsoft.plan_hard_soft`); ``task`` must be None.
    max_states, timeout : int and float (s), optional
        Translation budgets of :func:`ltl_envs.logic.translate` (None: its defaults,
        ``DEFAULT_MAX_STATES`` and ``DEFAULT_TIMEOUT``); past them ResourceLimitError.
    translator : {"own", "spot"}
        The translation backend (``translate(..., backend=translator)``; ``"spot"`` needs the
        extra ``ltl-envs[spot]``); recorded in ``plan.stats["translator"]`` (None when every task
        part is a ``Buchi``, which is used as it is).

    Returns
    -------
    Plan

    Raises
    ------
    InfeasibleTaskError
        No run of the FTS from the initial nodes satisfies the task.
    ResourceLimitError
        The task's translation exceeds ``max_states`` or ``timeout``.
    ParameterError
        Bad ``gamma``, ``alpha`` or ``method``, both or neither of ``task`` and ``hard``/``soft``,
        or FTS weights whose cost sums cannot be held in float64 (costs are otherwise computed
        exactly, in a power-of-two scaled space when the weights are huge); a bad FTS or
        initial node (see :func:`planners.compile_fts`).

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
    gamma = check_gamma(gamma)
    method = check_method(method)
    translator = check_translator(translator)
    budgets = {"max_states": max_states, "timeout": timeout, "translator": translator}
    if alpha is not None:
        alpha = check_alpha(alpha)
    hs = hard is not None or soft is not None
    if isinstance(task, TaskSpec):
        if hs:
            raise ParameterError("pass either a TaskSpec or hard=/soft=, not both")
        if not task.combined:
            raise ParameterError("the TaskSpec is empty: it has no formula, hard or soft part")
        if task.formula or alpha is None:
            task = task.combined
        else:
            task, hard, soft, hs = None, task.hard, task.soft, True
    if hs and task is not None:
        raise ParameterError("pass either task or hard=/soft=, not both")
    if not hs and task is None:
        raise ParameterError("no task: pass LTL text, a Formula or a Buchi (or hard=/soft=)")
    t0 = time.perf_counter()
    cfts = as_compiled(fts, initial)
    t_compile = time.perf_counter() - t0
    if hs:
        a = 1.0 if alpha is None else alpha
        hb = None if hard is None else to_buchi(hard, **budgets)
        sb = None if soft is None else to_buchi(soft, **budgets)
        n_q = 2 * (hb.n_states if hb else 1) * (sb.n_states if sb else 1)
        n_props = len(sb.ap) if sb else 0
        s = cost_scale(cfts, n_q, gamma=gamma, alpha=a, n_props=n_props)
        p = plan_hard_soft(scale_weights(cfts, s), hb, sb, alpha=scale_value(a, s), gamma=gamma, method=method)
        p.stats.setdefault("translator", _used(translator, hard, soft))
        return unscale_plan(p, s, a)
    t1 = time.perf_counter()
    buchi = to_buchi(task, **budgets)
    t_translate = time.perf_counter() - t1
    used = used_props(cfts)
    unused = sorted(p for p in buchi.ap if p not in used)
    s = cost_scale(cfts, buchi.n_states, gamma=gamma, alpha=alpha, n_props=len(buchi.ap))
    cfts = scale_weights(cfts, s)
    if alpha is not None:
        p = plan_relaxed(cfts, buchi, alpha=scale_value(alpha, s), gamma=gamma, method=method)
        p.stats.setdefault("unused_props", unused)
        p.stats.setdefault("translate_s", t_translate)
        p.stats.setdefault("translator", _used(translator, task))
        return unscale_plan(p, s, alpha)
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
    p = assemble_plan(cfts, product, lasso, buchi.n_states, gamma=gamma, stats={
        "method": method, "translator": _used(translator, task), "unused_props": unused, "buchi_states": buchi.n_states,
        "buchi_edges": buchi.n_edges, "product_states": product.stats["states"],
        "product_edges": product.stats["edges"], "compile_s": t_compile, "translate_s": t_translate,
        "build_s": t_build, "search_s": t_search, "total_s": time.perf_counter() - t0})
    return unscale_plan(p, s, None)


def _used(translator: str, *tasks) -> str | None:
    """The backend that translated some of ``tasks``, or None when none is text or a Formula."""
    from ltl_envs.logic.formula import Formula

    return translator if any(isinstance(t, (str, Formula)) for t in tasks) else None
