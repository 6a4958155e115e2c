"""N copies of a one-robot :class:`~ltl_envs.world.sim.Simulation` stepped as a few pymunk spaces.

The vector env (:mod:`ltl_envs.envs.vector`) keeps N independent worlds of the same workspace.
They share pymunk spaces of up to ``shard`` robots each: one copy of the static geometry per
space, robot bodies whose shapes are all in the same ``ShapeFilter`` group, so robots never touch
each other, only the walls and obstacles. (One space for all N is slower: robots starting in the
same region overlap, and chipmunk's broadphase pairs every overlapping pair before the group
filter drops it, O(N²) at the start of episodes; OfficeDeliver at N = 4,096 steps about 4× faster
in spaces of 64 than in one space.) Bodies are read and written with ``pymunk.batch`` into preallocated numpy buffers, and
the contact projection of :meth:`Simulation._project <ltl_envs.world.sim.Simulation>` (remove the
commanded velocity's component into a contact, push out of a penetration) runs in numpy over the
arbiters ``pymunk.batch.get_space_arbiters`` reports. The projection is sequential over a body's
contacts (each one sees the velocity the previous one left), so the few bodies with more than one
contact are projected by the single simulation's own per-arbiter function in their own arbiter
order; every other body gets the same arithmetic in numpy. Each robot's trajectory is therefore
the one a :class:`Simulation` of that robot alone computes, to the last bit (tested against it).

A reset gives one world a fresh robot body at its start pose, as a fresh Simulation has: the
space is never rebuilt, but the body is, because chipmunk keeps per-body solver state that pymunk
cannot clear (the bias velocity of the last penetration correction, applied in the next step, and
the cached contacts); a teleported old body moves differently in its first step.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ltl_envs.errors import ParameterError
from ltl_envs.world.robot import RobotSpec
from ltl_envs.world.sim import (_ROBOT_COLLISION_TYPE, COLLISION_SLOP, Simulation, check_dt, check_substeps,
                                required_substeps)
from ltl_envs.world.workspace import Workspace

__all__ = ["BatchSimulation"]


class BatchSimulation:
    """``n`` one-robot worlds of ``workspace`` in pymunk spaces of up to ``shard`` robots (module docstring).

    Parameters
    ----------
    workspace : Workspace
    robot : RobotSpec
        The robot of every world (dynamics, radius, speed limits); poses come from :meth:`teleport`.
    n : int
        Number of worlds.
    dt, substeps :
        As for :class:`~ltl_envs.world.sim.Simulation` (the substeps needed against tunnelling are
        the same, since every robot is the same).
    shard : int
        Robots per pymunk space.
    threads : int
        Threads stepping the spaces (chipmunk releases the GIL; each space steps exactly as alone).

    Examples
    --------
    Two worlds of the office: one robot drives east into the wall x = 4, the other stays (as the
    :class:`~ltl_envs.world.sim.Simulation` example, whose result it reproduces):

    >>> import numpy as np
    >>> from ltl_envs.scenarios import load_scenario
    >>> sim = BatchSimulation(load_scenario("OfficeDeliver").workspace, RobotSpec(radius=0.2), 2, dt=0.1)
    >>> sim.teleport(np.array([True, True]), np.array([[3.0, 5.75, 0.0], [1.0, 5.75, 0.0]]))
    >>> for _ in range(30):
    ...     sim.step(np.array([[1.0, 0.0], [0.0, 0.0]]))
    >>> [f"{x:.2f} {y:.2f}" for x, y in sim.positions]
    ['3.78 5.75', '1.00 5.75']
    """

    def __init__(self, workspace: Workspace, robot: RobotSpec, n: int, *, dt: float = 0.1, substeps: int = 1,
                 shard: int = 64, threads: int = 1) -> None:
        import pymunk
        import pymunk.batch as pb

        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ParameterError(f"num_envs must be a positive integer, got {n!r}")
        self.n = n = int(n)
        self.dt = check_dt(dt)
        self.substeps = max(check_substeps(substeps), required_substeps([robot], self.dt))
        self.robot = robot
        self.unicycle = robot.dynamics == "unicycle"
        self._pb = pb
        B, A = pb.BodyFields, pb.ArbiterFields
        self._read_fields = B.ANGLE | B.POSITION
        self._write_fields = B.VELOCITY | (B.ANGULAR_VELOCITY if self.unicycle else B(0))
        self._pose_fields = B.ANGLE | B.POSITION | B.VELOCITY | B.ANGULAR_VELOCITY
        self._arb_fields = A.BODY_A_ID | A.BODY_B_ID | A.NORMAL | A.CONTACT_COUNT | A.DISTANCE_1 | A.DISTANCE_2
        group = pymunk.ShapeFilter(group=1)  # one group: robots never collide with each other
        self._bodies, self._shapes, self._spaces = [], [], []
        ids = []
        for lo in range(0, n, shard):
            size = min(n, lo + shard) - lo
            # one robot's Simulation builds the space and its static geometry exactly as the single env does
            template = Simulation(workspace, [robot], dt=self.dt, substeps=self.substeps)
            space = template.space
            first = template._bodies[0]
            space.remove(first, *first.shapes)  # the space keeps its static geometry only
            bodies = []
            for _ in range(size):
                body = pymunk.Body(1.0, float("inf"))
                circle = pymunk.Circle(body, robot.radius)
                circle.friction = 0.0
                circle.elasticity = 0.0
                circle.collision_type = _ROBOT_COLLISION_TYPE
                circle.filter = group
                space.add(body, circle)
                bodies.append(body)
                self._shapes.append(circle)
            buf = pb.Buffer()
            pb.get_space_bodies(space, B.BODY_ID, buf)
            native = np.frombuffer(buf.int_buf(), dtype=np.uintp).tolist()
            # records follow native order: the robots as added, then the static body (kept at rest)
            if native != [b.id for b in bodies] + [space.static_body.id]:
                raise RuntimeError("pymunk.batch's body records are not the robots in the order added, then the "
                                   "static body")
            write = np.zeros((size + 1, 3 if self.unicycle else 2))
            wbuf = pb.Buffer()
            wbuf.set_float_buf(write)
            rows = np.arange(lo, lo + size)  # native record -> world (changes as bodies are replaced)
            self._spaces.append([lo, lo + size, space, write, wbuf, pb.Buffer(), pb.Buffer(), rows])
            self._bodies.extend(bodies)
            ids.extend(native[:-1])
        self._template = template
        self._h = template._h
        self._push = template._push
        self._limit = np.array(robot.action_high, dtype=float)
        self._ids = np.array(ids, dtype=np.uintp)
        self._index_ids()
        self._group = group
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
            raise ParameterError(f"threads must be a positive integer, got {threads!r}")
        self.threads = min(int(threads), len(self._spaces))
        self._pool = None
        if self.threads > 1:
            from concurrent.futures import ThreadPoolExecutor

            self._pool = ThreadPoolExecutor(self.threads, thread_name_prefix="ltl_envs-batch-sim")
            spaces = [shard[2] for shard in self._spaces]
            self._groups = [spaces[k::self.threads] for k in range(self.threads)]
        self.heading = np.zeros(n)  # single integrators: the direction of the last motion
        self.positions = np.zeros((n, 2))
        self.angles = np.zeros(n)
        self._v = np.zeros((n, 2))

    def _index_ids(self) -> None:
        order = np.argsort(self._ids)
        self._sorted_ids, self._sorted_env = self._ids[order], order

    # ------------------------------------------------------------------ poses
    def teleport(self, mask: np.ndarray, poses: np.ndarray) -> None:
        """Start the worlds of ``mask`` afresh: a new robot body at ``poses`` (k × 3: x, y, heading),
        at rest, without contacts or solver state (module docstring)."""
        import pymunk

        idx = np.flatnonzero(mask)
        if not len(idx):
            return
        self.heading[idx] = poses[:, 2]
        self.positions[idx] = poses[:, :2]
        self.angles[idx] = poses[:, 2]
        pb = self._pb
        radius = self.robot.radius
        for shard in self._spaces:
            lo, hi, space = shard[0], shard[1], shard[2]
            mine = idx[(idx >= lo) & (idx < hi)]
            if not len(mine):
                continue
            for i in mine.tolist():  # as Simulation builds its robot
                old = self._bodies[i]
                space.remove(old, *old.shapes)
                body = pymunk.Body(1.0, float("inf"))
                body.position = (float(self.positions[i, 0]), float(self.positions[i, 1]))
                body.angle = float(self.angles[i])
                circle = pymunk.Circle(body, radius)
                circle.friction = 0.0
                circle.elasticity = 0.0
                circle.collision_type = _ROBOT_COLLISION_TYPE
                circle.filter = self._group
                space.add(body, circle)
                self._bodies[i] = body
                self._shapes[i] = circle
                self._ids[i] = body.id
            buf = pb.Buffer()
            pb.get_space_bodies(space, pb.BodyFields.BODY_ID, buf)
            native = np.frombuffer(buf.int_buf(), dtype=np.uintp)[:-1]
            self._index_ids()
            rows = self._sorted_env[np.searchsorted(self._sorted_ids, native)]
            if not (self._ids[rows] == native).all():
                raise RuntimeError("pymunk.batch's body records are not this simulation's robots")
            shard[7] = rows
        self._index_ids()

    def states(self) -> np.ndarray:
        """A fresh ``(n, 3)`` array of x, y, heading (rad), as :meth:`Simulation.states`."""
        out = np.empty((self.n, 3))
        out[:, :2] = self.positions
        out[:, 2] = self.angles if self.unicycle else self.heading
        return out

    # ------------------------------------------------------------------ stepping
    def step(self, actions: np.ndarray, active: np.ndarray | None = None) -> None:
        """One step of ``dt`` for every world: ``actions`` (n × 2, finite) clipped to the robot's
        bounds; worlds outside ``active`` (a bool mask) get a zero command (the caller teleports
        them afterwards)."""
        h0, h1 = self._limit
        u = np.empty((self.n, 2))
        np.clip(actions[:, 0], -h0, h0, out=u[:, 0])
        np.clip(actions[:, 1], -h1, h1, out=u[:, 1])
        if active is not None:
            u[~active] = 0.0
        if not self.unicycle:
            moving = (u[:, 0] != 0.0) | (u[:, 1] != 0.0)
            self.heading = np.where(moving, np.arctan2(u[:, 1], u[:, 0]), self.heading)
        pb, v, h = self._pb, self._v, self._h
        for _ in range(self.substeps):
            if self.unicycle:
                th = self.angles
                v[:, 0] = u[:, 0] * np.cos(th)
                v[:, 1] = u[:, 0] * np.sin(th)
            else:
                v[:] = u
            self._project(v)
            for lo, hi, space, write, wbuf, rbuf, _, rows in self._spaces:
                write[:-1, :2] = v[rows]
                if self.unicycle:
                    write[:-1, 2] = u[rows, 1]
                pb.set_space_bodies(space, self._write_fields, wbuf)
            if self._pool is None:
                for shard in self._spaces:
                    shard[2].step(h)
            else:  # chipmunk runs without the GIL: the spaces step in parallel, each as it would alone
                list(self._pool.map(self._step_spaces, self._groups))
            for lo, hi, space, write, wbuf, rbuf, _, rows in self._spaces:
                rbuf.clear()
                pb.get_space_bodies(space, self._read_fields, rbuf)
                rec = np.frombuffer(rbuf.float_buf(), dtype=float).reshape(-1, 3)
                self.angles[rows] = rec[:-1, 0]
                self.positions[rows] = rec[:-1, 1:]

    def _step_spaces(self, spaces) -> None:
        h = self._h
        for space in spaces:
            space.step(h)

    def close(self) -> None:
        """Stop the stepping threads (if any) and drop the spaces."""
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None
        self._spaces = []
        self._bodies = []

    def _project(self, v: np.ndarray) -> None:
        """:meth:`Simulation._project` for every body's contacts, in place on ``v`` (n × 2)."""
        pb, ints, fls = self._pb, [], []
        for _, _, space, _, _, _, abuf, _ in self._spaces:
            abuf.clear()
            pb.get_space_arbiters(space, self._arb_fields, abuf)
            i = np.frombuffer(abuf.int_buf(), dtype=np.uintp)
            if len(i):
                ints.append(i)
                fls.append(np.frombuffer(abuf.float_buf(), dtype=float))
        if not ints:
            return
        ints = np.concatenate(ints).reshape(-1, 3)  # body a, body b, contact count
        fl = np.concatenate(fls).reshape(-1, 4)  # nx, ny, depth 1, depth 2
        touching = ints[:, 2] > 0  # the space also lists arbiters without contacts, which no body iterates
        if not touching.all():
            ints, fl = ints[touching], fl[touching]
            if not len(ints):
                return
        a_pos = np.searchsorted(self._sorted_ids, ints[:, 0])
        a_pos[a_pos >= self.n] = 0
        a_is_robot = self._sorted_ids[a_pos] == ints[:, 0]
        b_pos = np.searchsorted(self._sorted_ids, ints[:, 1])
        b_pos[b_pos >= self.n] = 0
        env = np.where(a_is_robot, self._sorted_env[a_pos], self._sorted_env[b_pos])
        sign = np.where(a_is_robot, 1.0, -1.0)  # the normal from this robot toward the other shape
        counts = np.bincount(env, minlength=self.n)
        single = counts[env] == 1
        e = env[single]
        nx = fl[single, 0] * sign[single]
        ny = fl[single, 1] * sign[single]
        vx, vy = v[e, 0], v[e, 1]
        dot = vx * nx + vy * ny
        press = dot > 0.0
        if press.any():
            depth1 = fl[single, 2]
            depth2 = np.where(ints[single, 2] > 1, fl[single, 3], 0.0)
            pen = np.minimum(np.minimum(depth1, 0.0), depth2)  # the single loop's running minimum from 0
            d = dot + np.maximum(0.0, -pen - COLLISION_SLOP) * self._push
            ep, dp = e[press], d[press]
            v[ep, 0] = vx[press] - dp * nx[press]
            v[ep, 1] = vy[press] - dp * ny[press]
        many = np.flatnonzero(counts > 1)
        if len(many):  # sequential over the body's own arbiters, in its own order: the single env's code
            project = self._template._project
            for i in many.tolist():
                row = [float(v[i, 0]), float(v[i, 1])]
                self._bodies[i].each_arbiter(project, row)
                v[i, 0], v[i, 1] = row
