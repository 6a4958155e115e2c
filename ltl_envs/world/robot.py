"""Robot specifications: shape, limits and dynamics (thesis Sec. 2.2, eq. 2.11).

Two dynamics are supported, each with a 2-dimensional action:

- ``"single_integrator"``: ẋ = u, the action is a velocity (vx, vy) with each component in
  [-max_speed, max_speed] (a box, so the speed can reach √2·max_speed on diagonals);
- ``"unicycle"`` (eq. 2.11): ẋ = v cos θ, ẏ = v sin θ, θ̇ = ω, the action is (v, ω) with
  v in [-max_speed, max_speed] (reversing is allowed, which helps learners back off walls) and
  ω in [-max_turn_rate, max_turn_rate].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["RobotSpec", "DYNAMICS"]

DYNAMICS = ("single_integrator", "unicycle")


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
        object.__setattr__(self, "start", (float(self.start[0]), float(self.start[1])))
        for f in ("heading", "radius", "max_speed", "max_turn_rate", "sensing_radius", "comm_range"):
            object.__setattr__(self, f, float(getattr(self, f)))
        if self.dynamics not in DYNAMICS:
            raise ValueError(f"dynamics must be one of {DYNAMICS}, got {self.dynamics!r}")
        if not self.radius > 0:
            raise ValueError(f"robot radius must be positive, got {self.radius}")
        for f in ("max_speed", "max_turn_rate", "sensing_radius", "comm_range"):
            if not getattr(self, f) >= 0:
                raise ValueError(f"robot {f} must be non-negative, got {getattr(self, f)}")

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
