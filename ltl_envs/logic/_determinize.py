"""Stage 5 of the translation: a deterministic Büchi automaton of the same language, when one is cheap.

Many task languages (safety, obligations, ``G F`` conjunctions and their guarded forms) have a
deterministic Büchi automaton as small as the nondeterministic one, and a deterministic automaton
is what the monitor and the planners like best (one tracked state, exact rewards). Given the
reduced automaton A = (Q, δ, 0, F), :func:`determinize` tries three kinds of candidate D, each
checked exactly, and keeps the first that passes:

*Choosing one target.* Where A has two moves on a letter, keep one of them (by a few fixed
preference orders). The sub-automaton D has A's states and L(D) ⊆ L(A); L(A) ⊆ L(D) is checked
as below. This is the little-brother pruning of :mod:`._reduce` with the (delayed, language)
domination it cannot see checked after the fact instead of proved by a simulation before.

*The subset construction*, a macro state accepting when it holds an accepting state of A:
L(A) ⊆ L(D) always; L(D) ⊆ L(A) is checked by emptiness of D × A_¬φ (an automaton of the
negated formula, built by the caller, fully checked product, two acceptance sets).

*The breakpoint construction* (Miyano & Hayashi [1]):

- a state is (R, B, v): R the states A can be in, B ⊆ R those whose run has visited F since the
  last breakpoint; reading σ gives R' = δ(R, σ) and B' = δ(B, σ) ∪ (R' ∩ F); when B' = R' the
  step is a breakpoint: the target is (R', ∅, accepting);
- infinitely many breakpoints give an accepting run of A (König's lemma), so L(D) ⊆ L(A) always.

The converse does not hold in general, so it is *checked*: L(A) ⊆ L(D) iff the product A × D
has no cycle through an accepting state of A that avoids the accepting states of D (D is
deterministic, so its complement is this co-Büchi condition; no complementation of A is needed).
When the check passes, D is minimised by partition refinement (Moore), with the acceptance of
states on no cycle free to take either value (they are visited once), and then reduced like
every automaton (:mod:`._reduce`). The caller keeps D when it has no more states than A.

Letters are handled as the classes of :func:`~.ops.letter_classes` over every guard of A, so the
construction costs (states of D) × (classes) bit operations; it is abandoned past a budget of
states or classes (:data:`MAX_DBA_STATES`, :data:`MAX_CLASSES`).

.. [1] S. Miyano, T. Hayashi, "Alternating finite automata on ω-words", TCS 32, 1984.
"""

from __future__ import annotations

from operator import or_

from ._budget import current as _budget
from .buchi import _on_cycle
from .guards import simplify_guard

__all__ = ["determinize", "MAX_DBA_STATES", "MAX_CLASSES"]

MAX_DBA_STATES = 256
"""Most states of a subset or breakpoint candidate (beyond it the attempt is abandoned)."""

MAX_CLASSES = 256
"""Most letter classes of the automaton's guards (beyond it no attempt is made)."""

MAX_EDGE_CLASSES = 48
"""Most letter classes one edge of a subset or breakpoint candidate may join."""


def _classes(edges):
    """Letter classes of all guards: ``(cubes, succ)`` with ``succ[q][k]`` the bitmask of the
    targets of ``q`` on class ``k``; None past :data:`MAX_CLASSES`."""
    from .ops import letter_classes

    trans = [((q, t), g) for q, out in enumerate(edges) for t, g in out]
    try:
        leaves = letter_classes(trans, max_leaves=MAX_CLASSES)
    except Exception:  # ResourceLimitError: too many classes
        return None
    n = len(edges)
    succ = [[0] * len(leaves) for _ in range(n)]
    for k, (_, tags) in enumerate(leaves):
        for q, t in tags:
            succ[q][k] |= 1 << t
    return [c for c, _ in leaves], succ


