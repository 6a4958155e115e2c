"""Stage 1 of the translation: LTL (NNF) -> very weak alternating automaton (Gastin & Oddoux [1]).

A VWAA state is a subformula that is not a boolean combination: the formula itself, its
``U``/``R`` subformulas and the operands of ``X`` (literals included). A transition is a
triple ``(pos, neg, succ)``: a cube over the proposition bits and a bitmask of VWAA states
read as their conjunction (``0`` is ``true``). ``δ`` is built with the paper's ⊗ operator

* ``δ(a U b) = Δ(b) ∪ (Δ(a) ⊗ {(Σ, {a U b})})``, ``δ(a R b) = Δ(b) ⊗ (Δ(a) ∪ {(Σ, {a R b})})``,
* ``Δ(X ψ) = {(Σ, e) | e ∈ ψ̄}`` with ψ̄ the DNF of ψ over states,

and simplified as in the paper: a transition is dropped when another one has a weaker cube
and a subset of successors. The final (co-Büchi) states are the ``U`` subformulas.

.. [1] P. Gastin, D. Oddoux, "Fast LTL to Büchi Automata Translation", CAV 2001.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .formula import Formula
from ._budget import current as _budget

__all__ = ["Vwaa", "build_vwaa", "product", "prune"]

Trans = tuple[int, int, int]  # (pos, neg, successor mask)


def _weight(t: Trans) -> int:
    return (t[0] | t[1]).bit_count() + t[2].bit_count()


_BATCH = 64  # lists longer than this are screened in numpy batches


def undominated_batched(items: list[tuple[int, ...]]) -> list[tuple[int, ...]]:
    """The items of the sorted list ``items`` that no other item dominates, in order.

    Items are ``(pos, neg, succ)`` or ``(pos, neg, succ, acc)`` with masks that fit in int64;
    ``x`` dominates ``y`` when its first three masks are subsets of ``y``'s and its ``acc``
    (if any) a superset. Each batch is screened against the items kept so far (vectorised),
    then its survivors against each other; a dominating item must sort strictly earlier.
    """
    arr = np.asarray(items, dtype=np.int64)
    if int(arr.max(initial=0)) < 1 << 31:  # halves the memory traffic of the screening
        arr = arr.astype(np.int32)
    return [items[i] for i in screen_batched(arr, _dominates)]


def screen_batched(arr: np.ndarray, dominates) -> list[int]:
    """Indices of the rows of ``arr`` that no other row dominates, in order.

    ``dominates(x, y)`` is the matrix ``D[i, j]`` = row ``x[i]`` dominates (or equals) ``y[j]``;
    rows are sorted so that a dominating row comes strictly earlier. Each batch of ``_BATCH``
    rows is screened against the rows kept so far (vectorised), then against itself.
    """
    kept_idx: list[int] = []
    kept = arr[:0]
    limits = _budget()
    for start in range(0, len(arr), _BATCH):
        limits.check_time()
        batch = arr[start:start + _BATCH]
        idx = np.arange(start, start + len(batch))
        if len(kept):
            dom = dominates(kept, batch).any(axis=0)
            batch, idx = batch[~dom], idx[~dom]
        if len(batch) > 1:
            d = dominates(batch, batch)
            np.fill_diagonal(d, False)
            alive = ~d.any(axis=0)
            batch, idx = batch[alive], idx[alive]
        if len(batch):
            kept = np.concatenate([kept, batch])
            kept_idx.extend(idx.tolist())
    return kept_idx


def _dominates(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``D[i, j]``: item ``x[i]`` dominates (or equals) ``y[j]``."""
    x, y = x.T, y.T
    miss = x[0][:, None] & ~y[0][None, :]
    miss |= x[1][:, None] & ~y[1][None, :]
    miss |= x[2][:, None] & ~y[2][None, :]
    if len(x) > 3:
        miss |= y[3][None, :] & ~x[3][:, None]
    return miss == 0


def prune(ts: Sequence[Trans]) -> list[Trans]:
    """Drop duplicates and transitions dominated by another (weaker cube, fewer successors)."""
    items = sorted(set(ts), key=_weight)
    if len(items) > _BATCH and all(max(t).bit_length() < 63 for t in items):
        return undominated_batched(items)
    kept: list[Trans] = []
    for t in items:
        p, n, m = t
        for q in kept:
            if not (q[0] & ~p or q[1] & ~n or q[2] & ~m):
                break
        else:
            kept.append(t)
    return kept


