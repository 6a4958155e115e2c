"""Tests of planners/search.py: the exact optimal lasso (eq. 2.10) against brute force.

References: ``brute_force.run_optimum`` (eq. 2.10 by Bellman-Ford over FTS walks and automaton
runs, no product code) for the cost; ``brute_force.semantic_optimum`` (every bounded FTS lasso,
checked with the reference evaluator) for feasibility and as a lower bound; the evaluator for
the trace of every returned plan.
"""

from __future__ import annotations

import functools
import math
import random

import networkx as nx
import numpy as np
import pytest

from ltl_envs.errors import InfeasibleTaskError
from ltl_envs.logic.buchi import Buchi
from ltl_envs.logic.evaluate import evaluate
from ltl_envs.logic.translate import translate

from planners.fts import compile_fts
from planners import plan
from planners.plans import to_buchi
from planners.product import build_product, product_from_distances
from planners.search import optimal_lasso

from .brute_force import run_optimum, semantic_optimum

FORMULAS = [
    "GF a & GF b",
    "F(a & F b) & G !c",
    "FG a",
    "G(a -> X b)",
    "F a & G F b",
    "a U b",
    "G F (a & !b) & F c",
    "G !a & F b",
    "F G b & G F c",
    "G (a -> F c) & F a",
]


def random_fts(seed: int) -> tuple[nx.DiGraph, list]:
    """3-5 nodes, random edges and labels over {a, b, c}, seeded weights (some zero), self-loops."""
    rng = random.Random(seed)
    n = rng.randint(3, 5)
    g = nx.DiGraph()
    for v in range(n):
        g.add_node(v, label=frozenset(p for p in "abc" if rng.random() < 0.45))
    for u in range(n):
        for v in range(n):
            if u == v:
                if rng.random() < 0.6:
                    g.add_edge(u, u, weight=round(rng.uniform(0.2, 2.0), 3))  # non-zero stay cost
            elif rng.random() < 0.6:
                g.add_edge(u, v, weight=0.0 if rng.random() < 0.15 else round(rng.uniform(0.0, 3.0), 3))
    return g, [rng.randrange(n)]


CASES = [(f, s) for f in FORMULAS for s in range(8)]


@functools.lru_cache(maxsize=None)
def _reference(formula: str, seed: int):
    """(graph, initial, gamma, eq. 2.10 optimum, cheapest satisfying bounded lasso), shared by both methods."""
    g, init = random_fts(seed)
    gamma = [1.0, 0.5, 3.0][seed % 3]
    # eq. 2.10 on the automaton plan() uses (planners.plans.to_buchi): the optimum depends on the
    # automaton, not only on the language (a product cycle may have to go round an FTS cycle
    # several times), so the reference is computed on the same one
    return g, init, gamma, run_optimum(g, to_buchi(formula), init, gamma), semantic_optimum(g, formula, init, gamma)


def _labels(g, nodes):
    return [set(g.nodes[v]["label"]) for v in nodes]


@pytest.mark.parametrize("method", ["full", "on-the-fly"])
@pytest.mark.parametrize("formula,seed", CASES, ids=[f"{f}-seed{s}" for f, s in CASES])
def test_optimum_matches_brute_force(formula, seed, method):
    g, init, gamma, ref, sem = _reference(formula, seed)
    if ref is None:
        assert sem is None, "the evaluator found a satisfying lasso the automaton runs cannot"
        with pytest.raises(InfeasibleTaskError, match="unsatisfiable on this FTS"):
            plan(g, formula, gamma=gamma, initial=init[0], method=method)
        return
    p = plan(g, formula, gamma=gamma, initial=init[0], method=method)
    assert p.cost == pytest.approx(ref, abs=1e-9)
    assert p.cost == pytest.approx(p.prefix_cost + gamma * p.suffix_cost, abs=1e-12)
    # the plan is a lasso of the FTS whose trace satisfies the task ...
    walk = p.prefix + p.suffix
    assert p.prefix[0] == init[0] and p.suffix[-1] == p.prefix[-1]
    assert all(g.has_edge(u, v) for u, v in zip(walk, walk[1:]))
    assert evaluate(formula, _labels(g, p.prefix[:-1]), _labels(g, [p.prefix[-1]] + p.suffix[:-1]))
    # ... with exactly the costs it reports
    w = lambda path: sum(g[u][v]["weight"] for u, v in zip(path, path[1:]))  # noqa: E731
    assert w(p.prefix) == pytest.approx(p.prefix_cost, abs=1e-9)
    assert w([p.prefix[-1]] + p.suffix) == pytest.approx(p.suffix_cost, abs=1e-9)
    # the cheapest satisfying FTS lasso is a lower bound of eq. 2.10 (when the plan fits the bounds)
    if len(p.prefix) - 1 <= 4 and len(p.suffix) <= 4:
        assert sem is not None and sem[0] <= p.cost + 1e-9


