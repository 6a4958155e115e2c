"""Planning for infeasible tasks: the relaxed product and the least-violating plan (thesis Sec. 3.2).

When no run of the FTS satisfies the task, the relaxed product (Def. 3.1) still has a plan:
it has an edge ``<π_i,q_m> -> <π_j,q_n>`` whenever ``π_i -> π_j`` is an FTS edge and
``q_m -> q_n`` an automaton edge with any non-empty guard ``χ(q_m,q_n)``, weighted
``W(π_i,π_j) + α·Dist(L(π_i), χ(q_m,q_n))`` (eq. 3.4), where Dist (eq. 3.3) counts the
propositions of ``L(π_i)`` that would have to flip to enable the edge. Its optimal lasso
balances the motion cost ``cost_τ`` (eq. 3.8) against the violation ``dist_φ`` (eq. 3.9),
with total ``cost_τ + α·dist_φ``; the automaton A′ whose guards accept the letters the plan
reads (Alg. 8) is the relaxed specification the plan does satisfy. For a feasible task and α
large enough the plan is the exact optimum and ``dist_φ = 0`` (Thm. 3.1).

References
----------
[1] M. Guo, D. V. Dimarogonas, "Reconfiguration in motion planning of single- and multi-agent
    systems under infeasible local LTL specifications", CDC 2013.
[2] M. Guo, "Motion and Task Planning under LTL Specifications", licentiate thesis, KTH 2014,
    Def. 3.1, eq. 3.3-3.9, Alg. 8, Thm. 3.1, Example 3.2.
"""

from __future__ import annotations

import time
from typing import Any, Iterable

import networkx as nx

from ltl_envs.errors import InfeasibleTaskError, ParameterError
from ltl_envs.logic.buchi import Buchi, Label
from ltl_envs.logic.guards import simplify_guard

from .validation import check_alpha, check_gamma, check_method, check_translator
from .fts import CompiledFTS, label_masks
from .plans import Plan, TaskLike, as_compiled, assemble_plan, to_buchi
from .product import Product, build_product
from .search import optimal_lasso

__all__ = ["relaxed_product", "relax_buchi", "plan_relaxed", "pareto"]


# ---- the relaxed product (Def. 3.1) --------------------------------------------------------------
def relaxed_product(cfts: CompiledFTS, buchi: Buchi, *, alpha: float, method: str = "full") -> Product:
    """The relaxed product of a compiled FTS and a Büchi automaton (thesis Def. 3.1, eq. 3.4).

    Parameters
    ----------
    cfts : planners.fts.CompiledFTS
    buchi : Buchi
    alpha : float
        Weight of the violation distance, ``α >= 0``.
    method : {"full", "on-the-fly"}
        Build every product state (Alg. 1) or only the reachable ones (Alg. 4).

    Returns
    -------
    planners.product.Product
        Every automaton edge is usable from every FTS state; ``dist_part`` holds
        ``Dist(L(π_i), χ(q_m,q_n))`` per product edge. Built by the kernel's
        ``planners.product.build_product(cfts, buchi, alpha=alpha)``.
    """
    return build_product(cfts, buchi, alpha=check_alpha(alpha), method=check_method(method))


