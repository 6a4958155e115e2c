"""Tests of ltl_envs.envs.monitor (and its exactness test, ltl_envs.envs.exactness) against the reference LTL semantics (ltl_envs.logic.evaluate).

Bad / good prefixes are checked against brute force over short lasso continuations, and the
exactness flag against brute-force search for a lasso that the subset automaton accepts but the
formula rejects.
"""

from __future__ import annotations

import itertools
import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.logic.strategies import formulas, lassos

from ltl_envs.envs.exactness import (subset_automaton, subset_exactness, tracker_table, tracking_automaton,
                                     tracking_exactness)
from benchmarks.data import corpus_path
from ltl_envs.envs.monitor import Monitor, Verdict
from ltl_envs.errors import ParameterError, ResourceLimitError, UnknownPropositionError
from ltl_envs.logic.guards import label_mask
from ltl_envs.logic.formula import Always, And, Ap, Eventually
from ltl_envs.logic.buchi import Buchi
from ltl_envs.logic.guards import TRUE_GUARD

# through the package's cache: ltl_envs.logic.parse is both a module and a function
from ltl_envs.logic import evaluate, parse, translate

AP = ("a", "b")
LETTERS = [frozenset(p for p, bit in zip(AP, bits) if bit) for bits in itertools.product((0, 1), repeat=2)]
# continuations u·v^ω with |u| <= 1 and 1 <= |v| <= 2: enough for the small formulas below
CONTINUATIONS = [(list(u), list(v)) for nu in (0, 1) for u in itertools.product(LETTERS, repeat=nu)
                 for nv in (1, 2) for v in itertools.product(LETTERS, repeat=nv)]
PREFIXES = [list(w) for n in (1, 2, 3) for w in itertools.product(LETTERS, repeat=n)]

FORMULAS = ["G !a", "F a & G !b", "F a", "G F a", "a U b", "F (a & F b)", "G (a -> F b)", "X a",
            "F G a", "G F a & G F b", "!a U (b & X b)", "G (a -> X !a)"]


def _letters(m: Monitor, word) -> list[int]:
    return [m.letter(x) for x in word]


def _run(m: Monitor, word) -> Verdict:
    v = m.reset(word[0])
    for x in word[1:]:
        v = m.advance(x)
    return v


def _monitor_accepts(m: Monitor, prefix, cycle) -> bool:
    """Whether the subset automaton (as the monitor runs it) accepts prefix·cycle^ω."""
    word = list(prefix) + list(cycle)
    v = m.reset(word[0])
    seen: dict[tuple[int, int], int] = {}
    history: list[bool] = []
    pos = 0  # index of the letter just read
    while True:
        if pos >= len(prefix):
            key = (v.index, (pos - len(prefix)) % len(cycle))
            if key in seen:
                return any(history[seen[key]:])
            seen[key] = len(history)
        history.append(v.accepting)
        pos += 1
        letter = word[pos] if pos < len(word) else cycle[(pos - len(prefix)) % len(cycle)]
        v = m.advance(letter)


# ---- bad and good prefixes ----------------------------------------------------------------------
@pytest.mark.parametrize("text", FORMULAS, ids=FORMULAS)
def test_violation_exactly_on_bad_prefixes(text):
    f = parse(text)
    m = Monitor(translate(f), AP, exact=None)
    for w in PREFIXES:
        v = _run(m, w)
        extendable = any(evaluate(f, w + u, c) for u, c in CONTINUATIONS)
        assert v.violation == (not extendable), (text, [sorted(x) for x in w])
        assert v.violation == (not v.states)


@pytest.mark.parametrize("text", FORMULAS, ids=FORMULAS)
def test_satisfaction_only_on_good_prefixes(text):
    f = parse(text)
    m = Monitor(translate(f), AP, exact=None)
    for w in PREFIXES:
        if _run(m, w).satisfied:
            assert all(evaluate(f, w + u, c) for u, c in CONTINUATIONS), (text, [sorted(x) for x in w])


