"""Tests of ltl_envs.logic.parse: every spelling, precedence, round trips and every error."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.logic.strategies import SPIN_OPS, formulas

from ltl_envs.errors import LtlSyntaxError
from ltl_envs.logic.formula import (
    FALSE,
    TRUE,
    Always,
    And,
    Ap,
    Equiv,
    Eventually,
    Implies,
    Next,
    Not,
    Or,
    Release,
    StrongRelease,
    Until,
    WeakUntil,
    Xor,
)
from ltl_envs.logic.parse import MAX_DEPTH, parse

a, b, c = Ap("a"), Ap("b"), Ap("c")

SPELLINGS = [
    ("G a", Always(a)), ("[]a", Always(a)), ("[] a", Always(a)), ("Ga", Always(a)),
    ("F a", Eventually(a)), ("<>a", Eventually(a)), ("Fa", Eventually(a)),
    ("X a", Next(a)), ("Xa", Next(a)),
    ("!a", Not(a)), ("~a", Not(a)), ("! a", Not(a)),
    ("a & b", And(a, b)), ("a && b", And(a, b)), ("a /\\ b", And(a, b)),
    ("a | b", Or(a, b)), ("a || b", Or(a, b)), ("a \\/ b", Or(a, b)),
    ("a -> b", Implies(a, b)), ("a => b", Implies(a, b)), ("a --> b", Implies(a, b)),
    ("a <-> b", Equiv(a, b)), ("a <=> b", Equiv(a, b)), ("a <--> b", Equiv(a, b)),
    ("a ^ b", Xor(a, b)), ("a xor b", Xor(a, b)),
    ("a U b", Until(a, b)), ("a R b", Release(a, b)), ("a V b", Release(a, b)),
    ("a W b", WeakUntil(a, b)), ("a M b", StrongRelease(a, b)),
    ("true", TRUE), ("1", TRUE), ("false", FALSE), ("0", FALSE),
    ("(a)", a), ("((a))", a), ("GFa", Always(Eventually(a))), ("[]<>a", Always(Eventually(a))),
    ("Room1", Ap("Room1")), ("X1", Ap("X1")), ("F0_b", Ap("F0_b")), ("aUb", Ap("aUb")),
    ("_x", Ap("_x")), ("Upper", Ap("Upper")),
    ('"any text"', Ap("any text")), ('"a \\"q\\" \\\\"', Ap('a "q" \\')), ('"true"', TRUE),
    ("a&&b||c", Or(And(a, b), c)), ("!(a)", Not(a)), ("X!a", Next(Not(a))),
]


@pytest.mark.parametrize("text,expected", SPELLINGS, ids=[s for s, _ in SPELLINGS])
def test_spelling(text, expected):
    assert parse(text) is expected


PRECEDENCE = [
    ("a U b & c", And(Until(a, b), c)),
    ("a & b U c", And(a, Until(b, c))),
    ("!a U b", Until(Not(a), b)),
    ("F a U b", Until(Eventually(a), b)),
    ("X a U b", Until(Next(a), b)),
    ("G a R b", Release(Always(a), b)),
    ("a -> b -> c", Implies(a, Implies(b, c))),
    ("a U b U c", Until(a, Until(b, c))),
    ("a R b U c", Release(a, Until(b, c))),
    ("a W b M c", WeakUntil(a, StrongRelease(b, c))),
    ("a | b & c", Or(a, And(b, c))),
    ("a & b | c", Or(And(a, b), c)),
    ("a -> b | c", Implies(a, Or(b, c))),
    ("a | b -> c", Implies(Or(a, b), c)),
    ("a <-> b -> c", Equiv(a, Implies(b, c))),
    ("a -> b <-> c", Implies(a, Equiv(b, c))),
    ("a xor b | c", Or(Xor(a, b), c)),
    ("a xor b & c", Xor(a, And(b, c))),
    ("a xor b xor c", Xor(Xor(a, b), c)),
    ("!a & b", And(Not(a), b)),
    ("!(a & b)", Not(And(a, b))),
    ("G F a -> F G b", Implies(Always(Eventually(a)), Eventually(Always(b)))),
    ("[]<>a && <>[]b", And(Always(Eventually(a)), Eventually(Always(b)))),
    ("a U (b U c)", Until(a, Until(b, c))),
    ("(a U b) U c", Until(Until(a, b), c)),
]


@pytest.mark.parametrize("text,expected", PRECEDENCE, ids=[s for s, _ in PRECEDENCE])
def test_precedence(text, expected):
    assert parse(text) is expected


ERRORS = [
    # (text, position, fragment of the message)
    ("", 0, "empty formula"),
    ("   ", 0, "empty formula"),
    ("(a & b", 0, "unmatched '('"),
    ("G ((a) U b", 2, "unmatched '('"),
    ("a & b)", 5, "unmatched ')'"),
    ("(a))", 3, "unmatched ')'"),
    ("a # b", 2, "unexpected character '#'"),
    ("a & 2", 4, "unexpected character '2'"),
    ("a = b", 2, "unexpected character '='"),
    ("G (a U )", 7, "expected a formula after 'U'"),
    ("a U", 3, "expected a formula after 'U'"),
    ("a & & b", 4, "expected a formula after '&'"),
    ("!", 1, "expected a formula after '!'"),
    ("()", 1, "expected a formula after '('"),
    ("U a", 0, "expected a formula before 'U'"),
    ("a b", 2, "unexpected 'b' after a complete formula"),
    ("G a F b", 4, "unexpected 'F' after a complete formula"),
    ("(a) (b)", 4, "unexpected '(' after a complete formula"),
    ('a & "b', 4, "unterminated quoted proposition"),
    ('""', 0, "empty quoted proposition"),
]


@pytest.mark.parametrize("text,position,message", ERRORS, ids=[repr(e[0]) for e in ERRORS])
def test_error(text, position, message):
    with pytest.raises(LtlSyntaxError) as info:
        parse(text)
    err = info.value
    assert err.position == position
    assert message in err.reason
    assert err.text == text
    rendered = str(err)
    assert f"at column {position + 1}" in rendered
    assert rendered.splitlines()[-1] == "    " + " " * position + "^"


def test_syntax_error_is_value_error():
    with pytest.raises(ValueError):
        parse("a &")


@pytest.mark.parametrize("text", [
    "(" * 2000 + "a" + ")" * 2000,
    "!" * 2000 + "a",
    "X " * 2000 + "a",
    " -> ".join(["a"] * 2000),
    " xor ".join(["a", "b"] * 1000),
    "(" * 2000 + "a",
], ids=["parens", "nots", "nexts", "implies-chain", "xor-chain", "unbalanced"])
def test_deep_nesting_never_overflows(text):
    try:
        f = parse(text)
    except LtlSyntaxError as err:
        assert "nested too deeply" in err.reason or "unmatched" in err.reason
    else:
        str(f)  # printable: within the library's recursion budget


def test_max_depth_is_accepted():
    f = parse("X " * MAX_DEPTH + "a")
    assert f.size == MAX_DEPTH + 1
    assert parse(str(f)) is f
    with pytest.raises(LtlSyntaxError, match="nested too deeply"):
        parse("X " * (MAX_DEPTH + 1) + "a")


def test_parse_is_cached_and_accepts_formulas():
    f = parse("G (a -> F b)")
    assert parse("G (a -> F b)") is f
    assert parse(f) is f
    with pytest.raises(TypeError):
        parse(3)


@settings(max_examples=300, deadline=None)
@given(formulas(props=("a", "b", "Room1", "X1", "my prop"), max_depth=5))
def test_round_trip_spot(f):
    assert parse(str(f)) is f


@settings(max_examples=200, deadline=None)
@given(formulas(max_depth=5, ops=SPIN_OPS))
def test_round_trip_spin(f):
    assert parse(f.to_str("spin")) is f


_FUZZ_ALPHABET = st.sampled_from(list("abFGXURWMV!~&|^-<>=[]()\"\\ 01_2é\t") + ["xor", "true", "->", "<->", "&&"])


@settings(max_examples=400, deadline=None)
@given(st.lists(_FUZZ_ALPHABET, max_size=20).map("".join))
def test_fuzz_only_syntax_errors(text):
    """Any text parses or raises LtlSyntaxError with a position inside (or just after) it."""
    try:
        f = parse(text)
    except LtlSyntaxError as err:
        assert 0 <= err.position <= len(text)
    else:
        assert parse(str(f)) is f
