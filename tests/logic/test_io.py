"""Tests of automaton I/O (HOA, never claims, dot) and of the ``ltl-envs`` command line."""

from __future__ import annotations

import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.logic.strategies import buchis, formulas, lassos

from ltl_envs.cli import main
from ltl_envs.errors import AutomatonFormatError
from ltl_envs.logic.buchi import Buchi
from ltl_envs.logic.dot import to_dot
from ltl_envs.logic.evaluate import evaluate
from ltl_envs.logic.guards import TRUE_GUARD
from ltl_envs.logic.hoa import from_hoa, to_hoa
from ltl_envs.logic.never import from_never_claim, to_never_claim
from ltl_envs.logic.translate import translate

A, NA, B = ((1, 0),), ((0, 1),), ((2, 0),)


def gf_a() -> Buchi:
    return Buchi(("a",), [[(0, TRUE_GUARD), (1, A)], [(0, TRUE_GUARD), (1, A)]], [0], [1],
                 formula="G F a")


# ---- never claims ------------------------------------------------------------------------------
# As printed by ltl2ba 1.3 (-f '[]<>a', -f '<>a && []b', -f '<>a'), by Spin (-f '<>[]p'), and
# by Spot (ltl2tgba -s 'G a', 'F a').
LTL2BA_GF_A = """never { /* []<>a */
T0_init:
\tif
\t:: (1) -> goto T0_init
\t:: (a) -> goto accept_S1
\tfi;
accept_S1:
\tif
\t:: (1) -> goto T0_init
\t:: (a) -> goto accept_S1
\tfi;
}
"""
LTL2BA_FA_GB = """never { /* <>a && []b */
T0_init:
\tif
\t:: (b) -> goto T0_init
\t:: (a && b) -> goto accept_S2
\tfi;
accept_S2:
\tif
\t:: (b) -> goto accept_S2
\tfi;
}
"""
LTL2BA_F_A = """never { /* <>a */
T0_init:
\tif
\t:: (1) -> goto T0_init
\t:: (a) -> goto accept_all
\tfi;
accept_all:
\tskip
}
"""
SPIN_FG_P = """never  {    /* <>[]p */
T0_init:
\tdo
\t:: ((p)) -> goto accept_S4
\t:: (1) -> goto T0_init
\tod;
accept_S4:
\tdo
\t:: ((p)) -> goto accept_S4
\tod;
}
"""
SPOT_G_A = """never { /* G(a) */
accept_init:
  if
  :: (a) -> goto accept_init
  fi;
}
"""
SPOT_F_A_OR_B = """never { /* F(a | !b) */
T0_init:
  if
  :: ((a) || (!(b))) -> goto accept_all
  :: (true) -> goto T0_init
  fi;
accept_all:
  skip
}
"""
HAND_DO_SELF_LOOP = """never { /* G F a, written by hand */
T0_init:
    do
    :: !a
    :: a -> goto accept_S1
    od;
accept_S1:
    if
    :: true -> goto T0_init
    fi;
}
"""

CLAIMS = [
    ("G F a", LTL2BA_GF_A, 2),
    ("F a & G b", LTL2BA_FA_GB, 2),
    ("F a", LTL2BA_F_A, 2),
    ("F G p", SPIN_FG_P, 2),
    ("G a", SPOT_G_A, 1),
    ("F (a | !b)", SPOT_F_A_OR_B, 2),
    ("G F a", HAND_DO_SELF_LOOP, 2),
]


@pytest.mark.parametrize("formula,text,states", CLAIMS, ids=[f"{c[0]}-{i}" for i, c in enumerate(CLAIMS)])
@settings(max_examples=40, deadline=None)
@given(word=lassos(("a", "b", "p"), max_prefix=3, max_cycle=3))
def test_read_known_never_claims(formula, text, states, word):
    aut = from_never_claim(text)
    assert aut.n_states == states
    assert aut.initial == {0}
    assert aut.accepts(*word) == evaluate(formula, *word)


def test_never_claim_details():
    aut = from_never_claim(LTL2BA_FA_GB)
    assert aut.ap == ("a", "b")
    assert aut.names == ("T0_init", "accept_S2")
    assert aut.accepting == {1}
    assert aut.formula == "<>a && []b"
    assert from_never_claim(LTL2BA_F_A).universal == {1}