# ---- the relaxed automaton A' (Alg. 8) ------------------------------------------------------------
def relax_buchi(buchi: Buchi, transitions: Iterable[tuple[int, int, Label]]) -> Buchi:
    """A′ of thesis Alg. 8: widen the guards of the given transitions to accept the given letters.

    Parameters
    ----------
    buchi : Buchi
    transitions : iterable of (q, q2, label)
        Automaton transitions a plan takes and the letter it reads on each; every
        ``q -> q2`` must be an edge of ``buchi``.

    Returns
    -------
    Buchi
        The same states, initial and accepting states; the guard of each listed edge
        is ``χ(q,q2) ∨ label`` (the letter as a full cube over ``buchi.ap``).

    Examples
    --------
    >>> from ltl_envs.logic.guards import TRUE_GUARD
    >>> a = Buchi(("c",), [[(0, ((0, 1),)), (1, ((1, 0),))], [(1, TRUE_GUARD)]], [0], [1])
    >>> r = relax_buchi(a, [(0, 1, set())])
    >>> r.accepts([set()], [set()]), a.accepts([set()], [set()])
    (True, False)
    """
    full = (1 << len(buchi.ap)) - 1
    extra: dict[tuple[int, int], set[tuple[int, int]]] = {}
    for q, q2, letter in transitions:
        if buchi.distance(letter, q, q2) is None:
            raise ParameterError(f"relax_buchi: {q} -> {q2} is not an edge of the automaton")
        m = buchi.label(letter) & full
        extra.setdefault((q, q2), set()).add((m, full & ~m))
    edges = [[(t, simplify_guard(tuple(g) + tuple(extra.get((q, t), ())))) for t, g in out]
             for q, out in enumerate(buchi.edges)]
    formula = f"relaxed({buchi.formula})" if buchi.formula else None
    return Buchi(buchi.ap, edges, buchi.initial, buchi.accepting, names=buchi.names, formula=formula)


# ---- the planner ----------------------------------------------------------------------------------
def plan_relaxed(cfts: CompiledFTS, buchi: Buchi, *, alpha: float, gamma: float = 1.0,
                 method: str = "full") -> Plan:
    """The optimal plan in the relaxed product: least motion cost plus α times the violation.

    Parameters
    ----------
    cfts : planners.fts.CompiledFTS
    buchi : Buchi
        The task automaton.
    alpha : float
        Weight of the violation distance (eq. 3.4); large α means "violate as little as possible".
    gamma : float
        Weight of the suffix (eq. 2.10).
    method : {"full", "on-the-fly"}
        Build every relaxed product state (Alg. 1) or only the reachable ones (Alg. 4).

    Returns
    -------
    planners.Plan
        With ``cost_tau`` (eq. 3.8), ``dist_phi`` (eq. 3.9), ``cost = cost_tau + α·dist_phi``,
        ``alpha`` and ``relaxed_buchi`` (A′ of Alg. 8, which accepts the plan's trace).
        ``prefix_cost`` and ``suffix_cost`` are the relaxed weights (motion + α·Dist) of each part.

    Raises
    ------
    InfeasibleTaskError
        Only when no relaxation can help: the automaton accepts no word at all (the formula
        is unsatisfiable) or no cycle of the FTS is reachable from its initial states.

    Examples
    --------
    ``b`` lies between the start ``s`` and ``a``, so ``G F a & G !b`` is infeasible; the
    least-violating plan crosses ``b`` once:

    >>> import networkx as nx
    >>> from planners.fts import compile_fts
    >>> from ltl_envs.logic.translate import translate
    >>> g = nx.DiGraph()
    >>> g.add_weighted_edges_from([("s", "b", 1), ("b", "s", 1), ("b", "a", 1), ("a", "b", 1), ("a", "a", 1)])
    >>> g.nodes["a"]["label"] = {"a"}; g.nodes["b"]["label"] = {"b"}
    >>> p = plan_relaxed(compile_fts(g, initial="s"), translate("G F a & G !b"), alpha=10.0)
    >>> p.prefix, p.suffix, p.cost_tau, p.dist_phi, p.cost
    (['s', 'b', 'a', 'a'], ['a'], 4.0, 1.0, 14.0)
    >>> word = lambda nodes: [g.nodes[n].get("label", set()) for n in nodes]
    >>> p.relaxed_buchi.accepts(word(p.prefix), word(p.suffix))
    True

    Notes
    -----
    The lasso search is the exact one of the kernel (``planners.search.optimal_lasso``) run on
    the relaxed product; a feasible task with ``α > cost of the exact optimum / min(1, γ)``
    therefore gets the exact optimum with ``dist_phi = 0`` (Thm. 3.1).
    """
    alpha = check_alpha(alpha)
    gamma = check_gamma(gamma)
    method = check_method(method)
    if buchi.is_empty:
        raise InfeasibleTaskError(
            f"task {buchi.formula or buchi!r} is unsatisfiable: its Büchi automaton accepts no word, "
            f"so no relaxation of the letters the robot reads can satisfy it; check the formula "
            f"(e.g. with ltl_envs.logic.translate) before planning")
    t0 = time.perf_counter()
    product = relaxed_product(cfts, buchi, alpha=alpha, method=method)
    t1 = time.perf_counter()
    try:
        lasso = optimal_lasso(product, gamma=gamma)
    except InfeasibleTaskError as exc:
        raise InfeasibleTaskError(
            f"even the relaxed product of task {buchi.formula or buchi!r} has no accepting cycle: "
            f"no cycle of the FTS is reachable from its initial states "
            f"{[cfts.nodes[int(i)] for i in cfts.initial]} (every region needs an outgoing edge, "
            f"e.g. a self-loop to stay put)") from exc
    t2 = time.perf_counter()
    masks = label_masks(cfts, buchi.ap)

    def edge_dist(i: int, q: int, q2: int):
        return buchi.distance(int(masks[i]), q, q2)

    def relaxed_of(steps: list) -> Buchi:
        return relax_buchi(buchi, [(q, q2, int(masks[i])) for i, q, q2 in steps
                                   if buchi.distance(int(masks[i]), q, q2)])

    return assemble_plan(cfts, product, lasso, buchi.n_states, gamma=gamma, alpha=alpha,
                     edge_dist=edge_dist, run_state=lambda q: q, relaxed_of=relaxed_of,
                     stats={"planner": "relaxed", "buchi_states": buchi.n_states,
                            "buchi_edges": buchi.n_edges, "search_s": t2 - t1,
                            "total_s": time.perf_counter() - t0})


