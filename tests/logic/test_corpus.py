"""The translator on the vendored LTL corpus: every formula translates, its automaton matches the
reference semantics on random lassos, and it is at most 1.2x the states ltl2ba produces (the
sizes in benchmarks/data/ltl_corpus.tsv are the independent reference); in total, no larger."""

from __future__ import annotations

import random
import pytest

from benchmarks.data import corpus_path
from ltl_envs.logic.evaluate import evaluate
from ltl_envs.logic.parse import parse
from ltl_envs.logic.translate import translate

CORPUS = corpus_path()


def _rows() -> list[tuple[str, str, int, int]]:
    lines = [ln.split("\t") for ln in CORPUS.read_text().splitlines()[1:] if ln.strip()]
    return [(r[0], r[2], int(r[3]), int(r[4])) for r in lines]


ROWS = _rows()


def test_corpus_present():
    assert CORPUS.is_file(), f"corpus not found at {CORPUS}"
    assert len(ROWS) == 102
    assert len(ROWS) >= 100


@pytest.mark.parametrize("fid,text,ltl2ba_states,ltl2ba_transitions", ROWS, ids=[r[0] for r in ROWS])
def test_corpus_formula(fid, text, ltl2ba_states, ltl2ba_transitions):
    f = parse(text)
    a = translate(f)
    assert a.n_states <= 1.2 * ltl2ba_states, f"{a.n_states} states, ltl2ba {ltl2ba_states}"
    props = sorted(f.props)
    rng = random.Random(fid)
    for _ in range(60):
        density = rng.choice((0.2, 0.5, 0.8))
        prefix = [{p for p in props if rng.random() < density} for _ in range(rng.randint(0, 5))]
        cycle = [{p for p in props if rng.random() < density} for _ in range(rng.randint(1, 5))]
        assert a.accepts(prefix, cycle) == evaluate(f, prefix, cycle), (prefix, cycle)


def test_corpus_totals_not_above_ltl2ba():
    ours = sum(translate(text).n_states for _, text, _, _ in ROWS)
    theirs = sum(s for _, _, s, _ in ROWS)
    assert ours <= theirs, f"{ours} states in total, ltl2ba {theirs}"
