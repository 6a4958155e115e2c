"""Issue 18's hostile inputs on the public API: team env kwargs, planners' arguments, size caps, half-applied updates.

Cases in the form of :mod:`benchmarks.suites.hostile.cases` (``(name, entry point, how)``), run by
:mod:`benchmarks.suites.hostile.runner` after that module's. A ``c_*`` function returns the result
it checked (a correct result: the scaling and atomicity cases), or raises: a family error is the
refusal, :class:`~benchmarks.suites.hostile.cases.Unrefused` an input that went through. Imports
are inside the functions (each case runs in a fresh process under an address-space limit).
"""

from __future__ import annotations

import math

from benchmarks.suites.hostile.cases import Unrefused

__all__ = ["CASES"]


def _refused(make, what: str):
    """Run ``make()``; a return means the hostile input went through."""
    make()
    raise Unrefused(f"accepted {what}")


# ---- parallel_env / env kwargs (ltl_envs.multiagent) ----------------------------------------------

def _team(**kw):
    def c_case(tmp):
        from ltl_envs import multiagent
        return _refused(lambda: multiagent.parallel_env("team_grid_v0", **kw), f"team_grid_v0 {kw!r}")
    return c_case


def _team_named(name, **kw):
    def c_case(tmp):
        from ltl_envs import multiagent
        return _refused(lambda: multiagent.parallel_env(name, **kw), f"{name} {kw!r}")
    return c_case


def c_space_nobody(tmp):
    from ltl_envs import multiagent
    return _refused(lambda: multiagent.parallel_env("two_agents_v0").observation_space("nobody"), "agent 'nobody'")


def c_action_space_nobody(tmp):
    from ltl_envs import multiagent
    return _refused(lambda: multiagent.parallel_env("two_agents_v0").action_space("nobody"), "agent 'nobody'")


def c_region_graph_radius(tmp):
    from ltl_envs import multiagent
    e = multiagent.parallel_env("two_agents_v0")
    return _refused(lambda: e.region_graph("agent1", robot_radius="abc"), "robot_radius='abc'")


def c_workspace_region_graph_radius(tmp):
    from ltl_envs.scenarios import grid_scenario
    return _refused(lambda: grid_scenario(3).workspace.region_graph(robot_radius="abc"), "robot_radius='abc'")


def c_team_reset_options_not_dict(tmp):
    from ltl_envs import multiagent
    return _refused(lambda: multiagent.parallel_env("two_agents_v0").reset(options=["task"]), "options=['task']")


def c_team_reset_seed(tmp):
    from ltl_envs import multiagent
    return _refused(lambda: multiagent.parallel_env("two_agents_v0").reset(seed=-1), "seed=-1")


def c_single_reset_unknown_option(tmp):
    import gymnasium

    import ltl_envs  # noqa: F401
    env = gymnasium.make("ltl_envs/Grid-v0")
    return _refused(lambda: env.reset(options={"tsak": "F p0"}), "options={'tsak': ...}")


def c_single_reset_task_type(tmp):
    import gymnasium

    import ltl_envs  # noqa: F401
    env = gymnasium.make("ltl_envs/Grid-v0")
    return _refused(lambda: env.reset(options={"task": 3}), "options={'task': 3}")


def _aec_bad_first(action_of):
    def c_case(tmp):
        import numpy as np

        from ltl_envs import multiagent
        env = multiagent.env("two_agents_v0")
        env.reset(seed=0)
        first = env.agent_selection
        try:
            env.step(action_of(np))
        except Exception as exc:
            from ltl_envs.errors import LtlEnvsError
            if not isinstance(exc, LtlEnvsError):
                raise
            assert env.agent_selection == first, "the refused action advanced the turn"
            for _ in range(2 * len(env.agents)):  # still usable: valid steps go through
                env.step(np.zeros(2, np.float32))
            raise
        raise Unrefused(f"agent {first!r}'s own step accepted {action_of(np)!r}")
    return c_case


# ---- planners -------------------------------------------------------------------------------------

def _line(w=1.0):
    import networkx as nx
    g = nx.DiGraph()
    for n, p in (("x", {"a1"}), ("y", {"a2"})):
        g.add_node(n, label=frozenset(p))
        g.add_edge(n, n, weight=w)
    g.add_edge("x", "y", weight=w)
    g.add_edge("y", "x", weight=w)
    return g


