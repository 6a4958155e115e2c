"""Stages 2-3 of the translation: VWAA -> generalized Büchi -> state-based Büchi (Gastin & Oddoux [1]).

The generalized Büchi automaton (transition-based acceptance, one set per ``U`` state ``f``)
has as states the sets ``e`` of VWAA states (conjunctions) reachable from the root; it is
built on the fly from the initial state only. Its transitions from ``e`` are
``⊗_{q∈e} δ(q)``; a transition ``(e, α, e')`` is in the set of ``f`` when ``f ∉ e'`` or some
``(β, e'') ∈ δ(f)`` has ``α ⊆ β``, ``f ∉ e''`` and ``e'' ⊆ e'``. As in the paper, a
transition is dropped when another from the same state has a weaker cube, a subset of
successors and at least its acceptance sets.

Degeneralisation uses a counter per strongly connected component of the generalized
automaton rather than one global counter: a component whose internal transitions together
miss some acceptance set (or that has none) needs no counter (its states are never
accepting), a component whose internal transitions are each in every acceptance set needs
none either (all its states are accepting), and otherwise the
counter only runs over the sets that some internal transition misses. By default a component
is entered at its accepting level ``k`` (as ltl2ba does, so a component visited once costs
one copy); from level ``k`` the counter restarts at 0 on the next transition.

.. [1] P. Gastin, D. Oddoux, "Fast LTL to Büchi Automata Translation", CAV 2001.
"""

from __future__ import annotations

import numpy as np

from .buchi import _tarjan
from ._budget import current as _budget
from ._vwaa import _BATCH, Vwaa, product, screen_batched, undominated_batched

__all__ = ["Tgba", "build_tgba", "degeneralize"]

# TGBA transition: (pos, neg, target index, acceptance mask over the U-state bits)
TTrans = tuple[int, int, int, int]


def _bits(mask: int):
    while mask:
        low = mask & -mask
        yield low.bit_length() - 1
        mask ^= low


def _prune_acc(ts: list[tuple[int, int, int, int]]) -> list[tuple[int, int, int, int]]:
    """Drop transitions ``(p, n, succ, acc)`` dominated by another one (as in [1]).

    ``t`` dominates ``t'`` when its cube has fewer literals, its successors are a subset and
    its acceptance a superset. The kept transitions are the undominated ones, in the order of
    the sort below (a dominating transition sorts strictly first). Large lists are screened
    in numpy batches (the products of a few ``G(a -> F b)`` have thousands of transitions).
    """
    items = sorted(set(ts), key=lambda t: (t[0] | t[1]).bit_count() + t[2].bit_count() - t[3].bit_count())
    if len(items) > _BATCH and all(max(t).bit_length() < 63 for t in items):
        return undominated_batched(items)
    kept: list[tuple[int, int, int, int]] = []
    for t in items:
        p, n, m, a = t
        for q in kept:
            if not (q[0] & ~p or q[1] & ~n or q[2] & ~m or a & ~q[3]):
                break
        else:
            kept.append(t)
    return kept


def _undominated_masks(masks: list[int], keep: int) -> list[int]:
    """The masks of ``masks`` (sorted by size, int64-sized) that no other mask ``k`` dominates
    (``k ⊆ m`` and ``m \\ k`` disjoint from ``keep``), in order; batched like
    :func:`._vwaa.undominated_batched`."""
    arr = np.asarray(masks, dtype=np.int64)
    kept_idx = screen_batched(arr, lambda k, m: _mask_dominates(k, m, keep))
    return [masks[i] for i in kept_idx]


def _mask_dominates(k: np.ndarray, m: np.ndarray, keep: int) -> np.ndarray:
    """``D[i, j]``: mask ``k[i]`` dominates (or equals) mask ``m[j]``."""
    kk, mm = k[:, None], m[None, :]
    return ((kk & ~mm) | (mm & ~kk & keep)) == 0


