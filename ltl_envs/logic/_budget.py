"""Budgets of the automaton constructions: states built and seconds spent.

:func:`~.translate.translate`, :func:`~.hoa.from_hoa` and :func:`~.never.from_never_claim`
run their construction loops under a :class:`Budget` (``with budget(...)``); the loops call
:func:`current` once and then ``b.states(n)`` whenever they create states and ``b.tick()``
inside every other loop, so a refused input stops within the budget in time and in memory
(the constructions keep memory proportional to the states and transitions built). The
error is a :class:`~ltl_envs.errors.ResourceLimitError` naming the limit, the size reached
and the keyword that raises it.
"""

from __future__ import annotations

import contextvars
import time
from contextlib import contextmanager

from ..errors import ParameterError, ResourceLimitError

__all__ = ["Budget", "budget", "current", "DEFAULT_MAX_STATES", "DEFAULT_TIMEOUT"]

DEFAULT_MAX_STATES = 20_000
"""Default ``max_states``: states of any one construction stage (VWAA, generalized Büchi,
Büchi). The corpus needs at most a few hundred."""

DEFAULT_TIMEOUT = 10.0
"""Default ``timeout`` in seconds; the corpus and the built-in tasks take milliseconds."""

TRANSITIONS_PER_STATE = 32
"""Transitions built (summed over a stage) are bounded by this many per allowed state."""


class Budget:
    """Limits of one call; ``where`` names the call and its keywords in error messages."""

    __slots__ = ("where", "max_states", "timeout", "deadline", "transitions", "_ticks")

    def __init__(self, where: str, max_states: int | None, timeout: float | None) -> None:
        max_states = DEFAULT_MAX_STATES if max_states is None else max_states
        timeout = DEFAULT_TIMEOUT if timeout is None else timeout
        if isinstance(max_states, bool) or not isinstance(max_states, int) or max_states < 1:
            raise ParameterError(f"{where}: max_states must be a positive int, got {max_states!r}")
        if isinstance(timeout, bool) or not isinstance(timeout, (int, float)) or not timeout > 0:
            raise ParameterError(f"{where}: timeout must be a positive number of seconds, got {timeout!r}")
        self.where = where
        self.max_states = max_states
        self.timeout = float(timeout)
        self.deadline = time.monotonic() + self.timeout  # inf stays inf
        self.transitions = 0
        self._ticks = 0

    def states(self, n: int, what: str = "states") -> None:
        """Refuse when a stage has built more than ``max_states`` states."""
        if n > self.max_states:
            raise ResourceLimitError(
                f"{self.where}: the construction built {n} {what}, more than max_states="
                f"{self.max_states}; pass a larger {self.where}(..., max_states=...) or a simpler input",
                limit="max_states", value=self.max_states, reached=n)
        self.check_time()

    def edges(self, k: int) -> None:
        """Count ``k`` transitions built; refuse past ``TRANSITIONS_PER_STATE * max_states``."""
        self.transitions += k
        cap = TRANSITIONS_PER_STATE * self.max_states
        if self.transitions > cap:
            raise ResourceLimitError(
                f"{self.where}: the construction built {self.transitions} transitions, more than "
                f"{TRANSITIONS_PER_STATE} per allowed state (max_states={self.max_states}); pass a "
                f"larger {self.where}(..., max_states=...) or a simpler input",
                limit="max_states", value=self.max_states, reached=self.transitions)
        self.check_time()

    def tick(self) -> None:
        """Refuse once more than ``timeout`` seconds have passed (checks the clock every 64 calls)."""
        self._ticks += 1
        if self._ticks & 63 == 0:
            self.check_time()

    def check_time(self) -> None:
        now = time.monotonic()
        if now > self.deadline:
            spent = now - (self.deadline - self.timeout)
            raise ResourceLimitError(
                f"{self.where}: gave up after {spent:.1f} s, more than timeout={self.timeout:g}; pass a "
                f"larger {self.where}(..., timeout=...) or a simpler input",
                limit="timeout", value=self.timeout, reached=round(spent, 3))


_UNLIMITED = Budget("ltl_envs.logic", 1 << 62, float("inf"))
_CURRENT: contextvars.ContextVar[Budget] = contextvars.ContextVar("ltl_envs_logic_budget",
                                                                  default=_UNLIMITED)


def current() -> Budget:
    """The budget of the running call (an unlimited one outside any ``with budget(...)``)."""
    return _CURRENT.get()


@contextmanager
def budget(where: str, max_states: int | None, timeout: float | None):
    """Run the body under a fresh :class:`Budget` (``None``: the module defaults)."""
    b = Budget(where, max_states, timeout)
    token = _CURRENT.set(b)
    try:
        yield b
    finally:
        _CURRENT.reset(token)
