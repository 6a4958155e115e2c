"""One robot's sensor in a partially-known workspace (thesis Sec. 3.3, eq. 3.17).

:class:`RobotSensing` holds, for one robot, the truth's :class:`~ltl_envs.world.knowledge.Belief`
(built once: the truth is static), the robot's *sensed belief* (its initial knowledge plus its own
sensing, nothing else) and the regions it perceives now. :meth:`RobotSensing.update` takes the
robot's position and returns the :class:`~ltl_envs.world.knowledge.Sense` of what changed in the
sensed belief, which :class:`~ltl_envs.envs.LtlEnv` puts in ``info["sensed"]``.

Cheap on every step: the distance from the robot to each region is 1-Lipschitz in its position,
so while the robot stays within ``slack = min_i |d_i - h|`` of the point of the last test no
region can enter or leave the sensing disk and nothing is computed (about 3 steps in 4 under
random actions in Surveillance). The test itself runs on plain floats for rectangles and disks
(numpy's per-call cost is larger than the whole loop for a few dozen regions; from
:data:`VECTOR_MIN` rectangles on it is one numpy pass) and on the regions' own ``distance_many``
for polygons; it decides exactly as :func:`~ltl_envs.world.knowledge.perceived_regions`. A
perceived set seen before in the episode is not perceived again: with a static truth it cannot
tell anything new.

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

#: taken off the slack, so float rounding at the disk's rim never skips a needed test
SLACK_MARGIN = 1e-9
#: distances within this of the radius are decided by the region's own ``distance_many``
TIE = 1e-9
#: from this many rectangles on, the test is one numpy pass instead of plain floats
VECTOR_MIN = 32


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
        self.initial: Belief = knowledge.belief(truth, robot_radius, true_graph=self.truth)
        self.senses = knowledge.senses
        self.radius = float(sensing_radius)
        self.source = source
        self.region_names: tuple[str, ...] = truth.region_names
        self.propositions: tuple[str, ...] = truth.propositions
        self._column = {p: j for j, p in enumerate(self.propositions)}
        self._shapes = tuple(r.shape for r in truth.regions)
        rects = [(k, *r.shape.bounds) for k, r in enumerate(truth.regions) if isinstance(r.shape, Rect)]
        self._disks = [(k, *r.shape.center, r.shape.radius) for k, r in enumerate(truth.regions)
                       if isinstance(r.shape, Circle)]
        done = {k for k, *_ in rects} | {k for k, *_ in self._disks}
        self._others = [(k, r.shape) for k, r in enumerate(truth.regions) if k not in done]
        self._boxes = rects if len(rects) < VECTOR_MIN else []
        self._box_arrays = None  # many rectangles: one numpy pass (Rect.distance_many's arithmetic)
        if len(rects) >= VECTOR_MIN:
            box = np.array([b[1:] for b in rects], dtype=float)
            self._box_arrays = (box[:, :2].copy(), box[:, 2:].copy(), np.array([b[0] for b in rects]))
        self._nothing = Sense(source=source)
        self.reset_belief()

    # ------------------------------------------------------------------ state
    def reset_belief(self) -> None:
        """Back to the initial belief, nothing perceived (call :meth:`reset` to sense)."""
        self.belief: Belief = self.initial.copy()
        self._mask = 0  # the perceived regions: bit k = region k
        self._sensed_sets: set[int] = set()
        self._anchor = (math.inf, math.inf)
        self._slack = -1.0
        self._belief_rows: np.ndarray | None = None
        self._perceived_row: np.ndarray | None = None

    @property
    def perceived(self) -> np.ndarray:
        """The regions perceived at the last update, as a bool array in workspace order."""
        return self._perceived_int8().astype(bool)

    def _perceived_int8(self) -> np.ndarray:
        row = self._perceived_row
        if row is None:
            mask = self._mask
            row = self._perceived_row = np.array([mask >> k & 1 for k in range(len(self.region_names))], np.int8)
        return row

    @property
    def perceived_names(self) -> tuple[str, ...]:
        """The regions perceived at the last update, in workspace order."""
        return tuple(r for k, r in enumerate(self.region_names) if self._mask >> k & 1)

    def _exact(self, k: int, x: float, y: float) -> float:
        """Region k's own distance to (x, y), as :func:`~ltl_envs.world.knowledge.perceived_regions` reads it."""
        return float(self._shapes[k].distance_many(np.array([[x, y]]))[0])

    def _scan(self, x: float, y: float) -> tuple[int, float]:
        """The regions meeting the disk around (x, y) (a bitmask) and min_i |d_i - h| (the slack).

        Few regions: plain floats (numpy's per-call cost would dominate); ``math.hypot`` may
        differ from numpy's in the last bit, so a distance within ``TIE`` of h is decided by the
        region's own ``distance_many``. Many rectangles: one numpy pass with their arithmetic.
        """
        h, hyp = self.radius, math.hypot
        mask, slack = 0, math.inf
        for k, x0, y0, x1, y1 in self._boxes:
            dx = x0 - x if x < x0 else (x - x1 if x > x1 else 0.0)
            dy = y0 - y if y < y0 else (y - y1 if y > y1 else 0.0)
            g = hyp(dx, dy) - h
            if -TIE < g < TIE:
                g = self._exact(k, x, y) - h
            if g <= 0.0:
                mask |= 1 << k
                g = -g
            if g < slack:
                slack = g
        for k, cx, cy, r in self._disks:
            g = max(hyp(x - cx, y - cy) - r, 0.0) - h
            if -TIE < g < TIE:
                g = self._exact(k, x, y) - h
            if g <= 0.0:
                mask |= 1 << k
                g = -g
            if g < slack:
                slack = g
        for k, _ in self._others:
            g = self._exact(k, x, y) - h
            if g <= 0.0:
                mask |= 1 << k
                g = -g
            if g < slack:
                slack = g
        if self._box_arrays is not None:
            lo, hi, index = self._box_arrays
            p = np.array((x, y))
            gap = np.maximum(lo - p, p - hi)
            np.maximum(gap, 0.0, out=gap)
            g = np.hypot(gap[:, 0], gap[:, 1]) - h
            for k in index[g <= 0.0].tolist():
                mask |= 1 << k
            slack = min(slack, float(np.abs(g).min()))
        return mask, slack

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
        mask, slack = self._scan(x, y)
        self._anchor = (x, y)
        self._slack = slack - SLACK_MARGIN
        if mask == self._mask:
            return self._nothing
        self._mask = mask
        self._perceived_row = None
        if mask in self._sensed_sets:
            return self._nothing  # the truth is static: this set of regions has told all it can
        self._sensed_sets.add(mask)
        report = perceive(self.workspace, self.truth, (x, y), self.radius, self.senses, believed=self.belief,
                          source=self.source, seen=self.perceived_names)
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
        return {"belief": rows.copy(), "perceived": self._perceived_int8().copy()}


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
