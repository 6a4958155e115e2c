"""TaskScore against hand-computed episodes; info["episode_task"] / info["is_success"] from the env."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

import ltl_envs  # noqa: F401  (registers the ids)
from ltl_envs.envs import LtlEnv
from ltl_envs.envs.score import EpisodeTaskInfo, TaskScore
from ltl_envs.errors import LtlEnvsError
from planners.agents import PlannerAgent


def _info(acc=False, sat=False, vio=False):
    return {"accepting": acc, "satisfied": sat, "violation": vio}


def test_recurrence_episode_by_hand():
    # positions along x; visits at steps 3, 5, 9: prefix 3 steps / 3 m, suffix (9-3)/2 = 3 steps;
    # metres: 1 m per step except step 4 (2 m) -> distance at visits 3, 6, 10 -> suffix 3.5 m
    xs = [1, 2, 3, 5, 6, 7, 8, 9, 10, 11]
    acc = {3, 5, 9}
    s = TaskScore(gamma=0.5)
    s.reset(position=(0.0, 0.0))
    for t, x in enumerate(xs, start=1):
        s.record(_info(acc=t in acc), (float(x), 0.0))
    r = s.summary()
    assert r["steps"] == 10 and r["accepting_visits"] == 3
    assert r["first_accept_step"] == 3 and r["prefix_m"] == pytest.approx(3.0)
    assert r["suffix_steps"] == pytest.approx(3.0) and r["suffix_m"] == pytest.approx(3.5)
    assert r["task_cost_steps"] == pytest.approx(3 + 0.5 * 3.0)
    assert r["task_cost_m"] == pytest.approx(3 + 0.5 * 3.5)
    assert r["is_success"] and not r["violation"]


def test_one_visit_has_no_suffix_and_a_violation_fails():
    s = TaskScore()
    s.reset(position=(0.0, 0.0))
    s.record(_info(acc=True), (0.0, 3.0))
    s.record(_info(), (4.0, 3.0))
    r = s.summary()
    assert r["first_accept_step"] == 1 and r["prefix_m"] == pytest.approx(3.0)
    assert r["suffix_steps"] is None and r["task_cost_steps"] is None and r["task_cost_m"] is None
    assert r["is_success"]
    s.record(_info(vio=True), (4.0, 4.0))
    assert not s.summary()["is_success"] and s.summary()["violation"]


def test_cosafe_success_needs_satisfaction():
    s = TaskScore(cosafe=True)
    s.reset(position=(0.0, 0.0))
    s.record(_info(acc=True), (1.0, 0.0))  # an accepting visit is not enough for a co-safe task
    assert not s.summary()["is_success"]
    s.record(_info(sat=True), (1.0, 2.0))
    r = s.summary()
    assert r["is_success"] and r["satisfied"]
    assert r["first_accept_step"] == 1 and r["suffix_steps"] == 0.0 and r["suffix_m"] == 0.0
    assert r["task_cost_steps"] == 1.0 and r["task_cost_m"] == pytest.approx(1.0)


def test_no_visit():
    s = TaskScore()
    s.reset()
    for _ in range(4):
        s.record(_info(), (0.0, 0.0))
    r = s.summary()
    assert r["first_accept_step"] is None and r["prefix_m"] is None and not r["is_success"]


@pytest.mark.parametrize("gamma", [0, -1, float("nan"), "1"])
def test_bad_gamma(gamma):
    with pytest.raises(LtlEnvsError, match="gamma"):
        TaskScore(gamma)


def _run(env, agent, max_steps=5000):
    obs, info = env.reset(seed=0)
    agent.reset(obs, info)
    u = env.unwrapped
    positions, infos = [u.sim.position(0)], []
    for _ in range(max_steps):
        obs, _, terminated, truncated, info = env.step(agent.act(obs, info))
        positions.append(u.sim.position(0))
        infos.append(info)
        if terminated or truncated:
            break
    return positions, infos


def test_env_reports_the_score_at_truncation():
    """Surveillance under the planner: the recorded score equals one computed from the trace by hand."""
    env = gymnasium.make("ltl_envs/Surveillance-v0", max_episode_steps=2000)
    positions, infos = _run(env, PlannerAgent(env))
    last = infos[-1]
    assert len(infos) == 2000 and "episode_task" in last and "episode_task" not in infos[-2]
    visits = [t for t, i in enumerate(infos, start=1) if i["accepting"]]
    assert len(visits) >= 2
    steps = np.cumsum([0.0] + [np.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(positions, positions[1:])])
    r = last["episode_task"]
    assert r["first_accept_step"] == visits[0]
    assert r["suffix_steps"] == pytest.approx((visits[-1] - visits[0]) / (len(visits) - 1))
    assert r["prefix_m"] == pytest.approx(steps[visits[0]])
    assert r["suffix_m"] == pytest.approx((steps[visits[-1]] - steps[visits[0]]) / (len(visits) - 1))
    assert last["is_success"] is True and r["is_success"] and not r["violation"]
    env.close()


def test_env_reports_the_score_at_termination():
    env = LtlEnv("OfficeDeliver", task="<> r5", task_gamma=2.0)  # co-safe, no TimeLimit
    positions, infos = _run(env, PlannerAgent(env))
    last = infos[-1]
    assert last["satisfied"] and last["is_success"] is True
    r = last["episode_task"]
    assert r["first_accept_step"] == len(infos) and r["suffix_steps"] == 0 and r["gamma"] == 2.0
    assert r["task_cost_steps"] == len(infos)
    env.close()


def test_violation_is_no_success():
    env = gymnasium.make("ltl_envs/Surveillance-v0", task="[]<>a1 && []!s9", labels="center")  # starts in s9
    env.reset(seed=0)
    _, _, terminated, _, info = env.step(np.zeros(2, np.float32))
    assert terminated and info["violation"] and info["is_success"] is False
    assert info["episode_task"]["violation"]
    env.close()


def test_wrapper_is_idempotent_and_keeps_the_env_summary():
    env = EpisodeTaskInfo(gymnasium.make("ltl_envs/Grid-v0", max_episode_steps=5))
    env.reset(seed=0)
    for _ in range(5):
        _, _, terminated, truncated, info = env.step(np.zeros(2, np.float32))
    assert truncated and info["episode_task"]["steps"] == 5 and info["is_success"] is False
    env.close()
