"""TeamPlannerAgent's online mode (issue 11 item 3, thesis Sec. 4.2): independent agents plan on
their beliefs, revise as they sense and as their neighbours' replies arrive.

A 4 x 3 grid of 1 m cells, two independent robots in the real TeamEnv sensing/messaging loop that
believe the workspace obstacle-free; cell c1_1 is an obstacle (``obs``) and r1 is wrong about its
goal (it believes the goal is in c3_1; it is in c2_1). Checked against the env's own labels and monitors, and the plans against an
optimal plan computed from scratch on the true workspace.
"""

from __future__ import annotations

import functools

import pytest

from ltl_envs.errors import ParameterError
from ltl_envs.multiagent.team_env import TeamEnv
from ltl_envs.scenarios.team import team_from_dict
from ltl_envs.world.knowledge import Belief
from planners.team_agent import TeamPlannerAgent



def optimal_plan(belief: Belief, task, initial: str, alpha: float, gamma: float):
    """The offline optimum on ``belief`` from ``initial``, from scratch (hard/soft: the
    safety-ensured product of planners.hardsoft; no online code)."""
    from planners import plan

    return plan(belief.region_graph(), hard=task.hard, soft=task.soft, alpha=alpha, gamma=gamma, initial=initial)

COLS, ROWS = 4, 3


def _scenario(meet: bool = False):
    props = {"c1_1": ["obs"], "c2_1": ["goal"], "c0_2": ["base"]}
    regions = [{"name": f"c{i}_{j}", "rect": [float(i), float(j), i + 1.0, j + 1.0],
                **({"props": props[f"c{i}_{j}"]} if f"c{i}_{j}" in props else {})}
               for j in range(ROWS) for i in range(COLS)]
    r2_task = "[]<> c0_0 && []<> c3_2" + (" && []<>(c0_0 && r1.c0_0)" if meet else "")
    data = {"name": "OnlineGrid", "description": "", "max_episode_steps": 600, "dt": 0.1,
            "team": {"collisions": False},  # the controllers do not avoid each other
            "workspace": {"bounds": [0.0, 0.0, float(COLS), float(ROWS)], "partition": True, "regions": regions},
            "robots": [
                {"name": "r1", "start": "c0_1", "radius": 0.15, "sensing_radius": 1.6, "comm_range": 10.0,
                 "task": {"hard": "[]!obs", "soft": "[]<> goal"},
                 "knowledge": {"labels": {"c1_1": [], "c2_1": [], "c3_1": ["goal"]}}},
                {"name": "r2", "start": "c2_2", "radius": 0.15, "sensing_radius": 0.6, "comm_range": 10.0,
                 "task": {"formula": r2_task}, "knowledge": {"labels": {"c1_1": []}}}]}
    return team_from_dict(data)


def _run(transfer: bool = True, steps: int = 600):
    env = TeamEnv(_scenario(), max_cycles=steps)
    obs, infos = env.reset(seed=0)
    agent = TeamPlannerAgent(env, transfer=transfer, t_call=2.0)
    agent.reset(obs, infos)
    trace = []
    while env.agents:
        actions = agent.act(obs, infos)
        beliefs = {a: agent.belief(a) for a in env.agents}
        obs, _, _, _, infos = env.step(actions)
        trace.append((beliefs, infos))
    return env, agent, trace


@functools.lru_cache(maxsize=None)
def _episode(transfer: bool = True):
    return _run(transfer=transfer)


def test_online_agents_never_enter_a_region_they_believe_an_obstacle():
    env, agent, trace = _episode()
    assert agent.online and set(agent.members) == {"r1", "r2"}
    learnt = False
    for beliefs, infos in trace:
        info = infos["r1"]
        region = next(iter(p for p in info["label"] if p.startswith("r1.c")))[3:]
        assert "obs" not in beliefs["r1"].label(region), region
        assert "r1.obs" not in info["label"] and not info["violation"]
        learnt |= "obs" in beliefs["r1"].label("c1_1")
    assert learnt  # it did find the obstacle


def _known_step(agent, truth, name):
    m = agent.members[name]
    belief = m.initial_belief.copy()
    if belief == truth:
        return 0
    for e in m.events:
        belief.apply(e.sense)
        if belief == truth:
            return e.step
    return None


