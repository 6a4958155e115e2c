"""Run tracking of a trace through a task's Büchi automaton: the env's reward signal.

The monitor reads one letter per time step, σ_0 at reset and σ_t after step t (the product of
thesis Def. 2.9 reads the label of the position being left), and tracks the set of automaton
states reachable after σ_0 … σ_t, restricted to live states (those with a non-empty language):

    S_0 = Post(Q_0, σ_0) ∩ Live,        S_t = Post(S_{t−1}, σ_t) ∩ Live.

From S_t it reports, per step, a :class:`Verdict`:

- ``violation``: S_t = ∅, a *bad prefix*: no continuation satisfies the task (exact, because every
  live state has a non-empty language);
- ``satisfied``: S_t holds a universal state (:attr:`Buchi.universal`), a *good prefix*: every
  continuation satisfies the task (co-safe tasks end here);
- ``accepting``: an accepting visit, the recurrence signal of Büchi acceptance.

Accepting visits and their exactness
------------------------------------
With ``tracking="subset"`` (DESIGN.md) a visit is S_t ∩ F ≠ ∅. This is the deterministic *subset
automaton* D over subsets of live states, Büchi-accepting where S ∩ F ≠ ∅. Every accepted word
visits such subsets infinitely often, so L(A) ⊆ L(D); the converse fails for many
nondeterministic automata: for ``F G p`` the word ``(p !p)^ω`` keeps ``{q0, q1}`` recurring, and for
the translator's ``G F a & G F b`` the word ``a b^ω`` does (once ``a`` is seen, the state waiting
for ``b`` stays in S_t, so every ``b`` counts). The signal is *exact* iff L(D) ⊆ L(φ), decided
once per task as the emptiness of D × A_¬φ.

With ``tracking="breakpoint"`` the monitor also tracks O_t ⊆ S_t, the states reached, since the
last breakpoint, by a run that visited F: O_t = (Post(O_{t−1}, σ_t) ∩ S_t) ∪ (S_t ∩ F). A visit
(a *breakpoint*) is O_t ⊇ P_t ≠ ∅, after which O_t = ∅ (the breakpoint idea of Miyano and
Hayashi); P_t is S_t without the states that another state of S_t directly simulates (their
runs are matched, visit for visit, by the simulating state's). This is exact for recurrence tasks
such as ``G F a & G F b`` where subset tracking is not. Its exactness is decided as
L(D) = L(φ): D × A_¬φ and A × ¬D both empty.

``tracking="auto"`` (default) uses subset tracking when it is exact, else breakpoint tracking
when that is exact, else subset tracking with ``exact=False``. ``exact`` is None when undecided
(no formula for a nondeterministic automaton). The constructions are bounded: more than
``max_states`` tracker states or ``max_product`` product nodes raise
:class:`~ltl_envs.errors.ResourceLimitError` naming the keyword that raises the budget.

Hot path: tracker states are interned as small ints and ``(state, letter) -> Verdict`` is
memoised, so after warm-up :meth:`Monitor.advance` is one dictionary lookup. Letters are ``int``
bitmasks over the *monitor's* proposition order (the scenario's), remapped to the automaton's
``ap`` on a miss.

References
----------
[1] M. Guo, "Motion and Task Planning under LTL Specifications", KTH 2014, Def. 2.6, 2.9.
[2] S. Miyano, T. Hayashi, "Alternating finite automata on ω-words", TCS 32, 1984.
[3] F. Somenzi, R. Bloem, "Efficient Büchi automata from LTL formulae", CAV 2000 (direct simulation).
"""

from __future__ import annotations

from typing import Iterable, NamedTuple, Sequence

import numpy as np

from ltl_envs.errors import ResourceLimitError, UnknownPropositionError
from ltl_envs.logic.buchi import Buchi
from ltl_envs.logic.formula import Formula
from ltl_envs.logic.ops import MAX_PRODUCT, ProductGraph, has_fair_cycle, letter_classes, product_graph

