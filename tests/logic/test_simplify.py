"""Tests of ltl_envs.logic.simplify: each rewriting rule gives the expected formula and is
sound on random lasso words (checked with the reference semantics of :mod:`.evaluate`)."""

from __future__ import annotations

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.logic.strategies import formulas, lassos

from ltl_envs.logic.evaluate import evaluate
from ltl_envs.logic.parse import parse
from ltl_envs.logic.simplify import implies, is_eventual, is_universal, simplify

PROPS = ("a", "b", "c")

RULES = [  # (input, expected output as str), grouped by source
    # ltl2ba (Gastin & Oddoux, rewrt.c)
    ("X a & X b", "X (a & b)"),
    ("X a | X b", "X (a | b)"),
    ("X a U X b", "X (a U b)"),
    ("X a R X b", "X (a R b)"),
    ("(a U b) & (c U b)", "(a & c) U b"),
    ("(a U b) | (a U c)", "a U (b | c)"),
    ("(a R b) | (c R b)", "(a | c) R b"),
    ("(a R b) & (a R c)", "a R (b & c)"),
    ("F F a", "F a"),
    ("G G a", "G a"),
    ("F(a U b)", "F b"),
    ("G(a R b)", "G b"),
    ("F X a", "X F a"),
    ("G X a", "X G a"),
    ("G F a | G F b", "G F (a | b)"),
    ("F G a & F G b", "F G (a & b)"),
    ("F a | F b", "F (a | b)"),
    ("G a & G b", "G (a & b)"),
    ("a U (a U b)", "a U b"),
    ("(a U b) U b", "a U b"),
    ("b R (b R a)", "b R a"),
    ("(a R b) R b", "a R b"),
    # Etessami & Holzmann: pure eventualities and universalities
    ("a U F b", "F b"),
    ("a R G b", "G b"),
    ("X G F a", "G F a"),
    ("G F X a", "G F a"),
    ("F G X a", "F G a"),
    ("F(a & G F b)", "F a & G F b"),
    ("G(a | F G b)", "G a | F G b"),
    ("F(a | F b)", "F (a | b)"),
    ("G(a & G b)", "G (a & b)"),
    ("F G F a", "G F a"),
    ("G F G a", "F G a"),
    # Somenzi & Bloem: implication-based
    ("(a & b) U a", "a"),
    ("a R (a & b)", "a & b"),
    ("!a U a", "F a"),
    ("!b U (a | b)", "F (a | b)"),
    ("b R (!b & c)", "G (c & !b)"),
    ("a & (a | b)", "a"),
    ("a | (a & b)", "a"),
    ("a & !a", "false"),
    ("G a & F !a", "false"),
    ("G a | F !a", "true"),
    ("F a | G F a", "F a"),
    ("(a U b) & F b", "a U b"),
    ("G(a & F b) & F b", "G (a & F b)"),
    ("X true", "true"),
    ("X false", "false"),
    ("(X a U X b) | !X(a U b)", "true"),
]


def _random_lassos(rng: random.Random, n: int, props=PROPS):
    for _ in range(n):
        prefix = [{p for p in props if rng.random() < 0.5} for _ in range(rng.randint(0, 4))]
        cycle = [{p for p in props if rng.random() < 0.5} for _ in range(rng.randint(1, 4))]
        yield prefix, cycle


@pytest.mark.parametrize("text,expected", RULES, ids=[r[0] for r in RULES])
def test_rule(text, expected):
    f = parse(text)
    g = simplify(f)
    assert str(g) == expected
    for prefix, cycle in _random_lassos(random.Random(text), 200):
        assert evaluate(g, prefix, cycle) == evaluate(f, prefix, cycle), (prefix, cycle)


@settings(max_examples=300, deadline=None)
@given(formulas(PROPS, max_depth=4), st.lists(lassos(PROPS, 4, 4), min_size=10, max_size=10))
def test_simplify_preserves_semantics(f, words):
    g = simplify(f)
    assert g.op in ("true", "false", "ap", "!", "&", "|", "X", "U", "R")
    assert g.props <= f.props
    for prefix, cycle in words:
        assert evaluate(g, prefix, cycle) == evaluate(f, prefix, cycle), (str(f), str(g), prefix, cycle)


@settings(max_examples=200, deadline=None)
@given(formulas(PROPS, max_depth=3), formulas(PROPS, max_depth=3),
       st.lists(lassos(PROPS, 3, 3), min_size=10, max_size=10))
def test_implies_is_sound(f, g, words):
    f, g = f.nnf(), g.nnf()
    if implies(f, g):
        for prefix, cycle in words:
            assert not evaluate(f, prefix, cycle) or evaluate(g, prefix, cycle)


@settings(max_examples=200, deadline=None)
@given(formulas(PROPS, max_depth=3), st.lists(lassos(PROPS, 3, 3), min_size=5, max_size=5))
def test_eventual_and_universal_classes_are_sound(f, words):
    from ltl_envs.logic.formula import Always, Eventually

    f = f.nnf()
    for prefix, cycle in words:
        v = evaluate(f, prefix, cycle)
        if is_eventual(f):
            assert evaluate(Eventually(f), prefix, cycle) == v
        if is_universal(f):
            assert evaluate(Always(f), prefix, cycle) == v


def test_simplify_is_idempotent_on_the_corpus_style():
    text = "<>(p1 && <>d1) && <>(p2 && <>d2) && [](p1 -> X(!p2 U d1)) && [](p2 -> X(!p1 U d2)) && <>[] base"
    g = simplify(parse(text))
    assert simplify(g) is g