def determinize(edges, accepting: list[bool], negation=None, max_states: int | None = None,
                same_size: bool = True):
    """A deterministic automaton of the same language as ``(edges, accepting)`` (initial state
    0; ``edges[q]`` lists ``(target, guard)``), as ``(edges, accepting)`` in the same format, or
    None when no candidate is small enough and of the same language.

    Candidates, smallest kept: choosing one target (only when ``same_size``: it never has
    fewer states), the subset construction when ``negation`` (a callable returning an
    automaton of the complement language as ``(edges, accepting)`` over the same propositions,
    initial state 0, or None) is given, and the breakpoint construction when neither passed.
    Candidates with more than ``max_states`` states after minimisation are not checked.
    """
    n = len(edges)
    if n > 64:
        return None
    cls = _classes(edges)
    if cls is None:
        return None
    cubes, succ = cls
    k_all = range(len(cubes))
    fmask = sum(1 << q for q in range(n) if accepting[q])
    limit = MAX_DBA_STATES if max_states is None else max_states

    zero = [0] * len(cubes)
    memo: dict[int, list[int]] = {0: zero}

    def post(s: int) -> list[int]:
        """δ(s, k) for every class k of the state set ``s`` (a bitmask), memoised for this call:
        the subset and breakpoint constructions meet the same sets again and again."""
        out = memo.get(s)
        if out is None:
            out, rest = zero, s
            while rest:
                low = rest & -rest
                out = list(map(or_, out, succ[low.bit_length() - 1]))
                rest ^= low
            memo[s] = out
        return out

    best = None  # (states, edges, accepting) of the smallest candidate that passed
    if same_size and not all(x & (x - 1) == 0 for row in succ for x in row):
        tried: set[tuple] = set()
        for rank in _ranks(n, succ):
            delta = _choose(succ, rank)
            key = tuple(map(tuple, delta))
            if key in tried:  # another order chose the same targets: already refuted
                continue
            tried.add(key)
            if _covers(n, succ, accepting, delta, accepting, k_all):
                pruned = _pruned(edges, rank)
                if pruned is not None:
                    best = (n, pruned, list(accepting))
                else:
                    cand = _as_edges(*_minimise(delta, list(accepting)), cubes)
                    if cand is not None:
                        best = (len(cand[0]), *cand)
                break

    def better(delta) -> bool:
        return len(delta) <= limit and (best is None or len(delta) < best[0])

    if negation is not None:
        sub = _subset(post, fmask, k_all)
        if sub is not None:
            delta, d_acc = _minimise(*sub)
            if better(delta) and _joins_few_classes(delta):
                neg = negation()
                if neg is not None and _disjoint(delta, d_acc, cubes, neg):
                    cand = _as_edges(delta, d_acc, cubes)  # guards are minimised only once it passed
                    best = (len(delta), *cand)
    if best is None:
        bp = _breakpoint(post, fmask, k_all)
        if bp is not None:
            delta, d_acc = _minimise(*bp)
            if better(delta) and _covers(n, succ, accepting, bp[0], bp[1], k_all):
                cand = _as_edges(delta, d_acc, cubes)
                if cand is not None:
                    best = (len(delta), *cand)
    return None if best is None else best[1:]


def _ranks(n, succ):
    """Preference orders of targets for :func:`_choose` (a lower rank wins): by state number,
    both ways, and self-loops last or first."""
    yield list(range(n))
    yield list(range(n, 0, -1))
    yield "away"
    yield "stay"


def _choose(succ, rank):
    """The sub-automaton keeping, from each state and letter class, one target of the
    automaton's (by ``rank``); its language is included in the automaton's."""
    delta = []
    for q, row in enumerate(succ):
        out = []
        for ts in row:
            if not ts:
                out.append(-1)
                continue
            cands = [t for t in range(ts.bit_length()) if ts >> t & 1]
            out.append(min(cands, key=_key(rank, q)))
        delta.append(out)
    return delta


