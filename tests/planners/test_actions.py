"""Tests of planners/actions.py: action models and the motion-and-action composition (Sec. 3.4).

References used: sizes of composed FTSs counted by hand and by an independent enumeration of
all ``(region, internal, action)`` triples filtered by the edge rules of eq. 3.29; the
reference LTL evaluator on the plan's trace; each action's precondition re-checked on the
plan's states.
"""

from __future__ import annotations

import itertools
from collections import namedtuple

import networkx as nx
import pytest

from ltl_envs.errors import UnknownNameError, UnknownPropositionError
from ltl_envs.logic.evaluate import evaluate

from planners.actions import Action, ActionModel, Step, actions_of, compose

from .test_relaxed import lasso_word, make_fts, split


def pick_drop_model(**kw):
    return ActionModel((Action("pick_a", 2.0, ("ra", "!has_a"), {"has_a": True}),
                        Action("drop_a", 1.0, ("rb", "has_a"), {"has_a": False})), ("has_a",), **kw)


@pytest.fixture
def line():
    """ra -- m -- rb, self-loops everywhere; the robot starts at m."""
    g = make_fts({"ra": {"ra"}, "m": set(), "rb": {"rb"}}, [("ra", "m", 3), ("m", "rb", 3)], self_loops=0.5)
    g.graph["initial"] = ["m"]
    return g


def independent_compose(motion, model):
    """All triples (r, s, a) over every internal subset, edges by eq. 3.29, then reachability."""
    internal = model.internal_props
    subsets = [frozenset(c) for k in range(len(internal) + 1) for c in itertools.combinations(internal, k)]
    g = nx.DiGraph()
    for r in motion.nodes:
        lab = frozenset(motion.nodes[r]["label"])
        for s in subsets:
            for a in (None,) + model.names:
                u = (r, s, a)
                for r2 in motion.successors(r):
                    g.add_edge(u, (r2, s, None), weight=motion.edges[r, r2]["weight"])
                for act in model.actions:
                    pos = {x for x in act.requires if not x.startswith("!")}
                    neg = {x[1:] for x in act.requires if x.startswith("!")}
                    here = lab | s
                    if pos <= here and not (neg & here):
                        s2 = frozenset((s - {k for k, v in act.effects.items() if not v})
                                       | {k for k, v in act.effects.items() if v})
                        g.add_edge(u, (r, s2, act.name), weight=act.cost)  # a repeat may be a self-loop
    init = motion.graph["initial"]
    starts = [(r, model.initial_internal, None) for r in ([init] if init in motion else init)]
    keep = set().union(*(nx.descendants(g, s) | {s} for s in starts))
    return g.subgraph(keep).copy()


def test_compose_sizes_by_hand(line):
    c = compose(line, pick_drop_model())
    # internal {} : (ra,{},N) (m,{},N) (rb,{},N) (rb,{},drop_a)
    # internal {has_a}: (ra,h,pick_a) (ra,h,N) (m,h,N) (rb,h,N)
    assert c.number_of_nodes() == 8
    assert c.graph["initial"] == [("m", frozenset(), None)]
    ref = independent_compose(line, pick_drop_model())
    assert set(c.nodes) == set(ref.nodes)
    assert {(u, v): d["weight"] for u, v, d in c.edges(data=True)} == \
        {(u, v): d["weight"] for u, v, d in ref.edges(data=True)}


