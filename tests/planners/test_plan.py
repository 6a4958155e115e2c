"""Tests of planners/plan.py (the ``plan`` entry point, ``Plan``) and planners/cli.py (``plan_main``).

References: the evaluator for traces, ``brute_force.run_optimum`` for costs, networkx for edges.
"""

from __future__ import annotations

import json

import networkx as nx
import pytest

from ltl_envs.errors import InfeasibleTaskError
from ltl_envs.logic.evaluate import evaluate
from ltl_envs.logic.parse import parse
from ltl_envs.logic.translate import translate

import planners
from planners.cli import plan_main
from planners.fts import compile_fts, grid_fts, label_cells
from planners.plan import Plan, plan

from .brute_force import run_optimum


@pytest.fixture
def office() -> nx.DiGraph:
    g = nx.DiGraph()
    g.add_weighted_edges_from([("base", "a", 1), ("a", "base", 1), ("a", "b", 2), ("b", "base", 2),
                               ("base", "base", 0.5), ("b", "b", 0.25)])
    g.nodes["a"]["label"] = {"a"}
    g.nodes["b"]["label"] = {"b"}
    g.graph["initial"] = "base"
    return g


def _labels(g, nodes):
    return [set(g.nodes[v].get("label", ())) for v in nodes]


@pytest.mark.parametrize("formula", ["GF a & GF b", "F b & G F base_never", "F(a & F b) & FG b", "G F a"],
                         ids=["patrol", "unused-prop", "sequence", "recurrence"])
@pytest.mark.parametrize("method", ["full", "on-the-fly"])
def test_plan_is_an_optimal_lasso(office, formula, method):
    buchi = translate(formula)
    try:
        p = plan(office, formula, method=method, gamma=2.0)
    except InfeasibleTaskError:
        assert run_optimum(office, buchi, ["base"], 2.0) is None
        return
    assert isinstance(p, Plan)
    assert p.cost == pytest.approx(run_optimum(office, buchi, ["base"], 2.0))
    assert p.prefix[0] == "base" and p.suffix and p.suffix[-1] == p.prefix[-1]
    walk = p.prefix + p.suffix
    assert all(office.has_edge(u, v) for u, v in zip(walk, walk[1:]))
    assert [x for x, _ in p.prefix_run] == p.prefix and [x for x, _ in p.suffix_run] == p.suffix
    assert p.suffix_run[-1] == p.prefix_run[-1]  # the cycle closes on the accepting product state
    assert p.prefix_run[-1][1] in buchi.accepting
    # the word of prefix + suffix^ω: labels of prefix[:-1], then of the cycle from prefix[-1]
    assert evaluate(formula, _labels(office, p.prefix[:-1]), _labels(office, [p.prefix[-1]] + p.suffix[:-1]))
    assert p.trace(2) == p.prefix + p.suffix * 2
    for key in ("product_states", "product_edges", "build_s", "search_s", "unused_props", "examined"):
        assert key in p.stats


def test_task_forms_agree(office):
    costs = {type(t).__name__: plan(office, t).cost
             for t in ("GF a & GF b", parse("GF a & GF b"), translate("GF a & GF b"))}
    assert len(set(costs.values())) == 1, costs


def test_unused_propositions_are_reported(office):
    p = plan(office, "GF a & G !zzz")
    assert p.stats["unused_props"] == ["zzz"]


def test_infeasible_mentions_unused_propositions(office):
    with pytest.raises(InfeasibleTaskError, match=r"uses \['kitchn'\], which no FTS label contains"):
        plan(office, "GF kitchn")


def test_compiled_fts_and_initial_override(office):
    c = compile_fts(office)
    assert plan(c, "GF b", initial="a").prefix[0] == "a"
    assert plan(office, "GF b", initial="b").prefix[0] == "b"


@pytest.mark.parametrize("kw,exc,match", [
    ({"gamma": -1.0}, ValueError, r"gamma must be positive, got -1.0"),
    ({"gamma": 0}, ValueError, r"gamma must be positive"),
    ({"method": "on_the_fly"}, ValueError, r"did you mean 'on-the-fly'"),
    ({"task": None}, ValueError, r"no task"),
    ({"hard": "G !a"}, ValueError, r"either task or hard"),
    ({"task": 42}, TypeError, r"LTL text, a Formula or a Buchi"),
], ids=["negative-gamma", "zero-gamma", "method-typo", "no-task", "task-and-hard", "bad-task"])
def test_plan_validates(office, kw, exc, match):
    args = {"task": "GF a"}
    args.update(kw)
    with pytest.raises(exc, match=match):
        plan(office, **args)


def test_infeasible_names_the_initial_state(office):
    with pytest.raises(InfeasibleTaskError, match=r"from initial state 'base'"):
        plan(office, "GF a & G !b & F b")