def test_semantic_and_product_optimum_can_differ():
    """Eq. 2.10 charges the product cycle, which must return to the same automaton state."""
    g = nx.DiGraph()
    g.add_weighted_edges_from([("base", "a", 1), ("a", "base", 1), ("a", "b", 2), ("b", "base", 2),
                               ("base", "base", 0.5)])
    g.nodes["a"]["label"] = {"a"}
    g.nodes["b"]["label"] = {"b"}
    buchi = translate("GF a & GF b")
    p = plan(g, buchi, initial="base")
    assert p.cost == pytest.approx(run_optimum(g, buchi, ["base"], 1.0))
    sem = semantic_optimum(g, "GF a & GF b", ["base"], 1.0)
    assert sem[0] == pytest.approx(5.0)  # base -> a -> b -> base, once
    assert p.cost >= sem[0]


# ---- hand-built automata: the search on its own ----------------------------------------------------
def _two_node(self_loop_b: float, back: float) -> nx.DiGraph:
    g = nx.DiGraph()
    g.add_edge("s", "b", weight=1.0)
    g.add_edge("b", "s", weight=back)
    g.add_edge("b", "b", weight=self_loop_b)
    g.nodes["b"]["label"] = {"goal"}
    return g


GF_GOAL = Buchi(("goal",), [[(0, ((0, 1),)), (1, ((1, 0),))], [(0, ((0, 1),)), (1, ((1, 0),))]], [0], [1])


@pytest.mark.parametrize("loop,back,expected", [(0.5, 10.0, 2.0), (7.0, 0.25, 2.5), (0.0, 3.0, 1.0)],
                         ids=["self-loop-wins", "round-trip-wins", "zero-self-loop"])
def test_self_loops_count_as_cycles(loop, back, expected):
    # the automaton enters its accepting state when *leaving* the goal, so the accepting
    # product state is one step past the first visit of b
    g = _two_node(loop, back)
    r = optimal_lasso(build_product(g, GF_GOAL, initial="s"), gamma=1.0)
    assert r.cost == pytest.approx(expected)
    assert r.cost == pytest.approx(run_optimum(g, GF_GOAL, ["s"], 1.0))
    assert r.suffix[0] == r.suffix[-1] == r.accepting_state


def test_zero_weight_edges_are_edges():
    g = nx.DiGraph()
    g.add_weighted_edges_from([("s", "m", 0.0), ("m", "t", 0.0), ("t", "s", 0.0)])
    g.nodes["t"]["label"] = {"goal"}
    r = optimal_lasso(build_product(g, GF_GOAL, initial="s"))
    assert r.cost == 0.0 and len(r.suffix) == 4


def test_gamma_trades_prefix_against_suffix():
    # two goals: near with an expensive loop, far with a cheap one
    g = nx.DiGraph()
    g.add_weighted_edges_from([("s", "near", 1), ("near", "near", 2), ("s", "far", 4), ("far", "far", 1)])
    for v in ("near", "far"):
        g.nodes[v]["label"] = {"goal"}
    near = plan(g, GF_GOAL, initial="s", gamma=0.1)  # 3 + 0.1 * 2 < 5 + 0.1 * 1
    assert (near.prefix, near.suffix, near.cost) == (["s", "near", "near"], ["near"], pytest.approx(3.2))
    far = plan(g, GF_GOAL, initial="s", gamma=10)  # 5 + 10 * 1 < 3 + 10 * 2
    assert (far.prefix, far.suffix, far.cost) == (["s", "far", "far"], ["far"], pytest.approx(15.0))


