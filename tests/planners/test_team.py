"""Tests of planners/team/ (deps, compose, product, cluster, planning): dependency clusters, the team planner (thesis Ch. 4.1).

References: a hand-worked dependency graph (Fig. 4.1 shape); brute force over the joint FTS and
the members' automaton runs (``tests/planners/brute_force.py``: no product or search code); the
reference LTL evaluator on the joint trace L_Θ (Lemma 4.1, hard parts, feasible teams).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import networkx as nx
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ltl_envs.errors import InfeasibleTaskError, LtlEnvsError, ParameterError, UnknownNameError
from ltl_envs.logic import evaluate

from planners.plans import to_buchi
from planners.team import dependency_clusters, dependency_graph, pareto, plan_team

from .brute_force import team_generalized_optimum, team_run_optimum

SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow])


@dataclass
class Spec:  # an ltl_envs.scenarios.TaskSpec look-alike
    formula: str | None = None
    hard: str | None = None
    soft: str | None = None


# ---- helpers ------------------------------------------------------------------------------------------
def line_fts(labels, *, move=1.0, stay=1.0):
    """Regions 0..n-1 on a line, moves both ways, a self-loop everywhere; ``labels[i]`` a set."""
    g = nx.DiGraph()
    for i, lab in enumerate(labels):
        g.add_node(i, label=set(lab))
        g.add_edge(i, i, weight=stay)
    for i in range(len(labels) - 1):
        g.add_edge(i, i + 1, weight=move)
        g.add_edge(i + 1, i, weight=move)
    return g


def node_label(g, v):
    return set(g.nodes[v].get("label") or ())


def joint_words(ftss, tp, k):
    """The lasso word L_Θ of cluster ``k``'s joint run: (prefix labels, suffix labels)."""
    pre, suf = tp.joint[k]
    lab = lambda step: set().union(*(node_label(ftss[a], v) for a, v in step.items()))  # noqa: E731
    return [lab(s) for s in pre], [lab(s) for s in suf]


def team_words(ftss, tp):
    """The whole team's lasso word (clusters' runs repeated to a common length)."""
    pres, sufs = {}, {}
    for a, p in tp.agents.items():
        pres[a], sufs[a] = p.prefix, p.suffix
    n_pre = max(len(x) for x in pres.values())
    lcm = 1
    for x in sufs.values():
        lcm = lcm * len(x) // math.gcd(lcm, len(x))

    def at(a, t):
        pre, suf = pres[a], sufs[a]
        return pre[t] if t < len(pre) else suf[(t - len(pre)) % len(suf)]

    word = [set().union(*(node_label(ftss[a], at(a, t)) for a in pres)) for t in range(n_pre + lcm)]
    return word[:n_pre], word[n_pre:]


def motion_cost(g, prefix, suffix, gamma):
    """Σ W along prefix + γ·(W along the suffix cycle), from the FTS graph itself."""
    w = lambda u, v: float(g.edges[u, v]["weight"])  # noqa: E731
    pc = sum(w(u, v) for u, v in zip(prefix, prefix[1:]))
    cyc = [prefix[-1]] + list(suffix)
    return pc + gamma * sum(w(u, v) for u, v in zip(cyc, cyc[1:]))


def check_plan_contract(ftss, tasks, tp, gamma):
    """Projections of the joint runs, own motion costs, A′ accepts the run, Lemma 4.1."""
    for k, cluster in enumerate(tp.clusters):
        pre, suf = tp.joint[k]
        assert len(suf) >= 1
        for a in cluster:
            p = tp.agents[a]
            assert p.cluster == k
            assert p.prefix == [s[a] for s in pre] and p.suffix == [s[a] for s in suf]
            assert p.suffix[-1] == p.prefix[-1]
            assert p.cost_tau == pytest.approx(motion_cost(ftss[a], p.prefix, p.suffix, gamma))
        u, v = joint_words(ftss, tp, k)
        for a in cluster:
            p, t = tp.agents[a], tasks[a]
            if p.relaxed_buchi is not None:
                assert p.relaxed_buchi.accepts(u, v)
            formula = t if isinstance(t, str) else t.formula
            if formula is not None and p.dist_phi == 0:  # Lemma 4.1
                assert evaluate(formula, u, v), (a, formula, u, v)
            if not isinstance(t, str) and t.hard:  # hard parts are never relaxed
                assert evaluate(t.hard, u, v), (a, t.hard, u, v)
            if not isinstance(t, str) and t.soft and p.dist_phi == 0:
                assert evaluate(t.soft, u, v)