def test_write_ltl2ba_layout():
    assert to_never_claim(gf_a()) == LTL2BA_GF_A.replace("[]<>a", "G F a")
    f_a = Buchi(("a",), [[(0, TRUE_GUARD), (1, A)], [(1, TRUE_GUARD)]], [0], [1], formula="<>a")
    assert to_never_claim(f_a) == LTL2BA_F_A


def test_write_special_states():
    aut = Buchi(("a", "b"), [[(1, ((1, 2),)), (2, B)], [], [(2, TRUE_GUARD)]], [0], [2])
    text = to_never_claim(aut)
    assert "T0_init:\n\tif\n\t:: (a && !b) -> goto T0_S1\n\t:: (b) -> goto accept_all\n\tfi;" in text
    assert "T0_S1:\n\tfalse;" in text
    assert "accept_all:\n\tskip" in text
    assert text.startswith("never {\n")  # no formula, no comment
    two = Buchi(("a", "b"), [[(0, ((1, 0), (2, 0)))], []], [0], [0])
    assert "\t:: (a) || (b) -> goto accept_init" in to_never_claim(two)


def test_write_several_initial_states():
    # accepts a^ω (from 0) and b^ω (from 1)
    aut = Buchi(("a", "b"), [[(0, A)], [(1, B)]], [0, 1], [0, 1])
    back = from_never_claim(to_never_claim(aut))
    assert back.n_states == 3 and back.names[0] == "T0_init" and 0 not in back.accepting
    for word in ([], [{"a"}]), ([{"b"}], [{"b"}]), ([], [{"a"}, {"b"}]):
        assert back.accepts(*word) == aut.accepts(*word)


def test_write_empty_automaton():
    aut = Buchi((), [], [], [])
    text = to_never_claim(aut)
    assert text == "never {\nT0_init:\n\tfalse;\n}\n"
    assert from_never_claim(text).is_empty


@settings(max_examples=120, deadline=None)
@given(buchis(("a", "b", "c")), lassos(("a", "b", "c"), max_prefix=3, max_cycle=3))
def test_never_round_trip(aut, word):
    back = from_never_claim(to_never_claim(aut))
    assert back.n_states == aut.n_states + (len(aut.initial) > 1)
    if len(aut.initial) == 1:
        assert back.n_edges == aut.n_edges
    assert back.accepts(*word) == aut.accepts(*word)


NEVER_ERRORS = [
    ("T0_init: skip }", 1, "expected 'never'"),
    ("never {\nT0_init:\n\tif\n\t:: (a) -> goto nowhere\n\tfi;\n}", 4, "names no state"),
    ("never {\n\tif\n\t:: (a) -> goto T0_init\n\tfi;\n}", 2, "expected a state label"),
    ("never {\nT0_init:\n\tif\n\t:: (a &&) -> goto T0_init\n\tfi;\n}", 4, "expected a guard"),
    ("never {\nT0_init:\n\tif\n\t:: (a) -> goto T0_init\n", 5, "'::' or 'fi'"),
    ("never {\nT0_init:\n\twhile\n}", 3, "expected 'if', 'do', 'skip' or 'false;'"),
    ("never {\nT0_init:\n\tif\n\t:: (a $ b) -> goto T0_init\n\tfi;\n}", 4, "unexpected character '$'"),
    ("never {\nT0_init:\n\tskip\n", 4, "expected '}'"),
    ("never {\nT0_init:\n\tskip\nT0_init:\n\tfalse;\n}", 4, "already defined on line 2"),
]


@pytest.mark.parametrize("text,line,message", NEVER_ERRORS, ids=[e[2] for e in NEVER_ERRORS])
def test_never_claim_errors(text, line, message):
    with pytest.raises(AutomatonFormatError) as info:
        from_never_claim(text)
    assert f"line {line}" in str(info.value)
    assert message in str(info.value)