def test_relaxed_and_hard_soft_dispatch(office):
    relaxed = plan(office, "G !a & GF b", alpha=100.0)
    assert relaxed.alpha == 100.0 and relaxed.dist_phi is not None
    exact = plan(office, "GF a & GF b")
    assert plan(office, "GF a & GF b", alpha=1000.0).cost == pytest.approx(exact.cost)  # Thm. 3.1
    hs = plan(office, hard="G F a", soft="G !a", alpha=10.0)
    assert hs.cost >= 0


def test_public_index():
    for name in ("plan", "Plan", "build_product", "Product", "optimal_lasso", "compile_fts", "grid_fts",
                 "fts_from_json", "product_from_distances", "guard_distances", "label_masks"):
        assert hasattr(planners, name), name
    assert set(planners.__all__) >= {"plan", "Plan", "build_product", "optimal_lasso"}


# ---- the CLI ------------------------------------------------------------------------------------
def _write(g: nx.DiGraph, path) -> str:
    data = nx.node_link_data(g, edges="links")
    for nd in data["nodes"]:
        nd["label"] = sorted(nd.get("label", ()))
    path.write_text(json.dumps(data, default=list))
    return str(path)


def test_cli_prints_the_plan(office, tmp_path, capsys):
    path = _write(office, tmp_path / "office.json")
    assert plan_main([path, "GF a & GF b", "--gamma", "2", "--method", "on-the-fly"]) == 0
    out = capsys.readouterr().out
    p = plan(office, "GF a & GF b", gamma=2.0)
    assert "prefix: " + " -> ".join(p.prefix) in out
    assert "suffix: " + " -> ".join(p.suffix) in out
    assert f"cost: {p.cost:.6g}" in out and "product_states=" in out


def test_cli_grid_initial_and_actions(tmp_path, capsys):
    g = label_cells(grid_fts(3, seed=0), {(2, 2): {"goal"}})
    assert plan_main([_write(g, tmp_path / "g.json"), "GF goal", "--initial", "[0, 0]"]) == 0
    assert "prefix: (0, 0) -> " in capsys.readouterr().out
    h = nx.DiGraph()
    h.add_weighted_edges_from([(("r1", None), ("r1", "pick"), 1.0), (("r1", "pick"), ("r1", None), 1.0)])
    h.nodes[("r1", "pick")]["label"] = {"pick"}
    assert plan_main([_write(h, tmp_path / "h.json"), "GF pick", "--initial", '["r1", null]']) == 0
    assert "at r1: pick" in capsys.readouterr().out


@pytest.mark.parametrize("args,match", [
    (["missing.json", "GF a"], "cannot read FTS file"),
    (["{dir}/office.json", "GF ("], "LtlSyntaxError"),
    (["{dir}/office.json", "GF a", "--gamma", "-1"], "gamma must be positive"),
    (["{dir}/office.json", "G !a & F a"], "InfeasibleTaskError"),
    (["{dir}/office.json", "GF a", "--method", "fast"], "invalid choice"),
], ids=["no-file", "syntax", "gamma", "infeasible", "bad-method"])
def test_cli_errors_exit_2(office, tmp_path, capsys, args, match):
    _write(office, tmp_path / "office.json")
    assert plan_main([a.format(dir=tmp_path) for a in args]) == 2
    err = capsys.readouterr().err
    assert match in err


def test_table_2_1_task_on_a_small_grid():
    """The thesis's scaling task (Table 2.1) on a 5 x 5 grid: both methods, brute-force optimum."""
    task = ("<>(p1 && <>d1) && <>(p2 && <>d2) && [](p1 -> X(!p2 U d1)) && [](p2 -> X(!p1 U d2)) "
            "&& <>[] base")
    g = label_cells(grid_fts(5, seed=2014), {(0, 0): {"base"}, (4, 0): {"p1"}, (0, 4): {"d1"},
                                             (4, 4): {"p2"}, (2, 2): {"d2"}})
    full = plan(g, task, gamma=10, initial=(0, 0))
    fly = plan(g, task, gamma=10, initial=(0, 0), method="on-the-fly")
    assert full.cost == pytest.approx(fly.cost)
    assert full.cost == pytest.approx(run_optimum(g, translate(task), [(0, 0)], 10.0))
    assert fly.stats["product_states"] < full.stats["product_states"] == 25 * full.stats["buchi_states"]
    visited = [set(g.nodes[v]["label"]) for v in full.prefix]
    order = [next(k for k, lab in enumerate(visited) if p in lab) for p in ("p1", "d1", "p2", "d2")]
    assert order[0] < order[1] and order[2] < order[3]
    assert all("base" in g.nodes[v]["label"] for v in full.suffix)
