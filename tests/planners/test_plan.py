"""Tests of planners/plan.py (the ``plan`` entry point, ``Plan``) and planners/cli.py (``plan_main``).

References: the evaluator for traces, ``brute_force.run_optimum`` for costs, networkx for edges.
"""

from __future__ import annotations

import json
import math

import networkx as nx
import pytest

from ltl_envs.errors import InfeasibleTaskError, ParameterError
from ltl_envs.logic.evaluate import evaluate
from ltl_envs.logic.parse import parse
from ltl_envs.logic.translate import translate

import planners
from planners.cli import plan_main
from planners.fts import compile_fts, grid_fts, label_cells
from planners import Plan, plan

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
    ({"gamma": -1.0}, ParameterError, r"gamma must be finite and > 0 .*, got -1.0"),
    ({"gamma": 0}, ParameterError, r"gamma must be finite and > 0"),
    ({"method": "on_the_fly"}, ParameterError, r"did you mean 'on-the-fly'"),
    ({"task": None}, ParameterError, r"no task"),
    ({"hard": "G !a"}, ParameterError, r"either task or hard"),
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
    # hand-worked: b is reached only through a. Going base -> a -> b and staying at b reads a once
    # (dist 1, motion 1 + 2 + 0.25 = 3.25, total 103.25); staying at base and flipping b on each
    # round of its self-loop costs dist 1 per round (gamma = 1) and motion 0.5: total 100.5, optimal
    relaxed = plan(office, "G !a & GF b", alpha=100.0)
    assert relaxed.alpha == 100.0
    assert (relaxed.dist_phi, relaxed.cost_tau, relaxed.cost) == pytest.approx((1.0, 0.5, 100.5))
    assert relaxed.prefix == ["base"] and relaxed.suffix == ["base"]
    exact = plan(office, "GF a & GF b")
    assert exact.cost == pytest.approx(run_optimum(office, translate("GF a & GF b"), ["base"], 1.0))
    assert plan(office, "GF a & GF b", alpha=1000.0).cost == pytest.approx(exact.cost)  # Thm. 3.1
    # hard GF a forces a visit to a every round, each a violation of soft G !a: the cheapest round is
    # base -> a -> base (motion 2, one violation), from base with an empty prefix
    hs = plan(office, hard="G F a", soft="G !a", alpha=10.0)
    assert (hs.cost_tau, hs.dist_phi, hs.cost) == pytest.approx((2.0, 1.0, 12.0))


@pytest.mark.parametrize("method", ["full", "on-the-fly"])
def test_method_is_honoured_everywhere(office, method):
    for p in (plan(office, "GF a & GF b", method=method), plan(office, "G !a & GF b", alpha=100.0, method=method),
              plan(office, hard="G F a", soft="G !a", alpha=10.0, method=method)):
        assert p.stats["method"] == method


@pytest.mark.parametrize("kw", [{"alpha": 1.0}, {"hard": "GF a", "soft": "G !a", "task": None}])
def test_method_typo_rejected_in_relaxed_and_hard_soft(office, kw):
    args = {"task": "GF a", **kw}
    with pytest.raises(ParameterError, match="did you mean 'on-the-fly'"):
        plan(office, method="on_the_fly", **args)


def _scaled_copy(g: nx.DiGraph, k: int) -> nx.DiGraph:
    h = g.copy()
    for _, _, d in h.edges(data=True):
        d["weight"] = math.ldexp(float(d["weight"]), k)  # exact: only the exponent changes
    return h


@pytest.mark.parametrize("task,kw", [("GF a & GF b", {}), ("F b", {}), ("G !a & GF b", {"alpha": 100.0})])
def test_huge_weights_plan_as_their_small_copy(office, task, kw):
    """Weights near float's maximum (the sums overflow) give the plan of the same FTS at normal scale,
    whose cost the brute force confirms; costs come back in the caller's units."""
    small = plan(office, task, **kw)
    if not kw:
        assert small.cost == pytest.approx(run_optimum(office, translate(task), ["base"], 1.0))
    k = 1010  # max weight 2 * 2**1010 ~ 2e304; a lasso sums a handful of them
    big_kw = {"alpha": math.ldexp(kw["alpha"], k)} if kw else {}
    big = plan(_scaled_copy(office, k), task, **big_kw)
    assert (big.prefix, big.suffix) == (small.prefix, small.suffix)
    assert big.cost == math.ldexp(small.cost, k)
    assert big.prefix_cost == math.ldexp(small.prefix_cost, k)
    if kw:
        assert big.dist_phi == small.dist_phi and big.alpha == big_kw["alpha"]


