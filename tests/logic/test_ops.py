"""Tests of ltl_envs.logic.ops: the product against the semantics of the conjunction, emptiness
against hand-built automata and against witnesses found by brute force over short lassos."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.logic.strategies import formulas, lassos

from ltl_envs.logic.buchi import Buchi
from ltl_envs.logic.evaluate import evaluate
from ltl_envs.logic.guards import TRUE_GUARD
from ltl_envs.logic.ops import intersect, is_empty
from ltl_envs.logic.translate import translate


@settings(max_examples=150, deadline=None, derandomize=True)
@given(formulas(("a", "b"), max_depth=3), formulas(("b", "c"), max_depth=3),
       st.lists(lassos(("a", "b", "c"), 3, 3), min_size=8, max_size=8))
def test_intersection_is_the_conjunction(f, g, words):
    p = intersect(translate(f), translate(g))
    assert p.ap == tuple(sorted(f.props | g.props))
    for prefix, cycle in words:
        assert p.accepts(prefix, cycle) == (evaluate(f, prefix, cycle) and evaluate(g, prefix, cycle))


def _short_lassos(props, max_len=3):
    letters = [set(c) for k in range(len(props) + 1) for c in itertools.combinations(props, k)]
    for u in range(0, max_len):
        for v in range(1, max_len + 1):
            for word in itertools.product(letters, repeat=u + v):
                yield list(word[:u]), list(word[u:])


@pytest.mark.parametrize("f,g,empty", [
    ("G F a", "F G !a", True),
    ("G F a", "G F b", False),
    ("F a", "G !a", True),
    ("a U b", "G !b", True),
    ("X a", "X !a", True),
    ("G(a -> X b)", "F(a & X !b)", True),
    ("F G a", "G F !a", True),
    ("F(a & X a)", "G(a -> X !a)", True),
    ("G(a -> F b)", "G a", False),
], ids=lambda x: str(x))
def test_emptiness_with_brute_force_witness(f, g, empty):
    p = intersect(translate(f), translate(g))
    assert is_empty(p) == empty
    props = sorted(set(p.ap))
    witness = any(p.accepts(u, v) for u, v in _short_lassos(props))
    assert witness == (not empty)  # every non-empty case here has a witness of length <= 5


def test_hand_built_automata():
    # a: accepts words with infinitely many a; b: accepts b forever
    a = Buchi(("a",), [[(0, ((0, 1),)), (1, ((1, 0),))], [(0, ((0, 1),)), (1, ((1, 0),))]], [0], [1])
    b = Buchi(("b",), [[(0, ((1, 0),))]], [0], [0])
    p = intersect(a, b)
    assert p.ap == ("a", "b")
    assert not is_empty(p)
    assert p.accepts([], [{"a", "b"}]) and not p.accepts([], [{"b"}]) and not p.accepts([], [{"a"}])
    dead = Buchi(("a",), [[(0, TRUE_GUARD)]], [0], [])
    assert is_empty(dead) and is_empty(intersect(a, dead))


def test_intersection_size_bound():
    x, y = translate("G F a"), translate("G F b")
    assert intersect(x, y).n_states <= 2 * x.n_states * y.n_states
