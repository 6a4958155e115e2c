"""``ltl-envs plan`` and ``ltl-envs export-fts``: the planner on the command line (thesis Alg. 1).

Registered as subcommands of ``ltl-envs`` through the entry-point group ``ltl_envs.commands``
(see :mod:`ltl_envs.cli`, which does not import this package).

``ltl-envs plan --scenario NAME_OR_PATH [--task F] [--seed K]``
    Builds the scenario's FTS exactly as :class:`planners.agents.PlannerAgent` does (region graph
    for the robot's radius, composed with the action model; :mod:`planners.scenario_fts`), starts
    from the region the robot stands in after ``reset(seed=K)``, and prints the plan the agent
    executes: the exact optimum, or — when the task is infeasible and no ``--alpha`` is given —
    the least-violating plan with the agent's α = 100.
``ltl-envs plan --fts FTS.json [--task F]`` (also ``ltl-envs plan FTS.json F``)
    Reads networkx node-link JSON (:func:`planners.fts.fts_from_json`) and plans.
``ltl-envs export-fts NAME_OR_PATH -o fts.json``
    Writes the scenario's FTS as the node-link JSON that ``--fts`` reads (labels as sorted lists,
    ``graph.initial`` the start node), so ``plan --fts`` of the export prints the same plan.

Options of ``plan``: ``--gamma``, ``--alpha`` (relaxed product, Sec. 3.2), ``--hard``/``--soft``
(Sec. 3.3), ``--method full|on-the-fly``, ``--translator own|spot`` (the LTL translation
backend, :func:`planners.plan`), ``--initial NODE`` (JSON). The output lists the prefix,
the suffix (repeated forever), the actions of a composed FTS, the costs and the statistics.
Exit status as for every ``ltl-envs`` command: 0 ok, 1 user error (one line), 2 usage.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any, Hashable, Sequence

import networkx as nx

from ltl_envs.command import command_parser, run_command
from ltl_envs.errors import ParameterError
from ltl_envs.files import atomic_write

__all__ = ["plan_command", "export_fts_command", "plan_main", "fts_to_json", "node_text"]

#: the agent's default violation weight (planners.agents.PlannerAgent)
_AGENT_ALPHA = 100.0


# ---- node-link JSON ---------------------------------------------------------------------------------
def _jsonable(x: Any) -> Any:
    """A node id as JSON data: tuples become lists, sets sorted lists."""
    if isinstance(x, (set, frozenset)):
        return sorted(_jsonable(y) for y in x)
    if isinstance(x, (tuple, list)):
        return [_jsonable(y) for y in x]
    return x


def node_text(x: Any) -> str:
    """A node as printed by ``plan``: names as they are, tuples as JSON (a frozenset as a sorted list),
    so a scenario's FTS and its exported JSON print alike."""
    return x if isinstance(x, str) else json.dumps(_jsonable(x))


def fts_to_json(fts: nx.DiGraph, path: str | Path, *, initial: Hashable | None = None) -> Path:
    """Write ``fts`` as networkx node-link JSON that :func:`planners.fts.fts_from_json` reads.

    Node ``label`` is written as a sorted list, node ids that are tuples as lists, edges with their
    ``weight`` (and ``kind``/``action`` for a composed FTS); ``graph.initial`` is ``initial`` (or the
    FTS's own). Other attributes (centers, the action model object) are not part of an FTS and are
    dropped.

    Raises
    ------
    OSError
        The file cannot be written.
    """
    g = nx.DiGraph()
    init = initial if initial is not None else fts.graph.get("initial")
    if init is not None:
        g.graph["initial"] = _jsonable(init)
    for n, d in fts.nodes(data=True):
        g.add_node(n, label=sorted(d.get("label") or ()))
    for u, v, d in fts.edges(data=True):
        extra = {k: d[k] for k in ("kind", "action") if k in d}
        g.add_edge(u, v, weight=float(d["weight"]), **extra)
    data = nx.node_link_data(g, edges="links")
    for nd in data["nodes"]:
        nd["id"] = _jsonable(nd["id"])
    for e in data["links"]:
        e["source"], e["target"] = _jsonable(e["source"]), _jsonable(e["target"])
    return atomic_write(path, json.dumps(data, indent=1) + "\n", parents=False)  # never half a file over the old one


# ---- printing -----------------------------------------------------------------------------------------
def _action(x: Any) -> str | None:
    if isinstance(x, tuple) and len(x) in (2, 3) and (x[-1] is None or isinstance(x[-1], str)):
        return x[-1]
    return None


