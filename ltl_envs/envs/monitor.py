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
last breakpoint, by a run that visited F without leaving its SCC (Post_∈ follows only the edges
inside the source's SCC): O_t = (Post_∈(O_{t−1}, σ_t) ∪ (Post_∈(S_{t−1}, σ_t) ∩ F)) ∩ S_t. A visit
(a *breakpoint*) is O_t ⊇ P_t ≠ ∅, after which O_t = ∅ (the breakpoint idea of Miyano and
Hayashi); P_t is S_t without the states that another state of S_t directly simulates (their
runs are matched, visit for visit, by the simulating state's) and without the states whose SCC
holds no accepting cycle (a run that stays there never accepts; for PickDrop's
``F (drop_a & F drop_b) & G F photo`` the state still waiting for ``drop_b``). Marks do not cross
SCCs, so a run that keeps entering the accepting SCC afresh does not count as a visit. This is
exact for recurrence tasks such as ``G F a & G F b`` where subset tracking is not. Its exactness
is decided as L(D) = L(φ): D × A_¬φ and A × ¬D both empty, so the rule is checked per task and
the flag never relies on it being right.

``tracking="auto"`` (default) uses subset tracking when it is exact, else breakpoint tracking
when that is exact, else subset tracking with ``exact=False``. ``exact`` is None when undecided
(no formula for a nondeterministic automaton, or the test ran past ``timeout``; see
:attr:`Monitor.exact_reason`). The constructions are bounded: more than ``max_states`` tracker
states or ``max_product`` product nodes raise :class:`~ltl_envs.errors.ResourceLimitError`
naming the keyword that raises the budget; the test's running time is bounded by ``timeout``
(default 10 s), past which the monitor falls back to ``exact=None`` with a warning.

The tracker's step is :class:`~ltl_envs.envs.tracker.Tracker`; the exactness test, an offline
analysis on tabulated letter classes, is :mod:`ltl_envs.envs.exactness`
(:func:`~ltl_envs.envs.exactness.tracking_exactness`, :func:`~ltl_envs.envs.exactness.tracker_table`).

Hot path: tracker states are interned as small ints and ``(state, letter) -> Verdict`` is
memoised, so after warm-up :meth:`Monitor.advance` is one dictionary lookup. Letters are ``int``
bitmasks over the *monitor's* proposition order (the scenario's), remapped to the automaton's
``ap`` on a miss by :class:`~ltl_envs.envs.letters.Letters` (shared with the LDBA tracker).

References
----------
[1] M. Guo, "Motion and Task Planning under LTL Specifications", KTH 2014, Def. 2.6, 2.9.
[2] S. Miyano, T. Hayashi, "Alternating finite automata on ω-words", TCS 32, 1984.
[3] F. Somenzi, R. Bloem, "Efficient Büchi automata from LTL formulae", CAV 2000 (direct simulation).
"""

from __future__ import annotations

import warnings
from typing import Iterable, NamedTuple, Sequence

# the offline exactness analysis lives in ltl_envs.envs.exactness; its public names stay importable here
from ltl_envs.envs.exactness import (MAX_TABLE, TrackerTable, choose_tracking, subset_automaton, subset_exactness,
                                     tracker_table, tracking_automaton, tracking_exactness)
from ltl_envs.envs.letters import Letters
from ltl_envs.envs.tracker import MAX_STATES, TRACKINGS, Tracker, budget_error
from ltl_envs.errors import ParameterError, ResourceLimitError
from ltl_envs.logic.buchi import Buchi
from ltl_envs.logic.formula import Formula
from ltl_envs.logic.ops import MAX_PRODUCT

__all__ = ["Monitor", "Verdict", "TRACKINGS", "TrackerTable", "tracker_table", "subset_automaton",
           "tracking_automaton", "tracking_exactness", "subset_exactness", "MAX_STATES", "MAX_PRODUCT",
           "TIMEOUT", "MAX_TABLE", "UNDECIDED_LIMITS"]

#: default time budget (seconds) of the exactness decision of :class:`Monitor`
TIMEOUT = 10.0
#: limits past which :class:`Monitor` leaves its exactness undecided instead of raising
UNDECIDED_LIMITS = ("timeout", "max_classes", "max_table", "negated_task")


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
    timeout : float or None
        Seconds the exactness test (tracker construction, simulation, products) may take,
        default :data:`TIMEOUT` (10 s); None: no limit. Past it the monitor still constructs,
        with ``exact=None`` (undecided: never a wrong True/False), subset tracking (or the
        ``tracking`` asked for), the reason in :attr:`exact_reason` and a ``RuntimeWarning``: a
        large but legitimate task still gives a working env. The same holds when the test's
        letter classes exceed :data:`~ltl_envs.logic.ops.MAX_CLASSES` or its tracker table
        :data:`~ltl_envs.envs.exactness.MAX_TABLE` cells (memory bounds of the tabulation, :data:`UNDECIDED_LIMITS`).

    Raises
    ------
    ResourceLimitError
        A state budget is exceeded (``limit`` names it: ``"max_states"`` or ``"max_product"``).

    Attributes
    ----------
    exact : bool or None
        Whether accepting visits are an exact Büchi signal (see :func:`~ltl_envs.envs.exactness.tracking_exactness`);
        None when undecided.
    exact_reason : str or None
        Why ``exact`` is None (timeout, no formula, or ``exact=None`` passed); None otherwise.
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
        timeout: float | None = TIMEOUT,
    ) -> None:
        self.buchi = buchi
        self._letters = Letters(buchi.ap, propositions, owner="monitor")
        self.propositions: tuple[str, ...] = self._letters.propositions
        if tracking not in ("auto",) + TRACKINGS:
            raise ParameterError(f"tracking must be 'auto' or one of {TRACKINGS}, got {tracking!r}")
        if timeout is not None and not (isinstance(timeout, (int, float)) and timeout >= 0):
            raise ParameterError(f"timeout must be a number of seconds >= 0 or None, got {timeout!r}")
        self.exact_reason: str | None = None
        explicit = exact
        if exact == "auto":
            try:
                if tracking == "auto":
                    tracking, exact = choose_tracking(buchi, formula, max_states, max_product, timeout)
                else:
                    exact = tracking_exactness(buchi, formula, tracking=tracking, max_states=max_states,
                                               max_product=max_product, timeout=timeout)
            except ResourceLimitError as e:
                if e.limit not in UNDECIDED_LIMITS:
                    raise
                tracking = "subset" if tracking == "auto" else tracking
                exact = None
                if e.limit == "timeout":
                    self.exact_reason = (f"the exactness test did not finish within timeout={timeout} s; "
                                         f"raise it with timeout=... (None: no limit)")
                else:
                    self.exact_reason = f"the exactness test is too large to decide: {e}"
                warnings.warn(f"Monitor: {self.exact_reason}; info['exact'] is None (undecided) and "
                              f"{tracking} tracking is used", RuntimeWarning, stacklevel=2)
        elif tracking == "auto":
            tracking = "subset"
        if exact is None and self.exact_reason is None:
            self.exact_reason = ("no formula for a nondeterministic automaton" if explicit == "auto"
                                 else "exact=None was passed")
        self.exact: bool | None = exact
        self.tracking: str = tracking
        self._tracker = Tracker(buchi, tracking)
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
            raise budget_error(f"the {self.tracking} tracker of a {self.buchi.n_states}-state automaton",
                                "max_states", self._max_states, i + 1)
        self._ids[key] = i
        states = key[0]
        v = Verdict(states, not states, bool(states & self._universal), key[2], i)
        self._keys.append(key)
        self._verdicts.append(v)
        self._next.append({})
        return v

    def letter(self, label: int | Iterable[str]) -> int:
        """The letter (mask over :attr:`propositions`) of a label given as a mask or a set
        (:meth:`Letters.letter <ltl_envs.envs.letters.Letters.letter>`)."""
        return self._letters.letter(label)

    def automaton_letter(self, letter: int) -> int:
        """The automaton's letter (mask over ``buchi.ap``) of a letter over :attr:`propositions`."""
        return self._letters.automaton(letter)

    def _transition(self, src: Verdict, mask: int) -> Verdict:
        """Compute (and memoise) the verdict after reading ``mask`` from ``src``."""
        key = self._tracker.step(self._keys[src.index], self._letters.automaton(mask))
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

    def successor(self, index: int, letter: int) -> Verdict:
        """The verdict after reading ``letter`` (an int mask) from the tracker state interned as
        ``index`` (0: the pre-initial Q_0, so ``successor(0, σ_0)`` is :meth:`reset`'s), without
        moving the monitor: the same memo :meth:`advance` reads and fills (the vector env's tables
        are filled from it, :mod:`ltl_envs.envs.vector`)."""
        hit = self._next[index].get(letter)
        return hit if hit is not None else self._transition(self._verdicts[index], letter)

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
