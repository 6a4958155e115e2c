"""Tests of the Buchi type on hand-built automata, checked against the reference semantics."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from tests.logic.strategies import lassos

from ltl_envs.logic.buchi import Buchi
from ltl_envs.logic.evaluate import evaluate
from ltl_envs.logic.guards import TRUE_GUARD

A = ((1, 0),)  # a
NA = ((0, 1),)  # !a
B = ((2, 0),)  # b
A_NB = ((1, 2),)  # a & !b
T = TRUE_GUARD


def gf_a() -> Buchi:
    """G F a, deterministic: state 1 (accepting) is entered exactly when a is read."""
    return Buchi(("a",), [[(0, NA), (1, A)], [(0, NA), (1, A)]], [0], [1])


def fg_a() -> Buchi:
    """F G a: guess the moment from which a holds forever."""
    return Buchi(("a",), [[(0, T), (1, A)], [(1, A)]], [0], [1])


def f_a() -> Buchi:
    """F a with an accepting true-loop."""
    return Buchi(("a",), [[(0, NA), (1, A)], [(1, T)]], [0], [1])


def g_a() -> Buchi:
    """G a: one accepting state looping on a."""
    return Buchi(("a",), [[(0, A)]], [0], [0])


def a_until_b_junk() -> Buchi:
    """a U b, plus an unreachable state 3 and a reachable dead end 2 (no accepting cycle)."""
    return Buchi(("a", "b"), [
        [(0, A_NB), (1, B), (2, A_NB)],  # 0: wait while a & !b (also to the dead end)
        [(1, T)],                        # 1: accepting sink
        [(2, A)],                        # 2: dead end loop, not accepting
        [(1, T), (0, T)],                # 3: unreachable
    ], [0], [1])


AUTOMATA = [
    ("G F a", gf_a),
    ("F G a", fg_a),
    ("F a", f_a),
    ("G a", g_a),
    ("a U b", a_until_b_junk),
]


@pytest.mark.parametrize("formula,make", AUTOMATA, ids=[f for f, _ in AUTOMATA])
@settings(max_examples=60, deadline=None)
@given(word=lassos(("a", "b"), max_prefix=4, max_cycle=4))
def test_accepts_matches_semantics(formula, make, word):
    aut = make()
    assert aut.accepts(*word) == evaluate(formula, *word)
    assert aut.trimmed().accepts(*word) == evaluate(formula, *word)


@pytest.mark.parametrize("make,deterministic", [
    (gf_a, True), (fg_a, False), (f_a, True), (g_a, True), (a_until_b_junk, False),
], ids=["GFa", "FGa", "Fa", "Ga", "aUb"])
def test_is_deterministic(make, deterministic):
    assert make().is_deterministic is deterministic


def test_two_initial_states_are_not_deterministic():
    aut = Buchi(("a",), [[(0, A)], [(1, NA)]], [0, 1], [0, 1])
    assert not aut.is_deterministic


def test_live_universal_and_cycles():
    aut = a_until_b_junk()
    assert aut.live == {0, 1, 3}  # 2 has no accepting cycle; 3 reaches 1
    assert aut.universal == {1, 3}  # from 3 every letter leads to the accepting sink 1
    assert aut.accepting_cycles == {1}
    assert not aut.is_empty
    assert f_a().universal == {1}
    assert g_a().universal == frozenset()  # !a is rejected
    assert g_a().live == {0}
    assert gf_a().universal == frozenset()
    assert fg_a().live == {0, 1}


def test_empty_automaton():
    aut = Buchi(("a",), [[(1, A)], []], [0], [1])  # accepting state without a cycle
    assert aut.is_empty
    assert aut.live == frozenset()
    t = aut.trimmed()
    assert t.n_states == 1 and t.is_empty and not t.accepting


def test_distance_and_guard():
    aut = a_until_b_junk()
    assert aut.distance(set(), 0, 1) == 1  # set b
    assert aut.distance({"b"}, 0, 1) == 0
    assert aut.distance({"b"}, 0, 2) == 2
    assert aut.distance(set(), 1, 0) is None  # no edge
    assert aut.guard(0, 1) == B
    assert aut.guard(1, 0) == ()


def test_distance_counts_flips():
    aut = a_until_b_junk()
    assert aut.distance({"b"}, 0, 0) == 2  # a & !b from {b}: set a, clear b
    assert aut.distance({"a"}, 0, 0) == 0


def test_successors_step_and_labels():
    aut = fg_a()
    assert aut.successors(0, {"a"}) == {0, 1}
    assert aut.successors(0, set()) == {0}
    assert aut.step({0, 1}, {"a"}) == {0, 1}
    assert aut.step({1}, set()) == frozenset()
    assert aut.successors(0, 1) == {0, 1}  # bitmask letters
    assert aut.label({"a", "zzz"}) == 1  # unknown propositions ignored
    with pytest.raises(TypeError):
        aut.label("a")
    with pytest.raises(ValueError, match="cycle"):
        aut.accepts([{"a"}], [])


def test_sizes_and_merging():
    aut = Buchi(("a", "b"), [[(0, A), (0, B), (1, T)], [(1, T)]], [0], [1])
    assert aut.n_states == 2
    assert aut.n_edges == 3  # the two edges 0 -> 0 merge into one guard
    assert aut.n_transitions == 4  # cubes: a, b, true, true
    arrays = aut.cube_arrays
    assert arrays["src"].tolist() == [0, 0, 0, 1]
    assert len(arrays["pos"]) == aut.n_transitions


def test_trimmed_renumbers_and_keeps_names():
    t = a_until_b_junk().trimmed()
    assert t.n_states == 2
    assert t.names == ("q0", "q1")
    assert t.initial == {0} and t.accepting == {1}


def test_scc_is_reverse_topological():
    aut = a_until_b_junk()
    comp = aut.scc
    assert len(set(comp)) == 4
    assert comp[1] < comp[0]  # the sink's component comes first


@pytest.mark.parametrize("kwargs,message", [
    (dict(ap=("a", "a"), edges=[[]], initial=[0], accepting=[]), "duplicate"),
    (dict(ap=("a",), edges=[[(3, A)]], initial=[0], accepting=[]), "leaves"),
    (dict(ap=("a",), edges=[[]], initial=[2], accepting=[]), "not one of"),
    (dict(ap=("a",), edges=[[]], initial=[0], accepting=[], names=["x", "y"]), "names"),
], ids=["dup-ap", "bad-target", "bad-initial", "bad-names"])
def test_construction_errors(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Buchi(**kwargs)


def test_cube_arrays_reject_more_than_63_propositions():
    # regression: a guard on proposition 64 raised a bare OverflowError from numpy
    ap = tuple(f"p{i:02d}" for i in range(65))
    aut = Buchi(ap, [[(0, ((1 << 64, 0),))]], [0], [0])
    with pytest.raises(ValueError, match="at most 63 propositions"):
        aut.cube_arrays