def test_weights_1e308_are_planned_not_called_infeasible():
    g = nx.DiGraph()
    g.add_weighted_edges_from([("s", "g", 1e308), ("g", "g", 0.0), ("s", "s", 1.0)])
    g.nodes["g"]["label"] = {"goal"}
    p = plan(g, "F goal", initial="s")
    assert (p.prefix, p.suffix, p.cost) == (["s", "g", "g"], ["g"], 1e308)  # F reads goal on leaving g


def test_overflowing_costs_are_rejected_up_front():
    g = nx.DiGraph()
    g.add_weighted_edges_from([("s", "g", 1.7e308), ("g", "s", 1.7e308)])
    g.nodes["g"]["label"] = {"goal"}
    with pytest.raises(ParameterError, match="costs more than float64"):
        plan(g, "GF goal", initial="s")  # the cycle alone is 3.4e308
    g.add_edge("s", "s", weight=1e-300)
    with pytest.raises(ParameterError, match=r"span more than float64's range: the heaviest edge 's' -> 'g'"):
        plan(g, "GF goal", initial="s")
    with pytest.raises(ParameterError, match="weights must be finite"):
        g.add_edge("g", "g", weight=math.inf)
        plan(g, "GF goal", initial="s")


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
    assert "prefix: [0, 0] -> " in capsys.readouterr().out  # tuple nodes print as JSON
    h = nx.DiGraph()
    h.add_weighted_edges_from([(("r1", None), ("r1", "pick"), 1.0), (("r1", "pick"), ("r1", None), 1.0)])
    h.nodes[("r1", "pick")]["label"] = {"pick"}
    assert plan_main([_write(h, tmp_path / "h.json"), "GF pick", "--initial", '["r1", null]']) == 0
    assert "at r1: pick" in capsys.readouterr().out


@pytest.mark.parametrize("args,code,match", [
    (["missing.json", "GF a"], 1, "cannot read FTS file"),
    (["{dir}/office.json", "GF ("], 1, "syntax error"),
    (["{dir}/office.json", "GF a", "--gamma", "-1"], 1, "gamma must be finite and > 0"),
    (["{dir}/office.json", "G !a & F a"], 1, "InfeasibleTaskError"),
    (["{dir}/office.json", "GF a", "--method", "fast"], 2, "invalid choice"),
    (["{dir}/office.json"], 1, "no task"),
], ids=["no-file", "syntax", "gamma", "infeasible", "bad-method", "no-task"])
def test_cli_errors(office, tmp_path, capsys, args, code, match):
    """User errors exit 1 with one line on stderr; usage errors exit 2 (ltl_envs.cli's convention)."""
    _write(office, tmp_path / "office.json")
    assert plan_main([a.format(dir=tmp_path) for a in args]) == code
    err = capsys.readouterr().err
    assert match in err
    if code == 1:
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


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


def test_translation_budgets_reach_plan():
    """plan() passes max_states/timeout to the translator: 12 eventualities need 2^12 states."""
    import networkx as nx

    from ltl_envs.errors import ResourceLimitError

    g = nx.DiGraph()
    g.add_edge("a", "a", weight=1.0)
    task = " & ".join(f"F p{i}" for i in range(12))
    with pytest.raises(ResourceLimitError) as err:
        plan(g, task, initial="a", max_states=100)
    assert err.value.limit == "max_states" and err.value.value == 100
    with pytest.raises(ResourceLimitError):
        plan(g, None, hard=task, soft="G p0", initial="a", alpha=1.0, max_states=100)