# ---- Def. 4.1-4.3: the dependency graph and clusters ----------------------------------------------
def test_clusters_of_a_fig_4_1_shaped_team():
    # 9 agents, 4 clusters: {1,2,3} (1->2, 3->2), {4,5,6} (4<->5, 6->5, 6->4), {7,8} (8->7), {9}
    aps = {f"r{i}": {f"r{i}.a", f"r{i}.b"} for i in range(1, 10)}
    tasks = {
        "r1": "[]<> r1.a && []<> r2.a", "r2": "<>[] r2.b", "r3": "[](r2.b -> r3.a) && []<> r3.b",
        "r4": "<>(r4.a && r5.a)", "r5": "[]<>(r5.b && r4.b)", "r6": "[]!(r6.a && r5.a) && <> r4.b",
        "r7": "[]<> r7.a", "r8": "[]<>(r8.a && X r7.b)", "r9": "[]<> r9.a && []<> r9.b",
    }
    g = dependency_graph(aps, tasks)
    assert set(g.edges) == {("r1", "r2"), ("r3", "r2"), ("r4", "r5"), ("r5", "r4"), ("r6", "r5"),
                            ("r6", "r4"), ("r8", "r7")}
    assert g.edges["r6", "r5"]["propositions"] == ["r5.a"]
    assert set(g.nodes) == set(aps)
    assert dependency_clusters(g) == [frozenset({"r1", "r2", "r3"}), frozenset({"r4", "r5", "r6"}),
                                      frozenset({"r7", "r8"}), frozenset({"r9"})]


def test_hard_soft_parts_and_unowned_propositions_in_dependencies():
    aps = {"a": {"a.x"}, "b": {"b.x"}, "c": {"c.x"}}
    tasks = {"a": Spec(hard="[] !(a.x && c.x)", soft="[]<> a.x"), "b": "[]<> b.x && <> nobody", "c": "<> c.x"}
    g = dependency_graph(aps, tasks)
    assert set(g.edges) == {("a", "c")}
    assert dependency_clusters(g) == [frozenset({"a", "c"}), frozenset({"b"})]


def test_shared_proposition_is_rejected_with_its_name():
    with pytest.raises(ParameterError, match="'p'.*'r1'.*'r2'"):
        dependency_graph({"r1": {"p", "r1.q"}, "r2": {"p"}}, {"r1": "<> p", "r2": "<> p"})
    with pytest.raises(ParameterError, match="'shared'"):
        plan_team({"r1": line_fts([{"shared"}, set()]), "r2": line_fts([set(), {"shared"}])},
                  {"r1": "<> shared", "r2": "<> shared"}, initial={"r1": 0, "r2": 0})


# ---- input validation -----------------------------------------------------------------------------
def _team():
    return ({"r1": line_fts([set(), {"r1.a"}]), "r2": line_fts([{"r2.b"}, set()])},
            {"r1": "[]<> r1.a && []<> r2.b", "r2": "[]<> r2.b"})