class Tgba:
    """Generalized Büchi automaton: ``trans[i]`` are the transitions of state ``i``, 0 initial.

    ``acc_all`` is the mask of all acceptance bits (the U states of the VWAA). While it is
    built, a state whose transitions equal those of an earlier state is merged into it (the
    paper's on-the-fly simplification); :meth:`quotient` then merges bisimilar states.
    """

    def __init__(self, v: Vwaa) -> None:
        self._budget = _budget()
        self.v = v
        self.acc_all = v.final
        self._exits = {f: [(p, n, m) for p, n, m in v.delta[f] if not m >> f & 1]
                       for f in _bits(v.final)}
        self._exit_states = 0  # states some exit transition of a U state needs
        for ex in self._exits.values():
            for _, _, m in ex:
                self._exit_states |= m
        self._masks: list[int] = []
        self._index: dict[int, int] = {}
        self._alias: dict[int, int] = {}
        # memo tables: partial products are interned (equal lists are one object) so that the
        # product steps and the final acceptance pass are memoised on the object; states of
        # formulas like G(F a & F b & ...) then cost O(1) each instead of a full product
        self._partials: dict[int, tuple] = {}
        self._canon: dict[frozenset, tuple] = {}
        self._steps: dict[tuple[int, int], tuple] = {}
        self._done: dict[int, tuple] = {}
        first_by_done: dict[int, int] = {}
        by_sig: dict[frozenset, int] = {}
        raw: dict[int, list[TTrans]] = {}
        self._add(1 << v.root)
        k = 0
        while k < len(self._masks):
            self._budget.check_time()
            done = self._final(self._partial(self._masks[k]))
            same = first_by_done.get(id(done))
            if same is not None:  # literally the same transitions as an earlier state
                self._alias[k] = same
                k += 1
                continue
            first_by_done[id(done)] = k
            ts = [(p, n, self._find(self._add(m)), a) for p, n, m, a in done]
            sig = frozenset(ts)
            other = by_sig.get(sig)
            if other is None:
                by_sig[sig] = k
                raw[k] = ts
            else:
                self._alias[k] = other
            k += 1
        keep = sorted(raw)
        new = {q: i for i, q in enumerate(keep)}
        self.trans: list[list[TTrans]] = [
            sorted({(p, n, new[self._find(t)], a) for p, n, t, a in raw[q]}) for q in keep]

    def _find(self, i: int) -> int:
        while i in self._alias:
            i = self._alias[i]
        return i

    def _add(self, e: int) -> int:
        i = self._index.get(e)
        if i is None:
            i = len(self._masks)
            self._budget.states(i + 1, "generalized Büchi states")
            self._index[e] = i
            self._masks.append(e)
        return i

    def _intern(self, ts) -> tuple:
        key = frozenset(ts)
        out = self._canon.get(key)
        if out is None:
            out = self._canon[key] = tuple(ts)
        return out

    def _partial(self, e: int) -> tuple:
        """``⊗_{q∈e} δ(q)``, pruned and interned, memoised on the mask (``e`` minus its top state,
        then one product step, itself memoised on the interned operand)."""
        out = self._partials.get(e)
        if out is None:
            if not e:
                out = self._intern([(0, 0, 0)])
            else:
                top = e.bit_length() - 1
                rest = e ^ (1 << top)
                if not rest:
                    out = self._intern(self.v.delta[top])
                else:
                    left = self._partial(rest)
                    key = (id(left), top)
                    out = self._steps.get(key)
                    if out is None:
                        out = self._intern(self._prune_partial(product(left, self.v.delta[top])))
                        self._steps[key] = out
            self._partials[e] = out
        return out

    def _final(self, ts: tuple) -> tuple:
        """Acceptance marks of the completed products, dominated ones dropped; memoised on ``ts``."""
        done = self._done.get(id(ts))
        if done is None:
            final = self.acc_all
            out = []
            for p, n, m in ts:
                acc = final & ~m
                for f in _bits(final & m):
                    for bp, bn, bm in self._exits[f]:
                        if not (bp & ~p or bn & ~n or bm & ~m):
                            acc |= 1 << f
                            break
                out.append((p, n, m, acc))
            done = self._done[id(ts)] = tuple(_prune_acc(out))
        return done

    def _prune_partial(self, ts: list[tuple[int, int, int]]) -> list[tuple[int, int, int]]:
        """Drop partial products that every completion leaves dominated (same cube, a subset
        of the successors that differs only in states no exit transition needs)."""
        by_cube: dict[tuple[int, int], list[int]] = {}
        for p, n, m in ts:
            by_cube.setdefault((p, n), []).append(m)
        keep = self._exit_states
        out = []
        for (p, n), masks in by_cube.items():
            masks = sorted(set(masks), key=int.bit_count)
            if len(masks) > _BATCH and max(masks).bit_length() < 63 and keep.bit_length() < 63:
                out.extend((p, n, m) for m in _undominated_masks(masks, keep))
                continue
            kept: list[int] = []
            for m in masks:
                for k in kept:
                    if not (k & ~m) and not (m & ~k & keep):
                        break
                else:
                    kept.append(m)
            out.extend((p, n, m) for m in kept)
        return out

    def quotient(self) -> None:
        """Merge bisimilar states (same cubes, acceptance and target classes), in place."""
        n = len(self.trans)
        block = [0] * n
        count = 1
        while True:
            sigs: dict[frozenset, int] = {}
            new = [sigs.setdefault(frozenset((p, nn, block[t], a) for p, nn, t, a in ts), len(sigs))
                   for ts in self.trans]
            if len(sigs) == count:
                break
            block, count = new, len(sigs)
        if count == n:
            return
        first: dict[int, int] = {}
        for q in range(n):
            first.setdefault(block[q], q)
        order = sorted(first, key=lambda b: first[b])  # keeps the initial state first
        num = {b: i for i, b in enumerate(order)}
        self.trans = [sorted({(p, nn, num[block[t]], a) for p, nn, t, a in self.trans[first[b]]})
                      for b in order]


