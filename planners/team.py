"""Multi-agent planning under locally assigned LTL tasks (thesis Ch. 4.1).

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
composed FTS and Ã_Θ are built with numpy in :mod:`planners._team_compose` and
:mod:`planners._team_product`.

Plans follow :func:`planners.plan`: ``prefix`` runs from the initial node to the node of the
accepting product state, ``suffix`` holds the nodes after it up to and including it again; for
the members of a cluster they are the projections of the joint run, so index ``k`` is joint
step ``k`` (an agent that stays repeats its node).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping

import networkx as nx
import numpy as np

from ltl_envs.errors import InfeasibleTaskError, ParameterError, UnknownNameError
from ltl_envs.logic.buchi import Buchi

from ._plan import _check_alpha, _check_gamma, _check_method
from ._team_compose import JointFTS, compose_fts
from ._team_deps import _Task, _task, dependency_clusters, dependency_graph
from ._team_product import member_automaton, team_intersection, team_product
from .fts import CompiledFTS, compile_fts
from .search import optimal_lasso

__all__ = ["dependency_graph", "dependency_clusters", "plan_team", "TeamPlan", "AgentPlan", "ParetoRow",
           "pareto"]


# ---- results ---------------------------------------------------------------------------------------
@dataclass
class AgentPlan:
    """One agent's plan τ_i (Alg. 15).

    Attributes
    ----------
    prefix, suffix : list
        FTS nodes of this agent (conventions of :func:`planners.plan`).
    cost : float
        ``cost_tau + α·β_i·dist_phi`` in a cluster (the members' costs sum to the balanced run's
        cost); the single-robot plan's cost for an independent agent.
    cost_tau : float
        This agent's motion cost along its plan, prefix + γ·suffix (eq. 3.8).
    dist_phi : float
        The violation of φ_i (of its soft part for hard/soft tasks) along the joint run (eq. 3.9).
    cluster : int
        Index into ``TeamPlan.clusters``.
    relaxed_buchi : Buchi or None
        A′_φi (Alg. 8) restricted to the run: accepts the trace the run makes φ_i read.
    plan : planners.Plan or None
        The single-robot plan of an independent agent.
    """

    prefix: list
    suffix: list
    cost: float
    cost_tau: float
    dist_phi: float
    cluster: int
    relaxed_buchi: Buchi | None = None
    plan: Any = None


@dataclass
class TeamPlan:
    """Plans of a whole team (thesis Ch. 4.1): ``clusters``, ``agents[a]``, ``joint[k]``, ``stats``.

    ``joint[k] = (prefix, suffix)`` of cluster ``k`` as lists of ``{agent: node}``; ``stats``
    holds per-cluster sizes and times under ``stats["clusters"][k]`` and ``total_s``.
    """

    clusters: list
    agents: dict
    joint: list
    alpha: float
    beta: dict
    gamma: float
    stats: dict = field(default_factory=dict)

    @property
    def cost(self) -> float:
        """Sum of the agents' costs."""
        return float(sum(p.cost for p in self.agents.values()))


# ---- validation ----------------------------------------------------------------------------------
def _number(name: str, x: Any) -> float:
    """β_i of eq. 4.5: a finite number >= 0 (α and γ use the planners' one _check_alpha/_check_gamma)."""
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {x!r}") from None
    if not (math.isfinite(v) and v >= 0):
        raise ParameterError(f"{name} must be finite and >= 0, got {x!r}")
    return v


def _compile_agent(agent: Any, fts: Any, node: Any) -> CompiledFTS:
    if not isinstance(fts, nx.DiGraph) or fts.is_multigraph():
        raise ParameterError(f"the FTS of agent {agent!r} is a {type(fts).__name__}; expected a networkx.DiGraph "
                             f"with node 'label's and edge 'weight's")
    if node is None:
        node = fts.graph.get("initial")
        if node is None:
            raise ParameterError(f"no initial node for agent {agent!r}: pass initial={{{agent!r}: node}} "
                                 f"or set its FTS's graph['initial']")
    try:
        known = node in fts
    except TypeError:
        known = False
    if not known:
        raise UnknownNameError(f"initial node {node!r} of agent {agent!r} is not a node of its FTS "
                               f"(nodes look like {list(fts.nodes)[:3]!r})")
    try:
        return compile_fts(fts, initial=[node])
    except (ValueError, TypeError) as exc:
        raise ParameterError(f"the FTS of agent {agent!r}: {exc}") from exc


@dataclass
class _Inputs:
    agents: list
    cfts: dict
    tasks: dict
    beta: dict
    alpha: float
    gamma: float
    method: str
    graph: nx.DiGraph
    clusters: list