def _two(w=1.0):
    import networkx as nx
    g = nx.DiGraph()
    for n, p in (("u", set()), ("v", {"b1"})):
        g.add_node(n, label=frozenset(p))
        g.add_edge(n, n, weight=w)
    g.add_edge("u", "v", weight=w)
    g.add_edge("v", "u", weight=w)
    return {1: _line(w), 2: g}


_TASKS = {1: "[]<>a1 && []<>a2 && [](!(a1 && b1))", 2: "<>[]b1"}


def _plan_team(**kw):
    def c_case(tmp):
        from planners.team import plan_team
        kw.setdefault("initial", {1: "x", 2: "u"})
        return _refused(lambda: plan_team(_two(), _TASKS, **kw), f"plan_team {kw!r}")
    return c_case


def c_plan_team_formula_not_text(tmp):
    from ltl_envs.scenarios import TaskSpec  # noqa: F401  (the kind of object a task may be)
    from planners.team import plan_team

    class Task:
        formula, hard, soft = 3, None, None
    return _refused(lambda: plan_team(_two(), {1: Task(), 2: "<>[]b1"}, initial={1: "x", 2: "u"}),
                    "a task whose formula is 3")


def c_plan_team_task_int(tmp):
    from planners.team import plan_team
    return _refused(lambda: plan_team(_two(), {1: 3, 2: "<>[]b1"}, initial={1: "x", 2: "u"}), "task 3")


def c_plan_team_huge_weights(tmp):
    """Weights 2**1022 (4.5e307): the joint run overflows float64, each member's plan does not."""
    from planners.team import plan_team
    w = math.ldexp(1.0, 1022)
    tasks = {1: "[]<>a1 && []<>a2", 2: "[]<>(b1 && a1)"}
    big = plan_team(_two(w), tasks, alpha=w, initial={1: "x", 2: "u"})
    ref = plan_team(_two(), tasks, alpha=1.0, initial={1: "x", 2: "u"})
    for a in (1, 2):
        assert big.agents[a].cost == math.ldexp(ref.agents[a].cost, 1022), (a, big.agents[a], ref.agents[a])
    return f"planned, costs {[big.agents[a].cost for a in (1, 2)]}"


def c_plan_team_one_robot_1e308(tmp):
    """One robot, weights 1e308: plan_team and planners.plan give the same verdict."""
    from ltl_envs.errors import LtlEnvsError
    from planners import plan
    from planners.team import plan_team
    g = _line(1e308)
    outcomes = []
    for f in (lambda: plan(g, "<>a2", initial="x").cost,
              lambda: plan_team({1: g}, {1: "<>a2"}, initial={1: "x"}).agents[1].cost):
        try:
            outcomes.append(f())
        except LtlEnvsError as exc:
            outcomes.append(type(exc).__name__)
    assert outcomes[0] == outcomes[1], outcomes
    return f"both {outcomes[0]!r}"


def c_plan_team_one_robot_1e_308(tmp):
    from planners import plan
    from planners.team import plan_team
    g = _line(1e-308)
    a = plan(g, "[]<>a1 && []<>a2", initial="x").cost
    b = plan_team({1: g}, {1: "[]<>a1 && []<>a2"}, initial={1: "x"}).agents[1].cost
    assert a == b, (a, b)
    return f"both cost {a!r}"


def _online_weight(w):
    def c_case(tmp):
        from planners.online import OnlinePlanner
        g = _line()
        g["x"]["y"]["weight"] = w
        return _refused(lambda: OnlinePlanner(g, "[]<>a2", "x", clock=lambda: 0.0), f"edge weight {w!r}")
    return c_case


def _online_clock(value):
    def c_case(tmp):
        from planners.online import OnlinePlanner
        return _refused(lambda: OnlinePlanner(_line(), "[]<>a2", "x", clock=lambda: value), f"clock() -> {value!r}")
    return c_case


def c_online_half_applied_observe(tmp):
    """A report whose label is new and whose passage cannot be weighed (no centres): refused, and
    then the label alone is a change that the plan reacts to (as on a fresh planner)."""
    import networkx as nx

    from ltl_envs.errors import ParameterError
    from ltl_envs.world.knowledge import Sense
    from planners.online import OnlinePlanner

    def graph():
        g = nx.DiGraph()
        for n, lab in (("s", ()), ("m", ()), ("d", ()), ("g", ("goal",))):
            g.add_node(n, label=frozenset(lab))
            g.add_edge(n, n, weight=1.0)
        for u, v, w in (("s", "m", 1.0), ("m", "g", 1.0), ("s", "d", 3.0), ("d", "g", 3.0)):
            g.add_edge(u, v, weight=w)
            g.add_edge(v, u, weight=w)
        return g

    p = OnlinePlanner(graph(), "[]<>goal && []!bad", "s", clock=lambda: 0.0, n_call=99)
    try:
        p.observe(Sense(labels=(("m", frozenset({"bad"}), frozenset()),), edges=frozenset({("s", "g")})))
    except ParameterError:
        pass
    else:
        raise Unrefused("a passage without centres to weigh it by")
    r = p.observe(Sense(labels=(("m", frozenset({"bad"}), frozenset()),)))
    assert r.changed, "the refused observe had written the label already"
    assert "m" not in p.plan.prefix[1:] + p.plan.suffix, f"the plan still crosses m: {p.plan}"
    return "refused whole; the fact re-sent changed the plan"