@pytest.mark.parametrize("n_regions,p_edge", [(3, 0.5), (5, 0.3), (6, 0.6)], ids=["n3", "n5", "n6"])
def test_compose_matches_independent_enumeration(n_regions, p_edge):
    import random

    rng = random.Random(n_regions)
    props = ["ra", "rb", "door"]
    labels = {f"r{i}": {p for p in props if rng.random() < 0.4} for i in range(n_regions)}
    labels["r0"] |= {"ra"}
    nodes = list(labels)
    edges = [(nodes[i], nodes[rng.randrange(i)], rng.randint(1, 5)) for i in range(1, n_regions)]
    edges += [(u, v, 2) for u, v in itertools.combinations(nodes, 2) if rng.random() < p_edge]
    g = make_fts(labels, edges, self_loops=1.0 if n_regions != 5 else None)
    g.graph["initial"] = "r0"
    model = ActionModel((Action("pick_a", 2, ("ra", "!has_a"), {"has_a": True}),
                         Action("drop_a", 1, ("has_a",), {"has_a": False}),
                         Action("open", 4, ("door", "!is_open"), {"is_open": True}),
                         Action("beep", 0.5, (), {})), ("has_a", "is_open"))
    c = compose(g, model)
    ref = independent_compose(g, model)
    assert set(c.nodes) == set(ref.nodes) and set(c.edges) == set(ref.edges)
    for n, d in c.nodes(data=True):
        r, s, a = n
        assert d["label"] == frozenset(g.nodes[r]["label"]) | s | ({a} if a else set())
    loops = [u for u, v in c.edges if u == v]
    by_name = {a.name: a for a in model.actions}
    for u in loops:  # a motion self-loop, or an enabled action repeated without effect
        r, s, a = u
        if a is None:
            assert g.has_edge(r, r) and c.edges[u, u]["kind"] == "move"
        else:
            act = by_name[a]
            assert act.enabled(frozenset(g.nodes[r]["label"]) | s) and act.apply(s) == s
            assert c.edges[u, u]["kind"] == "action" and c.edges[u, u]["weight"] == act.cost


@pytest.mark.parametrize("task,suffix_len", [("F G photo", 1), ("G F (photo & X photo)", 1)],
                         ids=["FG-photo", "GF-photo-twice"])
def test_repeating_an_action_is_a_run(line, task, suffix_len):
    """The env lets a robot take a photo at every step (each letter holds ``photo``), so the
    composed FTS has the repetition as a self-loop and these tasks are feasible, not relaxed."""
    from planners import plan

    model = ActionModel((Action("photo", 1.0, ("rb",), {}),), ())
    c = compose(line, model)
    shot = ("rb", frozenset(), "photo")
    assert c.has_edge(shot, shot) and c.edges[shot, shot]["kind"] == "action"
    p = plan(c, task, initial=[("m", frozenset(), None)])
    u, v = lasso_word(c, p)
    assert evaluate(task, u, v)
    assert p.suffix == [shot] * suffix_len and p.suffix_cost == 1.0
    assert [st.kind for st in actions_of(p)][-1] == "action"


def test_pick_then_drop_plan(line):
    from planners import plan

    c = compose(line, pick_drop_model())
    task = "F (pick_a & F drop_a)"
    p = plan(c, task, initial=[("m", frozenset(), None)])
    steps = actions_of(p)
    assert all(isinstance(s, Step) for s in steps)
    assert len(steps) == len(p.prefix) - 1 + len(p.suffix)
    assert [s.part for s in steps] == ["prefix"] * (len(p.prefix) - 1) + ["suffix"] * len(p.suffix)
    done = [s.action for s in steps if s.kind == "action"]
    assert "pick_a" in done and "drop_a" in done
    assert done.index("pick_a") < done.index("drop_a")
    # every action is enabled where it is performed: check on the plan's state sequence
    u_pre, v_cyc = split(p)
    seq = u_pre + v_cyc
    model = pick_drop_model()
    for u, v in zip(seq, seq[1:]):
        assert c.has_edge(u, v)
        if c.edges[u, v]["kind"] == "action":
            act = model[v[2]]
            assert act.enabled(set(line.nodes[u[0]]["label"]) | u[1]), f"{act.name} not enabled at {u}"
            assert v[1] == act.apply(u[1])
    u_, v_ = lasso_word(c, p)
    assert evaluate(task, u_, v_)
    # optimal: m->ra (3), pick (2), ra->m->rb (6), drop (1), one step to leave the drop state
    # (the automaton reads its label) (0.5); then the cheapest cycle, a self-loop (0.5)
    assert p.cost == pytest.approx(13.0)


def test_recurrent_delivery(line):
    from planners import plan

    c = compose(line, pick_drop_model())
    p = plan(c, "G F pick_a & G F drop_a", initial=[("m", frozenset(), None)])
    kinds = [s.action for s in actions_of(p) if s.part == "suffix" and s.kind == "action"]
    assert sorted(kinds) == ["drop_a", "pick_a"]


