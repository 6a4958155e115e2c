"""Finite transition systems (thesis Def. 2.3): CSR arrays inside, networkx graphs accepted at the API.

Every planner kernel works on :class:`CompiledFTS`, the integer CSR form (int32 successor
indices, float64 weights, labels as bitmasks or frozensets). Two ways lead there:

- :func:`fts_from_arrays` builds it directly from edge arrays (no networkx: the path for big
  FTSs); :func:`grid_csr` is the Table 2.1 grid built that way;
- :func:`compile_fts` compiles a ``networkx.DiGraph`` whose nodes carry ``label`` (an iterable
  of proposition names; missing = no proposition) and whose edges carry ``weight`` (the cost
  ``W(π_i, π_j) >= 0`` of the move; self-loops are "stay put"), with the initial nodes from
  ``initial=`` or ``G.graph["initial"]``; :func:`grid_fts` and :func:`fts_from_json` make such
  graphs, :func:`to_networkx` turns a CompiledFTS back into one (export).

The two give identical compiled FTSs for the same graph. :func:`as_label` reads a node's label
as every planner does (also the online belief's, :mod:`planners.online`), :func:`as_hashable` a
node id read from JSON, :func:`used_props` the propositions an FTS's labels use.
"""

from __future__ import annotations

import json
import math
import numbers
from collections.abc import Mapping as _MappingABC, Sequence as _SequenceABC
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Hashable, Iterable, Iterator, Mapping, Sequence

import networkx as nx
import numpy as np

from ltl_envs.errors import ParameterError, ScenarioError

__all__ = ["CompiledFTS", "compile_fts", "fts_from_arrays", "grid_csr", "GridNodes", "MaskLabels", "to_networkx",
           "used_props", "edge_weight", "label_masks", "grid_fts", "label_cells", "fts_from_json", "compiled_fts_from_json", "as_label",
           "as_hashable"]


@dataclass(eq=False)
class CompiledFTS:
    """An FTS as integer arrays (thesis Def. 2.3).

    Attributes
    ----------
    nodes : sequence
        FTS node ids; node ``k`` of the arrays is ``nodes[k]`` (a list, or a lazy sequence such
        as ``range`` or :class:`GridNodes` for FTSs built from arrays).
    index : mapping
        ``node -> k`` (a dict, or the lazy inverse of the lazy ``nodes``).
    indptr : numpy.ndarray of int64
    indices : numpy.ndarray of int32 (int64 beyond 2**31 nodes)
        CSR adjacency: the successors of ``k`` are ``indices[indptr[k]:indptr[k+1]]``
        (self-loops included, sorted by index, no repeats).
    weights : numpy.ndarray of float64
        ``W`` of each CSR edge.
    labels : sequence of frozenset of str
        ``L(π_k)``: a list, or :class:`MaskLabels` (bitmasks over a tuple of propositions).
    initial : numpy.ndarray of int64
        Indices of the initial nodes.
    """

    nodes: list
    index: dict
    indptr: np.ndarray
    indices: np.ndarray
    weights: np.ndarray
    labels: list
    initial: np.ndarray

    @property
    def n_nodes(self) -> int:
        """Number of FTS states."""
        return len(self.nodes)

    @property
    def n_edges(self) -> int:
        """Number of FTS edges (self-loops included)."""
        return int(self.indices.shape[0])

    def weight(self, i: int, j: int) -> float:
        """``W(π_i, π_j)`` of the edge between node indices ``i`` and ``j`` (RuntimeError if there is none)."""
        lo, hi = int(self.indptr[i]), int(self.indptr[i + 1])
        hits = np.nonzero(np.asarray(self.indices[lo:hi]) == j)[0]
        if hits.size == 0:
            raise RuntimeError(f"the plan uses FTS edge {self.nodes[i]!r} -> {self.nodes[j]!r}, "
                               f"which the compiled FTS does not have")
        return float(np.min(np.asarray(self.weights[lo:hi])[hits]))

    def __repr__(self) -> str:
        return f"CompiledFTS(nodes={self.n_nodes}, edges={self.n_edges}, initial={len(self.initial)})"


