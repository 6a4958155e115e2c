"""Operations on Büchi automata: synchronous product (intersection), emptiness, letter classes.

Together they decide language inclusion against a formula: ``L(A) ⊆ L(φ)`` iff
``is_empty(intersect(A, translate(Not(φ))))``. The tests use this ltlcross-style:
``intersect(translate(φ), translate(Not(φ)))`` must be empty.

The env monitor decides the exactness of its tracker D (a deterministic automaton) with the
generalised forms: :func:`product_graph` (the reachable product of two automata as a sparse graph,
optionally with the second completed by a sink) and :func:`has_fair_cycle` (a cycle visiting every
one of several acceptance sets while avoiding another: generalised Büchi emptiness with one co-Büchi
set, by SCCs, thesis Alg. 15). :func:`letter_classes` splits the letters into the classes on which a
set of labelled transitions is constant (the letters a subset or breakpoint construction must tell
apart).

Both automata read the letters ``2^ap``; the product's ``ap`` is the sorted union of the
operands' propositions, and each guard is re-indexed to it (a proposition an operand does
not mention is unconstrained by that operand).
"""

from __future__ import annotations

import time
from typing import Hashable, NamedTuple, Sequence

import numpy as np
from scipy.sparse import csr_matrix

from ltl_envs.errors import ResourceLimitError

from .buchi import Buchi
from .guards import Guard, guard_and, guard_implies
from .scc import adjacency, cyclic_components

__all__ = ["intersect", "is_empty", "letter_classes", "ProductGraph", "product_graph", "has_fair_cycle",
           "alphabet", "joint_alphabet", "project", "guard_holds", "moves", "table_product", "ENUMERATE_AP", "MAX_CLASSES", "MAX_PRODUCT_CELLS",
           "MAX_PRODUCT"]

#: default state budget of :func:`product_graph`
MAX_PRODUCT = 200_000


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


# ---- letter classes -------------------------------------------------------------------------------
def letter_classes(transitions: Sequence[tuple[Hashable, Guard]], cube: tuple[int, int] = (0, 0), *,
                   max_leaves: int | None = None,
                   deadline: float | None = None) -> list[tuple[tuple[int, int], frozenset]]:
    """Split the letters of ``cube`` into cubes on which every transition's guard is constant.

    ``transitions`` lists ``(tag, guard)`` pairs; a tag may repeat (its guards are then joined).
    Returns ``(cube, tags)`` leaves that partition the letters of ``cube``, ``tags`` being the
    tags enabled by every letter of the leaf (and by none of its letters, the others). Tag the
    transitions by what a construction reads: ``(source, target)`` for a breakpoint step, whose
    marks follow individual transitions; the target alone suffices for a subset step.
    Iterative (depth-first over an explicit stack): no recursion on the number of propositions.
    More than ``max_leaves`` leaves raise :class:`ResourceLimitError` (``limit="max_classes"``),
    and so does passing ``deadline`` (:func:`time.monotonic`; ``limit="timeout"``).

    >>> [(c, sorted(tags)) for c, tags in letter_classes([("x", ((1, 0),)), ("y", ((0, 1), (2, 0)))])]
    [((3, 0), ['x', 'y']), ((1, 2), ['x']), ((0, 1), ['y'])]
    """
    by_tag: dict[Hashable, list] = {}
    for tag, g in transitions:
        by_tag.setdefault(tag, []).extend(g)
    out: list[tuple[tuple[int, int], frozenset]] = []
    # a node of the split: its cube, the tags already true on all of it, and the tags still
    # undecided with their cubes not yet false (children re-examine only those)
    stack: list[tuple[int, int, tuple, list]] = [(cube[0], cube[1], (), list(by_tag.items()))]
    while stack:
        pos, neg, enabled, pending = stack.pop()
        on = list(enabled)
        undecided = []
        for tag, g in pending:
            alive = []
            for p, n in g:
                if p & neg or n & pos:
                    continue  # false on the whole cube
                if not ((p & ~pos) | (n & ~neg)):
                    on.append(tag)  # true on the whole cube
                    break
                alive.append((p, n))
            else:
                if alive:
                    undecided.append((tag, alive))
        if undecided:
            p, n = undecided[0][1][0]
            free = (p & ~pos) | (n & ~neg)
            split = free & -free  # its lowest free proposition
            on_t = tuple(on)
            stack.append((pos, neg | split, on_t, undecided))
            stack.append((pos | split, neg, on_t, undecided))
        else:
            out.append(((pos, neg), frozenset(on)))
            if max_leaves is not None and len(out) > max_leaves:
                raise ResourceLimitError(f"the guards split the letters into more than max_classes={max_leaves} "
                                         f"classes", limit="max_classes", value=max_leaves, reached=len(out))
            if deadline is not None and len(out) % 256 == 0 and time.monotonic() > deadline:
                raise ResourceLimitError("splitting the letters into classes ran out of time",
                                         limit="timeout", value=None, reached=len(out))
    return out


