"""Tests of planners/fts.py: grid generator, compilation to CSR, label masks, JSON reading.

References: networkx's own view of the graph (edges, weights, degrees) and hand-computed values.
"""

from __future__ import annotations

import json

import networkx as nx
import numpy as np
import pytest

from ltl_envs.errors import ScenarioError

from planners.fts import compile_fts, fts_from_json, grid_fts, label_cells, label_masks


# ---- grid_fts -------------------------------------------------------------------------------------
@pytest.mark.parametrize("n,m", [(1, 1), (2, 3), (5, 5), (4, 1)], ids=["1x1", "2x3", "5x5", "4x1"])
def test_grid_shape_and_edges(n, m):
    g = grid_fts(n, m, seed=0)
    assert g.number_of_nodes() == n * m
    moves = 2 * ((n - 1) * m + n * (m - 1))
    assert g.number_of_edges() == moves + n * m  # plus one self-loop per node
    for (i, j), (k, l) in g.edges:
        assert abs(i - k) + abs(j - l) <= 1
    assert all(g.nodes[v]["label"] == frozenset() for v in g)


def test_grid_weights_are_seeded_symmetric_uniform():
    a, b, c = grid_fts(6, seed=1), grid_fts(6, seed=1), grid_fts(6, seed=2)
    wa = [d["weight"] for _, _, d in a.edges(data=True)]
    assert wa == [d["weight"] for _, _, d in b.edges(data=True)]
    assert wa != [d["weight"] for _, _, d in c.edges(data=True)]
    assert all(0.0 <= w < 1.0 for w in wa)
    assert all(a[u][v]["weight"] == a[v][u]["weight"] for u, v in a.edges)
    assert len({a[v][v]["weight"] for v in a}) > 1  # self-loops drawn too


@pytest.mark.parametrize("kw,check", [
    ({"self_loops": False}, lambda g: nx.number_of_selfloops(g) == 0),
    ({"self_loop_weight": 0.25}, lambda g: all(g[v][v]["weight"] == 0.25 for v in g)),
    ({"weights": "unit"}, lambda g: all(d["weight"] == 1.0 for _, _, d in g.edges(data=True))),
], ids=["no-self-loops", "fixed-self-loop", "unit"])
def test_grid_options(kw, check):
    assert check(grid_fts(4, seed=3, **kw))


@pytest.mark.parametrize("kw", [{"n": 0}, {"n": 3, "weights": "gaussian"}], ids=["empty", "bad-weights"])
def test_grid_rejects_bad_arguments(kw):
    with pytest.raises(ValueError):
        grid_fts(**kw)


def test_label_cells_adds_propositions():
    g = label_cells(grid_fts(3), {(0, 0): {"base"}, (2, 2): ["p1", "d1"]})
    label_cells(g, {(0, 0): {"home"}})
    assert g.nodes[(0, 0)]["label"] == {"base", "home"}
    assert g.nodes[(2, 2)]["label"] == {"p1", "d1"}
    with pytest.raises(ValueError, match=r"\(9, 9\)"):
        label_cells(g, {(9, 9): {"x"}})


# ---- compile_fts ----------------------------------------------------------------------------------
def test_compile_matches_networkx():
    g = label_cells(grid_fts(4, 3, seed=5), {(1, 2): {"a"}})
    c = compile_fts(g, initial=(0, 0))
    assert c.nodes == list(g.nodes) and all(c.index[v] == k for k, v in enumerate(c.nodes))
    assert c.indptr.dtype == np.int64 and c.indices.dtype == np.int32 and c.weights.dtype == np.float64  # issue 22: int32 indices
    assert c.indptr[-1] == g.number_of_edges()
    for k, u in enumerate(c.nodes):
        row = slice(c.indptr[k], c.indptr[k + 1])
        got = {c.nodes[j]: w for j, w in zip(c.indices[row], c.weights[row])}
        assert got == {v: d["weight"] for _, v, d in g.out_edges(u, data=True)}
        assert list(c.indices[row]) == sorted(c.indices[row])
    assert c.labels[c.index[(1, 2)]] == {"a"}
    assert c.initial.tolist() == [0]


