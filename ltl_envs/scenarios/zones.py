"""Zones: an open arena with coloured disk zones, resampled per episode (issue 19; DeepLTL's ZoneEnv).

:func:`zones_scenario` builds one layout: a square arena of side ``size`` (m) without inner walls,
``per_colour`` disk zones of radius ``zone_radius`` for each colour of ``colours`` (8 zones of the 4
colours ``blue, green, magenta, yellow`` by default) and one robot. The zones are named
``blue_0, blue_1, ...`` but the names are not propositions (``Region(name_is_prop=False)``): the
propositions are the colours. The zones lie in free space (``partition=False``).

The layout is drawn from a :class:`numpy.random.Generator` (``rng``, or ``default_rng(seed)``), so
the same generator state gives the same layout. Guarantees (by rejection, bounded by
``max_tries`` draws per zone and for the start, else :class:`~ltl_envs.errors.ResourceLimitError`):

- every zone centre keeps ``zone_radius + 2·robot_radius + MARGIN`` from the arena's walls, and
  two zones are at least ``2·robot_radius + 2·MARGIN`` apart (edge to edge): the robot's disk fits
  between any two zones and between a zone and a wall, so the free space is connected and every
  zone can be reached from anywhere in it without entering another zone;
- the robot starts in free space: its disk keeps ``MARGIN`` from every zone and from the walls
  (heading uniform in [-π, π)); its start letter is empty.

:func:`zones_layout` is the per-episode form an env calls at reset: ``zones_layout(rng, **kwargs)``
(``LtlEnv(layouts="zones")``, :mod:`ltl_envs.envs.layout_source`).
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from ltl_envs.errors import ParameterError, ResourceLimitError
from ltl_envs.scenarios.schema import Scenario, TaskSpec, check_task
from ltl_envs.world.geometry import Circle, Region
from ltl_envs.world.robot import DYNAMICS, RobotSpec
from ltl_envs.world.workspace import Workspace

__all__ = ["zones_scenario", "zones_layout", "COLOURS", "MARGIN", "DEFAULT_TASK"]

#: the default colours (the propositions of ``ltl_envs/Zones-v0``)
COLOURS = ("blue", "green", "magenta", "yellow")
#: clearance (m) kept between zones, walls and the start beyond the robot's diameter (module docstring)
MARGIN = 0.05
#: the task of a Zones env without a sampler
DEFAULT_TASK = "!yellow U (blue && (!magenta U green))"
_BATCH = 64  # candidates drawn at once per zone


def _positive(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not math.isfinite(float(value)) or float(value) <= 0:
        raise ParameterError(f"zones_scenario: {name} must be a positive finite number, got {value!r}")
    return float(value)


def _count(name: str, value: Any, least: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or int(value) < least:
        raise ParameterError(f"zones_scenario: {name} must be an integer >= {least}, got {value!r}")
    return int(value)


def _draw_point(rng: np.random.Generator, lo: float, hi: float, ok, max_tries: int, what: str) -> np.ndarray:
    """The first of up to ``max_tries`` uniform points of [lo, hi]^2 that ``ok(points) -> bool mask`` accepts."""
    tried = 0
    while tried < max_tries:
        n = min(_BATCH, max_tries - tried)
        pts = rng.uniform(lo, hi, size=(n, 2))
        good = np.flatnonzero(ok(pts))
        if len(good):
            return pts[good[0]]
        tried += n
    raise ResourceLimitError(f"zones_scenario: no room for {what} after {max_tries} draws; use a larger "
                             f"size or fewer/smaller zones", limit="max_tries", value=max_tries, reached=max_tries)


def zones_scenario(seed: int = 0, *, rng: np.random.Generator | None = None, colours: Sequence[str] = COLOURS,
                   per_colour: int = 2, size: float = 6.0, zone_radius: float = 0.4, robot_radius: float = 0.15,
                   dynamics: str = "single_integrator", task: str | None = None, dt: float = 0.05,
                   max_episode_steps: int = 1000, max_tries: int = 10_000) -> Scenario:
    """One Zones layout (module docstring), drawn from ``rng`` or else ``default_rng(seed)``.

    The robot moves at up to 1 m/s per action component (``RobotSpec`` defaults), so with the
    defaults (6 m arena, ``dt = 0.05`` s) crossing the arena takes 85–120 steps and an episode is
    ``max_episode_steps = 1000`` steps (DeepLTL's horizon).

    >>> sc = zones_scenario(seed=3)
    >>> sc.propositions, len(sc.workspace.regions), sc.workspace.partition
    (('blue', 'green', 'magenta', 'yellow'), 8, False)
    >>> sc.workspace.label_at(*sc.robot.start)
    frozenset()
    """
    if rng is None:
        rng = np.random.default_rng(_count("seed", seed, 0))
    elif not isinstance(rng, np.random.Generator):
        raise ParameterError(f"zones_scenario: rng must be a numpy.random.Generator, got {type(rng).__name__}")
    colours = tuple(colours) if not isinstance(colours, str) else (colours,)
    if not colours or len(set(colours)) != len(colours) or not all(isinstance(c, str) for c in colours):
        raise ParameterError(f"zones_scenario: colours must be distinct proposition names, got {colours!r}")
    per_colour = _count("per_colour", per_colour, 1)
    size = _positive("size", size)
    big_r = _positive("zone_radius", zone_radius)
    r = _positive("robot_radius", robot_radius)
    if dynamics not in DYNAMICS:
        raise ParameterError(f"zones_scenario: dynamics must be one of {DYNAMICS}, got {dynamics!r}")
    max_tries = _count("max_tries", max_tries, 1)
    lo, hi = big_r + 2 * r + MARGIN, size - (big_r + 2 * r + MARGIN)
    if hi <= lo:
        raise ParameterError(f"zones_scenario: an arena of size {size:g} has no room for zones of radius "
                             f"{big_r:g} and a robot of radius {r:g}")
    apart = 2 * big_r + 2 * r + 2 * MARGIN
    centres: list[np.ndarray] = []
    for k in range(len(colours) * per_colour):
        placed = np.array(centres).reshape(-1, 2)

        def ok(pts, placed=placed):
            if not len(placed):
                return np.ones(len(pts), dtype=bool)
            d = np.hypot(pts[:, None, 0] - placed[None, :, 0], pts[:, None, 1] - placed[None, :, 1])
            return (d >= apart).all(axis=1)

        centres.append(_draw_point(rng, lo, hi, ok, max_tries, f"zone {k + 1}"))
    c = np.array(centres)

    def start_ok(pts):
        d = np.hypot(pts[:, None, 0] - c[None, :, 0], pts[:, None, 1] - c[None, :, 1])
        return (d >= big_r + r + MARGIN).all(axis=1)

    start = _draw_point(rng, r + MARGIN, size - r - MARGIN, start_ok, max_tries, "the robot's start")
    heading = float(rng.uniform(-math.pi, math.pi))
    regions = [Region(f"{colour}_{i}", Circle((float(c[k][0]), float(c[k][1])), big_r), frozenset({colour}),
                      name_is_prop=False)
               for k, (colour, i) in enumerate((col, i) for col in colours for i in range(per_colour))]
    ws = Workspace((0.0, 0.0, size, size), regions, partition=False)
    robot = RobotSpec(name="robot", start=(float(start[0]), float(start[1])), heading=heading, radius=r,
                      dynamics=dynamics)
    text = DEFAULT_TASK if task is None and set(colours) >= {"yellow", "blue", "magenta", "green"} \
        else (task or f"F {colours[0]}")
    spec = TaskSpec(formula=text)
    check_task(spec, ws.propositions, scenario="Zones")
    return Scenario(name="Zones", description=f"{len(regions)} zones of {len(colours)} colours in a "
                    f"{size:g} m open arena (DeepLTL's ZoneEnv).", workspace=ws, robots=(robot,), task=spec,
                    max_episode_steps=_count("max_episode_steps", max_episode_steps, 1), dt=_positive("dt", dt))


def zones_layout(rng: np.random.Generator, **kwargs: Any) -> Scenario:
    """The layout of one episode: :func:`zones_scenario` drawn from the episode's generator ``rng``."""
    kwargs.pop("seed", None)
    return zones_scenario(rng=rng, **kwargs)
