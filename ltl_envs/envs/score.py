"""The task score shared by learners and the planner: the thesis's plan cost (eq. 2.10) measured
in the continuous world, per episode.

A :class:`TaskScore` is fed one ``(info, position)`` pair per env step (``info`` as the env returns
it: ``accepting``, ``satisfied``, ``violation``; ``position`` the robot's (x, y), or an (n, 2)
array for n robots). An *accepting event* is a step with ``info["accepting"]`` or
``info["satisfied"]``. Over an episode of T steps with accepting events a_1 < a_2 < … < a_n:

- ``first_accept_step`` = a_1, the prefix length in steps (None if n = 0);
- ``suffix_steps`` = (a_n − a_1) / (n − 1), the mean steps between consecutive accepting events
  after the first (None if n < 2); 0 when the task is satisfied (a good prefix: every continuation
  satisfies it, as the planner's zero-cost self-loop at the end of a co-safe plan);
- ``prefix_m``, ``suffix_m``: the same in metres travelled (summed over robots);
- ``task_cost_steps`` = prefix + γ·suffix and ``task_cost_m`` likewise (None when a part is None);
- ``violation``, ``satisfied``, ``accepting_visits`` (n), ``steps`` (T), ``gamma``;
- ``is_success``: for a co-safe task (syntactic class ``co-safety``), satisfied; for every other
  task (recurrence, persistence, …) at least one accepting event after which no violation
  occurred — a violation ends the episode, so: n ≥ 1 and no violation.

:class:`LtlEnv` keeps one (``env.task_score``) and puts its :meth:`TaskScore.summary` into
``info["episode_task"]`` and ``info["is_success"]`` when an episode terminates. Truncation happens
in Gymnasium's ``TimeLimit`` wrapper, which the env cannot see: registration therefore adds
:class:`EpisodeTaskInfo` outside it, which does the same on truncation. With a ``TimeLimit``
of your own outside it, wrap the env in :class:`EpisodeTaskInfo` last.

Examples
--------
>>> s = TaskScore(gamma=1.0)
>>> s.reset(position=(0.0, 0.0))
>>> for x, acc in [(1.0, False), (2.0, True), (3.0, False), (4.0, False), (5.0, True)]:
...     s.record({"accepting": acc, "satisfied": False, "violation": False}, (x, 0.0))
>>> r = s.summary()
>>> r["first_accept_step"], r["suffix_steps"], r["prefix_m"], r["suffix_m"], r["task_cost_steps"]
(2, 3.0, 2.0, 3.0, 5.0)
>>> r["is_success"]
True
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium
import numpy as np

__all__ = ["TaskScore", "ScoreArrays", "EpisodeTaskInfo", "is_cosafe", "score_summary"]

_COSAFE: dict[str, bool] = {}


def is_cosafe(buchi) -> bool:
    """Whether the automaton's task is co-safe (syntactic class ``co-safety`` of ``buchi.formula``;
    False when the formula is unknown), for ``is_success``."""
    text = getattr(buchi, "formula", None)
    if not text:
        return False
    hit = _COSAFE.get(text)
    if hit is None:
        from ltl_envs.logic import parse

        hit = _COSAFE[text] = parse(text).syntactic_class == "co-safety"
    return hit


class TaskScore:
    """Per-episode task score recorder (module docstring).

    Parameters
    ----------
    gamma : float
        Weight of the suffix in the task cost (thesis eq. 2.10), > 0.
    cosafe : bool
        Whether the task is co-safe (success = satisfied); see :meth:`reset`.
    """

    def __init__(self, gamma: float = 1.0, *, cosafe: bool = False) -> None:
        from ltl_envs.errors import ParameterError

        if not (isinstance(gamma, (int, float)) and gamma > 0 and math.isfinite(gamma)):
            raise ParameterError(f"gamma (the suffix weight of eq. 2.10) must be a positive number, got {gamma!r}")
        self.gamma = float(gamma)
        self.cosafe = bool(cosafe)
        self.reset()

    def reset(self, position: Any = None, *, cosafe: bool | None = None) -> None:
        """Start an episode at ``position`` (None: distances start at the first recorded step)."""
        if cosafe is not None:
            self.cosafe = bool(cosafe)
        self._pos = None if position is None else _as_positions(position)
        self._steps = 0
        self._dist = 0.0
        self._n = 0  # accepting events, and the (step, metres so far) of the first and the last
        self._first = self._last = (0, 0.0)
        self._violation = False
        self._satisfied = False

    def record(self, info: dict, position: Any) -> None:
        """One env step: the env's ``info`` and the position(s) after the step."""
        p = _as_positions(position)
        if self._pos is not None:
            self._dist += _travelled(self._pos, p)
        self._pos = p
        self._steps += 1
        if info.get("violation", False):
            self._violation = True
        satisfied = bool(info.get("satisfied", False))
        if satisfied:
            self._satisfied = True
        if info.get("accepting", False) or satisfied:
            self._last = (self._steps, self._dist)
            if not self._n:
                self._first = self._last
            self._n += 1

    @property
    def steps(self) -> int:
        return self._steps

    def summary(self) -> dict[str, Any]:
        """The episode's score so far (module docstring for the fields)."""
        return score_summary(self._steps, self._n, self._first, self._last, self._violation, self._satisfied,
                             self.gamma, self.cosafe)