def as_label(value: Any, node: Hashable) -> frozenset[str]:
    """The ``label`` attribute of FTS node ``node`` as a frozenset of proposition names.

    None is the empty label and a string one proposition; anything else must be an iterable of
    strings (ParameterError otherwise, naming the node).

    >>> sorted(as_label("base", 0)), sorted(as_label(["a", "b"], 0)), as_label(None, 0)
    (['base'], ['a', 'b'], frozenset())
    """
    if value is None:
        return frozenset()
    if isinstance(value, str):  # a single proposition, not its characters
        return frozenset((value,))
    try:
        out = frozenset(value)
    except TypeError:
        raise ParameterError(f"FTS node {node!r} has label {value!r}; expected an iterable of proposition "
                         f"names such as {{'base'}}") from None
    bad = [p for p in out if not isinstance(p, str)]
    if bad:
        raise ParameterError(f"FTS node {node!r} has non-string propositions {bad!r} in its label; "
                         f"propositions are names such as 'base'")
    return out


def _initial_nodes(fts: nx.DiGraph, initial: Any) -> list:
    if initial is None:
        initial = fts.graph.get("initial")
        if initial is None:
            raise ParameterError("the FTS has no initial node: pass initial=... or set fts.graph['initial']")
    try:
        single = initial in fts
    except TypeError:  # unhashable, e.g. a list of nodes
        single = False
    items = [initial] if single else list(initial) if isinstance(initial, Iterable) and not isinstance(initial, str) else [initial]
    if not items:
        raise ParameterError("the FTS has no initial node: the initial set is empty")
    for x in items:
        try:
            ok = x in fts
        except TypeError:
            ok = False
        if not ok:
            if isinstance(x, list):  # JSON spells tuple node ids as lists
                try:
                    if tuple(x) in fts:
                        continue
                except TypeError:
                    pass
            raise ParameterError(f"initial node {x!r} is not a node of the FTS "
                             f"(nodes look like {next(iter(fts.nodes), None)!r})")
    return [tuple(x) if isinstance(x, list) else x for x in items]


def edge_weight(u: Hashable, v: Hashable, x: Any) -> float:
    """The cost W(u, v) of an FTS edge as a float: a finite real number >= 0 (numpy numbers too;
    never a bool or a str), else ParameterError naming the edge. Every planner checks weights here."""
    if x is None:
        raise ParameterError(f"FTS edge {u!r} -> {v!r} has no 'weight'; every edge needs a cost "
                             f"W >= 0 (e.g. G.add_edge(u, v, weight=1.0))")
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, numbers.Real):
        raise ParameterError(f"FTS edge {u!r} -> {v!r} has weight {type(x).__name__} {x!r:.40}; expected a number")
    w = float(x)
    if not (w >= 0 and math.isfinite(w)):
        raise ParameterError(f"FTS edge {u!r} -> {v!r} has weight {x!r}; weights must be finite and >= 0")
    return w


def compile_fts(fts: nx.DiGraph, initial: Any = None) -> CompiledFTS:
    """Compile a networkx FTS into CSR arrays (thesis Def. 2.3).

    Parameters
    ----------
    fts : networkx.DiGraph
        Nodes carry ``label`` (iterable of str; missing = empty; a single str is one
        proposition); edges carry ``weight >= 0`` (required).
    initial : node or iterable of nodes, optional
        Initial nodes; defaults to ``fts.graph["initial"]``.

    Returns
    -------
    CompiledFTS

    Raises
    ------
    ParameterError
        An edge without a finite non-negative ``weight``, a malformed label, or an
        unknown / missing initial node; the message names it.

    Examples
    --------
    >>> import networkx as nx
    >>> g = nx.DiGraph()
    >>> g.add_edge("a", "b", weight=1.0); g.add_edge("b", "a", weight=2.0)
    >>> g.nodes["b"]["label"] = {"goal"}
    >>> c = compile_fts(g, initial="a")
    >>> c.indices.tolist(), c.weights.tolist(), c.labels[1]
    ([1, 0], [1.0, 2.0], frozenset({'goal'}))
    """
    if not isinstance(fts, nx.DiGraph) or fts.is_multigraph():
        hint = " (use G.to_directed())" if isinstance(fts, nx.Graph) and not fts.is_directed() else ""
        raise TypeError(f"an FTS is a networkx.DiGraph, got {type(fts).__name__}{hint}")
    nodes = list(fts.nodes)
    index = {u: k for k, u in enumerate(nodes)}
    n = len(nodes)
    labels = [as_label(fts.nodes[u].get("label"), u) for u in nodes]
    src = np.empty(fts.number_of_edges(), dtype=np.int64)
    dst = np.empty_like(src)
    w = np.empty(src.shape[0], dtype=np.float64)
    for k, (u, v, data) in enumerate(fts.edges(data=True)):
        x = edge_weight(u, v, data.get("weight"))
        src[k] = index[u]
        dst[k] = index[v]
        w[k] = x
    order = np.lexsort((dst, src))
    src, dst, w = src[order], dst[order], w[order]
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(src, minlength=n), out=indptr[1:])
    init = np.asarray(sorted({index[x] for x in _initial_nodes(fts, initial)}), dtype=np.int64)
    return CompiledFTS(nodes, index, indptr, dst.astype(_index_dtype(n)), w, labels, init)


