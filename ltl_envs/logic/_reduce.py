"""Stage 4 of the translation: language-preserving reduction of state-based Büchi automata.

The automaton is ``edges[s] = {target: [cube, ...]}``, ``accepting[s]``, initial state 0.
Reductions, iterated to a fixpoint:

* trimming: keep the states reachable from the initial state that reach an accepting cycle;
  accepting states on no cycle are made non-accepting (they are never visited infinitely often);
* direct simulation [1]: ``q ≼ r`` when ``q`` accepting implies ``r`` accepting and every
  letter's move of ``q`` is matched by a move of ``r`` into a simulating state. States that
  simulate each other are merged (the quotient keeps the language; this subsumes bisimulation,
  i.e. merging states with the same successors, guards and acceptance), and an edge ``q → s``
  is dropped when every letter enabling it also leads ``q`` into a state strictly simulating
  ``s`` (Somenzi & Bloem's "little brothers" [2]); when only some letters do, they are cut
  from the guard if that does not add cubes (this often makes the automaton deterministic).

The simulation is computed on letters (over the propositions the guards mention, except
those with the same literal in every cube, such as the ``!obstacle`` of ``G !obstacle``,
which are fixed; letters with identical moves merged) with boolean matrix products on
packed bitsets (integer numpy operations: no BLAS, no thread pool); for guards over more than 12 such propositions it is computed symbolically on the guards
instead (slower, same relation), and automata too large for either are only quotiented by
bisimulation (guards compared as letter sets when there are at most 2^14 letters).

.. [1] K. Etessami, T. Wilke, R. A. Schuller, "Fair Simulation Relations, Parity Games, and
       State Space Reduction for Büchi Automata", SIAM J. Comput. 34(5), 2005.
.. [2] F. Somenzi, R. Bloem, "Efficient Büchi Automata from LTL Formulae", CAV 2000.
"""

from __future__ import annotations

import numpy as np

from .buchi import _on_cycle
from ._budget import current as _budget
from .guards import guard_and, guard_implies, simplify_guard

__all__ = ["reduce_buchi", "trim"]

Edges = list[dict[int, list[tuple[int, int]]]]

_MAX_LETTERS = 1 << 12  # letters are enumerated for guards over at most 12 propositions
_MAX_CELLS = 4e7  # and when the letter matrix (letters * states^2 booleans) stays below this
_MAX_WORK = 3e7  # and when letter classes * states^3 stays below this
_MAX_GUARD_STATES = 80  # otherwise the simulation works on guards, up to 80 states


def trim(edges: Edges, accepting: list[bool]) -> tuple[Edges, list[bool], list[int]]:
    """Restrict to states reachable from 0 that reach an accepting cycle.

    Returns ``(edges, accepting, old)`` with ``old[new_state] = old_state``; the initial
    state stays 0. When nothing is live the result is one non-accepting state without edges.
    """
    n = len(edges)
    comp, cyclic = _on_cycle(n, [list(out) for out in edges])
    good = {comp[q] for q in range(n) if accepting[q] and cyclic[q]}
    pred: list[list[int]] = [[] for _ in range(n)]
    for q, out in enumerate(edges):
        for t in out:
            pred[t].append(q)
    live = [comp[q] in good for q in range(n)]
    stack = [q for q in range(n) if live[q]]
    while stack:
        x = stack.pop()
        for p in pred[x]:
            if not live[p]:
                live[p] = True
                stack.append(p)
    if not live[0]:
        return [{}], [False], [0]
    order = [0]
    new = {0: 0}
    k = 0
    while k < len(order):
        for t in edges[order[k]]:
            if live[t] and t not in new:
                new[t] = len(order)
                order.append(t)
        k += 1
    out_edges = [{new[t]: g for t, g in edges[q].items() if t in new} for q in order]
    out_acc = [accepting[q] and cyclic[q] for q in order]
    return out_edges, out_acc, order


