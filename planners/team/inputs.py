"""The team planner's inputs, checked once: FTSs, tasks, weights, and the clusters they make (thesis Ch. 4.1).

:func:`validate_inputs` checks what :func:`planners.team.plan_team` is given, compiles every
agent's FTS from its initial node, reads its task (:func:`~planners.team.deps.agent_task`) and
splits the team into dependency clusters (Def. 4.1-4.3); :class:`TeamInputs` is the result, which
:func:`planners.team.cluster.plan_cluster` (Alg. 15) plans a cluster of.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any, Mapping

import networkx as nx
import numpy as np

from ltl_envs.errors import ParameterError, UnknownNameError
from ltl_envs.logic.buchi import Buchi

from ..validation import check_alpha, check_gamma, check_method, check_translator
from ..fts import CompiledFTS, compile_fts
from ..plans import to_buchi
from .deps import agent_task, dependency_clusters, dependency_graph

__all__ = ["TeamInputs", "validate_inputs", "part_automaton"]


def _number(name: str, x: Any) -> float:
    """β_i of eq. 4.5: a finite number >= 0 (α and γ use the planners' one check_alpha/check_gamma)."""
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, numbers.Real):
        raise ParameterError(f"{name} must be a number, got {type(x).__name__} {x!r:.60}")
    v = float(x)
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
class TeamInputs:
    """The checked inputs of :func:`planners.team.plan_team`, as :func:`validate_inputs` returns them.

    ``agents`` in the caller's order; ``cfts``, ``tasks`` (:class:`~planners.team.deps.AgentTask`)
    and ``beta`` per agent; ``graph`` the dependency graph (Def. 4.2) and ``clusters`` its
    clusters (Def. 4.3); ``translator`` the translation backend of the tasks (``"own"`` or ``"spot"``).
    """

    agents: list
    cfts: dict
    tasks: dict
    beta: dict
    alpha: float
    gamma: float
    method: str
    graph: nx.DiGraph
    clusters: list
    translator: str = "own"


def validate_inputs(ftss: Mapping[Any, nx.DiGraph], tasks: Mapping[Any, Any], alpha: Any,
                    beta: Mapping[Any, float] | None, gamma: Any, initial: Mapping[Any, Any] | None,
                    method: Any, translator: Any = "own") -> TeamInputs:
    """Check :func:`planners.team.plan_team`'s arguments (same meaning, same errors) and derive the
    clusters: every agent's compiled FTS from its initial node, its task, its β_i, the dependency
    graph of the FTS labels' propositions (Def. 4.1-4.2) and the clusters (Def. 4.3).

    Raises
    ------
    UnknownNameError, ParameterError
        As :func:`planners.team.plan_team`.
    """
    if not isinstance(ftss, Mapping) or not ftss:
        raise ParameterError(f"ftss must be a non-empty dict agent -> networkx.DiGraph, got {type(ftss).__name__}")
    if not isinstance(tasks, Mapping):
        raise ParameterError(f"tasks must be a dict agent -> task, got {type(tasks).__name__}")
    agents = list(ftss)
    for name, d in (("beta", beta), ("initial", initial)):
        if d is not None and not isinstance(d, Mapping):
            raise ParameterError(f"{name} must be None or a dict agent -> {'priority' if name == 'beta' else 'node'}, "
                                 f"got {type(d).__name__} {d!r:.60}")
    for name, d in (("tasks", tasks), ("beta", beta or {}), ("initial", initial or {})):
        extra = [a for a in d if a not in ftss]
        if extra:
            raise UnknownNameError(f"{name} names agent(s) {extra!r} that have no FTS; agents: {agents!r}")
    missing = [a for a in agents if a not in tasks]
    if missing:
        raise ParameterError(f"agent(s) {missing!r} have an FTS but no task; give every agent a task "
                             f"(e.g. 'true' for none)")
    method = check_method(method)
    translator = check_translator(translator)
    a = check_alpha(alpha)
    g = check_gamma(gamma)
    b = {x: _number(f"beta[{x!r}]", (beta or {}).get(x, 1.0)) for x in agents}
    cfts = {x: _compile_agent(x, ftss[x], (initial or {}).get(x)) for x in agents}
    ts = {x: agent_task(x, tasks[x]) for x in agents}
    aps = {x: sorted(set().union(*c.labels)) if c.labels else [] for x, c in cfts.items()}
    graph = dependency_graph(aps, {x: ts[x] for x in agents})
    return TeamInputs(agents, cfts, ts, b, a, g, method, graph, dependency_clusters(graph), translator)


def part_automaton(x: Any, translator: str = "own") -> Buchi | None:
    """The Büchi automaton of a task part (:func:`planners.plans.to_buchi` with ``translator``); None for no part."""
    return None if x is None else to_buchi(x, translator=translator)
