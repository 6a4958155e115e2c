"""Tests of planners/relaxed.py: the relaxed product, least-violating plans, A′ and the α sweep.

References used: an independent relaxed product built with networkx from ``Buchi.distance``
(Def. 3.1, eq. 3.4) and solved with networkx Dijkstra; the exact planner for feasible tasks
(Thm. 3.1); ``Buchi.accepts`` for A′ (Alg. 8).
"""

from __future__ import annotations

import math
import random

import networkx as nx
import pytest

from ltl_envs.errors import InfeasibleTaskError
from ltl_envs.logic.buchi import Buchi
from ltl_envs.logic.guards import TRUE_GUARD, simplify_guard
from ltl_envs.logic.translate import translate

from planners.fts import compile_fts
from planners.relaxed import pareto, plan_relaxed, relax_buchi, relaxed_product

# ---- hand-built automata (independent of the translator) ------------------------------------------


def guard(ap, text):
    """A guard from ``"true"`` or a DNF like ``"a & !b | c"`` over ``ap``."""
    if text.strip() == "true":
        return TRUE_GUARD
    cubes = []
    for conj in text.split("|"):
        pos = neg = 0
        for lit in conj.split("&"):
            lit = lit.strip()
            if lit.startswith("!"):
                neg |= 1 << ap.index(lit[1:])
            else:
                pos |= 1 << ap.index(lit)
        cubes.append((pos, neg))
    return simplify_guard(cubes)


def buchi(ap, n, edges, initial, accepting, formula):
    rows = [[] for _ in range(n)]
    for q, t, g in edges:
        rows[q].append((t, guard(ap, g)))
    return Buchi(ap, rows, initial, accepting, formula=formula)


AUTOMATA = {
    "F c": lambda: buchi(("c",), 2, [(0, 0, "!c"), (0, 1, "c"), (1, 1, "true")], [0], [1], "F c"),
    "GF a": lambda: buchi(("a",), 2, [(0, 0, "!a"), (0, 1, "a"), (1, 0, "!a"), (1, 1, "a")],
                          [0], [1], "G F a"),
    "GF a & G !b": lambda: buchi(("a", "b"), 2, [(0, 0, "!a & !b"), (0, 1, "a & !b"), (1, 0, "!a & !b"),
                                                 (1, 1, "a & !b")], [0], [1], "G F a & G !b"),
    "GF a & GF b": lambda: buchi(("a", "b"), 3, [(0, 0, "!a"), (0, 1, "a"), (1, 1, "!b"), (1, 2, "b"),
                                                 (2, 0, "!a"), (2, 1, "a")], [0], [2], "G F a & G F b"),
    "F(a & F b)": lambda: buchi(("a", "b"), 3, [(0, 0, "!a"), (0, 1, "a & !b"), (0, 2, "a & b"),
                                                (1, 1, "!b"), (1, 2, "b"), (2, 2, "true")], [0], [2],
                                "F (a & F b)"),
}




# ---- FTS helpers --------------------------------------------------------------------------------------


def make_fts(labels, edges, *, self_loops=0.0):
    """DiGraph with ``labels[node]`` and undirected ``edges`` (u, v, w); self-loops of weight ``self_loops``."""
    g = nx.DiGraph()
    for n, lab in labels.items():
        g.add_node(n, label=frozenset(lab))
    for u, v, w in edges:
        g.add_edge(u, v, weight=float(w))
        g.add_edge(v, u, weight=float(w))
    if self_loops is not None:
        for n in labels:
            g.add_edge(n, n, weight=float(self_loops))
    return g


def random_fts(rng, n, props, p_edge=0.35):
    labels = {f"r{i}": {p for p in props if rng.random() < 0.3} for i in range(n)}
    nodes = list(labels)
    edges = []
    for i in range(1, n):  # a spanning tree keeps it connected
        edges.append((nodes[i], nodes[rng.randrange(i)], rng.randint(1, 9)))
    for i in range(n):
        for j in range(i + 1, n):
            if rng.random() < p_edge:
                edges.append((nodes[i], nodes[j], rng.randint(1, 9)))
    return make_fts(labels, edges, self_loops=rng.choice([0.0, 1.0, 2.5]))


