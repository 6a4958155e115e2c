"""Soundness of Zones layouts at scale: ``verify_abstraction`` and the free-space start routes on N layouts.

``python -m benchmarks zones_layouts [--layouts 1000] [--seed 0] [--dynamics single_integrator]``
draws N layouts of :func:`ltl_envs.scenarios.zones_scenario` (seeds ``seed .. seed+N-1``) and checks,
at the env's ``dt``, that every region-graph edge is realised by the navigation controller
(:func:`ltl_envs.world.verify_abstraction`) and that the planner's route from the start into every zone
(:func:`ltl_envs.world.control.free_space_path`, followed by the waypoint controller) enters no other
zone. Prints the layouts, edges and routes checked, the failures (seed and edge) and the seconds.
CI checks 100 layouts at a coarser ``dt`` (tests/envs/test_zones.py).
"""

from __future__ import annotations

import argparse
import time

from tqdm import tqdm

from ltl_envs.scenarios import zones_scenario
from ltl_envs.world import verify_abstraction
from ltl_envs.world.control import WaypointFollower, free_space_path
from ltl_envs.world.membership import RegionMembership
from ltl_envs.world.sim import Simulation

__all__ = ["main", "route_failures"]


def route_failures(sc, max_steps: int = 2000) -> list[str]:
    """The zones whose free-space route from ``sc``'s start fails (no route, another zone entered, not reached)."""
    ws, robot = sc.workspace, sc.robot
    bad = []
    for j, name in enumerate(ws.region_names):
        route = free_space_path(ws, robot.start, j, robot.radius)
        if route is None:
            bad.append(f"{name}: no route")
            continue
        sim = Simulation(ws, [robot], dt=sc.dt)
        member = RegionMembership(ws, [robot.radius])
        member.reset([sim.position(0)])
        follower = WaypointFollower(robot, route, tolerance=0.05)
        ok = False
        for _ in range(max_steps):
            action = follower(sim.state(0))
            if follower.done:
                ok = member.current[0] == j
                break
            sim.step(action[None, :])
            if member.update([sim.position(0)])[0] not in (-1, j):
                break
        if not ok:
            bad.append(f"{name}: not reached without entering another zone")
    return bad


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m benchmarks zones_layouts", description=__doc__.splitlines()[0])
    p.add_argument("--layouts", type=int, default=1000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--dynamics", default="single_integrator", choices=("single_integrator", "unicycle"))
    args = p.parse_args(argv)
    t0 = time.perf_counter()
    edges = routes = 0
    failures = []
    for seed in tqdm(range(args.seed, args.seed + args.layouts), desc="layouts", mininterval=5.0):
        sc = zones_scenario(seed=seed, dynamics=args.dynamics)
        edges += sum(1 for u, v in sc.workspace.region_graph(sc.robot.radius).edges() if u != v)
        failures += [(seed, e) for e in verify_abstraction(sc.workspace, sc.robot, dt=sc.dt)]
        routes += len(sc.workspace.regions)
        failures += [(seed, r) for r in route_failures(sc)]
    print(f"suite zones_layouts   layouts {args.layouts} from seed {args.seed}   dynamics {args.dynamics}")
    print(f"edges checked {edges}   start routes checked {routes}   failures {len(failures)}   "
          f"seconds {time.perf_counter() - t0:.1f}")
    for seed, what in failures[:20]:
        print(f"  seed {seed}: {what}")
    return 0
