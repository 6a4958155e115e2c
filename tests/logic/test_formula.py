"""Tests of ltl_envs.logic.formula checked against the reference semantics (evaluate)."""

from __future__ import annotations

import pickle

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.logic.strategies import formulas, lassos

from ltl_envs.logic.evaluate import evaluate
from ltl_envs.logic.formula import FALSE, TRUE, And, Ap, Always, Eventually, Not, Or, Until
from ltl_envs.logic.parse import parse

NNF_OPS = {"true", "false", "ap", "!", "&", "|", "X", "U", "R"}


@settings(max_examples=300, deadline=None)
@given(formulas(props=("a", "b", "c"), max_depth=4), lassos(("a", "b", "c")))
def test_nnf_and_negation_preserve_semantics(f, word):
    prefix, cycle = word
    truth = evaluate(f, prefix, cycle)
    assert evaluate(f.nnf(), prefix, cycle) == truth
    assert evaluate(f.negate(), prefix, cycle) == (not truth)
    assert evaluate(Not(f), prefix, cycle) == (not truth)


@settings(max_examples=200, deadline=None)
@given(formulas(max_depth=4))
def test_nnf_shape(f):
    for g in f.nnf().subformulas():
        assert g.op in NNF_OPS
        if g.op == "!":
            assert g.args[0].op == "ap"
    for g in f.negate().subformulas():
        assert g.op in NNF_OPS
    assert f.negate().negate() is f.nnf()
    assert f.nnf().nnf() is f.nnf()


@settings(max_examples=100, deadline=None)
@given(formulas(max_depth=4))
def test_interning_and_pickle(f):
    assert parse(str(f)) is f
    assert pickle.loads(pickle.dumps(f)) is f
    assert f.props <= {"a", "b", "c", "d"}


@pytest.mark.parametrize("text,expected", [
    ("a & b & a", "a & b"),
    ("b & a", "a & b"),
    ("a & true", "a"),
    ("a | true", "true"),
    ("a & !a", "false"),
    ("!!a", "a"),
    ("F a", "F a"),
    ("true U a", "F a"),
    ("false R a", "G a"),
    ("a U true", "true"),
], ids=lambda x: x)
def test_constructor_normalisation(text, expected):
    assert str(parse(text)) == expected


def test_constructors_build_expected_nodes():
    a, b = Ap("a"), Ap("b")
    assert Eventually(a) is Until(TRUE, a)
    assert And(a, And(b, a)) is And(a, b)
    assert Or(FALSE, a) is a
    assert Always(a).op == "R" and Always(a).args[0] is FALSE


@pytest.mark.parametrize("text,cls", [
    ("G a", "safety"),
    ("G (a -> X b)", "safety"),
    ("F a", "co-safety"),
    ("a U b", "co-safety"),
    ("F a & G b", "obligation"),
    ("G F a", "recurrence"),
    ("F G a", "persistence"),
    ("G F a & F G b", "reactivity"),
], ids=lambda x: x)
def test_syntactic_class(text, cls):
    assert parse(text).syntactic_class == cls


def test_nnf_of_nested_equivalences_is_shared():
    # regression: _nnf was not memoised per node and _sort_key printed whole operands, so the
    # NNF of k nested <-> / xor / W took time exponential in k (k = 40 did not finish)
    from ltl_envs.logic.formula import Equiv, WeakUntil, Xor

    f = Ap("a")
    for i in range(40):
        f = Equiv(f, Ap(f"p{i}")) if i % 2 else WeakUntil(Xor(f, Ap(f"p{i}")), Ap("b"))
    g = f.nnf()
    nodes = list(g.subformulas())
    assert len(nodes) < 40 * 20  # the DAG stays linear although the tree has > 4^20 nodes
    assert g.size > 4 ** 20
    assert {h.op for h in nodes} <= NNF_OPS
    assert f.negate().negate() is g


@settings(max_examples=100, deadline=None)
@given(st.lists(formulas(max_depth=4), min_size=2, max_size=8))
def test_operand_order_of_small_formulas_follows_text(fs):
    # the cached order key keeps the documented order (size, operator, text) for ordinary formulas
    from ltl_envs.logic.formula import _RANK, _sort_key

    fs = list(set(fs))
    assert sorted(fs, key=_sort_key) == sorted(fs, key=lambda f: (f.size, _RANK[f.op], str(f)))