def _index_dtype(n: int):
    """int32 node indices where they fit (half the memory of int64 in every CSR array)."""
    return np.int32 if n < 2**31 - 1 else np.int64


# ---- lazy node ids and labels of FTSs built from arrays ----------------------------------------------
class GridNodes(_SequenceABC):
    """The nodes ``(i, j)`` of an ``n x m`` grid in row-major order, computed, not stored.

    >>> g = GridNodes(2, 3); len(g), g[4], g[-1], list(g)[:2]
    (6, (1, 1), (1, 2), [(0, 0), (0, 1)])
    """

    __slots__ = ("n", "m")

    def __init__(self, n: int, m: int) -> None:
        self.n, self.m = int(n), int(m)

    def __len__(self) -> int:
        return self.n * self.m

    def __getitem__(self, k):
        if isinstance(k, slice):
            return [self[x] for x in range(*k.indices(len(self)))]
        k = int(k)
        if k < 0:
            k += len(self)
        if not 0 <= k < len(self):
            raise IndexError(f"grid node index {k} out of range 0..{len(self) - 1}")
        return divmod(k, self.m)

    def __iter__(self) -> Iterator[tuple[int, int]]:
        return ((i, j) for i in range(self.n) for j in range(self.m))

    def __contains__(self, x: object) -> bool:
        return _grid_key(x, self.n, self.m) is not None

    def __repr__(self) -> str:
        return f"GridNodes({self.n}, {self.m})"


def _grid_key(x: object, n: int, m: int) -> int | None:
    if isinstance(x, tuple) and len(x) == 2 and all(isinstance(v, numbers.Integral) and not isinstance(v, bool)
                                                    for v in x):
        i, j = int(x[0]), int(x[1])
        if 0 <= i < n and 0 <= j < m:
            return i * m + j
    return None


class _SeqIndex(_MappingABC):
    """``node -> k`` of a lazy node sequence (``range`` or :class:`GridNodes`), computed, not stored."""

    __slots__ = ("nodes",)

    def __init__(self, nodes) -> None:
        self.nodes = nodes

    def _key(self, x) -> int | None:
        if isinstance(self.nodes, GridNodes):
            return _grid_key(x, self.nodes.n, self.nodes.m)
        if isinstance(x, numbers.Integral) and not isinstance(x, bool) and int(x) in self.nodes:
            return self.nodes.index(int(x))
        return None

    def __getitem__(self, x) -> int:
        k = self._key(x)
        if k is None:
            raise KeyError(x)
        return k

    def __contains__(self, x: object) -> bool:
        try:
            return self._key(x) is not None
        except TypeError:
            return False

    def __iter__(self):
        return iter(self.nodes)

    def __len__(self) -> int:
        return len(self.nodes)


class MaskLabels(_SequenceABC):
    """FTS labels as one bitmask per node over ``props`` (bit ``b`` = ``props[b]``): ``labels[k]``
    is the frozenset of node ``k``'s propositions, made on access (one frozenset per distinct mask).

    >>> lab = MaskLabels(("a", "b"), np.array([0, 2, 3]))
    >>> len(lab), sorted(lab[1]), sorted(lab[2]), lab[0]
    (3, ['b'], ['a', 'b'], frozenset())
    """

    __slots__ = ("props", "masks", "_sets")

    def __init__(self, props: Sequence[str], masks: np.ndarray) -> None:
        self.props = tuple(props)
        self.masks = np.asarray(masks, dtype=np.int64)
        self._sets: dict[int, frozenset] = {}

    def __len__(self) -> int:
        return int(self.masks.shape[0])

    def _set(self, m: int) -> frozenset:
        out = self._sets.get(m)
        if out is None:
            out = self._sets[m] = frozenset(p for b, p in enumerate(self.props) if m >> b & 1)
        return out

    def __getitem__(self, k):
        if isinstance(k, slice):
            return [self._set(int(m)) for m in self.masks[k]]
        return self._set(int(self.masks[k]))

    def __iter__(self):
        return (self._set(m) for m in self.masks.tolist())

    def __repr__(self) -> str:
        return f"MaskLabels(props={self.props}, nodes={len(self)})"


