"""Spot as a test oracle: ``spot.are_equivalent`` between our automata (written as HOA, read by
Spot) and the formula, on the vendored corpus, on seeded random formulas (``spot.randltl``), for
the LDBA (``to_ldba``, its ε-jumps folded into the next letter) and for the negated-task automata
the monitor's exactness test uses, for ``translate(..., deterministic=False)``; and backend parity
on the corpus. Skipped only when spottl is
not importable (it is in the dev extra). This adds to, and replaces nothing of, the independent
evaluator and lasso checks of the other test files."""

from __future__ import annotations

import importlib.util
import random

import pytest

pytestmark = pytest.mark.skipif(importlib.util.find_spec("spot") is None, reason="spottl not installed")

from benchmarks.data import corpus_path  # noqa: E402
from ltl_envs.logic.formula import Formula  # noqa: E402
from ltl_envs.logic.hoa import to_hoa  # noqa: E402
from ltl_envs.logic.ldba import Ldba, to_ldba  # noqa: E402
from ltl_envs.logic.parse import parse  # noqa: E402
from ltl_envs.logic.translate import translate  # noqa: E402

ROWS = [ln.split("\t") for ln in corpus_path().read_text().splitlines()[1:] if ln.strip()]
CORPUS = [(r[0], r[2]) for r in ROWS]
RANDOM_SEED = 2026
RANDOM_COUNT = 2000  # per run, over 2-6 propositions
RANDOM_MAX_DEPTH = 6


def _spot():
    from ltl_envs.logic.spot_backend import spot_module

    return spot_module()


def _sf(f: Formula):
    from ltl_envs.logic.spot_backend import to_spot_formula

    return to_spot_formula(f)


def spot_automaton(buchi):
    """Our automaton as a Spot automaton, through our HOA writer and Spot's HOA reader."""
    return _spot().automaton(to_hoa(buchi))


def ldba_as_buchi_hoa(l: Ldba) -> str:
    """HOA of an ε-free Büchi automaton with the LDBA's language: from ``s`` a letter ``σ`` leads to
    ``delta[s, σ]`` and, for every jump target ``j`` of ``s``, to ``delta[j, σ]``; a state is
    accepting when entering it is an accepting visit (jump targets are never accepting, so
    skipping them loses no visit)."""
    n_ap, n = len(l.ap), l.n_states
    lines = ["HOA: v1", f"States: {n}", f"Start: {l.initial}",
             " ".join([f"AP: {n_ap}", *(f'"{p}"' for p in l.ap)]), "Acceptance: 1 Inf(0)", "--BODY--"]

    def minterm(letter: int) -> str:
        return "&".join(str(i) if letter >> i & 1 else f"!{i}" for i in range(n_ap)) or "t"

    for s in range(n):
        lines.append(f"State: {s}" + (" {0}" if l.accepting[s] else ""))
        by_target: dict[int, list[int]] = {}
        for src in [s, *map(int, l.jumps[s])]:
            for letter, t in enumerate(l.delta[src]):
                if t >= 0:
                    by_target.setdefault(int(t), []).append(letter)
        for t, letters in sorted(by_target.items()):
            lines.append(f"[{' | '.join(minterm(x) for x in sorted(set(letters)))}] {t}")
    lines.append("--END--")
    return "\n".join(lines) + "\n"


COMPLEMENT_STATES = 100_000  # bound on Spot's complement of our automaton (corpus 161 needs 6,675)
# automata whose complement exceeds the bound, all of corpus 161 (8 propositions): our A_¬φ (21
# states) and Spot's A_φ (10 states; ours, 11 states, fits); for them the L(φ) ⊆ L(A) direction is
# checked on random lasso models instead
BEYOND_COMPLEMENT = frozenset({  # (formula, states)
    ("G F a1 & G F a2 & G F a3 & G F a4 & (F G !b1 | F G !b2 | F G !b3 | F G !b4)", 21),
    ("(G F a1 & G F a2 & G F a3 & G F a4) -> (G F b1 & G F b2 & G F b3 & G F b4)", 10)})


def _models_accepted(aut, f: Formula, what: str, n: int = 3000) -> None:
    from ltl_envs.logic.evaluate import evaluate
    from ltl_envs.logic.hoa import from_hoa

    b = from_hoa(aut.to_str("hoa"))
    props = sorted(f.props)
    rng = random.Random(str(f))
    for _ in range(n):
        d = rng.choice((0.2, 0.5, 0.8, 0.95))
        prefix = [{p for p in props if rng.random() < d} for _ in range(rng.randint(0, 3))]
        cycle = [{p for p in props if rng.random() < d} for _ in range(rng.randint(1, 4))]
        if evaluate(f, prefix, cycle):
            assert b.accepts(prefix, cycle), f"{what} of {f} rejects the model {prefix} {cycle}"