@pytest.mark.parametrize("text,word,violation,satisfied", [
    ("G !a", [set(), {"a"}], True, False),
    ("G !a", [set(), {"b"}, set()], False, False),
    ("F a & G !b", [set(), {"b"}], True, False),
    ("F a & G !b", [{"a"}], False, False),
    ("F a & G !b", [{"a"}, {"a", "b"}], True, False),
    ("F a", [{"b"}, set(), {"b"}], False, False),
    ("F a", [{"b"}, {"a"}], False, True),
    ("F a", [{"a", "b"}], False, True),
    ("G F a", [{"a"}, {"a"}, {"a"}], False, False),
    ("a U b", [{"a"}, set()], True, False),
    ("a U b", [{"a"}, {"b"}], False, True),
], ids=lambda x: str(x) if not isinstance(x, list) else "-".join("".join(sorted(s)) or "_" for s in x))
def test_scripted_verdicts(text, word, violation, satisfied):
    m = Monitor(translate(text), AP)
    v = _run(m, word)
    assert (v.violation, v.satisfied) == (violation, satisfied)


def test_violation_is_absorbing():
    m = Monitor(translate("G !a"), AP)
    assert _run(m, [{"a"}]).violation
    for x in LETTERS:
        assert m.advance(x).violation


# ---- accepting visits -----------------------------------------------------------------------------
@pytest.mark.parametrize("text,word,expected", [
    ("G F a", [set(), {"a"}, set(), {"a"}, {"a"}, {"b"}], 3),          # one visit per 'a'
    ("G F a", [{"b"}] * 5, 0),
    ("G (a -> F b)", [{"a"}, set(), {"b"}, set(), {"a", "b"}], None),  # counted against the automaton
], ids=["GFa-three", "GFa-none", "response"])
def test_accepting_visit_counts(text, word, expected):
    b = translate(text)
    m = Monitor(b, AP)
    verdicts = [m.reset(word[0])] + [m.advance(x) for x in word[1:]]
    count = sum(v.accepting for v in verdicts)
    # reference: replay Post by hand, straight from the automaton's edges
    s = set(b.initial)
    ref = 0
    for x in word:
        mask = b.label(x)
        s = {t for q in s for t, g in b.edges[q] if any(mask & p == p and not mask & n for p, n in g)} & b.live
        ref += bool(s & b.accepting)
    assert count == ref
    if expected is not None:
        assert count == expected


# ---- exactness ----------------------------------------------------------------------------------
def _counterexample(m: Monitor, f) -> tuple | None:
    """A short lasso on which the monitor's accepting visits recur but the formula fails, or
    the other way round, if any."""
    for nu in (0, 1, 2):
        for u in itertools.product(LETTERS, repeat=nu):
            for nv in (1, 2, 3):
                for v in itertools.product(LETTERS, repeat=nv):
                    word_u, word_v = list(u), list(v)
                    if _monitor_accepts(m, word_u, word_v) != evaluate(f, word_u, word_v):
                        return word_u, word_v
    return None


@pytest.mark.parametrize("tracking", ["subset", "breakpoint"])
def test_fg_is_inexact(tracking):
    # F G p has no deterministic Büchi automaton, and the subset automaton is one: it must accept
    # more than F G p (here (p !p)^ω, which keeps the subset {q0, q1} recurring), so subset
    # tracking over-counts accepting visits and the emptiness test must say so.
    # The same holds for any deterministic tracker, so breakpoint tracking cannot be exact either.
    # Breakpoint tracking ignores the state waiting to guess the point from which a holds
    # forever (its SCC has no accepting cycle), so it errs the same way on (a a !a)^ω: each
    # second a of a block is a breakpoint, though a never holds forever.
    f = parse("F G a")
    m = Monitor(translate(f), AP, tracking=tracking)
    assert m.exact is False
    p, np_ = {"a"}, set()
    if tracking == "subset":
        witness = ([], [p, np_])
        assert _monitor_accepts(m, *witness) is True and evaluate(f, *witness) is False
    else:
        witness = ([], [p, p, np_])
        assert _monitor_accepts(m, *witness) is True and evaluate(f, *witness) is False
        assert _monitor_accepts(m, [], [p]) is True  # and a^ω is rewarded, as it should be
    found = _counterexample(m, f)
    assert found is not None and _monitor_accepts(m, *found) != evaluate(f, *found)


@pytest.mark.parametrize("text", ["F a", "F (a & F b)", "a U b", "F a & F b", "!a U b"])
def test_cosafe_tasks_are_exact(text):
    f = parse(text)
    m = Monitor(translate(f), AP)
    assert m.exact is True
    assert _counterexample(m, f) is None


