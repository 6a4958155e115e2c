"""Operations on Büchi automata: synchronous product (intersection) and emptiness.

Together they decide language inclusion against a formula: ``L(A) ⊆ L(φ)`` iff
``is_empty(intersect(A, translate(Not(φ))))``. The env monitor uses this to tell whether
subset tracking of a task automaton is exact (shared/DESIGN.md, environment semantics), and
the tests use it ltlcross-style: ``intersect(translate(φ), translate(Not(φ)))`` must be empty.

Both automata read the letters ``2^ap``; the product's ``ap`` is the sorted union of the
operands' propositions, and each guard is re-indexed to it (a proposition an operand does
not mention is unconstrained by that operand).
"""

from __future__ import annotations

from typing import Sequence

from .buchi import Buchi
from .guards import Guard, guard_and

__all__ = ["intersect", "is_empty"]


def _reindex(guard: Guard, old: Sequence[str], index: dict[str, int]) -> Guard:
    """Re-express the cubes of ``guard`` over ``old`` as cubes over the positions in ``index``."""
    bit = [1 << index[p] for p in old]
    out = []
    for pos, neg in guard:
        p = n = 0
        for i, b in enumerate(bit):
            if pos >> i & 1:
                p |= b
            elif neg >> i & 1:
                n |= b
        out.append((p, n))
    return tuple(out)


def intersect(a: Buchi, b: Buchi) -> Buchi:
    """The Büchi automaton of ``L(a) ∩ L(b)`` (the two-copy product, reachable part only).

    States are triples ``(qa, qb, c)``: copy ``c = 0`` waits for an accepting state of ``a``,
    copy 1 for one of ``b``; a state of copy 1 whose ``qb`` is accepting is accepting, and the
    copy flips after each awaited visit. Its size is at most ``2·|a|·|b|``.

    Parameters
    ----------
    a, b : Buchi
        Any state-based Büchi automata, over any propositions.

    Returns
    -------
    Buchi
        Over the sorted union of ``a.ap`` and ``b.ap``; state names ``"<qa>&<qb>#<c>"``.

    Examples
    --------
    >>> from ltl_envs.logic.translate import translate
    >>> is_empty(intersect(translate("G F a"), translate("F G !a")))
    True
    >>> is_empty(intersect(translate("G F a"), translate("G F b")))
    False
    """
    ap = tuple(sorted(set(a.ap) | set(b.ap)))
    index = {p: i for i, p in enumerate(ap)}
    ga = [[(t, _reindex(g, a.ap, index)) for t, g in out] for out in a.edges]
    gb = [[(t, _reindex(g, b.ap, index)) for t, g in out] for out in b.edges]
    fa, fb = a.accepting, b.accepting
    start = [(qa, qb, 0) for qa in sorted(a.initial) for qb in sorted(b.initial)]
    number = {s: i for i, s in enumerate(start)}
    order = list(start)
    edges: list[list[tuple[int, Guard]]] = []
    k = 0
    while k < len(order):
        qa, qb, c = order[k]
        k += 1
        nc = 1 if (c == 0 and qa in fa) else 0 if (c == 1 and qb in fb) else c
        row = []
        for ta, g1 in ga[qa]:
            for tb, g2 in gb[qb]:
                g = guard_and(g1, g2)
                if not g:
                    continue
                key = (ta, tb, nc)
                t = number.get(key)
                if t is None:
                    t = number[key] = len(order)
                    order.append(key)
                row.append((t, g))
        edges.append(row)
    accepting = [i for i, (qa, qb, c) in enumerate(order) if c == 1 and qb in fb]
    names = [f"{a.names[qa]}&{b.names[qb]}#{c}" for qa, qb, c in order]
    formula = f"({a.formula}) & ({b.formula})" if a.formula and b.formula else None
    return Buchi(ap, edges, range(len(start)), accepting, names=names, formula=formula)


def is_empty(a: Buchi) -> bool:
    """True when ``a`` accepts no word (no initial state reaches an accepting cycle).

    >>> from ltl_envs.logic.translate import translate
    >>> is_empty(translate("F a & G !a")), is_empty(translate("F a"))
    (True, False)
    """
    return a.is_empty
