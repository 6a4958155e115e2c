"""PlannerAgent (thesis Alg. 5–6) on every built-in env, both dynamics; RandomAgent basics.

Independent checks: the hard safety parts of a task (top-level conjuncts ``[] φ`` with φ
propositional, e.g. ``[]!a4``) are evaluated directly on the labels of the positions the robot
visits (from the workspace, not from the env's monitor), and the discrete plan is checked against
the region graph (every step is an edge, the suffix closes the lasso).
"""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

import ltl_envs  # noqa: F401  (registers the ids)
from ltl_envs.logic.parse import parse
from planners.agents import PlannerAgent, RandomAgent

IDS = sorted(k for k in gymnasium.registry if k.startswith("ltl_envs/"))
INFEASIBLE = "ltl_envs/OfficeInfeasible-v0"
#: stop a recurrence episode after this many accepting visits
VISITS = 3


def _holds(f, label: frozenset) -> bool:
    """Propositional semantics of ``f`` on a letter (reference evaluator, independent of guards)."""
    op = f.op
    if op == "true":
        return True
    if op == "false":
        return False
    if op == "ap":
        return f.name in label
    if op == "!":
        return not _holds(f.args[0], label)
    if op == "&":
        return all(_holds(a, label) for a in f.args)
    if op == "|":
        return any(_holds(a, label) for a in f.args)
    if op == "->":
        return (not _holds(f.args[0], label)) or _holds(f.args[1], label)
    if op == "<->":
        return _holds(f.args[0], label) == _holds(f.args[1], label)
    if op == "xor":
        return _holds(f.args[0], label) != _holds(f.args[1], label)
    raise ValueError(f"not propositional: {f}")


def safety_invariants(text: str | None) -> list:
    """The propositional φ of the top-level conjuncts ``G φ`` of ``text``."""
    if not text:
        return []
    f = parse(text)
    conj = f.args if f.op == "&" else (f,)
    return [c.args[1] for c in conj
            if c.op == "R" and c.args[0].op == "false" and c.args[1].is_propositional]


def _spec_texts(env) -> list[str]:
    task = env.unwrapped.scenario.task
    return [t for t in (task.formula, task.hard) if t]


def run(env, agent, seed: int = 0, max_steps: int | None = None):
    """Run until satisfaction, violation, VISITS accepting visits or the time limit."""
    ws = env.unwrapped.scenario.workspace
    obs, info = env.reset(seed=seed)
    agent.reset(obs, info)
    labels = [ws.label_at(*obs["state"][:2])]
    last = info
    steps = 0
    while True:
        obs, _r, terminated, truncated, info = env.step(agent.act(obs, info))
        steps += 1
        labels.append(ws.label_at(*obs["state"][:2]))
        last = info
        if terminated or truncated or info.get("accepting_visits", 0) >= VISITS:
            break
        if max_steps is not None and steps >= max_steps:
            break
    return last, labels, steps


def _make(env_id: str, dynamics: str):
    return gymnasium.make(env_id) if dynamics == "default" else gymnasium.make(env_id, dynamics=dynamics)


def test_ids_registered():
    assert IDS, "no ltl_envs/ ids are registered (ltl_envs.envs.registration)"


@pytest.mark.parametrize("dynamics", ["default", "unicycle"])
@pytest.mark.parametrize("env_id", [i for i in IDS if i != INFEASIBLE])
def test_planner_agent_progresses_without_violation(env_id, dynamics):
    env = _make(env_id, dynamics)
    try:
        agent = PlannerAgent(env)
        info, labels, steps = run(env, agent, seed=0)
        assert not agent.relaxed, f"{env_id}: feasible task planned with the relaxed product"
        assert not info.get("violation", False), f"{env_id}: violation after {steps} steps"
        assert info.get("satisfied", False) or info.get("accepting_visits", 0) >= 1, (
            f"{env_id} ({dynamics}): neither satisfied nor any accepting visit in {steps} steps; "
            f"plan regions {agent.plan_regions}")
        for text in _spec_texts(env):
            for phi in safety_invariants(text):
                bad = [t for t, lab in enumerate(labels) if not _holds(phi, lab)]
                assert not bad, f"{env_id}: hard constraint G({phi}) broken at steps {bad[:5]}"
    finally:
        env.close()