def _letter_matrix(edges: Edges) -> np.ndarray | None:
    """``S[a, q, s]``: letter class ``a`` enables ``q → s``; None when the guards mention more
    than 12 free propositions or the matrix would be too large. Letters range over the
    propositions the guards mention, those with the same literal in every cube fixed to it,
    and letters with identical moves are merged."""
    n = len(edges)
    letters, compress = _letters(edges)
    if letters is None:
        return None
    n_letters = len(letters)
    if n_letters > _MAX_LETTERS or n_letters * n * n > _MAX_CELLS:
        return None
    s = np.zeros((n_letters, n, n), dtype=bool)
    edge_set = _edge_sets(letters, compress)
    n_bytes = (n_letters + 7) // 8
    src, dst, sets = [], [], []
    for q, out in enumerate(edges):
        for t, cubes in out.items():
            src.append(q)
            dst.append(t)
            sets.append(edge_set(cubes).to_bytes(n_bytes, "big"))
    if sets:  # every edge's letters unpacked in one call: (edges, letters)
        bits = np.unpackbits(np.frombuffer(b"".join(sets), dtype=np.uint8).reshape(len(sets), n_bytes),
                             axis=1, count=n_letters).astype(bool)
        s[:, src, dst] = bits.T
    packed = np.packbits(s.reshape(n_letters, n * n), axis=1)
    first: dict[bytes, int] = {}
    for a in range(n_letters):
        first.setdefault(packed[a].tobytes(), a)
    return s[sorted(first.values())]