__all__ = ["Monitor", "Verdict", "TRACKINGS", "subset_automaton", "tracking_automaton",
           "tracking_exactness", "subset_exactness", "MAX_STATES", "MAX_PRODUCT"]

#: default state budget of the tracker (:func:`tracking_automaton`, and the states a monitor interns)
MAX_STATES = 50_000
#: accepting-visit constructions (see the module docstring)
TRACKINGS = ("subset", "breakpoint")


class Verdict(NamedTuple):
    """What one letter did to the tracked state set S_t.

    Attributes
    ----------
    states : frozenset[int]
        S_t, the live automaton states reachable after the trace so far.
    violation : bool
        S_t = ∅: a bad prefix, no continuation satisfies the task.
    satisfied : bool
        S_t contains a universal state: a good prefix, every continuation satisfies the task.
    accepting : bool
        An accepting visit: S_t ∩ F ≠ ∅ (subset tracking) or a breakpoint (breakpoint tracking).
    index : int
        The tracker state interned as a small int (stable for the monitor's lifetime).
    """

    states: frozenset
    violation: bool
    satisfied: bool
    accepting: bool
    index: int


_EMPTY: frozenset = frozenset()


# ---- the tracker: one deterministic step on (S, O, visit) keys ---------------------------------
class _Tracker:
    """The deterministic step of a tracking mode over keys ``(S, O, visit)``."""

    def __init__(self, buchi: Buchi, tracking: str) -> None:
        if tracking not in TRACKINGS:
            raise ValueError(f"tracking must be one of {TRACKINGS}, got {tracking!r}")
        self.buchi = buchi
        self.tracking = tracking
        self.live = buchi.live
        self.accepting = buchi.accepting
        self.start = (frozenset(buchi.initial), _EMPTY, False)
        self._prune_cache: dict[frozenset, frozenset] = {}
        self._sim = _direct_simulation(buchi) if tracking == "breakpoint" else None

    def prune(self, s: frozenset) -> frozenset:
        """S without the states another state of S strictly simulates (one per equivalence class)."""
        out = self._prune_cache.get(s)
        if out is None:
            sim = self._sim
            keep = []
            for q in sorted(s):
                dominated = any(r != q and (q, r) in sim and ((r, q) not in sim or r < q) for r in s)
                if not dominated:
                    keep.append(q)
            out = self._prune_cache[s] = frozenset(keep)
        return out

    def step(self, key: tuple, amask: int) -> tuple:
        s, o, _ = key
        buchi, live = self.buchi, self.live
        s2 = buchi.step(s, amask) & live
        if self.tracking == "subset":
            return (s2, _EMPTY, bool(s2 & self.accepting))
        # marks flow along every tracked run; only the unpruned states must carry one
        o2 = (buchi.step(o, amask) & s2) | (s2 & self.accepting)
        p2 = self.prune(s2)
        if p2 and o2 >= p2:
            return (s2, _EMPTY, True)
        return (s2, frozenset(o2), False)


def _direct_simulation(buchi: Buchi) -> frozenset:
    """Pairs ``(q, r)`` with r directly simulating q (greatest fixpoint, over live states).

    r simulates q when q ∈ F implies r ∈ F and every move of q on a letter is matched by a move
    of r on the same letter into a state simulating q's target; then L(q) ⊆ L(r).
    """
    live = sorted(buchi.live)
    acc = buchi.accepting
    edges = {q: [(t, g) for t, g in buchi.edges[q] if t in buchi.live] for q in live}
    rel = {(q, r) for q in live for r in live if q not in acc or r in acc}
    # the letters that matter for a pair: a partition of the pair's guards into constant cubes
    leaves: dict[tuple[int, int], list] = {}
    for q, r in rel:
        tagged = [((0, t), g) for t, g in edges[q]] + [((1, t), g) for t, g in edges[r]]
        leaves[(q, r)] = [([t for side, t in targets if side == 0], [t for side, t in targets if side == 1])
                          for _, targets in letter_classes(tagged)]
    changed = True
    while changed:
        changed = False
        for pair in sorted(rel):
            for qs, rs in leaves[pair]:
                if any(not any((q2, r2) in rel for r2 in rs) for q2 in qs):
                    rel.discard(pair)
                    changed = True
                    break
    return frozenset(rel)