def score_summary(steps: int, n: int, first: tuple[int, float], last: tuple[int, float], violation: bool,
                  satisfied: bool, gamma: float, cosafe: bool) -> dict[str, Any]:
    """The summary of an episode's score (module docstring) from its counters: ``n`` accepting
    events, the first and the last as (step, metres travelled by then); one rule for
    :class:`TaskScore` and :class:`ScoreArrays`."""
    if n:
        first_step, prefix_m = int(first[0]), float(first[1])
    else:
        first_step = prefix_m = None
    if satisfied:
        suffix_steps, suffix_m = 0.0, 0.0
    elif n >= 2:
        suffix_steps = (int(last[0]) - int(first[0])) / (n - 1)
        suffix_m = (float(last[1]) - float(first[1])) / (n - 1)
    else:
        suffix_steps = suffix_m = None
    cost_steps = None if first_step is None or suffix_steps is None else first_step + gamma * suffix_steps
    cost_m = None if prefix_m is None or suffix_m is None else prefix_m + gamma * suffix_m
    success = satisfied if cosafe else (satisfied or (n >= 1 and not violation))
    return {
        "steps": int(steps),
        "first_accept_step": first_step,
        "suffix_steps": suffix_steps,
        "prefix_m": prefix_m,
        "suffix_m": suffix_m,
        "task_cost_steps": cost_steps,
        "task_cost_m": cost_m,
        "gamma": gamma,
        "accepting_visits": int(n),
        "violation": bool(violation),
        "satisfied": bool(satisfied),
        "is_success": bool(success),
    }