def split(plan):
    """The lasso of a plan (conventions of planners.plan): the run is prefix · suffix^ω, the
    prefix ends at the accepting node and the suffix ends there again."""
    pre, suf = list(plan.prefix), list(plan.suffix)
    assert pre and suf, "a plan's prefix and suffix are never empty"
    assert suf[-1] == pre[-1], "the suffix closes the cycle at the prefix's last node"
    assert len(plan.prefix_run) == len(pre) and len(plan.suffix_run) == len(suf)
    assert [n for n, _ in plan.prefix_run] == pre and [n for n, _ in plan.suffix_run] == suf
    return pre, suf


def lasso_word(fts, plan):
    """The trace of a plan as a lasso word (u, v): the automaton reads the label of each state left."""
    u, v = split(plan)
    lab = lambda n: set(fts.nodes[n]["label"])  # noqa: E731
    return [lab(n) for n in u], [lab(n) for n in v]


def lasso_runs(plan):
    """Automaton states of the prefix and suffix positions."""
    return [q for _, q in plan.prefix_run], [q for _, q in plan.suffix_run]


def motion_and_dist(fts, b, plan):
    """(cost_τ, dist_φ) recomputed from the plan's states and runs (eq. 3.8-3.9)."""
    pre, suf = split(plan)
    qpre, qsuf = lasso_runs(plan)
    seq_n, seq_q = pre + suf, qpre + qsuf
    tau = phi = 0.0
    for t in range(len(seq_n) - 1):
        w = fts.edges[seq_n[t], seq_n[t + 1]]["weight"]
        d = b.distance(fts.nodes[seq_n[t]]["label"], seq_q[t], seq_q[t + 1])
        assert d is not None, f"plan uses a non-edge {seq_q[t]} -> {seq_q[t + 1]}"
        f = 1.0 if t < len(pre) - 1 else plan.gamma
        tau += f * w
        phi += f * d
    return tau, phi


def relaxed_graph(fts, b, alpha):
    """The relaxed product (Def. 3.1, eq. 3.4) built edge by edge with networkx."""
    g = nx.DiGraph()
    for u, v, d in fts.edges(data=True):
        lab = fts.nodes[u]["label"]
        for q, out in enumerate(b.edges):
            for q2, _ in out:
                g.add_edge((u, q), (v, q2), weight=d["weight"] + alpha * b.distance(lab, q, q2))
    return g


def best_lasso(g, sources, accepting, gamma):
    """Optimal lasso cost (eq. 2.10) by networkx Dijkstra: min over accepting s of d(s) + γ·cycle(s)."""
    src = [x for x in sources if x in g]
    if not src:
        return math.inf
    pre = nx.multi_source_dijkstra_path_length(g, src)
    rev = g.reverse(copy=False)
    best = math.inf
    for s, ds in pre.items():
        if not accepting(s):
            continue
        back = nx.single_source_dijkstra_path_length(rev, s)
        cyc = min((g.edges[s, t]["weight"] + back[t] for t in g.successors(s) if t in back), default=math.inf)
        best = min(best, ds + gamma * cyc)
    return best


def brute_force_lasso(g, sources, accepting, gamma):
    """Optimal lasso cost by enumeration: every simple cycle, every accepting state on it, every
    simple path to it (weights are >= 0, so an optimal lasso has a simple prefix and cycle)."""
    w = lambda x, y: g.edges[x, y]["weight"]  # noqa: E731
    src = [x for x in sources if x in g]
    best = math.inf
    prefix: dict = {}
    for cyc in nx.simple_cycles(g):
        c = sum(w(cyc[k], cyc[(k + 1) % len(cyc)]) for k in range(len(cyc)))
        for s in cyc:
            if not accepting(s):
                continue
            if s not in prefix:
                costs = [0.0 for x in src if x == s]
                costs += [sum(w(a, b) for a, b in zip(path, path[1:]))
                          for x in src if x != s for path in nx.all_simple_paths(g, x, s)]
                prefix[s] = min(costs, default=math.inf)
            best = min(best, prefix[s] + gamma * c)
    return best