class Monitor:
    """Tracks S_t ⊆ Q for a trace of labels (see the module docstring).

    Parameters
    ----------
    buchi : Buchi
        The task automaton.
    propositions : sequence of str, optional
        The order of the bits of the letters passed to :meth:`reset` / :meth:`advance`
        (the scenario's propositions). Defaults to ``buchi.ap``. Every proposition of
        ``buchi.ap`` must be among them.
    formula : Formula or str, optional
        The task, for the exactness test; defaults to ``buchi.formula``.
    tracking : {"auto", "subset", "breakpoint"}
        How accepting visits are detected (module docstring).
    exact : bool or None, optional
        Skip the exactness test and use this value (then ``"auto"`` tracking means ``"subset"``).
    max_states : int
        State budget of the tracker: of the automaton D the exactness test builds, and of the
        tracker states the monitor interns while running (at most those of D, plus ∅).
    max_product : int
        Node budget of each product graph of the exactness test.

    Raises
    ------
    ResourceLimitError
        A budget is exceeded (``limit`` names it: ``"max_states"`` or ``"max_product"``).

    Attributes
    ----------
    exact : bool or None
        Whether accepting visits are an exact Büchi signal (see :func:`tracking_exactness`).
    tracking : str
        The construction in use, ``"subset"`` or ``"breakpoint"``.

    Examples
    --------
    >>> from ltl_envs.logic.guards import TRUE_GUARD
    >>> goal = Buchi(("goal",), [[(0, ((0, 1),)), (1, ((1, 0),))], [(1, TRUE_GUARD)]], [0], [1])
    >>> m = Monitor(goal, ("door", "goal"))       # letters are masks over (door, goal)
    >>> m.reset(0b01).satisfied, m.advance(0b10).satisfied
    (False, True)
    >>> m.exact, m.tracking
    (True, 'subset')
    """

    def __init__(
        self,
        buchi: Buchi,
        propositions: Sequence[str] | None = None,
        *,
        formula: Formula | str | None = None,
        tracking: str = "auto",
        exact: bool | None | str = "auto",
        max_states: int = MAX_STATES,
        max_product: int = MAX_PRODUCT,
    ) -> None:
        self.buchi = buchi
        self.propositions: tuple[str, ...] = tuple(buchi.ap if propositions is None else propositions)
        index = {p: i for i, p in enumerate(self.propositions)}
        self._index = index
        missing = [p for p in buchi.ap if p not in index]
        if missing:
            import difflib

            hint = difflib.get_close_matches(missing[0], self.propositions, n=1)
            extra = f"; did you mean {hint[0]!r}?" if hint else ""
            raise UnknownPropositionError(
                f"the automaton uses {missing[0]!r}, which is not one of the propositions "
                f"{self.propositions}{extra}")
        if tracking not in ("auto",) + TRACKINGS:
            raise ValueError(f"tracking must be 'auto' or one of {TRACKINGS}, got {tracking!r}")
        if exact == "auto":
            if tracking == "auto":
                tracking, exact = _choose_tracking(buchi, formula, max_states, max_product)
            else:
                exact = tracking_exactness(buchi, formula, tracking=tracking, max_states=max_states,
                                           max_product=max_product)
        elif tracking == "auto":
            tracking = "subset"
        self.exact: bool | None = exact
        self.tracking: str = tracking
        self._tracker = _Tracker(buchi, tracking)
        # (scenario bit, automaton bit) pairs for remapping letters on a cache miss
        self._bitmap = tuple((1 << index[p], 1 << k) for k, p in enumerate(buchi.ap))
        self._identity = self.propositions == buchi.ap
        self._universal = buchi.universal
        # interned tracker states; index 0 is the pre-initial state (Q_0)
        self._ids: dict[tuple, int] = {}
        self._keys: list[tuple] = []
        self._verdicts: list[Verdict] = []
        self._next: list[dict[int, Verdict]] = []
        self._max_states = max_states
        self._pre = self._intern(self._tracker.start)
        self._current: Verdict = self._pre

    # ---- interning --------------------------------------------------------------------------
    def _intern(self, key: tuple) -> Verdict:
        i = self._ids.get(key)
        if i is not None:
            return self._verdicts[i]
        i = len(self._verdicts)
        if i > self._max_states:  # D's states, plus ∅
            raise _budget_error(f"the {self.tracking} tracker of a {self.buchi.n_states}-state automaton",
                                "max_states", self._max_states, i + 1)
        self._ids[key] = i
        states = key[0]
        v = Verdict(states, not states, bool(states & self._universal), key[2], i)
        self._keys.append(key)
        self._verdicts.append(v)
        self._next.append({})
        return v

    def letter(self, label: int | Iterable[str]) -> int:
        """The letter (mask over :attr:`propositions`) of a label given as a mask or a set."""
        if isinstance(label, (int, np.integer)):
            return int(label)
        if isinstance(label, str):
            raise TypeError(f"a label is a set of propositions, not the string {label!r}")
        mask = 0
        for p in label:
            i = self._index.get(p)
            if i is None:
                raise UnknownPropositionError(
                    f"label proposition {p!r} is not one of the monitor's propositions {self.propositions}")
            mask |= 1 << i
        return mask

    def _to_buchi_mask(self, mask: int) -> int:
        if self._identity:
            return mask
        out = 0
        for sbit, abit in self._bitmap:
            if mask & sbit:
                out |= abit
        return out

    def _transition(self, src: Verdict, mask: int) -> Verdict:
        """Compute (and memoise) the verdict after reading ``mask`` from ``src``."""
        key = self._tracker.step(self._keys[src.index], self._to_buchi_mask(mask))
        v = self._intern(key)
        self._next[src.index][mask] = v
        return v

    # ---- API ---------------------------------------------------------------------------------
    def reset(self, label: int | Iterable[str]) -> Verdict:
        """Start a trace with σ_0: S_0 = Post(Q_0, σ_0) ∩ Live."""
        self._current = self._pre
        return self.advance(label)

    def advance(self, label: int | Iterable[str]) -> Verdict:
        """Read the next letter: S_t = Post(S_{t−1}, σ_t) ∩ Live."""
        try:
            v = self._next[self._current.index][label]
        except (KeyError, TypeError):
            if type(label) is not int:
                label = self.letter(label)
            v = self._next[self._current.index].get(label) or self._transition(self._current, label)
        self._current = v
        return v

    @property
    def verdict(self) -> Verdict:
        """The verdict of the last letter read (before :meth:`reset`: the pre-initial set Q_0)."""
        return self._current

    @property
    def states(self) -> frozenset:
        """S_t."""
        return self._current.states

    def marks(self, verdict: Verdict | None = None) -> frozenset:
        """O_t of breakpoint tracking (states whose run visited F since the last visit); ∅ under
        subset tracking. With ``verdict`` (one this monitor returned): that step's O."""
        v = self._current if verdict is None else verdict
        return self._keys[v.index][1]

    @property
    def n_tracked(self) -> int:
        """Number of distinct tracker states interned so far (the pre-initial one included)."""
        return len(self._verdicts)

    def __repr__(self) -> str:
        return (f"Monitor(states={sorted(self.states)}, |Q|={self.buchi.n_states}, "
                f"tracking={self.tracking!r}, exact={self.exact})")


