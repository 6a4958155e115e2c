"""Robot specifications: shape, limits and dynamics (thesis Sec. 2.2, eq. 2.11).

Two dynamics are supported, each with a 2-dimensional action:

- ``"single_integrator"``: ẋ = u, the action is a velocity (vx, vy) with each component in
  [-max_speed, max_speed] (a box, so the speed can reach √2·max_speed on diagonals);
- ``"unicycle"`` (eq. 2.11): ẋ = v cos θ, ẏ = v sin θ, θ̇ = ω, the action is (v, ω) with
  v in [-max_speed, max_speed] (reversing is allowed, which helps learners back off walls) and
  ω in [-max_turn_rate, max_turn_rate].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ltl_envs.errors import ParameterError

__all__ = ["RobotSpec", "DYNAMICS", "MAX_SPEED", "MAX_TURN_RATE", "MAX_LENGTH"]

DYNAMICS = ("single_integrator", "unicycle")
#: largest accepted ``max_speed`` (m/s)
MAX_SPEED = 100.0
#: largest accepted ``max_turn_rate`` (rad/s)
MAX_TURN_RATE = 100.0
#: largest accepted ``radius``, ``sensing_radius`` and ``comm_range`` (m), and |start| coordinates
MAX_LENGTH = 1e6
#: (field, lower bound, lower bound allowed, upper bound) of the numeric fields
_RANGES = (
    ("radius", 0.0, False, MAX_LENGTH),
    ("max_speed", 0.0, False, MAX_SPEED),
    ("max_turn_rate", 0.0, False, MAX_TURN_RATE),
    ("sensing_radius", 0.0, True, MAX_LENGTH),
    ("comm_range", 0.0, True, MAX_LENGTH),
)


@dataclass(frozen=True)
class RobotSpec:
    """A disk robot: ``start`` (x, y) and ``heading`` (rad), ``radius`` (m), ``max_speed`` (m/s),
    ``max_turn_rate`` (rad/s), ``dynamics``, ``sensing_radius`` and ``comm_range`` (m)."""

    name: str = "robot"
    start: tuple[float, float] = (0.0, 0.0)
    heading: float = 0.0
    radius: float = 0.2
    max_speed: float = 1.0
    max_turn_rate: float = 2.0
    dynamics: str = "single_integrator"
    sensing_radius: float = 1.0
    comm_range: float = 5.0

    def __post_init__(self) -> None:
        """Raises ParameterError (a ValueError) naming the robot and the field out of range."""
        who = f"robot {self.name!r}"
        try:
            x, y = self.start
            start = (float(x), float(y))
        except (TypeError, ValueError):
            raise ParameterError(f"{who}: start must be a point (x, y), got {self.start!r}") from None
        if not all(math.isfinite(v) and abs(v) <= MAX_LENGTH for v in start):
            raise ParameterError(f"{who}: start must have finite coordinates within ±{MAX_LENGTH:g} m, got {start}")
        object.__setattr__(self, "start", start)
        for f in ("heading", "radius", "max_speed", "max_turn_rate", "sensing_radius", "comm_range"):
            value = getattr(self, f)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise ParameterError(f"{who}: {f} must be a number, got {type(value).__name__} {value!r}")
            object.__setattr__(self, f, float(value))
        if self.dynamics not in DYNAMICS:
            raise ParameterError(f"{who}: dynamics must be one of {DYNAMICS}, got {self.dynamics!r}")
        if not math.isfinite(self.heading):
            raise ParameterError(f"{who}: heading must be a finite angle (rad), got {self.heading}")
        for f, low, closed, high in _RANGES:
            v = getattr(self, f)
            if not (math.isfinite(v) and (v >= low if closed else v > low) and v <= high):
                interval = f"{'[' if closed else '('}{low:g}, {high:g}]"
                raise ParameterError(f"{who}: {f} must be a finite number in {interval}, got {v}")

    @property
    def action_low(self) -> np.ndarray:
        """Lower action bound, float32 shape (2,): (vx, vy) or (v, ω)."""
        return -self.action_high

    @property
    def action_high(self) -> np.ndarray:
        """Upper action bound, float32 shape (2,): (vx, vy) or (v, ω)."""
        if self.dynamics == "single_integrator":
            return np.array([self.max_speed, self.max_speed], dtype=np.float32)
        return np.array([self.max_speed, self.max_turn_rate], dtype=np.float32)