def reference_relaxed(fts, init, b, alpha, gamma, *, brute=False):
    """Optimal relaxed lasso cost on a networkx-built relaxed product."""
    g = relaxed_graph(fts, b, alpha)
    solve = brute_force_lasso if brute else best_lasso
    return solve(g, [(i, q) for i in init for q in b.initial], lambda s: s[1] in b.accepting, gamma)


# ---- tests -------------------------------------------------------------------------------------------


@pytest.fixture
def detour_fts():
    """s -- b -- a is cheap (2+2); s -- x -- y -- a avoids b but costs 30; c is nowhere."""
    labels = {"s": set(), "b": {"b"}, "a": {"a"}, "x": set(), "y": set()}
    edges = [("s", "b", 2), ("b", "a", 2), ("s", "x", 10), ("x", "y", 10), ("y", "a", 10)]
    return make_fts(labels, edges, self_loops=1.0)


@pytest.fixture
def blocked_fts():
    """Every path to a passes b: s -- b -- a."""
    return make_fts({"s": set(), "b": {"b"}, "a": {"a"}}, [("s", "b", 1), ("b", "a", 1)], self_loops=1.0)


def test_relaxed_product_has_every_automaton_edge(blocked_fts):
    cfts = compile_fts(blocked_fts, initial=["s"])
    b = AUTOMATA["GF a & G !b"]()
    prod = relaxed_product(cfts, b, alpha=2.0)
    n_q = b.n_states
    seen = set()
    for s in range(len(prod.indptr) - 1):
        i, q = divmod(s, n_q)
        for k in range(prod.indptr[s], prod.indptr[s + 1]):
            j, q2 = divmod(int(prod.indices[k]), n_q)
            u, v = cfts.nodes[i], cfts.nodes[j]
            d = b.distance(blocked_fts.nodes[u]["label"], q, q2)
            assert d is not None and blocked_fts.has_edge(u, v)
            assert prod.dist_part[k] == d  # eq. 3.3 of the label of the state left
            assert prod.weights[k] == pytest.approx(blocked_fts.edges[u, v]["weight"] + 2.0 * d)  # eq. 3.4
            seen.add((u, v, q, q2))
    # Def. 3.1: every FTS edge pairs with every automaton edge (from the reachable states)
    assert seen == {(u, v, q, t) for u, v in blocked_fts.edges for q, out in enumerate(b.edges) for t, _ in out}


@pytest.mark.parametrize("task,init,expect_phi", [
    ("F c", "s", 1.0),            # no region has c: one flip once
    ("GF a & G !b", "s", 1.0),    # through b once in the prefix, the suffix loops at a
], ids=["F_c_nowhere", "GFa_Gnotb_blocked"])
def test_infeasible_task_gets_least_violating_plan(blocked_fts, task, init, expect_phi):
    b = AUTOMATA[task]()
    cfts = compile_fts(blocked_fts, initial=[init])
    p = plan_relaxed(cfts, b, alpha=100.0, gamma=1.0)
    u, v = lasso_word(blocked_fts, p)
    assert p.dist_phi == pytest.approx(expect_phi)
    assert not b.accepts(u, v), "the task is infeasible, so the trace cannot satisfy it"
    assert p.relaxed_buchi.accepts(u, v), "A′ (Alg. 8) must accept the plan's trace"
    assert p.cost == pytest.approx(p.cost_tau + p.alpha * p.dist_phi)
    tau, phi = motion_and_dist(blocked_fts, b, p)
    assert (tau, phi) == (pytest.approx(p.cost_tau), pytest.approx(p.dist_phi))