# ---- tracker automata and the exactness test ---------------------------------------------------
def _budget_error(what: str, limit: str, value: int, reached: int) -> ResourceLimitError:
    return ResourceLimitError(
        f"{what} exceeds {limit}={value} (reached {reached}); raise it with Monitor(..., {limit}=...) "
        f"or skip the exactness test with Monitor(..., exact=None)",
        limit=limit, value=value, reached=reached)


def tracking_automaton(buchi: Buchi, tracking: str = "subset", *, max_states: int = MAX_STATES) -> Buchi:
    """The monitor's deterministic tracker D as a :class:`Buchi`.

    State 0 is the pre-initial state (Q_0); the others are the reachable tracker states with a
    non-empty S (∅ is a rejecting sink and is left out); D accepts at accepting visits. With
    ``tracking="subset"`` this is the subset automaton (S' = Post(S, σ) ∩ Live, accepting where
    S ∩ F ≠ ∅). State names list S (and O for breakpoint tracking).

    D's edges are the tracker's own step (:meth:`_Tracker.step`, the monitor's hot-path function)
    applied to one letter of each class of :func:`~ltl_envs.logic.ops.letter_classes`. A step is a
    function of which transitions leaving S are enabled: for subset tracking of the set of live
    targets, for breakpoint tracking of the ``(source, target)`` pairs, since the marks O follow
    individual transitions. The classes are taken over exactly those tags, so every letter of a
    class moves the tracker alike, and D is the monitor by construction.

    Raises
    ------
    ResourceLimitError
        When D has more than ``max_states`` states (``limit="max_states"``).
    """
    return _tracker_dfa(buchi, tracking, max_states, complete=False)