def pareto(fts: nx.DiGraph | CompiledFTS, task: TaskLike, alphas: Iterable[float], *, gamma: float = 1.0,
           initial: Any = None, method: str = "full", translator: str = "own") -> list[Plan]:
    """The distinct balanced plans over a sweep of α (thesis Example 3.2).

    Parameters
    ----------
    fts : networkx.DiGraph or planners.fts.CompiledFTS
    task : str, Formula or Buchi
    alphas : iterable of float
        Violation weights to try; they are swept in increasing order.
    gamma : float
    initial : optional
        Initial FTS nodes (passed to ``compile_fts``).
    method : {"full", "on-the-fly"}
        Product construction (Alg. 1 or Alg. 4), as in :func:`plan_relaxed`.
    translator : {"own", "spot"}
        Translation backend of a text or formula task (:func:`planners.plan`).

    Returns
    -------
    list of Plan
        One plan per distinct ``(prefix, suffix)``, in the order of the smallest α that
        produced it; each carries its ``alpha``, ``cost_tau`` and ``dist_phi``. As α grows
        ``cost_tau`` does not decrease and ``dist_phi`` does not increase.

    Examples
    --------
    >>> import networkx as nx
    >>> g = nx.DiGraph()
    >>> g.add_weighted_edges_from([("s", "b", 1), ("b", "s", 1), ("b", "a", 1), ("a", "b", 1), ("a", "a", 1)])
    >>> g.nodes["a"]["label"] = {"a"}; g.nodes["b"]["label"] = {"b"}
    >>> [(p.alpha, p.cost_tau, p.dist_phi) for p in pareto(g, "F a & G !b", [0.1, 0.5, 10.0], initial="s")]
    [(0.1, 3.0, 2.0), (10.0, 4.0, 1.0)]
    """
    cfts = as_compiled(fts, initial)  # the entry point's own handling of graphs and compiled FTSs
    buchi = to_buchi(task, translator=check_translator(translator))
    out, seen = [], set()
    for a in sorted(check_alpha(x) for x in alphas):
        p = plan_relaxed(cfts, buchi, alpha=a, gamma=gamma, method=method)
        key = (tuple(p.prefix), tuple(p.suffix))
        if key not in seen:
            seen.add(key)
            out.append(p)
    return out
