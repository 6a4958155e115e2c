"""Edge guards as DNFs of cubes over an ordered proposition tuple.

A *label* (letter) is an ``int`` bitmask over an automaton's ``ap``: bit ``i`` is set when
``ap[i]`` holds. A *cube* is ``(pos, neg)``: the conjunction of the propositions in ``pos``
and the negations of those in ``neg`` (``pos & neg == 0``). A *guard* is a tuple of cubes,
their disjunction: ``()`` is false and ``((0, 0),)`` is true.

The distance of thesis eq. 3.3, Dist(l, χ), of a label to the letters enabled by a guard is
the fewest propositions to flip in ``l``: ``min over cubes of popcount((pos & ~l) | (neg & l))``.
"""

from __future__ import annotations

from typing import Iterable, Sequence

from ..errors import ResourceLimitError
from ._budget import current as _budget

__all__ = [
    "Cube",
    "Guard",
    "TRUE_GUARD",
    "FALSE_GUARD",
    "cube_and",
    "guard_and",
    "guard_or",
    "simplify_guard",
    "satisfies",
    "distance",
    "is_tautology",
    "guard_implies",
    "guard_to_str",
    "label_mask",
    "MAX_GUARD_CUBES",
    "bounded_and",
    "bounded_or",
    "bounded_not",
]

MAX_GUARD_CUBES = 2048
"""Most cubes a guard read from a file (:mod:`.hoa`, :mod:`.never`) may need as a DNF; the
readers build guards with :func:`bounded_and`, :func:`bounded_or` and :func:`bounded_not`,
which raise :class:`~ltl_envs.errors.ResourceLimitError` past it instead of blowing up
(``!(0&1 | 2&3 | ...)`` over ``k`` pairs needs ``2**k`` cubes)."""

Cube = tuple[int, int]
Guard = tuple[Cube, ...]

TRUE_GUARD: Guard = ((0, 0),)
FALSE_GUARD: Guard = ()


def label_mask(props: Iterable[str], ap: Sequence[str]) -> int:
    """Bitmask of the propositions of ``props`` that are in ``ap`` (others are ignored)."""
    index = {p: i for i, p in enumerate(ap)}
    mask = 0
    for p in props:
        i = index.get(p)
        if i is not None:
            mask |= 1 << i
    return mask


def cube_and(a: Cube, b: Cube) -> Cube | None:
    """Conjunction of two cubes, or None when contradictory."""
    pos, neg = a[0] | b[0], a[1] | b[1]
    return None if pos & neg else (pos, neg)


def _cube_products(a: Iterable[Cube], b: Iterable[Cube]) -> set[Cube]:
    """The consistent conjunctions ``x & y`` of a cube of ``a`` with a cube of ``b`` (unsimplified)."""
    out = set()
    for x in a:
        for y in b:
            c = cube_and(x, y)
            if c is not None:
                out.add(c)
    return out


def guard_and(a: Guard, b: Guard) -> Guard:
    """Conjunction of two guards, simplified."""
    return simplify_guard(_cube_products(a, b))


def guard_or(a: Guard, b: Guard) -> Guard:
    """Disjunction of two guards, simplified."""
    return simplify_guard(tuple(a) + tuple(b))


def _subsumes(a: Cube, b: Cube) -> bool:
    """True when every letter of cube ``b`` satisfies cube ``a`` (a has fewer literals)."""
    return (a[0] & ~b[0]) == 0 and (a[1] & ~b[1]) == 0


def simplify_guard(cubes: Iterable[Cube]) -> Guard:
    """Minimise a DNF: merge cubes that differ in one opposed literal, drop subsumed cubes.

    The result is canonical for a given set of cubes (sorted), which keeps automata
    comparable and their printed forms stable. Results are memoised on the set of cubes
    (the translator and :class:`~.buchi.Buchi` simplify the same guards many times).
    """
    key = frozenset(cubes)
    hit = _SIMPLIFIED.get(key)
    if hit is not None:
        return hit
    if len(key) <= 1:
        out = tuple(key)
    else:
        out = _simplify(key)
    if len(_SIMPLIFIED) >= _SIMPLIFIED_LIMIT:
        _SIMPLIFIED.clear()
    _SIMPLIFIED[key] = out
    return out


