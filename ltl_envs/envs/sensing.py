"""One robot's sensor in a partially-known workspace (thesis Sec. 3.3, eq. 3.17).

:class:`RobotSensing` holds, for one robot, the truth's :class:`~ltl_envs.world.knowledge.Belief`
(built once: the truth is static), the robot's *sensed belief* (its initial knowledge plus its own
sensing, nothing else) and the regions it perceives now. :meth:`RobotSensing.update` takes the
robot's position and returns the :class:`~ltl_envs.world.knowledge.Sense` of what changed in the
sensed belief, which :class:`~ltl_envs.envs.LtlEnv` puts in ``info["sensed"]``.

Cheap on every step: the distance from the robot to each region is 1-Lipschitz in its position,
so while the robot stays within ``slack = min_i |d_i - h|`` of the point of the last test no
region can enter or leave the sensing disk and nothing is computed; the test itself is one
vectorised pass over the regions (rectangles and disks as arrays, polygons by their own
``distance_many``). A perceived set seen before in the episode is not perceived again: with a
static truth it cannot tell anything new.

>>> from ltl_envs.scenarios import load_scenario
>>> sc = load_scenario("SurveillanceUnknown")
>>> sensing = RobotSensing(sc.workspace, sc.knowledge, sc.robot.radius, sensing_radius=1.0)
>>> sensed = sensing.reset((3.0, 5.0))   # the centre of s10: its neighbours are 1 m away
>>> sensed.labels, sorted(sensed.no_edges)   # only what is new: s6 is a4, and walled off from s10
((('s6', frozenset({'a4'}), frozenset()),), [('s10', 's6')])
>>> sensing.perceived_names
('s6', 's9', 's10', 's11')
>>> bool(sensing.update((3.1, 5.0)))     # the same regions: nothing new
False
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from ltl_envs.errors import ParameterError
from ltl_envs.world.geometry import Circle, Rect
from ltl_envs.world.knowledge import Belief, KnowledgeSpec, Sense, perceive

if TYPE_CHECKING:
    from gymnasium import spaces

    from ltl_envs.scenarios.schema import Scenario
    from ltl_envs.world.workspace import Workspace

__all__ = ["RobotSensing", "make_sensing"]

#: slack below which the perceived set is recomputed (guards float rounding at the disk's rim)
_SLACK_MARGIN = 1e-9


class RobotSensing:
    """The truth, one robot's sensed belief and the regions it perceives (Sec. 3.3).

    Parameters
    ----------
    truth : Workspace
        The workspace as it is.
    knowledge : KnowledgeSpec
        What the robot believes at the start (``KnowledgeSpec()``: everything).
    robot_radius : float
        The robot's radius (passable doors depend on it, Def. 2.3).
    sensing_radius : float
        h: the robot perceives the regions meeting the closed disk of this radius.
    source : str
        Who senses (``Sense.source`` of every report).
    """

    def __init__(self, truth: "Workspace", knowledge: KnowledgeSpec, robot_radius: float,
                 sensing_radius: float, source: str = "") -> None:
        self.workspace = truth
        self.truth: Belief = Belief.from_workspace(truth, robot_radius)
        self.initial: Belief = knowledge.belief(truth, robot_radius)
        self.senses = knowledge.senses
        self.radius = float(sensing_radius)
        self.source = source
        self.region_names: tuple[str, ...] = truth.region_names
        self.propositions: tuple[str, ...] = truth.propositions
        self._column = {p: j for j, p in enumerate(self.propositions)}
        # vectorised distance test: rectangles and disks as arrays, anything else by its shape
        rects = [(k, r.shape) for k, r in enumerate(truth.regions) if isinstance(r.shape, Rect)]
        disks = [(k, r.shape) for k, r in enumerate(truth.regions) if isinstance(r.shape, Circle)]
        self._rect_index = np.array([k for k, _ in rects], dtype=np.intp)
        self._rect_box = np.array([s.bounds for _, s in rects], dtype=float).reshape(-1, 4)
        self._disk_index = np.array([k for k, _ in disks], dtype=np.intp)
        self._disk = np.array([(*s.center, s.radius) for _, s in disks], dtype=float).reshape(-1, 3)
        done = {k for k, _ in rects} | {k for k, _ in disks}
        self._others = [(k, r.shape) for k, r in enumerate(truth.regions) if k not in done]
        self._nothing = Sense(source=source)
        self.reset_belief()

    # ------------------------------------------------------------------ state
    def reset_belief(self) -> None:
        """Back to the initial belief, nothing perceived (call :meth:`reset` to sense)."""
        self.belief: Belief = self.initial.copy()
        self.perceived = np.zeros(len(self.region_names), dtype=bool)
        self._key = b""
        self._sensed_sets: set[bytes] = set()
        self._anchor = (math.inf, math.inf)
        self._slack = -1.0
        self._belief_rows: np.ndarray | None = None

    @property
    def perceived_names(self) -> tuple[str, ...]:
        """The regions perceived at the last update, in workspace order."""
        return tuple(self.region_names[k] for k in np.flatnonzero(self.perceived))

    def distances(self, x: float, y: float) -> np.ndarray:
        """Distance from (x, y) to every region (0 inside), in workspace order."""
        d = np.empty(len(self.region_names))
        if len(self._rect_index):
            b = self._rect_box
            dx = np.maximum(np.maximum(b[:, 0] - x, x - b[:, 2]), 0.0)
            dy = np.maximum(np.maximum(b[:, 1] - y, y - b[:, 3]), 0.0)
            d[self._rect_index] = np.hypot(dx, dy)
        if len(self._disk_index):
            c = self._disk
            d[self._disk_index] = np.maximum(np.hypot(x - c[:, 0], y - c[:, 1]) - c[:, 2], 0.0)
        p = np.array([[x, y]])
        for k, shape in self._others:
            d[k] = float(shape.distance_many(p)[0])
        return d

    # ------------------------------------------------------------------ sensing
    def reset(self, position: Sequence[float]) -> Sense:
        """A new episode: the initial belief, then what the robot senses at ``position``."""
        self.reset_belief()
        return self.update(position)

    def update(self, position: Sequence[float]) -> Sense:
        """Sense at ``position``; fold it into the sensed belief and return only what changed."""
        x, y = float(position[0]), float(position[1])
        ax, ay = self._anchor
        if math.hypot(x - ax, y - ay) < self._slack:
            return self._nothing  # no region can have crossed the rim of the sensing disk
        d = self.distances(x, y)
        gap = np.abs(d - self.radius)
        self._anchor = (x, y)
        self._slack = float(gap.min()) - _SLACK_MARGIN if len(gap) else math.inf
        mask = d <= self.radius
        key = mask.tobytes()
        if key == self._key:
            return self._nothing
        self._key = key
        self.perceived = mask
        if key in self._sensed_sets:
            return self._nothing  # the truth is static: this set of regions has told all it can
        self._sensed_sets.add(key)
        seen = tuple(self.region_names[k] for k in np.flatnonzero(mask))
        report = perceive(self.workspace, self.truth, (x, y), self.radius, self.senses, believed=self.belief,
                          source=self.source, seen=seen)
        changed = self.belief.apply(report)
        if changed.labels:
            self._belief_rows = None
        return changed if changed else self._nothing

    # ------------------------------------------------------------------ observation
    def observation_spaces(self) -> dict[str, "spaces.Space"]:
        """``belief``: believed labels, regions × workspace propositions (both in workspace order);
        ``perceived``: the regions perceived now."""
        from gymnasium import spaces

        return {"belief": spaces.MultiBinary((len(self.region_names), len(self.propositions))),
                "perceived": spaces.MultiBinary(len(self.region_names))}

    def observation(self) -> dict[str, np.ndarray]:
        """The ``belief`` and ``perceived`` observation keys (fresh arrays)."""
        rows = self._belief_rows
        if rows is None:
            rows = np.zeros((len(self.region_names), len(self.propositions)), dtype=np.int8)
            for i, r in enumerate(self.region_names):
                rows[i, [self._column[p] for p in self.belief.labels[r]]] = 1
            self._belief_rows = rows
        return {"belief": rows.copy(), "perceived": self.perceived.astype(np.int8)}


def make_sensing(scenario: "Scenario", sensing: Any, observe_belief: Any) -> RobotSensing | None:
    """The env's sensor: on if ``sensing`` is True, or None and the scenario's knowledge is partial or
    ``observe_belief`` asks for the belief keys; None when off. ParameterError for bad arguments."""
    if sensing is not None and not isinstance(sensing, (bool, np.bool_)):
        raise ParameterError(f"sensing must be True, False or None (on iff the scenario's knowledge is partial), "
                             f"got {sensing!r}")
    if not isinstance(observe_belief, (bool, np.bool_)):
        raise ParameterError(f"observe_belief must be True or False, got {observe_belief!r}")
    if sensing is None:
        sensing = observe_belief or not scenario.knowledge.complete
    elif observe_belief and not sensing:
        raise ParameterError("observe_belief=True needs the sensor: pass sensing=True or leave it None")
    if not sensing:
        return None
    if len(scenario.robots) != 1:
        raise ParameterError(f"sensing is for single-robot scenarios, and {scenario.name!r} has "
                             f"{len(scenario.robots)} robots; team envs (ltl_envs.multiagent) sense per agent")
    robot = scenario.robot
    return RobotSensing(scenario.workspace, scenario.knowledge, robot.radius, robot.sensing_radius, robot.name)