def used_props(cfts: CompiledFTS) -> set[str]:
    """The propositions that some label of ``cfts`` holds (without a frozenset per node for :class:`MaskLabels`)."""
    lab = cfts.labels
    if isinstance(lab, MaskLabels):
        bits = int(np.bitwise_or.reduce(lab.masks)) if lab.masks.size else 0
        return {p for b, p in enumerate(lab.props) if bits >> b & 1}
    return set().union(*lab) if len(lab) else set()


# ---- the CSR-native constructor ------------------------------------------------------------------------
def _mask_labels(labels: Any, n: int, index: Mapping) -> MaskLabels:
    """``labels`` (None, MaskLabels, a mapping node -> props, or one entry per node) as bitmasks."""
    if isinstance(labels, MaskLabels):
        if len(labels) != n:
            raise ParameterError(f"MaskLabels has {len(labels)} masks for {n} nodes")
        return labels
    props: dict[str, int] = {}
    masks = np.zeros(n, dtype=np.int64)
    if labels is None:
        return MaskLabels((), masks)
    if isinstance(labels, Mapping):
        items = []
        for node, value in labels.items():
            if node not in index:
                raise ParameterError(f"cannot label {node!r}: it is not a node of the FTS")
            items.append((index[node], as_label(value, node)))
    else:
        if len(labels) != n:
            raise ParameterError(f"labels has {len(labels)} entries for {n} nodes; give one per node or a mapping")
        items = [(k, as_label(v, k)) for k, v in enumerate(labels)]
    for k, lab in items:
        m = 0
        for p in sorted(lab):
            b = props.setdefault(p, len(props))
            if b > 62:
                raise ParameterError(f"{len(props)} propositions do not fit a 64-bit label mask")
            m |= 1 << b
        masks[k] |= m
    return MaskLabels(tuple(props), masks)


def fts_from_arrays(src: Sequence[int] | np.ndarray, dst: Sequence[int] | np.ndarray,
                    weights: Sequence[float] | np.ndarray, *, initial: Any, nodes: Sequence | None = None,
                    n_nodes: int | None = None, labels: Any = None) -> CompiledFTS:
    """An FTS (thesis Def. 2.3) built directly as CSR arrays, without a graph.

    Parameters
    ----------
    src, dst : array of int, shape (n_edges,)
        Edge ``e`` goes from node index ``src[e]`` to ``dst[e]`` (self-loops are "stay put");
        any order, no repeated pair.
    weights : array of float, shape (n_edges,)
        ``W >= 0``, finite.
    initial : node or iterable of nodes
        Initial node ids (ids of ``nodes``).
    nodes : sequence, optional
        Node ids (a list, ``range``, :class:`GridNodes`, ...); default ``range(n_nodes)``.
    n_nodes : int, optional
        Number of nodes when ``nodes`` is not given (default ``max(src, dst) + 1``).
    labels : optional
        None (no propositions), a mapping ``node id -> iterable of str`` (unlisted nodes get the
        empty label), one iterable per node, or a :class:`MaskLabels`.

    Returns
    -------
    CompiledFTS
        Equal array for array to :func:`compile_fts` of the same graph (edges sorted by
        ``(src, dst)``, int32 indices).

    Raises
    ------
    ParameterError
        Arrays of different lengths, an index out of range, a repeated edge, a negative, NaN or
        infinite weight, an unknown initial node; the message names it.

    Examples
    --------
    >>> c = fts_from_arrays([1, 0], [0, 1], [2.0, 1.0], nodes=["a", "b"], labels={"b": {"goal"}}, initial="a")
    >>> c.indices.tolist(), c.weights.tolist(), c.labels[1], c.index["b"]
    ([1, 0], [1.0, 2.0], frozenset({'goal'}), 1)
    """
    src = np.asarray(src).reshape(-1)
    dst = np.asarray(dst).reshape(-1)
    w = np.asarray(weights, dtype=np.float64).reshape(-1)
    if not (src.shape == dst.shape == w.shape):
        raise ParameterError(f"src, dst and weights differ in length: {src.shape[0]}, {dst.shape[0]}, {w.shape[0]}")
    for name, a in (("src", src), ("dst", dst)):
        if a.size and not np.issubdtype(a.dtype, np.integer):
            raise ParameterError(f"{name} must hold integer node indices, got dtype {a.dtype}")
    if nodes is None:
        if n_nodes is None:
            n_nodes = int(max(src.max(), dst.max())) + 1 if src.size else 0
        nodes = range(int(n_nodes))
    n = len(nodes)
    index: Mapping = _SeqIndex(nodes) if isinstance(nodes, (range, GridNodes)) else {u: k for k, u in enumerate(nodes)}
    if len(index) != n:
        raise ParameterError(f"nodes holds {n - len(index)} repeated ids")
    for name, a in (("src", src), ("dst", dst)):
        if a.size and (int(a.min()) < 0 or int(a.max()) >= n):
            bad = int(a[(a < 0) | (a >= n)][0])
            raise ParameterError(f"{name} holds node index {bad}, outside 0..{n - 1}")
    bad = ~((w >= 0) & np.isfinite(w))
    if bad.any():
        e = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"FTS edge {nodes[int(src[e])]!r} -> {nodes[int(dst[e])]!r} has weight {w[e]!r}; "
                             f"weights must be finite and >= 0")
    itype = _index_dtype(n)
    key = src.astype(np.int64) * max(n, 1) + dst
    if key.size > 1 and not bool(np.all(key[1:] > key[:-1])):
        order = np.argsort(key, kind="stable")
        key = key[order]
        rep = np.flatnonzero(key[1:] == key[:-1])
        if rep.size:
            u, v = divmod(int(key[rep[0]]), max(n, 1))
            raise ParameterError(f"FTS edge {nodes[u]!r} -> {nodes[v]!r} is given twice; an FTS has one "
                                 f"edge per pair (keep the least weight)")
        src, dst, w = src[order], dst[order], w[order]
    del key
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(src, minlength=n), out=indptr[1:])
    lab = _mask_labels(labels, n, index)
    items = _initial_items(initial, index)
    init = np.asarray(sorted({index[x] for x in items}), dtype=np.int64)
    return CompiledFTS(nodes, index, indptr, dst.astype(itype, copy=False), w, lab, init)


