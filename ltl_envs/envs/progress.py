"""One robot's task progress: what an env makes of its task tracker's verdicts.

Both envs read the trace one letter per step through a tracker (a
:class:`~ltl_envs.envs.monitor.Monitor`, or the :class:`~ltl_envs.envs.ldba_tracking.LdbaTracker`
under ``tracking="ldba"``) and turn each :class:`~ltl_envs.envs.monitor.Verdict` into the same
things (docs/design.md, "Environment semantics"; thesis Def. 2.6, 2.9):

- **reward and termination**: S_t = ∅ (a bad prefix) terminates with ``violation_reward``; else S_t
  holding a universal state (a good prefix) terminates with ``success_reward``; else an accepting
  visit earns ``accept_reward``; ``step_reward`` is added every step. Time limits truncate and
  are the env's business, never a termination;
- **observation parts**: ``automaton``, the indicator of S_t over the automaton's states (the
  one-hot LDBA state under ``tracking="ldba"``, none at its rejecting sink), and ``marks``, O_t of
  breakpoint tracking (zeros under subset tracking), built once per tracker state and copied out;
- **info**: ``violation``, ``satisfied``, ``accepting``, ``accepting_visits`` (this episode's),
  ``automaton_states`` (sorted S_t), ``label``, ``exact``, ``action_failed``, in that order;
- **task score** (optional): a :class:`~ltl_envs.envs.score.TaskScore` fed every step, whose
  summary goes into ``info["episode_task"]`` and ``info["is_success"]`` when the episode terminates.

:class:`~ltl_envs.envs.ltl_env.LtlEnv` keeps one (its task may change at reset, so the tracker is
given to :meth:`TaskProgress.reset`); :class:`~ltl_envs.multiagent.team_env.TeamEnv` keeps one per
agent, each with its own task score (fed the agent's own position; its summary at the agent's
termination or truncation).

>>> from ltl_envs.logic.guards import TRUE_GUARD
>>> from ltl_envs.logic.buchi import Buchi
>>> from ltl_envs.envs.monitor import Monitor
>>> goal = Buchi(("goal",), [[(0, ((0, 1),)), (1, ((1, 0),))], [(1, TRUE_GUARD)]], [0], [1])
>>> progress = TaskProgress(TaskRewards(-1.0, 1.0, 1.0, -0.01), size=2)
>>> sorted(progress.reset(Monitor(goal), 0b0).states)        # S_0 after σ_0 = {}
[0]
>>> progress.advance(0b0), progress.advance(0b1)      # (reward, terminated)
((-0.01, False), (0.99, True))
>>> progress.info(frozenset({"goal"}))["satisfied"], progress.observation()[0].tolist()
(True, [0, 1])
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from ltl_envs.envs.monitor import Verdict
from ltl_envs.envs.score import TaskScore
from ltl_envs.envs.validation import finite_number

__all__ = ["TaskProgress", "TaskRewards", "verdict_outcome", "verdict_arrays"]


class TaskRewards(NamedTuple):
    """The rewards of a verdict (module docstring); every value a finite float."""

    violation: float
    success: float
    accept: float
    step: float

    @classmethod
    def checked(cls, violation: Any, success: Any, accept: Any, step: Any) -> "TaskRewards":
        """The rewards as the envs take them (``violation_reward`` ...), each checked finite."""
        return cls(finite_number(violation, "violation_reward"), finite_number(success, "success_reward"),
                   finite_number(accept, "accept_reward"), finite_number(step, "step_reward"))


def verdict_outcome(rewards: TaskRewards, v: Verdict) -> tuple[float, bool]:
    """A verdict's ``(reward, terminated)`` (module docstring): the one rule of both envs and the vector env's tables."""
    if v.violation:
        terminated, reward = True, rewards.violation
    elif v.satisfied:
        terminated, reward = True, rewards.success
    elif v.accepting:
        terminated, reward = False, rewards.accept
    else:
        terminated, reward = False, 0.0
    return reward + rewards.step, terminated


def verdict_arrays(v: Verdict, tracker: Any, size: int, one_hot: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """A verdict's ``automaton`` and ``marks`` observation parts (int8 arrays of ``size``)."""
    auto = np.zeros(size, dtype=np.int8)
    if one_hot:  # the one-hot LDBA state (none at its rejecting sink)
        auto[[v.index] if v.index >= 0 else []] = 1
    else:
        auto[list(v.states)] = 1
    marks = np.zeros(size, dtype=np.int8)
    marks[list(tracker.marks(v))] = 1
    return auto, marks


