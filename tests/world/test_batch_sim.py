"""BatchSimulation against N separate Simulations: bit-identical poses, contacts and corners included."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ltl_envs.scenarios import load_scenario
from ltl_envs.world.batch_sim import BatchSimulation
from ltl_envs.world.sim import Simulation
from ltl_envs.world.start import sample_starts


@pytest.mark.parametrize("name, dynamics, shard", [("OfficeDeliver", "single_integrator", 5),
                                                   ("OfficeDeliver", "unicycle", 64),
                                                   ("Surveillance", "single_integrator", 3)])
def test_batch_equals_separate_simulations(name, dynamics, shard):
    sc = load_scenario(name)
    robot = dataclasses.replace(sc.robots[0], dynamics=dynamics)
    n, rng = 12, np.random.default_rng(1)
    starts = [sample_starts(sc.workspace, [robot], sc.starts, np.random.default_rng(i))[0] for i in range(n)]
    sims = [Simulation(sc.workspace, [r], dt=sc.dt) for r in starts]
    batch = BatchSimulation(sc.workspace, robot, n, dt=sc.dt, shard=shard)
    batch.teleport(np.ones(n, bool), np.array([[*r.start, r.heading] for r in starts]))
    corners = []
    project = batch._template._project
    batch._template._project = lambda arb, v: (corners.append(1), project(arb, v))[1]
    hi = np.array(robot.action_high)
    for t in range(400):
        a = rng.uniform(-1.5, 1.5, (n, 2)) * hi  # beyond the bounds: clipped
        a[:, 0] = np.abs(a[:, 0]) * (1 if (t // 40) % 2 else -1)  # press into walls and corners
        a[:, 1] = np.abs(a[:, 1]) * (1 if (t // 60) % 2 else -1) if dynamics != "unicycle" else a[:, 1]
        for i, s in enumerate(sims):
            s.step(a[i:i + 1])
        batch.step(a)
        expected = np.concatenate([s.states() for s in sims])
        assert batch.states().tolist() == expected.tolist(), t
        if t in (150, 300):  # new episodes in a third of the worlds: fresh bodies, as fresh Simulations
            mask = np.zeros(n, bool)
            mask[t % 3::3] = True
            poses = np.array([[*r.start, r.heading] for r in
                              (sample_starts(sc.workspace, [robot], sc.starts, rng)[0] for _ in range(mask.sum()))])
            batch.teleport(mask, poses)
            for j, i in enumerate(np.flatnonzero(mask)):
                r = dataclasses.replace(robot, start=(poses[j, 0], poses[j, 1]), heading=poses[j, 2])
                sims[i] = Simulation(sc.workspace, [r], dt=sc.dt)
    if dynamics != "unicycle":
        assert corners  # some robot had two contacts at once (the per-body path ran)
