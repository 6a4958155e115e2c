"""Check that the region graph is a sound abstraction of the continuous robot (thesis Sec. 2.4).

Def. 2.3 assumes that for every edge (π_i, π_j) of the FTS a controller drives the robot from
π_i into π_j without visiting a third region. :func:`verify_abstraction` tests that assumption
by simulation with the controllers of :mod:`ltl_envs.world.control`. :func:`region_abstraction` is
the finite abstraction (regions, and free space when the regions lie in it) on which an env decides
whether a task is satisfiable at all (``LtlEnv(feasible_only=True)``, :mod:`ltl_envs.envs.feasibility`).
"""

from __future__ import annotations

from dataclasses import replace
from typing import NamedTuple, Sequence

from ltl_envs.world.control import WaypointFollower, free_point, waypoints_between
from ltl_envs.world.robot import RobotSpec
from ltl_envs.world.sim import Simulation
from ltl_envs.world.workspace import Workspace

__all__ = ["verify_abstraction", "region_abstraction", "RegionAbstraction", "FREE_SPACE"]


def verify_abstraction(
    workspace: Workspace,
    robot: RobotSpec,
    *,
    max_steps: int = 2000,
    dt: float = 0.1,
    tolerance: float = 0.05,
    labels: str = "footprint",
) -> list[tuple[str, str]]:
    """The edges of ``region_graph(robot.radius)`` that the navigation controller cannot realise.

    For each non-self-loop edge (u, v) a fresh :class:`Simulation` starts the robot at u's free point
    (:func:`~ltl_envs.world.control.free_point`, the centre when that is free; with ``robot.heading``)
    and follows :func:`waypoints_between`. The edge fails if the robot does
    not reach v's free point within ``max_steps`` steps, or if it ever stands in a region other than
    u and v (free space between regions is allowed). Returns the failed edges, in graph order.

    The region the robot stands in is read as the env reads it: by ``labels="footprint"``
    (:mod:`ltl_envs.world.membership`, hysteresis) or ``"center"`` (the centre point).
    """
    from ltl_envs.world.membership import RegionMembership

    graph = workspace.region_graph(robot.radius)
    failed: list[tuple[str, str]] = []
    for u, v in graph.edges():
        if u == v:
            continue
        i, j = workspace.region_index(u), workspace.region_index(v)
        spec = replace(robot, start=free_point(workspace, i, robot.radius))
        sim = Simulation(workspace, [spec], dt=dt)
        follower = WaypointFollower(spec, waypoints_between(workspace, i, j, robot_radius=robot.radius),
                                    tolerance=tolerance)
        member = RegionMembership(workspace, [robot.radius], rule=labels)
        member.reset([sim.position(0)])
        ok = False
        for _ in range(max_steps):
            state = sim.state(0)
            action = follower(state)
            if follower.done:
                ok = member.current[0] == j
                break
            sim.step(action[None, :])
            k = member.update([sim.position(0)])[0]
            if k not in (i, j, -1):
                break
        if not ok:
            failed.append((u, v))
    return failed


class RegionAbstraction(NamedTuple):
    """A finite abstraction of where the robot can be: nodes with labels, successor lists, initial nodes.

    ``names[n]`` and ``labels[n]`` per node: the workspace's regions in order, then, when the
    regions lie in free space (``partition=False``), the node ``"free space"`` (label ∅).
    ``succ[n]`` includes ``n`` itself (staying). ``initial`` are the nodes the robot may start in.
    """

    names: tuple[str, ...]
    labels: tuple[frozenset[str], ...]
    succ: tuple[tuple[int, ...], ...]
    initial: tuple[int, ...]


#: the name of the free-space node of :func:`region_abstraction`
FREE_SPACE = "free space"


def region_abstraction(workspace: Workspace, robot_radius: float, initial: Sequence[int]) -> RegionAbstraction:
    """The region abstraction (thesis Def. 2.3) on which a task's satisfiability is decided.

    A partition: the region graph ``workspace.region_graph(robot_radius)`` (``initial`` are region
    indices). Regions in free space: free space plus the regions, with edges between free space and
    every region both ways, and self-loops (``initial`` may hold -1: free space). This assumes, as
    :func:`ltl_envs.scenarios.zones_scenario` guarantees, that free space is connected and every
    region can be entered from it and left into it, and that regions do not touch (under footprint
    membership the robot passes free space between two of them).
    """
    names = list(workspace.region_names)
    labels = [r.props for r in workspace.regions]
    n = len(names)
    if workspace.partition:
        graph = workspace.region_graph(robot_radius)
        index = {name: k for k, name in enumerate(names)}
        succ = [sorted({index[v] for v in graph.successors(u)} | {k}) for k, u in enumerate(names)]
        init = tuple(int(k) for k in initial)
    else:
        names.append(FREE_SPACE)
        labels.append(frozenset())
        succ = [[k, n] for k in range(n)] + [list(range(n + 1))]
        init = tuple(n if int(k) < 0 else int(k) for k in initial)
    return RegionAbstraction(tuple(names), tuple(labels), tuple(tuple(s) for s in succ), init)