@pytest.mark.parametrize("kw, err, text", [
    ({"tasks": {"r3": "<> x"}}, UnknownNameError, "r3"),
    ({"initial": {"r1": 7, "r2": 0}}, UnknownNameError, "7"),
    ({"initial": {"r1": 0, "r9": 0}}, UnknownNameError, "r9"),
    ({"beta": {"zz": 1.0}}, UnknownNameError, "zz"),
    ({"alpha": -1.0}, ParameterError, "alpha"),
    ({"alpha": float("nan")}, ParameterError, "alpha"),
    ({"gamma": 0.0}, ParameterError, "gamma"),
    ({"beta": {"r1": -2.0}}, ParameterError, "beta"),
    ({"beta": {"r1": "high"}}, ParameterError, "beta"),
    ({"method": "lazy"}, ParameterError, "method"),
    ({"tasks": {"r1": 42, "r2": "<> r2.b"}}, ParameterError, "int"),
    ({"tasks": {"r1": "<> r1.a"}}, ParameterError, "no task"),
])
def test_bad_input_raises_family_errors(kw, err, text):
    ftss, tasks = _team()
    args = {"initial": {"r1": 0, "r2": 0}}
    args.update(kw)
    tasks = args.pop("tasks", tasks)
    with pytest.raises(err, match=text) as info:
        plan_team(ftss, tasks, **args)
    assert isinstance(info.value, LtlEnvsError)


def test_missing_initial_and_bad_fts():
    ftss, tasks = _team()
    with pytest.raises(ParameterError, match="initial"):
        plan_team(ftss, tasks)
    ftss["r1"].graph["initial"] = 0
    ftss["r2"].graph["initial"] = 1
    assert plan_team(ftss, tasks).agents["r2"].prefix[0] == 1
    with pytest.raises(ParameterError, match="r2"):
        plan_team({"r1": ftss["r1"], "r2": nx.Graph()}, tasks, initial={"r1": 0, "r2": 0})


def test_hard_parts_that_cannot_hold_together_are_infeasible():
    # r1 must reach its goal, r2 must be at its goal whenever r1 is not at its start -- and r2 is
    # forbidden to reach it (hard): the hard parts together are unsatisfiable, never relaxed.
    ftss = {"r1": line_fts([set(), {"r1.g"}]), "r2": line_fts([set(), {"r2.g"}])}
    tasks = {"r1": Spec(hard="<> r1.g && [](r1.g -> r2.g)"), "r2": Spec(hard="[] !r2.g", soft="[]<> r2.g")}
    with pytest.raises(InfeasibleTaskError, match="hard"):
        plan_team(ftss, tasks, initial={"r1": 0, "r2": 0})
    with pytest.raises(InfeasibleTaskError):
        plan_team(ftss, {"r1": "<> r1.g && [] !r1.g", "r2": "<> r1.g"}, initial={"r1": 0, "r2": 0})


# ---- Example 4.1 ------------------------------------------------------------------------------------
PHI1 = "[]<>a1 && []<>a2 && [](!(a1 && b1))"
PHI2 = "<>[]b1"


def example_4_1():
    return {1: line_fts([{"a1"}, set(), {"a2"}]), 2: line_fts([set(), {"b1"}])}


def test_example_4_1_dependency_and_priorities():
    ftss = example_4_1()
    g = dependency_graph({1: {"a1", "a2"}, 2: {"b1"}}, {1: PHI1, 2: PHI2})
    assert list(g.edges(data="propositions")) == [(1, 2, ["b1"])]
    init = {1: 0, 2: 0}
    # the two tasks conflict (agent 2 parked at b1 forbids a1 for ever): no plan satisfies both
    tp = plan_team(ftss, {1: PHI1, 2: PHI2}, alpha=100.0, initial=init)
    assert tp.clusters == [frozenset({1, 2})]
    u, v = joint_words(ftss, tp, 0)
    assert not (evaluate(PHI1, u, v) and evaluate(PHI2, u, v))
    assert tp.agents[1].dist_phi + tp.agents[2].dist_phi > 0
    check_plan_contract(ftss, {1: PHI1, 2: PHI2}, tp, 1.0)
    # priorities decide who yields: the agent with beta = 0 gives way, the other is satisfied
    for yielding, other, phi in ((2, 1, PHI1), (1, 2, PHI2)):
        tp = plan_team(ftss, {1: PHI1, 2: PHI2}, alpha=100.0, beta={yielding: 0.0}, initial=init)
        u, v = joint_words(ftss, tp, 0)
        assert tp.agents[other].dist_phi == 0 and evaluate(phi, u, v)
        assert tp.agents[yielding].dist_phi > 0
    # without the conflict (agent 2's goal away from b1's constraint) both hold
    tasks = {1: PHI1, 2: "<>[] !b1"}
    tp = plan_team(ftss, tasks, alpha=100.0, initial=init)
    u, v = joint_words(ftss, tp, 0)
    assert evaluate(PHI1, u, v) and evaluate(tasks[2], u, v)
    assert tp.agents[1].dist_phi == tp.agents[2].dist_phi == 0


