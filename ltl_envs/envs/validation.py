"""Argument and action checks shared by the Gymnasium env (:class:`~ltl_envs.envs.ltl_env.LtlEnv`), its
wrappers and the PettingZoo env (:class:`~ltl_envs.multiagent.team_env.TeamEnv`), so all raise the same
:class:`~ltl_envs.errors.ParameterError` / :class:`~ltl_envs.errors.InvalidActionError` messages.

A public internal module: the envs' own argument rules (DESIGN "Environment semantics": invalid
actions are ``InvalidActionError`` and nothing moves), not part of the user API.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from ltl_envs.errors import InvalidActionError, ParameterError, did_you_mean

__all__ = ["MAX_RENDER_SIDE", "INTEGER_KINDS", "finite_number", "check_action_dict", "check_render_mode", "check_render_size", "check_tracking",
           "check_substeps_needed", "check_move", "check_discrete", "check_reset_arguments",
           "check_episode_steps"]

#: largest render frame side (pixels)
MAX_RENDER_SIDE = 8192
#: numpy dtype kinds of integers (and booleans): the discrete action parts accept them
INTEGER_KINDS = "iub"


def finite_number(value: Any, name: str) -> float:
    """``value`` as a float if it is a finite real number (not a bool), else ParameterError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(f"{name} must be a finite number, got {type(value).__name__} {value!r}")
    out = float(value)
    if not math.isfinite(out):
        raise ParameterError(f"{name} must be a finite number, got {value!r}")
    return out


def check_render_mode(render_mode: Any, modes: Sequence[str]) -> None:
    """ParameterError unless ``render_mode`` is None or one of the env's ``modes``."""
    if render_mode is not None and render_mode not in modes:
        raise ParameterError(f"render_mode must be one of {modes} or None, got {render_mode!r}")


def check_render_size(render_size: Any) -> tuple[int, int]:
    """``(width, height)`` in pixels, each an integer in 1..MAX_RENDER_SIDE, or ParameterError."""
    try:
        width, height = render_size
    except (TypeError, ValueError):
        raise ParameterError(f"render_size must be (width, height) in pixels, got {render_size!r}") from None
    for side in (width, height):
        if isinstance(side, bool) or not isinstance(side, (int, np.integer)) or not 1 <= side <= MAX_RENDER_SIDE:
            raise ParameterError(f"render_size must be two integers in 1..{MAX_RENDER_SIDE} (pixels), "
                                 f"got {render_size!r}")
    return int(width), int(height)


def check_tracking(tracking: Any, extra: tuple[str, ...] = ()) -> str:
    """``"auto"`` or one of :data:`~ltl_envs.envs.tracker.TRACKINGS` (or of ``extra``), else ParameterError."""
    from ltl_envs.envs.tracker import TRACKINGS

    known = TRACKINGS + tuple(extra)
    if not (isinstance(tracking, str) and tracking in ("auto",) + known):
        raise ParameterError(f"tracking must be 'auto' or one of {known}, got {tracking!r}")
    return tracking


def check_substeps_needed(robots: Sequence, dt: float, scenario_name: str) -> None:
    """ParameterError when the robots need more than ``MAX_SUBSTEPS`` physics substeps at ``dt``
    not to tunnel (:func:`~ltl_envs.world.sim.required_substeps`)."""
    from ltl_envs.world.sim import MAX_SUBSTEPS, required_substeps

    needed = required_substeps(robots, dt)
    if needed > MAX_SUBSTEPS:
        raise ParameterError(f"dt={dt:g} s needs {needed} physics substeps (more than {MAX_SUBSTEPS}) "
                             f"for the robots of {scenario_name!r} not to tunnel; use a smaller dt")