def _or_rows(s: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """``out[a, r]`` = bitwise OR of the packed rows ``rows[r']`` over the ``r'`` with
    ``s[a, r, r']`` (a boolean matrix product on bitsets: integer ops only, no BLAS, no
    threads); ``s`` is ``(L, n, n)`` bool, ``rows`` ``(n, W)`` uint8, ``out`` ``(L, n, W)``."""
    n_letters, n, _ = s.shape
    out = np.zeros((n_letters * n, rows.shape[1]), dtype=np.uint8)
    a, r, r2 = np.nonzero(s)  # C order: sorted by (a, r)
    if len(a):
        key = a * n + r
        starts = np.flatnonzero(np.concatenate(([True], key[1:] != key[:-1])))
        out[key[starts]] = np.bitwise_or.reduceat(rows[r2], starts, axis=0)
    return out.reshape(n_letters, n, rows.shape[1])


def _simulation(s: np.ndarray, accepting: list[bool]) -> np.ndarray:
    """Greatest direct simulation on letters: ``G[r, q]`` is True when ``r`` simulates ``q``.

    Refines ``q accepting => r accepting`` until ``r`` matches every move of ``q``:
    ``D[a, r, q'] = OR_r' S[a, r, r'] & G[r', q']`` and the pair survives when
    ``S[a, q, :] <= D[a, r, :]`` for every letter class ``a``; rows are packed bitsets
    (:func:`_or_rows`), so the result does not depend on BLAS or its thread pool.
    """
    acc = np.asarray(accepting, dtype=bool)
    g = ~(acc[None, :] & ~acc[:, None])  # q accepting -> r accepting
    enabled = s.any(axis=2)  # (a, q)
    g &= ~(enabled[:, None, :] & ~enabled[:, :, None]).any(axis=0)
    sp = np.packbits(s, axis=2)  # sp[a, q]: the successors of q on a, packed
    limits = _budget()
    while True:
        limits.check_time()
        d = _or_rows(s, np.packbits(g, axis=1))  # d[a, r]: states r's moves simulate, packed
        # viol[q, r]: a move of q (on some letter class) that r misses
        viol = ((sp[:, :, None, :] & ~d[:, None, :, :]) != 0).any(axis=(0, 3))
        new = g & ~viol.T
        if np.array_equal(new, g):
            return g
        g = new


_SMALL_WORK = 1 << 12  # letters * states^2 up to which the simulation runs on Python ints


def _small_letter_moves(edges: Edges) -> list[list[int]] | None:
    """``moves[a][q]``: the successors of ``q`` on letter class ``a`` as a bitmask (Python int),
    letters as in :func:`_letter_matrix`, classes with identical moves merged; None when the
    automaton is too large for :func:`_small_simulation` (then the numpy path runs)."""
    n = len(edges)
    letters, compress = _letters(edges)
    if letters is None or len(letters) * n * n > _SMALL_WORK:
        return None
    cubes = {}
    for q, out in enumerate(edges):
        for t, cs in out.items():
            for c in cs:
                cubes[(q, t, c)] = None  # degeneralised guards repeat cubes: each once
    table = [(q, 1 << t, compress(p), compress(ng)) for q, t, (p, ng) in cubes]
    seen: dict[tuple[int, ...], None] = {}
    for x in range(len(letters)):
        row = [0] * n
        for q, bit, p, ng in table:
            if x & p == p and not x & ng:
                row[q] |= bit
        seen.setdefault(tuple(row), None)
    return [list(r) for r in seen]


def _small_simulation(moves: list[list[int]], accepting: list[bool]):
    """:func:`_by_letters` on Python-int bitsets for small automata (no numpy set-up cost; the
    same greatest direct simulation, so the same result)."""
    n = len(accepting)
    acc = sum(1 << q for q in range(n) if accepting[q])
    full = (1 << n) - 1
    sim = []  # sim[q]: the states r that simulate q
    enabled = [sum(1 << r for r in range(n) if row[r]) for row in moves]  # states with a move
    for q in range(n):
        m = acc if accepting[q] else full
        for en in enabled:
            if en >> q & 1:
                m &= en
        sim.append(m)
    pred = []  # pred[a][s]: the states with a move to s on letter class a
    for row in moves:
        p = [0] * n
        for r in range(n):
            rest = row[r]
            while rest:
                low = rest & -rest
                rest ^= low
                p[low.bit_length() - 1] |= 1 << r
        pred.append(p)
    out_moves = [[(a, row[q]) for a, row in enumerate(moves) if row[q]] for q in range(n)]
    limits = _budget()
    changed = True
    while changed:  # r keeps simulating q while every move q -a-> q' has r -a-> r' with r' in sim[q']
        limits.check_time()
        changed = False
        good: dict[int, int] = {}  # a * n + q' -> the states with an a-move into sim[q']
        for q in range(n):
            keep = sim[q]
            for a, sq in out_moves[q]:
                while sq and keep:
                    b = sq & -sq
                    sq ^= b
                    q2 = b.bit_length() - 1
                    g = good.get(a * n + q2)
                    if g is None:
                        g, rest, pa = 0, sim[q2], pred[a]
                        while rest:
                            low = rest & -rest
                            rest ^= low
                            g |= pa[low.bit_length() - 1]
                        good[a * n + q2] = g
                    keep &= g
            if keep != sim[q]:
                sim[q] = keep
                changed = True
                good.clear()
    up = [sum(1 << r for r in range(n) if sim[q] >> r & 1 and not sim[r] >> q & 1) for q in range(n)]
    g = [[bool(sim[q] >> r & 1) for q in range(n)] for r in range(n)]  # g[r][q]: r simulates q
    dominated = [[True] * n for _ in range(n)]
    partly = [[False] * n for _ in range(n)]
    for q in range(n):
        dq, pq = dominated[q], partly[q]
        for _, succ in out_moves[q]:
            sq = succ
            while sq:
                b = sq & -sq
                sq ^= b
                t = b.bit_length() - 1
                if succ & up[t]:
                    pq[t] = True
                else:
                    dq[t] = False
    return g, dominated, partly


def _by_letters(edges: Edges, accepting: list[bool]):
    """``(G, dominated, partly)`` computed on letter classes, or None when too costly."""
    n = len(edges)
    moves = _small_letter_moves(edges)
    if moves is not None:
        return _small_simulation(moves, accepting)
    s = _letter_matrix(edges)
    if s is None or s.shape[0] * n ** 3 > _MAX_WORK:
        return None
    g = _simulation(s, accepting)
    strict = g & ~g.T
    cover = np.unpackbits(_or_rows(s, np.packbits(strict, axis=1)), axis=2,
                          count=n).astype(bool)  # cover[a, q, t]: a move of q to a bigger brother of t
    return g, (~s | cover).all(axis=0), (s & cover).any(axis=0)


def _by_guards(edges: Edges, accepting: list[bool]):
    """``(G, dominated, partly)`` computed symbolically on guards (for large alphabets)."""
    n = len(edges)
    if n > _MAX_GUARD_STATES:
        return None
    guards = [{t: simplify_guard(c) for t, c in out.items()} for out in edges]
    enabled = [simplify_guard(c for gd in out.values() for c in gd) for out in guards]
    sim = [{r for r in range(n) if (accepting[r] or not accepting[q])
            and guard_implies(enabled[q], enabled[r])} for q in range(n)]  # sim[q]: r >= q
    changed = True
    limits = _budget()
    while changed:
        changed = False
        for q in range(n):
            limits.check_time()
            for r in list(sim[q]):
                if r != q and not all(
                        guard_implies(gq, tuple(c for u, gu in guards[r].items() if u in sim[t] for c in gu))
                        for t, gq in guards[q].items()):
                    sim[q].discard(r)
                    changed = True
    g = np.zeros((n, n), dtype=bool)
    for q in range(n):
        g[list(sim[q]), q] = True
    strict = g & ~g.T
    dominated = np.zeros((n, n), dtype=bool)
    partly = np.zeros((n, n), dtype=bool)
    for q in range(n):
        for t, gq in guards[q].items():
            bigger = tuple(c for u, gu in guards[q].items() if strict[u, t] for c in gu)
            if bigger:
                dominated[q, t] = guard_implies(gq, bigger)
                partly[q, t] = bool(guard_and(gq, bigger))
    return g, dominated, partly


def _by_bisimulation(edges: Edges, accepting: list[bool]) -> list[int]:
    """The block of each state in the coarsest bisimulation (same acceptance, same guard into
    each class), the cheap fallback for automata too large for simulation; memory linear in
    the automaton. Guards are compared as letter sets (bit strings over the letters of
    :func:`_letters`) when there are at most ``_MAX_SET_LETTERS`` letters, else as simplified
    DNFs."""
    n = len(edges)
    limits = _budget()
    sets = _letter_sets(edges)
    block = [int(a) for a in accepting]
    count = len(set(block))
    while True:
        sigs: dict[tuple, int] = {}
        new = []
        for q in range(n):
            limits.tick()
            if sets is not None:
                into_set: dict[int, int] = {}
                for t, m in sets[q].items():
                    b = block[t]
                    into_set[b] = into_set.get(b, 0) | m
                key = (block[q], frozenset(into_set.items()))
            else:
                into: dict[int, list] = {}
                for t, cubes in edges[q].items():
                    into.setdefault(block[t], []).extend(cubes)
                key = (block[q], frozenset((b, simplify_guard(c)) for b, c in into.items()))
            new.append(sigs.setdefault(key, len(sigs)))
        if len(sigs) == count:
            break
        block, count = new, len(sigs)
    return block


_MAX_SET_LETTERS = 1 << 14


def _letters(edges: Edges):
    """``(letters, compress)``: the letters (int64 over renumbered propositions) that matter
    for ``edges`` — the propositions the guards mention, those with the same literal in
    every cube fixed to it (a letter violating it enables no move) — and the map of a cube
    mask onto that numbering; ``letters`` is None when there would be too many."""
    support = 0
    common_pos = common_neg = -1
    for out in edges:
        for cubes in out.values():
            for p, ng in cubes:
                support |= p | ng
                common_pos &= p
                common_neg &= ng
    if common_pos == -1:  # no cubes at all
        common_pos = common_neg = 0
    free = support & ~(common_pos | common_neg)
    bits = [i for i in range(free.bit_length()) if free >> i & 1]

    if bits == list(range(len(bits))):  # the free propositions are the low bits: no renumbering
        mask = (1 << len(bits)) - 1

        def compress(x: int) -> int:
            return x & mask
    else:
        def compress(x: int) -> int:
            return sum(1 << j for j, b in enumerate(bits) if x >> b & 1)

    if 1 << len(bits) > max(_MAX_LETTERS, _MAX_SET_LETTERS):
        return None, compress
    return np.arange(1 << len(bits), dtype=np.int64), compress


def _letter_sets(edges: Edges) -> list[dict[int, int]] | None:
    """The letters enabling each edge as a bit string (Python int), or None when too many."""
    letters, compress = _letters(edges)
    if letters is None or len(letters) > _MAX_SET_LETTERS:
        return None
    edge_set = _edge_sets(letters, compress)
    return [{t: edge_set(cubes) for t, cubes in out.items()} for out in edges]


def _edge_sets(letters: np.ndarray, compress):
    """A function mapping a list of cubes to the set of ``letters`` enabling it, as a bit
    string (Python int, letter ``i`` at bit position ``i`` of the packed big-endian bytes);
    each distinct cube is evaluated once (degeneralised guards repeat cubes a lot)."""
    of_cube: dict[tuple[int, int], int] = {}

    def edge_set(cubes) -> int:
        m = 0
        for cube in cubes:
            c = of_cube.get(cube)
            if c is None:
                p, ng = compress(cube[0]), compress(cube[1])
                ok = ((letters & p) == p) & ((letters & ng) == 0)
                c = of_cube[cube] = int.from_bytes(np.packbits(ok).tobytes(), "big")
            m |= c
        return m

    return edge_set


def _reduce_once(edges: Edges, accepting: list[bool]):
    n = len(edges)
    if n <= 1:
        return None
    found = _by_letters(edges, accepting) or _by_guards(edges, accepting)
    if found is None:  # no simulation: merge bisimilar states, drop no edge
        block = _by_bisimulation(edges, accepting)
        first: dict[int, int] = {}
        rep = [first.setdefault(block[q], q) for q in range(n)]  # smallest equivalent state
        if all(rep[q] == q for q in range(n)):
            return None
        new_edges: Edges = [dict() for _ in range(n)]
        for q in range(n):
            if rep[q] == q:
                for t, cubes in edges[q].items():
                    new_edges[q].setdefault(rep[t], []).extend(cubes)
        return new_edges
    g, dominated, partly = (x.tolist() if isinstance(x, np.ndarray) else x for x in found)
    rep = [next(r for r in range(n) if g[q][r] and g[r][q]) for q in range(n)]  # smallest equivalent state
    strict = [[g[u][t] and not g[t][u] for t in range(n)] for u in range(n)]
    changed = any(rep[q] != q for q in range(n))
    new_edges: Edges = [dict() for _ in range(n)]
    for q in range(n):
        if rep[q] != q:
            continue
        for t, cubes in edges[q].items():
            if dominated[q][t]:
                changed = True
                continue
            if partly[q][t]:
                bigger = simplify_guard(c for u, cs in edges[q].items() if strict[u][t] for c in cs)
                narrowed = _guard_minus(cubes, bigger)
                if narrowed is not None and len(narrowed) <= len(simplify_guard(cubes)):
                    cubes = narrowed
                    changed = True
            new_edges[q].setdefault(rep[t], []).extend(cubes)
    if not changed:
        return None
    return new_edges


_MAX_PIECES = 64


def _guard_minus(g, h) -> tuple | None:
    """The cubes of ``g & !h`` (disjoint cube differences, then minimised); None when the
    difference grows beyond ``_MAX_PIECES`` cubes on the way (the caller then keeps ``g``)."""
    pieces = list(g)
    for dp, dn in h:
        out = []
        for cp, cn in pieces:
            if cp & dn or cn & dp:  # disjoint: nothing to remove
                out.append((cp, cn))
                continue
            pos, neg = cp, cn
            for i in range(max(dp | dn, 1).bit_length()):
                bit = 1 << i
                if dp & bit and not cp & bit:
                    out.append((pos, neg | bit))
                    pos |= bit
                elif dn & bit and not cn & bit:
                    out.append((pos | bit, neg))
                    neg |= bit
        if len(out) > _MAX_PIECES:
            return None
        pieces = out
    return simplify_guard(pieces)


def reduce_buchi(edges: Edges, accepting: list[bool]) -> tuple[Edges, list[bool], list[int]]:
    """Trim, then quotient by direct simulation and drop little-brother edges, to a fixpoint.

    Returns ``(edges, accepting, old)`` as :func:`trim` does (``old`` maps to the input states).
    """
    edges, accepting, old = trim(edges, accepting)
    for _ in range(8):
        _budget().check_time()
        red = _reduce_once(edges, accepting)
        if red is None:
            break
        edges, accepting, old2 = trim(red, accepting)
        old = [old[q] for q in old2]
    return edges, accepting, old