# ---- products as graphs, and their fair cycles ----------------------------------------------------
class ProductGraph(NamedTuple):
    """The reachable synchronous product of two automata as a graph.

    Attributes
    ----------
    states : numpy.ndarray
        ``(n, 2)`` int64: node ``i`` is the pair ``(qa, qb)``; ``qb = -1`` is the sink of a
        completed ``b`` (:func:`product_graph`).
    graph : scipy.sparse.csr_matrix
        ``n × n`` boolean adjacency: an edge for every letter both automata can read together.
    """

    states: np.ndarray
    graph: csr_matrix

    def accepting(self, which: int, automaton: Buchi) -> np.ndarray:
        """Boolean mask of the nodes whose component ``which`` (0 or 1) is accepting in ``automaton``."""
        acc = np.zeros(automaton.n_states + 1, dtype=bool)  # index -1: the sink, never accepting
        acc[list(automaton.accepting)] = True
        return acc[self.states[:, which]]


def _cubes_over(buchi: Buchi, index: dict[str, int]) -> list[list[tuple[int, Guard]]]:
    if all(index[p] == i for i, p in enumerate(buchi.ap)):
        return [list(out) for out in buchi.edges]  # already over these positions
    return [[(t, _reindex(g, buchi.ap, index)) for t, g in out] for out in buchi.edges]