def _initial_items(initial: Any, index: Mapping) -> list:
    if initial is None:
        raise ParameterError("the FTS has no initial node: pass initial=...")
    try:
        single = initial in index
    except TypeError:
        single = False
    items = [initial] if single else list(initial) if isinstance(initial, Iterable) and not isinstance(initial, str) \
        else [initial]
    if not items:
        raise ParameterError("the FTS has no initial node: the initial set is empty")
    out = []
    for x in items:
        y = tuple(x) if isinstance(x, list) else x
        try:
            ok = y in index
        except TypeError:
            ok = False
        if not ok:
            raise ParameterError(f"initial node {x!r} is not a node of the FTS "
                                 f"(nodes look like {next(iter(index), None)!r})")
        out.append(y)
    return out


def to_networkx(cfts: CompiledFTS) -> nx.DiGraph:
    """The FTS as a ``networkx.DiGraph`` (export; ``compile_fts`` of it gives ``cfts`` back):
    node ``label`` frozensets, edge ``weight`` floats, ``graph["initial"]`` the initial nodes."""
    g = nx.DiGraph()
    g.add_nodes_from((u, {"label": lab}) for u, lab in zip(cfts.nodes, cfts.labels))
    src = np.repeat(np.arange(cfts.n_nodes), np.diff(cfts.indptr)).tolist()
    nodes = cfts.nodes
    g.add_edges_from((nodes[i], nodes[j], {"weight": w})
                     for i, j, w in zip(src, cfts.indices.tolist(), cfts.weights.tolist()))
    init = [nodes[int(i)] for i in cfts.initial]
    g.graph["initial"] = init[0] if len(init) == 1 else init
    return g


def label_masks(cfts: CompiledFTS, ap: Sequence[str]) -> np.ndarray:
    """Per FTS state, the bitmask of its label over the ordered propositions ``ap`` (int64).

    Propositions of a label that are not in ``ap`` are ignored (they do not matter to the
    automaton); propositions of ``ap`` that no label uses are simply always false.

    >>> import networkx as nx
    >>> g = nx.DiGraph([(0, 1, {"weight": 1})]); g.nodes[1]["label"] = ["b", "x"]
    >>> label_masks(compile_fts(g, initial=0), ("a", "b")).tolist()
    [0, 2]
    """
    bit = {p: 1 << i for i, p in enumerate(ap)}
    if len(bit) > 62:
        raise ParameterError(f"{len(bit)} propositions do not fit a 64-bit label mask")
    if isinstance(cfts.labels, MaskLabels):  # remap the bits, one vectorised pass per proposition
        lab = cfts.labels
        if lab.props == tuple(ap)[:len(lab.props)]:
            return lab.masks
        out = np.zeros(len(lab), dtype=np.int64)
        for b, p in enumerate(lab.props):
            if p in bit:
                out |= ((lab.masks >> b) & 1) << (bit[p].bit_length() - 1)
        return out
    cache: dict[frozenset, int] = {}
    out = np.empty(len(cfts.labels), dtype=np.int64)
    for k, lab in enumerate(cfts.labels):
        m = cache.get(lab)
        if m is None:
            m = 0
            for p in lab:
                m |= bit.get(p, 0)
            cache[lab] = m
        out[k] = m
    return out