# ---- HOA ---------------------------------------------------------------------------------------
SPOT_TGBA_GF_A = """HOA: v1
name: "G F a"
States: 1
Start: 0
AP: 1 "a"
acc-name: Buchi
Acceptance: 1 Inf(0)
properties: trans-labels explicit-labels trans-acc complete
properties: deterministic stutter-invariant
--BODY--
State: 0
[0] 0 {0}
[!0] 0
--END--
"""
SPOT_GEN_GF_A_GF_B = """HOA: v1
name: "GFa & GFb"
States: 1
Start: 0
AP: 2 "a" "b"
acc-name: generalized-Buchi 2
Acceptance: 2 Inf(0)&Inf(1)
properties: trans-labels explicit-labels trans-acc complete
properties: deterministic stutter-invariant
--BODY--
State: 0
[0&1] 0 {0 1}
[!0&1] 0 {1}
[0&!1] 0 {0}
[!0&!1] 0
--END--
"""
SPOT_BA_FG_A = """HOA: v1
name: "FGa"
States: 2
Start: 0
AP: 1 "a"
acc-name: Buchi
Acceptance: 1 Inf(0)
properties: trans-labels explicit-labels state-acc stutter-invariant
--BODY--
State: 0
[t] 0
[0] 1
State: 1 {0}
[0] 1
--END--
"""
STATE_LABELS_AND_ALIASES = """HOA: v1
States: 2
Start: 0
AP: 2 "a" "b"
Alias: @ab 0 & 1
Acceptance: 1 Inf(0)
--BODY--
/* a U b as a state-labelled automaton, with a comment */
State: 0
[0 & !1] 0
[@ab | !0 & 1] 1
State: [t] 1 {0}
1
--END--
"""
SPOT_GEN_STATE_MARKS = """HOA: v1
States: 2
Start: 0
AP: 1 "a"
Acceptance: 2 Inf(0) & Inf(1)
--BODY--
State: 0 {0}
[!0] 0
[0] 1
State: 1 {1}
[0] 1
[!0] 0
--END--
"""
ALL_ACCEPTING = """HOA: v1
States: 1
Start: 0
AP: 1 "a"
Acceptance: 0 t
--BODY--
State: 0
[0] 0
--END--
"""

HOAS = [
    ("G F a", SPOT_TGBA_GF_A),
    ("G F a & G F b", SPOT_GEN_GF_A_GF_B),
    ("F G a", SPOT_BA_FG_A),
    ("a U b", STATE_LABELS_AND_ALIASES),
    ("G F a & G F !a", SPOT_GEN_STATE_MARKS),
    ("G a", ALL_ACCEPTING),
]


@pytest.mark.parametrize("formula,text", HOAS, ids=[h[0] for h in HOAS])
@settings(max_examples=40, deadline=None)
@given(word=lassos(("a", "b"), max_prefix=3, max_cycle=4))
def test_read_hoa_semantics(formula, text, word):
    aut = from_hoa(text)
    assert aut.accepts(*word) == evaluate(formula, *word)
    again = from_hoa(to_hoa(aut))  # and what we write reads back the same
    assert again.accepts(*word) == aut.accepts(*word)


def test_read_hoa_details():
    aut = from_hoa(SPOT_BA_FG_A)
    assert aut.ap == ("a",) and aut.n_states == 2 and aut.accepting == {1}
    assert aut.formula == "FGa"
    gen = from_hoa(SPOT_GEN_GF_A_GF_B)
    assert gen.n_states >= 2 and gen.accepting  # degeneralised to state-based


def test_write_hoa_header():
    text = to_hoa(gf_a())
    lines = text.splitlines()
    assert lines[:9] == [
        "HOA: v1", 'name: "G F a"', "States: 2", "Start: 0", 'AP: 1 "a"', "acc-name: Buchi",
        "Acceptance: 1 Inf(0)", "properties: trans-labels explicit-labels state-acc", "--BODY--"]
    assert 'State: 1 "q1" {0}' in lines and "[0] 1" in lines and lines[-1] == "--END--"
    det = Buchi(("a",), [[(0, NA), (1, A)], [(1, TRUE_GUARD)]], [0], [1])
    assert "properties: trans-labels explicit-labels state-acc deterministic" in to_hoa(det)
    multi = Buchi(("a",), [[(0, A)], [(1, NA)]], [0, 1], [0])
    assert re.findall(r"^Start: \d+$", to_hoa(multi), re.M) == ["Start: 0", "Start: 1"]


