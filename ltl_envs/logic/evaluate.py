"""Reference semantics of LTL on ultimately periodic words u·v^ω (thesis Def. 2.4).

A lasso word ``u·v^ω`` has finitely many distinct suffixes: the positions ``0 .. |u|+|v|-1``,
where the successor of the last position is ``|u|`` (the start of the cycle). Every
subformula is evaluated bottom-up to one truth value per position. ``U`` and ``M`` are least
fixpoints and ``R`` and ``W`` greatest fixpoints of their one-step unfoldings, iterated over
the positions until stable:

* ``a U b = b | (a & X(a U b))``, least; ``a M b = b & (a | X(a M b))``, least;
* ``a R b = b & (a | X(a R b))``, greatest; ``a W b = b | (a & X(a W b))``, greatest.

Every operator of :mod:`.formula` is evaluated from its own definition (``->``, ``<->`` and
``xor`` pointwise), never through :meth:`Formula.nnf`, so this module is an independent
check of the normal form, the simplifier and the translator.
"""

from __future__ import annotations

from typing import Iterable, Sequence

from ..errors import ParameterError
from .formula import Formula

__all__ = ["evaluate", "evaluate_at"]


def evaluate_at(formula: Formula | str, prefix: Sequence[Iterable[str]],
                cycle: Sequence[Iterable[str]]) -> list[bool]:
    """Truth of ``formula`` at each position of the lasso word ``prefix · cycle^ω``.

    Parameters
    ----------
    formula : Formula or str
        The formula (text is parsed with :func:`~ltl_envs.logic.parse.parse`).
    prefix, cycle : sequences of sets of str
        The letters of ``u`` and ``v``; each letter is the set of propositions that hold.

    Returns
    -------
    list of bool
        ``out[i]`` is whether the suffix starting at position ``i`` satisfies the formula,
        for ``i < len(prefix) + len(cycle)``; the suffix at position ``i >= len(prefix)``
        is ``cycle[i - len(prefix):] · cycle^ω``.
    """
    if not isinstance(formula, Formula):
        from .parse import parse

        formula = parse(formula)
    word = [frozenset(x) if not isinstance(x, str) else _bad_letter(x) for x in prefix]
    loop = [frozenset(x) if not isinstance(x, str) else _bad_letter(x) for x in cycle]
    if not loop:
        raise ParameterError("the cycle of a lasso word u·v^ω must not be empty")
    word += loop
    m, start = len(word), len(prefix)
    nxt = list(range(1, m)) + [start]
    order = range(m - 1, -1, -1)  # backwards sweeps converge fastest
    val: dict[Formula, list[bool]] = {}
    for f in formula.subformulas():
        op = f.op
        if op == "true":
            v = [True] * m
        elif op == "false":
            v = [False] * m
        elif op == "ap":
            v = [f.name in x for x in word]
        elif op == "!":
            v = [not t for t in val[f.args[0]]]
        elif op == "&":
            cols = [val[g] for g in f.args]
            v = [all(col[i] for col in cols) for i in range(m)]
        elif op == "|":
            cols = [val[g] for g in f.args]
            v = [any(col[i] for col in cols) for i in range(m)]
        elif op == "X":
            a = val[f.args[0]]
            v = [a[nxt[i]] for i in range(m)]
        else:
            a, b = val[f.args[0]], val[f.args[1]]
            if op == "->":
                v = [(not x) or y for x, y in zip(a, b)]
            elif op == "<->":
                v = [x == y for x, y in zip(a, b)]
            elif op == "xor":
                v = [x != y for x, y in zip(a, b)]
            elif op in ("U", "W"):  # b | (a & X self): least (U) or greatest (W) fixpoint
                v = [op == "W"] * m
                changed = True
                while changed:
                    changed = False
                    for i in order:
                        t = b[i] or (a[i] and v[nxt[i]])
                        if t != v[i]:
                            v[i] = t
                            changed = True
            elif op in ("R", "M"):  # b & (a | X self): greatest (R) or least (M) fixpoint
                v = [op == "R"] * m
                changed = True
                while changed:
                    changed = False
                    for i in order:
                        t = b[i] and (a[i] or v[nxt[i]])
                        if t != v[i]:
                            v[i] = t
                            changed = True
            else:  # pragma: no cover - formula.py has no other operators
                raise AssertionError(f"unknown operator {op!r}")
        val[f] = v
    return list(val[formula])


def evaluate(formula: Formula | str, prefix: Sequence[Iterable[str]],
             cycle: Sequence[Iterable[str]]) -> bool:
    """Whether the lasso word ``prefix · cycle^ω`` satisfies ``formula`` (thesis Def. 2.4).

    Examples
    --------
    >>> evaluate("G F a", [], [{"a"}, set()])
    True
    >>> evaluate("F G a", [], [{"a"}, set()])
    False
    >>> evaluate("!a U b", [set(), set()], [{"b"}])
    True
    """
    return evaluate_at(formula, prefix, cycle)[0]


def _bad_letter(x: str):
    raise TypeError(f"a letter is a set of propositions, not the string {x!r}; write {{{x!r}}}")