def _print_plan(p: Any, note: str | None = None) -> None:
    if note:
        print(note)
    print("prefix: " + " -> ".join(node_text(x) for x in p.prefix))
    print("suffix: " + " -> ".join(node_text(x) for x in p.suffix) + "   (repeated)")
    nodes = list(p.prefix) + list(p.suffix)
    if nodes and all(isinstance(x, tuple) and len(x) in (2, 3) for x in nodes):
        acts = [(k, _action(x)) for k, x in enumerate(nodes)]
        if any(a for _, a in acts):
            print("actions:")
            n_pre = len(p.prefix)
            for k, a in acts:
                if a:
                    part = "prefix" if k < n_pre else "suffix"
                    print(f"  {part:<6} at {node_text(nodes[k][0])}: {a}")
    print(f"prefix cost: {p.prefix_cost:.6g}")
    print(f"suffix cost: {p.suffix_cost:.6g}")
    print(f"cost: {p.cost:.6g} = prefix + {p.gamma:g} * suffix")
    if p.alpha is not None:
        print(f"cost_tau: {p.cost_tau:.6g}   dist_phi: {p.dist_phi:.6g}   alpha: {p.alpha:g}")
    timed = lambda k: k.endswith("_s") or k.endswith("seconds")  # noqa: E731
    fmt = lambda k, v: f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"  # noqa: E731
    print("stats: " + ", ".join(fmt(k, v) for k, v in p.stats.items() if not timed(k)))
    print("times: " + ", ".join(fmt(k, v) for k, v in p.stats.items() if timed(k)))


# ---- scenarios ------------------------------------------------------------------------------------------
def scenario_problem(name_or_path: str, *, task: str | None = None, seed: int = 0, translator: str = "own",
                     compiled: bool = False):
    """``(fts, initial node, task)`` of a scenario as :class:`~planners.agents.PlannerAgent` sees it
    after ``env.reset(seed=seed)``: the FTS of :func:`planners.scenario_fts.scenario_fts` for the
    simulated robot's radius, the node of the region the robot stands in, and the env's task.
    ``compiled``: the FTS in CSR form instead (:func:`planners.scenario_fts.scenario_compiled_fts`,
    built without a graph when the scenario has no actions), with that node as its initial one."""
    from ltl_envs.envs.ltl_env import LtlEnv

    from .fts import compile_fts
    from .scenario_fts import env_task, initial_node, scenario_compiled_fts, scenario_fts, start_region

    env = LtlEnv(scenario=name_or_path, task=task, translator=translator)
    try:
        obs, _ = env.reset(seed=seed)
        scen = env.scenario
        radius = float(env.sim.robots[0].radius)
        region = scen.workspace.region_names[start_region(scen.workspace, obs["state"][:2])]
        spec = env_task(env)
        spec = spec if spec.combined else env.buchi
        if compiled and not tuple(getattr(scen, "actions", ()) or ()):
            return scenario_compiled_fts(scen, radius, region), region, spec
        fts = scenario_fts(scen, radius)
        initial = initial_node(fts, scen, region)
        return (compile_fts(fts, initial=initial) if compiled else fts), initial, spec
    finally:
        env.close()


# ---- plan ---------------------------------------------------------------------------------------------
def _plan_parser():
    from ltl_envs.logic.translate import BACKENDS

    p = command_parser("ltl-envs plan", "Optimal prefix-suffix plan (thesis Alg. 1, eq. 2.10) of a scenario's "
                       "FTS or of an FTS file for an LTL task.")
    src = p.add_mutually_exclusive_group()
    src.add_argument("--scenario", metavar="NAME_OR_PATH",
                     help="plan on a scenario (built-in name, generator name or .toml/.json file) as "
                          "PlannerAgent does, from the region of its start after reset(seed=--seed)")
    src.add_argument("--fts", metavar="FTS.json",
                     help="plan on an FTS in networkx node-link JSON (nodes with 'label' lists, links "
                          "with 'weight'); write one with 'ltl-envs export-fts'")
    p.add_argument("positional", nargs="*", metavar="[FTS.json] [FORMULA]",
                   help="without --scenario/--fts: the FTS file, then the formula; with them: the formula")
    p.add_argument("--task", default=None, help="LTL task (Spot or ltl2ba syntax); default: the scenario's")
    p.add_argument("--seed", type=int, default=0, help="reset seed that places the robot (--scenario; default 0)")
    p.add_argument("--gamma", type=float, default=1.0, help="suffix weight of eq. 2.10 (default %(default)s)")
    p.add_argument("--alpha", type=float, default=None,
                   help="plan in the relaxed product with this α (Sec. 3.2); with --scenario an infeasible "
                        f"task falls back to α = {_AGENT_ALPHA:g}, as PlannerAgent does")
    p.add_argument("--hard", default=None, help="hard task (never relaxed, Sec. 3.3)")
    p.add_argument("--soft", default=None, help="soft task (relaxed with --alpha, Sec. 3.3)")
    p.add_argument("--method", default="full", choices=["full", "on-the-fly"], help="product construction")
    p.add_argument("--translator", default="own", choices=BACKENDS,
                   help="LTL translator: own (default) or spot (pip install 'ltl-envs[spot]')")
    p.add_argument("--initial", default=None,
                   help="initial node as JSON (e.g. '[0, 0]' or '\"base\"'); default: the file's graph.initial "
                        "or the scenario's start region")
    return p


