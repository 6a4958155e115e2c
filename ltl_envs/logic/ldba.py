"""Limit-deterministic Büchi automata by semi-determinisation (Courcoubetis & Yannakakis 1995).

From a state-based Büchi automaton A = (Q, δ, I, F) over ``2^ap``, :func:`to_ldba` builds an
automaton with two parts:

- the *initial part*: the subset construction over the live states of A,
  S' = Post(S, σ) ∩ Live from S_0 = I ∩ Live; it never accepts;
- the *accepting part*: breakpoint components, deterministic. From an initial-part state S an
  ε-jump goes to ({q}, ∅) for a q ∈ S ∩ F (the *jump candidates* of S). A state (R, B) reads σ as
  R' = Post(R, σ) ∩ Live and B' = (Post(B, σ) ∪ R' ∩ F) ∩ R'; when B' = R' the step is a
  breakpoint (the target is accepting) and B' is reset to ∅.

Some choice of jumps gives infinitely many accepting visits on w iff w ∈ L(A): an accepting run of
A jumps at a late enough visit to F, after which every tracked state keeps being reached again
through F; conversely, infinitely many breakpoints give a run through F infinitely often (König's
lemma). The accepting part is deterministic, so the automaton is *limit-deterministic*: the only
nondeterminism is when (and where) to jump, the ε-choice an RL agent learns (the csrl approach).

Letters are tabulated (``delta[state, letter]``, letter = bitmask over ``ap``), so |ap| is bounded
(``max_ap``), and the number of states by ``max_states``; both raise
:class:`~ltl_envs.errors.ResourceLimitError`.

References
----------
[1] C. Courcoubetis, M. Yannakakis, "The complexity of probabilistic verification", JACM 42, 1995.
[2] S. Miyano, T. Hayashi, "Alternating finite automata on ω-words", TCS 32, 1984 (breakpoints).
[3] M. Guo, "Motion and Task Planning under LTL Specifications", KTH 2014, Def. 2.6 (Büchi automata).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ltl_envs.errors import ResourceLimitError

from .buchi import Buchi
from .ops import letter_classes

__all__ = ["Ldba", "to_ldba", "MAX_LDBA_STATES", "MAX_LDBA_AP"]

#: default state budget of :func:`to_ldba`
MAX_LDBA_STATES = 50_000
#: default bound on the propositions of :func:`to_ldba` (letters are tabulated)
MAX_LDBA_AP = 12


@dataclass(frozen=True)
class Ldba:
    """A limit-deterministic Büchi automaton with integer-indexed arrays.

    Attributes
    ----------
    ap : tuple of str
        Bit ``i`` of a letter is ``ap[i]``.
    delta : numpy.ndarray
        ``(n_states, 2**len(ap))`` int32: the successor of a state on a letter, ``-1`` when the
        letter leads nowhere (every continuation is rejected).
    jumps : tuple of numpy.ndarray
        ``jumps[s]``: the ε-jump targets of state ``s`` (int32, sorted by the Büchi state jumped
        to; empty outside the initial part). The env's jump action ``k ≥ 1`` takes ``jumps[s][k-1]``.
    accepting : numpy.ndarray
        Boolean, per state: entering it is an accepting visit.
    initial_part : numpy.ndarray
        Boolean, per state: the state belongs to the initial (subset) part.
    initial : int
        The initial state (always 0; the initial part's S_0, before any letter).
    names : tuple of str
        ``{S}`` for initial-part states, ``{R}/{B}`` (``!`` appended when accepting) for the others.
    tracked : tuple of frozenset
        The Büchi states a state tracks: S in the initial part, R in the accepting part.
    """

    ap: tuple[str, ...]
    delta: np.ndarray
    jumps: tuple[np.ndarray, ...]
    accepting: np.ndarray
    initial_part: np.ndarray
    initial: int
    names: tuple[str, ...]
    tracked: tuple[frozenset, ...] = ()

    @property
    def n_states(self) -> int:
        """Number of states of both parts."""
        return int(self.delta.shape[0])

    @property
    def max_jumps(self) -> int:
        """The largest number of jump candidates of a state (the size of the jump action, less one)."""
        return max((len(j) for j in self.jumps), default=0)


def _budget(what: str, limit: str, value: int, reached: int) -> ResourceLimitError:
    return ResourceLimitError(f"{what} exceeds {limit}={value} (reached {reached}); "
                              f"raise it with to_ldba(..., {limit}=...)",
                              limit=limit, value=value, reached=reached)


def to_ldba(buchi: Buchi, *, max_states: int = MAX_LDBA_STATES, max_ap: int = MAX_LDBA_AP) -> Ldba:
    """The semi-determinisation of ``buchi`` (module docstring).

    Raises
    ------
    ResourceLimitError
        More than ``max_states`` states, or more than ``max_ap`` propositions.

    Examples
    --------
    >>> from ltl_envs.logic.translate import translate
    >>> a = to_ldba(translate("F G p"))
    >>> s = a.delta[a.initial, 0b1]          # read p in the initial part
    >>> j = a.jumps[s][0]                    # jump: guess that p holds from now on
    >>> bool(a.accepting[a.delta[j, 0b1]]), int(a.delta[j, 0b0])
    (True, -1)
    """
    n_ap = len(buchi.ap)
    if n_ap > max_ap:
        raise _budget(f"the LDBA's letter table over {n_ap} propositions", "max_ap", max_ap, n_ap)
    n_letters = 1 << n_ap
    letters = np.arange(n_letters, dtype=np.int64)
    live, acc = buchi.live, buchi.accepting
    # keys: ("S", S) for the initial part, ("D", R, B, visit) for the accepting part
    start = ("S", frozenset(buchi.initial) & live)
    ids = {start: 0}
    order = [start]
    rows: list[np.ndarray] = []
    jumps: list[np.ndarray] = []

    def intern(key) -> int:
        j = ids.get(key)
        if j is None:
            if len(order) >= max_states:
                raise _budget(f"the LDBA of a {buchi.n_states}-state automaton", "max_states",
                              max_states, len(order) + 1)
            j = ids[key] = len(order)
            order.append(key)
        return j

    k = 0
    while k < len(order):
        key = order[k]
        k += 1
        tracked = key[1]
        row = np.full(n_letters, -1, dtype=np.int32)
        outs = [((q, t), g) for q in sorted(tracked) for t, g in buchi.edges[q] if t in live]
        for (pos, neg), _ in letter_classes(outs):
            r2 = buchi.step(tracked, pos) & live  # every letter of the class moves alike
            if not r2:
                continue
            if key[0] == "S":
                nxt = ("S", r2)
            else:
                b2 = (buchi.step(key[2], pos) | (r2 & acc)) & r2
                nxt = ("D", r2, frozenset(), True) if b2 == r2 else ("D", r2, frozenset(b2), False)
            row[(letters & pos == pos) & (letters & neg == 0)] = intern(nxt)
        rows.append(row)
        if key[0] == "S":
            jumps.append(np.array([intern(("D", frozenset({q}), frozenset(), False))
                                   for q in sorted(tracked & acc)], dtype=np.int32))
        else:
            jumps.append(np.zeros(0, dtype=np.int32))

    def name(key) -> str:
        s = "{" + ",".join(map(str, sorted(key[1]))) + "}"
        if key[0] == "S":
            return s
        return s + "/{" + ",".join(map(str, sorted(key[2]))) + "}" + ("!" if key[3] else "")

    return Ldba(
        ap=buchi.ap,
        delta=np.stack(rows) if rows else np.zeros((0, n_letters), dtype=np.int32),
        jumps=tuple(jumps),
        accepting=np.array([key[0] == "D" and key[3] for key in order], dtype=bool),
        initial_part=np.array([key[0] == "S" for key in order], dtype=bool),
        initial=0,
        names=tuple(name(key) for key in order),
        tracked=tuple(key[1] for key in order),
    )