def test_gfa_gnotb_suffix_must_cross_b_when_a_is_behind_b():
    # no self-loops: every cycle crosses b.
    fts = make_fts({"s": set(), "b": {"b"}, "a": {"a"}}, [("s", "b", 1), ("b", "a", 1)], self_loops=None)
    b = AUTOMATA["GF a & G !b"]()
    p = plan_relaxed(compile_fts(fts, initial=["s"]), b, alpha=10.0, gamma=1.0)
    u, v = lasso_word(fts, p)
    # hand-worked: a's only neighbour is b, so every cycle reads b (one flip per round); the cycle
    # a -> b -> a also pays for b on the way there, the cycle s -> b -> s for a flipped in at s:
    # either way dist_phi = 2 (gamma = 1), and the brute force gives the cost
    assert p.dist_phi == pytest.approx(2.0)
    assert p.cost == pytest.approx(reference_relaxed(fts, ["s"], b, 10.0, 1.0))
    assert any("b" in x for x in v)
    assert p.relaxed_buchi.accepts(u, v) and not b.accepts(u, v)


def test_relax_buchi_widens_only_listed_edges():
    b = AUTOMATA["F c"]()
    r = relax_buchi(b, [(0, 1, {"zzz"})])  # props outside ap are ignored: the empty letter
    assert r.guard(0, 1) == TRUE_GUARD
    assert r.guard(0, 0) == b.guard(0, 0) and r.guard(1, 1) == b.guard(1, 1)
    assert r.initial == b.initial and r.accepting == b.accepting
    with pytest.raises(ValueError, match="not an edge"):
        relax_buchi(b, [(1, 0, set())])


@pytest.mark.parametrize("task", sorted(AUTOMATA), ids=lambda t: t.replace(" ", ""))
@pytest.mark.parametrize("seed", range(12))
def test_relaxed_optimum_matches_networkx_reference(task, seed):
    rng = random.Random(1000 * seed + len(task))
    b = AUTOMATA[task]()
    fts = random_fts(rng, rng.randint(3, 6), b.ap)
    init = [rng.choice(list(fts.nodes))]
    cfts = compile_fts(fts, initial=init)
    for alpha in (0.0, 0.7, 3.0, 50.0):
        gamma = rng.choice([0.5, 1.0, 2.0])
        p = plan_relaxed(cfts, b, alpha=alpha, gamma=gamma)
        assert p.cost == pytest.approx(reference_relaxed(fts, init, b, alpha, gamma))
        tau, phi = motion_and_dist(fts, b, p)
        assert p.cost_tau == pytest.approx(tau) and p.dist_phi == pytest.approx(phi)
        assert p.cost == pytest.approx(p.cost_tau + alpha * p.dist_phi)
        assert p.cost == pytest.approx(p.prefix_cost + gamma * p.suffix_cost)
        u, v = lasso_word(fts, p)
        assert p.relaxed_buchi.accepts(u, v)
        assert (p.dist_phi == 0) <= b.accepts(u, v)  # no violation => the trace satisfies the task


@pytest.mark.parametrize("task", sorted(AUTOMATA), ids=lambda t: t.replace(" ", ""))
@pytest.mark.parametrize("seed", range(4))
def test_relaxed_optimum_matches_brute_force(task, seed):
    """Enumeration of all simple lassos of the relaxed product of a 3-node FTS."""
    rng = random.Random(500 + seed)
    b = AUTOMATA[task]()
    fts = random_fts(rng, 3, b.ap, p_edge=0.5)
    init = [rng.choice(sorted(fts.nodes))]
    cfts = compile_fts(fts, initial=init)
    for alpha, gamma in ((0.5, 1.0), (4.0, 0.5), (20.0, 2.0)):
        p = plan_relaxed(cfts, b, alpha=alpha, gamma=gamma)
        assert p.cost == pytest.approx(reference_relaxed(fts, init, b, alpha, gamma, brute=True))