def _parse_initial(text: str, fts: Any) -> Any:
    """The ``--initial`` text as node id(s); ``fts`` is a container of the node ids (a graph or an index)."""
    try:
        initial = json.loads(text)
    except json.JSONDecodeError:
        return text  # a bare node name
    if isinstance(initial, list):
        from .fts import as_hashable

        node = as_hashable(initial)
        return node if node in fts else [as_hashable(x) for x in initial]
    return initial


def plan_command(argv: Sequence[str]) -> int:
    """plan on a scenario (--scenario) or an FTS file (--fts) and print the prefix, suffix and costs"""
    parser = _plan_parser()
    ns = parser.parse_args(list(argv))
    pos = list(ns.positional)
    fts_path = ns.fts
    if ns.scenario is None and fts_path is None:
        if not pos:
            parser.error("give --scenario NAME_OR_PATH or --fts FTS.json")
        fts_path = pos.pop(0)
    if len(pos) > 1:
        parser.error(f"unexpected arguments {pos[1:]}")
    formula = pos[0] if pos else None
    if formula is not None and ns.task is not None:
        parser.error("give the task either as FORMULA or as --task, not both")
    task = formula if formula is not None else ns.task
    if (ns.hard or ns.soft) and task:
        raise ParameterError("give either a task (FORMULA / --task) or --hard/--soft, not both")
    from .validation import check_alpha, check_gamma

    gamma = check_gamma(ns.gamma)  # validated before any scenario is built
    alpha = None if ns.alpha is None else check_alpha(ns.alpha)
    note = None
    if ns.scenario is not None:
        fts, initial, scen_task = scenario_problem(ns.scenario, task=task, seed=ns.seed, translator=ns.translator,
                                                   compiled=True)
        if ns.initial is not None:
            initial = _parse_initial(ns.initial, fts.index)
        if ns.hard or ns.soft or alpha is not None:
            from .planning import plan

            p = plan(fts, None if (ns.hard or ns.soft) else scen_task, gamma=gamma, initial=initial,
                     method=ns.method, alpha=alpha, hard=ns.hard, soft=ns.soft, translator=ns.translator)
        else:
            from .scenario_fts import plan_or_relax

            p, relaxed = plan_or_relax(fts, initial, scen_task, gamma=gamma, alpha=_AGENT_ALPHA, method=ns.method,
                                       translator=ns.translator)
            if relaxed:
                note = (f"the task is infeasible on this workspace: the least-violating plan "
                        f"(relaxed product, alpha = {_AGENT_ALPHA:g}, as PlannerAgent)")
    else:
        from .fts import compiled_fts_from_json
        from .planning import plan

        # CSR arrays straight from the file (no networkx graph); --initial is resolved against its node ids
        fts = compiled_fts_from_json(fts_path, initial=None if ns.initial is None else
                                     (lambda nodes: _parse_initial(ns.initial, nodes)))
        initial = None
        if not (ns.hard or ns.soft or task):
            raise ParameterError("no task: give FORMULA, --task or --hard/--soft")
        p = plan(fts, task, gamma=gamma, initial=initial, method=ns.method, alpha=alpha,
                 hard=ns.hard, soft=ns.soft, translator=ns.translator)
    _print_plan(p, note)
    return 0


def plan_main(argv: Sequence[str] | None = None) -> int:
    """``ltl-envs plan`` with the exit-status convention of :func:`ltl_envs.command.run_command`."""
    return run_command("ltl-envs plan", plan_command, list(sys.argv[1:] if argv is None else argv))


# ---- export-fts -----------------------------------------------------------------------------------------
def export_fts_command(argv: Sequence[str]) -> int:
    """write a scenario's FTS (region graph with actions) as node-link JSON for 'plan --fts'"""
    p = command_parser("ltl-envs export-fts", "Write the FTS the planner uses for a scenario (region graph "
                       "for the robot's radius, composed with the action model) as networkx node-link JSON, "
                       "with graph.initial the start region after reset(seed=--seed).")
    p.add_argument("scenario", metavar="NAME_OR_PATH", help="built-in name, generator name or scenario file")
    p.add_argument("-o", "--output", required=True, metavar="FTS.json", help="file to write")
    p.add_argument("--seed", type=int, default=0, help="reset seed that places the robot (default 0)")
    ns = p.parse_args(list(argv))
    out = Path(ns.output)
    if out.is_dir():
        raise ParameterError(f"-o {ns.output!r} is a directory; give a file name such as {ns.output}/fts.json")
    fts, initial, _ = scenario_problem(ns.scenario, seed=ns.seed)
    fts_to_json(fts, out, initial=initial)
    print(f"wrote {out} ({fts.number_of_nodes()} nodes, {fts.number_of_edges()} edges, initial {node_text(initial)})")
    return 0
