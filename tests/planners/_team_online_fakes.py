"""Stand-ins for the online planner and a sensing team env, to test TeamPlannerAgent's online loop
on its own: a planner that re-plans optimally from scratch on every change (the reference the
real OnlinePlanner's re-optimisation must equal), and a wrapper adding eq. 3.17 sensing to a TeamEnv.
"""

from __future__ import annotations

from dataclasses import dataclass

from ltl_envs.world.knowledge import Belief, Sense, perceive


@dataclass
class Revision:
    changed: bool
    valid: bool
    revised: bool
    reoptimised: bool
    seconds: float
    cost: float


def optimal_plan(belief: Belief, task, initial: str, alpha: float, gamma: float):
    """The optimal plan on ``belief`` from ``initial`` (hard/soft: the safety-ensured product)."""
    from planners import plan
    from planners.scenario_fts import plan_or_relax

    g = belief.region_graph()
    if task.formula:
        return plan_or_relax(g, initial, task.formula, alpha=alpha, gamma=gamma)[0]
    return plan(g, hard=task.hard, soft=task.soft, alpha=alpha, gamma=gamma, initial=initial)


class ReplanPlanner:
    """OnlinePlanner's interface; every change of belief re-plans optimally from the current region."""

    def __init__(self, belief, task, initial, *, alpha=100.0, gamma=1.0, n_call=3, t_call=60.0,
                 method="full", clock=None):
        self.belief, self.task, self.alpha, self.gamma = belief, task, alpha, gamma
        self.clock = clock
        self.history = []
        self._adopt(initial)

    def _adopt(self, region):
        self.plan = optimal_plan(self.belief, self.task, region, self.alpha, self.gamma)
        self.run = list(self.plan.prefix)
        if not self.run or self.run[0] != region:
            self.run.insert(0, region)
        self.k = 0
        self.history.append((self.clock(), self.plan.cost))

    def _node(self, k):
        n = len(self.run)
        if k < n:
            return self.run[k]
        suffix = self.plan.suffix or [self.run[-1]]
        return suffix[(k - n) % len(suffix)]

    def observe(self, sense: Sense) -> Revision:
        change = self.belief.apply(sense)
        if not change:
            return Revision(False, True, False, False, 0.0, self.plan.cost)
        self._adopt(self._node(self.k))
        return Revision(True, False, False, True, 0.0, self.plan.cost)

    def next_goal(self) -> str:
        return self._node(self.k + 1)

    def advance(self, region: str) -> None:
        assert region == self._node(self.k + 1), (region, self._node(self.k + 1))
        self.k += 1


@dataclass(frozen=True)
class Reply:
    sender: str
    receiver: str
    sense: Sense


class SensingTeam:
    """A TeamEnv whose robots believe ``beliefs[agent]`` (a KnowledgeSpec) and sense each step.

    ``infos[agent]["sensed"]``: the changes of its sensed belief; ``["messages"]``: with
    ``share=True``, one Reply per other agent with what that agent sensed new this step.
    """

    def __init__(self, env, knowledge: dict, share: bool = False):
        self.env, self.knowledge, self.share = env, knowledge, share
        self.unwrapped = self
        ws = env.scenario.workspace
        self._truth = Belief.from_workspace(ws, 0.0)

    def __getattr__(self, name):
        return getattr(self.env, name)

    @property
    def agents(self):
        return self.env.agents

    def initial_belief(self, agent):
        robot = self.env.scenario.robot(agent)
        return self.knowledge[agent].belief(self.env.scenario.workspace, robot.spec.radius)

    def _sense(self, obs, infos):
        ws = self.env.scenario.workspace
        new = {}
        for a, o in obs.items():
            robot = self.env.scenario.robot(a)
            s = perceive(ws, self._truth, o["state"][:2], robot.spec.sensing_radius,
                         believed=self._beliefs[a], source=a)
            new[a] = self._beliefs[a].apply(s)
        for a in infos:
            infos[a] = dict(infos[a], sensed=new.get(a, Sense()),
                            messages=tuple(Reply(b, a, s.restrict(self.env.scenario.robot(a).subscribed))
                                           for b, s in new.items() if b != a and s and self.share))
        return infos

    def reset(self, seed=None, options=None):
        obs, infos = self.env.reset(seed=seed, options=options)
        self._beliefs = {a: self.initial_belief(a) for a in self.env.possible_agents}
        return obs, self._sense(obs, infos)

    def step(self, actions):
        obs, rew, term, trunc, infos = self.env.step(actions)
        return obs, rew, term, trunc, self._sense(obs, infos)
