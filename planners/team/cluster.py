"""ClusterFB (thesis Alg. 15): a dependency cluster's balanced run and each member's plan.

The members of a cluster Θ plan together: the composed FTS T_Θ (eq. 4.3,
:mod:`planners.team.compose`), the relaxed intersection Ã_Θ of their tasks (Def. 4.4) and the
relaxed product A_r,Θ with weights ``W_Θ + α Σ_i β_i Dist_i`` (Def. 4.5, eq. 4.5,
:mod:`planners.team.product`), whose optimal lasso (:func:`planners.search.optimal_lasso`) is
the *balanced* run. :func:`plan_cluster` projects it to each member's plan τ_i with ``cost_τi``,
``dist_φi`` and the revised automaton A′_φi (Alg. 8). A member with ``dist_φi = 0`` satisfies
φ_i on the joint trace (Lemma 4.1).
"""

from __future__ import annotations

import math
import time

import numpy as np

from ltl_envs.errors import InfeasibleTaskError

from ..plans import cost_scale, scale_value, scale_weights, unscale_cost
from ..search import optimal_lasso
from .compose import JointFTS, compose_fts
from .inputs import TeamInputs, part_automaton
from .plans import AgentPlan
from .product import member_automaton, team_intersection, team_product

__all__ = ["plan_cluster"]


def _unscaled_or_inf(x: float, e: int) -> float:
    """``x·2**e``, inf when that is more than float64 holds (the joint run's cost, a statistic)."""
    try:
        return math.ldexp(x, e)
    except OverflowError:
        return math.inf


def plan_cluster(members: list, inp: TeamInputs, k: int) -> tuple[dict, tuple, dict]:
    """Alg. 15 (ClusterFB): the balanced run of A_r,Θ and each member's τ_i, cost_τi, dist_φi, A′_φi.

    Parameters
    ----------
    members : list
        The agents of the cluster, in the order of ``inp.agents`` (any agents of ``inp`` may be
        planned as one cluster, e.g. the whole team: the centralised product).
    inp : TeamInputs
        From :func:`~planners.team.inputs.validate_inputs`.
    k : int
        The cluster's index, recorded in every :class:`~planners.team.plans.AgentPlan`.

    Returns
    -------
    (plans, joint, stats)
        ``plans[agent]``: the :class:`~planners.team.plans.AgentPlan` of each member; ``joint``:
        ``(prefix, suffix)`` of the joint run as lists of ``{agent: node}``; ``stats``: sizes
        (``joint_states``, ``intersection_states``, ``product_states``, ...), times and ``cost``.

    Raises
    ------
    InfeasibleTaskError
        A member's automaton accepts no word, or the hard parts cannot be met together (hard
        parts are never relaxed, Def. 4.5).
    """
    t0 = time.perf_counter()
    autos = []
    for a in members:
        t = inp.tasks[a]
        f, h, s = (part_automaton(x, inp.translator) for x in (t.formula, t.hard, t.soft))
        for part, b in (("task", f), ("hard part", h), ("soft part", s)):
            if b is not None and b.is_empty:
                raise InfeasibleTaskError(f"the {part} of agent {a!r}, {b.formula or b!r}, is unsatisfiable "
                                          f"(its Büchi automaton accepts no word); fix the formula")
        autos.append(member_automaton(f, h, s))
    inter = team_intersection(autos)
    beta = [inp.beta[a] for a in members]
    # the one scaling rule of every planner (planners.plans.cost_scale): huge weights are planned in
    # a power-of-two scaled space (exact), costs scaled back at the end
    e = cost_scale([inp.cfts[a] for a in members], inter.n_states, gamma=inp.gamma,
                   alpha=inp.alpha * max(beta, default=0.0), n_props=[sum(len(ap) for ap in m.aps) for m in autos])
    cfts = [scale_weights(inp.cfts[a], e) for a in members]
    t1 = time.perf_counter()
    joint: JointFTS = compose_fts(cfts, method=inp.method)
    product, letters_of = team_product(joint, inter, beta, alpha=scale_value(inp.alpha, e), method=inp.method)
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
                motion[part, i] += cfts[i].weight(int(d1[i]), int(d2[i]))
                edge = autos[i].edge(qs[i], qs2[i])
                dd = float(autos[i].dist([np.asarray([x]) for x in letters[i]])[edge, 0])
                if not math.isfinite(dd):  # pragma: no cover - the product has no such edge
                    raise RuntimeError(f"internal: the balanced run uses an unusable edge of agent {a!r}")
                dist[part, i] += dd
                steps[i].append((qs[i], qs2[i], letters[i]))
    g = inp.gamma
    cost_tau = motion[0] + g * motion[1]
    dist_phi = dist[0] + g * dist[1]
    costs = cost_tau + scale_value(inp.alpha, e) * np.asarray(beta) * dist_phi  # in the scaled space
    if not math.isclose(float(costs.sum()), float(lasso.cost), rel_tol=1e-9, abs_tol=1e-9):
        raise RuntimeError(f"internal inconsistency: balanced run cost {lasso.cost} != Σ cost_τi + α β_i "
                           f"dist_φi = {costs.sum()} recomputed from the FTSs and automata")
    cost_tau = [unscale_cost(x, e, f"the plan of agent {a!r}") for a, x in zip(members, cost_tau)]
    costs = [unscale_cost(x, e, f"the plan of agent {a!r}") for a, x in zip(members, costs)]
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
             "cost": _unscaled_or_inf(float(lasso.cost), e), "cost_scale_exponent": e}
    return plans, jp, stats