_SIMPLIFIED: dict[frozenset, Guard] = {}
_SIMPLIFIED_LIMIT = 1 << 16


def _simplify(cubes: frozenset) -> Guard:
    work = set(cubes)
    if (0, 0) in work:
        return TRUE_GUARD
    limits = _budget()
    changed = True
    while changed:
        limits.check_time()
        changed = False
        # drop subsumed cubes
        items = sorted(work, key=lambda c: c[0].bit_count() + c[1].bit_count())
        kept: list[Cube] = []
        for c in items:
            if not any(_subsumes(k, c) for k in kept):
                kept.append(c)
        work = set(kept)
        # merge x&p | x&!p -> x, and resolve x | y&!x -> x | y (one-literal consensus); both
        # need a pair that clashes on a variable, so only such partners are visited (in order)
        pos_of: dict[int, list[int]] = {}
        neg_of: dict[int, list[int]] = {}
        for i, (p, n) in enumerate(kept):
            for v in _bit_list(p):
                pos_of.setdefault(v, []).append(i)
            for v in _bit_list(n):
                neg_of.setdefault(v, []).append(i)
        for a in kept:
            limits.tick()
            partners: set[int] = set()
            for v in _bit_list(a[0]):
                partners.update(neg_of.get(v, ()))
            for v in _bit_list(a[1]):
                partners.update(pos_of.get(v, ()))
            for b in [kept[i] for i in sorted(partners)]:
                if a >= b:
                    continue
                pa, na = a
                pb, nb = b
                diff = (pa ^ pb) | (na ^ nb)
                if pa ^ pb == na ^ nb and (pa ^ pb).bit_count() == 1 and (pa | na) == (pb | nb):
                    merged = (pa & pb, na & nb)
                    work.discard(a)
                    work.discard(b)
                    work.add(merged)
                    changed = True
                    break
                # a and b clash on exactly one variable v, and a without v subsumes b:
                # b can drop its literal on v.
                clash = (pa & nb) | (na & pb)
                if clash.bit_count() == 1 and diff:
                    for x, y in ((a, b), (b, a)):
                        rx = (x[0] & ~clash, x[1] & ~clash)
                        if _subsumes(rx, y):
                            ry = (y[0] & ~clash, y[1] & ~clash)
                            if ry != y:
                                work.discard(y)
                                work.add(ry)
                                changed = True
                            break
                    if changed:
                        break
            if changed:
                break
        if (0, 0) in work:
            return TRUE_GUARD
    return tuple(sorted(work))


def _bit_list(mask: int) -> list[int]:
    """The set bits of ``mask`` (as single-bit ints)."""
    out = []
    while mask:
        low = mask & -mask
        out.append(low)
        mask ^= low
    return out


def satisfies(label: int, guard: Guard) -> bool:
    """True when the letter ``label`` enables ``guard``."""
    for pos, neg in guard:
        if label & pos == pos and label & neg == 0:
            return True
    return False


def distance(label: int, guard: Guard) -> int | None:
    """Dist(l, χ) of thesis eq. 3.3: fewest propositions to flip so ``label`` enables ``guard``.

    None for the false guard.
    """
    best = None
    for pos, neg in guard:
        d = ((pos & ~label) | (neg & label)).bit_count()
        if best is None or d < best:
            best = d
            if d == 0:
                break
    return best


def is_tautology(guard: Guard) -> bool:
    """True when every letter enables ``guard``.

    Shannon expansion over the mentioned variables, lowest first, with an explicit stack
    (no recursion, so guards over thousands of propositions are fine).
    """
    stack = [tuple(guard)]
    while stack:
        cubes = stack.pop()
        if not cubes:
            return False
        if (0, 0) in cubes:
            continue
        used = 0
        for p, n in cubes:
            used |= p | n
        v = used & -used  # lowest variable still mentioned
        stack.append(tuple((p, n & ~v) for p, n in cubes if not p & v))  # v = 0
        stack.append(tuple((p & ~v, n) for p, n in cubes if not n & v))  # v = 1
    return True