def _key(rank, q):
    if rank == "away":
        return lambda t: (t == q, t)
    if rank == "stay":
        return lambda t: (t != q, t)
    return rank.__getitem__


def _pruned(edges, rank):
    """The automaton of :func:`_choose` written with A's guards: the guard of ``q -> t`` less
    those of the targets preferred to ``t``; None when a difference grows too large."""
    from ._reduce import _guard_minus

    out = []
    for q, row in enumerate(edges):
        key = _key(rank, q)
        ordered = sorted(row, key=lambda e: key(e[0]))
        new_row, before = [], []
        for t, g in ordered:
            h = _guard_minus(g, simplify_guard(before)) if before else tuple(g)
            if h is None:
                return None
            if h:
                new_row.append((t, h))
            before.extend(g)
        out.append(sorted(new_row))
    return out


def _joins_few_classes(delta) -> bool:
    """No edge of ``delta`` joins more than :data:`MAX_EDGE_CLASSES` letter classes (the test
    :func:`_as_edges` makes, without minimising any guard)."""
    for row in delta:
        count: dict[int, int] = {}
        for t in row:
            if t >= 0:
                count[t] = count.get(t, 0) + 1
        if any(c > MAX_EDGE_CLASSES for c in count.values()):
            return False
    return True


def _as_edges(delta, d_acc, cubes):
    """Edges with guards from the letter classes; None when an edge would join more than
    :data:`MAX_EDGE_CLASSES` classes (minimising such a guard costs more than it saves)."""
    out = []
    for row in delta:
        by_t: dict[int, list] = {}
        for k, t in enumerate(row):
            if t >= 0:
                by_t.setdefault(t, []).append(cubes[k])
        if any(len(cs) > MAX_EDGE_CLASSES for cs in by_t.values()):
            return None
        out.append([(t, simplify_guard(cs)) for t, cs in sorted(by_t.items())])
    return out, d_acc


def _subset(post, fmask, k_all):
    """The subset construction, a state accepting when it holds an accepting state of A:
    L(A) ⊆ L(D) always (the converse is checked by :func:`_disjoint`)."""
    ids = {1: 0}
    order = [1]
    delta: list[list[int]] = []
    limits = _budget()
    i = 0
    while i < len(order):
        limits.tick()
        r = order[i]
        i += 1
        row = []
        for r2 in post(r):
            if not r2:
                row.append(-1)
                continue
            j = ids.get(r2)
            if j is None:
                if len(order) >= MAX_DBA_STATES:
                    return None
                j = ids[r2] = len(order)
                order.append(r2)
            row.append(j)
        delta.append(row)
    return delta, [bool(r & fmask) for r in order]


def _disjoint(delta, d_acc, cubes, neg) -> bool:
    """L(D) ∩ L(N) = ∅ for the deterministic D (rows over the letter classes ``cubes``) and an
    automaton N of the complement language: no cycle of D × N meeting both acceptance sets."""
    n_edges, n_acc = neg
    index: dict[tuple[int, int], int] = {(0, 0): 0}
    nodes = [(0, 0)]
    adj: list[list[int]] = []
    limits = _budget()
    i = 0
    while i < len(nodes):
        limits.tick()
        d, q = nodes[i]
        i += 1
        row = []
        for k, (p1, n1) in enumerate(cubes):
            d2 = delta[d][k]
            if d2 < 0:
                continue
            for t, g in n_edges[q]:
                if any(not (p1 & n2 or p2 & n1) for p2, n2 in g):
                    key = (d2, t)
                    j = index.get(key)
                    if j is None:
                        j = index[key] = len(nodes)
                        nodes.append(key)
                    row.append(j)
        adj.append(row)
    comp, cyclic = _on_cycle(len(nodes), adj)
    hit_d: set[int] = set()
    hit_n: set[int] = set()
    for x, (d, q) in enumerate(nodes):
        if cyclic[x]:
            if d_acc[d]:
                hit_d.add(comp[x])
            if n_acc[q]:
                hit_n.add(comp[x])
    return not (hit_d & hit_n)