def product_graph(a: Buchi, b: Buchi, *, complete_b: bool = False,
                  max_states: int = MAX_PRODUCT) -> ProductGraph:
    """The reachable product of ``a`` and ``b`` over the union of their propositions.

    From ``(qa, qb)`` there is an edge to ``(ta, tb)`` when some letter satisfies the guards of
    ``qa → ta`` and of ``qb → tb``. With ``complete_b``, the letters of an ``a``-edge that ``b``
    cannot read from ``qb`` also lead to ``(ta, -1)``, and the sink ``-1`` reads every letter: the
    words whose ``b``-run dies (for an inclusion test against a deterministic ``b``).

    Raises
    ------
    ResourceLimitError
        When the product has more than ``max_states`` nodes (``limit="max_states"``).

    >>> from ltl_envs.logic.translate import translate
    >>> p = product_graph(translate("G F a"), translate("F G !a"))
    >>> has_fair_cycle(p.graph, [p.accepting(0, translate("G F a")), p.accepting(1, translate("F G !a"))])
    False
    """
    names = sorted(set(a.ap) | set(b.ap))
    index = {p: i for i, p in enumerate(names)}
    ea, eb = _cubes_over(a, index), _cubes_over(b, index)
    dtype = np.int64 if len(names) < 63 else object  # cube masks as machine words when they fit

    def flat(edges):  # every state's cubes as arrays (target, pos, neg), one row per cube
        out = []
        for row in edges:
            cubes = [(t, p, n) for t, g in row for p, n in g]
            out.append((np.array([c[0] for c in cubes], dtype=np.int64),
                        np.array([c[1] for c in cubes], dtype=dtype).reshape(-1, 1),
                        np.array([c[2] for c in cubes], dtype=dtype).reshape(-1, 1)))
        return out

    flat_a, flat_b = flat(ea), flat(eb)
    b_all = [tuple(c for _, g in out for c in g) for out in eb]
    width = b.n_states + 1  # pair (ta, tb) encoded as ta * width + tb + 1; tb = -1 is the sink
    ids: dict[int, int] = {}
    nodes: list[tuple[int, int]] = []
    for qa in sorted(a.initial):
        for qb in sorted(b.initial):
            ids[qa * width + qb + 1] = len(nodes)
            nodes.append((qa, qb))
    succ: list[list[int]] = []
    k = 0
    while k < len(nodes):
        qa, qb = nodes[k]
        k += 1
        ta, pa, na = flat_a[qa]
        if qb == -1:
            keys = ta * width
        else:
            tb, pb, nb = flat_b[qb]
            # compatible cube pairs: no proposition required by one and forbidden by the other
            i, j = np.nonzero(((pa & nb.T) | (na & pb.T)) == 0)
            keys = ta[i] * width + tb[j] + 1
            if complete_b:
                dies = [t for t, g in ea[qa] if not all(guard_implies((c,), b_all[qb]) for c in g)]
                keys = np.concatenate([keys, np.array(dies, dtype=np.int64) * width])
        row = []
        for key in np.unique(keys).tolist():
            j = ids.get(key)
            if j is None:
                if len(nodes) >= max_states:
                    raise ResourceLimitError(
                        f"the product of a {a.n_states}-state and a {b.n_states}-state automaton "
                        f"exceeds max_states={max_states} nodes; raise max_states to build it",
                        limit="max_states", value=max_states, reached=len(nodes) + 1)
                j = ids[key] = len(nodes)
                nodes.append(divmod(key, width))
                nodes[-1] = (nodes[-1][0], nodes[-1][1] - 1)
            row.append(j)
        succ.append(row)
    states = np.array(nodes, dtype=np.int64).reshape(-1, 2)
    return ProductGraph(states, adjacency(succ))


def has_fair_cycle(graph: csr_matrix | Sequence[Sequence[int]], inf: Sequence[np.ndarray], *,
                   avoid: np.ndarray | None = None) -> bool:
    """Whether ``graph`` has a cycle through a node of every mask in ``inf`` that avoids ``avoid``.

    With every node reachable (a reachable product), this is the non-emptiness of the generalised
    Büchi condition ``∧ Inf(inf[i])`` together with the co-Büchi condition ``Fin(avoid)``: a cycle
    inside one SCC of the graph without the ``avoid`` nodes, that SCC meeting every ``inf`` mask
    (thesis Alg. 15 for one set). No ``inf`` masks: any cycle.

    >>> import numpy as np
    >>> g = [[1], [0, 2], [2]]
    >>> has_fair_cycle(g, [np.array([True, False, False])]), has_fair_cycle(g, [np.array([False, False, True])])
    (True, True)
    >>> has_fair_cycle(g, [np.array([True, False, False])], avoid=np.array([False, True, False]))
    False
    """
    if not isinstance(graph, csr_matrix):
        graph = adjacency(graph)
    n = graph.shape[0]
    masks = [np.asarray(m, dtype=bool) for m in inf]
    if avoid is not None:
        keep = ~np.asarray(avoid, dtype=bool)
        graph = graph[keep][:, keep]
        masks = [m[keep] for m in masks]
        n = graph.shape[0]
    if n == 0:
        return False
    labels, cyclic = cyclic_components(graph)
    fair = cyclic.copy()
    for m in masks:
        hit = np.zeros(len(cyclic), dtype=bool)
        hit[labels[m]] = True
        fair &= hit
    return bool(fair.any())


# ---- tabulated letters: automata over letter classes as integer arrays -----------------------------
#: bound on the pairs (|D| · |Q|) :func:`table_product` numbers densely (int32: 128 MB)
MAX_PRODUCT_CELLS = 1 << 25
#: up to this many propositions :func:`alphabet` enumerates the letters outright
ENUMERATE_AP = 12


