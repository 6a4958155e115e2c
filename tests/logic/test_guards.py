"""Tests of ltl_envs.logic.guards against brute force over every letter of <= 5 variables."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltl_envs.logic.evaluate import evaluate
from ltl_envs.logic.guards import (
    FALSE_GUARD,
    TRUE_GUARD,
    cube_and,
    distance,
    guard_and,
    guard_implies,
    guard_or,
    guard_to_str,
    is_tautology,
    label_mask,
    satisfies,
    simplify_guard,
)
from ltl_envs.logic.parse import parse

N = 5
AP = ("a", "b", "c", "d", "e")
LETTERS = range(1 << N)


@st.composite
def cubes(draw, n=N):
    pos = neg = 0
    for i in range(n):
        v = draw(st.sampled_from((0, 0, 1, 2)))
        if v == 1:
            pos |= 1 << i
        elif v == 2:
            neg |= 1 << i
    return pos, neg


guards = st.lists(cubes(), max_size=6).map(tuple)


def models(g) -> set[int]:
    return {x for x in LETTERS if any(x & p == p and x & n == 0 for p, n in g)}


def test_constants():
    assert models(TRUE_GUARD) == set(LETTERS)
    assert models(FALSE_GUARD) == set()
    assert is_tautology(TRUE_GUARD) and not is_tautology(FALSE_GUARD)
    assert distance(0b101, FALSE_GUARD) is None
    assert cube_and((1, 0), (0, 1)) is None
    assert cube_and((1, 0), (2, 4)) == (3, 4)


@settings(max_examples=300, deadline=None)
@given(guards)
def test_simplify_preserves_letters_and_is_irredundant(g):
    s = simplify_guard(g)
    assert models(s) == models(g)
    assert simplify_guard(s) == s  # canonical: idempotent
    for i, (p1, n1) in enumerate(s):
        assert p1 & n1 == 0
        for j, (p2, n2) in enumerate(s):
            if i != j:  # no cube subsumes another
                assert not ((p1 & ~p2) == 0 and (n1 & ~n2) == 0)
    if models(g) == set(LETTERS):
        assert s == TRUE_GUARD


@settings(max_examples=200, deadline=None)
@given(guards, st.integers(0, (1 << N) - 1))
def test_satisfies_and_distance_vs_brute_force(g, label):
    m = models(g)
    assert satisfies(label, g) == (label in m)
    expected = min(((label ^ x).bit_count() for x in m), default=None)
    assert distance(label, g) == expected


@settings(max_examples=200, deadline=None)
@given(guards, guards)
def test_tautology_implication_and_connectives(g, h):
    assert is_tautology(g) == (models(g) == set(LETTERS))
    assert guard_implies(g, h) == (models(g) <= models(h))
    assert models(guard_and(g, h)) == models(g) & models(h)
    assert models(guard_or(g, h)) == models(g) | models(h)


@settings(max_examples=150, deadline=None)
@given(guards)
def test_guard_to_str_means_the_guard(g):
    g = simplify_guard(g)
    spot = parse(guard_to_str(g, AP, "spot"))
    spin = parse(guard_to_str(g, AP, "spin"))
    for x in range(0, 1 << N, 3):  # a spread of letters, each as the constant word x^ω
        letter = {AP[i] for i in range(N) if x >> i & 1}
        assert evaluate(spot, [], [letter]) == satisfies(x, g)
        assert evaluate(spin, [], [letter]) == satisfies(x, g)


@pytest.mark.parametrize("props,expected", [
    ([], 0), (["a"], 1), (["c", "a"], 5), (["zzz", "b"], 2),
], ids=["empty", "a", "ca", "unknown-ignored"])
def test_label_mask(props, expected):
    assert label_mask(props, ("a", "b", "c")) == expected
