"""The FTS the planner works on for a scenario: its region graph, composed with its actions (Def. 2.3, Sec. 3.4).

One place builds it, for :class:`planners.agents.PlannerAgent` and for ``ltl-envs plan --scenario``
/ ``ltl-envs export-fts`` alike, so the command line prints the plan the agent executes:

- :func:`scenario_fts`: the region graph of the workspace for the robot's radius
  (``Workspace.region_graph``, Def. 2.3), composed with the scenario's action model
  (:func:`planners.actions.compose`, Sec. 3.4) when the scenario has actions;
- :func:`scenario_compiled_fts`: the same FTS in CSR form, built from the workspace's arrays
  (``Workspace.region_pairs``) without a graph when the scenario has no actions;
- :func:`start_region`: the region the robot stands in (in free space, the nearest region);
- :func:`initial_node`: the FTS node of that region (with the initial internal state and no
  action when the FTS is composed);
- :func:`env_task`: the task the env runs now (the scenario's, or a per-episode formula);
- :func:`plan_or_relax`: the exact optimum, or the least-violating plan when the task is
  infeasible (Ch. 3): what the agent executes and the command line prints.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Hashable, Sequence

import networkx as nx
import numpy as np

from ltl_envs.errors import InfeasibleTaskError, UnknownNameError
from ltl_envs.scenarios.schema import TaskSpec

from .fts import CompiledFTS, compile_fts, fts_from_arrays
from .plans import Plan, TaskLike

if TYPE_CHECKING:
    from ltl_envs.scenarios.schema import Scenario
    from ltl_envs.world.workspace import Workspace

__all__ = ["scenario_fts", "scenario_compiled_fts", "start_region", "initial_node", "env_task", "plan_or_relax"]


def scenario_fts(scenario: Scenario, robot_radius: float) -> nx.DiGraph:
    """Region graph of ``scenario.workspace`` for ``robot_radius``, composed with ``scenario.actions``.

    Returns
    -------
    networkx.DiGraph
        Nodes are region names, or ``(region, internal, action)`` when the scenario has actions
        (``graph["composed"]`` says which).
    """
    fts = scenario.workspace.region_graph(float(robot_radius))
    actions = tuple(getattr(scenario, "actions", ()) or ())
    if actions:
        from .actions import ActionModel, compose

        model = ActionModel.from_specs(actions, getattr(scenario, "internal_props", ()),
                                       getattr(scenario, "initial_internal", ()))
        fts = compose(fts, model)
    fts.graph["composed"] = bool(actions)
    return fts


def scenario_compiled_fts(scenario: Scenario, robot_radius: float, initial: Hashable) -> CompiledFTS:
    """:func:`scenario_fts` in CSR form with ``initial`` as its initial node (an :func:`initial_node`).

    Without actions it is built from the workspace's regions and ``region_pairs`` directly (no
    networkx graph): equal array for array to ``compile_fts(scenario_fts(...), initial=initial)``.
    A scenario with actions is composed as a graph (:func:`planners.actions.compose`) and compiled.
    """
    if tuple(getattr(scenario, "actions", ()) or ()):
        return compile_fts(scenario_fts(scenario, robot_radius), initial=initial)
    ws = scenario.workspace
    pairs = np.asarray(ws.region_pairs(float(robot_radius)), dtype=np.int64).reshape(-1, 2)
    n = len(ws.regions)
    w = np.asarray([math.dist(ws.centers[i], ws.centers[j]) for i, j in pairs.tolist()], dtype=np.float64)
    loops = np.arange(n, dtype=np.int64)
    src = np.concatenate([pairs[:, 0], pairs[:, 1], loops])
    dst = np.concatenate([pairs[:, 1], pairs[:, 0], loops])
    weights = np.concatenate([w, w, np.zeros(n)])
    names = list(ws.region_names)
    return fts_from_arrays(src, dst, weights, nodes=names, labels=[r.props for r in ws.regions], initial=initial)


def start_region(workspace: Workspace, xy: Sequence[float] | np.ndarray) -> int:
    """Index of the region containing ``xy``; in free space, the region nearest to it (distance to its shape)."""
    k = workspace.region_at(float(xy[0]), float(xy[1]))
    if k >= 0:
        return k
    p = np.asarray(xy, dtype=float).reshape(1, 2)
    best, best_d = 0, math.inf
    for i, reg in enumerate(workspace.regions):
        d = float(reg.shape.distance_many(p)[0])
        c = workspace.centers[i]
        d = d + 1e-6 * math.hypot(c[0] - p[0, 0], c[1] - p[0, 1])  # ties: the nearer center
        if d < best_d:
            best, best_d = i, d
    return best


def initial_node(fts: nx.DiGraph, scenario: Scenario, region: str) -> Hashable:
    """The FTS node the plan starts from when the robot stands in ``region``.

    Raises
    ------
    UnknownNameError
        The (composed) FTS has no node for ``region`` (with the scenario's initial internal state).
    """
    if not fts.graph.get("composed", False):
        if region not in fts:
            raise UnknownNameError(f"region {region!r} is not a node of the region graph "
                                   f"(nodes: {sorted(map(str, fts.nodes))})")
        return region
    internal = frozenset(getattr(scenario, "initial_internal", ()) or ())
    if (region, internal, None) in fts:
        return (region, internal, None)
    for n in fts.nodes:  # the composed graph may spell the initial internal state differently
        if n[0] == region and frozenset(n[1]) == internal and n[2] is None:
            return n
    raise UnknownNameError(f"the composed FTS has no initial node for region {region!r} with internal "
                           f"state {sorted(internal)}; check the scenario's initial_internal")


def env_task(env) -> TaskSpec:
    """The task the env runs now: the scenario's, or the formula of ``reset(options={"task": …})``.

    The env's automaton ``env.unwrapped.buchi`` records its formula; when it is not the
    scenario's task (a per-episode task), that formula is planned for instead.
    """
    from ltl_envs.logic import parse

    u = env.unwrapped
    spec = u.scenario.task
    text = getattr(getattr(u, "buchi", None), "formula", None)
    if text and spec.combined and parse(text) is not parse(spec.combined):
        return TaskSpec(formula=text)
    return spec


def plan_or_relax(fts: nx.DiGraph | CompiledFTS, initial: Hashable, task: TaskLike | TaskSpec, *, gamma: float = 1.0,
                  alpha: float = 100.0, method: str = "full", translator: str = "own") -> tuple[Plan, bool]:
    """``(plan, relaxed)``: the exact optimum if one exists, else the least-violating plan.

    ``task`` is what :func:`planners.plan` accepts (text, Formula, Buchi or TaskSpec). A hard/soft
    TaskSpec is first planned exactly as ``(hard) && (soft)``; only when that is infeasible does the
    safety-ensured product (Def. 3.4) relax the soft part with ``alpha``, never the hard one
    (Thm. 3.3). A plain task falls back to the relaxed product (Def. 3.1). ``translator`` is
    :func:`planners.plan`'s translation backend.
    """
    from .planning import plan

    kw: dict = dict(gamma=gamma, initial=initial, method=method, translator=translator)
    try:
        return plan(fts, task, **kw), False
    except InfeasibleTaskError:
        return plan(fts, task, alpha=alpha, **kw), True