#: default bound on the letter classes of :func:`alphabet`
MAX_CLASSES = 1 << 16


def alphabet(guards: Sequence[Guard], n_ap: int, *, max_classes: int = MAX_CLASSES,
             deadline: float | None = None) -> tuple[np.ndarray, list | None]:
    """Representative letters of the classes on which every guard of ``guards`` is constant.

    Returns ``(letters, cubes)``: with at most :data:`ENUMERATE_AP` propositions every letter is
    its own class (``letters = arange(2^n_ap)``, ``cubes = None``); otherwise the classes are the
    cubes of :func:`letter_classes` over the guards (symbolic, never 2^n_ap letters) and
    ``letters[i]`` is the smallest letter of ``cubes[i]``. Masks are int64 (``object`` from 63
    propositions on). More than ``max_classes`` classes, or the ``deadline`` passing, raise
    :class:`ResourceLimitError` (``limit="max_classes"`` / ``"timeout"``).

    >>> letters, cubes = alphabet([((1, 0),), ((0, 1),)], 20)
    >>> letters.tolist(), cubes
    ([1, 0], [(1, 0), (0, 1)])
    """
    if n_ap <= ENUMERATE_AP:
        return np.arange(1 << n_ap, dtype=np.int64), None
    leaves = letter_classes(list(enumerate(guards)), max_leaves=max_classes, deadline=deadline)
    cubes = [c for c, _ in leaves]
    dtype = np.int64 if n_ap < 63 else object
    return np.array([p for p, _ in cubes], dtype=dtype), cubes


def project(letters: np.ndarray, ap: Sequence[str], onto: Sequence[str]) -> np.ndarray:
    """``letters`` over ``ap`` re-expressed as masks over ``onto`` (a subset of ``ap``)."""
    if tuple(ap) == tuple(onto):
        return letters
    pos = {p: i for i, p in enumerate(ap)}
    out = np.zeros(len(letters), dtype=letters.dtype)
    for k, p in enumerate(onto):
        out |= ((letters >> pos[p]) & 1) << k
    return out


def guard_holds(guard: Guard, letters: np.ndarray) -> np.ndarray:
    """Boolean mask: which of ``letters`` satisfy ``guard`` (a DNF of ``(pos, neg)`` cubes)."""
    out = np.zeros(len(letters), dtype=bool)
    for p, n in guard:
        out |= ((letters & p) == p) & ((letters & n) == 0)
    return out


def moves(buchi: Buchi, letters: np.ndarray) -> list[list[tuple[int, np.ndarray]]]:
    """Per state ``q``: ``(target, indices of the letters enabling q -> target)`` (letters over ``buchi.ap``)."""
    out = []
    for row in buchi.edges:
        out.append([(t, idx) for t, g in row if len(idx := np.flatnonzero(guard_holds(g, letters)))])
    return out


