"""The task tracker of N envs as integer tables: a cache filled from the single env's Monitor.

A :class:`~ltl_envs.envs.monitor.Monitor` interns its tracker states (the verdicts) as small
ints and memoises ``(state, letter) -> verdict``. :class:`VerdictTable` holds that memo as numpy
arrays over the letters the vector env can produce (one column per letter): ``next[state,
column]`` is the interned successor (−1 until first needed), and per verdict its reward and
termination (:func:`~ltl_envs.envs.progress.verdict_outcome`, the single env's rule), its flags
and its ``automaton``/``marks`` observation rows (:func:`~ltl_envs.envs.progress.verdict_arrays`).
A step of N envs is one fancy index; the few missing ``(state, column)`` pairs of a step are
computed in Python by :meth:`Monitor.successor <ltl_envs.envs.monitor.Monitor.successor>`, once
each, so the tables and the single env read the same transitions.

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
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from ltl_envs.envs.progress import TaskRewards, verdict_arrays, verdict_outcome

__all__ = ["VerdictTable"]


class VerdictTable:
    """``(verdict, letter column) -> verdict`` of ``monitor`` as arrays (module docstring).

    Parameters
    ----------
    monitor : Monitor
        The tracker (its interned verdict indices index the tables).
    letters : sequence of int
        The letter (mask over the monitor's propositions) of each column.
    rewards : TaskRewards
    size : int
        Length of the ``automaton``/``marks`` rows.
    """

    def __init__(self, monitor: Any, letters: Sequence[int], rewards: TaskRewards, size: int) -> None:
        self.monitor = monitor
        self.letters = [int(x) for x in letters]
        self.rewards = rewards
        self.size = int(size)
        self.next = np.full((0, len(self.letters)), -1, dtype=np.int64)
        self.reward = np.zeros(0)
        self.terminal = np.zeros(0, dtype=bool)
        self.violation = np.zeros(0, dtype=bool)
        self.satisfied = np.zeros(0, dtype=bool)
        self.accepting = np.zeros(0, dtype=bool)
        self.auto = np.zeros((0, self.size), dtype=np.int8)
        self.marks = np.zeros((0, self.size), dtype=np.int8)
        self._grow(1)  # row 0: the pre-initial state Q_0, only ever read from

    def _grow(self, count: int) -> None:
        """Room for verdict indices below ``count`` (rows of verdicts not reached yet stay blank)."""
        have = len(self.reward)
        if count <= have:
            return
        add = max(count, 2 * have) - have
        self.next = np.concatenate([self.next, np.full((add, len(self.letters)), -1, dtype=np.int64)])
        self.reward = np.concatenate([self.reward, np.zeros(add)])
        for name in ("terminal", "violation", "satisfied", "accepting"):
            setattr(self, name, np.concatenate([getattr(self, name), np.zeros(add, dtype=bool)]))
        self.auto = np.concatenate([self.auto, np.zeros((add, self.size), dtype=np.int8)])
        self.marks = np.concatenate([self.marks, np.zeros((add, self.size), dtype=np.int8)])

    def _fill(self, states: np.ndarray, cols: np.ndarray) -> None:
        """Compute the missing successors of the (state, column) pairs given, once per unique pair."""
        pairs = np.unique(np.stack([states, cols], axis=1), axis=0)
        for s, c in pairs.tolist():
            if self.next[s, c] >= 0:
                continue
            v = self.monitor.successor(s, self.letters[c])
            i = v.index
            self._grow(i + 1)
            self.reward[i], self.terminal[i] = verdict_outcome(self.rewards, v)
            self.violation[i], self.satisfied[i], self.accepting[i] = v.violation, v.satisfied, v.accepting
            self.auto[i], self.marks[i] = verdict_arrays(v, self.monitor, self.size)
            self.next[s, c] = i

    def reset(self, cols: np.ndarray) -> np.ndarray:
        """The verdicts of σ_0 = the letters of ``cols`` (from the pre-initial state 0)."""
        return self.advance(np.zeros(len(cols), dtype=np.int64), cols)

    def advance(self, states: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """The successor verdict of each env: ``next[states, cols]``, missing entries filled first."""
        out = self.next[states, cols]
        miss = out < 0
        if miss.any():
            self._fill(states[miss], cols[miss])
            out = self.next[states, cols]
        return out