def _breakpoint(post, fmask, k_all):
    """The breakpoint construction: L(D) ⊆ L(A) always (the converse is checked by
    :func:`_covers`)."""
    limits = _budget()
    start = (1, 0, False)
    ids = {start: 0}
    order = [start]
    delta: list[list[int]] = []
    i = 0
    while i < len(order):
        limits.tick()
        r, b, _ = order[i]
        i += 1
        row = []
        for r2, pb in zip(post(r), post(b)):
            if not r2:
                row.append(-1)
                continue
            b2 = (pb | (r2 & fmask)) & r2
            key = (r2, 0, True) if b2 == r2 else (r2, b2, False)
            j = ids.get(key)
            if j is None:
                if len(order) >= MAX_DBA_STATES:
                    return None
                j = ids[key] = len(order)
                order.append(key)
            row.append(j)
        delta.append(row)
    return delta, [key[2] for key in order]


def _covers(n, succ, accepting, delta, d_acc, k_all) -> bool:
    """L(A) ⊆ L(D): no cycle of the reachable A × D through an accepting state of A inside the
    part where D does not accept."""
    index: dict[tuple[int, int], int] = {(0, 0): 0}
    nodes = [(0, 0)]
    adj: list[list[int]] = []
    limits = _budget()
    i = 0
    while i < len(nodes):
        limits.tick()
        q, d = nodes[i]
        i += 1
        row = []
        drow = delta[d] if d >= 0 else None
        for k, ts in enumerate(succ[q]):
            d2 = drow[k] if drow is not None else -1  # -1: D has no run (a rejecting sink)
            while ts:
                low = ts & -ts
                ts ^= low
                key = (low.bit_length() - 1, d2)
                j = index.get(key)
                if j is None:
                    j = index[key] = len(nodes)
                    nodes.append(key)
                row.append(j)
        adj.append(row)
    keep = [d < 0 or not d_acc[d] for _, d in nodes]
    sub = [[y for y in row if keep[y]] if keep[x] else [] for x, row in enumerate(adj)]
    _, cyclic = _on_cycle(len(nodes), sub)
    return not any(keep[x] and accepting[q] and cyclic[x] for x, (q, _) in enumerate(nodes))


def _minimise(delta, acc):
    """Moore partition refinement; the acceptance of states on no cycle is free (they are visited
    once), and both values are tried, keeping the coarser partition. Blocks are renumbered
    breadth first from the initial state's; a block of states on no cycle is not accepting."""
    n = len(delta)
    _, cyclic = _on_cycle(n, [[t for t in row if t >= 0] for row in delta])
    best = None
    for free in (True, False):
        a = [acc[q] if cyclic[q] else free for q in range(n)]
        block = [int(x) for x in a]
        count = len(set(block))
        while True:
            sig: dict[tuple, int] = {}
            block = [sig.setdefault((block[q], tuple(block[t] if t >= 0 else -1 for t in delta[q])),
                                    len(sig)) for q in range(n)]
            if len(sig) == count:
                break
            count = len(sig)
        if best is None or count < best[0]:
            best = (count, block, a)
    _, block, a = best
    rep: dict[int, int] = {}
    for q in range(n):
        rep.setdefault(block[q], q)
    on_cycle = {block[q] for q in range(n) if cyclic[q]}
    new_id = {block[0]: 0}
    order = [block[0]]
    for b in order:
        for t in delta[rep[b]]:
            if t >= 0 and block[t] not in new_id:
                new_id[block[t]] = len(order)
                order.append(block[t])
    out = [[new_id[block[t]] if t >= 0 else -1 for t in delta[rep[b]]] for b in order]
    return out, [a[rep[b]] and b in on_cycle for b in order]