def _assert_equivalent(aut, f: Formula, what: str) -> None:
    """``spot.are_equivalent(aut, f)`` as Spot computes it, with its complementation of ``aut``
    bounded: L(aut) ⊆ L(f) by emptiness of ``aut`` × Spot's A_¬f, and L(f) ⊆ L(aut) by emptiness
    of Spot's A_f × ``spot.complement(aut)``. (Unbounded, ``are_equivalent`` determinises some
    8-proposition corpus automata until BuDDy aborts the process.) Exceeding the bound fails,
    except for the automata listed in ``BEYOND_COMPLEMENT``."""
    spot = _spot()
    sf = _sf(f)
    extra = aut.intersecting_word(spot.translate(spot.formula.Not(sf)))
    if extra is not None:
        pytest.fail(f"{what} of {f} accepts {extra}, which is not a model")
    if (str(f), aut.num_states()) in BEYOND_COMPLEMENT:
        _models_accepted(aut, f, what)  # the known exceptions: models on random lassos instead
        return
    comp = spot.complement(aut, spot.output_aborter(COMPLEMENT_STATES, 40 * COMPLEMENT_STATES))
    if comp is None:
        pytest.fail(f"{what} of {f}: Spot's complement of the {aut.num_states()}-state automaton "
                    f"exceeds {COMPLEMENT_STATES} states; the oracle cannot decide")
    missing = comp.intersecting_word(spot.translate(sf))
    if missing is not None:
        pytest.fail(f"{what} of {f} rejects {missing}, which is a model")


def random_formulas(count: int = RANDOM_COUNT, seed: int = RANDOM_SEED) -> list[Formula]:
    """``count`` distinct seeded ``spot.randltl`` formulas over 2-6 propositions, of depth at most
    ``RANDOM_MAX_DEPTH``, parsed from Spot's text by our parser (so the parser is checked too)."""
    spot = _spot()
    rng = random.Random(seed)
    out: list[Formula] = []
    seen: set[Formula] = set()
    per = {k: iter(spot.randltl(k, -1, seed=seed + k, tree_size=(4, 14), simplify=0)) for k in range(2, 7)}
    while len(out) < count:
        f = parse(str(next(per[rng.randint(2, 6)])))
        if f.depth <= RANDOM_MAX_DEPTH and f not in seen:
            seen.add(f)
            out.append(f)
    return out


@pytest.mark.parametrize("fid,text", CORPUS, ids=[c[0] for c in CORPUS])
def test_corpus_equivalent_to_the_formula(fid, text):
    f = parse(text)
    a = translate(f)
    _assert_equivalent(spot_automaton(a), f, f"corpus {fid}: translate()")
    _assert_equivalent(spot_automaton(translate(f.negate())), f.negate(),
                       f"corpus {fid}: the negated task's automaton")
    d = translate(f, deterministic=False)
    if d is not a:
        _assert_equivalent(spot_automaton(d), f, f"corpus {fid}: translate(deterministic=False)")
    # backend parity: Spot's automaton, through our HOA reader and writer, has the same language
    _assert_equivalent(spot_automaton(translate(f, backend="spot")), f, f"corpus {fid}: backend='spot'")


@pytest.mark.parametrize("fid,text", [c for c in CORPUS if len(parse(c[1]).props) <= 6],
                         ids=[c[0] for c in CORPUS if len(parse(c[1]).props) <= 6])
def test_corpus_ldba_equivalent(fid, text):
    f = parse(text)
    l = to_ldba(translate(f))
    _assert_equivalent(_spot().automaton(ldba_as_buchi_hoa(l)), f, f"corpus {fid}: to_ldba()")


def test_random_formulas_equivalent():
    fs = random_formulas()
    assert len(fs) == RANDOM_COUNT and len({len(f.props) for f in fs}) >= 4
    for k, f in enumerate(fs):
        _assert_equivalent(spot_automaton(translate(f)), f, "translate()")
        if k % 4 == 1:  # the variant without same-size determinisation on a quarter of them
            _assert_equivalent(spot_automaton(translate(f, deterministic=False)), f, "deterministic=False")
        if k % 4 == 0:  # the monitor's A_¬φ and the LDBA on a quarter of them
            _assert_equivalent(spot_automaton(translate(f.negate())), f.negate(), "negated task")
            _assert_equivalent(_spot().automaton(ldba_as_buchi_hoa(to_ldba(translate(f)))), f, "to_ldba()")


def test_random_formulas_unsimplified_equivalent():
    for f in random_formulas(300, RANDOM_SEED + 1):
        _assert_equivalent(spot_automaton(translate(f, simplify=False)), f, "translate(simplify=False)")


def test_corpus_deterministic_where_spot_is():
    """Issue 23, Deliver 4: the default automaton is deterministic on at least 90% of the corpus
    formulas where Spot's is, and never has more states than without same-size determinisation;
    its language is checked by ``test_corpus_equivalent_to_the_formula``."""
    spot_det = ours = 0
    for fid, text in CORPUS:
        a, nd = translate(text), translate(text, deterministic=False)
        assert a.n_states <= nd.n_states, fid
        if translate(text, backend="spot").is_deterministic:
            spot_det += 1
            ours += a.is_deterministic
    assert spot_det == 75 and ours >= 0.9 * spot_det, (ours, spot_det)