def _validate(ftss, tasks, alpha, beta, gamma, initial, method) -> _Inputs:
    if not isinstance(ftss, Mapping) or not ftss:
        raise ParameterError(f"ftss must be a non-empty dict agent -> networkx.DiGraph, got {type(ftss).__name__}")
    if not isinstance(tasks, Mapping):
        raise ParameterError(f"tasks must be a dict agent -> task, got {type(tasks).__name__}")
    agents = list(ftss)
    for name, d in (("tasks", tasks), ("beta", beta or {}), ("initial", initial or {})):
        extra = [a for a in d if a not in ftss]
        if extra:
            raise UnknownNameError(f"{name} names agent(s) {extra!r} that have no FTS; agents: {agents!r}")
    missing = [a for a in agents if a not in tasks]
    if missing:
        raise ParameterError(f"agent(s) {missing!r} have an FTS but no task; give every agent a task "
                             f"(e.g. 'true' for none)")
    method = _check_method(method)
    a = _check_alpha(alpha)
    g = _check_gamma(gamma)
    b = {x: _number(f"beta[{x!r}]", (beta or {}).get(x, 1.0)) for x in agents}
    cfts = {x: _compile_agent(x, ftss[x], (initial or {}).get(x)) for x in agents}
    ts = {x: _task(x, tasks[x]) for x in agents}
    aps = {x: sorted(set().union(*c.labels)) if c.labels else [] for x, c in cfts.items()}
    graph = dependency_graph(aps, {x: ts[x] for x in agents})
    return _Inputs(agents, cfts, ts, b, a, g, method, graph, dependency_clusters(graph))


def _buchi(x: Any) -> Buchi | None:
    if x is None or isinstance(x, Buchi):
        return x
    from ltl_envs.logic.translate import translate

    return translate(x)


# ---- planning ------------------------------------------------------------------------------------
def _plan_alone(cfts: CompiledFTS, task: _Task, alpha: float, gamma: float, method: str):
    """An independent agent (Sec. 3.2-3.3): exact if feasible, else least-violating; hard/soft as given."""
    from .hardsoft import plan_hard_soft
    from ._entry import plan
    from .relaxed import plan_relaxed

    if task.formula is None:
        return plan_hard_soft(cfts, _buchi(task.hard), _buchi(task.soft), alpha=alpha, gamma=gamma)
    b = _buchi(task.formula)
    try:
        p = plan(cfts, b, gamma=gamma, method=method)
    except InfeasibleTaskError:
        return plan_relaxed(cfts, b, alpha=alpha, gamma=gamma)
    p.cost_tau, p.dist_phi, p.alpha = p.cost, 0.0, alpha
    return p


def _cluster_fb(members: list, inp: _Inputs, k: int) -> tuple[dict, tuple, dict]:
    """Alg. 15 (ClusterFB): the balanced run of A_r,Θ and each member's τ_i, cost_τi, dist_φi, A′_φi."""
    t0 = time.perf_counter()
    joint: JointFTS = compose_fts([inp.cfts[a] for a in members], method=inp.method)
    t1 = time.perf_counter()
    autos = []
    for a in members:
        t = inp.tasks[a]
        f, h, s = _buchi(t.formula), _buchi(t.hard), _buchi(t.soft)
        for part, b in (("task", f), ("hard part", h), ("soft part", s)):
            if b is not None and b.is_empty:
                raise InfeasibleTaskError(f"the {part} of agent {a!r}, {b.formula or b!r}, is unsatisfiable "
                                          f"(its Büchi automaton accepts no word); fix the formula")
        autos.append(member_automaton(f, h, s))
    inter = team_intersection(autos)
    beta = [inp.beta[a] for a in members]
    product, letters_of = team_product(joint, inter, beta, alpha=inp.alpha, method=inp.method)
    t2 = time.perf_counter()
    try:
        lasso = optimal_lasso(product, gamma=inp.gamma)
    except InfeasibleTaskError as exc:
        hard = [a for a, m in zip(members, autos) if m.kind != "formula"]
        why = (f"the hard parts of {hard!r} cannot be met together on the joint FTS" if hard else
               "no cycle of the joint FTS is reachable (every region needs an outgoing edge, e.g. a self-loop)")
        raise InfeasibleTaskError(f"cluster {members!r} has no plan: {why}; hard parts are never relaxed "
                                  f"(thesis Def. 4.5)") from exc
    t3 = time.perf_counter()
    n_q = product.n_q
    pre = [divmod(int(s), n_q) for s in lasso.prefix]
    cyc = [divmod(int(s), n_q) for s in lasso.suffix]
    m = len(members)
    motion = np.zeros((2, m))
    dist = np.zeros((2, m))
    steps: list[list] = [[] for _ in range(m)]
    for part, path in ((0, pre), (1, cyc)):
        for (j, q), (j2, q2) in zip(path, path[1:]):
            d1, d2 = joint.digits[j], joint.digits[j2]
            (qs, _), (qs2, _) = inter.state(q), inter.state(q2)
            letters = letters_of(j)
            for i, a in enumerate(members):
                motion[part, i] += _edge_weight(inp.cfts[a], int(d1[i]), int(d2[i]))
                e = autos[i].edge(qs[i], qs2[i])
                dd = float(autos[i].dist([np.asarray([x]) for x in letters[i]])[e, 0])
                if not math.isfinite(dd):  # pragma: no cover - the product has no such edge
                    raise RuntimeError(f"internal: the balanced run uses an unusable edge of agent {a!r}")
                dist[part, i] += dd
                steps[i].append((qs[i], qs2[i], letters[i]))
    g = inp.gamma
    cost_tau = motion[0] + g * motion[1]
    dist_phi = dist[0] + g * dist[1]
    costs = cost_tau + inp.alpha * np.asarray(beta) * dist_phi
    if not math.isclose(float(costs.sum()), float(lasso.cost), rel_tol=1e-9, abs_tol=1e-9):
        raise RuntimeError(f"internal inconsistency: balanced run cost {lasso.cost} != Σ cost_τi + α β_i "
                           f"dist_φi = {costs.sum()} recomputed from the FTSs and automata")
    nodes_pre = [joint.nodes[j] for j, _ in pre]
    nodes_suf = [joint.nodes[j] for j, _ in cyc[1:]]
    plans = {}
    for i, a in enumerate(members):
        plans[a] = AgentPlan([n[i] for n in nodes_pre], [n[i] for n in nodes_suf], float(costs[i]),
                             float(cost_tau[i]), float(dist_phi[i]), k, autos[i].relaxed(steps[i]))
    jp = ([dict(zip(members, n)) for n in nodes_pre], [dict(zip(members, n)) for n in nodes_suf])
    stats = {"members": list(members), "joint_states": joint.n_nodes, "joint_edges": joint.n_edges,
             "intersection_states": inter.n_states, "intersection_edges": inter.n_edges,
             "product_states": product.stats["states"], "product_edges": product.stats["edges"],
             "method": inp.method, "compose_s": t1 - t0, "build_s": t2 - t1, "search_s": t3 - t2,
             "cost": float(lasso.cost)}
    return plans, jp, stats