@pytest.mark.parametrize("dynamics", ["default", "unicycle"])
def test_planner_agent_relaxed_plan_on_infeasible(dynamics):
    if INFEASIBLE not in IDS:
        pytest.fail(f"{INFEASIBLE} is not registered")
    env = _make(INFEASIBLE, dynamics)
    try:
        agent = PlannerAgent(env, alpha=10.0)
        info, labels, steps = run(env, agent, seed=0, max_steps=600)
        assert agent.relaxed
        # OfficeInfeasible has no basket; with alpha = 10 fetching the red ball (one flip, dist 1,
        # about 20 m of motion) costs more than idling in r1 and flipping rball and basket (dist 2)
        assert agent.plan.dist_phi == pytest.approx(2.0)
        assert not info.get("violation", False)
        assert steps == 600  # a persistence task neither terminates nor is violated here
    finally:
        env.close()


def test_default_alpha_satisfies_as_much_of_an_infeasible_task_as_it_can():
    # OfficeInfeasible has no basket: with the default alpha the least-violating plan still
    # fetches the red ball (one flipped proposition, 'basket'), instead of idling in r1 (two)
    env = gymnasium.make(INFEASIBLE)
    try:
        agent = PlannerAgent(env)
        info, labels, steps = run(env, agent, seed=0, max_steps=600)
        assert agent.relaxed
        assert agent.plan.dist_phi == 1
        assert any("rball" in lab for lab in labels)
    finally:
        env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_plan_is_a_lasso_of_region_graph_edges(env_id):
    env = gymnasium.make(env_id)
    try:
        obs, info = env.reset(seed=0)
        agent = PlannerAgent(env)
        agent.reset(obs, info)
        fts = agent._fts
        prefix, suffix = list(agent.plan.prefix), list(agent.plan.suffix)
        assert prefix and suffix
        assert prefix[0] == agent.stats["initial"]
        run_ = prefix + suffix
        for u, v in zip(run_, run_[1:]):
            assert fts.has_edge(u, v), f"{env_id}: plan step {u!r} -> {v!r} is not an FTS edge"
        assert suffix[-1] == prefix[-1] or fts.has_edge(suffix[-1], suffix[0])
    finally:
        env.close()


def test_planner_agent_action_matches_space():
    for env_id in IDS:
        env = gymnasium.make(env_id)
        try:
            obs, info = env.reset(seed=1)
            agent = PlannerAgent(env)
            agent.reset(obs, info)
            a = agent.act(obs, info)
            assert env.action_space.contains(a), f"{env_id}: {a!r} not in {env.action_space}"
        finally:
            env.close()


def test_planner_agent_reuses_plan_and_replans_on_new_task():
    env = gymnasium.make("ltl_envs/Surveillance-v0")
    try:
        obs, info = env.reset(seed=0)
        agent = PlannerAgent(env)
        agent.reset(obs, info)
        first = agent.plan
        obs, info = env.reset(seed=0)
        agent.reset(obs, info)
        assert agent.plan is first and agent.stats["replans"] == 0
        obs, info = env.reset(seed=0, options={"task": "[]<>a2 && []!a4"})  # a per-episode task
        agent.reset(obs, info)
        assert agent.stats["replans"] == 1 and agent.plan is not first
        ws = env.unwrapped.scenario.workspace
        props = set().union(*(ws.regions[ws.region_index(r)].props for r in agent.plan_regions))
        assert "a2" in props and "a4" not in props
    finally:
        env.close()
    env = gymnasium.make("ltl_envs/Surveillance-v0", task="[]<>a1 && []<>a3 && []!a4")
    try:
        obs, info = env.reset(seed=0)
        agent2 = PlannerAgent(env)
        agent2.reset(obs, info)
        regions = set(agent2.plan_regions)
        ws = env.unwrapped.scenario.workspace
        props = set().union(*(ws.regions[ws.region_index(r)].props for r in regions))
        assert "a1" in props and "a3" in props and "a4" not in props
    finally:
        env.close()


def test_planner_agent_starts_in_free_space():
    env = gymnasium.make("ltl_envs/PickDrop-v0")
    try:
        obs, info = env.reset(seed=0)
        sim = env.unwrapped.sim
        sim.set_state(0, 0.0, -3.6)  # between r3 and r4, in no region
        assert env.unwrapped.scenario.workspace.region_at(0.0, -3.6) == -1
        obs = dict(obs)
        obs["state"] = sim.state(0).astype(obs["state"].dtype)
        agent = PlannerAgent(env)
        agent.reset(obs, info)
        assert agent.stats["initial"][0] in ("r3", "r4")
        ws = env.unwrapped.scenario.workspace
        entered = None
        for _ in range(3000):
            a = agent.act(obs, info)
            assert env.action_space.contains(a)
            obs, _r, terminated, truncated, info = env.step(a)
            k = ws.region_at(*obs["state"][:2])
            if entered is None and k >= 0:
                entered = ws.region_names[k]
            if terminated or truncated or info["accepting_visits"] >= 1:
                break
        assert entered == agent.stats["initial"][0], "the robot must first enter the nearest region"
        assert not info["violation"] and info["accepting_visits"] >= 1
    finally:
        env.close()


