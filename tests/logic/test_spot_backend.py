"""``translate(..., backend="spot")``: Spot's automaton in our ``Buchi``, with the own backend's
conventions (``ap``, initial state 0), budgets, caching and errors. Skipped without spottl (it is
in the dev extra); the missing-extra error is tested with the module hidden."""

from __future__ import annotations

import importlib
import random
import sys

import pytest

from ltl_envs.errors import MissingDependencyError, ParameterError, ResourceLimitError
from ltl_envs.logic.evaluate import evaluate
from ltl_envs.logic.parse import parse
from ltl_envs.logic.translate import BACKENDS, translate

T = importlib.import_module("ltl_envs.logic.translate")

needs_spot = pytest.mark.skipif(importlib.util.find_spec("spot") is None, reason="spottl not installed")

# every operator spelling of ours and names that Spot's parser would need quoted
SYNTAX = [
    "p V q", "[] (a -> <> b)", "<>[] a && []<> b", "a <-> X b", "a xor b", "a W b", "a M b",
    "a => b", "a <=> b", "!(a U b) R c", "true U a", "false R a", "G true", "F false", "1 U a",
    "G(r1.a -> F r2.b)", '"b c" U "x\\"y"', "F(room_1.goal & X !r1.hold)", "GF a & F G !a",
    "X X X a | (b U (c U d))", "(a & !a) | G b",
]


def _lassos(props, rng, n=80):
    for _ in range(n):
        d = rng.choice((0.2, 0.5, 0.8))
        yield ([{p for p in props if rng.random() < d} for _ in range(rng.randint(0, 4))],
               [{p for p in props if rng.random() < d} for _ in range(rng.randint(1, 4))])


def test_backends_listed():
    assert BACKENDS == ("own", "spot")


def test_unknown_backend_is_a_parameter_error():
    with pytest.raises(ParameterError, match="backend must be one of 'own', 'spot'"):
        translate("F a", backend="ltl2ba")


def test_missing_spot_is_one_line_naming_the_extra(monkeypatch):
    T.cache_clear()
    monkeypatch.setitem(sys.modules, "spot", None)  # import spot -> ImportError
    with pytest.raises(MissingDependencyError) as err:
        translate("G F missing_spot", backend="spot")
    msg = str(err.value)
    assert "\n" not in msg and 'pip install "ltl-envs[spot]"' in msg
    assert isinstance(err.value, ImportError)
    assert translate("G F missing_spot").n_states == 2  # the own backend needs nothing


@needs_spot
@pytest.mark.parametrize("text", SYNTAX)
def test_syntax_reaches_spot_unchanged(text):
    f = parse(text)
    a = translate(f, backend="spot")
    assert a.ap == tuple(sorted(f.props)) == translate(f).ap
    assert a.initial == frozenset({0}) and a.formula == str(f)
    rng = random.Random(text)
    for prefix, cycle in _lassos(sorted(f.props), rng):
        assert a.accepts(prefix, cycle) == evaluate(f, prefix, cycle), (text, prefix, cycle)


@needs_spot
def test_ap_keeps_propositions_spot_drops():
    a = translate("a | (b & G c & F !c)", backend="spot")
    assert a.ap == ("a", "b", "c")
    assert a.accepts([], [{"a"}]) and not a.accepts([], [{"b", "c"}])


@needs_spot
def test_state_based_buchi_with_named_states():
    a = translate("G F a & G F b & G F c & G !d", backend="spot")
    assert a.names[0] in ("T0_init", "accept_init")
    assert a.is_deterministic and a.n_states == 4  # Spot's "sbacc" automaton
    assert a.accepts([], [{"a"}, {"b"}, {"c"}]) and not a.accepts([], [{"a", "b", "c", "d"}])


@needs_spot
def test_cache_keyed_by_backend():
    T.cache_clear()
    own, spot = translate("a U (b U c)"), translate("a U (b U c)", backend="spot")
    assert own is not spot
    assert translate("a U (b U c)", backend="spot") is spot and translate("a U (b U c)") is own
    assert translate("a U (b U c)", backend="spot", simplify=False) is spot  # Spot rewrites anyway


@needs_spot
def test_budgets_as_in_the_own_backend():
    T.cache_clear()
    f = "G F a & G F b & G F c & G F d"
    for backend in BACKENDS:
        with pytest.raises(ResourceLimitError) as err:
            translate(f, backend=backend, max_states=2)
        assert err.value.limit == "max_states" and "translate(..., max_states=...)" in str(err.value)
        with pytest.raises(ParameterError):
            translate(f, backend=backend, timeout=0)
    with pytest.raises(ResourceLimitError) as err:
        translate("G(a -> X(b U (c & X F d)))", backend="spot", timeout=1e-9)
    assert err.value.limit == "timeout"
    assert translate(f, backend="spot").n_states == 5  # a refused translation is not cached


@needs_spot
def test_empty_and_universal():
    f, t = translate("G a & F !a", backend="spot"), translate("F(a -> G a)", backend="spot")
    assert f.is_empty and f.n_states == 1 and not f.accepting
    assert t.n_states == 1 and 0 in t.universal


def test_the_hostile_suite_runs_its_translator_cases_under_both_backends():
    """benchmarks/suites/hostile: each ``translate`` case (and one ``ltl-envs translate`` case) is
    listed again with entry point ``... backend=spot``, the same case function run with
    ``backend="spot"``; the whole suite runs in CI (tests/test_hostile_suite.py), so the budgets and
    errors of both backends are checked on the same inputs in the same limited children."""
    from benchmarks.suites.hostile import runner

    entries = {(n, e) for n, e, _ in runner.CASES}
    python_cases = [(n, e) for n, e in entries if e == "translate" and not n.startswith("BLAS")]
    assert len(python_cases) >= 6
    for name, entry in python_cases:
        assert (name, "translate backend=spot") in entries, name
    assert any(e == "ltl-envs translate backend=spot" for _, e in entries)
    twin = next(fn for n, e, fn in runner.CASES if e == "ltl-envs translate backend=spot")
    assert twin(None)[-2:] == ["--backend", "spot"]


@needs_spot
@pytest.mark.parametrize("backend", BACKENDS)
def test_hostile_errors_are_the_same(backend):
    from ltl_envs.errors import LtlSyntaxError
    from ltl_envs.logic import formula as F

    with pytest.raises(LtlSyntaxError):
        translate("G (a &", backend=backend)
    deep = F.Ap("p")
    for _ in range(F.MAX_DEPTH + 1):
        deep = F.Next(deep)
    with pytest.raises(ParameterError, match="nested"):
        translate(deep, backend=backend)
    with pytest.raises(ParameterError):
        translate("F a", backend=backend, max_states=0)
    a = translate("G (" + " | ".join(f"p{i}" for i in range(1500)) + ")", backend=backend)
    assert a.accepts([], [{"p7"}]) and not a.accepts([], [set()]) and len(a.ap) == 1500


@pytest.mark.parametrize("backend", ["own", pytest.param("spot", marks=needs_spot)])
def test_a_bad_budget_is_refused_even_for_a_cached_formula(backend):
    translate("F a", backend=backend)  # now cached
    with pytest.raises(ParameterError, match="max_states"):
        translate("F a", backend=backend, max_states=0)
    with pytest.raises(ParameterError, match="timeout"):
        translate("F a", backend=backend, timeout=-1.0)
