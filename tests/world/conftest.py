"""Fixtures of the world tests: built-in workspaces and small hand-made ones."""

from __future__ import annotations

import pytest

from ltl_envs.scenarios import load_scenario
from ltl_envs.world import Rect, Region, RobotSpec, Wall, Workspace


@pytest.fixture(scope="session")
def office() -> Workspace:
    return load_scenario("OfficeDeliver").workspace


@pytest.fixture(scope="session")
def pickdrop():
    return load_scenario("PickDrop")


def two_rooms(door: tuple[float, float] | None, thickness: float = 0.05) -> Workspace:
    """Rooms a = [0,2]x[0,2] and b = [2,4]x[0,2]; a wall on x = 2 with an optional door (y0, y1)."""
    regions = [Region("a", Rect(0, 0, 2, 2)), Region("b", Rect(2, 0, 4, 2))]
    if door is None:
        walls = [Wall((2, 0), (2, 2), thickness)]
    else:
        walls = [Wall((2, 0), (2, door[0]), thickness), Wall((2, door[1]), (2, 2), thickness)]
    return Workspace((0, 0, 4, 2), regions, walls, partition=True)


@pytest.fixture
def robot() -> RobotSpec:
    return RobotSpec(start=(1.0, 1.0))