def test_random_agent_is_seeded_and_valid():
    env = gymnasium.make(IDS[0])
    try:
        a, b = RandomAgent(env, seed=3), RandomAgent(env, seed=3)
        obs, info = env.reset(seed=0)
        xs = [a.act(obs, info) for _ in range(5)]
        ys = [b.act(obs, info) for _ in range(5)]
        for x, y in zip(xs, ys):
            assert env.action_space.contains(x)
            if isinstance(x, dict):
                assert x["action"] == y["action"] and np.array_equal(x["move"], y["move"])
            else:
                assert np.array_equal(x, y)
    finally:
        env.close()


@pytest.mark.parametrize("text,expected", [
    ("[]<>a1 && []<>a2 && []!a4", ["!a4"]),
    ("<>a && [](a -> b)", ["a -> b"]),
    ("[]<>a", []),
])
def test_safety_invariants_helper(text, expected):
    assert sorted(str(f) for f in safety_invariants(text)) == sorted(str(parse(e)) for e in expected)


@pytest.mark.parametrize("env_id,hard,soft,feasible", [
    ("ltl_envs/Surveillance-v0", "[]!a4", "[]<>a1 && []<>a2 && []<>a3", True),
    ("ltl_envs/OfficeDeliver-v0", "[]!c3", "[]<>r3 && []<>r5", False),  # r3 only through c3
], ids=["surveillance-feasible", "office-soft-infeasible"])
def test_planner_agent_hard_soft_never_breaks_hard(env_id, hard, soft, feasible):
    from ltl_envs.scenarios import TaskSpec

    env = gymnasium.make(env_id, task=TaskSpec(hard=hard, soft=soft))
    try:
        agent = PlannerAgent(env)
        info, labels, steps = run(env, agent, seed=0, max_steps=2500)
        for phi in safety_invariants(hard):
            assert all(_holds(phi, lab) for lab in labels), f"hard part {hard} broken"
        assert not info["violation"]
        assert agent.relaxed is not feasible  # exact when possible, hard/soft product otherwise
        if feasible:
            assert info["accepting_visits"] >= 1
        else:  # the optimum of the networkx reference of the safety-ensured product (test_hardsoft)
            from ltl_envs.logic.translate import translate

            from .test_hardsoft import reference_safety

            ref = reference_safety(agent._fts, [agent.stats["initial"]], translate(hard), translate(soft),
                                   agent.alpha, agent.gamma)
            assert agent.plan.cost == pytest.approx(ref)
            assert agent.plan.dist_phi >= 1  # infeasible: at least one flipped proposition
    finally:
        env.close()


def test_planner_agent_repeats_an_action_every_step():
    """``<>[] photo`` in PickDrop: the env lets the robot take a photo at every step in the office,
    so the plan is exact (not relaxed) and the agent keeps performing the action."""
    env = gymnasium.make("ltl_envs/PickDrop-v0", task="<>[] photo")
    obs, info = env.reset(seed=0)
    agent = PlannerAgent(env)
    agent.reset(obs, info)
    assert agent.stats["relaxed"] is False
    labels = []
    for _ in range(600):
        obs, _, terminated, _, info = env.step(agent.act(obs, info))
        labels.append(info["label"])
        assert not terminated
    assert all("photo" in x for x in labels[-100:])
    env.close()


@pytest.mark.parametrize("labels", ["footprint", "center"])
def test_planner_agent_switches_on_the_envs_membership_rule(labels):
    """The controller tracks the region the env labels (its ``labels`` rule), step by step, and
    the plan still earns accepting visits under either rule."""
    env = gymnasium.make("ltl_envs/Grid-v0", labels=labels)
    obs, info = env.reset(seed=0)
    agent = PlannerAgent(env)
    agent.reset(obs, info)
    ctl, env_member = agent._ctl, env.unwrapped.membership
    assert ctl.membership.rule == labels
    for _ in range(400):
        action = agent.act(obs, info)  # reads the region of obs, as the env labelled it
        assert ctl.membership.current == env_member.current
        obs, _, terminated, truncated, info = env.step(action)
        assert not info["violation"]
        if terminated or truncated or info["accepting_visits"] >= VISITS:
            break
    assert info["accepting_visits"] >= 1
    env.close()