def test_pareto_sweep_keeps_distinct_candidates():
    ftss = example_4_1()
    rows = pareto(ftss, {1: PHI1, 2: PHI2}, alphas=[100.0, 0.01, 1.0], betas=[None, {2: 0.0}, {1: 0.0}],
                  initial={1: 0, 2: 0})
    keys = [tuple((a, tuple(p.prefix), tuple(p.suffix)) for a, p in r.plan.agents.items()) for r in rows]
    assert len(set(keys)) == len(keys) >= 2
    assert [r.alpha for r in rows] == sorted(r.alpha for r in rows)
    for r in rows:
        assert r.dist_phi == {a: p.dist_phi for a, p in r.plan.agents.items()}
        assert r.cost_tau == {a: p.cost_tau for a, p in r.plan.agents.items()}
    with pytest.raises(ParameterError):
        pareto(ftss, {1: PHI1, 2: PHI2}, alphas=[], initial={1: 0, 2: 0})


def test_independent_agents_plan_alone():
    # no cross mentions: singleton clusters; r2's task is infeasible (its goal is unreachable)
    ftss = {"r1": line_fts([set(), {"r1.a"}]), "r2": line_fts([set(), set(), {"r2.o"}])}
    tasks = {"r1": "[]<> r1.a", "r2": Spec(hard="[] !r2.o", soft="<> r2.o")}
    tp = plan_team(ftss, tasks, alpha=5.0, initial={"r1": 0, "r2": 0})
    assert tp.clusters == [frozenset({"r1"}), frozenset({"r2"})]
    assert tp.agents["r1"].dist_phi == 0 and tp.agents["r1"].plan is not None
    assert tp.agents["r2"].dist_phi > 0 and "r2.o" not in set().union(
        *(node_label(ftss["r2"], v) for v in tp.agents["r2"].prefix + tp.agents["r2"].suffix))
    check_plan_contract(ftss, tasks, tp, 1.0)
    u, v = team_words(ftss, tp)
    assert evaluate(tasks["r1"], u, v) and evaluate(tasks["r2"].hard, u, v)


# ---- against brute force -----------------------------------------------------------------------------
TEMPLATES = ["[]<> {x}", "<>[] {x}", "<> {x}", "[]<> {x} && []<> {y}", "[] !({x} && {y})",
             "<> ({x} && {y})", "[]<> ({x} && {y})", "[] ({x} -> <> {y})", "<> {x} && [] !{y}"]


@st.composite
def teams(draw, n_agents, max_regions, hard_soft=False):
    names = [f"r{i}" for i in range(n_agents)]
    ftss = {}
    for a in names:
        n = draw(st.integers(2, max_regions))
        labels = [set(p for p in (f"{a}.p", f"{a}.q") if draw(st.booleans())) for _ in range(n)]
        for p in (f"{a}.p", f"{a}.q"):  # AP_i is what the labels carry: make both props owned
            labels[draw(st.integers(0, n - 1))].add(p)
        g = nx.DiGraph()
        for i, lab in enumerate(labels):
            g.add_node(i, label=lab)
            g.add_edge(i, i, weight=float(draw(st.integers(0, 2))))
        for i in range(n - 1):
            w = float(draw(st.integers(1, 3)))
            g.add_edge(i, i + 1, weight=w)
            g.add_edge(i + 1, i, weight=w)
        if n > 2 and draw(st.booleans()):
            g.add_edge(n - 1, 0, weight=float(draw(st.integers(1, 3))))
        ftss[a] = g
    props = {a: [f"{a}.p", f"{a}.q"] for a in names}
    tasks = {}
    for k, a in enumerate(names):
        other = names[k - 1] if k else names[1]  # agent 0 -> 1, agent k -> k-1: one cluster
        x = draw(st.sampled_from(props[a]))
        y = draw(st.sampled_from(props[other]))
        template = draw(st.sampled_from(TEMPLATES))
        if "{y}" not in template or draw(st.booleans()):  # every task mentions the other agent
            x, y = y, x
        text = template.format(x=x, y=y)
        if hard_soft and draw(st.booleans()):
            hard = f"[] !({draw(st.sampled_from(props[a]))} && {draw(st.sampled_from(props[other]))})"
            tasks[a] = Spec(hard=hard, soft=text)
        else:
            tasks[a] = text
    initial = {a: 0 for a in names}
    return ftss, tasks, initial


