"""The pymunk simulation of robots in a workspace (thesis Sec. 2.2, eq. 2.11).

One fresh ``pymunk.Space`` per :class:`Simulation` (zero gravity, explicit iterations); the env
builds a new Simulation on every reset, so the same seed and actions give the same trajectory.
Walls and the outer boundary are static segments of radius ``thickness / 2``, obstacles static
circles/polygons, robots dynamic disks with infinite moment that collide with all of them and
with each other.

How robots are driven
---------------------
Chipmunk integrates positions *before* it solves contacts, so a velocity written before every
``Space.step`` would overwrite the contact response and let a robot tunnel through a wall. Each
step therefore projects the commanded velocity against the robot's current contacts (removing the
component into the contact normal and adding a small push-out for any penetration) before writing
it. This keeps commands lag-free (the action of step t moves the robot in step t), stops robots at
walls, and costs well under a microsecond when there is no contact. The unicycle (eq. 2.11) is
driven the same way with velocity v·(cos θ, sin θ) and angular velocity ω.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from ltl_envs.world.geometry import Circle, Polygon, Rect, is_convex
from ltl_envs.world.robot import RobotSpec
from ltl_envs.world.workspace import Workspace

__all__ = ["Simulation", "SOLVER_ITERATIONS", "COLLISION_SLOP"]

#: constraint solver iterations of every space (pymunk default is 10)
SOLVER_ITERATIONS = 10
#: allowed overlap before contacts push back (m); pymunk's default 0.1 is too large for 0.2 m robots
COLLISION_SLOP = 1e-3
#: fraction of a penetration removed per step by the push-out velocity
_PUSH_OUT = 0.5
_ROBOT_COLLISION_TYPE = 1

try:  # pymunk's cffi binding; the public Arbiter API is the (slower) fallback
    from pymunk._chipmunk_cffi import lib as _lib

    _lib.cpArbiterGetNormal, _lib.cpArbiterGetDepth, _lib.cpArbiterGetCount  # noqa: B018
except (ImportError, AttributeError):  # pragma: no cover
    _lib = None


class Simulation:
    """Robots in a workspace, stepped at a fixed ``dt`` with ``substeps`` physics steps per step.

    Parameters
    ----------
    workspace : Workspace
    robots : sequence of RobotSpec
        Robot i starts at ``robots[i].start`` with heading ``robots[i].heading``.
    dt : float
        Duration of one :meth:`step` (s).
    substeps : int
        Physics steps per :meth:`step`; commands are re-projected against contacts each substep.
    rng : numpy Generator or seed, optional
        Kept as ``self.rng`` for stochastic extensions; the dynamics are deterministic.

    Notes
    -----
    A contact is detected in the step that makes it, so a robot can overlap a wall by at most
    one step of motion (``max_speed * dt / substeps``) before the push-out removes the overlap;
    its center never crosses a wall thicker than that.

    Examples
    --------
    A robot in the office's room r1 driving east stops at the wall x = 4 (thickness 0.05):

    >>> import numpy as np
    >>> from ltl_envs.scenarios import load_scenario
    >>> ws = load_scenario("OfficeDeliver").workspace
    >>> sim = Simulation(ws, [RobotSpec(start=(3.0, 5.75), radius=0.2)], dt=0.1)
    >>> for _ in range(30):
    ...     sim.step(np.array([[1.0, 0.0]]))
    >>> x, y = sim.position(0)
    >>> f"{x:.2f} {y:.2f}", sorted(sim.label(0))
    ('3.78 5.75', ['r1'])
    """

    def __init__(
        self,
        workspace: Workspace,
        robots: Sequence[RobotSpec],
        *,
        dt: float = 0.1,
        substeps: int = 1,
        rng: np.random.Generator | int | None = None,
    ) -> None:
        import pymunk

        if not dt > 0:
            raise ValueError(f"dt must be positive, got {dt}")
        if int(substeps) < 1:
            raise ValueError(f"substeps must be at least 1, got {substeps}")
        self.workspace = workspace
        self.robots: tuple[RobotSpec, ...] = tuple(robots)
        if not self.robots:
            raise ValueError("a simulation needs at least one robot")
        self.dt = float(dt)
        self.substeps = int(substeps)
        self.rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        self.n_robots = len(self.robots)
        self.time = 0.0
        self.steps = 0

        space = pymunk.Space()
        space.gravity = (0.0, 0.0)
        space.iterations = SOLVER_ITERATIONS
        space.collision_slop = COLLISION_SLOP
        space.damping = 1.0
        static = space.static_body
        shapes = []
        for w in workspace.all_walls:
            shapes.append(pymunk.Segment(static, w.a, w.b, w.thickness / 2))
        for o in workspace.obstacles:
            s = o.shape
            if isinstance(s, Circle):
                shapes.append(pymunk.Circle(static, s.radius, offset=s.center))
            elif isinstance(s, Rect) or (isinstance(s, Polygon) and is_convex(s.points)):
                shapes.append(pymunk.Poly(static, list(s.vertices())))
            else:  # non-convex polygon: its boundary as thin segments
                shapes.extend(pymunk.Segment(static, a, b, 0.01) for a, b in s.edges())
        for sh in shapes:
            sh.friction = 0.0
            sh.elasticity = 0.0
        space.add(*shapes)

        self._bodies = []
        for spec in self.robots:
            body = pymunk.Body(1.0, float("inf"))
            body.position = spec.start
            body.angle = spec.heading
            circle = pymunk.Circle(body, spec.radius)
            circle.friction = 0.0
            circle.elasticity = 0.0
            circle.collision_type = _ROBOT_COLLISION_TYPE
            space.add(body, circle)
            self._bodies.append(body)
        self.space = space
        self._h = self.dt / self.substeps
        self._unicycle = [spec.dynamics == "unicycle" for spec in self.robots]
        self._limits = [tuple(float(v) for v in spec.action_high) for spec in self.robots]
        # single integrators have no physical heading: keep the direction of the last motion
        self._heading = [spec.heading for spec in self.robots]
        self._push = _PUSH_OUT / self._h
        self._action_shape = (self.n_robots, 2)

    # ------------------------------------------------------------------ stepping
    def _project(self, arbiter, v: list) -> None:
        """Remove the velocity component into a contact and push out of any penetration."""
        if _lib is not None:  # chipmunk accessors: no Vec2d / ContactPointSet objects
            arb = arbiter._arbiter
            n = _lib.cpArbiterGetNormal(arb)
        else:
            arb = None
            n = arbiter.normal  # from this robot toward the other shape
        nx, ny = n.x, n.y
        dot = v[0] * nx + v[1] * ny
        if dot > 0.0:  # only a robot pressing into a contact needs the penetration depth
            pen = 0.0
            if arb is not None:
                for k in range(_lib.cpArbiterGetCount(arb)):
                    d = _lib.cpArbiterGetDepth(arb, k)
                    if d < pen:
                        pen = d
            else:
                for p in arbiter.contact_point_set.points:
                    if p.distance < pen:
                        pen = p.distance
            dot += max(0.0, -pen - COLLISION_SLOP) * self._push
            v[0] -= dot * nx
            v[1] -= dot * ny

    def step(self, actions: np.ndarray) -> None:
        """Apply ``actions`` (shape (n_robots, 2), clipped to each robot's bounds) for ``dt``."""
        if actions.__class__ is np.ndarray and actions.shape == self._action_shape:
            rows = actions.tolist()  # fast path: already the right array (any float dtype)
        else:
            rows = np.asarray(actions, dtype=float).reshape(self.n_robots, 2).tolist()
        bodies, unicycle, limits = self._bodies, self._unicycle, self._limits
        for k in range(self.n_robots):
            u0, u1 = rows[k]
            if u0 != u0 or u1 != u1:
                raise ValueError(f"action of robot {k} contains NaN: {rows[k]}")
            h0, h1 = limits[k]
            rows[k] = (h0 if u0 > h0 else (-h0 if u0 < -h0 else u0), h1 if u1 > h1 else (-h1 if u1 < -h1 else u1))
        space_step, h, project = self.space.step, self._h, self._project
        for _ in range(self.substeps):
            for k in range(self.n_robots):
                body = bodies[k]
                u0, u1 = rows[k]
                if unicycle[k]:
                    th = body.angle
                    v = [u0 * math.cos(th), u0 * math.sin(th)]
                    body.angular_velocity = u1
                else:
                    v = [u0, u1]
                    if u0 != 0.0 or u1 != 0.0:
                        self._heading[k] = math.atan2(u1, u0)
                body.each_arbiter(project, v)
                body.velocity = (v[0], v[1])
            space_step(h)
        self.time += self.dt
        self.steps += 1

    # ------------------------------------------------------------------ state
    def states(self) -> np.ndarray:
        """A fresh ``(n_robots, 3)`` float64 array of x, y, heading (rad)."""
        out = np.empty((self.n_robots, 3))
        for k, body in enumerate(self._bodies):
            x, y = body.position
            out[k, 0] = x
            out[k, 1] = y
            out[k, 2] = body.angle if self._unicycle[k] else self._heading[k]
        return out

    def state(self, i: int) -> np.ndarray:
        x, y = self._bodies[i].position
        th = self._bodies[i].angle if self._unicycle[i] else self._heading[i]
        return np.array([x, y, th])

    def position(self, i: int) -> tuple[float, float]:
        x, y = self._bodies[i].position
        return (x, y)

    def label(self, i: int) -> frozenset[str]:
        """The label L(x_i) of robot i's position (:meth:`Workspace.label_at`)."""
        x, y = self._bodies[i].position
        return self.workspace.label_at(x, y)

    def region(self, i: int) -> int:
        x, y = self._bodies[i].position
        return self.workspace.region_at(x, y)

    def set_state(self, i: int, x: float, y: float, heading: float | None = None) -> None:
        """Teleport robot i (velocity reset to zero)."""
        body = self._bodies[i]
        body.position = (float(x), float(y))
        body.velocity = (0.0, 0.0)
        if heading is not None:
            body.angle = float(heading)
            self._heading[i] = float(heading)
        self.space.reindex_shapes_for_body(body)