def test_from_specs_accepts_scenario_records():
    Spec = namedtuple("Spec", "name cost requires effects")
    m = ActionModel.from_specs([Spec("pick_a", 1, ("ra", "!has_a"), {"has_a": True}),
                                {"name": "drop_a", "cost": 2, "requires": "rb && has_a",
                                 "effects": {"has_a": False}}], ("has_a",), {"has_a"})
    assert m.names == ("pick_a", "drop_a")
    assert m["drop_a"].requires == ("rb", "has_a")
    assert m.initial_internal == frozenset({"has_a"})
    from ltl_envs.scenarios import schema

    spec = schema.ActionSpec("pick_a", 1.0, ("ra", "!has_a"), {"has_a": True})
    assert ActionModel.from_specs([spec], ("has_a",))["pick_a"] == Action("pick_a", 1.0, ("ra", "!has_a"),
                                                                          {"has_a": True})


@pytest.mark.parametrize("make,err,msg", [
    (lambda: Action("pick", -1.0), ValueError, "non-negative"),
    (lambda: Action("pick", 1.0, ("a b c",)), ValueError, "malformed"),
    (lambda: ActionModel((Action("p", 1, (), {"has_x": True}),), ("has_a",)), UnknownPropositionError, "has_x"),
    (lambda: ActionModel((Action("p", 1), Action("p", 2)), ()), ValueError, "unique"),
    (lambda: ActionModel((Action("p", 1),), ("has_a",), frozenset({"zz"})), UnknownPropositionError, "zz"),
], ids=["neg_cost", "bad_literal", "unknown_effect", "dup_name", "bad_initial"])
def test_model_errors(make, err, msg):
    with pytest.raises(err, match=msg):
        make()


def test_compose_unknown_precondition_prop(line):
    m = ActionModel((Action("pick_a", 1, ("rA",), {}),), ())
    with pytest.raises(UnknownPropositionError, match="did you mean 'ra'"):
        compose(line, m)
    lax = compose(line, m, strict=False)  # 'rA' labels no region: the action is never enabled
    assert not any(d["kind"] == "action" for _, _, d in lax.edges(data=True))
    n = ActionModel((Action("pick_a", 1, ("!rA",), {}),), ())
    c = compose(line, n, strict=False)  # '!rA' holds everywhere: one action edge out of every node
    assert sum(d["kind"] == "action" for _, _, d in c.edges(data=True)) == c.number_of_nodes() \
        == 2 * line.number_of_nodes()  # (r, {}, None) and (r, {}, "pick_a") per region


def test_unknown_action_name_is_an_unknown_name_error():
    m = pick_drop_model()
    with pytest.raises(UnknownNameError, match="no action 'pick_c'.*did you mean 'pick_a'"):
        m["pick_c"]
    with pytest.raises(KeyError):  # still a KeyError for generic handlers
        m["pick_c"]


def test_compose_without_initial_builds_from_every_region(line):
    del line.graph["initial"]
    c = compose(line, pick_drop_model())
    assert "initial" not in c.graph
    assert {(r, frozenset(), None) for r in line.nodes} <= set(c.nodes)
    with pytest.raises(ValueError, match="initial"):
        from planners import plan

        plan(c, "F pick_a")


def test_actions_of_rejects_plain_fts_plan():
    P = namedtuple("P", "prefix suffix")
    with pytest.raises(ValueError, match="composed FTS"):
        actions_of(P(["a", "b"], ["b"]))
    with pytest.raises(ValueError, match="non-empty"):
        actions_of(P([], [("r", frozenset(), None)]))


def test_pickdrop_scenario_plan():
    """The built-in PickDrop scenario (Sec. 3.4): both products delivered, photos forever."""
    from planners import plan

    from ltl_envs.scenarios import loader

    s = loader.load_scenario("PickDrop")
    g = s.workspace.region_graph(s.robot.radius)
    model = ActionModel.from_specs(s.actions, s.internal_props, s.initial_internal)
    c = compose(g, model)
    p = plan(c, s.task.formula, initial=("r3", frozenset(), None))
    u, v = lasso_word(c, p)
    assert evaluate(s.task.formula, u, v)
    done = [x.action for x in actions_of(p)]
    assert done.index("pick_a") < done.index("drop_a") and done.index("pick_b") < done.index("drop_b")
    assert "photo" in [x.action for x in actions_of(p) if x.part == "suffix"]
    seq = list(p.prefix) + list(p.suffix)
    for x, y in zip(seq, seq[1:]):
        if c.edges[x, y]["kind"] == "action":  # the precondition holds where the action is done
            assert model[y[2]].enabled(set(g.nodes[x[0]]["label"]) | x[1])