@settings(max_examples=120, deadline=None)
@given(buchis(("a", "b", "c")), lassos(("a", "b", "c"), max_prefix=3, max_cycle=3))
def test_hoa_round_trip(aut, word):
    back = from_hoa(to_hoa(aut))
    assert back.ap == aut.ap
    assert (back.n_states, back.n_edges, back.n_transitions) == (aut.n_states, aut.n_edges, aut.n_transitions)
    assert back.initial == aut.initial and back.accepting == aut.accepting
    assert back.edges == aut.edges
    assert back.accepts(*word) == aut.accepts(*word)


HOA_ERRORS = [
    ("States: 1\n", 1, "expected 'HOA: v1'"),
    ("HOA: v2\n", 1, "unsupported HOA version"),
    ("HOA: v1\nStates: 1\nAP: 1 \"a\"\n--BODY--\n--END--\n", 4, "missing 'Acceptance:'"),
    ("HOA: v1\nAcceptance: 2 Fin(0) & Inf(1)\n--BODY--\n--END--\n", 2,
     "unsupported acceptance condition '2 Fin(0) & Inf(1)'"),
    ("HOA: v1\nAcceptance: 2 Inf(0) | Inf(1)\n--BODY--\n--END--\n", 2, "unsupported acceptance"),
    ("HOA: v1\nAP: 1 \"a\"\nAcceptance: 1 Inf(0)\n--BODY--\nState: 0\n[1] 0\n--END--\n", 6,
     "AP index 1"),
    ("HOA: v1\nAP: 1 \"a\"\nAcceptance: 1 Inf(0)\n--BODY--\nState: 0\n0\n--END--\n", 6, "implicit"),
    ("HOA: v1\nAP: 1 \"a\"\nAcceptance: 1 Inf(0)\n--BODY--\nState: 0\n[0] 0\n", 7, "expected --END--"),
    ("HOA: v1\nAP: 1 \"a\"\nAcceptance: 1 Inf(0)\n--BODY--\nState: 0\n[0 & ] 0\n--END--\n", 6,
     "expected a label"),
    ("HOA: v1\nAP: 1 \"a\"\nAcceptance: 1 Inf(0)\n--BODY--\nState: 0\n[0] 0 {3}\n--END--\n", 6,
     "acceptance set 3"),
    ("HOA: v1\nStates: 1\nAcceptance: 1 Inf(0)\n--BODY--\nState: 0\n[t] 4\n--END--\n", None,
     "state 4 is used"),
    # regression: a repeated AP name used to escape as the Buchi constructor's ValueError
    ("HOA: v1\nStates: 1\nStart: 0\nAP: 2 \"a\" \"a\"\nAcceptance: 1 Inf(0)\n--BODY--\n"
     "State: 0 {0}\n[0] 0\n--END--\n", 4, "proposition 'a' is listed twice"),
]


@pytest.mark.parametrize("text,line,message", HOA_ERRORS, ids=[e[2] for e in HOA_ERRORS])
def test_hoa_errors(text, line, message):
    with pytest.raises(AutomatonFormatError) as info:
        from_hoa(text)
    if line is not None:
        assert f"line {line}:" in str(info.value)
    assert message in str(info.value)


# ---- dot ---------------------------------------------------------------------------------------
def test_dot():
    text = to_dot(gf_a())
    assert text.startswith('digraph "G F a" {')
    assert '1 [label="q1", shape=doublecircle];' in text
    assert '0 [label="q0"];' in text
    assert "__init0 -> 0;" in text and "style=invis" in text
    assert '0 -> 1 [label="a"];' in text and '1 -> 0 [label="true"];' in text
    assert text.rstrip().endswith("}")


# ---- command line ------------------------------------------------------------------------------
def test_cli_syntax_error(capsys):
    assert main(["translate", "G (a U )"]) == 1  # a user error: one line, exit 1 (ltl_envs.cli)
    out, err = capsys.readouterr()
    assert out == ""
    assert "expected a formula after 'U'" in err and "at column 8 of 'G (a U )'" in err
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


