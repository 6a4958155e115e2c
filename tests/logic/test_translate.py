"""Tests of ltl_envs.logic.translate: languages against the reference semantics, ltlcross-style
cross-checks with the negation, and hand-checked small automata."""

from __future__ import annotations

import random
import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.logic.strategies import formulas, lassos

from ltl_envs.logic.evaluate import evaluate
from ltl_envs.logic.formula import Ap, Eventually, Not
from ltl_envs.logic.ops import intersect, is_empty
from ltl_envs.logic.parse import parse
from ltl_envs.logic.translate import translate

PROPS = ("a", "b", "c", "d")


@settings(max_examples=400, deadline=None, derandomize=True)
@given(formulas(PROPS, max_depth=4), st.lists(lassos(PROPS, 4, 4), min_size=10, max_size=10))
def test_language_matches_semantics(f, words):
    a = translate(f)
    for prefix, cycle in words:
        assert a.accepts(prefix, cycle) == evaluate(f, prefix, cycle), (str(f), prefix, cycle)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(formulas(PROPS, max_depth=4), st.lists(lassos(PROPS, 3, 3), min_size=5, max_size=5))
def test_ltlcross_against_negation(f, words):
    pos, neg = translate(f), translate(Not(f))
    assert is_empty(intersect(pos, neg)), str(f)
    for prefix, cycle in words:  # the union covers: exactly one of them accepts
        assert pos.accepts(prefix, cycle) != neg.accepts(prefix, cycle), (str(f), prefix, cycle)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(formulas(PROPS, max_depth=3), st.lists(lassos(PROPS, 3, 3), min_size=5, max_size=5))
def test_unsimplified_translation_has_the_same_language(f, words):
    a, b = translate(f), translate(f, simplify=False)
    for prefix, cycle in words:
        assert a.accepts(prefix, cycle) == b.accepts(prefix, cycle) == evaluate(f, prefix, cycle)


def test_seeded_long_lassos_on_nested_formulas():
    """Deeper formulas and longer words than the hypothesis tests, from a fixed seed."""
    rng = random.Random(2014)
    texts = ["G(a -> X(!b U c)) & G F d", "(a U (b U (c U d))) R F G a", "G(a -> F(b & X F c))",
             "!(G F a <-> F G b) | X X c", "((a W b) M c) xor F(d & X a)", "F(a & X(b & X(c & X d)))"]
    for text in texts:
        f = parse(text)
        a = translate(f)
        for _ in range(200):
            prefix = [{p for p in PROPS if rng.random() < 0.5} for _ in range(rng.randint(0, 6))]
            cycle = [{p for p in PROPS if rng.random() < 0.5} for _ in range(rng.randint(1, 6))]
            assert a.accepts(prefix, cycle) == evaluate(f, prefix, cycle), (text, prefix, cycle)


def test_large_alphabet_uses_symbolic_simulation():
    """Guards over more than 12 propositions take the guard-based simulation; same semantics."""
    obstacles = " || ".join(f"o{i}" for i in range(1, 12))
    text = f"G F r1 & G F r2 & G(r1 -> X(!r2 U r3)) & G !({obstacles})"
    f = parse(text)
    a = translate(f)
    assert len(a.ap) == 14 and a.n_states <= 6
    rng = random.Random(7)
    props = sorted(f.props)
    for _ in range(300):
        density = rng.choice((0.05, 0.3, 0.6))
        prefix = [{p for p in props if rng.random() < density} for _ in range(rng.randint(0, 4))]
        cycle = [{p for p in props if rng.random() < density} for _ in range(rng.randint(1, 4))]
        assert a.accepts(prefix, cycle) == evaluate(f, prefix, cycle), (prefix, cycle)


HAND = [  # text, states, accepting count, deterministic
    ("F goal", 2, 1, True),
    ("G a", 1, 1, True),
    ("a U b", 2, 1, True),
    ("G F a", 2, 1, True),
    ("F G a", 2, 1, False),
    ("true", 1, 1, True),
    ("false", 1, 0, True),
    ("G a & F !a", 1, 0, True),
    ("G(a -> F b)", 2, 1, True),
    ("X a", 3, 1, True),
]


@pytest.mark.parametrize("text,states,n_acc,det", HAND, ids=[h[0] for h in HAND])
def test_hand_checked_sizes(text, states, n_acc, det):
    a = translate(text)
    assert a.n_states == states
    assert len(a.accepting) == n_acc
    assert a.is_deterministic == det
    assert a.initial == frozenset({0})


def test_f_goal_in_detail():
    a = translate("F goal")
    assert a.ap == ("goal",)
    assert a.names == ("T0_init", "accept_all")
    assert a.edges == (((0, ((0, 1),)), (1, ((1, 0),))), ((1, ((0, 0),)),))
    assert a.universal == frozenset({1})
    assert a.live == frozenset({0, 1})
    assert a.formula == "F goal"


@pytest.mark.parametrize("text,universal_names", [
    ("F goal", {"accept_all"}),
    ("a U b", {"accept_all"}),
    ("G a", set()),
    ("true", {"accept_init"}),
    ("F a & F b", {"accept_all"}),
], ids=["F goal", "a U b", "G a", "true", "F a & F b"])
def test_universal_states(text, universal_names):
    a = translate(text)
    assert {a.names[q] for q in a.universal} == universal_names


@pytest.mark.parametrize("text", ["false", "G a & F !a", "a & !a", "G(a & X !a)"],
                         ids=["false", "G a & F !a", "a & !a", "G(a & X !a)"])
def test_empty_languages_have_no_live_state(text):
    a = translate(text)
    assert a.is_empty and not a.live


@pytest.mark.parametrize("text", ["G F a", "F G a", "a U b", "G(a -> X(!b U c))"],
                         ids=["G F a", "F G a", "a U b", "G(a -> X(!b U c))"])
def test_all_states_live_after_trimming(text):
    a = translate(text)
    assert a.live == frozenset(range(a.n_states))


def test_ap_keeps_propositions_removed_by_simplification():
    a = translate("(b U c) | (!b R !c)")  # a tautology once rewritten
    assert a.ap == ("b", "c")
    assert a.n_states == 1 and a.universal == frozenset({0})
    assert a.formula == "(b U c) | (!b R !c)"


def test_cached_per_input_and_formula_method():
    a = translate("G(a -> F b)")
    assert translate("G(a -> F b)") is a
    f = parse("G(a -> F b)")
    b = f.translate()
    assert (b.n_states, b.edges, b.accepting) == (a.n_states, a.edges, a.accepting)


def test_state_names_follow_ltl2ba():
    a = translate("<>(p1 && <>d1) && <>(p2 && <>d2) && [](p1 -> X(!p2 U d1)) && [](p2 -> X(!p1 U d2))")
    pattern = re.compile(r"(T0_init|accept_init|accept_all|accept_S\d+|T\d+_S\d+)$")
    assert all(pattern.match(n) for n in a.names)
    assert a.names[0] in ("T0_init", "accept_init")
    for q, name in enumerate(a.names):
        assert name.startswith("accept") == (q in a.accepting)


def test_guards_are_minimal():
    a = translate("G(a -> X(!b U c)) & G F d")
    from ltl_envs.logic.guards import simplify_guard

    for out in a.edges:
        for _, g in out:
            assert g == simplify_guard(g)


def test_syntax_error_propagates():
    from ltl_envs.errors import LtlSyntaxError

    with pytest.raises(LtlSyntaxError):
        translate("F (a &")


def test_eventually_constructor_input():
    a = translate(Eventually(Ap("x")))
    assert a.accepts([], [{"x"}]) and not a.accepts([], [set()])
