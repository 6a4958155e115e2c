"""PlannerAgent online (thesis Sec. 3.3): plans on belief, revises on ``info["sensed"]``.

Independent checks: the labels of the positions the robot visits are read from the true
workspace (not from the env's monitor or the planner), the believed label of the dangerous
region from the planner's belief, accepting visits from the env's own counter.
"""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

import ltl_envs  # noqa: F401  (registers the ids)
from ltl_envs.errors import ParameterError
from planners.agents import PlannerAgent

UNKNOWN = "ltl_envs/SurveillanceUnknown-v0"
BLOCKED = "ltl_envs/OfficeBlockedDoor-v0"


def episode(env, agent, seed: int, steps: int):
    """(trajectory labels, infos, plan cells per step, the step a4 entered the belief)."""
    ws = env.unwrapped.scenario.workspace
    obs, info = env.reset(seed=seed)
    agent.reset(obs, info)
    labels, infos, plans, known_at = [ws.label_at(*obs["state"][:2])], [info], [], None
    for t in range(steps):
        obs, _r, terminated, truncated, info = env.step(agent.act(obs, info))
        labels.append(ws.label_at(*obs["state"][:2]))
        infos.append(info)
        plans.append(set(agent.plan.prefix) | set(agent.plan.suffix))
        if known_at is None and "a4" in agent.planner.belief.label("s6"):
            known_at = t
        if terminated or truncated:
            break
    return labels, infos, plans, known_at


@pytest.mark.parametrize("seed", [0, 3])
def test_surveillance_unknown_never_enters_a4_once_sensed_and_keeps_patrolling(seed):
    env = gymnasium.make(UNKNOWN)
    try:
        agent = PlannerAgent(env)
        labels, infos, plans, known_at = episode(env, agent, seed, 3000)
        assert agent.online and agent.planner is not None  # decided from info["sensed"]
        assert not env.unwrapped.initial_belief().label("s6") & {"a4"}  # believed safe at first
        assert known_at is not None, "the robot never sensed that s6 is a4"
        assert not any("a4" in lab for lab in labels[known_at + 1:]), "entered a4 after sensing it"
        assert not any("s6" in cells for cells in plans[known_at:]), "a plan through a4 after sensing it"
        assert not infos[-1]["violation"]
        visits = [i["accepting_visits"] for i in infos]
        assert visits[-1] >= 3, f"only {visits[-1]} accepting visits in {len(infos) - 1} steps"
        half = len(visits) // 2
        assert visits[-1] > visits[half], "no accepting visit in the second half of the episode"
        hist = agent.plan_history
        assert hist and hist[0][0] == 0.0
        assert all(a[0] <= b[0] for a, b in zip(hist, hist[1:]))
        assert len(hist) == 1 + agent.stats["revisions"] + agent.stats["reoptimisations"]
    finally:
        env.close()


def test_blocked_door_is_revised_around():
    env = gymnasium.make(BLOCKED)
    try:
        agent = PlannerAgent(env)
        obs, info = env.reset(seed=0)
        agent.reset(obs, info)
        first = agent.plan_history[0][1]
        for _ in range(1500):
            obs, _r, terminated, truncated, info = env.step(agent.act(obs, info))
            if terminated or truncated:
                break
        assert agent.online and len(agent.plan_history) >= 2 and agent.plan_history[0][1] == first
        assert agent.stats["revisions"] + agent.stats["reoptimisations"] >= 1
        assert info["accepting_visits"] >= 1 and not info["violation"]
        assert not agent.planner.belief.has_edge("c2", "r2")  # it learnt the door is shut
    finally:
        env.close()


def test_same_seed_same_online_actions():
    runs = []
    for _ in range(2):
        env = gymnasium.make(UNKNOWN)
        agent = PlannerAgent(env)
        obs, info = env.reset(seed=5)
        agent.reset(obs, info)
        acts = []
        for _ in range(400):
            a = agent.act(obs, info)
            acts.append(np.asarray(a).copy())
            obs, *_, info = env.step(a)
        runs.append((np.stack(acts), agent.plan_history))
        env.close()
    assert np.array_equal(runs[0][0], runs[1][0]) and runs[0][1] == runs[1][1]


def test_full_knowledge_env_stays_offline_unless_asked():
    env = gymnasium.make("ltl_envs/Surveillance-v0")
    try:
        obs, info = env.reset(seed=0)
        assert "sensed" not in info
        off = PlannerAgent(env)
        off.reset(obs, info)
        assert not off.online and off.planner is None
        assert off.plan_history == [(0.0, off.plan.cost)]
        on = PlannerAgent(env, online=True)  # online on a belief that is the truth
        on.reset(obs, info)
        assert on.online and on.planner.mode == "exact"
        assert set(on.plan_regions) >= {"s1", "s4", "s12"} and "s6" not in on.plan_regions
        for _ in range(1500):
            obs, _r, terminated, truncated, info = env.step(on.act(obs, info))
            if info["accepting_visits"] >= 1:
                break
        assert info["accepting_visits"] >= 1 and not info["violation"]
    finally:
        env.close()


def test_bad_online_argument():
    env = gymnasium.make(UNKNOWN)
    try:
        with pytest.raises(ParameterError):
            PlannerAgent(env, online="yes")
    finally:
        env.close()