def _brute(ftss, tasks, initial, alpha, beta, gamma, exact=False):
    names = list(ftss)
    autos = [to_buchi(tasks[a]) for a in names]  # the planner's automata: plan costs depend on them
    args = dict(alpha=alpha, beta=[beta.get(a, 1.0) for a in names], gamma=gamma)
    run = team_run_optimum([ftss[a] for a in names], autos, [initial[a] for a in names], exact=exact, **args)
    return run, autos, args


@settings(max_examples=30, **SETTINGS)
@given(team=teams(2, 4), alpha=st.sampled_from([0.0, 0.5, 3.0, 20.0]),
       beta1=st.sampled_from([0.0, 1.0, 2.5]), gamma=st.sampled_from([0.5, 1.0, 2.0]),
       method=st.sampled_from(["full", "on-the-fly"]))
def test_two_agent_balanced_run_matches_brute_force(team, alpha, beta1, gamma, method):
    ftss, tasks, initial = team
    beta = {"r1": beta1}
    tp = plan_team(ftss, tasks, alpha=alpha, beta=beta, gamma=gamma, initial=initial, method=method)
    assert tp.clusters == [frozenset(ftss)]
    best, autos, args = _brute(ftss, tasks, initial, alpha, beta, gamma)
    cost = tp.stats["clusters"][0]["cost"]
    assert cost == pytest.approx(best)
    assert tp.cost == pytest.approx(best)
    lower = team_generalized_optimum([ftss[a] for a in ftss], autos, [initial[a] for a in ftss], **args)
    assert lower <= cost + 1e-9
    check_plan_contract(ftss, tasks, tp, gamma)


@settings(max_examples=10, **SETTINGS)
@given(team=teams(3, 3), alpha=st.sampled_from([0.5, 5.0]), gamma=st.sampled_from([1.0, 2.0]))
def test_three_agent_balanced_run_matches_brute_force(team, alpha, gamma):
    ftss, tasks, initial = team
    tp = plan_team(ftss, tasks, alpha=alpha, gamma=gamma, initial=initial, method="on-the-fly")
    assert tp.clusters == [frozenset(ftss)]
    best, _, _ = _brute(ftss, tasks, initial, alpha, {}, gamma)
    assert tp.stats["clusters"][0]["cost"] == pytest.approx(best)
    check_plan_contract(ftss, tasks, tp, gamma)


@settings(max_examples=25, **SETTINGS)
@given(team=teams(2, 4))
def test_large_alpha_feasible_team_satisfies_every_task(team):
    ftss, tasks, initial = team
    feasible, _, _ = _brute(ftss, tasks, initial, 0.0, {}, 1.0, exact=True)
    tp = plan_team(ftss, tasks, alpha=1000.0, initial=initial)
    u, v = joint_words(ftss, tp, 0)
    if feasible is None:  # mutually infeasible: someone violates
        assert sum(p.dist_phi for p in tp.agents.values()) > 0
        assert not all(evaluate(tasks[a], u, v) for a in ftss)
    else:
        for a in ftss:
            assert tp.agents[a].dist_phi == 0
            assert evaluate(tasks[a], u, v), (a, tasks[a], u, v)
    check_plan_contract(ftss, tasks, tp, 1.0)


@settings(max_examples=25, **SETTINGS)
@given(team=teams(2, 4, hard_soft=True), alpha=st.sampled_from([0.0, 1.0, 50.0]),
       method=st.sampled_from(["full", "on-the-fly"]))