@pytest.mark.parametrize("tracking", ["subset", "breakpoint", "auto"])
@pytest.mark.parametrize("text", FORMULAS, ids=FORMULAS)
def test_exact_flag_agrees_with_brute_force(text, tracking):
    # exact is True iff the tracker's language is the formula's; brute force over short lassos
    # finds a witness when it is not (these small automata need no longer ones)
    f = parse(text)
    m = Monitor(translate(f), AP, tracking=tracking)
    witness = _counterexample(m, f)
    assert m.exact is (witness is None), (text, m.tracking, witness)
    if witness is not None:
        assert _monitor_accepts(m, *witness) != evaluate(f, *witness)


def test_gf_conjunction_deterministic_automaton_is_exact():
    # GF a & GF b with the deterministic automaton "wait for a, then for b": exact. (Whether the
    # translator's automaton is exact depends on its shape; test_exact_flag_agrees_with_brute_force
    # checks that the flag tells the truth for it.)
    A, B, nA, nB = (1, 0), (2, 0), (0, 1), (0, 2)
    edges = [
        [(0, (nA,)), (1, ((1, 2),)), (2, ((3, 0),))],   # q0: waiting for a
        [(1, (nB,)), (2, (B,))],                         # q1: waiting for b
        [(0, (nA,)), (1, ((1, 2),)), (2, ((3, 0),))],   # q2: accepting, then wait for a again
    ]
    det = Buchi(AP, edges, [0], [2], formula="G F a & G F b")
    assert det.is_deterministic
    m = Monitor(det)
    assert m.exact is True
    assert _counterexample(m, parse("G F a & G F b")) is None
    assert subset_exactness(det, None) is True  # deterministic: exact even without a formula
    del A, B


def _nondeterministic_gf_a_gf_b() -> Buchi:
    """A hand-built nondeterministic automaton of G F a & G F b (so the test below never depends on
    the translator's shape): q1 waits for a and q2 for b, each with a true self-loop, q0 accepts."""
    A, B = ((1, 0),), ((2, 0),)
    edges = [
        [(1, TRUE_GUARD)],                 # q0: accepting, then wait for a again
        [(1, TRUE_GUARD), (2, A)],         # q1: waiting for a (the true self-loop keeps it in S_t)
        [(2, TRUE_GUARD), (0, B)],         # q2: waiting for b
    ]
    return Buchi(AP, edges, [1], [0], formula="G F a & G F b")


def test_gf_conjunction_needs_breakpoints():
    # a nondeterministic G F a & G F b: a state waiting for one letter stays in S_t (a true
    # self-loop), so under subset tracking the other letter alone keeps counting visits (a·b^ω) ...
    f = parse("G F a & G F b")
    b = _nondeterministic_gf_a_gf_b()
    assert not b.is_deterministic
    assert all(b.accepts(u, v) == evaluate(f, u, v) for u, v in CONTINUATIONS)  # it is the formula's automaton
    sub = Monitor(b, AP, tracking="subset")
    a_, b_ = {"a"}, {"b"}
    witness = _counterexample(sub, f)
    assert sub.exact is False and witness is not None
    assert _monitor_accepts(sub, *witness) and not evaluate(f, *witness)
    assert _monitor_accepts(sub, [a_], [b_])  # one a, then only b: subset tracking still visits
    # ... breakpoint tracking needs a visit of F on every tracked run between two visits: exact
    bp = Monitor(b, AP)
    assert (bp.tracking, bp.exact) == ("breakpoint", True)
    assert not _monitor_accepts(bp, *witness)
    assert not _monitor_accepts(bp, [a_], [b_]) and not _monitor_accepts(bp, [b_], [a_])
    assert _monitor_accepts(bp, [], [a_, b_])
    assert _counterexample(bp, f) is None
    # the translator's automaton, whatever its shape, gets an exact tracker for this task
    assert Monitor(translate(f), AP).exact is True


def test_tracker_budget_raises_resource_limit():
    # a formula no other test translates, so the exactness cache cannot answer first
    b = translate("F G (a | X b)")
    assert not b.is_deterministic
    with pytest.raises(ResourceLimitError, match="max_states=1") as e:
        subset_automaton(b, max_states=1)
    assert (e.value.limit, e.value.value, e.value.reached) == ("max_states", 1, 2)
    with pytest.raises(ResourceLimitError, match=r"Monitor\(\.\.\., max_states=\.\.\.\)"):
        Monitor(b, max_states=1)
    with pytest.raises(ResourceLimitError, match="max_product=2") as e:
        Monitor(translate("F G (b | X a)"), max_product=2)
    assert e.value.limit == "max_product"


