"""Low-level controllers that realise region-graph edges (thesis Sec. 2.4, eq. 2.12).

- :func:`navigate` — one control action toward a target: a saturated proportional controller for
  the single integrator; the turn-and-forward controller of eq. 2.12 for the unicycle.
- :func:`waypoints_between` — the points that lead a robot from region u's center through the
  opening into region v (the door midpoint, approached perpendicularly), so that following an
  edge of :meth:`Workspace.region_graph` does not hit walls.
- :class:`WaypointFollower` and :func:`drive_path` — follow a list of waypoints.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from ltl_envs.errors import WorkspaceError
from ltl_envs.world.robot import RobotSpec
from ltl_envs.world.workspace import Workspace

__all__ = ["navigate", "waypoints_between", "WaypointFollower", "drive_path"]

#: proportional gain of the speed toward the target (1/s)
K_SPEED = 2.0
#: proportional gain of the turn rate on the heading error (1/s)
K_TURN = 4.0
#: heading error (rad) above which the unicycle turns on the spot (eq. 2.12)
TURN_THRESHOLD = 0.35


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


def navigate(
    state: np.ndarray, target: Sequence[float], spec: RobotSpec, *, tolerance: float = 0.05
) -> np.ndarray:
    """One action (float32, shape (2,)) driving a robot in ``state`` (x, y, θ) toward ``target``.

    Single integrator: u = min(max_speed, K·d)·d/|d| with d = target − x (saturated proportional).
    Unicycle (eq. 2.12): with heading error e = ∠d − θ, turn on the spot (v = 0, ω = sat(K_ω e))
    while |e| > TURN_THRESHOLD, otherwise drive forward with v = min(max_speed, K·|d|)·cos e and the
    small correction ω = sat(K_ω e). Returns zeros within ``tolerance`` of the target.

    >>> spec = RobotSpec(dynamics="unicycle", max_speed=1.0, max_turn_rate=2.0)
    >>> navigate(np.array([0.0, 0.0, 0.0]), (0.0, 3.0), spec)  # target to the left: turn first
    array([0., 2.], dtype=float32)
    >>> navigate(np.array([0.0, 0.0, 0.0]), (3.0, 0.0), spec)  # ahead: full speed
    array([1., 0.], dtype=float32)
    """
    x, y = float(state[0]), float(state[1])
    dx, dy = float(target[0]) - x, float(target[1]) - y
    dist = math.hypot(dx, dy)
    if dist <= tolerance:
        return np.zeros(2, dtype=np.float32)
    speed = min(spec.max_speed, K_SPEED * dist)
    if spec.dynamics == "single_integrator":
        return np.array([speed * dx / dist, speed * dy / dist], dtype=np.float32)
    err = _wrap(math.atan2(dy, dx) - float(state[2]))
    w = max(-spec.max_turn_rate, min(spec.max_turn_rate, K_TURN * err))
    if abs(err) > TURN_THRESHOLD:
        return np.array([0.0, w], dtype=np.float32)
    return np.array([speed * math.cos(err), w], dtype=np.float32)


def waypoints_between(
    workspace: Workspace, u: str | int, v: str | int, *, robot_radius: float = 0.0
) -> list[tuple[float, float]]:
    """Waypoints from region ``u``'s center into region ``v``, ending at ``v``'s center.

    For a partition the path goes through the midpoint of the widest opening of the shared
    boundary (for a robot of ``robot_radius``), approached and left perpendicular to it; for
    regions in free space it is the straight segment between the centers. The start (u's center)
    is not included. Raises :class:`~ltl_envs.errors.WorkspaceError` (a ValueError) if the
    regions are not adjacent.
    """
    i = u if isinstance(u, int) else workspace.region_index(u)
    j = v if isinstance(v, int) else workspace.region_index(v)
    cv = workspace.centers[j]
    if not workspace.partition:
        return [cv]
    op = workspace.openings(robot_radius).get((i, j))
    if op is None:
        raise WorkspaceError(
            f"regions {workspace.region_names[i]!r} and {workspace.region_names[j]!r} share no opening "
            f"wide enough for a robot of radius {robot_radius}"
        )
    (mx, my), (nx, ny) = op.midpoint, op.normal
    ri, rj = workspace.regions[i].shape, workspace.regions[j].shape
    d = robot_radius + 0.2
    while d > 1e-3 and not (ri.contains(mx - d * nx, my - d * ny) and rj.contains(mx + d * nx, my + d * ny)):
        d /= 2
    return [(mx - d * nx, my - d * ny), (mx, my), (mx + d * nx, my + d * ny), cv]


class WaypointFollower:
    """Follows ``waypoints`` with :func:`navigate`: intermediate points are passed within
    ``pass_tolerance``, the last one is reached within ``tolerance``; ``done`` once reached."""

    def __init__(
        self,
        spec: RobotSpec,
        waypoints: Sequence[Sequence[float]],
        *,
        tolerance: float = 0.05,
        pass_tolerance: float = 0.1,
    ) -> None:
        self.spec = spec
        self.waypoints = [(float(p[0]), float(p[1])) for p in waypoints]
        self.tolerance = tolerance
        self.pass_tolerance = max(pass_tolerance, tolerance)
        self.index = 0

    @property
    def done(self) -> bool:
        return self.index >= len(self.waypoints)

    def __call__(self, state: np.ndarray) -> np.ndarray:
        while not self.done:
            target = self.waypoints[self.index]
            last = self.index == len(self.waypoints) - 1
            tol = self.tolerance if last else self.pass_tolerance
            if math.hypot(target[0] - state[0], target[1] - state[1]) <= tol:
                self.index += 1
                continue
            return navigate(state, target, self.spec, tolerance=tol)
        return np.zeros(2, dtype=np.float32)


def drive_path(
    workspace: Workspace,
    spec: RobotSpec,
    waypoints: Sequence[Sequence[float]],
    *,
    dt: float = 0.1,
    max_steps: int = 2000,
    tolerance: float = 0.05,
) -> np.ndarray:
    """Simulate one robot from ``spec.start`` along ``waypoints``; returns the (T, 3) states."""
    from ltl_envs.world.sim import Simulation

    sim = Simulation(workspace, [spec], dt=dt)
    follower = WaypointFollower(spec, waypoints, tolerance=tolerance)
    states = [sim.state(0)]
    for _ in range(max_steps):
        if follower.done:
            break
        sim.step(follower(states[-1])[None, :])
        states.append(sim.state(0))
    return np.array(states)

