"""The product automaton of an FTS and a Büchi automaton (thesis Def. 2.9, Alg. 1 and Alg. 4).

Product states are integers ``fts_index * n_q + q``. The edge ``<π_i,q> -> <π_j,q'>`` exists
for every FTS edge ``π_i -> π_j`` and automaton edge ``e = q -> q'`` usable from ``π_i`` — the
automaton reads the label of the state being left (Def. 2.9) — with weight
``W(π_i,π_j) + α·dist[e, i]``: ``dist`` is 0 where the guard holds and ``inf`` where it does
not in the exact product, and Dist(L(π_i), χ) (eq. 3.3) in the relaxed product (Def. 3.1,
eq. 3.4). One generic kernel, :func:`product_from_distances`, builds all of them as CSR arrays
with numpy, vectorised over FTS edges × automaton edges (no Python loop per product state):

- ``method="full"`` (Alg. 1) builds every product state;
- ``method="on-the-fly"`` (Alg. 4) expands states breadth-first from the initial states, so
  only reachable states get rows (the others keep empty rows; ids stay ``i * n_q + q``).

Distances are kept per *label class* (FTS states with equal distance columns) so the
``(n_edges, n_fts)`` table is never materialised by :func:`build_product`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Sequence

import networkx as nx
import numpy as np

from ltl_envs.errors import ParameterError
from ltl_envs.logic.buchi import Buchi

from .fts import CompiledFTS, compile_fts, label_masks

__all__ = ["Product", "product_from_distances", "guard_distances", "guard_table", "flat_edges", "edge_dists",
           "concat_ranges", "build_product"]

_CHUNK_EDGES = 1 << 19  # product edges generated per numpy chunk: bounds the temporaries (~40 MB)
_CHUNK_STATES = 1 << 17
_GENERIC_FILL = False  # tests set it to compare the node-major full build with the generic one


@dataclass(eq=False)
class Product:
    """A product automaton as CSR arrays (thesis Def. 2.9 / Def. 3.1).

    Attributes
    ----------
    n_fts, n_q : int
        Sizes of the factors; product state ``s = i * n_q + q``.
    indptr : numpy.ndarray of int64, shape (n_fts * n_q + 1,)
    indices : numpy.ndarray of int32 (int64 beyond 2**31 states)
    weights : numpy.ndarray of float64
        ``W(π_i,π_j) + α·dist`` per product edge.
    dist_part : numpy.ndarray of float64
        The Dist summand per product edge (a read-only zero view for the exact product).
    initial : numpy.ndarray of int64
        Initial product states ``<π0, q0>``.
    accepting : numpy.ndarray of bool, shape (n_fts * n_q,)
    stats : dict
        ``states`` (built), ``edges``, ``seconds``, ``method``, ``alpha``, ...
    cfts : CompiledFTS or None
        The FTS factor, to map states back to nodes.
    """

    n_fts: int
    n_q: int
    indptr: np.ndarray
    indices: np.ndarray
    weights: np.ndarray
    dist_part: np.ndarray
    initial: np.ndarray
    accepting: np.ndarray
    stats: dict = field(default_factory=dict)
    cfts: CompiledFTS | None = None
    _csr: Any = field(default=None, repr=False)

    @property
    def n_states(self) -> int:
        """``n_fts * n_q`` (the id space; unreachable states may have empty rows)."""
        return self.n_fts * self.n_q

    @property
    def n_edges(self) -> int:
        return int(self.indices.shape[0])

    def split(self, s: int) -> tuple[int, int]:
        """``(fts_index, q)`` of product state ``s``."""
        return divmod(int(s), self.n_q)

    def state(self, s: int) -> tuple[Any, int]:
        """``(fts node, q)`` of product state ``s``."""
        i, q = divmod(int(s), self.n_q)
        return (self.cfts.nodes[i] if self.cfts is not None else i), q

    def csr(self):
        """The product as a ``scipy.sparse.csr_matrix`` sharing these arrays (cached).

        Explicit zero weights are kept as edges (scipy.sparse.csgraph treats stored zeros of a
        sparse matrix as zero-cost edges; nothing here calls ``eliminate_zeros``).
        """
        if self._csr is None:
            import scipy.sparse as sp

            n = self.n_states
            ip = self.indptr
            if self.indices.dtype == np.int32 and ip[-1] < 2**31 - 1:
                ip = ip.astype(np.int32)
            m = sp.csr_matrix((n, n), dtype=np.float64)
            m.data, m.indices, m.indptr = self.weights, self.indices, ip  # no copy, no validation pass
            self._csr = m
        return self._csr

    def __repr__(self) -> str:
        return (f"Product(states={self.stats.get('states', self.n_states)}, edges={self.n_edges}, "
                f"n_fts={self.n_fts}, n_q={self.n_q})")


# ---- distances ----------------------------------------------------------------------------------
def _popcount(x: np.ndarray) -> np.ndarray:
    x = x.astype(np.uint64)
    if hasattr(np, "bitwise_count"):
        return np.bitwise_count(x).astype(np.int64)
    out = np.zeros(x.shape, dtype=np.int64)  # pragma: no cover - numpy < 2
    while np.any(x):
        out += (x & np.uint64(1)).astype(np.int64)
        x >>= np.uint64(1)
    return out


def flat_edges(b: Buchi) -> list[tuple[int, int]]:
    """The edges ``(q, q')`` of ``b`` in the order of ``Buchi.edges`` (source by source, target by
    target): the edge order of :func:`guard_table`, :func:`edge_dists` and the intersections."""
    return [(q, t) for q, out in enumerate(b.edges) for t, _ in out]


def guard_table(buchi: Buchi, masks: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``q_src, q_dst, table, node_class``: Dist (eq. 3.3) per automaton edge and *distinct* label.

    ``table[e, c]`` is the Dist of edge ``e`` (:func:`flat_edges` order) from the ``c``-th distinct
    mask, and ``node_class[i]`` the class of ``masks[i]``: the lazy form the kernel takes.
    """
    masks = np.asarray(masks, dtype=np.int64)
    uniq, node_class = np.unique(masks, return_inverse=True)
    ca = buchi.cube_arrays
    pairs = flat_edges(buchi)
    q_src = np.asarray([p[0] for p in pairs], dtype=np.int64)
    q_dst = np.asarray([p[1] for p in pairs], dtype=np.int64)
    table = np.full((len(pairs), uniq.shape[0]), np.inf)
    if len(pairs) and ca["src"].size:
        edge_of = {p: k for k, p in enumerate(pairs)}
        cube_edge = np.asarray([edge_of[(s, t)] for s, t in zip(ca["src"].tolist(), ca["dst"].tolist())],
                               dtype=np.int64)
        lab = uniq[None, :]
        d = _popcount((ca["pos"][:, None] & ~lab) | (ca["neg"][:, None] & lab)).astype(np.float64)
        np.minimum.at(table, cube_edge, d)
    return q_src, q_dst, table, node_class.reshape(-1).astype(np.int64)


