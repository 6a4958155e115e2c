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

__all__ = ["TaskScore", "EpisodeTaskInfo", "is_cosafe"]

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
        self._events: list[tuple[int, float]] = []  # (step, metres travelled so far)
        self._violation = False
        self._satisfied_at: int | None = None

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
        if satisfied and self._satisfied_at is None:
            self._satisfied_at = self._steps
        if info.get("accepting", False) or satisfied:
            self._events.append((self._steps, self._dist))

    @property
    def steps(self) -> int:
        return self._steps

    def summary(self) -> dict[str, Any]:
        """The episode's score so far (module docstring for the fields)."""
        ev = self._events
        n = len(ev)
        first = ev[0][0] if n else None
        prefix_m = ev[0][1] if n else None
        satisfied = self._satisfied_at is not None
        if satisfied:
            suffix_steps, suffix_m = 0.0, 0.0
        elif n >= 2:
            suffix_steps = (ev[-1][0] - ev[0][0]) / (n - 1)
            suffix_m = (ev[-1][1] - ev[0][1]) / (n - 1)
        else:
            suffix_steps = suffix_m = None
        g = self.gamma
        cost_steps = None if first is None or suffix_steps is None else first + g * suffix_steps
        cost_m = None if prefix_m is None or suffix_m is None else prefix_m + g * suffix_m
        if self.cosafe:
            success = satisfied
        else:
            success = satisfied or (n >= 1 and not self._violation)
        return {
            "steps": self._steps,
            "first_accept_step": first,
            "suffix_steps": suffix_steps,
            "prefix_m": prefix_m,
            "suffix_m": suffix_m,
            "task_cost_steps": cost_steps,
            "task_cost_m": cost_m,
            "gamma": g,
            "accepting_visits": n,
            "violation": self._violation,
            "satisfied": satisfied,
            "is_success": bool(success),
        }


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
    if isinstance(a, tuple) and isinstance(b, tuple):
        return math.hypot(b[0] - a[0], b[1] - a[1])
    d = np.asarray(b, dtype=float).reshape(-1, 2) - np.asarray(a, dtype=float).reshape(-1, 2)
    return float(np.sqrt((d * d).sum(axis=1)).sum())