class TaskProgress:
    """Verdicts of one robot's task tracker -> reward, termination, observation parts, info, task score.

    Parameters
    ----------
    rewards : TaskRewards
        ``(violation_reward, success_reward, accept_reward, step_reward)``.
    size : int
        Length of the ``automaton`` and ``marks`` observations (at least the tracked automaton's
        states, or the LDBA's with ``one_hot``).
    one_hot : bool
        The ``automaton`` part is the one-hot tracker state (the LDBA state) instead of S_t.
    score : TaskScore, optional
        Fed by :meth:`record`; None: no task score.
    """

    __slots__ = ("rewards", "size", "one_hot", "score", "tracker", "verdict", "accepting_visits", "_entries")

    def __init__(self, rewards: TaskRewards, size: int, *, one_hot: bool = False,
                 score: TaskScore | None = None) -> None:
        self.rewards = rewards
        self.size = int(size)
        self.one_hot = bool(one_hot)
        self.score = score
        self.tracker: Any = None
        self.verdict: Verdict | None = None
        self.accepting_visits = 0
        # (id(tracker), tracker state) -> (automaton array, marks array, sorted S_t)
        self._entries: dict[tuple[int, int], tuple[np.ndarray, np.ndarray, tuple]] = {}

    # ------------------------------------------------------------------ the trace
    def reset(self, tracker: Any, letter: int, position: Any = None, *, cosafe: bool = False) -> Verdict:
        """Start an episode on ``tracker`` with σ_0 (``position``, ``cosafe``: for the task score)."""
        self.tracker = tracker
        self.verdict = v = tracker.reset(letter)
        self.accepting_visits = 0
        if self.score is not None:
            self.score.reset(position, cosafe=cosafe)
        return v

    def advance(self, letter: int) -> tuple[float, bool]:
        """Read σ_t: the step's ``(reward, terminated)``."""
        v = self.verdict = self.tracker.advance(letter)
        if v.accepting:
            self.accepting_visits += 1
        return verdict_outcome(self.rewards, v)

    # ------------------------------------------------------------------ what the agent is told
    def _entry(self) -> tuple[np.ndarray, np.ndarray, tuple]:
        """(S_t indicator, O_t indicator, sorted S_t) of the current verdict, built once per tracker state."""
        v = self.verdict
        key = (id(self.tracker), v.index)
        hit = self._entries.get(key)
        if hit is None:
            auto, marks = verdict_arrays(v, self.tracker, self.size, self.one_hot)
            hit = (auto, marks, tuple(sorted(v.states)))
            self._entries[key] = hit
        return hit

    def observation(self) -> tuple[np.ndarray, np.ndarray]:
        """Fresh ``(automaton, marks)`` arrays of the current verdict."""
        auto, marks, _ = self._entry()
        return auto.copy(), marks.copy()

    def info(self, label: frozenset, action_failed: bool = False) -> dict[str, Any]:
        """The verdict's info keys (module docstring), with the letter's ``label``."""
        v = self.verdict
        return {
            "violation": v.violation,
            "satisfied": v.satisfied,
            "accepting": v.accepting,
            "accepting_visits": self.accepting_visits,
            "automaton_states": self._entry()[2],
            "label": label,
            "exact": self.tracker.exact,
            "action_failed": action_failed,
        }

    def record(self, info: dict[str, Any], position: Any, terminated: bool) -> None:
        """Feed the task score one step (``info`` as :meth:`info` made it); on termination put its
        summary into ``info["episode_task"]`` and ``info["is_success"]``."""
        score = self.score
        if score is None:
            return
        score.record(info, position)
        if terminated:
            info["episode_task"] = summary = score.summary()
            info["is_success"] = summary["is_success"]
