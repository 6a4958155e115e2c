"""Tests of planners/product.py: the vectorised product kernel against a loop-per-edge reference.

Reference: Def. 2.9 / Def. 3.1 written out with Python loops over FTS edges and automaton edges,
using ``Buchi.successors`` and ``Buchi.distance`` (the core's pure-Python guard code).
"""

from __future__ import annotations

import random

import networkx as nx
import numpy as np
import pytest

from ltl_envs.logic.translate import translate

from planners.fts import compile_fts, grid_fts, label_cells, label_masks
from planners.product import build_product, guard_distances, product_from_distances

FORMULAS = ["GF a & GF b", "F(a & F b) & G !c", "G(a -> X b)", "a U (b & X c)", "FG a | GF c"]


def random_fts(seed: int) -> nx.DiGraph:
    rng = random.Random(seed)
    n = rng.randint(3, 7)
    g = nx.DiGraph()
    for v in range(n):
        g.add_node(v, label=frozenset(p for p in "abc" if rng.random() < 0.4))
    for u in range(n):
        for v in range(n):
            if rng.random() < 0.45:
                g.add_edge(u, v, weight=round(rng.uniform(0, 2), 3))
    g.graph["initial"] = [0, n - 1]
    return g


def reference_edges(g: nx.DiGraph, buchi, alpha=None) -> dict:
    """{(s, t): weight} of the exact (alpha None) or relaxed product, by loops (Def. 2.9 / 3.1)."""
    c = compile_fts(g, initial=next(iter(g.nodes)))
    nq = buchi.n_states
    out = {}
    for u, v, w in g.edges(data="weight"):
        i, j = c.index[u], c.index[v]
        lab = set(g.nodes[u]["label"])
        for q in range(nq):
            if alpha is None:
                for q2 in buchi.successors(q, lab):
                    out[(i * nq + q, j * nq + q2)] = w
            else:
                for q2, _ in buchi.edges[q]:
                    out[(i * nq + q, j * nq + q2)] = w + alpha * buchi.distance(lab, q, q2)
    return out


def edges_of(p) -> dict:
    out = {}
    for s in range(p.n_states):
        for k in range(p.indptr[s], p.indptr[s + 1]):
            key = (s, int(p.indices[k]))
            assert key not in out, f"duplicate product edge {key}"
            out[key] = float(p.weights[k])
    return out


CASES = [(f, s) for f in FORMULAS for s in range(4)]


@pytest.mark.parametrize("formula,seed", CASES, ids=[f"{f}-seed{s}" for f, s in CASES])
def test_exact_product_matches_definition(formula, seed):
    g, b = random_fts(seed), translate(formula)
    p = build_product(g, b)
    assert edges_of(p) == pytest.approx(reference_edges(g, b))
    assert p.stats["states"] == g.number_of_nodes() * b.n_states
    c = compile_fts(g)
    assert sorted(p.initial.tolist()) == sorted(i * b.n_states + q for i in c.initial.tolist() for q in b.initial)
    assert [bool(p.accepting[s]) for s in range(p.n_states)] == [s % b.n_states in b.accepting
                                                                 for s in range(p.n_states)]
    assert not np.any(p.dist_part)


@pytest.mark.parametrize("formula,seed", CASES, ids=[f"{f}-seed{s}" for f, s in CASES])
def test_on_the_fly_builds_exactly_the_reachable_part(formula, seed):
    g, b = random_fts(seed), translate(formula)
    full = build_product(g, b)
    fly = build_product(g, b, method="on-the-fly")
    ref = nx.DiGraph(list(edges_of(full)))
    ref.add_nodes_from(full.initial.tolist())
    reach = set().union(*(nx.descendants(ref, s) | {s} for s in full.initial.tolist()))
    assert fly.stats["states"] == len(reach)
    assert edges_of(fly) == {e: w for e, w in edges_of(full).items() if e[0] in reach}


@pytest.mark.parametrize("alpha", [0.0, 0.5, 3.0], ids=["alpha0", "alpha0.5", "alpha3"])
def test_relaxed_product_matches_definition(alpha):
    g, b = random_fts(7), translate("F(a & F b) & G !c")
    p = build_product(g, b, alpha=alpha)
    assert edges_of(p) == pytest.approx(reference_edges(g, b, alpha=alpha))
    assert p.stats["relaxed"]


