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

Why robots cannot tunnel
------------------------
A contact is found in the substep that makes it, so a robot overlaps what it hits by at most one
substep of motion before the projection stops it. Its centre crosses a wall's centre line only
after moving ``radius + thickness / 2`` into it, enters an obstacle only after ``radius``, and
passes another robot only after the sum of both radii. The simulation therefore takes at least
``ceil(max_step / (SAFE_FRACTION · min radius))`` substeps per step, where ``max_step`` is the
farthest any robot can move in one step (``√2 · max_speed · dt`` for a single integrator,
``max_speed · dt`` for a unicycle); no body ever moves more than ``SAFE_FRACTION`` of the smallest
radius per substep, so no centre leaves the free space for any allowed ``dt``
(``tests/world/test_sim.py::test_no_tunnelling_at_max_speed`` drives every built-in into every
wall with random ``dt`` up to :data:`MAX_DT`). At the built-ins' ``dt = 0.1`` this is one substep.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from ltl_envs.errors import InvalidActionError, ParameterError
from ltl_envs.world.geometry import Circle, Polygon, Rect, is_convex
from ltl_envs.world.robot import RobotSpec
from ltl_envs.world.workspace import Workspace

__all__ = ["Simulation", "SOLVER_ITERATIONS", "COLLISION_SLOP", "SAFE_FRACTION", "MAX_DT", "MIN_DT", "MAX_SUBSTEPS",
           "required_substeps"]

#: constraint solver iterations of every space (pymunk default is 10)
SOLVER_ITERATIONS = 10
#: allowed overlap before contacts push back (m); pymunk's default 0.1 is too large for 0.2 m robots
COLLISION_SLOP = 1e-3
#: fraction of a penetration removed per step by the push-out velocity
_PUSH_OUT = 0.5
#: largest motion per substep, as a fraction of the smallest robot radius (see "Why robots cannot tunnel")
SAFE_FRACTION = 0.75
#: largest step duration ``dt`` (s) a simulation accepts
MAX_DT = 10.0
#: smallest step duration ``dt`` (s) a simulation accepts
MIN_DT = 1e-4
#: largest number of physics substeps per step (given or chosen automatically)
MAX_SUBSTEPS = 10_000
_ROBOT_COLLISION_TYPE = 1

try:  # pymunk's cffi binding; the public Arbiter API is the (slower) fallback
    from pymunk._chipmunk_cffi import lib as _lib

    _lib.cpArbiterGetNormal, _lib.cpArbiterGetDepth, _lib.cpArbiterGetCount  # noqa: B018
except (ImportError, AttributeError):  # pragma: no cover
    _lib = None


def required_substeps(robots: Sequence[RobotSpec], dt: float) -> int:
    """The fewest substeps per step of ``dt`` seconds in which no robot moves more than
    ``SAFE_FRACTION`` of the smallest robot radius per substep (see the module docstring)."""
    if not robots:
        return 1
    reach = max(spec.max_speed * (1.0 if spec.dynamics == "unicycle" else math.sqrt(2.0)) for spec in robots)
    limit = SAFE_FRACTION * min(spec.radius for spec in robots)
    return max(1, math.ceil(reach * dt / limit * (1.0 - 1e-12)))


def check_dt(dt) -> float:
    if isinstance(dt, bool) or not isinstance(dt, (int, float, np.integer, np.floating)):
        raise ParameterError(f"dt must be a number of seconds in [{MIN_DT:g}, {MAX_DT:g}], got {type(dt).__name__} {dt!r}")
    value = float(dt)
    if not (math.isfinite(value) and MIN_DT <= value <= MAX_DT):
        hint = (f"; any dt up to {MAX_DT:g} s is safe (substeps are chosen automatically)"
                if math.isfinite(value) and value > MAX_DT else "")
        raise ParameterError(f"dt must be a finite number of seconds in [{MIN_DT:g}, {MAX_DT:g}], got {dt!r}{hint}")
    return value


def check_substeps(substeps) -> int:
    if isinstance(substeps, bool) or not isinstance(substeps, (int, np.integer)):
        raise ParameterError(f"substeps must be an integer in [1, {MAX_SUBSTEPS}], got "
                             f"{type(substeps).__name__} {substeps!r}")
    if not 1 <= int(substeps) <= MAX_SUBSTEPS:
        raise ParameterError(f"substeps must be an integer in [1, {MAX_SUBSTEPS}], got {substeps!r}")
    return int(substeps)


class Simulation:
    """Robots in a workspace, stepped at a fixed ``dt`` with ``substeps`` physics steps per step.

    Parameters
    ----------
    workspace : Workspace
    robots : sequence of RobotSpec
        Robot i starts at ``robots[i].start`` with heading ``robots[i].heading``.
    dt : float
        Duration of one :meth:`step` (s), in [:data:`MIN_DT`, :data:`MAX_DT`].
    substeps : int
        The least number of physics steps per :meth:`step`, in [1, :data:`MAX_SUBSTEPS`]; raised to
        :func:`required_substeps` when that is larger (``self.substeps`` is the number used).
        Commands are re-projected against contacts each substep.

    Raises
    ------
    ParameterError
        ``dt`` or ``substeps`` out of range, or the robots' speeds and radii need more than
        :data:`MAX_SUBSTEPS` substeps at this ``dt``.

    Notes
    -----
    A contact is detected in the substep that makes it, so a robot can overlap a wall by at most
    one substep of motion (at most ``SAFE_FRACTION`` of its radius) before the push-out removes
    the overlap; its centre never crosses a wall, enters an obstacle or leaves the bounds.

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
    ) -> None:
        import pymunk

        self.dt = check_dt(dt)
        given = check_substeps(substeps)
        self.workspace = workspace
        self.robots: tuple[RobotSpec, ...] = tuple(robots)
        if not self.robots:
            raise ParameterError("a simulation needs at least one robot")
        needed = required_substeps(self.robots, self.dt)
        if needed > MAX_SUBSTEPS:
            raise ParameterError(
                f"dt={self.dt:g} s needs {needed} substeps (more than {MAX_SUBSTEPS}) so that no robot moves "
                f"more than {SAFE_FRACTION:g} of the smallest radius ({min(r.radius for r in self.robots):g} m) "
                f"per substep; use a smaller dt, slower or larger robots")
        self.substeps = max(given, needed)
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
        """Apply ``actions`` (shape (n_robots, 2), or (2,) for one robot; clipped to each robot's bounds)
        for ``dt``. Raises InvalidActionError for another shape or a non-finite value."""
        if actions.__class__ is np.ndarray and actions.shape == self._action_shape:
            rows = actions.tolist()  # fast path: already the right array (any float dtype)
        elif actions.__class__ is np.ndarray and actions.shape == (2,) and self.n_robots == 1:
            rows = [actions.tolist()]
        else:
            try:
                rows = np.asarray(actions, dtype=float).reshape(self.n_robots, 2).tolist()
            except (TypeError, ValueError):
                raise InvalidActionError(
                    f"expected {self.n_robots} action(s) of 2 numbers, shape {self._action_shape}, got "
                    f"{np.shape(actions) if not isinstance(actions, (str, bytes, dict)) else type(actions).__name__}"
                    f" {actions!r:.80}") from None
        bodies, unicycle, limits = self._bodies, self._unicycle, self._limits
        for k in range(self.n_robots):
            u0, u1 = rows[k]
            if u0 - u0 or u1 - u1:  # nan (truthy) for NaN and ±inf, 0.0 otherwise
                raise InvalidActionError(f"action of robot {k} must be finite, got {rows[k]}")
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
