"""The determinisation stage (ltl_envs.logic._determinize): candidates are kept only when checked
to have the automaton's language, so the default translate(...) (deterministic=True: a
deterministic automaton with no more states is kept) and deterministic=False (kept only when
smaller) accept exactly the formula's lassos."""

from __future__ import annotations

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.logic.strategies import formulas, lassos

from benchmarks.data import corpus_path
from ltl_envs.logic.evaluate import evaluate
from ltl_envs.logic.ops import intersect, is_empty
from ltl_envs.logic.parse import parse
from ltl_envs.logic.translate import translate
from ltl_envs.logic._determinize import determinize

PROPS = ("a", "b", "c", "d")
ROWS = [ln.split("\t") for ln in corpus_path().read_text().splitlines()[1:] if ln.strip()]


@settings(max_examples=300, deadline=None)
@given(formulas(PROPS, max_depth=4), st.lists(lassos(PROPS, 4, 4), min_size=10, max_size=10))
def test_deterministic_translation_matches_semantics(f, words):
    a = translate(f, deterministic=True)
    assert a is translate(f) and a.n_states <= translate(f, deterministic=False).n_states
    for prefix, cycle in words:
        assert a.accepts(prefix, cycle) == evaluate(f, prefix, cycle), (str(f), prefix, cycle)


@settings(max_examples=100, deadline=None)
@given(formulas(PROPS, max_depth=4))
def test_deterministic_translation_is_disjoint_from_the_negation(f):
    assert is_empty(intersect(translate(f, deterministic=True), translate(f.negate())))


@pytest.mark.parametrize("fid,text", [(r[0], r[2]) for r in ROWS], ids=[r[0] for r in ROWS])
def test_corpus_deterministic_variant(fid, text):
    f = parse(text)
    a, d = translate(f, deterministic=False), translate(f)
    assert d.n_states <= a.n_states
    rng = random.Random(fid)
    props = sorted(f.props)
    for _ in range(40):
        prefix = [{p for p in props if rng.random() < 0.5} for _ in range(rng.randint(0, 4))]
        cycle = [{p for p in props if rng.random() < 0.5} for _ in range(rng.randint(1, 4))]
        assert d.accepts(prefix, cycle) == a.accepts(prefix, cycle) == evaluate(f, prefix, cycle)


@pytest.mark.parametrize("text,states", [
    ("G F a1 & G F a2 & G F a3 & G !a4", 4),  # Spot's size, and deterministic
    ("G(q & !r & F r -> (!p U r))", 3),       # corpus 019
    ("(!p U r) | G !r", 3),
    ("G(p -> F q) & ((X p U q) | !X(p U (p & q)))", 2),  # corpus 095: 6 states before
])
def test_known_deterministic_sizes(text, states):
    d = translate(text, deterministic=True)
    assert d.is_deterministic and d.n_states == states


def test_no_deterministic_automaton_for_fg():
    # F G a has no deterministic Büchi automaton: every candidate must fail its check
    a = translate("F G a", deterministic=True)
    assert not a.is_deterministic and a.accepts([], [{"a"}]) and not a.accepts([], [{"a"}, set()])


def test_choosing_a_target_sees_the_sub_automaton_block():
    # from 0, "a" leads to 1 (rejecting, moves only on !a) or to 2 (accepting, self-loop on a).
    # Keeping 0 -> 1 (the first preference order) loses a^ω: the sub-automaton then has no move
    # while the automaton loops in 2, which the check must count as a rejecting run.
    a, not_a = ((1, 0),), ((0, 1),)
    edges = [[(1, a), (2, a)], [(1, not_a)], [(2, a)]]
    d_edges, d_acc = determinize(edges, [False, False, True])
    from ltl_envs.logic.buchi import Buchi

    b = Buchi(("a",), d_edges, [0], [q for q, x in enumerate(d_acc) if x])
    assert b.is_deterministic and b.accepts([], [{"a"}]) and not b.accepts([], [set()])