@pytest.mark.parametrize("why,edges", [
    ("no accepting product state is reachable", [("s", "s", 1.0)]),
    ("lies on a cycle", [("s", "b", 1.0), ("b", "t", 1.0)]),
], ids=["unreachable", "no-cycle"])
def test_infeasible_says_why(why, edges):
    g = nx.DiGraph()
    g.add_weighted_edges_from(edges)
    g.add_node("b", label={"goal"})
    with pytest.raises(InfeasibleTaskError, match=why):
        optimal_lasso(build_product(g, GF_GOAL, initial="s"))


@pytest.mark.parametrize("gamma", [0.0, -1.0, math.inf, math.nan], ids=["zero", "negative", "inf", "nan"])
def test_gamma_must_be_positive(gamma):
    g = _two_node(1, 1)
    with pytest.raises(ValueError, match="gamma must be finite and > 0"):
        optimal_lasso(build_product(g, GF_GOAL, initial="s"), gamma=gamma)


def test_scc_restriction_and_pruning_on_a_large_product():
    """Many accepting candidates in small SCCs: the pruned search still finds the optimum."""
    rng = np.random.default_rng(3)
    g = nx.DiGraph()
    n = 60
    for v in range(n):
        g.add_edge(v, v + 1 if v + 1 < n else v, weight=float(rng.random()))
        g.add_edge(v, v, weight=0.0 if v % 6 == 0 else float(rng.random()) + 0.1)  # zero-cost stays too
        if v % 5 == 4:
            g.add_edge(v, v - 2, weight=0.0)  # small SCCs with zero-weight edges
        g.nodes[v]["label"] = {"goal"} if v % 3 == 0 else set()
    product = build_product(g, GF_GOAL, initial=0)
    r = optimal_lasso(product, gamma=2.0)
    assert r.cost == pytest.approx(run_optimum(g, GF_GOAL, [0], 2.0))
    cyc = r.suffix
    assert cyc[0] == cyc[-1] == r.accepting_state
    w = {(int(s), int(product.indices[k])): product.weights[k]
         for s in range(product.n_states) for k in range(product.indptr[s], product.indptr[s + 1])}
    assert sum(w[e] for e in zip(cyc, cyc[1:])) == pytest.approx(r.suffix_cost)
    assert r.stats["examined"] <= r.stats["candidates"]


def test_relaxed_kernel_weights_follow_distance():
    """The generic kernel charges alpha * dist[e, i] on the edges leaving FTS state i."""
    g = nx.DiGraph()
    g.add_weighted_edges_from([("s", "s", 1.0)])
    cfts = compile_fts(g, initial="s")
    dist = np.array([[2.0]])  # one automaton edge 0 -> 0, distance 2 from the only state
    p = product_from_distances(cfts, 1, [0], [0], [0], [0], dist, alpha=0.5)
    r = optimal_lasso(p, gamma=1.0)
    assert r.cost == pytest.approx(1.0 + 0.5 * 2.0)
    assert p.dist_part.tolist() == [2.0]


def _medium_fts(seed: int) -> nx.DiGraph:
    """25 nodes, two random out-edges each (some zero-cost): many small SCCs, several candidates."""
    rng = random.Random(seed)
    g = nx.DiGraph()
    for v in range(25):
        g.add_node(v, label=frozenset(p for p in "ab" if rng.random() < 0.3))
    for v in range(25):
        for _ in range(2):
            g.add_edge(v, rng.randrange(25), weight=0.0 if rng.random() < 0.2 else round(rng.random() * 3, 2))
    return g


@pytest.mark.parametrize("method", ["full", "on-the-fly"])
@pytest.mark.parametrize("seed", range(8), ids=[f"seed{s}" for s in range(8)])
def test_medium_random_graphs_match_brute_force(seed, method):
    g = _medium_fts(seed)
    for formula in ("GF a & GF b", "F G a", "GF a"):
        b = translate(formula)
        ref = run_optimum(g, b, [0], 2.0)
        if ref is None:
            with pytest.raises(InfeasibleTaskError):
                optimal_lasso(build_product(g, b, initial=0, method=method), gamma=2.0)
        else:
            assert optimal_lasso(build_product(g, b, initial=0, method=method), gamma=2.0).cost == \
                pytest.approx(ref, abs=1e-9), formula