def grid_fts(n: int, m: int | None = None, *, seed: int = 0, weights: str = "uniform",
             self_loops: bool = True, self_loop_weight: float | None = None) -> nx.DiGraph:
    """A 4-connected ``n x m`` grid FTS, the scaling benchmark of thesis Table 2.1.

    Parameters
    ----------
    n, m : int
        Rows and columns (``m`` defaults to ``n``). Nodes are ``(i, j)``, row-major.
    seed : int
        Seed of ``numpy.random.default_rng`` for the weights.
    weights : {"uniform", "unit"}
        ``"uniform"``: each neighbour pair gets one U[0, 1) cost, the same in both
        directions; ``"unit"``: every move costs 1.
    self_loops : bool
        Add a "stay" edge at every node.
    self_loop_weight : float, optional
        Cost of every self-loop; by default each is drawn like the move costs.

    Returns
    -------
    networkx.DiGraph
        Every node has ``label = frozenset()``; use :func:`label_cells` to place propositions.

    Examples
    --------
    >>> g = grid_fts(3, seed=1)
    >>> g.number_of_nodes(), g.number_of_edges()
    (9, 33)
    """
    m = n if m is None else m
    if n < 1 or m < 1:
        raise ParameterError(f"a grid needs at least one row and column, got {n} x {m}")
    if weights not in ("uniform", "unit"):
        raise ParameterError(f"weights must be 'uniform' or 'unit', got {weights!r}")
    rng = np.random.default_rng(seed)
    g = nx.DiGraph()
    g.add_nodes_from(((i, j), {"label": frozenset()}) for i in range(n) for j in range(m))
    pairs = [((i, j), (i + 1, j)) for i in range(n - 1) for j in range(m)]
    pairs += [((i, j), (i, j + 1)) for i in range(n) for j in range(m - 1)]
    w = rng.random(len(pairs)) if weights == "uniform" else np.ones(len(pairs))
    g.add_edges_from((u, v, {"weight": float(x)}) for (u, v), x in zip(pairs, w))
    g.add_edges_from((v, u, {"weight": float(x)}) for (u, v), x in zip(pairs, w))
    if self_loops:
        nodes = list(g.nodes)
        if self_loop_weight is not None:
            ws = np.full(len(nodes), float(self_loop_weight))
        else:
            ws = rng.random(len(nodes)) if weights == "uniform" else np.ones(len(nodes))
        g.add_edges_from((u, u, {"weight": float(x)}) for u, x in zip(nodes, ws))
    return g