# ---- sizes ----------------------------------------------------------------------------------------

def c_make_automaton_size(tmp):
    import gymnasium

    import ltl_envs  # noqa: F401
    return _refused(lambda: gymnasium.make("ltl_envs/Grid-v0", automaton_size=10**10), "automaton_size=10**10")


def c_ltlenv_automaton_size(tmp):
    from ltl_envs.envs import LtlEnv
    return _refused(lambda: LtlEnv("Grid", automaton_size=10**8), "automaton_size=10**8")


def c_grid_scenario_n(tmp):
    from ltl_envs.scenarios import grid_scenario
    return _refused(lambda: grid_scenario(n=100000), "grid_scenario(n=100000)")


def c_make_grid_n(tmp):
    import gymnasium

    import ltl_envs  # noqa: F401
    return _refused(lambda: gymnasium.make("ltl_envs/Grid-v0", scenario_kwargs={"n": 30000}), "Grid-v0 n=30000")


def c_random_partition_n(tmp):
    from ltl_envs.scenarios import random_partition
    return _refused(lambda: random_partition(10**9), "random_partition(10**9)")


def c_random_partition_at_cap(tmp):
    """The largest allowed partition is built in time (the split loop was quadratic)."""
    from ltl_envs.scenarios import random_partition
    from ltl_envs.scenarios.generators import DEFAULT_MAX_REGIONS
    sc = random_partition(DEFAULT_MAX_REGIONS, size=(1000.0, 1000.0), n_labels=0)
    assert len(sc.workspace.regions) == DEFAULT_MAX_REGIONS
    return f"{DEFAULT_MAX_REGIONS} regions"


# ---- the vector env (issue 21): bad actions are refused, and the env steps on afterwards --------

def _vector_action(make_action, env_id: str = "ltl_envs/OfficeDeliver-v0"):
    def c_case(tmp):
        import gymnasium
        import numpy as np

        from ltl_envs.errors import InvalidActionError

        envs = gymnasium.make_vec(env_id, num_envs=3, vectorization_mode="vector_entry_point")
        envs.reset(seed=0)
        try:
            envs.step(make_action(np))
        except InvalidActionError:
            envs.step(envs.action_space.sample())  # still usable
            raise
        raise Unrefused(f"accepted a bad action for {env_id}")
    return c_case


