"""Tests of the CSR-native FTS path (issue 22): ``fts_from_arrays``, ``grid_csr``, ``compiled_fts_from_json``,
``scenario_compiled_fts``, the node-major product build and the SCC-free candidate scan.

References: ``compile_fts`` of the networkx graph (the compiled FTS must be equal array for array, and
the plans equal in cost, prefix and suffix), ``brute_force.run_optimum`` (eq. 2.10 without product
code) for the costs, the generic product fill for the node-major one. Memory: the product arrays'
bytes per state, measured with ``nbytes`` and ``tracemalloc`` on a 10^6-state product, and the RSS
of a fresh process that plans it.
"""

from __future__ import annotations

import json
import random
import subprocess
import sys
import tracemalloc
from pathlib import Path

import networkx as nx
import numpy as np
import pytest

import planners.product as product_mod
import planners.search as search_mod
from ltl_envs.errors import ParameterError, ScenarioError
from ltl_envs.logic.translate import translate
from ltl_envs.scenarios.reading import builtin_names
from planners import plan
from planners.cli import scenario_problem
from planners.fts import (GridNodes, MaskLabels, compile_fts, compiled_fts_from_json, fts_from_arrays, fts_from_json,
                          grid_csr, grid_fts, label_cells, label_masks, to_networkx, used_props)
from planners.product import build_product
from planners.scenario_fts import plan_or_relax
from planners.search import optimal_lasso

from .brute_force import run_optimum

ROOT = Path(__file__).resolve().parents[2]


def assert_same_fts(a, b):
    assert list(a.nodes) == list(b.nodes)
    assert all(a.index[u] == k and b.index[u] == k for k, u in enumerate(a.nodes))
    for f in ("indptr", "indices", "weights", "initial"):
        x, y = getattr(a, f), getattr(b, f)
        assert x.dtype == y.dtype and np.array_equal(x, y), f
    assert list(a.labels) == list(b.labels)


def assert_same_plan(p, q):
    assert (p.cost, p.prefix_cost, p.suffix_cost) == (q.cost, q.prefix_cost, q.suffix_cost)
    assert p.prefix == q.prefix and p.suffix == q.suffix
    assert p.prefix_run == q.prefix_run and p.suffix_run == q.suffix_run