def test_guard_distances_match_buchi_distance():
    g, b = random_fts(2), translate("G(a -> X (b | !c)) & F(a & b & c)")
    c = compile_fts(g)
    q_src, q_dst, dist = guard_distances(b, label_masks(c, b.ap))
    assert dist.shape == (b.n_edges, c.n_nodes)
    assert len(set(zip(q_src.tolist(), q_dst.tolist()))) == b.n_edges
    for e, (q, q2) in enumerate(zip(q_src.tolist(), q_dst.tolist())):
        for i in range(c.n_nodes):
            assert dist[e, i] == b.distance(c.labels[i], q, q2)


def test_dense_and_class_forms_agree_and_duplicates_merge():
    g = random_fts(3)
    c = compile_fts(g)
    b = translate("GF a & GF b")
    q_src, q_dst, dist = guard_distances(b, label_masks(c, b.ap))
    dense = product_from_distances(c, b.n_states, b.initial, b.accepting, q_src, q_dst, dist, alpha=1.5)
    # the same edges listed twice, the copy with larger distances: the minimum wins
    dup = product_from_distances(c, b.n_states, b.initial, b.accepting, np.r_[q_src, q_src], np.r_[q_dst, q_dst],
                                 np.r_[dist, dist + 1], alpha=1.5)
    lazy = product_from_distances(c, b.n_states, b.initial, b.accepting, q_src, q_dst, lambda: dist, alpha=1.5)
    assert edges_of(dense) == edges_of(dup) == edges_of(lazy)
    assert dense.dist_part.shape == dense.weights.shape


def test_entered_label_convention():
    """buchi_initial_reads_label=False: edges read the label of the state entered."""
    g = nx.DiGraph([("s", "t", {"weight": 1.0}), ("t", "s", {"weight": 2.0})])
    g.nodes["t"]["label"] = {"goal"}
    c = compile_fts(g, initial="s")
    # automaton: 0 --goal--> 1, 0 --!goal--> 0, 1 --true--> 1
    q_src, q_dst = [0, 0, 1], [0, 1, 1]
    goal = np.array([0.0, 1.0])  # per FTS state s, t: goal holds at t
    dist = np.stack([np.where(goal == 0, 0, np.inf), np.where(goal == 1, 0, np.inf), np.zeros(2)])
    p = product_from_distances(c, 2, [0], [1], q_src, q_dst, dist, buchi_initial_reads_label=False)
    assert p.initial.tolist() == [0]  # <s, 0>: L(s) = {} keeps q0
    assert edges_of(p) == {(0, 3): 1.0, (1, 3): 1.0, (3, 1): 2.0, (2, 0): 2.0}


@pytest.mark.parametrize("kw,match", [
    ({"dist": np.zeros((1, 5))}, "shape"),
    ({"q_src": [0, 1]}, "differ in length"),
    ({"q_dst": [4]}, "outside"),
    ({"dist": -np.ones((1, 2))}, ">= 0"),
    ({"alpha": -1.0}, "alpha"),
    ({"method": "lazy"}, "method"),
], ids=["shape", "lengths", "state-range", "negative", "alpha", "method"])
def test_kernel_validates(kw, match):
    c = compile_fts(nx.DiGraph([("s", "t", {"weight": 1.0})]), initial="s")
    args = {"q_src": [0], "q_dst": [0], "dist": np.zeros((1, 2))}
    opts = {}
    for k, v in kw.items():
        (opts if k in ("alpha", "method") else args)[k] = v
    with pytest.raises(ValueError, match=match):
        product_from_distances(c, 1, [0], [0], args["q_src"], args["q_dst"], args["dist"], **opts)


def test_csr_keeps_zero_weights():
    g = nx.DiGraph([("s", "t", {"weight": 0.0}), ("t", "s", {"weight": 0.0})])
    p = build_product(g, translate("GF s_never"), initial="s")
    m = p.csr()
    assert m.nnz == p.n_edges and np.all(m.data == 0.0)


def test_grid_product_sizes():
    g = label_cells(grid_fts(6, seed=1), {(0, 0): {"a"}, (5, 5): {"b"}})
    b = translate("GF a & GF b")
    p = build_product(g, b, initial=(0, 0))
    assert p.n_edges == len(reference_edges(g, b))
    assert p.indices.dtype == np.int32 and p.weights.dtype == np.float64