def _tracker_dfa(buchi: Buchi, tracking: str, max_states: int, *, complete: bool) -> Buchi:
    """:func:`tracking_automaton`; with ``complete`` the ∅ state is kept as a rejecting sink
    (reading every letter), so D is complete as well as deterministic."""
    tracker = _Tracker(buchi, tracking)
    by_pair = tracking != "subset"
    live = tracker.live
    ids = {tracker.start: 0}
    order = [tracker.start]
    edges: list[list] = []
    k = 0
    while k < len(order):
        key = order[k]
        k += 1
        outs = [((q, t) if by_pair else t, g) for q in sorted(key[0]) for t, g in buchi.edges[q] if t in live]
        row = []
        for cube, _ in letter_classes(outs):
            nxt = tracker.step(key, cube[0])  # every letter of the class moves alike
            if not nxt[0] and not complete:
                continue
            j = ids.get(nxt)
            if j is None:
                if len(order) >= max_states + complete:
                    raise _budget_error(f"the {tracking} tracker of a {buchi.n_states}-state automaton",
                                        "max_states", max_states, len(order) + 1 - complete)
                j = ids[nxt] = len(order)
                order.append(nxt)
            row.append((j, (cube,)))
        edges.append(row)
    acc = [i for i, key in enumerate(order) if key[2]]

    def name(key) -> str:
        s = "{" + ",".join(map(str, sorted(key[0]))) + "}"
        return s if tracking == "subset" else s + "/{" + ",".join(map(str, sorted(key[1]))) + "}"

    return Buchi(buchi.ap, edges, [0], acc, names=[name(key) for key in order])


def subset_automaton(buchi: Buchi, *, max_states: int = MAX_STATES) -> Buchi:
    """The subset automaton of DESIGN.md: :func:`tracking_automaton` with ``tracking="subset"``."""
    return tracking_automaton(buchi, "subset", max_states=max_states)


def _product(a: Buchi, b: Buchi, max_product: int, complete_b: bool = False) -> ProductGraph:
    try:
        return product_graph(a, b, complete_b=complete_b, max_states=max_product)
    except ResourceLimitError as e:
        raise _budget_error(f"the exactness test's product of a {a.n_states}-state and a "
                            f"{b.n_states}-state automaton", "max_product", max_product,
                            int(e.reached or 0)) from None