def check_move(move: Any, shape: tuple[int, ...], what: str = "the motion") -> np.ndarray:
    """The slow path of a motion action: a finite float array of ``shape``, or InvalidActionError
    (``what`` names it in the message, e.g. ``"the action of 'r1'"``)."""
    if isinstance(move, (str, bytes, Mapping)) or move is None:
        raise InvalidActionError(f"expected {what} as a float array of shape {shape}, got "
                                 f"{type(move).__name__} {move!r:.60}")
    try:
        arr = np.asarray(move)
        if arr.dtype.kind not in "fiub" and arr.dtype != object:
            raise TypeError(arr.dtype)
        arr = arr.astype(np.float64)
    except (TypeError, ValueError, OverflowError):
        raise InvalidActionError(f"expected {what} as real numbers of shape {shape}, got "
                                 f"{type(move).__name__} {move!r:.60}") from None
    if arr.shape != shape:
        raise InvalidActionError(f"expected {what} of shape {shape}, got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise InvalidActionError(f"{what} must be finite, got {arr.tolist()}")
    return arr


def check_action_dict(action: Any, expected: str) -> None:
    """An action model's action is a mapping with exactly the keys ``move`` and ``action``, else
    :class:`~ltl_envs.errors.InvalidActionError`; ``expected`` describes it for the message (the
    single env and the vector env give their own shapes)."""
    if action.__class__ is not dict and not isinstance(action, Mapping):
        raise InvalidActionError(f"expected a dict {expected}, got {type(action).__name__} {action!r:.80}")
    if len(action) != 2 or "move" not in action or "action" not in action:
        raise InvalidActionError(f"expected a dict with exactly the keys 'move' and 'action', got keys "
                                 f"{sorted(map(str, action))}")


def check_discrete(value: Any, n: int, what: str) -> int:
    """``value`` as an integer in [0, n), or InvalidActionError (no truncation of 1.7 to 1)."""
    if value.__class__ is int or isinstance(value, (int, np.integer)) or (
            isinstance(value, np.ndarray) and value.shape == () and value.dtype.kind in INTEGER_KINDS):
        k = int(value)
        if 0 <= k < n:
            return k
        raise InvalidActionError(f"{what} must be an integer in 0..{n - 1}, got {k}")
    raise InvalidActionError(f"{what} must be an integer in 0..{n - 1}, got {type(value).__name__} {value!r:.60}")


def check_reset_arguments(seed: Any, options: Any, known: Sequence[str], *, unknown: str = "raise") -> dict[str, Any]:
    """``reset(seed=..., options=...)`` checked before anything changes: ``seed`` None or an integer
    >= 0 (numpy integers too, never a bool), ``options`` None or a dict; returns ``options`` as a
    dict (``{}`` for None). Else ParameterError.

    A key not in ``known`` is refused (ParameterError, ``unknown="raise"``) or, with
    ``unknown="warn"``, reported by a ``UserWarning`` and not used (the PettingZoo env: PettingZoo's
    own API test resets with an arbitrary ``options={"options": 1}``).
    """
    if seed is not None and (isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer))
                             or seed < 0):
        raise ParameterError(f"reset(seed=...) must be None or an integer >= 0, got {type(seed).__name__} {seed!r:.60}")
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        example = f"{{{known[0]!r}: ...}}" if known else "{}"
        raise ParameterError(f"reset(options=...) must be a dict such as {example} or None, "
                             f"got {type(options).__name__} {options!r:.60}")
    extra = [k for k in options if k not in known]
    if extra:
        hint = did_you_mean(extra[0], known) if known else ""
        message = (f"reset(options=...) has unknown key(s) {', '.join(sorted(map(repr, extra))[:5])}{hint}; "
                   f"known: {list(known) if known else 'none (this env takes no reset options)'}")
        if unknown != "warn":
            raise ParameterError(message)
        import warnings

        warnings.warn(message + "; they are not used", UserWarning, stacklevel=3)
    return {k: v for k, v in options.items() if k in known}


def check_episode_steps(value: Any, scenario_steps: int) -> int | None:
    """An env's ``max_episode_steps``: a positive integer, ``"scenario"`` (``scenario_steps``) or None (no limit)."""
    if value is None:
        return None
    if isinstance(value, str) and value == "scenario":
        return int(scenario_steps)
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ParameterError(f"max_episode_steps must be a positive integer, 'scenario' or None, got {value!r:.80}")
    return int(value)
