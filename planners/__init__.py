"""Model-checking planners of thesis Ch. 2-4: FTS x Büchi product, exact optimal lasso plans.

Index
-----
plan(fts, task) -> Plan                    translate, build the product, optimal lasso, Alg. 1 / 4 (:mod:`.planning`)
Plan                                       prefix, suffix (repeated forever), costs, stats, eq. 2.10 (:mod:`.plans`,
                                           with the lasso -> Plan assembly and the cost scaling)
check_gamma, check_alpha, check_method, check_calls   the argument checks every planner shares (:mod:`.validation`)
compile_fts(G) -> CompiledFTS              networkx FTS -> CSR arrays (:mod:`.fts`, Def. 2.3)
fts_from_arrays(src, dst, w) -> CompiledFTS   the CSR FTS built from edge arrays, no networkx (:mod:`.fts`)
grid_csr(n), compiled_fts_from_json        a grid / a node-link file straight to CSR arrays (:mod:`.fts`)
grid_fts(n), label_cells, fts_from_json    FTS graph generators and readers; to_networkx exports (:mod:`.fts`)
build_product(fts, buchi) -> Product       exact (Def. 2.9) or relaxed (Def. 3.1) product (:mod:`.product`)
product_from_distances(...)                the generic product kernel, Alg. 1 / 4 (:mod:`.product`)
guard_distances, edge_dists                Dist of eq. 3.3 per automaton edge and label (:mod:`.product`)
optimal_lasso(product) -> LassoResult      exact optimum of eq. 2.10 (:mod:`.search`)
relaxed_product, relax_buchi, plan_relaxed, pareto    infeasible tasks, Sec. 3.2, Alg. 8 (:mod:`.relaxed`)
relaxed_intersection, safety_product, plan_hard_soft  hard and soft tasks, Sec. 3.3, Alg. 9-10 (:mod:`.hardsoft`)
ActionModel, Action, compose, actions_of   action models, Sec. 3.4 (:mod:`.actions`)
plan_or_relax                              exact plan, else least-violating (:mod:`.scenario_fts`, which
                                           also builds a scenario's FTS as PlannerAgent does)
ProductShaping, cost_to_go                 potential-based shaping from the product (:mod:`.shaping`)
TeamProductShaping                         per-agent shaping of a team env from its cluster's team product
OnlinePlanner, Revision, update_fts        online revision on a belief, Sec. 3.3, Alg. 11-14, 17
                                           (the subpackage :mod:`.online`; its index names the modules)
PlannerAgent, RandomAgent                  agents that drive the envs (the subpackage :mod:`.agents`;
TeamPlannerAgent                           online on sensing envs; TeamPlannerAgent in step per cluster)
plan_team, TeamPlan, dependency_graph, dependency_clusters   teams, Ch. 4.1, Alg. 15 (the subpackage
                                           :mod:`.team`; ``team.pareto``, ``team.plan_cluster``)
plan_command, export_fts_command           ``ltl-envs plan`` / ``export-fts`` (:mod:`.cli`; nothing imports it)

Product representation
----------------------
A product state is the integer ``fts_index * n_q + q``. The product is a CSR graph
(``indptr``, ``indices``, ``weights``) whose edge ``<π_i,q> -> <π_j,q'>`` reads the label of
``π_i``, the state being left (Def. 2.9). Shortest paths run in ``scipy.sparse.csgraph``.
"""

from __future__ import annotations

import importlib

from .fts import (CompiledFTS, compile_fts, compiled_fts_from_json, fts_from_arrays, fts_from_json, grid_csr, grid_fts,
                  label_cells, label_masks, to_networkx)
from .planning import plan
from .plans import Plan
from .product import Product, build_product, guard_distances, product_from_distances
from .search import LassoResult, optimal_lasso

__all__ = [
    # planning
    "plan", "Plan",
    # FTS
    "CompiledFTS", "compile_fts", "fts_from_arrays", "grid_csr", "compiled_fts_from_json", "to_networkx", "label_masks",
    "grid_fts", "label_cells", "fts_from_json",
    # product and search
    "Product", "build_product", "product_from_distances", "guard_distances", "optimal_lasso", "LassoResult",
    # relaxed, hard/soft, actions, agents (loaded on first use)
    "relaxed_product", "relax_buchi", "plan_relaxed", "pareto",
    "RelaxedIntersection", "relaxed_intersection", "safety_product", "plan_hard_soft",
    "Action", "ActionModel", "Step", "compose", "actions_of",
    "plan_or_relax",
    "OnlinePlanner", "Revision", "update_fts",
    "PlannerAgent", "RandomAgent", "TeamPlannerAgent",
    "plan_team", "TeamPlan", "dependency_graph", "dependency_clusters",
]

_LAZY = {
    "relaxed_product": ".relaxed", "relax_buchi": ".relaxed", "plan_relaxed": ".relaxed", "pareto": ".relaxed",
    "RelaxedIntersection": ".hardsoft", "relaxed_intersection": ".hardsoft", "safety_product": ".hardsoft",
    "plan_hard_soft": ".hardsoft",
    "Action": ".actions", "ActionModel": ".actions", "Step": ".actions", "compose": ".actions",
    "actions_of": ".actions",
    "plan_or_relax": ".scenario_fts",
    "OnlinePlanner": ".online", "Revision": ".online", "update_fts": ".online",
    "PlannerAgent": ".agents", "RandomAgent": ".agents", "TeamPlannerAgent": ".agents",
    "plan_team": ".team", "TeamPlan": ".team", "dependency_graph": ".team", "dependency_clusters": ".team",
}


# submodules reachable as attributes before anyone imported them (``planners.scenario_fts`` is the
# module whatever was imported first); ``planners.plan`` is the function, its module is ``planning``
_SUBMODULES = ("fts", "product", "search", "relaxed", "hardsoft", "actions", "scenario_fts", "agents",
               "team", "cli", "online", "validation", "plans", "planning", "shaping")


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        if name in _SUBMODULES:
            return importlib.import_module(f".{name}", __name__)
        raise AttributeError(f"module 'planners' has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
