"""The task trackers of N envs as integer tables: a cache filled from the single env's Monitors.

A :class:`~ltl_envs.envs.monitor.Monitor` interns its tracker states (the verdicts) as small
ints and memoises ``(state, letter) -> verdict``. :class:`VerdictTable` holds that memo as numpy
arrays over the letters the vector env can produce (one column per letter), for one or more
trackers (one per task: :meth:`VerdictTable.add` gives a tracker its *slot*). A row is one
``(slot, tracker state)`` pair, so the row index alone says the task and its tracker state:
``next[row, column]`` is the successor row (−1 until first needed), and per row its reward and
termination (:func:`~ltl_envs.envs.progress.verdict_outcome`, the single env's rule), its flags,
its ``automaton``/``marks`` observation rows (:func:`~ltl_envs.envs.progress.verdict_arrays`)
and, with an encoder, its ``task`` observation (the single env's encoder called once per row).
A step of N envs with N different tasks is one fancy index; the few missing ``(row, column)``
pairs of a step are computed in Python by :meth:`Monitor.successor
<ltl_envs.envs.monitor.Monitor.successor>`, once each, so the tables and the single env read the
same transitions.

>>> from ltl_envs.logic.guards import TRUE_GUARD
>>> from ltl_envs.logic.buchi import Buchi
>>> from ltl_envs.envs.monitor import Monitor
>>> from ltl_envs.envs.progress import TaskRewards
>>> goal = Buchi(("goal",), [[(0, ((0, 1),)), (1, ((1, 0),))], [(1, TRUE_GUARD)]], [0], [1])
>>> t = VerdictTable(Monitor(goal), letters=[0b0, 0b1], rewards=TaskRewards(-1.0, 1.0, 1.0, 0.0), size=2)
>>> s = t.reset(np.array([0, 0]))            # σ_0 = {} in both envs
>>> s = t.advance(s, np.array([0, 1]))         # env 1 reaches goal
>>> t.reward[s].tolist(), t.terminal[s].tolist()
([0.0, 1.0], [False, True])
>>> never = Buchi(("goal",), [[(0, ((0, 1),))]], [0], [0])    # G !goal, a second task in slot 1
>>> t.add(Monitor(never))
1
>>> s = t.advance(t.reset(np.array([0, 0]), slots=np.array([0, 1])), np.array([1, 1]))
>>> t.terminal[s].tolist(), t.violation[s].tolist(), t.slot[s].tolist()
([True, True], [False, True], [0, 1])
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from ltl_envs.envs.progress import TaskRewards, verdict_arrays, verdict_outcome

__all__ = ["VerdictTable"]


class VerdictTable:
    """``(slot, verdict) × letter column -> (slot, verdict)`` of one or more monitors as arrays
    (module docstring).

    Parameters
    ----------
    monitor : Monitor
        The tracker of slot 0.
    letters : sequence of int
        The letter (mask over the monitors' propositions) of each column.
    rewards : TaskRewards
    size : int
        Length of the ``automaton``/``marks`` rows.
    encoder : callable, optional
        Slot 0's task encoder (``encoder(verdict) -> array``); with ``obs_space``.
    obs_space : gymnasium.spaces.Space, optional
        The ``task`` observation's space (shape and dtype of :attr:`task_obs`'s rows); None: no
        task observation.
    """

    def __init__(self, monitor: Any, letters: Sequence[int], rewards: TaskRewards, size: int,
                 encoder: Any = None, obs_space: Any = None) -> None:
        self.letters: list[int] = []
        self._columns: dict[int, int] = {}  # letter -> column
        self.rewards = rewards
        self.size = int(size)
        self.trackers: list[tuple[Any, Any]] = []  # (monitor, encoder) per slot
        self._rows: dict[tuple[int, int], int] = {}  # (slot, monitor's verdict index) -> row
        self._local: list[tuple[int, int]] = []  # row -> (slot, verdict index)
        self.starts = np.zeros(0, dtype=np.int64)  # slot -> the row of its pre-initial state Q_0
        self._obs_space = obs_space
        self.next = np.full((0, len(self.letters)), -1, dtype=np.int64)
        self.slot = np.zeros(0, dtype=np.int64)
        self.filled = np.zeros(0, dtype=bool)
        self.reward = np.zeros(0)
        self.terminal = np.zeros(0, dtype=bool)
        self.violation = np.zeros(0, dtype=bool)
        self.satisfied = np.zeros(0, dtype=bool)
        self.accepting = np.zeros(0, dtype=bool)
        self.auto = np.zeros((0, self.size), dtype=np.int8)
        self.marks = np.zeros((0, self.size), dtype=np.int8)
        self.task_obs = None if obs_space is None else np.zeros((0, *obs_space.shape), dtype=obs_space.dtype)
        self.add(monitor, encoder)
        for x in letters:  # the given letters are columns 0, 1, ... (a repeated letter gets no second column)
            self.column(x)

    def column(self, letter: int) -> int:
        """The column of ``letter``, added (its successors unknown) the first time it is asked for."""
        letter = int(letter)
        col = self._columns.get(letter)
        if col is None:
            col = self._columns[letter] = len(self.letters)
            self.letters.append(letter)
            self.next = np.concatenate([self.next, np.full((len(self.next), 1), -1, dtype=np.int64)], axis=1)
        return col

    @property
    def monitor(self) -> Any:
        """Slot 0's tracker."""
        return self.trackers[0][0]

    def add(self, monitor: Any, encoder: Any = None) -> int:
        """A new slot for ``monitor`` (and its task ``encoder``); returns the slot."""
        if (encoder is None) != (self._obs_space is None):
            raise ValueError("a VerdictTable with a task observation needs an encoder per tracker, and only then")
        slot = len(self.trackers)
        self.trackers.append((monitor, encoder))
        row = self._new_row(slot, 0)  # Q_0: read from; filled only if a step returns to it
        self.starts = np.append(self.starts, row)
        return slot

    def _new_row(self, slot: int, index: int) -> int:
        """A blank row for the slot's verdict ``index`` (filled by :meth:`_set` once the verdict is reached)."""
        row = len(self._local)
        self._rows[slot, index] = row
        self._local.append((slot, index))
        self._grow(row + 1)
        self.slot[row] = slot
        return row

    def _set(self, row: int, v: Any) -> None:
        """Row ``row``'s outcome, flags and observation parts from its verdict ``v``."""
        monitor, encoder = self.trackers[self._local[row][0]]
        self.reward[row], self.terminal[row] = verdict_outcome(self.rewards, v)
        self.violation[row], self.satisfied[row], self.accepting[row] = v.violation, v.satisfied, v.accepting
        self.auto[row], self.marks[row] = verdict_arrays(v, monitor, self.size)
        if encoder is not None:
            self.task_obs[row] = encoder(v)
        self.filled[row] = True

    def _grow(self, count: int) -> None:
        """Room for rows below ``count`` (rows not reached yet stay blank)."""
        have = len(self.reward)
        if count <= have:
            return
        add = max(count, 2 * have) - have
        self.next = np.concatenate([self.next, np.full((add, len(self.letters)), -1, dtype=np.int64)])
        self.slot = np.concatenate([self.slot, np.zeros(add, dtype=np.int64)])
        self.reward = np.concatenate([self.reward, np.zeros(add)])
        for name in ("filled", "terminal", "violation", "satisfied", "accepting"):
            setattr(self, name, np.concatenate([getattr(self, name), np.zeros(add, dtype=bool)]))
        self.auto = np.concatenate([self.auto, np.zeros((add, self.size), dtype=np.int8)])
        self.marks = np.concatenate([self.marks, np.zeros((add, self.size), dtype=np.int8)])
        if self.task_obs is not None:
            self.task_obs = np.concatenate([self.task_obs, np.zeros((add, *self.task_obs.shape[1:]),
                                                                    dtype=self.task_obs.dtype)])

    def _fill(self, rows: np.ndarray, cols: np.ndarray) -> None:
        """Compute the missing successors of the (row, column) pairs given, once per unique pair."""
        pairs = np.unique(np.stack([rows, cols], axis=1), axis=0)
        for r, c in pairs.tolist():
            if self.next[r, c] >= 0:
                continue
            slot, index = self._local[r]
            v = self.trackers[slot][0].successor(index, self.letters[c])
            row = self._rows.get((slot, v.index))
            if row is None:
                row = self._new_row(slot, v.index)
            if not self.filled[row]:
                self._set(row, v)
            self.next[r, c] = row

    def reset(self, cols: np.ndarray, slots: np.ndarray | None = None) -> np.ndarray:
        """The rows of σ_0 = the letters of ``cols`` (from each slot's pre-initial state; slot 0 by default)."""
        start = np.full(len(cols), self.starts[0]) if slots is None else self.starts[slots]
        return self.advance(start, cols)

    def advance(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """The successor row of each env: ``next[rows, cols]``, missing entries filled first."""
        out = self.next[rows, cols]
        miss = out < 0
        if miss.any():
            self._fill(rows[miss], cols[miss])
            out = self.next[rows, cols]
        return out