def random_graph(seed: int, n_max: int = 9, ids: str = "int") -> nx.DiGraph:
    rng = random.Random(seed)
    n = rng.randint(1, n_max)
    name = {"int": lambda k: k, "str": lambda k: f"r{k}", "tuple": lambda k: (k // 3, k % 3)}[ids]
    g = nx.DiGraph()
    order = list(range(n))
    rng.shuffle(order)  # node order is not index order
    for k in order:
        g.add_node(name(k), label=frozenset(p for p in "abc" if rng.random() < 0.4))
    pairs = [(u, v) for u in range(n) for v in range(n) if rng.random() < 0.45 or u == v]
    rng.shuffle(pairs)
    for u, v in pairs:
        g.add_edge(name(u), name(v), weight=0.0 if rng.random() < 0.1 else round(rng.uniform(0, 3), 3))
    g.graph["initial"] = name(order[0])
    return g


def arrays_of(g: nx.DiGraph):
    """The graph as shuffled edge arrays over its node list (what a caller without networkx has)."""
    nodes = list(g.nodes)
    idx = {u: k for k, u in enumerate(nodes)}
    edges = list(g.edges(data="weight"))
    random.Random(len(edges)).shuffle(edges)
    src = np.array([idx[u] for u, _, _ in edges], dtype=np.int64)
    dst = np.array([idx[v] for _, v, _ in edges], dtype=np.int64)
    w = np.array([x for _, _, x in edges], dtype=np.float64)
    labels = {u: g.nodes[u]["label"] for u in nodes if g.nodes[u]["label"]}
    return src, dst, w, nodes, labels


# ---- the compiled FTS is the same ------------------------------------------------------------------
@pytest.mark.parametrize("n,m", [(1, 1), (1, 5), (4, 1), (3, 3), (6, 4)])
@pytest.mark.parametrize("kw", [{}, {"weights": "unit"}, {"self_loops": False}, {"self_loop_weight": 0.25}])
def test_grid_csr_equals_compiled_grid_fts(n, m, kw):
    cells = {(0, 0): {"base"}, (n - 1, m - 1): {"p", "q"}, (n // 2, 0): ["d"]}
    ref = compile_fts(label_cells(grid_fts(n, m, seed=7, **kw), cells), initial=(0, 0))
    c = grid_csr(n, m, seed=7, labels=cells, **kw)
    assert_same_fts(ref, c)
    assert isinstance(c.nodes, GridNodes) and isinstance(c.labels, MaskLabels)
    assert_same_fts(ref, compile_fts(to_networkx(c)))
    assert used_props(c) == used_props(ref) == set().union(*cells.values())
    assert np.array_equal(label_masks(c, ("q", "x", "base")), label_masks(ref, ("q", "x", "base")))
    assert (n - 1, m - 1) in c.index and (n, 0) not in c.index and (0, -1) not in c.index and "a" not in c.index


@pytest.mark.parametrize("ids", ["int", "str", "tuple"])
@pytest.mark.parametrize("seed", range(12))
def test_fts_from_arrays_equals_compile_fts_on_random_graphs(seed, ids):
    g = random_graph(seed, ids=ids)
    src, dst, w, nodes, labels = arrays_of(g)
    c = fts_from_arrays(src, dst, w, nodes=nodes, labels=labels, initial=g.graph["initial"])
    assert_same_fts(compile_fts(g), c)
    per_node = [g.nodes[u]["label"] for u in nodes]  # one label per node is the other spelling
    assert_same_fts(c, fts_from_arrays(src, dst, w, nodes=nodes, labels=per_node, initial=[g.graph["initial"]]))


def test_fts_from_arrays_refuses_bad_input_with_family_errors():
    ok = dict(src=[0, 1], dst=[1, 0], weights=[1.0, 2.0], initial=0)
    assert fts_from_arrays(**ok).nodes == range(2)
    cases = [
        (dict(ok, src=[0, 0], dst=[1, 1]), "given twice"),
        (dict(ok, weights=[1.0, -1.0]), "finite and >= 0"),
        (dict(ok, weights=[np.nan, 1.0]), "finite and >= 0"),
        (dict(ok, weights=[1.0, np.inf]), "finite and >= 0"),
        (dict(ok, dst=[1, 5], n_nodes=2), "outside 0..1"),
        (dict(ok, src=[0, -1]), "outside"),
        (dict(ok, weights=[1.0]), "differ in length"),
        (dict(ok, src=[0.0, 1.0]), "integer node indices"),
        (dict(ok, initial=7), "initial node 7"),
        (dict(ok, initial=[]), "initial set is empty"),
        (dict(ok, labels={5: {"a"}}), "cannot label 5"),
        (dict(ok, labels=[{"a"}]), "1 entries for 2 nodes"),
        (dict(ok, labels={0: [1]}), "non-string propositions"),
        (dict(ok, nodes=["a", "a"], initial="a"), "repeated ids"),
    ]
    for kw, msg in cases:
        with pytest.raises(ParameterError, match=msg):
            fts_from_arrays(**kw)


def _write(g: nx.DiGraph, path: Path, **kw) -> Path:
    data = nx.node_link_data(g, edges="links")
    data.update(kw)
    path.write_text(json.dumps(data, default=lambda x: sorted(x) if isinstance(x, frozenset) else list(x)))
    return path


@pytest.mark.parametrize("seed", range(6))
def test_compiled_fts_from_json_equals_compile_fts_of_fts_from_json(tmp_path, seed):
    g = random_graph(seed, ids="tuple" if seed % 2 else "str")
    f = _write(g, tmp_path / "g.json")
    assert_same_fts(compile_fts(fts_from_json(f)), compiled_fts_from_json(f))
    other = list(g.nodes)[-1]
    assert_same_fts(compile_fts(fts_from_json(f), initial=other), compiled_fts_from_json(f, initial=other))
    # repeated links update the edge, undirected data gets both directions: as networkx reads them
    data = json.loads(f.read_text())
    if data["links"]:
        data["links"].append(dict(data["links"][0], weight=9.5))
    data["directed"] = bool(seed % 3)
    f.write_text(json.dumps(data))
    assert_same_fts(compile_fts(fts_from_json(f)), compiled_fts_from_json(f))


def test_compiled_fts_from_json_errors_match_the_graph_reader(tmp_path):
    g = random_graph(3)
    bad = tmp_path / "bad.json"
    for text, err in [("{", ScenarioError), ('{"nodes": []}', ScenarioError), ("[1]", ScenarioError)]:
        bad.write_text(text)
        for reader in (fts_from_json, compiled_fts_from_json):
            with pytest.raises(err):
                reader(bad)
    with pytest.raises(ScenarioError, match="cannot read"):
        compiled_fts_from_json(tmp_path / "missing.json")
    data = nx.node_link_data(g, edges="links")
    data["links"][0].pop("weight")
    bad.write_text(json.dumps(data, default=sorted))
    with pytest.raises(ParameterError, match="has no 'weight'"):
        compiled_fts_from_json(bad)
    with pytest.raises(ParameterError, match="has no 'weight'"):
        compile_fts(fts_from_json(bad))
    with pytest.raises(ScenarioError, match="multigraph"):
        compiled_fts_from_json(_write(g, tmp_path / "m.json", multigraph=True))


# ---- the plans are the same ----------------------------------------------------------------------------
SINGLE_ROBOT = [n for n in builtin_names()]


@pytest.mark.parametrize("name", SINGLE_ROBOT)
def test_csr_and_networkx_plans_are_identical_on_every_builtin_scenario(name):
    g, initial, task = scenario_problem(name)
    c, initial_c, task_c = scenario_problem(name, compiled=True)
    assert initial_c == initial
    assert_same_fts(compile_fts(g, initial=initial), c)
    p, relaxed = plan_or_relax(g, initial, task)
    q, relaxed_c = plan_or_relax(c, initial, task_c)
    assert relaxed == relaxed_c
    assert_same_plan(p, q)


FORMULAS = ["GF a & GF b", "F(a & F b) & G !c", "FG a", "G(a -> X b)", "a U b", "G F (a & !b) & F c"]


@pytest.mark.parametrize("method", ["full", "on-the-fly"])
@pytest.mark.parametrize("seed", range(10))
def test_csr_and_networkx_plans_are_identical_on_random_graphs(seed, method):
    g = random_graph(100 + seed, n_max=7)
    src, dst, w, nodes, labels = arrays_of(g)
    c = fts_from_arrays(src, dst, w, nodes=nodes, labels=labels, initial=g.graph["initial"])
    for formula in FORMULAS:
        _same_outcome(lambda fts: plan(fts, formula, gamma=2.0, method=method), g, c)
        _same_outcome(lambda fts: plan(fts, formula, alpha=3.0, method=method), g, c)
    _same_outcome(lambda fts: plan(fts, hard="G !c", soft="GF a & GF b", alpha=2.0, method=method), g, c)


def _same_outcome(run, g, c):
    """The same plan from both FTSs, or the same error (an infeasible task, say) from both."""
    try:
        p = run(g)
    except Exception as exc:
        with pytest.raises(type(exc)):
            run(c)
        return
    assert_same_plan(p, run(c))


# ---- the product build and the candidate scan ---------------------------------------------------------
@pytest.mark.parametrize("seed", range(10))
def test_node_major_full_build_equals_the_generic_fill(seed, monkeypatch):
    g = random_graph(200 + seed, n_max=12)
    c = compile_fts(g)
    for formula in FORMULAS[:4]:
        b = translate(formula)
        for alpha in (None, 1.5):
            fast = build_product(c, b, alpha=alpha)
            monkeypatch.setattr(product_mod, "_GENERIC_FILL", True)
            slow = build_product(c, b, alpha=alpha)
            monkeypatch.setattr(product_mod, "_GENERIC_FILL", False)
            for f in ("indptr", "indices", "weights", "dist_part", "initial", "accepting"):
                x, y = np.asarray(getattr(fast, f)), np.asarray(getattr(slow, f))
                assert x.dtype == y.dtype and np.array_equal(x, y), (formula, alpha, f)


def _medium(seed: int) -> nx.DiGraph:
    rng = random.Random(seed)
    g = nx.DiGraph()
    for v in range(20):
        g.add_node(v, label=frozenset(p for p in "ab" if rng.random() < 0.3))
    for v in range(20):
        if rng.random() < 0.5:
            g.add_edge(v, v, weight=round(rng.random() * 2, 2))
        for _ in range(2):
            g.add_edge(v, rng.randrange(20), weight=0.0 if rng.random() < 0.2 else round(rng.random() * 3, 2))
    return g


@pytest.mark.parametrize("seed", range(10))
def test_scc_free_candidate_scan_matches_brute_force(seed, monkeypatch):
    """The big-product scan (bounded Dijkstras from self-looped candidates, SCCs only when needed),
    forced on small products, against eq. 2.10 by brute force and against the SCC scan."""
    g = _medium(seed)
    for formula in ("GF a & GF b", "F G a", "GF a", "F a & G F b"):
        b = translate(formula)
        ref = run_optimum(g, b, [0], 2.0)
        p = build_product(g, b, initial=0)
        if ref is None:
            continue
        scc = optimal_lasso(p, gamma=2.0)
        monkeypatch.setattr(search_mod, "LAZY_SCC_STATES", 0)
        lazy = optimal_lasso(p, gamma=2.0)
        monkeypatch.setattr(search_mod, "LAZY_SCC_STATES", 1 << 22)
        assert lazy.stats.get("lazy_scc") and not scc.stats.get("lazy_scc")
        assert lazy.cost == pytest.approx(ref, abs=1e-9) and scc.cost == pytest.approx(ref, abs=1e-9), formula
        # the lasso is a real one: prefix from an initial state, a closed cycle of product edges
        assert lazy.prefix[0] in p.initial.tolist() and lazy.suffix[0] == lazy.suffix[-1] == lazy.prefix[-1]
        cost = lambda path: sum(float(np.min(p.weights[p.indptr[s]:p.indptr[s + 1]][  # noqa: E731
            p.indices[p.indptr[s]:p.indptr[s + 1]] == t])) for s, t in zip(path, path[1:]))
        assert cost(lazy.prefix) == pytest.approx(lazy.prefix_cost, abs=1e-9)
        assert cost(lazy.suffix) == pytest.approx(lazy.suffix_cost, abs=1e-9)


# ---- memory per product state ----------------------------------------------------------------------------
#: measured on the 1,007,512-state Table 2.1 product (n = 214, |Q| = 22): 49.8 B/state of arrays
#: (int64 indptr 8, int32 indices 4 x 3.4 edges, float64 weights 8 x 3.4, bool accepting 1)
ARRAY_BYTES_PER_STATE = 52
#: the build's traced peak (arrays plus chunk temporaries), measured 53.1 B/state
BUILD_PEAK_BYTES_PER_STATE = 64


def test_product_memory_per_state_is_bounded_on_a_million_state_product():
    from benchmarks.suites.scaling import TASK, grid_side, product_bytes, task_fts

    b = translate(TASK)
    n = grid_side(1e6, b.n_states)
    c = task_fts(n, 2014)
    tracemalloc.start()
    p = build_product(c, b)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    states = p.stats["states"]
    assert states >= 10**6 and p.indices.dtype == np.int32
    assert product_bytes(p) / states <= ARRAY_BYTES_PER_STATE
    assert peak / states <= BUILD_PEAK_BYTES_PER_STATE


def test_planning_a_million_state_product_stays_within_an_rss_bound_per_state():
    """A fresh process plans the 10^6-state product; its RSS growth over the imports, per state."""
    code = (
        "import resource, json\n"
        "from benchmarks.suites.scaling import run_states\n"
        "from ltl_envs.logic.translate import translate\n"
        "import planners, scipy.sparse.csgraph\n"
        "base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024\n"
        "row = run_states(1e6, 2014)\n"
        "peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024\n"
        "print(json.dumps({'states': row['states'], 'grown': peak - base, 'cost': row['cost']}))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                         env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}, timeout=120)
    assert out.returncode == 0, out.stderr
    row = json.loads(out.stdout.strip().splitlines()[-1])
    assert row["states"] >= 10**6
    # measured 94.7 B/state (arrays 50, scipy's per-vertex Dijkstra state, build temporaries)
    assert row["grown"] / row["states"] <= 125, row


@pytest.mark.parametrize("seed", range(4))
def test_csr_and_networkx_pareto_sweeps_are_identical(seed):
    from planners.relaxed import pareto

    g = random_graph(300 + seed, n_max=6)
    src, dst, w, nodes, labels = arrays_of(g)
    c = fts_from_arrays(src, dst, w, nodes=nodes, labels=labels, initial=g.graph["initial"])
    for formula in ("GF a & GF b & G !c", "F(a & b & c)"):
        try:
            ps = pareto(g, formula, [0.25, 1.0, 4.0, 16.0], gamma=1.5)
        except Exception as exc:
            with pytest.raises(type(exc)):
                pareto(c, formula, [0.25, 1.0, 4.0, 16.0], gamma=1.5)
            continue
        qs = pareto(c, formula, [0.25, 1.0, 4.0, 16.0], gamma=1.5)
        assert len(ps) == len(qs)
        for p, q in zip(ps, qs):
            assert_same_plan(p, q)
            assert (p.cost_tau, p.dist_phi, p.alpha) == (q.cost_tau, q.dist_phi, q.alpha)