def build_tgba(v: Vwaa) -> Tgba:
    """The generalized Büchi automaton of a VWAA, from its root only, bisimulation-reduced."""
    g = Tgba(v)
    g.quotient()
    return g


def degeneralize(g: Tgba, *, reverse: bool = True, enter_accepting: bool = True):
    """State-based Büchi automaton of a TGBA with one counter per SCC.

    The counter of a component visits its relevant acceptance sets in decreasing (``reverse``)
    or increasing order of their U subformula; a component is entered at its accepting level
    (``enter_accepting``, as ltl2ba does) or at the level the entering transition reaches from
    0. All choices give the same language; the translator keeps the smallest result.

    Returns
    -------
    tuple
        ``(edges, accepting, levels, counters)``: ``edges[s]`` maps each target to its list
        of ``(pos, neg)`` cubes, ``accepting[s]`` is a bool and ``levels[s]`` the counter value
        of BA state ``s`` (state 0 is initial); ``counters`` is the largest number of
        acceptance sets a counter runs over (0: no counter, 1: the order cannot matter).
    """
    n = len(g.trans)
    comp = _tarjan(n, [[t[2] for t in ts] for ts in g.trans])
    missing: dict[int, int] = {}
    seen: dict[int, int] = {}
    for i, ts in enumerate(g.trans):
        c = comp[i]
        for p, nn, t, acc in ts:
            if comp[t] == c:
                missing[c] = missing.get(c, 0) | (g.acc_all & ~acc)
                seen[c] = seen.get(c, 0) | acc
    # components where some cycle sees every acceptance set; the others never accept
    accepting_sccs = {c for c in missing if seen[c] & g.acc_all == g.acc_all}
    step = -1 if reverse else 1
    order: dict[int, list[int]] = {c: list(_bits(missing[c]))[::step] for c in accepting_sccs}

    def kind(c: int) -> int:  # -1 rejecting, 0 all accepting, k > 0 counter over k sets
        if c not in accepting_sccs:
            return -1
        return len(order[c])

    def advance(c: int, level: int, acc: int) -> int:
        rel = order[c]
        k = len(rel)
        j = 0 if level >= k else level
        while j < k and acc >> rel[j] & 1:
            j += 1
        return j

    index: dict[tuple[int, int], int] = {}
    states: list[tuple[int, int]] = []
    edges: list[dict[int, list[tuple[int, int]]]] = []

    def add(key: tuple[int, int]) -> int:
        s = index.get(key)
        if s is None:
            s = len(states)
            index[key] = s
            states.append(key)
        return s

    limits = _budget()
    add((0, max(kind(comp[0]), 0) if enter_accepting else 0))
    k = 0
    while k < len(states):
        limits.states(len(states), "Büchi states")
        limits.edges(len(g.trans[states[k][0]]))
        e, level = states[k]
        c = comp[e]
        out: dict[int, list[tuple[int, int]]] = {}
        for p, nn, t, acc in g.trans[e]:
            ct = comp[t]
            kt = kind(ct)
            if kt <= 0:
                lt = 0
            elif ct == c:
                lt = advance(c, level, acc)
            else:
                lt = kt if enter_accepting else advance(ct, 0, acc)
            out.setdefault(add((t, lt)), []).append((p, nn))
        edges.append(out)
        k += 1
    accepting = []
    for e, level in states:
        kt = kind(comp[e])
        accepting.append(kt == 0 or (kt > 0 and level == kt))
    counters = max((len(rel) for rel in order.values()), default=0)
    return edges, accepting, [lv for _, lv in states], counters