def test_live_tracker_budget():
    # without the exactness test the interned tracker states are bounded too: G F a under subset
    # tracking visits Q_0, {q0} and {q0, q1}-like sets; a budget of 1 allows Q_0 and one more
    m = Monitor(translate("G F a"), AP, exact=None, max_states=1)
    m.reset(set())
    with pytest.raises(ResourceLimitError, match="max_states=1"):
        for x in [{"a"}, set(), {"a"}, {"b"}]:
            m.advance(x)


@pytest.mark.parametrize("k", [8, 9, 10])
def test_default_budgets_allow_the_builtin_sizes(k):
    # the repro (eight recurrence conjuncts) and beyond. Before the fix the exactness
    # tracker had no accepting states (letter classes split per target, not per (source, target)
    # transition); before the tabulated construction k = 9, 10 took minutes
    text = " & ".join(f"G F p{i}" for i in range(k))
    b = translate(text, deterministic=False)  # the nondeterministic automaton: breakpoint tracking
    m = Monitor(b)
    assert (m.tracking, m.exact, m.exact_reason) == ("breakpoint", True, None)
    d = tracker_table(b, "breakpoint")  # the exactness test's D, built apart from the monitor
    assert d.accepting.any()
    word = [frozenset({f"p{i}"}) for i in range(k)]
    mask = [label_mask(x, d.ap) for x in word]
    v = m.reset(word[0])
    s = d.step(0, mask[0])
    assert d.accepting[s] == v.accepting and d.keys[s][0] == v.states
    for t in range(1, k * 40):
        v = m.advance(word[t % k])
        s = d.step(s, mask[t % k])
        # D is the monitor, step by step: same S, same marks, same visits
        assert (d.accepting[s], d.keys[s][0], d.keys[s][1]) == (v.accepting, v.states, m.marks()), t
    assert evaluate(parse(text), [], word) and _monitor_accepts(m, [], word)
    assert not _monitor_accepts(m, [], word[:-1]) and not evaluate(parse(text), [], word[:-1])


def test_timeout_falls_back_to_undecided():
    # a formula no other test translates, so the exactness cache cannot answer first
    text = " & ".join(f"G F q{i}" for i in range(9))
    with pytest.warns(RuntimeWarning, match="timeout=0"):
        m = Monitor(translate(text), formula=text, timeout=0)
    assert m.exact is None and "timeout" in m.exact_reason
    assert m.tracking == "subset"
    word = [frozenset({f"q{i}"}) for i in range(9)]
    assert _monitor_accepts(m, [], word)  # the monitor still runs
    with pytest.warns(RuntimeWarning):
        assert Monitor(translate(text), formula=text, tracking="breakpoint", timeout=0).tracking == "breakpoint"
    with pytest.raises(ResourceLimitError, match="timeout") as e:
        tracking_exactness(translate(text), text, tracking="breakpoint", timeout=0)
    assert e.value.limit == "timeout"
    with pytest.raises(ParameterError, match="timeout"):
        Monitor(translate(text), formula=text, timeout=-1)


def test_table_bound_falls_back_to_undecided(monkeypatch):
    # the memory bound of the tabulation (not a keyword): the monitor still constructs
    import ltl_envs.envs.exactness as exactness

    monkeypatch.setattr(exactness, "MAX_TABLE", 16)
    text = "G F r0 & G F r1 & G F (r0 & r2)"  # no other test's formula: not cached
    with pytest.warns(RuntimeWarning, match="MAX_TABLE=16"):
        m = Monitor(translate(text, deterministic=False), formula=text)
    assert m.exact is None and "too large" in m.exact_reason
    with pytest.raises(ResourceLimitError) as e:
        exactness.tracker_table(translate(text, deterministic=False), "breakpoint")
    assert e.value.limit == "max_table"


def test_env_passes_the_monitor_budget_through():
    from ltl_envs.envs.ltl_env import LtlEnv

    # F G p3: no deterministic automaton, so the exactness test runs (and times out)
    task = " & ".join(f"G F p{i}" for i in range(3)) + " & G F (p0 & p1) & F G p3"
    kw = dict(scenario="grid", scenario_kwargs={"n": 3, "n_labels": 4, "seed": 0}, task=task)
    with pytest.warns(RuntimeWarning, match="timeout"):
        env = LtlEnv(**kw, monitor_budget={"timeout": 0})
    _, info = env.reset(seed=0)
    assert info["exact"] is None and "timeout" in env.monitor.exact_reason
    with pytest.raises(ParameterError, match="monitor_budget"):
        LtlEnv(**kw, monitor_budget={"time": 1})
    with pytest.raises(ResourceLimitError, match="max_states=1"):
        LtlEnv(**kw, monitor_budget={"max_states": 1})


