"""Reusable hypothesis strategies for LTL tests: random formulas and lasso words u·v^ω.

Import them from test modules of ``tests/logic`` as ``from tests.logic.strategies import formulas, lassos``
(``tests/logic/conftest.py`` puts this directory on ``sys.path``).
"""

from __future__ import annotations

from typing import Sequence

from hypothesis import strategies as st

from ltl_envs.logic.buchi import Buchi
from ltl_envs.logic.formula import (
    FALSE,
    TRUE,
    Always,
    And,
    Ap,
    Equiv,
    Eventually,
    Formula,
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

__all__ = ["ALL_OPS", "SPIN_OPS", "UNARY", "BINARY", "formulas", "lassos", "letters", "words",
           "cubes", "buchis"]

UNARY = {"!": Not, "X": Next, "F": Eventually, "G": Always}
BINARY = {"&": And, "|": Or, "->": Implies, "<->": Equiv, "xor": Xor, "U": Until,
          "R": Release, "W": WeakUntil, "M": StrongRelease}
ALL_OPS = frozenset(UNARY) | frozenset(BINARY)
SPIN_OPS = ALL_OPS - {"W", "M", "xor"}  # Spin/ltl2ba syntax has no W, M, xor


def formulas(props: Sequence[str] = ("a", "b", "c", "d"), max_depth: int = 4,
             ops: frozenset[str] | set[str] = ALL_OPS, constants: bool = True) -> st.SearchStrategy[Formula]:
    """Random formulas over ``props`` of depth at most ``max_depth`` using the operators ``ops``.

    ``ops`` names operators as ``! X F G & | -> <-> xor U R W M``; the constants ``true`` and
    ``false`` appear as leaves when ``constants`` is set.
    """
    leaves = [st.sampled_from([Ap(p) for p in props])]
    if constants:
        leaves.append(st.sampled_from([TRUE, FALSE]))
    base = st.one_of(*leaves) if len(leaves) > 1 else leaves[0]
    unary = [UNARY[o] for o in sorted(ops) if o in UNARY]
    binary = [BINARY[o] for o in sorted(ops) if o in BINARY]
    level = base
    for _ in range(max_depth):
        sub = level
        parts = [base]
        if unary:
            parts.append(st.builds(lambda f, x: f(x), st.sampled_from(unary), sub))
        if binary:
            parts.append(st.builds(lambda f, x, y: f(x, y), st.sampled_from(binary), sub, sub))
        level = st.one_of(*parts)
    return level


def letters(props: Sequence[str] = ("a", "b", "c", "d")) -> st.SearchStrategy[frozenset[str]]:
    """A letter: a subset of ``props``."""
    return st.frozensets(st.sampled_from(tuple(props))) if props else st.just(frozenset())


def words(props: Sequence[str], min_size: int, max_size: int) -> st.SearchStrategy[list[frozenset[str]]]:
    """A finite word over the letters ``2^props``."""
    return st.lists(letters(props), min_size=min_size, max_size=max_size)


def lassos(props: Sequence[str] = ("a", "b", "c", "d"), max_prefix: int = 4,
           max_cycle: int = 4) -> st.SearchStrategy[tuple[list[frozenset[str]], list[frozenset[str]]]]:
    """A lasso word ``(prefix, cycle)`` (``cycle`` non-empty), both lists of frozensets."""
    return st.tuples(words(props, 0, max_prefix), words(props, 1, max_cycle))


@st.composite
def cubes(draw, n_props: int) -> tuple[int, int]:
    """A cube ``(pos, neg)`` over ``n_props`` propositions (each absent, positive or negative)."""
    pos = neg = 0
    for i in range(n_props):
        v = draw(st.sampled_from((0, 0, 1, 2)))
        if v == 1:
            pos |= 1 << i
        elif v == 2:
            neg |= 1 << i
    return pos, neg


@st.composite
def buchis(draw, props: Sequence[str] = ("a", "b"), max_states: int = 4,
           max_initial: int = 2) -> Buchi:
    """A random state-based Büchi automaton over ``props`` (possibly nondeterministic)."""
    n = draw(st.integers(1, max_states))
    edges = []
    for _ in range(n):
        out = draw(st.lists(st.tuples(st.integers(0, n - 1),
                                      st.lists(cubes(len(props)), min_size=1, max_size=2).map(tuple)),
                            max_size=3))
        edges.append(out)
    initial = draw(st.sets(st.integers(0, n - 1), min_size=1, max_size=min(max_initial, n)))
    accepting = draw(st.sets(st.integers(0, n - 1)))
    return Buchi(tuple(props), edges, initial, accepting)
