"""The continuous half of the hybrid controller (thesis Alg. 5–6): realise one region-graph edge.

:class:`RegionController` drives one robot from the region it is in to an adjacent one, through
the door between them (:func:`~ltl_envs.world.control.waypoints_between`), with the navigation
law of :func:`~ltl_envs.world.control.navigate` (eq. 2.12 for unicycles), or holds it in a
region. The discrete half — which edge comes next — is the caller's:
:class:`planners.agents.PlannerAgent` walks one plan, :class:`planners.agents.TeamPlannerAgent`
walks every agent's projection of the joint run in step with its cluster. Both switch to the next
step when the robot is *labelled* in the next region: :meth:`RegionController.region` tracks the
env's membership rule (:mod:`ltl_envs.world.membership`: ``"footprint"`` hysteresis or
``"center"``) from the observed positions, so the switch happens at the step the env's letter
changes.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["RegionController", "format_move"]

#: steps without entering the next region before the route is recomputed through the region's free point
_STUCK_STEPS = 150
#: gap (m) kept between the robot's disk and a standing robot's when passing it
_PASS_GAP = 0.1


def format_move(space, move, action: int = 0):
    """``move`` (vx, vy) or (v, ω) clipped to a Box ``space``, or ``{"move", "action"}`` for a Dict one."""
    move = np.asarray(move, dtype=np.float32).reshape(2)
    if hasattr(space, "spaces") and "move" in getattr(space, "spaces", {}):
        box = space["move"]
        return {"move": np.clip(move, box.low, box.high).astype(np.float32), "action": int(action)}
    return np.clip(move, space.low, space.high).astype(np.float32)


class RegionController:
    """Moves between adjacent regions and holds in a region, for one robot in one workspace.

    State: the current route (waypoints, None when not moving; :meth:`pass_by` may insert one
    beside a standing robot), the waypoint reached, the steps spent on the current edge (after ``_STUCK_STEPS`` the route is recomputed through the
    current region's free point), and the region being held (decided once per stay whether
    drifting to its free point keeps the robot inside it).

    Targets are regions' free points (:func:`ltl_envs.world.control.free_point`: the centre when
    the robot fits there clear of obstacles, else the nearest point where it does), computed once
    per region and radius; routes inside a region go around obstacles
    (:func:`ltl_envs.world.control.inner_path`).
    """

    def __init__(self, workspace, robot, *, rule: str = "center") -> None:
        from ltl_envs.world.membership import RegionMembership

        self.workspace = workspace
        self.robot = robot
        self.membership = RegionMembership(workspace, [float(robot.radius)], rule=rule)
        self.reset()

    def start(self, pos) -> int:
        """Start tracking the labelled region at ``pos`` (x, y); returns it (-1 = free space)."""
        return self.membership.reset([pos[:2]])[0]

    def region(self, pos) -> int:
        """The region the env labels the robot in after it moved to ``pos`` (call once per step)."""
        return self.membership.update([pos[:2]])[0]

    def reset(self) -> None:
        self.route: list[tuple[float, float]] | None = None
        self.route_step = 0
        self.steps_on_edge = 0
        self.hold_key = None
        self.hold_ok = False
        self.passes: set = set()  # the waypoints pass_by inserted

    def allowed_segment(self, a, b, allowed: set[int], *, free: bool = True) -> bool:
        """Whether the straight move a→b stays within ``allowed`` regions (and free space if
        ``free``) with clearance for the robot."""
        from ltl_envs.world.control import segment_clear

        return segment_clear(self.workspace, a, b, float(self.robot.radius), allowed | ({-1} if free else set()))

    def target(self, k: int) -> tuple[float, float]:
        """The point of region ``k`` the robot aims at (its free point, computed once)."""
        from ltl_envs.world.control import free_point

        return free_point(self.workspace, k, float(self.robot.radius))

    def make_route(self, pos, cur: str, nxt: str, *, via_center: bool = False) -> list[tuple[float, float]]:
        """Waypoints from ``pos`` in region ``cur`` into the adjacent region ``nxt``; with
        ``via_center`` (or from outside ``cur``) through ``cur``'s free point first."""
        from ltl_envs.world.control import inner_path, waypoints_between

        ws = self.workspace
        r = float(self.robot.radius)
        i, j = ws.region_index(cur), ws.region_index(nxt)
        pos = (float(pos[0]), float(pos[1]))
        here = ws.region_at(*pos)
        via = via_center or here not in (i, -1)
        try:
            if via:
                pts = inner_path(ws, i, pos, self.target(i), r) + waypoints_between(ws, i, j, robot_radius=r)
            else:
                pts = waypoints_between(ws, i, j, robot_radius=r, start=pos)
        except ValueError:  # not adjacent for this radius (should not happen on a plan edge)
            pts = [self.target(j)]
        if not ws.partition and not via and not self.allowed_segment(pos, pts[0], {i, j}):
            pts.insert(0, self.target(i))
        return [(float(p[0]), float(p[1])) for p in pts]

    def follow(self, state) -> np.ndarray:
        """The command toward the next waypoint of the route (eq. 2.12)."""
        from ltl_envs.world.control import navigate

        route = self.route
        while self.route_step < len(route) - 1:
            p = route[self.route_step]
            if math.hypot(p[0] - state[0], p[1] - state[1]) > 0.1:
                break
            self.route_step += 1
        return navigate(state, route[self.route_step], self.robot, tolerance=0.02)

    def follow_route(self, state, route: list[tuple[float, float]]) -> np.ndarray:
        """One step along a given route (e.g. a start's free-space path), set on its first step."""
        if self.route is None:
            self.hold_key = None
            self.route = list(route)
            self.route_step = 0
        return self.follow(state)

    def move(self, state, cur: str, nxt: str, standing=()) -> np.ndarray:
        """One step of the edge ``cur`` → ``nxt`` (the route is planned on the edge's first step);
        ``standing``: (x, y, radius) of robots standing still nearby, passed beside (:meth:`pass_by`)."""
        if self.route is None:
            self.hold_key = None  # leaving: the next stay decides afresh how to hold
            self.route = self.make_route(state[:2], cur, nxt)
            self.route_step = 0
            self.steps_on_edge = 0
        self.steps_on_edge += 1
        if self.steps_on_edge % _STUCK_STEPS == 0:  # stuck (e.g. on a corner): go via the center
            self.route = self.make_route(state[:2], cur, nxt, via_center=True)
            self.route_step = 0
        if standing:
            ws = self.workspace
            self.pass_by(state, standing, {ws.region_index(cur), ws.region_index(nxt)})
        return self.follow(state)

    def pass_by(self, state, standing, allowed: set[int]) -> bool:
        """Re-route around a robot standing on the way: if the straight move to the current
        waypoint passes within both radii + :data:`_PASS_GAP` of a standing robot's centre, insert
        a waypoint beside it (on the robot's own side first, else the other), if the moves there
        and on stay within ``allowed`` regions (and free space outside a partition) clear of walls.
        Returns whether it inserted one."""
        route = self.route
        if not route or route[self.route_step] in self.passes:  # already on the way round one
            return False
        r = float(self.robot.radius)
        px, py = float(state[0]), float(state[1])
        wx, wy = route[self.route_step]
        dx, dy = wx - px, wy - py
        length2 = dx * dx + dy * dy
        if length2 < 1e-12:
            return False
        free = not self.workspace.partition
        for cx, cy, rb in standing:
            clear = r + float(rb) + _PASS_GAP
            t = min(1.0, max(0.0, ((cx - px) * dx + (cy - py) * dy) / length2))
            if math.hypot(px + t * dx - cx, py + t * dy - cy) >= clear or t <= 0.0:
                continue
            length = math.sqrt(length2)
            nx, ny = -dy / length, dx / length  # left of the direction of travel
            side = -1.0 if (cx - px) * nx + (cy - py) * ny > 0 else 1.0  # the side away from it
            for s in (side, -side):
                via = (cx + s * nx * (clear + 0.05), cy + s * ny * (clear + 0.05))
                if self.allowed_segment((px, py), via, allowed, free=free) and \
                        self.allowed_segment(via, (wx, wy), allowed, free=free):
                    route.insert(self.route_step, via)
                    self.passes.add(via)
                    return True
            return False
        return False

    def hold(self, state, region: str) -> np.ndarray:
        """Stay in ``region``: drift to its free point if the straight way there stays inside it."""
        from ltl_envs.world.control import navigate

        ws = self.workspace
        i = ws.region_index(region)
        c = self.target(i)
        if self.hold_key != region:  # decided once per stay region
            self.hold_key = region
            self.hold_ok = ws.region_at(float(state[0]), float(state[1])) == i and \
                self.allowed_segment(state[:2], c, {i}, free=False)
        if not self.hold_ok:
            return np.zeros(2, dtype=np.float32)
        return navigate(state, c, self.robot, tolerance=0.05)

    def enter(self, state, k: int) -> np.ndarray:
        """Toward the free point of region ``k`` (a start in free space: enter the plan's first region)."""
        from ltl_envs.world.control import navigate

        return navigate(state, self.target(k), self.robot, tolerance=0.02)
