"""Hostile input for the logic package (issue 8): fuzzing and the reported cases.

Fuzz tests assert "returns a result or raises only LtlEnvsError subclasses" for the parser,
the HOA reader and the never-claim reader, on arbitrary text and on mutations of valid
files. Heavy cases run with small explicit budgets so that they stay quick.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from ltl_envs.errors import (AutomatonFormatError, LtlEnvsError, LtlSyntaxError, ParameterError,
                             ResourceLimitError)
from ltl_envs.logic import evaluate, from_hoa, from_never_claim, parse, to_hoa, to_never_claim, translate
from ltl_envs.logic import formula as F
from ltl_envs.logic.buchi import Buchi
from ltl_envs.logic.guards import MAX_GUARD_CUBES, TRUE_GUARD, guard_implies, is_tautology
from ltl_envs.logic.translate import cache_clear

FUZZ = settings(max_examples=150, deadline=2000, suppress_health_check=[HealthCheck.too_slow])

_SEEDS_LTL = ["G F a & F G !b", "a U (b R X c)", "[]<>a && !(b U c)", "(a -> X b) W c", "F (r4.u & G !o)"]
_VALID_HOA = to_hoa(translate("G F a & F b"))
_VALID_NEVER = to_never_claim(translate("G (a -> F b)"))


def _call(fn, text, **kw):
    try:
        return fn(text, **kw)
    except LtlEnvsError:
        return None


def _mutate(base: str):
    """Strategy: a valid text with a slice deleted, duplicated or replaced by random text."""
    n = len(base)
    return st.tuples(st.integers(0, n), st.integers(0, n), st.sampled_from(["del", "dup", "sub"]),
                     st.text(max_size=12)).map(lambda t: _apply(base, *t))


def _apply(base, i, j, how, junk):
    i, j = min(i, j), max(i, j)
    if how == "del":
        return base[:i] + base[j:]
    if how == "dup":
        return base[:j] + base[i:j] + base[j:]
    return base[:i] + junk + base[j:]


_TOKENS = st.sampled_from(list("()!&|") + ["U", "R", "W", "M", "X", "F", "G", "[]", "<>", "->", "<->",
                                           " ", "a", "b", "true", "false", "&&", "||", '"q r"', "1"])


@FUZZ
@given(st.one_of(st.text(max_size=40), st.lists(_TOKENS, max_size=30).map("".join),
                 st.sampled_from(_SEEDS_LTL).flatmap(_mutate)))
def test_parser_fuzz(text):
    f = _call(parse, text)
    if f is not None:
        assert parse(str(f)) is f
        _call(translate, f, max_states=500, timeout=2)


@FUZZ
@given(st.one_of(st.text(max_size=80), _mutate(_VALID_HOA)))
def test_hoa_reader_fuzz(text):
    _call(from_hoa, text, max_states=500, timeout=2)


@FUZZ
@given(st.one_of(st.text(max_size=80), _mutate(_VALID_NEVER)))
def test_never_reader_fuzz(text):
    _call(from_never_claim, text, max_states=500, timeout=2)


# ---- budgets ---------------------------------------------------------------------------------
def test_many_eventualities_refused_by_small_budget():
    cache_clear()
    f = " & ".join(f"F p{i}" for i in range(1, 15))
    with pytest.raises(ResourceLimitError) as e:
        translate(f, max_states=200)
    assert e.value.limit == "max_states" and e.value.value == 200 and e.value.reached > 200
    assert "max_states" in str(e.value)
    with pytest.raises(ResourceLimitError) as e:
        translate(f, timeout=0.05)
    assert e.value.limit == "timeout"


def test_f_or_g_ten_refused_by_small_budget():
    cache_clear()
    with pytest.raises(ResourceLimitError):
        translate(" & ".join(f"(F p{i} | G q{i})" for i in range(10)), max_states=300)


def test_budget_failure_is_not_cached_and_cache_ignores_budget():
    cache_clear()
    f = "F a & F b & F c & F d"
    with pytest.raises(ResourceLimitError):
        translate(f, max_states=3)
    a = translate(f)  # computed now, not a cached failure
    assert a.accepts([], [{"a", "b", "c", "d"}]) and not a.accepts([], [{"a", "b", "c"}])
    assert translate(f, max_states=1) is a  # a cached result is returned whatever the budget


def test_budget_keywords_validated():
    with pytest.raises(ParameterError):
        translate("F a", max_states=0)
    with pytest.raises(ParameterError):
        translate("F a", timeout=-1)


def test_small_eventualities_still_right_under_default_budget():
    cache_clear()
    a = translate(" & ".join(f"F p{i}" for i in range(5)))
    every = {f"p{i}" for i in range(5)}
    assert a.accepts([], [every]) and not a.accepts([], [every - {"p3"}])


# ---- depth and width ------------------------------------------------------------------------
def test_thousand_propositions():
    props = [f"p{i}" for i in range(1000)]
    guard = tuple((1 << i, 0) for i in range(1000))  # p0 | ... | p999 misses the empty letter
    assert is_tautology(guard) is False
    assert is_tautology(guard + ((0, (1 << 1000) - 1),))  # ... | (!p0 & ... & !p999)
    a = translate("F(" + " & ".join(props) + ")")
    assert a.accepts([], [set(props)]) and not a.accepts([], [set(props[1:])])


def test_deep_next_chain_raises_family_error():
    f = F.Ap("a")
    for _ in range(20_000):
        f = F.Next(f)
    assert f.depth == 20_000 and f.size == 20_001 and f.props == {"a"}
    assert evaluate(F.Next(F.Next(F.Ap("a"))), [set(), set()], [{"a"}])
    for call in (str, lambda g: g.nnf(), lambda g: g.negate(), translate, lambda g: g.syntactic_class,
                 lambda g: g.to_str("spin")):
        with pytest.raises(ParameterError):
            call(f)
    assert "depth" in repr(f)
    with pytest.raises(LtlSyntaxError):
        parse("X " * 20_000 + "a")


@pytest.mark.parametrize("op", ["X", "U", "<->", "xor", "W", "G|", "F&"])
def test_every_walk_works_at_max_depth(op):
    f = F.Ap("p0")
    while True:
        q = F.Ap(f"p{f.depth % 3 + 1}")
        g = {"X": lambda: F.Next(f), "U": lambda: F.Until(q, f), "<->": lambda: F.Equiv(q, f),
             "xor": lambda: F.Xor(f, q), "W": lambda: F.WeakUntil(f, q),
             "G|": lambda: F.Always(F.Or(f, q)), "F&": lambda: F.Eventually(F.And(f, q))}[op]()
        if g.depth > F.MAX_DEPTH:
            break
        f = g
    assert parse(str(f)) is f
    f.nnf(), f.negate(), f.to_str("spin"), f.syntactic_classes
    try:  # xor, <-> chains are parity functions (exponential DNFs): a budget error is fine
        a = translate(f, max_states=2000, timeout=2)
    except ResourceLimitError:
        assert op in ("xor", "<->", "W")  # nested W: large automata, refused by the budget
        return
    word = ([{"p1", "p2"}], [{"p0", "p3"}, set()])
    assert a.accepts(*word) == evaluate(f, *word)


# ---- readers ---------------------------------------------------------------------------------
def _hoa(body_guard: str, n_ap: int) -> str:
    aps = " ".join(f'"p{i}"' for i in range(n_ap))
    return (f"HOA: v1\nStates: 1\nStart: 0\nAP: {n_ap} {aps}\nAcceptance: 1 Inf(0)\n--BODY--\n"
            f"State: 0 {{0}}\n[{body_guard}] 0\n--END--\n")


def test_hoa_huge_state_count_refused_at_once():
    with pytest.raises(AutomatonFormatError, match="line 2"):
        from_hoa("HOA: v1\nStates: 1000000000\nAcceptance: 1 Inf(0)\n--BODY--\n--END--\n")
    with pytest.raises(AutomatonFormatError):
        from_hoa("HOA: v1\nStart: 0\nAcceptance: 1 Inf(0)\n--BODY--\nState: 0\n[t] 99999999\n--END--\n")
    with pytest.raises(ResourceLimitError) as e:
        from_hoa("HOA: v1\nStates: 50\nStart: 0\nAcceptance: 1 Inf(0)\n--BODY--\n" + " " * 60 + "--END--\n",
                 max_states=10)
    assert e.value.limit == "max_states"


def test_negated_pairs_guard_bounded():
    with pytest.raises(ResourceLimitError) as e:
        from_hoa(_hoa("!(" + " | ".join(f"{2 * i}&{2 * i + 1}" for i in range(14)) + ")", 28))
    assert e.value.limit == "guard cubes" and e.value.value == MAX_GUARD_CUBES
    with pytest.raises(ResourceLimitError):
        from_never_claim("never {\naccept_init:\n\tif\n\t:: !(" +
                         " || ".join(f"(p{2 * i} && p{2 * i + 1})" for i in range(14)) +
                         ") -> goto accept_init\n\tfi;\n}\n")
    # a small instance is complemented correctly (checked letter by letter)
    a = from_hoa(_hoa("!(0&1 | 2&3)", 4))
    for letter in range(16):
        want = not ((letter & 3) == 3 or (letter & 12) == 12)
        assert a.accepts([], [{f"p{i}" for i in range(4) if letter >> i & 1}]) == want


def test_wide_disjunction_read():
    a = from_hoa(_hoa(" | ".join(str(i) for i in range(1500)), 1500))
    assert a.accepts([], [{"p1499"}]) and not a.accepts([], [set()])
    b = from_never_claim("never {\naccept_init:\n\tif\n\t:: (" + " || ".join(f"p{i}" for i in range(1500))
                         + ") -> goto accept_init\n\tfi;\n}\n")
    assert b.accepts([], [{"p7"}]) and not b.accepts([], [set()])


@pytest.mark.parametrize("dup", ["States: 1", "AP: 1 \"a\"", "Acceptance: 1 Inf(0)", "Start: 0"])
def test_hoa_duplicate_headers(dup):
    text = f"HOA: v1\nStates: 1\nStart: 0\nAP: 1 \"a\"\nAcceptance: 1 Inf(0)\n{dup}\n--BODY--\nState: 0 {{0}}\n[t] 0\n--END--\n"
    with pytest.raises(AutomatonFormatError, match="line 6"):
        from_hoa(text)


def test_hoa_duplicate_state_block():
    with pytest.raises(AutomatonFormatError, match="line 8.*line 6"):
        from_hoa("HOA: v1\nStates: 1\nStart: 0\nAcceptance: 1 Inf(0)\n--BODY--\nState: 0 {0}\n[t] 0\n"
                 "State: 0\n[f] 0\n--END--\n")


@pytest.mark.parametrize("name", ["x) -> goto accept_init\n\t:: (1", "has space", "a-b", "goto", "if",
                                  'q"', "a.", "r4.if"])
def test_never_claim_refuses_hostile_names(name):
    a = Buchi((name, "b"), [[(0, ((1, 0),)), (1, ((2, 0),))], [(1, TRUE_GUARD)]], [0], [1])
    with pytest.raises(ParameterError, match="Promela"):
        to_never_claim(a)
    assert from_hoa(to_hoa(a)).ap == (name, "b") or sorted(from_hoa(to_hoa(a)).ap) == sorted((name, "b"))


def test_never_claim_round_trip_dotted_names():
    a = translate("G F r4.u & G (r4.u -> X !r1.v_2)")
    back = from_never_claim(to_never_claim(a))
    assert back.ap == a.ap == ("r1.v_2", "r4.u")
    for word in (([], [{"r4.u"}, set()]), ([], [{"r4.u", "r1.v_2"}, set()]), ([], [set()])):
        assert back.accepts(*word) == a.accepts(*word)
    assert guard_implies(((1, 0),), ((1, 0),))


def test_deeply_nested_labels_refused_with_the_line():
    deep = "!(" * 5000 + "0" + ")" * 5000
    with pytest.raises(AutomatonFormatError, match="line 8.*deep"):
        from_hoa(_hoa(deep, 1))
    with pytest.raises(AutomatonFormatError, match="line 4.*deep"):
        from_never_claim("never {\naccept_init:\n\tif\n\t:: " + "!(" * 5000 + "a" + ")" * 5000
                         + " -> goto accept_init\n\tfi;\n}\n")
    a = from_hoa(_hoa("!(" * 31 + "0" + ")" * 31, 1))  # 31 negations: p0 must be false
    assert a.accepts([], [set()]) and not a.accepts([], [{"p0"}])


def test_never_claim_state_budget():
    states = "".join(f"T{i}:\n\tif\n\t:: (a) -> goto T{(i + 1) % 30}\n\tfi;\n" for i in range(30))
    with pytest.raises(ResourceLimitError) as e:
        from_never_claim("never {\n" + states + "}\n", max_states=10)
    assert e.value.limit == "max_states"
    assert from_never_claim("never {\n" + states + "}\n").n_states == 30