class ScoreArrays:
    """:class:`TaskScore` of ``n`` one-robot episodes at once, as arrays (the vector env's).

    The same counters and the same arithmetic as :class:`TaskScore` (metres as
    ``sqrt(dx² + dy²)`` summed step by step, in the same order), and the same
    :func:`score_summary`, so an episode's summary is identical to the single env's.
    """

    def __init__(self, n: int, gamma: float = 1.0) -> None:
        self.gamma = float(gamma)
        self.pos = np.zeros((n, 2))
        self.steps = np.zeros(n, dtype=np.int64)
        self.dist = np.zeros(n)
        self.n = np.zeros(n, dtype=np.int64)
        self.first_step = np.zeros(n, dtype=np.int64)
        self.first_dist = np.zeros(n)
        self.last_step = np.zeros(n, dtype=np.int64)
        self.last_dist = np.zeros(n)
        self.violation = np.zeros(n, dtype=bool)
        self.satisfied = np.zeros(n, dtype=bool)

    def reset(self, mask: np.ndarray, positions: np.ndarray) -> None:
        """Start the episodes of ``mask`` at ``positions`` (k × 2)."""
        self.pos[mask] = positions
        for a in (self.steps, self.dist, self.n, self.first_step, self.first_dist, self.last_step, self.last_dist,
                  self.violation, self.satisfied):
            a[mask] = 0

    def record(self, mask: np.ndarray, positions: np.ndarray, violation: np.ndarray, satisfied: np.ndarray,
               accepting: np.ndarray) -> None:
        """One step of the episodes of ``mask``: positions after it (n × 2) and the verdict flags (n,)."""
        d = positions - self.pos
        step = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1])
        if mask.all():
            self.dist += step
            self.pos[:] = positions
        else:
            self.dist[mask] += step[mask]
            self.pos[mask] = positions[mask]
        self.steps += mask
        self.violation |= violation & mask
        self.satisfied |= satisfied & mask
        event = mask & (accepting | satisfied)
        if event.any():
            new = event & (self.n == 0)
            self.first_step[new] = self.steps[new]
            self.first_dist[new] = self.dist[new]
            self.last_step[event] = self.steps[event]
            self.last_dist[event] = self.dist[event]
            self.n[event] += 1

    def summary(self, i: int, cosafe: bool) -> dict[str, Any]:
        """Episode ``i``'s :func:`score_summary`."""
        return score_summary(self.steps[i], self.n[i], (self.first_step[i], self.first_dist[i]),
                             (self.last_step[i], self.last_dist[i]), self.violation[i], self.satisfied[i],
                             self.gamma, cosafe)


class EpisodeTaskInfo(gymnasium.Wrapper, gymnasium.utils.RecordConstructorArgs):
    """Puts ``info["episode_task"]`` and ``info["is_success"]`` at the last step of a truncated
    episode (the env does it itself on termination): ``env.unwrapped.task_score.summary()``.

    Registration applies it outside Gymnasium's ``TimeLimit``; apply it again outermost if
    you add a ``TimeLimit`` of your own.
    """

    def __init__(self, env: gymnasium.Env) -> None:
        gymnasium.utils.RecordConstructorArgs.__init__(self)
        gymnasium.Wrapper.__init__(self, env)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        if (terminated or truncated) and "episode_task" not in info:
            score = getattr(self.env.unwrapped, "task_score", None)
            if score is not None:
                info = dict(info)
                info["episode_task"] = summary = score.summary()
                info["is_success"] = summary["is_success"]
        return obs, reward, terminated, truncated, info


def _as_positions(position: Any) -> tuple[float, float] | np.ndarray:
    """One robot's (x, y) as a tuple of floats (the env's hot path: no numpy per step), several
    robots' as an (n, 2) array."""
    if isinstance(position, (list, tuple)) and len(position) == 1 and len(position[0]) == 2:
        position = position[0]
    if isinstance(position, tuple) and len(position) == 2 and not isinstance(position[0], (list, tuple)):
        return (float(position[0]), float(position[1]))
    a = np.array(position, dtype=float).reshape(-1, 2)
    return (float(a[0, 0]), float(a[0, 1])) if len(a) == 1 else a


def _travelled(a: tuple[float, float] | np.ndarray, b: tuple[float, float] | np.ndarray) -> float:
    """Metres between two position records of :func:`_as_positions` (summed over robots)."""
    if isinstance(a, tuple) and isinstance(b, tuple):  # sqrt, not hypot: ScoreArrays computes the same bits
        dx, dy = b[0] - a[0], b[1] - a[1]
        return math.sqrt(dx * dx + dy * dy)
    d = np.asarray(b, dtype=float).reshape(-1, 2) - np.asarray(a, dtype=float).reshape(-1, 2)
    return float(np.sqrt((d * d).sum(axis=1)).sum())