def grid_csr(n: int, m: int | None = None, *, seed: int = 0, weights: str = "uniform", self_loops: bool = True,
             self_loop_weight: float | None = None, labels: Mapping[Hashable, Iterable[str]] | None = None,
             initial: Any = (0, 0)) -> CompiledFTS:
    """The grid of :func:`grid_fts` built directly as CSR arrays (no graph; O(n·m) numpy work).

    Same parameters and the same seeded weights as :func:`grid_fts`; ``labels`` maps cells to
    propositions (as :func:`label_cells`) and ``initial`` is the initial cell(s). Equal array for
    array to ``compile_fts(label_cells(grid_fts(n, m, ...), labels), initial=initial)``, with
    lazy node ids (:class:`GridNodes`) and bitmask labels (:class:`MaskLabels`).

    >>> c = grid_csr(3, seed=1, labels={(2, 2): {"goal"}})
    >>> c.n_nodes, c.n_edges, c.nodes[5], c.labels[8]
    (9, 33, (1, 2), frozenset({'goal'}))
    """
    m = n if m is None else m
    if n < 1 or m < 1:
        raise ParameterError(f"a grid needs at least one row and column, got {n} x {m}")
    if weights not in ("uniform", "unit"):
        raise ParameterError(f"weights must be 'uniform' or 'unit', got {weights!r}")
    n, m = int(n), int(m)
    rng = np.random.default_rng(seed)
    n_v, n_h, nn = (n - 1) * m, n * (m - 1), n * m
    w = rng.random(n_v + n_h) if weights == "uniform" else np.ones(n_v + n_h)
    wv = w[:n_v].reshape(n - 1, m)  # (i, j) -> (i + 1, j), drawn first, as grid_fts's pair list
    wh = w[n_v:].reshape(n, m - 1)  # (i, j) -> (i, j + 1)
    if self_loops:
        if self_loop_weight is not None:
            ws = np.full(nn, float(self_loop_weight))
        else:
            ws = rng.random(nn) if weights == "uniform" else np.ones(nn)
    # the five possible successors of each cell in increasing index order: up, left, self, right, down
    itype = _index_dtype(nn)
    dst = np.full((n, m, 5), -1, dtype=itype)
    wt = np.zeros((n, m, 5), dtype=np.float64)
    k = np.arange(nn, dtype=itype).reshape(n, m)
    dst[1:, :, 0], wt[1:, :, 0] = k[:-1], wv
    dst[:, 1:, 1], wt[:, 1:, 1] = k[:, :-1], wh
    if self_loops:
        dst[:, :, 2], wt[:, :, 2] = k, ws.reshape(n, m)
    dst[:, :-1, 3], wt[:, :-1, 3] = k[:, 1:], wh
    dst[:-1, :, 4], wt[:-1, :, 4] = k[1:], wv
    del k, w, wv, wh
    keep = dst >= 0
    indptr = np.zeros(nn + 1, dtype=np.int64)
    np.cumsum(keep.reshape(nn, 5).sum(axis=1), out=indptr[1:])
    indices, wts = dst[keep], wt[keep]
    del dst, wt, keep
    nodes = GridNodes(n, m)
    index = _SeqIndex(nodes)
    init = np.asarray(sorted({index[x] for x in _initial_items(initial, index)}), dtype=np.int64)
    return CompiledFTS(nodes, index, indptr, indices, wts, _mask_labels(labels, nn, index), init)


def label_cells(fts: nx.DiGraph, labels: Mapping[Hashable, Iterable[str]]) -> nx.DiGraph:
    """Add propositions to nodes in place: ``label_cells(g, {(0, 0): {"base"}})``; returns ``fts``."""
    for node, props in labels.items():
        if node not in fts:
            raise ParameterError(f"cannot label {node!r}: it is not a node of the FTS")
        fts.nodes[node]["label"] = as_label(fts.nodes[node].get("label"), node) | as_label(props, node)
    return fts


def as_hashable(x: Any) -> Any:
    """A node id read from JSON as a hashable one: lists (at any depth) become tuples.

    >>> as_hashable([0, [1, 2]])
    (0, (1, 2))
    """
    return tuple(as_hashable(y) for y in x) if isinstance(x, list) else x


