"""Tests of ltl_envs.logic.ldba against the reference semantics (ltl_envs.logic.evaluate).

On a lasso u·v^ω the question "does some jump policy give infinitely many accepting visits" is
decided exactly on the finite product of the LDBA with the lasso's positions: ε-jumps are edges
that read no letter, and a policy with infinitely many visits exists iff an accepting node lies
on a cycle reachable from the start (found by brute-force reachability, not by the package's SCC
code).
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.logic.strategies import formulas, lassos

from ltl_envs.errors import ResourceLimitError
from ltl_envs.logic.evaluate import evaluate
from ltl_envs.logic.formula import Always, And, Ap, Eventually
from ltl_envs.logic.guards import label_mask
from ltl_envs.logic.ldba import Ldba, to_ldba
from ltl_envs.logic.translate import translate


def _some_policy_accepts(a: Ldba, prefix, cycle) -> bool:
    word = [label_mask(x, a.ap) for x in list(prefix) + list(cycle)]
    m, loop = len(word), len(prefix)

    def succ(node):
        s, p = node
        out = [(int(j), p) for j in a.jumps[s]]  # ε: same position
        t = int(a.delta[s, word[p]])
        if t >= 0:
            out.append((t, p + 1 if p + 1 < m else loop))
        return out

    def reachable(src):
        seen, stack = set(), list(succ(src))
        while stack:
            x = stack.pop()
            if x not in seen:
                seen.add(x)
                stack.extend(succ(x))
        return seen

    start = (a.initial, 0)
    nodes = reachable(start) | {start}
    # entering an accepting state by a letter is a visit; jump targets are never accepting
    return any(a.accepting[s] and (s, p) in reachable((s, p)) for s, p in nodes)


def _check(f, words):
    b = translate(f)
    a = to_ldba(b)
    assert a.ap == b.ap and a.delta.shape[1] == 1 << len(b.ap)
    for prefix, cycle in words:
        assert _some_policy_accepts(a, prefix, cycle) == evaluate(f, prefix, cycle), (str(f), prefix, cycle)
    return a


def _structure(a: Ldba) -> None:
    # limit-deterministic: jumps only from the initial part into the accepting part, which is closed
    for s in range(a.n_states):
        if not a.initial_part[s]:
            assert len(a.jumps[s]) == 0
            t = a.delta[s][a.delta[s] >= 0]
            assert not a.initial_part[t].any()
        else:
            assert not a.accepting[s]
            assert not a.initial_part[a.jumps[s]].any()
            assert not a.accepting[a.jumps[s]].any()


@settings(max_examples=80, deadline=None)
@given(formulas(("a", "b", "c"), max_depth=3), st.lists(lassos(("a", "b", "c"), 3, 3), min_size=10, max_size=10))
def test_some_jump_policy_accepts_iff_the_word_satisfies(f, words):
    _structure(_check(f, words))


@st.composite
def _gf_fg(draw):
    k = draw(st.integers(1, 4))
    props = [f"p{i}" for i in range(k)]
    kinds = draw(st.lists(st.booleans(), min_size=k, max_size=k))
    parts = [Always(Eventually(Ap(p))) if gf else Eventually(Always(Ap(p))) for p, gf in zip(props, kinds)]
    return (And(*parts) if k > 1 else parts[0]), props


@settings(max_examples=30, deadline=None)
@given(_gf_fg(), st.data())
def test_gf_fg_conjunctions(task, data):
    f, props = task
    words = data.draw(st.lists(lassos(props, 3, 4), min_size=10, max_size=10))
    words += [([], [frozenset(props)]), ([], [frozenset({p}) for p in props]), ([frozenset()], [frozenset(props[:1])])]
    _structure(_check(f, words))


@pytest.mark.parametrize("text,prefix,cycle,expected", [
    ("F G a", [], [{"a"}], True),
    ("F G a", [], [{"a"}, set()], False),
    ("F G a", [set(), set()], [{"a"}], True),
    ("G F a", [], [set(), {"a"}], True),
    ("G F a & F G b", [{"a"}], [{"b"}, {"a", "b"}], True),
    ("G F a & F G b", [], [{"b"}, {"a"}], False),
])
def test_scripted_lassos(text, prefix, cycle, expected):
    f = translate(text)
    a = to_ldba(f)
    assert evaluate(text, prefix, cycle) is expected  # the table agrees with the reference ...
    assert _some_policy_accepts(a, prefix, cycle) is expected  # ... and so does the LDBA


def test_budgets():
    with pytest.raises(ResourceLimitError, match="max_states=2") as e:
        to_ldba(translate("G F a & G F b"), max_states=2)
    assert e.value.limit == "max_states"
    with pytest.raises(ResourceLimitError, match="max_ap=1") as e:
        to_ldba(translate("G F a & G F b"), max_ap=1)
    assert (e.value.limit, e.value.reached) == ("max_ap", 2)
