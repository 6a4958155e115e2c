"""Data files shipped with the repository: the LTL formula corpus with ltl2ba's sizes."""

from __future__ import annotations

from pathlib import Path

__all__ = ["DATA_DIR", "corpus_path"]

#: this folder
DATA_DIR = Path(__file__).resolve().parent


def corpus_path() -> Path:
    """The vendored formula corpus ``ltl_corpus.tsv`` (columns: id, family, formula, ltl2ba_states,
    ltl2ba_transitions; see ``README.md`` beside it)."""
    return DATA_DIR / "ltl_corpus.tsv"