def _cap(cubes: set, where: str, reached: int | None = None) -> Guard:
    n = len(cubes) if reached is None else reached
    if n > MAX_GUARD_CUBES:
        raise ResourceLimitError(
            f"{where}: a guard needs {n} cubes in disjunctive normal form, more than "
            f"{MAX_GUARD_CUBES} (ltl_envs.logic.guards.MAX_GUARD_CUBES); write it as a smaller "
            f"DNF or split the edge", limit="guard cubes", value=MAX_GUARD_CUBES, reached=n)
    _budget().tick()
    return tuple(sorted(cubes))


def _drop_subsumed(cubes: set) -> set:
    """The cubes no other cube subsumes (fewest literals first; quadratic, no merging)."""
    kept: list[Cube] = []
    for c in sorted(cubes, key=lambda c: (c[0].bit_count() + c[1].bit_count(), c)):
        if not any(_subsumes(k, c) for k in kept):
            kept.append(c)
    return set(kept)


def bounded_and(a: Guard, b: Guard, where: str = "guard") -> Guard:
    """``a & b`` as a DNF without simplification, at most :data:`MAX_GUARD_CUBES` cubes."""
    if len(a) * len(b) > MAX_GUARD_CUBES * 4:
        _cap(set(), where, len(a) * len(b))
    return _cap(_cube_products(a, b), where)


def bounded_or(a: Guard, b: Guard, where: str = "guard") -> Guard:
    """``a | b`` as a DNF (union of cubes), at most :data:`MAX_GUARD_CUBES` cubes."""
    return _cap(set(a) | set(b), where)


def bounded_not(g: Guard, where: str = "guard") -> Guard:
    """The complement of a DNF (one clause of negated literals per cube, multiplied out
    with subsumed cubes dropped after each step), at most :data:`MAX_GUARD_CUBES` cubes."""
    out: set = {(0, 0)}
    for pos, neg in g:
        lits = [(0, v) for v in _bit_list(pos)] + [(v, 0) for v in _bit_list(neg)]
        if len(out) * len(lits) > MAX_GUARD_CUBES * 4:
            _cap(set(), where, len(out) * len(lits))
        step = _cube_products(out, lits)
        _cap(step, where)  # before the quadratic pruning, so it stays bounded
        out = _drop_subsumed(step)
        if not out:
            break
    return _cap(out, where)


def guard_implies(a: Guard, b: Guard) -> bool:
    """True when every letter enabling ``a`` also enables ``b``."""
    for pa, na in a:
        # cube a_i implies b iff b restricted to a_i is a tautology
        restricted = []
        for pb, nb in b:
            if pb & na or nb & pa:
                continue
            restricted.append((pb & ~pa, nb & ~na))
        if not is_tautology(tuple(restricted)):
            return False
    return True


def guard_to_str(guard: Guard, ap: Sequence[str], syntax: str = "spot") -> str:
    """Print a guard: ``"spot"`` (``a & !b | c``), ``"spin"`` (``(a && !b) || (c)``) or ``"hoa"`` (indices)."""
    if not guard:
        return "false" if syntax == "spot" else ("0" if syntax in ("spin", "never") else "f")
    if guard == TRUE_GUARD:
        return "true" if syntax == "spot" else ("1" if syntax in ("spin", "never") else "t")
    and_, or_ = {"spot": (" & ", " | "), "spin": (" && ", " || "), "never": (" && ", " || "),
                 "hoa": ("&", " | ")}[syntax]
    parts = []
    for pos, neg in guard:
        lits = []
        for i in range(max(pos | neg, 1).bit_length()):
            name = str(i) if syntax == "hoa" else ap[i]
            if pos >> i & 1:
                lits.append(name)
            elif neg >> i & 1:
                lits.append("!" + name)
        text = and_.join(lits)
        if syntax in ("spin", "never"):
            text = f"({text})"
        parts.append(text)
    return or_.join(parts)