def test_cli_usage_errors(capsys):
    assert main([]) == 2
    assert main(["translate", "a", "--format", "svg"]) == 2
    assert main(["--help"]) == 0
    assert "translate" in capsys.readouterr().out


@pytest.mark.parametrize("fmt,reader", [("never", from_never_claim), ("hoa", from_hoa), ("dot", None)],
                         ids=["never", "hoa", "dot"])
def test_cli_translate(fmt, reader, capsys):
    assert main(["translate", "[]<>a && <>b", "--format", fmt, "--stats"]) == 0
    out, err = capsys.readouterr()
    aut = translate("[]<>a && <>b")
    assert re.fullmatch(rf"states {aut.n_states} transitions {aut.n_transitions} seconds \d+\.\d+\n", err)
    if reader is not None:
        aut = reader(out)
        for word, expected in ((([], [{"a"}, {"b"}]), True), (([], [{"a"}]), False),
                               (([{"b"}], [set()]), False), (([{"b"}], [{"a"}]), True)):
            assert aut.accepts(*word) is expected
    else:
        assert out.startswith("digraph")


# ---- robustness: readers raise AutomatonFormatError and nothing else -----------------------------
_NEVER_PIECES = ["never", "{", "}", "T0_init:", "accept_S1:", "if", "fi;", "do", "od;", "::", "->",
                 "goto", "T0_init", "accept_S1", "(", ")", "a", "!", "&&", "||", "1", "0", "skip",
                 "false;", ";", "\n", "/* c */", "$"]
_HOA_PIECES = ["HOA: v1", "States: 2", "Start: 0", "AP: 1 \"a\"", "Acceptance: 1 Inf(0)",
               "Acceptance: 2 Inf(0)&Inf(1)", "--BODY--", "--END--", "State: 0", "State: 1 {0}",
               "[0]", "[!0]", "[t]", "0", "1", "{1}", "{0}", "(", ")", "&", "|", "\n", "Fin(0)"]


@settings(max_examples=300, deadline=None)
@given(st.tuples(st.sampled_from(["", "never { "]), st.lists(st.sampled_from(_NEVER_PIECES), max_size=25))
       .map(lambda t: t[0] + " ".join(t[1])))
def test_fuzz_never_reader(text):
    try:
        from_never_claim(text)
    except AutomatonFormatError:
        pass


@settings(max_examples=300, deadline=None)
@given(st.tuples(st.sampled_from(["", "HOA: v1\nAP: 1 \"a\"\nAcceptance: 1 Inf(0)\n--BODY--\n"]),
                 st.lists(st.sampled_from(_HOA_PIECES), max_size=25))
       .map(lambda t: t[0] + " ".join(t[1])))
def test_fuzz_hoa_reader(text):
    try:
        from_hoa(text)
    except AutomatonFormatError:
        pass


def test_readers_survive_deep_nesting():
    deep = "(" * 3000 + "a" + ")" * 3000
    with pytest.raises(AutomatonFormatError):
        from_never_claim(f"never {{\nT0_init:\n\tif\n\t:: {deep} -> goto T0_init\n\tfi;\n}}")
    deep = "(" * 3000 + "0" + ")" * 3000
    with pytest.raises(AutomatonFormatError):
        from_hoa(f'HOA: v1\nAP: 1 "a"\nAcceptance: 1 Inf(0)\n--BODY--\nState: 0\n[{deep}] 0\n--END--\n')


@settings(max_examples=40, deadline=None)
@given(formulas(props=("a", "b", "c"), max_depth=3), lassos(("a", "b", "c"), max_prefix=3, max_cycle=3))
def test_round_trips_of_translated_automata(f, word):
    """Realistic automata (the translator's) survive HOA and never-claim round trips."""
    aut = translate(f)
    expected = aut.accepts(*word)
    assert from_hoa(to_hoa(aut)).accepts(*word) == expected
    back = from_never_claim(to_never_claim(aut))
    assert back.accepts(*word) == expected
    assert back.n_states == aut.n_states + (len(aut.initial) > 1)