@pytest.mark.parametrize("task", sorted(AUTOMATA), ids=lambda t: t.replace(" ", ""))
@pytest.mark.parametrize("seed", range(5))
def test_feasible_task_large_alpha_is_exact_optimum(task, seed):
    """Thm. 3.1: for α large enough the relaxed plan is the exact one, with dist_φ = 0."""
    from planners import plan as exact_plan

    rng = random.Random(77 + seed)
    b = AUTOMATA[task]()
    fts = random_fts(rng, rng.randint(3, 6), b.ap)
    init = [rng.choice(list(fts.nodes))]
    try:
        exact = exact_plan(fts, b, gamma=1.0, initial=init)
    except InfeasibleTaskError:
        p = plan_relaxed(compile_fts(fts, initial=init), b, alpha=1000.0, gamma=1.0)
        assert p.dist_phi >= 1  # infeasible on this FTS: the relaxation flips at least one proposition
        assert p.cost == pytest.approx(reference_relaxed(fts, init, b, 1000.0, 1.0))
        return
    p = plan_relaxed(compile_fts(fts, initial=init), b, alpha=1000.0, gamma=1.0)
    assert p.dist_phi == 0
    assert p.cost_tau == pytest.approx(exact.cost)
    u, v = lasso_word(fts, p)
    assert b.accepts(u, v)


def test_detour_pareto_sweep_is_monotone(detour_fts):
    b = AUTOMATA["GF a & G !b"]()
    alphas = [0.0, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 40.0, 100.0, 1000.0]
    plans = pareto(detour_fts, b, alphas, initial=["s"])
    assert len(plans) >= 2, "cheap-through-b and long-detour plans should both appear"
    keys = {(tuple(p.prefix), tuple(p.suffix)) for p in plans}
    assert len(keys) == len(plans)
    for x, y in zip(plans, plans[1:]):
        assert x.alpha < y.alpha
        assert y.cost_tau >= x.cost_tau - 1e-9
        assert y.dist_phi <= x.dist_phi + 1e-9
    assert plans[0].dist_phi > 0 and plans[-1].dist_phi == 0
    assert plans[-1].cost_tau == pytest.approx(30.0 + 1.0 + 1.0)  # detour, leave a (reads a), loop


@pytest.mark.parametrize("seed", range(4))
def test_pareto_monotone_random(seed):
    rng = random.Random(5 + seed)
    b = AUTOMATA["GF a & GF b"]()
    fts = random_fts(rng, 6, ("a", "b", "c"))
    init = [sorted(fts.nodes)[0]]
    plans = pareto(fts, b, [0.0, 0.3, 1.0, 3.0, 10.0, 100.0], initial=init)
    for x, y in zip(plans, plans[1:]):
        assert y.cost_tau >= x.cost_tau - 1e-9 and y.dist_phi <= x.dist_phi + 1e-9


def test_unsatisfiable_task_raises_clear_error(blocked_fts):
    """``G !a & F a`` accepts no word: no relaxation of the letters can help (deviation: raises)."""
    b = translate("G !a & F a")
    with pytest.raises(InfeasibleTaskError, match="unsatisfiable"):
        plan_relaxed(compile_fts(blocked_fts, initial=["s"]), b, alpha=10.0)


@pytest.mark.parametrize("alpha,gamma,msg", [(-1.0, 1.0, "alpha"), (math.inf, 1.0, "alpha"),
                                             (1.0, 0.0, "gamma")], ids=["neg_alpha", "inf_alpha", "zero_gamma"])
def test_bad_parameters(blocked_fts, alpha, gamma, msg):
    with pytest.raises(ValueError, match=msg):
        plan_relaxed(compile_fts(blocked_fts, initial=["s"]), AUTOMATA["F c"](), alpha=alpha, gamma=gamma)


@pytest.mark.parametrize("text", ["F c", "G F a & G !b", "G F a & G F b", "F (a & F b)", "a U b",
                                  "G (a -> X b) & G F a"], ids=str)
def test_translated_tasks_on_grid(text):
    """With the real translator: the relaxed plan always exists and its trace satisfies A′."""
    b = translate(text)
    rng = random.Random(hash(text) % 1000)
    fts = random_fts(rng, 7, ("a", "b"))
    cfts = compile_fts(fts, initial=[sorted(fts.nodes)[0]])
    p = plan_relaxed(cfts, b, alpha=25.0)
    u, v = lasso_word(fts, p)
    assert p.relaxed_buchi.accepts(u, v)
    from ltl_envs.logic.evaluate import evaluate

    assert (p.dist_phi == 0) <= evaluate(text, u, v)