def _included_in(d: Buchi, neg: Buchi, max_product: int) -> bool:
    """L(d) ∩ L(neg) = ∅: no cycle of the product visiting F_d and F_neg (two acceptance sets)."""
    p = _product(d, neg, max_product)
    return not has_fair_cycle(p.graph, [p.accepting(0, d), p.accepting(1, neg)])


def _covers(a: Buchi, d: Buchi, max_product: int) -> bool:
    """L(a) ⊆ L(d) for a complete deterministic ``d``: no cycle of a × d visiting F_a on which d
    stops visiting F_d (Inf(F_a) ∧ Fin(F_d) empty)."""
    p = _product(a, d, max_product)
    return not has_fair_cycle(p.graph, [p.accepting(0, a)], avoid=p.accepting(1, d))


_EXACT_CACHE: dict[tuple, bool | None] = {}


def tracking_exactness(buchi: Buchi, formula: Formula | str | None = None, *, tracking: str = "subset",
                       max_states: int = MAX_STATES, max_product: int = MAX_PRODUCT) -> bool | None:
    """Whether accepting visits of ``tracking`` are an exact Büchi signal for ``formula``.

    Exact means L(D) = L(φ) for the tracker automaton D (:func:`tracking_automaton`): D × A_¬φ
    empty (A_¬φ = ``translate(formula.negate())``; a product with two acceptance sets, so no
    degeneralisation) and no accepting cycle of A × D on which D stops accepting (A = ``buchi``,
    D deterministic, so this is L(A) ⊆ L(D) without complementing an NBA), both decided by
    :func:`~ltl_envs.logic.ops.has_fair_cycle` on a :func:`~ltl_envs.logic.ops.product_graph`.
    Subset tracking always has L(A) ⊆ L(D), so only the first test runs, and deterministic
    automata are exact under it without a formula. None when the formula is needed and unknown.
    Cached per (formula, automaton, tracking).

    Raises
    ------
    ResourceLimitError
        D has more than ``max_states`` states or a product more than ``max_product`` nodes.
    """
    if formula is None:
        formula = buchi.formula
    key = (str(formula) if formula is not None else None, buchi.ap, buchi.edges,
           buchi.initial, buchi.accepting, tracking)
    if key in _EXACT_CACHE:
        return _EXACT_CACHE[key]
    result: bool | None
    if tracking == "subset" and buchi.is_deterministic:
        result = True  # D is the automaton itself
    elif formula is None:
        result = None
    else:
        # D with its ∅ sink: complete, for _covers; the sink never accepts, so _included_in agrees
        d = _tracker_dfa(buchi, tracking, max_states, complete=True)
        from ltl_envs.logic import parse, translate

        if isinstance(formula, str):
            formula = parse(formula)
        if tracking != "subset" and not d.accepting and not buchi.is_empty:
            result = False  # no visit ever, yet some word is accepted
        else:
            result = _included_in(d, translate(formula.negate()), max_product)
            if result and tracking != "subset":
                result = _covers(buchi, d, max_product)
    _EXACT_CACHE[key] = result
    return result


def subset_exactness(buchi: Buchi, formula: Formula | str | None = None, *,
                     max_states: int = MAX_STATES, max_product: int = MAX_PRODUCT) -> bool | None:
    """:func:`tracking_exactness` of subset tracking (DESIGN.md)."""
    return tracking_exactness(buchi, formula, tracking="subset", max_states=max_states,
                              max_product=max_product)


def _choose_tracking(buchi: Buchi, formula, max_states: int, max_product: int) -> tuple[str, bool | None]:
    """Subset tracking if exact, else breakpoint tracking if exact, else subset (inexact)."""
    sub = tracking_exactness(buchi, formula, tracking="subset", max_states=max_states, max_product=max_product)
    if sub:
        return "subset", True
    bp = tracking_exactness(buchi, formula, tracking="breakpoint", max_states=max_states,
                            max_product=max_product)
    if bp:
        return "breakpoint", True
    return "subset", (None if sub is None or bp is None else False)
