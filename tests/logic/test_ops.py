"""Tests of ltl_envs.logic.ops: the product against the semantics of the conjunction, emptiness
against hand-built automata and against witnesses found by brute force over short lassos."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.logic.strategies import buchis, cubes, formulas, lassos

from ltl_envs.logic.buchi import Buchi
from ltl_envs.logic.evaluate import evaluate
from ltl_envs.logic.guards import TRUE_GUARD
from ltl_envs.errors import ResourceLimitError
from ltl_envs.logic.guards import satisfies
from ltl_envs.logic.ops import (alphabet, has_fair_cycle, intersect, is_empty, letter_classes, moves,
                                 product_graph, table_product)
from ltl_envs.logic.scc import cyclic_components, strongly_connected_components
from ltl_envs.logic.translate import translate


@settings(max_examples=150, deadline=None)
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


# ---- letter classes, SCCs, product graphs and fair cycles -----------------------------------------
@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 3), st.lists(cubes(4), min_size=1, max_size=3).map(tuple)),
                max_size=6))
def test_letter_classes_partition_the_letters(transitions):
    leaves = letter_classes(transitions)
    owner = {}
    for (pos, neg), tags in leaves:
        for letter in range(16):
            if letter & pos == pos and not letter & neg:
                assert letter not in owner  # the leaves are disjoint ...
                owner[letter] = tags
                # ... and on each, exactly the tags with a satisfied guard are listed
                assert tags == frozenset(t for t, g in transitions if satisfies(letter, g))
    assert sorted(owner) == list(range(16))  # ... and cover every letter


def _reach(succ):
    n = len(succ)
    out = []
    for i in range(n):
        seen, stack = set(), list(succ[i])
        while stack:
            x = stack.pop()
            if x not in seen:
                seen.add(x)
                stack.extend(succ[x])
        out.append(seen)
    return out


@settings(max_examples=100, deadline=None)
@given(st.integers(1, 8).flatmap(lambda n: st.lists(st.lists(st.integers(0, n - 1), max_size=3),
                                                    min_size=n, max_size=n)))
def test_scc_against_reachability(succ):
    reach = _reach(succ)
    n_comp, labels = strongly_connected_components(succ)
    assert n_comp == len(set(labels.tolist()))
    labels2, cyclic = cyclic_components(succ)
    for i in range(len(succ)):
        assert bool(cyclic[labels2[i]]) == (i in reach[i])
        for j in range(len(succ)):
            same = i == j or (j in reach[i] and i in reach[j])
            assert (labels[i] == labels[j]) == same


@settings(max_examples=100, deadline=None)
@given(st.integers(1, 7).flatmap(lambda n: st.tuples(
    st.lists(st.lists(st.integers(0, n - 1), max_size=3), min_size=n, max_size=n),
    st.lists(st.lists(st.booleans(), min_size=n, max_size=n), max_size=2),
    st.lists(st.booleans(), min_size=n, max_size=n))))
def test_fair_cycle_against_brute_force(case):
    succ, inf, avoid = case
    reach = _reach([[j for j in row if not avoid[j]] if not avoid[i] else [] for i, row in enumerate(succ)])
    # brute force: some kept node i on a kept cycle whose SCC (kept part) meets every inf set
    expected = any(
        not avoid[i] and i in reach[i]
        and all(any(m[j] and (j == i or (j in reach[i] and i in reach[j])) for j in range(len(succ))) for m in inf)
        for i in range(len(succ)))
    import numpy as np
    got = has_fair_cycle(succ, [np.array(m) for m in inf], avoid=np.array(avoid))
    assert got == expected


@settings(max_examples=60, deadline=None)
@given(buchis(("a", "b"), 3), buchis(("b", "c"), 3), st.lists(lassos(("a", "b", "c"), 2, 3), min_size=10, max_size=10))
def test_product_graph_emptiness_is_the_conjunction(x, y, words):
    import numpy as np
    p = product_graph(x, y)
    nonempty = has_fair_cycle(p.graph, [p.accepting(0, x), p.accepting(1, y)])
    assert nonempty == (not is_empty(intersect(x, y)))
    for u, v in words:
        if x.accepts(u, v) and y.accepts(u, v):
            assert nonempty
    # completed second operand: the sink collects the words y cannot read
    c = product_graph(x, y, complete_b=True)
    assert set(map(tuple, p.states.tolist())) <= set(map(tuple, c.states.tolist()))
    dies = any(x.accepts(u, v) and not _runs_forever(y, u + v * 3) for u, v in words)
    if dies:
        assert (c.states[:, 1] == -1).any()
    assert np.all(c.states[:, 1] >= -1)


def _runs_forever(b, word):
    s = set(b.initial)
    for x in word:
        s = set(b.step(s, x))
    return bool(s)


def test_product_graph_budget():
    with pytest.raises(ResourceLimitError, match="max_states=2") as e:
        product_graph(translate("G F a"), translate("G F b"), max_states=2)
    assert (e.value.limit, e.value.value) == ("max_states", 2)


# ---- tabulated letters ----------------------------------------------------------------------------
@settings(max_examples=60, deadline=None)
@given(st.lists(st.lists(cubes(14), min_size=1, max_size=3).map(tuple), min_size=1, max_size=6),
       st.lists(st.integers(0, (1 << 14) - 1), min_size=20, max_size=20))
def test_alphabet_classes_keep_every_guard_constant(guards, sample):
    # 14 propositions: above ENUMERATE_AP, so the classes are cubes, never 2^14 letters
    letters, classes = alphabet(guards, 14)
    assert classes is not None and len(letters) == len(classes) <= 1 << 14
    for letter, (pos, neg) in zip(letters.tolist(), classes):
        assert letter & pos == pos and not letter & neg  # the representative is in its class
    for x in sample:
        owners = [i for i, (pos, neg) in enumerate(classes) if x & pos == pos and not x & neg]
        assert len(owners) == 1  # a partition
        rep = int(letters[owners[0]])
        assert all(satisfies(x, g) == satisfies(rep, g) for g in guards)


def test_alphabet_budget():
    guards = [((1 << i, 0),) for i in range(14)]  # 2^14 classes
    with pytest.raises(ResourceLimitError, match="max_classes=100") as e:
        alphabet(guards, 14, max_classes=100)
    assert e.value.limit == "max_classes"
    with pytest.raises(ResourceLimitError) as e:
        alphabet(guards, 14, deadline=0.0)
    assert e.value.limit == "timeout"


def _subset_dfa(x: Buchi):
    """The subset automaton of ``x`` by brute force over its letters (∅ kept as a sink):
    a transition table over the letters ``0 .. 2^|ap| - 1`` and its accepting states."""
    n_letters = 1 << len(x.ap)
    start = frozenset(x.initial)
    ids, order, rows = {start: 0}, [start], []
    while len(rows) < len(order):
        s = order[len(rows)]
        row = []
        for letter in range(n_letters):
            t = frozenset(x.step(s, letter))
            if t not in ids:
                ids[t] = len(order)
                order.append(t)
            row.append(ids[t])
        rows.append(row)
    return rows, [bool(s & x.accepting) for s in order]


@settings(max_examples=60, deadline=None)
@given(buchis(("a", "b"), 3), buchis(("a", "b"), 3))
def test_table_product_emptiness_is_the_intersection(x, y):
    import numpy as np
    rows, acc = _subset_dfa(x)
    full = 0b11
    d = Buchi(x.ap, [[(t, ((letter, full & ~letter),)) for letter, t in enumerate(row)] for row in rows],
              [0], [i for i, a in enumerate(acc) if a])
    letters = np.arange(4, dtype=np.int64)
    p = table_product(np.array(rows, dtype=np.int32), moves(y, letters), y.initial)
    yacc = np.zeros(y.n_states, dtype=bool)
    yacc[list(y.accepting)] = True
    fair = has_fair_cycle(p.graph, [np.array(acc)[p.states[:, 0]], yacc[p.states[:, 1]]])
    assert fair == (not is_empty(intersect(d, y)))
    with pytest.raises(ResourceLimitError, match="max_states=0"):
        table_product(np.array(rows, dtype=np.int32), moves(y, letters), y.initial, max_states=0)