@pytest.mark.parametrize("initial,expected", [
    ((1, 1), [(1, 1)]),
    ([(0, 0), (1, 1)], [(0, 0), (1, 1)]),
    ({(1, 0)}, [(1, 0)]),
], ids=["tuple-node", "list-of-nodes", "set-of-nodes"])
def test_initial_forms(initial, expected):
    g = grid_fts(2)
    c = compile_fts(g, initial=initial)
    assert [c.nodes[i] for i in c.initial] == expected


def test_initial_from_graph_attribute():
    g = grid_fts(2)
    g.graph["initial"] = (1, 0)
    assert compile_fts(g).initial.tolist() == [2]


@pytest.mark.parametrize("mutate,match", [
    (lambda g: g.add_edge("a", "b"), r"'a' -> 'b' has no 'weight'"),
    (lambda g: g.add_edge("a", "b", weight=-1.0), r"'a' -> 'b' has weight -1.0"),
    (lambda g: g.add_edge("a", "b", weight=float("nan")), r"weights must be finite"),
    (lambda g: g.add_edge("a", "b", weight="far"), r"expected a number"),
    (lambda g: g.nodes["a"].update(label=3), r"node 'a' has label 3"),
], ids=["missing-weight", "negative", "nan", "not-a-number", "bad-label"])
def test_compile_errors_name_the_culprit(mutate, match):
    g = nx.DiGraph()
    g.add_node("a")
    g.add_node("b")
    mutate(g)
    with pytest.raises(ValueError, match=match):
        compile_fts(g, initial="a")


@pytest.mark.parametrize("initial,match", [
    ("nowhere", r"initial node 'nowhere' is not a node"),
    (None, r"no initial node"),
    ([], r"initial set is empty"),
], ids=["unknown", "missing", "empty"])
def test_initial_errors(initial, match):
    g = nx.DiGraph([("a", "b", {"weight": 1.0})])
    with pytest.raises(ValueError, match=match):
        compile_fts(g, initial=initial)


def test_string_label_is_one_proposition():
    g = nx.DiGraph([("a", "b", {"weight": 1.0})])
    g.nodes["b"]["label"] = "goal"
    assert compile_fts(g, initial="a").labels[1] == {"goal"}


def test_label_masks():
    g = nx.DiGraph([(0, 1, {"weight": 1.0}), (1, 2, {"weight": 1.0})])
    g.nodes[1]["label"] = {"b", "zzz"}
    g.nodes[2]["label"] = {"a", "b"}
    m = label_masks(compile_fts(g, initial=0), ("a", "b", "c"))
    assert m.dtype == np.int64 and m.tolist() == [0, 2, 3]


# ---- fts_from_json --------------------------------------------------------------------------------
def test_json_round_trip(tmp_path):
    g = label_cells(grid_fts(3, seed=4), {(0, 0): {"base"}, (2, 1): {"p1", "d1"}})
    g.graph["initial"] = (0, 0)
    path = tmp_path / "grid.json"
    data = nx.node_link_data(g, edges="links")
    for nd in data["nodes"]:
        nd["label"] = sorted(nd["label"])
    path.write_text(json.dumps(data))
    h = fts_from_json(path)
    assert set(h.nodes) == set(g.nodes) and set(h.edges) == set(g.edges)
    assert h.nodes[(2, 1)]["label"] == {"p1", "d1"}
    assert all(h[u][v]["weight"] == g[u][v]["weight"] for u, v in g.edges)
    assert compile_fts(h).initial.tolist() == [compile_fts(g).index[(0, 0)]]


@pytest.mark.parametrize("text,match", [
    (None, "cannot read"),
    ("{not json", "not valid JSON"),
    ('[1, 2]', "node-link"),
    ('{"nodes": [{"id": 1}]}', "links"),
], ids=["missing-file", "bad-json", "not-an-object", "no-links"])
def test_json_errors_name_the_file(tmp_path, text, match):
    path = tmp_path / "fts.json"
    if text is not None:
        path.write_text(text)
    with pytest.raises(ScenarioError, match=match) as info:
        fts_from_json(path)
    assert "fts.json" in str(info.value)
