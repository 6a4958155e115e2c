"""One independent team agent planning online on its belief (thesis Sec. 4.2, Alg. 17).

:class:`OnlineMember` is what :class:`planners.team_agent.TeamPlannerAgent` runs for an agent
that is alone in its dependency cluster (Def. 4.3) when the env senses: an
:class:`planners.online.OnlinePlanner` on the agent's initial belief, fed every step with what
the agent sensed (``infos[agent]["sensed"]``) and, with knowledge transfer, the facts in the
``Reply`` messages it received (``infos[agent]["messages"]``, eq. 4.8); the continuous half is
the shared :class:`planners._control.RegionController`.

Names. A team env labels robot i's regions with qualified propositions (``r1.b1``, eq. 4.1);
beliefs and sensing reports speak of the workspace's own propositions (``b1``). An independent
agent's task mentions only its own propositions, so the member plans for the task with the
``i.`` prefix removed, on the belief as the env gives it; a report or belief that does carry
qualified names is brought to the same form (:func:`own_sense`).

Each step: the replies' facts are folded first and the agent's own sensing last (where they
disagree, the agent's own perception wins, :meth:`Sense.merge`); the part that changes the
agent's belief (:meth:`Belief.apply`) goes to ``OnlinePlanner.observe``, which is called every
step (with an empty report when nothing changed) so that the T_call rule of Alg. 17 can fire.
An :class:`Event` is recorded for every change of belief and every re-optimisation. A plan is *adopted* at the start and whenever a revision repairs the run
(Alg. 14) or the planner re-optimises (Alg. 17 lines 13-15); ``history`` records each one as
(simulated time s, plan cost).
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass
from typing import Any, Callable, Iterable

import numpy as np

from ltl_envs.world.knowledge import Belief, Sense

__all__ = ["OnlineMember", "Event", "own_sense", "own_belief", "unqualify"]


def unqualify(text: str, agent: str) -> str:
    """LTL ``text`` with agent ``agent``'s prefix removed (``r1.b1`` -> ``b1``)."""
    return re.sub(rf"(?<![\w.]){re.escape(agent)}\.", "", text)


def _own_props(props: frozenset[str], agent: str) -> frozenset[str]:
    prefix = f"{agent}."
    if not any("." in p for p in props):
        return props
    return frozenset(p[len(prefix):] if p.startswith(prefix) else p for p in props
                     if p.startswith(prefix) or "." not in p)


def own_sense(sense: Sense, agent: str) -> Sense:
    """``sense`` over unqualified propositions (robot ``agent``'s own view; others' dropped)."""
    if not any("." in p for _, s, n in sense.labels for p in s | n):
        return sense
    labels = tuple((r, _own_props(s, agent), _own_props(n, agent)) for r, s, n in sense.labels)
    return Sense(labels, sense.edges, sense.no_edges, sense.source)


def own_belief(belief: Belief, agent: str) -> Belief:
    """``belief`` over unqualified propositions (as :func:`own_sense`)."""
    labels = {r: _own_props(p, agent) for r, p in belief.labels.items()}
    if labels == belief.labels:
        return belief.copy()
    return Belief(labels, belief.edges, belief.centers, belief.self_loop_weight)


@dataclass(frozen=True)
class Event:
    """One ``observe`` of the member: when (env step, simulated s), what went in, what came out."""

    step: int
    time: float
    region: str            # the region the run had reached
    sense: Sense           # the change of belief (empty: a T_call re-optimisation)
    revision: Any          # planners.online.Revision
    seconds: float         # wall time of the observe call (perf_counter)
    replies: int           # Reply messages folded into ``sense``


class OnlineMember:
    """The online loop of one independent agent (see the module docstring).

    ``factory(belief, task, initial, **planner_kw)`` builds the planner (default
    :class:`planners.online.OnlinePlanner`); ``clock`` is the simulated time the planner's
    T_call rule reads (so episodes are reproducible).
    """

    def __init__(self, agent: str, task, belief: Belief, initial: str, controller, *,
                 transfer: bool, clock: Callable[[], float], factory=None, **planner_kw) -> None:
        if factory is None:
            from .online import OnlinePlanner as factory
        self.agent = agent
        self.task = task
        self.transfer = bool(transfer)
        self.belief = own_belief(belief, agent)      # the mirror of the planner's belief
        self.initial_belief = self.belief.copy()
        self.ctl = controller
        self.clock = clock
        self.planner_kw = dict(planner_kw)
        t0 = time.perf_counter()
        self.planner = factory(self.belief.copy(), task, initial, clock=clock, **planner_kw)
        self.plan_s = time.perf_counter() - t0
        self.at = initial                            # the region the run has reached
        self.goal: str | None = None
        self.events: list[Event] = []
        self.replies_used = 0
        self.entered_first = False

    # ------------------------------------------------------------------ knowledge
    def observe(self, info: dict, step: int) -> Event | None:
        """Fold this step's replies (with transfer) and own sensing into the belief; revise."""
        replies = tuple(info.get("messages", ())) if self.transfer else ()
        sense = Sense()
        used = 0
        for msg in replies:
            s = getattr(msg, "sense", None)
            if s:
                sense = sense.merge(own_sense(s, self.agent))
                used += 1
        sensed = info.get("sensed")
        if sensed:
            sense = sense.merge(own_sense(sensed, self.agent))
        self.replies_used += used
        change = self.belief.apply(sense) if sense else Sense()
        t0 = time.perf_counter()
        rev = self.planner.observe(change)  # also when nothing changed: the T_call rule (Alg. 17)
        secs = time.perf_counter() - t0
        revised, reopt = bool(getattr(rev, "revised", False)), bool(getattr(rev, "reoptimised", False))
        if revised or reopt:
            self.goal = None
        if not (change or revised or reopt):
            return None
        event = Event(step, self.clock(), self.at, change, rev, secs, used)
        self.events.append(event)
        return event

    @property
    def history(self) -> list[tuple[float, float]]:
        """(simulated s, plan cost) per adopted plan and per re-weighing of the kept run to a new cost: the planner's own record, on the sim clock."""
        return self.planner.history

    # ------------------------------------------------------------------ control
    def act(self, state: np.ndarray, here: int) -> np.ndarray:
        """The move of this step: toward the planner's next region, or a one-step stay."""
        ws, ctl = self.ctl.workspace, self.ctl
        if not self.entered_first:  # started in free space: enter the plan's first region
            k = ws.region_index(self.at)
            if here != k:
                return ctl.enter(state, k)
            self.entered_first = True
        for _ in range(4):  # a stay, or at most a few regions entered at once
            goal = self.planner.next_goal()
            if goal != self.goal:
                self.goal = goal
                ctl.route = None
            if goal == self.at:  # a stay (self-loop): one step holding
                self.planner.advance(goal)
                ctl.route = None
                return ctl.hold(state, goal)
            if here == ws.region_index(goal):  # entered the next region of the run
                self.planner.advance(goal)
                self.at = goal
                ctl.route = None
                continue
            return ctl.move(state, self.at, goal)
        return ctl.hold(state, self.at)

    def known(self, truth: Belief, props: Iterable[str]) -> bool:
        """Whether the belief equals ``truth`` on ``props`` (labels) and on every passage."""
        keep = frozenset(props)
        if self.belief.edges != truth.edges:
            return False
        return all((self.belief.labels[r] & keep) == (truth.labels[r] & keep) for r in truth.regions)