FORMULAS = ["F c", "G F a & G !b", "G F a & G F b & G !c", "F (a & F (b & F c))", "a U b", "G (a -> X b)",
            "F G a", "G F a & F G b", "G (a -> F b) & G F a", "!a U (b & X c)", "G !a & F b", "X X c"]


@pytest.mark.parametrize("text", FORMULAS, ids=str)
@pytest.mark.parametrize("seed", range(2))
def test_relaxed_never_raises_for_satisfiable_tasks(text, seed):
    """Any satisfiable task has a relaxed plan on any FTS whose states all have a successor."""
    b = translate(text)
    assert not b.is_empty
    rng = random.Random(seed * 101 + len(text))
    fts = random_fts(rng, 6, ("a", "b", "c"))
    init = [sorted(fts.nodes)[rng.randrange(6)]]
    p = plan_relaxed(compile_fts(fts, initial=init), b, alpha=float(rng.choice([1, 10, 100])))
    assert p.cost == pytest.approx(reference_relaxed(fts, init, b, p.alpha, 1.0))
    u, v = lasso_word(fts, p)
    assert p.relaxed_buchi.accepts(u, v)


def test_plan_entry_point_dispatches_to_relaxed(detour_fts):
    from planners import plan

    p = plan(detour_fts, "G F a & G !b", initial="s", alpha=5.0)
    q = plan_relaxed(compile_fts(detour_fts, initial="s"), translate("G F a & G !b"), alpha=5.0)
    assert (p.prefix, p.suffix, p.cost, p.dist_phi) == (q.prefix, q.suffix, q.cost, q.dist_phi)
    assert p.alpha == 5.0 and p.stats["planner"] == "relaxed"
    assert p.stats["product_states"] == detour_fts.number_of_nodes() * translate("G F a & G !b").n_states


@pytest.mark.parametrize("seed", range(3))
def test_on_the_fly_relaxed_product_gives_same_optimum(seed):
    from planners.search import optimal_lasso

    rng = random.Random(seed)
    b = AUTOMATA["GF a & GF b"]()
    fts = random_fts(rng, 7, ("a", "b"))
    cfts = compile_fts(fts, initial=[sorted(fts.nodes)[0]])
    full = optimal_lasso(relaxed_product(cfts, b, alpha=3.0), gamma=1.0)
    lazy = optimal_lasso(relaxed_product(cfts, b, alpha=3.0, method="on-the-fly"), gamma=1.0)
    assert full.cost == pytest.approx(lazy.cost)


def test_grid_infeasible_task():
    """A 6x6 grid: the goal sits inside a ring of 'hazard' cells, so G !hazard & GF goal is infeasible."""
    from planners.fts import grid_fts, label_cells

    g = grid_fts(6, seed=3, weights="unit")
    ring = {(i, j): {"hazard"} for i in range(1, 4) for j in range(1, 4) if (i, j) != (2, 2)}
    label_cells(g, ring)
    label_cells(g, {(2, 2): {"goal"}})
    b = translate("G F goal & G !hazard")
    cfts = compile_fts(g, initial=(5, 5))
    # dist_φ counts the lasso once (eq. 3.9): pretending to see the goal once per cycle costs
    # γ·α, crossing the ring once in the prefix costs α; with γ = 5 the robot crosses
    p = plan_relaxed(cfts, b, alpha=100.0, gamma=5.0)
    u, v = lasso_word(g, p)
    assert p.dist_phi == 1.0
    assert sum("hazard" in x for x in u) == 1 and not any("hazard" in x for x in v)
    assert all("goal" in x for x in v)
    q = plan_relaxed(cfts, b, alpha=100.0, gamma=0.5)  # now the suffix violation is the cheaper one
    assert q.dist_phi == 0.5 and not any("hazard" in x for x in lasso_word(g, q)[0] + lasso_word(g, q)[1])
    assert p.relaxed_buchi.accepts(u, v) and not b.accepts(u, v)
