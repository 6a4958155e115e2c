"""Multi-agent planning under locally assigned LTL tasks: :func:`plan_team` and :func:`pareto` (thesis Ch. 4.1).

Every agent ``i`` has its own FTS T_i whose labels carry its own propositions AP_i (eq. 4.1,
pairwise disjoint) and a local task φ_i over AP_N = ∪ AP_i (eq. 4.2). Agent ``i`` depends on
``j ≠ i`` when φ_i mentions a proposition of AP_j (Def. 4.1); the dependency graph (Def. 4.2)
splits the team into clusters, the connected components of its undirected version (Def. 4.3).
Agents of a cluster plan together: the composed FTS T_Θ (eq. 4.3), the relaxed intersection
Ã_Θ of their tasks (Def. 4.4) and the relaxed product A_r,Θ with weights
``W_Θ + α Σ_i β_i Dist_i`` (Def. 4.5, eq. 4.5), whose optimal lasso (cost = prefix + γ·suffix,
eq. 2.10) is the *balanced* run; Alg. 15 (ClusterFB) projects it to each member's plan τ_i
with ``cost_τi``, ``dist_φi`` and the revised automaton A′_φi. An agent with ``dist_φi = 0``
satisfies φ_i on the joint trace (Lemma 4.1). Independent agents (singleton clusters) plan
alone with the single-robot planners: exactly when feasible, least-violating (Alg. 8) when not,
safety-ensured when the task has hard/soft parts (Sec. 3.3).

Hard parts are never relaxed, alone or in a cluster (an Ã_Θ edge is usable only where the hard
guard holds on L_Θ). The product kernel and the lasso search are the single-robot ones
(:func:`planners.product.product_from_distances`, :func:`planners.search.optimal_lasso`); the
inputs are checked in :mod:`planners.team.inputs`, the dependencies found in
:mod:`planners.team.deps`, the composed FTS and Ã_Θ built with numpy in
:mod:`planners.team.compose` and :mod:`planners.team.product`, and a cluster planned by
:func:`planners.team.cluster.plan_cluster` (Alg. 15).

Plans follow :func:`planners.plan`'s conventions (:mod:`planners.team.plans`); for the members of
a cluster they are the projections of the joint run, so index ``k`` is joint step ``k``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Iterable, Mapping

import networkx as nx

from ltl_envs.errors import InfeasibleTaskError, ParameterError

from ..validation import check_alpha
from ..fts import CompiledFTS
from ..planning import plan
from .cluster import plan_cluster
from .deps import AgentTask
from .inputs import part_automaton, validate_inputs
from .plans import AgentPlan, TeamPlan

__all__ = ["plan_team", "ParetoRow", "pareto"]


# ---- planning ------------------------------------------------------------------------------------
def _plan_alone(cfts: CompiledFTS, task: AgentTask, alpha: float, gamma: float, method: str, translator: str):
    """An independent agent (Sec. 3.2-3.3): exact if feasible, else least-violating; hard/soft as given.

    Every call goes through :func:`planners.plan`, so its costs follow the one scaling rule of
    :func:`planners.plans.cost_scale` (huge weights are planned, not overflowed)."""
    if task.formula is None:
        return plan(cfts, hard=part_automaton(task.hard, translator), soft=part_automaton(task.soft, translator),
                    alpha=alpha, gamma=gamma)
    b = part_automaton(task.formula, translator)
    try:
        p = plan(cfts, b, gamma=gamma, method=method)
    except InfeasibleTaskError:
        return plan(cfts, b, alpha=alpha, gamma=gamma)
    p.cost_tau, p.dist_phi, p.alpha = p.cost, 0.0, alpha
    return p


def plan_team(ftss: Mapping[Any, nx.DiGraph], tasks: Mapping[Any, Any], *, alpha: float = 10.0,
              beta: Mapping[Any, float] | None = None, gamma: float = 1.0,
              initial: Mapping[Any, Any] | None = None, method: str = "full", translator: str = "own") -> TeamPlan:
    """Plan a team under local LTL tasks: clusters, balanced runs, Alg. 15 (thesis Ch. 4.1).

    Parameters
    ----------
    ftss : dict agent -> networkx.DiGraph
        Each agent's FTS: node ``label`` (iterable of str: its own propositions AP_i, pairwise
        disjoint across agents) and edge ``weight``; self-loops where the agent may stay.
    tasks : dict agent -> task
        LTL text or a Formula over AP_N (eq. 4.2), or an object with ``.formula``/``.hard``/``.soft``
        (``ltl_envs.scenarios.TaskSpec``).
    alpha : float
        Weight of the violation distance (eq. 4.5), ``>= 0``.
    beta : dict agent -> float, optional
        Priorities β_i ``>= 0`` (default 1): ``β_i = 0`` lets agent i's task yield to the others'.
        They weigh the members' violations against each other inside a cluster; an independent
        agent is planned with ``alpha`` alone.
    gamma : float
        Weight of the suffix (eq. 2.10), ``> 0``.
    initial : dict agent -> node, optional
        Initial nodes (default each FTS's ``graph["initial"]``).
    method : {"full", "on-the-fly"}
        Build T_Θ and A_r,Θ fully, or only their reachable parts (same plans).
    translator : {"own", "spot"}
        Translation backend of the tasks (:func:`planners.plan`); recorded in ``stats["translator"]``.

    Returns
    -------
    TeamPlan

    Raises
    ------
    UnknownNameError
        An agent named in ``tasks``/``beta``/``initial`` without an FTS, or an unknown initial node.
    ParameterError
        Bad ``alpha``/``beta``/``gamma``/``method``, a malformed FTS or task, shared propositions.
    InfeasibleTaskError
        Only when hard parts cannot be met (or an automaton accepts no word, or no FTS cycle is reachable).

    Examples
    --------
    Thesis Example 4.1: agent 2 must end at ``b1`` for ever, agent 1 visits ``a1`` and ``a2``
    infinitely often but never ``a1`` while agent 2 is at ``b1``; agent 1 depends on agent 2.

    >>> import networkx as nx
    >>> def line(names, props):
    ...     g = nx.DiGraph()
    ...     for n, p in zip(names, props):
    ...         g.add_node(n, label=p); g.add_edge(n, n, weight=1)
    ...     for u, v in zip(names, names[1:]):
    ...         g.add_edge(u, v, weight=1); g.add_edge(v, u, weight=1)
    ...     return g
    >>> t1 = line(["x", "y"], [{"a1"}, {"a2"}]); t2 = line(["u", "v"], [set(), {"b1"}])
    >>> tasks = {1: "[]<>a1 && []<>a2 && [](!(a1 && b1))", 2: "<>[]b1"}
    >>> tp = plan_team({1: t1, 2: t2}, tasks, alpha=10, initial={1: "x", 2: "u"})
    >>> tp.clusters, tp.agents[1].dist_phi, tp.agents[2].dist_phi    # the tasks conflict: 2 yields
    ([frozenset({1, 2})], 0.0, 1.0)
    >>> tp = plan_team({1: t1, 2: t2}, tasks, alpha=10, beta={1: 0.1}, initial={1: "x", 2: "u"})
    >>> tp.agents[1].dist_phi, tp.agents[2].dist_phi                  # agent 1 has low priority
    (2.0, 0.0)
    >>> tp.agents[2].prefix, tp.agents[2].suffix
    (['u', 'v', 'v', 'v'], ['v'])
    """
    t0 = time.perf_counter()
    inp = validate_inputs(ftss, tasks, alpha, beta, gamma, initial, method, translator)
    agents: dict = {}
    joint: list = []
    cstats: list = []
    for k, cluster in enumerate(inp.clusters):
        members = sorted(cluster, key=lambda a: inp.agents.index(a))
        t1 = time.perf_counter()
        if len(members) == 1:
            a = members[0]
            p = _plan_alone(inp.cfts[a], inp.tasks[a], inp.alpha, inp.gamma, inp.method, inp.translator)
            agents[a] = AgentPlan(list(p.prefix), list(p.suffix), float(p.cost), float(p.cost_tau),
                                  float(p.dist_phi), k, p.relaxed_buchi, p)
            joint.append(([{a: n} for n in p.prefix], [{a: n} for n in p.suffix]))
            cstats.append({"members": members, "joint_states": inp.cfts[a].n_nodes,
                           "product_states": p.stats.get("product_states"),
                           "product_edges": p.stats.get("product_edges"), "cost": float(p.cost),
                           "planner": p.stats.get("planner", "exact"), "seconds": time.perf_counter() - t1})
        else:
            plans, jp, st = plan_cluster(members, inp, k)
            agents.update(plans)
            joint.append(jp)
            st["seconds"] = time.perf_counter() - t1
            cstats.append(st)
    agents = {a: agents[a] for a in inp.agents}
    return TeamPlan(list(inp.clusters), agents, joint, inp.alpha, dict(inp.beta), inp.gamma,
                    {"clusters": cstats, "dependency_edges": sorted(inp.graph.edges),
                     "translator": inp.translator, "total_s": time.perf_counter() - t0})


# ---- the α/β sweep (Fig. 4.4) --------------------------------------------------------------------
@dataclass
class ParetoRow:
    """One distinct candidate of :func:`pareto`: its α, β, per-agent dist_φ and cost_τ, and the plan."""

    alpha: float
    beta: dict
    dist_phi: dict
    cost_tau: dict
    plan: TeamPlan


def pareto(ftss: Mapping[Any, nx.DiGraph], tasks: Mapping[Any, Any], *, alphas: Iterable[float],
           betas: Iterable[Mapping[Any, float] | None] = (None,), gamma: float = 1.0,
           initial: Mapping[Any, Any] | None = None, method: str = "full",
           translator: str = "own") -> list[ParetoRow]:
    """Sweep α and β and keep the distinct candidate plans (thesis Fig. 4.4).

    Every ``(α, β)`` in ``sorted(alphas) × betas`` is planned with :func:`plan_team`; a row is
    kept when its plans (every agent's prefix and suffix) differ from all earlier rows'.

    Returns
    -------
    list of ParetoRow
        In sweep order (α increasing, then ``betas`` in the given order).
    """
    rows, seen = [], set()
    alphas = sorted(check_alpha(a) for a in alphas)
    if not alphas:
        raise ParameterError("alphas is empty; give at least one violation weight")
    for a in alphas:
        for b in betas:
            tp = plan_team(ftss, tasks, alpha=a, beta=b, gamma=gamma, initial=initial, method=method,
                           translator=translator)
            key = tuple((x, tuple(p.prefix), tuple(p.suffix)) for x, p in tp.agents.items())
            if key in seen:
                continue
            seen.add(key)
            rows.append(ParetoRow(a, dict(tp.beta), {x: p.dist_phi for x, p in tp.agents.items()},
                                  {x: p.cost_tau for x, p in tp.agents.items()}, tp))
    return rows