def guard_distances(buchi: Buchi, masks: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Dist(L(π_i), χ(e)) (thesis eq. 3.3) for every automaton edge ``e`` and FTS state ``i``.

    Parameters
    ----------
    buchi : Buchi
    masks : numpy.ndarray of int64, shape (n_fts,)
        Label bitmasks over ``buchi.ap`` (:func:`planners.fts.label_masks`).

    Returns
    -------
    q_src, q_dst : numpy.ndarray of int64, shape (n_edges,)
        One row per automaton edge ``q_src[e] -> q_dst[e]`` (unique pairs, sorted).
    dist : numpy.ndarray of float64, shape (n_edges, n_fts)
        Minimum over the cubes of the edge's guard of ``popcount((pos & ~l) | (neg & l))``;
        0 exactly where the guard holds. Computed once per distinct label.
    """
    q_src, q_dst, table, node_class = guard_table(buchi, masks)
    return q_src, q_dst, table[:, node_class]


def edge_dists(b: Buchi, letters: np.ndarray) -> np.ndarray:
    """Dist(l, χ(e)) (eq. 3.3) for every edge ``e`` of ``b`` (:func:`flat_edges` order) and letter
    ``l`` of ``letters`` (bitmasks over ``b.ap``): ``(n_edges, n_letters)``, ``inf`` where no cube
    of the guard can be met. The distance the relaxed, safety-ensured, team and online products
    weigh their edges by (Def. 3.1, 3.4, 4.5).
    """
    letters = np.asarray(letters, dtype=np.int64).reshape(-1)
    flat = {e: k for k, e in enumerate(flat_edges(b))}
    out = np.full((len(flat), letters.shape[0]), np.inf)
    if not flat or not letters.shape[0]:
        return out
    q_src, q_dst, dist = guard_distances(b, letters)
    rows = np.asarray([flat[e] for e in zip(np.asarray(q_src).tolist(), np.asarray(q_dst).tolist())],
                      dtype=np.int64)
    np.minimum.at(out, rows, np.asarray(dist, dtype=np.float64).reshape(rows.shape[0], -1))
    return out


def _class_form(dist: Any, n_e: int, n_fts: int) -> tuple[np.ndarray, np.ndarray]:
    """Normalise ``dist`` to ``(table (n_e, n_classes), node_class (n_fts,))``."""
    if isinstance(dist, tuple) and len(dist) == 2:
        table = np.asarray(dist[0], dtype=np.float64)
        node_class = np.asarray(dist[1], dtype=np.int64).reshape(-1)
        if table.ndim != 2 or table.shape[0] != n_e or node_class.shape[0] != n_fts:
            raise ParameterError(f"dist as (table, node_class) needs shapes ({n_e}, k) and ({n_fts},), got "
                             f"{table.shape} and {node_class.shape}")
        return table, node_class
    if callable(dist):
        dist = dist()
    d = np.asarray(dist, dtype=np.float64)
    if d.shape != (n_e, n_fts):
        raise ParameterError(f"dist must have shape (n_edges, n_fts) = ({n_e}, {n_fts}), got {d.shape}")
    if n_e == 0 or n_fts == 0:
        return d.reshape(n_e, min(n_fts, 1)), np.zeros(n_fts, dtype=np.int64)
    uniq, inv = np.unique(d.T, axis=0, return_inverse=True)
    return np.ascontiguousarray(uniq.T), inv.reshape(-1).astype(np.int64)


# ---- the kernel ---------------------------------------------------------------------------------
def concat_ranges(starts: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Concatenation of ``arange(s, s + c)`` for each pair (vectorised): the CSR positions of rows.

    >>> concat_ranges(np.array([0, 5]), np.array([2, 3])).tolist()
    [0, 1, 5, 6, 7]
    """
    total = int(counts.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64)
    ends = np.cumsum(counts)
    offs = np.repeat(starts - (ends - counts), counts)
    return offs + np.arange(total, dtype=np.int64)


class _Expander:
    """Generates the out-edges of sets of product states with numpy."""

    def __init__(self, cfts: CompiledFTS, n_q: int, q_src: np.ndarray, q_dst: np.ndarray,
                 table: np.ndarray, node_class: np.ndarray, alpha: float, reads_source: bool) -> None:
        self.n_q = n_q
        self.f_indptr = np.asarray(cfts.indptr, dtype=np.int64)
        self.f_indices = np.asarray(cfts.indices, dtype=np.int64)
        self.f_weights = np.asarray(cfts.weights, dtype=np.float64)
        self.f_deg = np.diff(self.f_indptr)
        self.q_dst = q_dst
        self.table = table
        self.node_class = node_class
        self.alpha = float(alpha)
        self.reads_source = reads_source
        n_c = table.shape[1]
        e_idx, c_idx = np.nonzero(np.isfinite(table))
        keys = c_idx * n_q + q_src[e_idx]
        order = np.argsort(keys, kind="stable")
        self.enab_e = e_idx[order].astype(np.int64)
        self.enab_ptr = np.zeros(n_c * n_q + 1, dtype=np.int64)
        np.cumsum(np.bincount(keys, minlength=n_c * n_q), out=self.enab_ptr[1:])
        self.n_enab = np.diff(self.enab_ptr)
        fin = table[np.isfinite(table)]
        self.has_dist = bool(np.any(fin != 0))

    def _pairs(self, states: np.ndarray):
        """(local state, FTS edge, read node, key, n enabled) for every FTS edge of each state."""
        i = states // self.n_q
        q = states - i * self.n_q
        nf = self.f_deg[i]
        loc = np.repeat(np.arange(states.shape[0], dtype=np.int64), nf)
        k = concat_ranges(self.f_indptr[i], nf)
        read = i[loc] if self.reads_source else self.f_indices[k]
        key = self.node_class[read] * self.n_q + q[loc]
        return loc, k, read, key, self.n_enab[key]

    def out_degree(self, states: np.ndarray) -> np.ndarray:
        if self.reads_source:  # the enabled automaton edges depend on the state only
            i = states // self.n_q
            return self.f_deg[i] * self.n_enab[self.node_class[i] * self.n_q + (states - i * self.n_q)]
        loc, _, _, _, cnt = self._pairs(states)
        return np.bincount(loc, weights=cnt, minlength=states.shape[0]).astype(np.int64)

    def edges(self, states: np.ndarray, want_weights: bool = True):
        """``dst`` (and ``weights``, ``dist``) of the out-edges of ``states``, grouped by state."""
        _, k, read, key, cnt = self._pairs(states)
        e = self.enab_e[concat_ranges(self.enab_ptr[key], cnt)]
        k2 = np.repeat(k, cnt)
        dst = self.f_indices[k2] * self.n_q + self.q_dst[e]
        if not want_weights:
            return dst, None, None
        w = self.f_weights[k2]
        d = None
        if self.has_dist:
            d = self.table[e, self.node_class[np.repeat(read, cnt)]]
            if self.alpha:
                w = w + self.alpha * d
        return dst, w, d


def _edge_arrays(indptr: np.ndarray, n_total: int, has_dist: bool):
    """After the degrees are in ``indptr``: prefix-sum it in place and allocate the edge arrays
    (``n_e``, ``indices`` int32 where the state count allows, ``weights``, ``dist`` or None)."""
    np.cumsum(indptr, out=indptr)
    n_e = int(indptr[-1])
    itype = np.int32 if n_total < 2**31 - 1 else np.int64
    dist = np.empty(n_e, dtype=np.float64) if has_dist else None
    return n_e, np.empty(n_e, dtype=itype), np.empty(n_e, dtype=np.float64), dist


def _fill(exp: _Expander, states: np.ndarray | None, n_total: int):
    """CSR rows for ``states`` (sorted; None = all ``n_total``) over the id space ``0 .. n_total-1``; other rows empty.

    Lean in memory: the degrees are written straight into ``indptr`` (summed in place), the rows are
    generated in chunks of about ``_CHUNK_EDGES`` edges, and no array of all states is made for
    ``states=None``; beyond the output only O(chunk) temporaries live.
    """
    n_states = n_total if states is None else int(states.shape[0])
    take = (lambda a, b: np.arange(a, b, dtype=np.int64)) if states is None else (lambda a, b: states[a:b])
    indptr = np.zeros(n_total + 1, dtype=np.int64)
    for a in range(0, n_states, _CHUNK_STATES):
        st = take(a, min(a + _CHUNK_STATES, n_states))
        indptr[st + 1] = exp.out_degree(st)
    n_e, indices, weights, dist = _edge_arrays(indptr, n_total, exp.has_dist)
    # chunk boundaries by cumulative edge count, so every chunk's temporaries stay bounded
    a = 0
    while a < n_states:
        first = a if states is None else int(states[a])
        base = int(indptr[first])
        row_end = int(np.searchsorted(indptr, base + _CHUNK_EDGES, side="right")) - 1  # rows wholly inside
        b = row_end if states is None else int(np.searchsorted(states, row_end, side="left"))
        b = min(max(b, a + 1), n_states, a + _CHUNK_STATES)
        st = take(a, b)
        lo, hi = base, int(indptr[int(st[-1]) + 1])
        dst, w, d = exp.edges(st)
        indices[lo:hi] = dst
        weights[lo:hi] = w
        if dist is not None:
            dist[lo:hi] = d
        a = b
    if dist is None:
        dist = np.broadcast_to(np.float64(0.0), (n_e,))
    return indptr, indices, weights, dist


def _fill_full(exp: _Expander, n_fts: int):
    """:func:`_fill` for ``method="full"`` when the automaton reads the state being left (Def. 2.9).

    Node-major: the rows of all ``q`` of FTS node ``i`` form one block whose layout depends only on
    ``i``'s label class ``c`` and out-degree ``d``; one pattern ``(FTS edge offset, automaton edge)``
    per ``(c, d)`` is laid over every node of that group at once (2-D numpy, no per-edge repeats),
    and a run of consecutive nodes of one group is written as one slab. The same arrays as
    :func:`_fill`, in about half the array passes.
    """
    n_q = exp.n_q
    n_c = exp.table.shape[1]
    cnt_cq = exp.n_enab.reshape(n_c, n_q)
    f_deg, f_ptr = exp.f_deg, exp.f_indptr
    n_total = n_fts * n_q
    indptr = np.zeros(n_total + 1, dtype=np.int64)
    step = max(1, _CHUNK_STATES // max(n_q, 1))
    for a in range(0, n_fts, step):
        b = min(n_fts, a + step)
        indptr[1 + a * n_q:1 + b * n_q] = (f_deg[a:b, None] * cnt_cq[exp.node_class[a:b]]).reshape(-1)
    n_e, indices, weights, dist = _edge_arrays(indptr, n_total, exp.has_dist)
    d_max = int(f_deg.max()) if n_fts else 0
    group = exp.node_class * (d_max + 1) + f_deg  # nodes with one block layout
    patterns: dict[int, tuple] = {}

    def pattern(g: int):
        out = patterns.get(g)
        if out is None:
            c, d = divmod(g, d_max + 1)
            fe, ee = [], []
            for q in range(n_q):
                es = exp.enab_e[exp.enab_ptr[c * n_q + q]:exp.enab_ptr[c * n_q + q + 1]]
                fe.append(np.repeat(np.arange(d, dtype=np.int64), es.shape[0]))
                ee.append(np.tile(es, d))
            fe = np.concatenate(fe) if fe else np.zeros(0, dtype=np.int64)
            ee = np.concatenate(ee) if ee else np.zeros(0, dtype=np.int64)
            dd = exp.table[ee, c] if exp.has_dist else None
            out = patterns[g] = (fe, exp.q_dst[ee], dd)
        return out

    block = np.diff(indptr[::n_q]) if n_q else np.zeros(n_fts, dtype=np.int64)  # edges per node block
    cum = np.cumsum(block)
    a = 0
    while a < n_fts:
        base = int(cum[a - 1]) if a else 0
        b = int(np.searchsorted(cum, base + 4 * _CHUNK_EDGES, side="right"))
        b = min(max(b, a + 1), n_fts)
        gk = group[a:b]
        cuts = np.flatnonzero(gk[1:] != gk[:-1]) + 1
        runs = np.split(np.arange(a, b), cuts) if cuts.shape[0] * 16 < b - a else None
        if runs is None:  # many short runs: one scatter per group instead
            for g in np.unique(gk).tolist():
                nodes = a + np.flatnonzero(gk == g)
                _lay(exp, pattern(g), nodes, indptr, n_q, indices, weights, dist, slab=False)
        else:
            for nodes in runs:
                _lay(exp, pattern(int(group[nodes[0]])), nodes, indptr, n_q, indices, weights, dist, slab=True)
        a = b
    del block, cum, group
    if dist is None:
        dist = np.broadcast_to(np.float64(0.0), (n_e,))
    return indptr, indices, weights, dist


def _lay(exp: _Expander, pat: tuple, nodes: np.ndarray, indptr: np.ndarray, n_q: int, indices: np.ndarray,
         weights: np.ndarray, dist: np.ndarray | None, *, slab: bool) -> None:
    """Write the node blocks of ``nodes`` (one layout ``pat``); ``slab``: they are consecutive."""
    fe, qd, dd = pat
    if fe.shape[0] == 0:
        return
    k2d = exp.f_indptr[nodes][:, None] + fe[None, :]
    dst = exp.f_indices[k2d] * n_q + qd[None, :]
    w = exp.f_weights[k2d]
    if dd is not None and exp.alpha:
        w = w + exp.alpha * dd[None, :]
    if slab:
        lo = int(indptr[int(nodes[0]) * n_q])
        hi = lo + dst.size
        indices[lo:hi] = dst.reshape(-1)
        weights[lo:hi] = w.reshape(-1)
        if dist is not None:
            dist[lo:hi] = np.broadcast_to(dd[None, :], dst.shape).reshape(-1)
    else:
        pos = indptr[nodes * n_q][:, None] + np.arange(fe.shape[0], dtype=np.int64)[None, :]
        indices[pos] = dst
        weights[pos] = w
        if dist is not None:
            dist[pos] = dd[None, :]


def _reachable(exp: _Expander, initial: np.ndarray, n_total: int) -> tuple[np.ndarray, int]:
    """States reachable from ``initial``, breadth-first with whole frontiers at once (Alg. 4)."""
    seen = np.zeros(n_total, dtype=bool)
    frontier = np.unique(initial)
    seen[frontier] = True
    layers = 0
    while frontier.shape[0]:
        layers += 1
        nxt = []
        for a in range(0, frontier.shape[0], _CHUNK_STATES):
            dst, _, _ = exp.edges(frontier[a:a + _CHUNK_STATES], want_weights=False)
            dst = dst[~seen[dst]]
            if dst.shape[0]:
                dst = np.unique(dst)
                seen[dst] = True
                nxt.append(dst)
        frontier = np.concatenate(nxt) if nxt else np.zeros(0, dtype=np.int64)
    return np.flatnonzero(seen), layers


def product_from_distances(cfts: CompiledFTS, n_q: int, q_initial: Sequence[int], q_accepting: Sequence[int],
                           q_src: Sequence[int], q_dst: Sequence[int], dist: Any, *, alpha: float = 0.0,
                           buchi_initial_reads_label: bool = True, method: str = "full") -> Product:
    """The generic product kernel: automaton edges usable where their distance is finite.

    Parameters
    ----------
    cfts : CompiledFTS
    n_q : int
        Number of automaton states.
    q_initial, q_accepting : sequence of int
        Initial and accepting automaton states.
    q_src, q_dst : sequence of int, shape (n_edges,)
        Automaton edge ``e`` is ``q_src[e] -> q_dst[e]``. Repeated pairs are merged (minimum
        distance per FTS state).
    dist : array (n_edges, n_fts) or (table, node_class) or callable returning the array
        ``dist[e, i] < inf`` iff edge ``e`` is usable from FTS state ``i``; the product edge then
        costs ``W(i, j) + alpha * dist[e, i]``. The lazy form ``(table, node_class)`` stores
        ``table[:, c]`` once per class ``c = node_class[i]`` (states with equal columns, e.g. equal
        labels): memory ``n_edges * n_classes`` instead of ``n_edges * n_fts``.
    alpha : float
        Weight of the distance (eq. 3.4); ``0`` for the exact product.
    buchi_initial_reads_label : bool
        True (Def. 2.9): initial states are ``<π0, q0>`` and each edge reads the label of the
        state being left. False: the automaton reads the label of the state being *entered*
        (the P_MAS_TG convention): initial states are ``<π0, q>`` for ``q`` reached from ``q0``
        on ``L(π0)`` and edge ``<i,q> -> <j,q'>`` is usable iff ``dist[e, j] < inf``, costing
        ``W + alpha * dist[e, j]`` (the distance of the very first letter is not charged).
    method : {"full", "on-the-fly"}
        ``"full"`` (Alg. 1) builds every state; ``"on-the-fly"`` (Alg. 4) only reachable ones.

    Returns
    -------
    Product
    """
    t0 = time.perf_counter()
    if method not in ("full", "on-the-fly"):
        raise ParameterError(f"method must be 'full' or 'on-the-fly', got {method!r}")
    n_fts = cfts.n_nodes
    n_q = int(n_q)
    q_src = np.asarray(q_src, dtype=np.int64).reshape(-1)
    q_dst = np.asarray(q_dst, dtype=np.int64).reshape(-1)
    if q_src.shape != q_dst.shape:
        raise ParameterError(f"q_src and q_dst differ in length: {q_src.shape[0]} vs {q_dst.shape[0]}")
    for name, arr in (("q_src", q_src), ("q_dst", q_dst), ("q_initial", np.asarray(list(q_initial), dtype=np.int64)),
                      ("q_accepting", np.asarray(list(q_accepting), dtype=np.int64))):
        if arr.size and (arr.min() < 0 or arr.max() >= n_q):
            raise ParameterError(f"{name} holds states outside 0..{n_q - 1}: {sorted(set(arr.tolist()))[:5]}")
    table, node_class = _class_form(dist, q_src.shape[0], n_fts)
    if np.any(table < 0) or np.any(np.isnan(table)):
        raise ParameterError("dist must be >= 0 (inf = edge unusable); got negative or NaN entries")
    alpha = float(alpha)
    if not alpha >= 0:
        raise ParameterError(f"alpha must be >= 0, got {alpha}")
    # merge repeated automaton edges: one product edge per (FTS edge, q, q')
    key = q_src * n_q + q_dst
    ukey, inv = np.unique(key, return_inverse=True)
    if ukey.shape[0] != key.shape[0]:
        merged = np.full((ukey.shape[0], table.shape[1]), np.inf)
        np.minimum.at(merged, inv.reshape(-1), table)
        table, q_src, q_dst = merged, ukey // n_q, ukey % n_q
    exp = _Expander(cfts, n_q, q_src, q_dst, table, node_class, alpha, buchi_initial_reads_label)

    q_init = np.asarray(sorted(set(int(q) for q in q_initial)), dtype=np.int64)
    pi0 = np.asarray(cfts.initial, dtype=np.int64)
    if buchi_initial_reads_label:
        initial = (pi0[:, None] * n_q + q_init[None, :]).reshape(-1)
    else:
        out = []
        for p in pi0.tolist():
            c = node_class[p]
            for q in q_init.tolist():
                for e in exp.enab_e[exp.enab_ptr[c * n_q + q]:exp.enab_ptr[c * n_q + q + 1]].tolist():
                    out.append(p * n_q + int(q_dst[e]))
        initial = np.asarray(sorted(set(out)), dtype=np.int64)
    initial = np.unique(initial)
    n_total = n_fts * n_q
    layers = None
    if method == "full":
        states, n_built = None, n_total
    else:
        states, layers = _reachable(exp, initial, n_total)
        n_built = int(states.shape[0])
    if method == "full" and buchi_initial_reads_label and not _GENERIC_FILL:
        indptr, indices, weights, dist_part = _fill_full(exp, n_fts)
    else:
        indptr, indices, weights, dist_part = _fill(exp, states, n_total)
    del states
    acc_q = np.zeros(n_q, dtype=bool)
    acc_q[np.asarray(list(q_accepting), dtype=np.int64)] = True
    accepting = np.tile(acc_q, n_fts)
    stats = {"states": n_built, "edges": int(indices.shape[0]), "n_fts": n_fts, "n_q": n_q,
             "automaton_edges": int(q_src.shape[0]), "method": method, "alpha": alpha,
             "seconds": time.perf_counter() - t0}
    if layers is not None:
        stats["bfs_layers"] = layers
    return Product(n_fts, n_q, indptr, indices, weights, dist_part, initial, accepting, stats, cfts)


def build_product(cfts_or_fts: CompiledFTS | nx.DiGraph, buchi: Buchi, *, alpha: float | None = None,
                  method: str = "full", initial: Any = None) -> Product:
    """The product of an FTS and a Büchi automaton (thesis Def. 2.9; relaxed: Def. 3.1, eq. 3.4).

    Parameters
    ----------
    cfts_or_fts : CompiledFTS or networkx.DiGraph
    buchi : Buchi
    alpha : float, optional
        None: the exact product (an edge exists iff the label of the state left satisfies the
        guard). A number: the relaxed product, every automaton edge usable from every state at
        extra cost ``alpha * Dist(L(π_i), χ)``.
    method : {"full", "on-the-fly"}
        Alg. 1 (all states) or Alg. 4 (reachable states only); same optimal plans.
    initial : optional
        Initial FTS nodes when a graph is given.

    Returns
    -------
    Product

    Examples
    --------
    >>> import networkx as nx
    >>> from ltl_envs.logic.guards import TRUE_GUARD
    >>> g = nx.DiGraph([("a", "b", {"weight": 1}), ("b", "a", {"weight": 1})])
    >>> g.nodes["b"]["label"] = {"goal"}
    >>> fb = Buchi(("goal",), [[(0, ((0, 1),)), (1, ((1, 0),))], [(1, TRUE_GUARD)]], [0], [1])  # F goal
    >>> p = build_product(g, fb, initial="a")
    >>> p.stats["states"], p.stats["edges"]
    (4, 4)
    """
    cfts = cfts_or_fts if isinstance(cfts_or_fts, CompiledFTS) else compile_fts(cfts_or_fts, initial=initial)
    q_src, q_dst, table, node_class = guard_table(buchi, label_masks(cfts, buchi.ap))
    if alpha is None:
        table = np.where(table == 0, 0.0, np.inf)
        a = 0.0
    else:
        a = float(alpha)
    p = product_from_distances(cfts, buchi.n_states, sorted(buchi.initial), sorted(buchi.accepting),
                               q_src, q_dst, (table, node_class), alpha=a, method=method)
    p.stats["relaxed"] = alpha is not None
    return p