CASES: list[tuple[str, str, object]] = [
    # the vector env's actions
    ("actions of shape (2, 2) for 3 envs", "LtlVectorEnv.step", _vector_action(lambda np: np.zeros((2, 2)))),
    ("actions of shape (3,)", "LtlVectorEnv.step", _vector_action(lambda np: np.zeros(3))),
    ("a NaN action", "LtlVectorEnv.step", _vector_action(lambda np: np.array([[0, 0], [np.nan, 0], [0, 0]]))),
    ("an inf action", "LtlVectorEnv.step", _vector_action(lambda np: np.array([[0, 0], [0, 0], [0, -np.inf]]))),
    ("string actions", "LtlVectorEnv.step", _vector_action(lambda np: np.array([["a", "b"]] * 3))),
    ("a dict action", "LtlVectorEnv.step", _vector_action(lambda np: {"move": np.zeros((3, 2))})),
    ("a NaN move, fallback path", "LtlVectorEnv.step PickDrop",
     _vector_action(lambda np: {"move": np.full((3, 2), np.nan), "action": np.zeros(3, dtype=np.int64)},
                    "ltl_envs/PickDrop-v0")),
    # parallel_env / env kwargs and the team env's arguments
    ("n=[4]", "parallel_env team_grid_v0", _team(n=[4])),
    ("n=4.0", "parallel_env team_grid_v0", _team(n=4.0)),
    ("seed=-1", "parallel_env team_grid_v0", _team(seed=-1)),
    ("seed='0'", "parallel_env team_grid_v0", _team(seed="0")),
    ("meet_fraction='abc'", "parallel_env team_grid_v0", _team(meet_fraction="abc")),
    ("meet_fraction=nan", "parallel_env team_grid_v0", _team(meet_fraction=math.nan)),
    ("n_robots=True", "parallel_env team_grid_v0", _team(n_robots=True)),
    ("unknown kwarg nn=4", "parallel_env team_grid_v0", _team(nn=4)),
    ("unknown kwarg n=4", "parallel_env four_robots_v0", _team_named("four_robots_v0", n=4)),
    ("collisions='no'", "parallel_env team_grid_v0", _team(collisions="no")),
    ("collisions=1", "parallel_env two_agents_v0", _team_named("two_agents_v0", collisions=1)),
    ("max_cycles=2.5", "parallel_env two_agents_v0", _team_named("two_agents_v0", max_cycles=2.5)),
    ("observation_space('nobody')", "TeamEnv", c_space_nobody),
    ("action_space('nobody')", "TeamEnv", c_action_space_nobody),
    ("region_graph(robot_radius='abc')", "TeamEnv", c_region_graph_radius),
    ("region_graph(robot_radius='abc')", "Workspace", c_workspace_region_graph_radius),
    ("reset(options=['task'])", "TeamEnv", c_team_reset_options_not_dict),
    ("reset(seed=-1)", "TeamEnv", c_team_reset_seed),
    ("reset(options={'tsak': ...})", "LtlEnv", c_single_reset_unknown_option),
    ("reset(options={'task': 3})", "LtlEnv", c_single_reset_task_type),
    ("NaN action at the first agent", "AEC env two_agents_v0", _aec_bad_first(lambda np: np.array([np.nan, 0.0]))),
    ("inf action at the first agent", "AEC env two_agents_v0", _aec_bad_first(lambda np: np.array([0.0, np.inf]))),
    ("action of shape (3,)", "AEC env two_agents_v0", _aec_bad_first(lambda np: np.zeros(3))),
    ("action 'go'", "AEC env two_agents_v0", _aec_bad_first(lambda np: "go")),
    # planners
    ("beta=('r1',)", "plan_team", _plan_team(beta=("r1",))),
    ("beta='r1'", "plan_team", _plan_team(beta="r1")),
    ("beta={1: '1'}", "plan_team", _plan_team(beta={1: "1"})),
    ("initial=['x', 'u']", "plan_team", _plan_team(initial=["x", "u"])),
    ("gamma='1'", "plan_team", _plan_team(gamma="1")),
    ("task .formula = 3", "plan_team", c_plan_team_formula_not_text),
    ("task 3", "plan_team", c_plan_team_task_int),
    ("weights 2**1022, two-robot cluster", "plan_team", c_plan_team_huge_weights),
    ("weights 1e308, one robot", "plan_team vs planners.plan", c_plan_team_one_robot_1e308),
    ("weights 1e-308, one robot", "plan_team vs planners.plan", c_plan_team_one_robot_1e_308),
    ("edge weight nan", "OnlinePlanner", _online_weight(math.nan)),
    ("edge weight '1.5'", "OnlinePlanner", _online_weight("1.5")),
    ("edge weight -1", "OnlinePlanner", _online_weight(-1.0)),
    ("edge weight inf", "OnlinePlanner", _online_weight(math.inf)),
    ("edge weight True", "OnlinePlanner", _online_weight(True)),
    ("clock() -> None", "OnlinePlanner", _online_clock(None)),
    ("clock() -> 'now'", "OnlinePlanner", _online_clock("now")),
    ("clock() -> nan", "OnlinePlanner", _online_clock(math.nan)),
    ("observe: new label + unweighable passage", "OnlinePlanner.observe", c_online_half_applied_observe),
    # sizes
    ("n=300", "parallel_env team_grid_v0", _team(n=300)),
    ("n_robots=1500", "parallel_env team_grid_v0", _team(n=40, n_robots=1500)),
    ("automaton_size=10**10", "gymnasium.make Grid-v0", c_make_automaton_size),
    ("automaton_size=10**8", "LtlEnv", c_ltlenv_automaton_size),
    ("n=100000", "grid_scenario", c_grid_scenario_n),
    ("scenario_kwargs n=30000", "gymnasium.make Grid-v0", c_make_grid_n),
    ("n_regions=10**9", "random_partition", c_random_partition_n),
    ("n_regions at the cap", "random_partition", c_random_partition_at_cap),
]