def _edge_weight(cfts: CompiledFTS, i: int, j: int) -> float:
    lo, hi = int(cfts.indptr[i]), int(cfts.indptr[i + 1])
    k = lo + int(np.searchsorted(cfts.indices[lo:hi], j))
    return float(cfts.weights[k])


def plan_team(ftss: Mapping[Any, nx.DiGraph], tasks: Mapping[Any, Any], *, alpha: float = 10.0,
              beta: Mapping[Any, float] | None = None, gamma: float = 1.0,
              initial: Mapping[Any, Any] | None = None, method: str = "full") -> TeamPlan:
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
    inp = _validate(ftss, tasks, alpha, beta, gamma, initial, method)
    agents: dict = {}
    joint: list = []
    cstats: list = []
    for k, cluster in enumerate(inp.clusters):
        members = sorted(cluster, key=lambda a: inp.agents.index(a))
        t1 = time.perf_counter()
        if len(members) == 1:
            a = members[0]
            p = _plan_alone(inp.cfts[a], inp.tasks[a], inp.alpha, inp.gamma, inp.method)
            agents[a] = AgentPlan(list(p.prefix), list(p.suffix), float(p.cost), float(p.cost_tau),
                                  float(p.dist_phi), k, p.relaxed_buchi, p)
            joint.append(([{a: n} for n in p.prefix], [{a: n} for n in p.suffix]))
            cstats.append({"members": members, "joint_states": inp.cfts[a].n_nodes,
                           "product_states": p.stats.get("product_states"),
                           "product_edges": p.stats.get("product_edges"), "cost": float(p.cost),
                           "planner": p.stats.get("planner", "exact"), "seconds": time.perf_counter() - t1})
        else:
            plans, jp, st = _cluster_fb(members, inp, k)
            agents.update(plans)
            joint.append(jp)
            st["seconds"] = time.perf_counter() - t1
            cstats.append(st)
    agents = {a: agents[a] for a in inp.agents}
    return TeamPlan(list(inp.clusters), agents, joint, inp.alpha, dict(inp.beta), inp.gamma,
                    {"clusters": cstats, "dependency_edges": sorted(inp.graph.edges),
                     "total_s": time.perf_counter() - t0})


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
           initial: Mapping[Any, Any] | None = None, method: str = "full") -> list[ParetoRow]:
    """Sweep α and β and keep the distinct candidate plans (thesis Fig. 4.4).

    Every ``(α, β)`` in ``sorted(alphas) × betas`` is planned with :func:`plan_team`; a row is
    kept when its plans (every agent's prefix and suffix) differ from all earlier rows'.

    Returns
    -------
    list of ParetoRow
        In sweep order (α increasing, then ``betas`` in the given order).
    """
    rows, seen = [], set()
    alphas = sorted(_check_alpha(a) for a in alphas)
    if not alphas:
        raise ParameterError("alphas is empty; give at least one violation weight")
    for a in alphas:
        for b in betas:
            tp = plan_team(ftss, tasks, alpha=a, beta=b, gamma=gamma, initial=initial, method=method)
            key = tuple((x, tuple(p.prefix), tuple(p.suffix)) for x, p in tp.agents.items())
            if key in seen:
                continue
            seen.add(key)
            rows.append(ParetoRow(a, dict(tp.beta), {x: p.dist_phi for x, p in tp.agents.items()},
                                  {x: p.cost_tau for x, p in tp.agents.items()}, tp))
    return rows