def product(a: Sequence[Trans], b: Sequence[Trans]) -> list[Trans]:
    """The ⊗ of two transition sets: conjoin cubes (dropping contradictions), union successors."""
    _budget().edges(len(a) * len(b))
    out = []
    for p1, n1, m1 in a:
        for p2, n2, m2 in b:
            p, n = p1 | p2, n1 | n2
            if not p & n:
                out.append((p, n, m1 | m2))
    return out


class Vwaa:
    """The VWAA of one formula: ``delta[q]`` (pruned), the root state, the final (U) states.

    Attributes
    ----------
    states : list[Formula]
        ``states[q]`` is the subformula of VWAA state ``q``.
    delta : list[list[Trans]]
        Transitions of each state.
    root : int
        The state of the whole formula (the initial state).
    final : int
        Bitmask of the ``U`` states (the co-Büchi condition).
    """

    def __init__(self, formula: Formula, bits: dict[str, int]) -> None:
        self.bits = bits
        self.states: list[Formula] = []
        self.index: dict[Formula, int] = {}
        self.delta: list[list[Trans]] = []
        self._big_delta: dict[Formula, list[Trans]] = {}
        self._bar: dict[Formula, list[int]] = {}
        self.final = 0
        self.root = self.state(formula)

    def state(self, f: Formula) -> int:
        q = self.index.get(f)
        if q is not None:
            return q
        q = len(self.states)
        _budget().states(q + 1, "very weak alternating automaton states")
        self.index[f] = q
        self.states.append(f)
        self.delta.append([])
        if f.op == "U":
            self.final |= 1 << q
        me = [(0, 0, 1 << q)]
        if f.op == "U":
            d = self.big_delta(f.args[1]) + product(self.big_delta(f.args[0]), me)
        elif f.op == "R":
            d = product(self.big_delta(f.args[1]), self.big_delta(f.args[0]) + me)
        else:
            d = self._delta_of(f)
        self.delta[q] = prune(d)
        return q

    def _delta_of(self, f: Formula) -> list[Trans]:
        op = f.op
        if op == "true":
            return [(0, 0, 0)]
        if op == "false":
            return []
        if op == "ap":
            return [(self.bits[f.name], 0, 0)]
        if op == "!":
            return [(0, self.bits[f.args[0].name], 0)]
        if op == "X":
            return [(0, 0, m) for m in self.bar(f.args[0])]
        if op in ("&", "|"):
            parts = [self.big_delta(a) for a in f.args]
            if op == "|":
                return prune([t for p in parts for t in p])
            acc = parts[0]
            for p in parts[1:]:
                acc = prune(product(acc, p))
            return acc
        raise AssertionError(op)

    def big_delta(self, f: Formula) -> list[Trans]:
        """Δ(f): δ of a state, combined through ``&``/``|``."""
        out = self._big_delta.get(f)
        if out is None:
            if f.op in ("U", "R"):
                out = self.delta[self.state(f)]
            else:
                out = prune(self._delta_of(f))
            self._big_delta[f] = out
        return out

    def bar(self, f: Formula) -> list[int]:
        """ψ̄: the DNF of ``f`` over states, as a list of successor masks."""
        out = self._bar.get(f)
        if out is None:
            if f.op == "true":
                out = [0]
            elif f.op == "false":
                out = []
            elif f.op == "|":
                out = [m for a in f.args for m in self.bar(a)]
            elif f.op == "&":
                out = [0]
                for a in f.args:
                    out = [m | k for m in out for k in self.bar(a)]
            else:
                out = [1 << self.state(f)]
            out = sorted({m for m in out if not any(k != m and k & ~m == 0 for k in out)})
            self._bar[f] = out
        return out


def build_vwaa(formula: Formula, ap: Sequence[str]) -> Vwaa:
    """The VWAA of an NNF formula over the ordered propositions ``ap``."""
    return Vwaa(formula, {p: 1 << i for i, p in enumerate(ap)})