def test_exactness_unknown_without_formula():
    b = translate("F G a")
    nf = Buchi(b.ap, [[(t, g) for t, g in out] for out in b.edges], b.initial, b.accepting)
    assert Monitor(nf).exact is None


@pytest.mark.parametrize("tracking", ["subset", "breakpoint"])
@pytest.mark.parametrize("text", FORMULAS, ids=FORMULAS)
def test_tracking_automaton_matches_monitor(text, tracking):
    m = Monitor(translate(text), AP, tracking=tracking, exact=None)
    d = tracking_automaton(m.buchi, tracking)
    assert d.is_deterministic
    for u, v in CONTINUATIONS:
        assert d.accepts(u, v) == _monitor_accepts(m, u, v)


# ---- letters and the hot path -------------------------------------------------------------------
def test_letters_are_remapped_from_the_scenario_order():
    b = translate("F (a & X b)")
    props = ("b", "z", "a")  # scenario order differs from the automaton's ap
    m = Monitor(b, props)
    ref = Monitor(b)
    for w in PREFIXES:
        assert _run(m, [m.letter(x) for x in w]).states == _run(ref, w).states
        assert _run(m, w).states == _run(ref, w).states  # sets are accepted too


def test_memoised_step_returns_the_same_verdict():
    m = Monitor(translate("G F a"), AP)
    v1 = m.reset(1)
    v2 = m.advance(0)
    assert m.reset(1) is v1
    assert m.advance(0) is v2
    assert m.n_tracked >= 3


def test_unknown_propositions():
    with pytest.raises(UnknownPropositionError, match="'b'"):
        Monitor(translate("F a & F b"), ("a", "c"))
    m = Monitor(translate("F a"), ("a",))
    with pytest.raises(UnknownPropositionError, match="'kitchen'"):
        m.advance({"kitchen"})


def test_bad_arguments_raise_family_errors():
    """A bad ``tracking`` and a string label are ParameterErrors (still ValueErrors); an automaton
    proposition missing from the monitor's gets the did-you-mean hint."""
    b = translate("F a")
    for bad in ("subst", None, 3):
        with pytest.raises(ParameterError, match="tracking must be 'auto' or one of"):
            Monitor(b, AP, tracking=bad)
        with pytest.raises(ParameterError, match="tracking must be one of"):
            tracker_table(b, bad)
    m = Monitor(b, AP)
    m.reset(0)
    for call in (m.letter, m.advance, m.reset):
        with pytest.raises(ParameterError, match="not the string 'a'"):
            call("a")
    assert issubclass(ParameterError, ValueError)
    with pytest.raises(UnknownPropositionError, match="did you mean 'a'") as e:
        Monitor(translate("F aa"), ("a", "c"))
    assert "'aa'" in str(e.value)


def test_verdict_fields():
    b = Buchi(("goal",), [[(0, ((0, 1),)), (1, ((1, 0),))], [(1, TRUE_GUARD)]], [0], [1])
    m = Monitor(b)
    v = m.reset(0)
    assert v == Verdict(frozenset({0}), False, False, False, v.index)
    v = m.advance(1)
    assert (v.states, v.violation, v.satisfied, v.accepting) == (frozenset({1}), False, True, True)


# ---- the exactness flag against its definition, on random tasks ------------------------------------
def _is_cosafe(f) -> bool:
    """Syntactically co-safe: in negation normal form, no G, R or W (only X, F, U, M over literals)."""
    return all(g.op not in ("G", "R", "W") for g in f.nnf().subformulas())


def _check_flag(f, m: Monitor, words) -> None:
    """exact=True ⇒ on every lasso, recurring visits ⇔ the word satisfies the task."""
    if m.exact:
        for prefix, cycle in words:
            assert _monitor_accepts(m, prefix, cycle) == evaluate(f, prefix, cycle), (str(f), prefix, cycle)