@pytest.mark.parametrize("transfer", [True, False])
def test_after_the_workspace_is_known_the_plan_is_the_offline_optimum_on_the_truth(transfer):
    """The first re-optimisation once r1's belief is the truth adopts the optimal plan on the truth
    from where it is (planners.plan's safety-ensured product, built from scratch). For
    ``[]<> goal`` the automaton state is fixed by the label read, so the region alone fixes the
    optimum."""
    env, agent, _ = _episode(transfer)
    truth = Belief.from_workspace(env.scenario.workspace, 0.15)
    m = agent.members["r1"]
    known = _known_step(agent, truth, "r1")
    assert known is not None
    after = [e for e in m.events if e.step >= known and e.revision.reoptimised]
    assert after, "no re-optimisation after the workspace was known"
    e = after[0]
    best = optimal_plan(truth, m.task, e.region, agent.alpha, agent.gamma)
    assert best.dist_phi == 0.0
    assert e.revision.cost == pytest.approx(best.cost)
    if not transfer:  # the first plan (no goal known where it is) was dearer
        assert agent.plan_history["r1"][0][1] > e.revision.cost
    assert [c for _, c in agent.plan_history["r1"]] == [c for _, c in m.planner.history]


def test_with_transfer_the_workspace_is_known_no_later():
    """r2 starts next to c2_1 and c3_1 and tells r1 (subscribed to ``goal``, eq. 4.7) at once; on
    its own r1 finds out on the way (seed 0: step 0 against step 36)."""
    steps = {}
    for transfer in (True, False):
        env, agent, trace = _episode(transfer)
        truth = Belief.from_workspace(env.scenario.workspace, 0.15)
        steps[transfer] = _known_step(agent, truth, "r1")
        assert trace[-1][1]["r1"]["messages_received"] > 0  # the env sends either way
        used = agent.members["r1"].replies_used
        assert (used > 0) if transfer else (used == 0)
    assert steps[True] is not None and steps[False] is not None
    assert steps[True] <= steps[False]
    assert steps[True] < steps[False]  # observed on this seed: r2's reply at reset


def test_online_mode_selection_and_errors():
    env = TeamEnv(_scenario(meet=True), max_cycles=20)  # r2 now depends on r1: one cluster
    obs, infos = env.reset(seed=0)
    assert "sensed" in infos["r1"]
    with pytest.raises(ParameterError, match="independent"):
        TeamPlannerAgent(env, online=True).reset(obs, infos)
    agent = TeamPlannerAgent(env)  # online=None: the dependent cluster keeps the offline team plan
    agent.reset(obs, infos)
    assert not agent.members and agent.stats["offline_agents"] == ["r1", "r2"] and agent.plan is not None
    off = TeamPlannerAgent(TeamEnv(_scenario(), max_cycles=20), online=False)
    o2, i2 = off.env.reset(seed=0)
    off.reset(o2, i2)
    assert not off.online and off.plan is not None and set(off.plan_history) == {"r1", "r2"}
    with pytest.raises(ParameterError, match="t_call"):
        TeamPlannerAgent(env, t_call=0)
    with pytest.raises(ParameterError, match="n_call"):
        TeamPlannerAgent(env, n_call={"r1": 3})
    with pytest.raises(ParameterError, match="online"):
        TeamPlannerAgent(env, online="yes")
    with pytest.raises(ParameterError, match="not planned online"):
        agent.belief("r1")


def test_aerial_ground_online_agents_keep_their_hard_parts_and_costs_fall():
    """The 15-robot Sec. 4.2 case for 300 joint steps (the full episode is `benchmarks online`):
    every agent plans online, no agent violates its hard part, and every agent's adopted plans get
    no dearer once its neighbours' replies arrive (the last adopted cost is at most the first)."""
    from ltl_envs.multiagent import aerial_ground_v0

    env = aerial_ground_v0.parallel_env()
    obs, infos = env.reset(seed=0)
    agent = TeamPlannerAgent(env)
    agent.reset(obs, infos)
    assert set(agent.plan_history) == set(env.possible_agents)
    for _ in range(300):
        obs, _, _, _, infos = env.step(agent.act(obs, infos))
        assert not any(info["violation"] for info in infos.values())
    for name, history in agent.plan_history.items():
        assert len(history) >= 2, name  # the initial plan, then at least one re-optimisation
        assert history[-1][1] <= history[0][1], (name, history)