def _read_node_link(path: str | Path) -> tuple[dict, str]:
    """The node-link dict of ``path`` and its edge key (``links`` or ``edges``); ScenarioError otherwise."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except OSError as exc:
        raise ScenarioError(f"cannot read FTS file: {exc.strerror or exc}", path=str(path)) from None
    except json.JSONDecodeError as exc:
        raise ScenarioError(f"not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}",
                            path=str(path)) from None
    if not isinstance(data, dict) or "nodes" not in data:
        raise ScenarioError("expected networkx node-link JSON: an object with 'nodes' and 'links' "
                            "(write it with json.dump(nx.node_link_data(G, edges='links'), f))",
                            path=str(path), field="nodes")
    edge_key = "links" if "links" in data else "edges" if "edges" in data else None
    if edge_key is None:
        raise ScenarioError("node-link JSON without 'links' (or 'edges')", path=str(path), field="links")
    return data, edge_key


def fts_from_json(path: str | Path) -> nx.DiGraph:
    """Read an FTS from networkx node-link JSON (``nx.node_link_data``).

    Node ids written as JSON lists become tuples (``[0, 1]`` -> ``(0, 1)``); ``label`` lists
    become frozensets; ``graph.initial`` is kept (converted the same way).

    Raises
    ------
    ScenarioError
        The file is missing, is not JSON, or is not node-link data; the message names the file.
    """
    data, edge_key = _read_node_link(path)
    path = Path(path)
    try:
        for k, nd in enumerate(data["nodes"]):
            nd["id"] = as_hashable(nd["id"])
            if "label" in nd:
                nd["label"] = as_label(nd["label"], nd["id"])
        for e in data[edge_key]:
            e["source"], e["target"] = as_hashable(e["source"]), as_hashable(e["target"])
        g = nx.node_link_graph(data, directed=True, multigraph=False, edges=edge_key)
    except (KeyError, TypeError, ValueError) as exc:
        raise ScenarioError(f"malformed node-link data: {exc}", path=str(path), field=edge_key) from None
    if g.is_multigraph():
        raise ScenarioError("parallel edges (a multigraph) are not an FTS: keep one edge per pair, "
                            "with the least weight", path=str(path), field="multigraph")
    if not g.is_directed():
        g = g.to_directed()
    if "initial" in g.graph:
        init = g.graph["initial"]
        g.graph["initial"] = as_hashable(init) if not (isinstance(init, list) and all(
            isinstance(x, list) for x in init)) else [as_hashable(x) for x in init]
    return g


def compiled_fts_from_json(path: str | Path, initial: Any = None) -> CompiledFTS:
    """Read a node-link JSON FTS straight into CSR arrays (no networkx graph; for ``plan --fts``).

    ``initial`` is the initial node(s), default ``graph.initial`` of the file, or a function of
    the mapping ``node id -> index`` returning them (how ``plan --initial`` tells a JSON list that
    is one tuple node from a list of nodes).

    The same file format, conversions and errors as :func:`fts_from_json`, and the same result as
    ``compile_fts(fts_from_json(path), initial=initial)``: nodes in file order (then endpoints
    only the links name), a repeated link updates the edge's attributes, ``directed: false``
    data gets both directions, ``graph.initial`` is the default initial node(s).

    Raises
    ------
    ScenarioError
        As :func:`fts_from_json`.
    ParameterError
        As :func:`compile_fts` (a missing or bad weight, a malformed label, a bad initial node).
    """
    data, edge_key = _read_node_link(path)
    path = Path(path)
    if data.get("multigraph", False):
        raise ScenarioError("parallel edges (a multigraph) are not an FTS: keep one edge per pair, "
                            "with the least weight", path=str(path), field="multigraph")
    directed = data.get("directed", True)
    index: dict = {}
    nodes: list = []
    labels: dict = {}
    edges: dict = {}
    try:
        for nd in data["nodes"]:
            u = as_hashable(nd["id"])
            if u not in index:
                index[u] = len(nodes)
                nodes.append(u)
            if "label" in nd:
                labels[u] = as_label(nd["label"], u)
        for e in data[edge_key]:
            u, v = as_hashable(e["source"]), as_hashable(e["target"])
            for x in (u, v):
                if x not in index:
                    index[x] = len(nodes)
                    nodes.append(x)
            key = (v, u) if not directed and (v, u) in edges else (u, v)  # an undirected edge is one pair
            edges.setdefault(key, {}).update({str(k): x for k, x in e.items() if k not in ("source", "target")})
    except (KeyError, TypeError, ValueError) as exc:
        raise ScenarioError(f"malformed node-link data: {exc}", path=str(path), field=edge_key) from None
    if not directed:  # as Graph.to_directed(): both directions, the same attributes
        edges.update({(v, u): d for (u, v), d in list(edges.items()) if u != v})
    n = len(nodes)
    src = np.empty(len(edges), dtype=np.int64)
    dst = np.empty_like(src)
    w = np.empty(len(edges), dtype=np.float64)
    for k, ((u, v), d) in enumerate(edges.items()):
        src[k], dst[k], w[k] = index[u], index[v], edge_weight(u, v, d.get("weight"))
    if callable(initial):
        initial = initial(index)
    if initial is None:
        graph = data.get("graph") or {}
        initial = graph.get("initial") if isinstance(graph, dict) else None
        if initial is None:
            raise ParameterError("the FTS has no initial node: pass initial=... or set fts.graph['initial']")
        if isinstance(initial, list) and all(isinstance(x, list) for x in initial):
            initial = [as_hashable(x) for x in initial]
        else:
            initial = as_hashable(initial)
    lab = [labels.get(u, frozenset()) for u in nodes]
    out = fts_from_arrays(src, dst, w, nodes=nodes, labels=None, initial=_initial_of(initial, index))
    out.labels = lab
    return out


def _initial_of(initial: Any, index: Mapping) -> Any:
    """``initial`` as :func:`compile_fts` reads it: one node if it is a node, else an iterable of nodes."""
    try:
        if initial in index:
            return [initial]
    except TypeError:
        pass
    return initial
