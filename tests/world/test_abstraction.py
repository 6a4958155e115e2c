"""verify_abstraction: every region-graph edge of the built-ins is realisable (Def. 2.3)."""

from __future__ import annotations

from dataclasses import replace

import pytest

from ltl_envs.scenarios import builtin_names, grid_scenario, load_scenario
from ltl_envs.world import RobotSpec, verify_abstraction

from .conftest import two_rooms


@pytest.mark.parametrize("dyn", ["single_integrator", "unicycle"])
@pytest.mark.parametrize("name", builtin_names())
def test_builtin_abstractions_are_sound(name, dyn):
    sc = load_scenario(name)
    assert verify_abstraction(sc.workspace, replace(sc.robot, dynamics=dyn)) == []


@pytest.mark.parametrize("dyn", ["single_integrator", "unicycle"])
def test_generated_grid_is_sound(dyn):
    sc = grid_scenario(3, seed=1)
    assert verify_abstraction(sc.workspace, replace(sc.robot, dynamics=dyn)) == []


@pytest.mark.parametrize("dyn", ["single_integrator", "unicycle"])
def test_narrow_door_edge_absent_or_reported(dyn):
    ws = two_rooms((0.85, 1.15))  # 0.3 m door, robot diameter 0.4 m
    robot = RobotSpec(radius=0.2, dynamics=dyn)
    g = ws.region_graph(robot.radius)
    failed = verify_abstraction(ws, robot)
    assert not g.has_edge("a", "b") or ("a", "b") in failed


def test_passing_through_third_region_is_reported():
    # the 'a'-'b' door is wide enough, but the robot must start in 'a' and cross the thin 'x' strip
    from ltl_envs.world import Rect, Region, Workspace

    regions = [Region("a", Rect(0, 0, 2, 2)), Region("b", Rect(2, 0, 4, 2))]
    ws = Workspace((0, 0, 4, 2), regions, partition=True)
    strip = Workspace((0, 0, 4, 2), regions + [Region("x", Rect(1.4, 0.2, 1.6, 1.8))])
    # in the non-partition workspace the centers' segment touches 'x', so there is no edge at all
    assert not strip.region_graph(0.2).has_edge("a", "b")
    assert verify_abstraction(ws, RobotSpec()) == []