def test_hard_parts_are_never_relaxed(team, alpha, method):
    _check_hard_parts(team, alpha, method)


@settings(max_examples=8, **SETTINGS)
@given(team=teams(3, 3, hard_soft=True), alpha=st.sampled_from([0.0, 5.0]))
def test_hard_parts_are_never_relaxed_three_agents(team, alpha):
    _check_hard_parts(team, alpha, "on-the-fly")


def _check_hard_parts(team, alpha, method):
    ftss, tasks, initial = team
    try:
        tp = plan_team(ftss, tasks, alpha=alpha, initial=initial, method=method)
    except InfeasibleTaskError:
        # then no joint lasso meets every hard part: check by brute force on the hard parts alone
        hard = {a: (t.hard if isinstance(t, Spec) else "true") for a, t in tasks.items()}
        assert _brute(ftss, hard, initial, 0.0, {}, 1.0, exact=True)[0] is None
        return
    check_plan_contract(ftss, tasks, tp, 1.0)
    u, v = joint_words(ftss, tp, 0)
    for a, t in tasks.items():
        if isinstance(t, Spec):
            assert evaluate(t.hard, u, v)


def test_full_and_on_the_fly_agree_and_report_sizes():
    ftss = {"r1": line_fts([set(), {"r1.a"}, set(), {"r1.b"}]), "r2": line_fts([{"r2.a"}, set(), set()]),
            "r3": line_fts([set(), {"r3.a"}])}
    tasks = {"r1": "[]<> r1.a && []<> (r1.b && r2.a)", "r2": "[]<> r2.a", "r3": "<>[] r3.a"}
    init = {"r1": 0, "r2": 2, "r3": 0}
    full = plan_team(ftss, tasks, initial=init, method="full")
    otf = plan_team(ftss, tasks, initial=init, method="on-the-fly")
    assert full.clusters == [frozenset({"r1", "r2"}), frozenset({"r3"})]
    assert full.cost == pytest.approx(otf.cost)
    s_full, s_otf = full.stats["clusters"][0], otf.stats["clusters"][0]
    assert s_full["joint_states"] == 12 and s_otf["joint_states"] <= 12
    assert s_otf["product_states"] <= s_full["product_states"]
    for tp in (full, otf):
        check_plan_contract(ftss, tasks, tp, 1.0)
        u, v = joint_words(ftss, tp, 0)
        assert evaluate(tasks["r1"], u, v) and evaluate(tasks["r2"], u, v)


# ---- eq. 4.3: the composed FTS against networkx's tensor product --------------------------------------
@settings(max_examples=20, **SETTINGS)
@given(team=teams(2, 4), method=st.sampled_from(["full", "on-the-fly"]))
def test_composed_fts_is_the_tensor_product_of_eq_4_3(team, method):
    from planners.team.compose import compose_fts
    from planners.fts import compile_fts

    ftss, _, initial = team
    (a, g), (b, h) = ftss.items()
    j = compose_fts([compile_fts(g, initial=[initial[a]]), compile_fts(h, initial=[initial[b]])], method=method)
    ref = nx.tensor_product(g, h)  # joint moves: both members move (or stay) along their own edges
    if method == "on-the-fly":
        start = (initial[a], initial[b])
        ref = ref.subgraph({start} | nx.descendants(ref, start))
    assert {j.nodes[k] for k in range(j.n_nodes)} == set(ref.nodes)
    got = {}
    for k in range(j.n_nodes):
        for e in range(int(j.indptr[k]), int(j.indptr[k + 1])):
            got[(j.nodes[k], j.nodes[int(j.indices[e])])] = float(j.weights[e])
    want = {(u, v): float(g.edges[u[0], v[0]]["weight"]) + float(h.edges[u[1], v[1]]["weight"])
            for u, v in ref.edges}
    assert got == want
    for k in range(j.n_nodes):  # L_Θ is the union of the members' labels
        u = j.nodes[k]
        assert j.labels[k] == node_label(g, u[0]) | node_label(h, u[1])
    assert j.nodes[int(j.initial[0])] == (initial[a], initial[b])