@settings(max_examples=60, deadline=None)
@given(formulas(("a", "b", "c"), max_depth=3), st.lists(lassos(("a", "b", "c"), 3, 3), min_size=12, max_size=12))
def test_exact_flag_on_random_tasks(f, words):
    m = Monitor(translate(f), ("a", "b", "c"), formula=f)
    assert m.exact in (True, False)
    if _is_cosafe(f):
        assert m.exact is True, str(f)  # a co-safe task has an exact tracker
    _check_flag(f, m, words)


PROPS10 = tuple(f"p{i}" for i in range(10))


@st.composite
def _recurrence_persistence(draw):
    """A conjunction of G F p and F G p over distinct propositions (k ≤ 10 conjuncts in all)."""
    k = draw(st.integers(1, 10))
    props = draw(st.permutations(PROPS10))[:k]
    kinds = draw(st.lists(st.booleans(), min_size=k, max_size=k))  # True: G F, False: F G
    parts = [Always(Eventually(Ap(p))) if gf else Eventually(Always(Ap(p))) for p, gf in zip(props, kinds)]
    return (And(*parts) if len(parts) > 1 else parts[0]), props, all(kinds)


@settings(max_examples=20, deadline=None)
@given(_recurrence_persistence(), st.data())
def test_exact_flag_on_gf_fg_conjunctions(task, data):
    f, props, only_recurrence = task
    m = Monitor(translate(f), props, formula=f)
    # a conjunction of recurrences is DBA-recognisable (breakpoint tracking is exact); any
    # persistence conjunct F G p is not, and no deterministic tracker can be exact for it
    assert m.exact is only_recurrence, str(f)
    words = data.draw(st.lists(lassos(props, 3, 4), min_size=10, max_size=10))
    # lassos that satisfy the recurrences: a cycle holding every proposition, one at a time
    words.append(([], [frozenset({p}) for p in props]))
    words.append(([], [frozenset(props)]))
    _check_flag(f, m, words)


def test_pickdrop_task_is_exact_under_breakpoint_tracking():
    # PickDrop's task: the state still waiting for drop_b stays in S_t forever; it is left out of
    # the breakpoint condition (no accepting cycle in its SCC), and a run entering the photo
    # component afresh at every drop_b does not count, so (drop_b)^ω after the drops is no visit
    ap = ("drop_a", "drop_b", "photo")
    f = parse("F (drop_a & F drop_b) & G F photo")
    # the default automaton is deterministic: one tracked state, exact (issue 23); the breakpoint
    # tracker is checked on the nondeterministic one
    assert (Monitor(translate(f), ap, formula=f).tracking, Monitor(translate(f), ap, formula=f).exact) == ("subset", True)
    m = Monitor(translate(f, deterministic=False), ap, formula=f)
    assert (m.tracking, m.exact) == ("breakpoint", True)
    letters = [frozenset(p for p, bit in zip(ap, bits) if bit) for bits in itertools.product((0, 1), repeat=3)]
    a, b, photo = ({"drop_a"}, {"drop_b"}, {"photo"})
    assert not _monitor_accepts(m, [a, b], [b]) and _monitor_accepts(m, [a, b], [photo])
    for nu in (0, 1, 2):
        for u in itertools.product(letters, repeat=nu):
            for nv in (1, 2):
                for v in itertools.product(letters, repeat=nv):
                    assert _monitor_accepts(m, list(u), list(v)) == evaluate(f, list(u), list(v)), (u, v)


_CORPUS = [ln.split("\t") for ln in corpus_path().read_text().splitlines()[1:] if ln.strip()]


def test_deterministic_corpus_tasks_track_one_state_exactly():
    """Issue 23, Deliver 4: wherever the default translation is deterministic, ``tracking="auto"``
    picks subset tracking, ``exact`` is True (checked: a deterministic automaton is its own
    subset tracker) and the tracked set S_t never holds more than one state on random traces."""
    rng = random.Random(23)
    n_det = 0
    for fid, _, text, *_ in _CORPUS:
        a = translate(text)
        if not a.is_deterministic:
            continue
        n_det += 1
        m = Monitor(a, formula=text)
        assert (m.tracking, m.exact) == ("subset", True), fid
        props = sorted(a.ap)
        for _ in range(5):
            m.reset({p for p in props if rng.random() < 0.5})
            for _ in range(12):
                assert len(m.states) <= 1, (fid, m.states)
                m.advance({p for p in props if rng.random() < 0.5})
    assert n_det >= 68
