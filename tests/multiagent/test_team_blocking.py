"""Robots that don't block each other (issue 20, part 6): a robot whose episode has ended stays
where it stopped but collides with nothing, so the team planner reaches every feasible goal with
collisions on."""

from __future__ import annotations

import numpy as np
import pytest

from ltl_envs.multiagent.team_env import TeamEnv
from ltl_envs.scenarios.team import team_from_dict
from planners.agents import TeamPlannerAgent


def _blocking(b=(3.0, 3.0), collisions=True, r1_start=(7.0, 7.0)):
    """The issue's reproducer: free space, 0.6 m square goal regions; r1 (``<>b``) starts at
    (7, 7), r2 (``<>b``) in a. Only one 0.4 m disk fits wholly in b at a time."""
    bx, by = b
    return TeamEnv(team_from_dict({
        "name": "Blocking", "max_episode_steps": 3000, "dt": 0.1,
        "workspace": {"bounds": [0.0, 0.0, 10.0, 10.0], "partition": False,
                      "regions": [{"name": "a", "rect": [1.0, 1.0, 1.6, 1.6], "props": ["a"]},
                                  {"name": "b", "rect": [bx, by, bx + 0.6, by + 0.6], "props": ["b"]}]},
        "team": {"collisions": collisions},
        "robots": [{"name": "r1", "start": list(r1_start), "radius": 0.2, "task": {"formula": "<> r1.b"}},
                   {"name": "r2", "start": "a", "radius": 0.2, "task": {"formula": "<> r2.b"}}]}))


@pytest.mark.parametrize("b", [(3.0, 3.0), (1.0, 4.0), (2.0, 2.0)])
def test_planner_reaches_both_goals_with_collisions_on(b):
    """Before the rule, r2 (nearer b) parked in b and r1 never got in on every seed for b = (1, 4),
    and on seeds 0, 3, 4, 7 of 0..9 for b = (2, 2) (3,000 steps, truncated)."""
    env = _blocking(b)
    agent = TeamPlannerAgent(env)
    for seed in range(20):
        obs, infos = env.reset(seed=seed)
        agent.reset(obs, infos)
        last = {}
        while env.agents:
            obs, _r, terms, truncs, infos = env.step(agent.act(obs, infos))
            for a in terms:
                if terms[a] or truncs[a]:
                    last[a] = (terms[a], infos[a]["is_success"])
        assert last == {"r1": (True, True), "r2": (True, True)}, seed
        team = env.team_task()
        assert team["team_success"] and team["steps"] < 300, (seed, team)


def test_the_planner_passes_a_live_robot_holding_on_its_path():
    """r2 (``[]<>c``) holds at the centre of c, on r1's straight way a -> c -> b: r1 passes beside
    it (before the pass-by waypoint it pressed against r2 until the 1,500-step limit)."""
    env = TeamEnv(team_from_dict({
        "name": "Pass", "max_episode_steps": 1500, "dt": 0.1,
        "workspace": {"bounds": [0.0, 0.0, 10.0, 10.0], "partition": False,
                      "regions": [{"name": "a", "rect": [0.7, 4.7, 1.3, 5.3], "props": ["a"]},
                                  {"name": "c", "rect": [4.0, 4.0, 6.0, 6.0], "props": ["c"]},
                                  {"name": "b", "rect": [8.7, 4.7, 9.3, 5.3], "props": ["b"]}]},
        "team": {"collisions": True},
        "robots": [{"name": "r1", "start": [1.0, 5.0], "radius": 0.2, "task": {"formula": "<> r1.b"}},
                   {"name": "r2", "start": [5.0, 5.0], "radius": 0.2, "task": {"formula": "[]<> r2.c"}}]}))
    agent = TeamPlannerAgent(env)
    obs, infos = env.reset(seed=0)
    agent.reset(obs, infos)
    assert agent.plan.agents["r1"].prefix[:3] == ["a", "c", "b"]
    steps = 0
    while "r1" in env.agents:
        obs, _r, terms, _tr, infos = env.step(agent.act(obs, infos))
        steps += 1
    assert terms["r1"] and infos["r1"]["is_success"] and steps < 200
    assert env.collision_count == 0


def test_a_finished_robot_is_passed_through_and_not_counted():
    """r1 finishes at once in b; r2 then drives straight through the spot where r1 stopped: with r1
    live (a task it never finishes) the same drive is blocked and counted as a contact."""
    def run(task):
        sc = team_from_dict({
            "name": "Through", "max_episode_steps": 200, "dt": 0.1,
            "workspace": {"bounds": [0.0, 0.0, 10.0, 4.0], "partition": False,
                          "regions": [{"name": "b", "rect": [4.7, 1.7, 5.3, 2.3], "props": ["b"]}]},
            "team": {"collisions": True},
            "robots": [{"name": "r1", "start": [5.0, 2.0], "radius": 0.2, "task": {"formula": task}},
                       {"name": "r2", "start": [2.0, 2.0], "radius": 0.2, "task": {"formula": "[]<> r2.b"}}]})
        env = TeamEnv(sc)
        env.reset(seed=0)
        for _ in range(60):
            acts = {a: np.array([1.0, 0.0] if a == "r2" else [0.0, 0.0], np.float32) for a in env.agents}
            env.step(acts)
        layout = env.state_layout()
        st = env.state()
        return st[layout["r1"]["pose"]][:2], st[layout["r1"]["done"]][0], st[layout["r2"]["pose"]][0], \
            env.collision_count
    (x1, y1), done, x2, hits = run("<> r1.b")
    assert done == 1.0 and (x1, y1) == pytest.approx((5.0, 2.0), abs=1e-6)  # it stays where it stopped
    assert x2 > 7.5 and hits == 0                                            # r2 went through
    _, done, x2, hits = run("[]<> r1.b")
    assert done == 0.0 and x2 < 4.7 and hits == 1                            # a live r1 blocks r2
