"""The argument checks every planner and agent shares: one checker per parameter.

γ (the suffix weight of eq. 2.10), α (the violation weight of eq. 3.4 / 3.14), the product
construction (Alg. 1 ``"full"`` or Alg. 4 ``"on-the-fly"``), the re-optimisation rule
(N_call, T_call of Alg. 17 lines 13-15) and the translation budgets of
:func:`ltl_envs.logic.translate`. Each raises :class:`~ltl_envs.errors.ParameterError` naming
the parameter, and returns the value in its canonical type. Nothing here imports a planner, so
every module of :mod:`planners` may import it.

>>> check_gamma(1), check_method("on-the-fly"), check_calls(3, float("inf"))
(1.0, 'on-the-fly', (3, inf))
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np

from ltl_envs.errors import ParameterError, did_you_mean

__all__ = ["METHODS", "check_gamma", "check_alpha", "check_method", "check_calls", "check_budgets", "check_translator"]

#: the product constructions: every state (Alg. 1) or the reachable ones (Alg. 4)
METHODS = ("full", "on-the-fly")


def _number(name: str, value: Any) -> float:
    """A real number (numpy's too) as a float; a bool, a str or anything else is refused."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} must be a number, got {type(value).__name__} {value!r:.40}")
    return float(value)


def check_gamma(gamma: Any) -> float:
    """γ of eq. 2.10: a finite number > 0."""
    g = _number("gamma", gamma)
    if not (g > 0 and math.isfinite(g)):
        raise ParameterError(f"gamma must be finite and > 0 (the suffix weight of eq. 2.10), got {gamma!r}")
    return g


def check_alpha(alpha: Any) -> float:
    """α of eq. 3.4 / 3.14: a finite number >= 0."""
    a = _number("alpha", alpha)
    if not (a >= 0 and math.isfinite(a)):
        raise ParameterError(f"alpha must be finite and >= 0 (the violation weight of eq. 3.4), got {alpha!r}")
    return a


def check_calls(n_call: Any, t_call: Any, *, where: str = "") -> tuple[int, float]:
    """(N_call, T_call) of the re-optimisation rule (Alg. 17 lines 13-15), as ``(int, float)``.

    ``n_call``: an integer >= 1 (belief changes between optimal searches); ``t_call``: a real
    number > 0 of seconds, ``inf`` allowed (no time rule: only N_call re-optimises). Bools, nan,
    strings and other non-numbers are refused. ``where`` ends the message (`` for agent 'r1'``).
    """
    if isinstance(n_call, (bool, np.bool_)) or not isinstance(n_call, numbers.Integral) or n_call < 1:
        raise ParameterError(f"n_call must be an integer >= 1 (belief changes between optimal searches, "
                             f"Alg. 17){where}, got {n_call!r}")
    if isinstance(t_call, (bool, np.bool_)) or not isinstance(t_call, numbers.Real) or not float(t_call) > 0:
        raise ParameterError(f"t_call must be a number > 0 of seconds (time between optimal searches, Alg. 17; "
                             f"inf: no time rule){where}, got {t_call!r}")
    return int(n_call), float(t_call)


def check_method(method: Any) -> str:
    """``"full"`` (Alg. 1) or ``"on-the-fly"`` (Alg. 4)."""
    if method in METHODS:
        return method
    raise ParameterError(f"method must be 'full' or 'on-the-fly', got {method!r}"
                         + did_you_mean(str(method), METHODS))


def check_budgets(max_states: Any, timeout: Any) -> None:
    """The translation budgets of :func:`ltl_envs.logic.translate` (None: its defaults), checked
    before any translation: a cached translation would not look at them."""
    if max_states is not None and (isinstance(max_states, bool) or not isinstance(max_states, int) or max_states < 1):
        raise ParameterError(f"max_states must be None or a positive int (translation budget), got {max_states!r}")
    if timeout is not None and (isinstance(timeout, bool) or not isinstance(timeout, (int, float)) or not timeout > 0):
        raise ParameterError(f"timeout must be None or a positive number of seconds (translation budget), "
                             f"got {timeout!r}")


def check_translator(translator: Any) -> str:
    """The translation backend, ``"own"`` or ``"spot"`` (:data:`ltl_envs.logic.translate.BACKENDS`),
    checked before any translation; ParameterError naming ``translator`` otherwise."""
    from ltl_envs.logic.translate import check_backend

    return check_backend(translator, "translator")