def table_product(delta: np.ndarray, nba_moves: list[list[tuple[int, np.ndarray]]], initial: Sequence[int],
                  d0: int = 0, *, max_states: int = MAX_PRODUCT, deadline: float | None = None,
                  on_limit=None) -> ProductGraph:
    """The reachable product of a complete deterministic automaton and an NBA, both tabulated.

    ``delta[d, i]`` is the deterministic successor of ``d`` on letter class ``i``;
    ``nba_moves`` is :func:`moves` of the NBA over the same classes. Node ``(d, q)`` has an edge
    to ``(delta[d, i], t)`` for every class ``i`` enabling ``q -> t``; the start nodes are
    ``(d0, q)`` for ``q`` in ``initial``. ``states[:, 0]`` is ``d``, ``states[:, 1]`` is ``q``.
    Breadth first, one numpy pass per (level, NBA transition).

    Raises
    ------
    ResourceLimitError
        More than ``max_states`` nodes (``limit="max_states"``), ``deadline``
        (:func:`time.monotonic`) passed (``limit="timeout"``), or more than
        :data:`MAX_PRODUCT_CELLS` pairs to number (``limit="max_table"``);
        ``on_limit(limit, reached)`` may build the error instead.
    """
    import time

    n_d = delta.shape[0]
    n_q = len(nba_moves)

    def limit(name, value, reached):
        if on_limit is not None:
            return on_limit(name, reached)
        return ResourceLimitError(f"the product of a {n_d}-state deterministic automaton and a "
                                  f"{n_q}-state automaton exceeds {name}={value}; raise {name} to build it",
                                  limit=name, value=value, reached=reached)

    if n_d * n_q > MAX_PRODUCT_CELLS:
        raise limit("max_table", MAX_PRODUCT_CELLS, n_d * n_q)
    ids = np.full(n_d * n_q, -1, dtype=np.int32)  # dense node numbering of the pairs
    start = np.array(sorted(set(initial)), dtype=np.int64) + d0 * n_q
    ids[start] = np.arange(len(start))
    if len(start) > max_states:
        raise limit("max_states", max_states, len(start))
    keys = [start]
    n_nodes = len(start)
    frontier = start
    src_parts: list[np.ndarray] = []
    dst_parts: list[np.ndarray] = []
    chunk = max(1, (1 << 22) // max(1, delta.shape[1], n_d))
    while len(frontier):
        fd, fq = np.divmod(frontier, n_q)
        fid = ids[frontier]
        level_src, level_dst = [], []
        for q in np.unique(fq).tolist():
            sel = fq == q
            ds, srcs = fd[sel], fid[sel]
            for t, idx in nba_moves[q]:
                for c in range(0, len(ds), chunk):
                    if deadline is not None and time.monotonic() > deadline:
                        raise limit("timeout", None, n_nodes)
                    nxt = delta[ds[c:c + chunk]][:, idx]
                    hit = np.zeros((nxt.shape[0], n_d), dtype=bool)  # distinct successors per row
                    hit[np.arange(nxt.shape[0])[:, None], nxt] = True
                    row, succ_d = np.nonzero(hit)
                    level_src.append(srcs[row + c])
                    level_dst.append(succ_d.astype(np.int64) * n_q + t)
        if not level_src:
            break
        src = np.concatenate(level_src)
        dst = np.concatenate(level_dst)
        fresh = np.unique(dst[ids[dst] < 0])
        if n_nodes + len(fresh) > max_states:
            raise limit("max_states", max_states, n_nodes + len(fresh))
        ids[fresh] = np.arange(n_nodes, n_nodes + len(fresh))
        n_nodes += len(fresh)
        keys.append(fresh)
        src_parts.append(src)
        dst_parts.append(ids[dst])
        frontier = fresh
    key = np.concatenate(keys)
    states = np.stack(np.divmod(key, n_q), axis=1).astype(np.int64)
    src = np.concatenate(src_parts) if src_parts else np.zeros(0, dtype=np.int64)
    dst = np.concatenate(dst_parts) if dst_parts else np.zeros(0, dtype=np.int64)
    graph = csr_matrix((np.ones(len(src), dtype=bool), (src, dst)), shape=(n_nodes, n_nodes))
    return ProductGraph(states, graph)


def joint_alphabet(*automata: Buchi, max_classes: int = MAX_CLASSES,
                   deadline: float | None = None) -> tuple[tuple[str, ...], np.ndarray, list | None]:
    """:func:`alphabet` of the guards of several automata over the sorted union of their
    propositions: ``(ap, letters, cubes)``; every guard of every automaton is constant on a class."""
    ap = tuple(sorted(set().union(*(a.ap for a in automata))))
    if len(ap) <= ENUMERATE_AP:
        return (ap,) + alphabet((), len(ap))
    index = {p: i for i, p in enumerate(ap)}
    guards = [_reindex(g, a.ap, index) for a in automata for out in a.edges for _, g in out]
    return (ap,) + alphabet(guards, len(ap), max_classes=max_classes, deadline=deadline)
