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


@settings(max_examples=400, deadline=None)
@given(formulas(PROPS, max_depth=4), st.lists(lassos(PROPS, 4, 4), min_size=10, max_size=10))
def test_language_matches_semantics(f, words):
    a = translate(f)
    for prefix, cycle in words:
        assert a.accepts(prefix, cycle) == evaluate(f, prefix, cycle), (str(f), prefix, cycle)


@settings(max_examples=200, deadline=None)
@given(formulas(PROPS, max_depth=4), st.lists(lassos(PROPS, 3, 3), min_size=5, max_size=5))
def test_ltlcross_against_negation(f, words):
    pos, neg = translate(f), translate(Not(f))
    assert is_empty(intersect(pos, neg)), str(f)
    for prefix, cycle in words:  # the union covers: exactly one of them accepts
        assert pos.accepts(prefix, cycle) != neg.accepts(prefix, cycle), (str(f), prefix, cycle)


@settings(max_examples=60, deadline=None)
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


@pytest.mark.parametrize("text", ["F (a -> G a)", "F (F b <-> b)", "F (X a -> (G a R F a))",
                                  "X (F a | (a <-> b)) | ((F a) -> (F b -> a))"],
                         ids=["F(a -> G a)", "F(F b <-> b)", "F(X a -> (G a R F a))", "x-mixed"])
def test_valid_formulas_translate_to_true(text):
    # regression: valid formulas the rewriting did not reduce to true gave automata whose
    # initial state Buchi.universal missed (it was documented exact for translator outputs)
    f = parse(text)
    assert is_empty(translate(f.negate()))
    a = translate(f)
    assert a.n_states == 1 and a.initial <= a.universal
    assert a.names == ("accept_init",)


@settings(max_examples=150, deadline=None)
@given(formulas(("a", "b"), max_depth=4), st.lists(lassos(("a", "b"), 3, 3), min_size=4, max_size=4))
def test_universal_is_sound_and_exact_for_valid_formulas(f, words):
    a = translate(f)
    for q in a.universal:  # a universal state accepts every lasso
        from_q = type(a)(a.ap, a.edges, {q}, a.accepting)
        for prefix, cycle in words:
            assert from_q.accepts(prefix, cycle), (str(f), q, prefix, cycle)
    if is_empty(translate(f.negate())):  # valid: the initial state is recognised as universal
        assert a.initial & a.universal, str(f)


def test_propositions_beyond_int64():
    # regression: the letter matrix of the simulation packed guards into int64, so a formula
    # over more than 63 propositions whose automaton mentions a late one raised OverflowError
    xs = " & ".join(f"(x{i:02d} -> x{i:02d})" for i in range(64))
    f = parse(f"G F zz1 & G F zz2 & G (zz3 -> F zz1) & {xs}")
    a = translate(f)
    assert len(a.ap) == 67 and a.ap[-3:] == ("zz1", "zz2", "zz3")
    rng = random.Random(5)
    for _ in range(30):
        prefix = [frozenset(p for p in ("zz1", "zz2", "zz3") if rng.random() < 0.5) for _ in range(2)]
        cycle = [frozenset(p for p in ("zz1", "zz2", "zz3") if rng.random() < 0.5) for _ in range(3)]
        assert a.accepts(prefix, cycle) == evaluate(f, prefix, cycle)


def test_common_literals_keep_the_letter_simulation():
    # safety constraints over many propositions (every cube has !r_i) used to push the
    # simulation onto the symbolic path; the language is unchanged either way
    text = ("G F p0 & G F p1 & G (q0 -> F p2) & G (q1 -> F p3) & "
            + " & ".join(f"G !r{i}" for i in range(10)))
    f = parse(text)
    a = translate(f)
    props = sorted(f.props)
    rng = random.Random(11)
    for _ in range(40):
        word = [frozenset(p for p in props if rng.random() < (0.5 if p[0] != "r" else 0.05))
                for _ in range(rng.randint(1, 6))]
        k = rng.randint(0, len(word) - 1)
        assert a.accepts(word[:k], word[k:]) == evaluate(f, word[:k], word[k:])


def _prune_acc_reference(ts):
    """Transitions not dominated by another (fewer literals, fewer successors, more marks)."""
    ts = set(ts)
    return {t for t in ts if not any(
        u != t and not (u[0] & ~t[0] or u[1] & ~t[1] or u[2] & ~t[2] or t[3] & ~u[3]) for u in ts)}


@pytest.mark.parametrize("seed,size", [(0, 10), (1, 70), (2, 300), (3, 1000)],
                         ids=["10", "70", "300", "1000"])
def test_prune_acc_keeps_exactly_the_undominated_transitions(seed, size):
    # the batched numpy screening (lists above 64 transitions) must agree with the definition
    from ltl_envs.logic._tgba import _prune_acc

    rng = random.Random(seed)
    ts = []
    for _ in range(size):
        p = rng.getrandbits(6)
        ts.append((p, rng.getrandbits(6) & ~p, rng.getrandbits(5), rng.getrandbits(4)))
    kept = _prune_acc(ts)
    assert len(kept) == len(set(kept))
    assert set(kept) == _prune_acc_reference(ts)


@pytest.mark.parametrize("seed,size", [(4, 10), (5, 200), (6, 1500)], ids=["10", "200", "1500"])
def test_vwaa_prune_keeps_exactly_the_undominated_transitions(seed, size):
    from ltl_envs.logic._vwaa import prune

    rng = random.Random(seed)
    ts = []
    for _ in range(size):
        p = rng.getrandbits(6)
        ts.append((p, rng.getrandbits(6) & ~p, rng.getrandbits(7)))
    kept = prune(ts)
    assert len(kept) == len(set(kept))
    assert set(kept) == {t for t in set(ts) if not any(
        u != t and not (u[0] & ~t[0] or u[1] & ~t[1] or u[2] & ~t[2]) for u in set(ts))}


@pytest.mark.parametrize("seed,size", [(7, 30), (8, 500)], ids=["30", "500"])
def test_partial_product_pruning_keeps_exactly_the_undominated_masks(seed, size):
    from ltl_envs.logic._tgba import _undominated_masks

    rng = random.Random(seed)
    masks = sorted({rng.getrandbits(10) for _ in range(size)}, key=int.bit_count)
    keep = rng.getrandbits(10)
    kept = _undominated_masks(masks, keep)
    assert set(kept) == {m for m in masks if not any(
        k != m and not (k & ~m) and not (m & ~k & keep) for k in masks)}


def test_reduction_needs_no_blas(monkeypatch):
    """The simulation kernels are integer bitset operations: no float matmul (BLAS threads)."""
    import numpy as np

    from ltl_envs.logic import evaluate
    from ltl_envs.logic.translate import cache_clear

    def no_blas(*args, **kwargs):
        raise AssertionError("a BLAS product was called")

    monkeypatch.setattr(np, "matmul", no_blas)
    monkeypatch.setattr(np, "dot", no_blas)
    cache_clear()
    for f in ("G (a -> F b) & G F c", "F (a & X (b U c)) | G !a", "(F p | G q) & (F r | G s)"):
        a = translate(f)
        for word in (([], [{"a", "p", "r"}, {"b", "c"}]), ([{"a"}], [set()]), ([], [{"q", "s", "c"}])):
            assert a.accepts(*word) == evaluate(f, *word)
    cache_clear()
