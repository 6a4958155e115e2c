"""Team scenario schema: the naming rule of robot-qualified propositions, and errors with fields."""

from __future__ import annotations

import copy

import networkx as nx
import pytest

from ltl_envs.errors import ScenarioError, ScenarioPropositionError, UnknownPropositionError
from ltl_envs.scenarios import load_scenario, scenario_from_dict
from ltl_envs.scenarios.team import TEAM_DIR, load_team_scenario, team_builtin_names, team_from_dict
from ltl_envs.multiagent.team_grid_v0 import team_grid_scenario

BASE = {
    "name": "Pair",
    "workspace": {"bounds": [0.0, 0.0, 4.0, 2.0], "partition": True,
                  "regions": [{"name": "home", "rect": [0.0, 0.0, 2.0, 2.0]},
                              {"name": "hall", "rect": [2.0, 0.0, 4.0, 2.0], "props": ["obs"]}]},
    "robots": [{"name": "a", "start": "home", "task": {"formula": "[]<>home"}},
               {"name": "b", "start": "hall", "blind_to": ["obs"], "task": {"formula": "[]<>hall"}}],
}


def _with(path, value):
    data = copy.deepcopy(BASE)
    *head, last = path
    node = data
    for k in head:
        node = node[k]
    node[last] = value
    return data


def _error(data, cls=ScenarioError):
    with pytest.raises(cls) as exc:
        team_from_dict(data, path="team.toml")
    return exc.value


def test_own_propositions_and_blindness():
    sc = team_from_dict(BASE)
    assert sc.robot("a").propositions == ("a.hall", "a.home", "a.obs")
    assert sc.robot("b").propositions == ("b.hall", "b.home")  # b does not see obs
    assert sc.propositions == ("a.hall", "a.home", "a.obs", "b.hall", "b.home")


def test_bare_name_is_own_and_qualified_name_is_the_others():
    sc = team_from_dict(_with(["robots", 0, "task"], {"formula": "[]<>(hall && b.hall)"}))
    assert sc.robot("a").task.formula == "G F (a.hall & b.hall)"
    assert sc.robot("a").reads == {"a.hall", "b.hall"}


def test_hard_and_soft_parts_are_resolved_separately():
    sc = team_from_dict(_with(["robots", 0, "task"], {"hard": "[]!obs", "soft": "[]<>(home && b.hall)"}))
    task = sc.robot("a").task
    assert (task.hard, task.soft) == ("G !a.obs", "G F (a.home & b.hall)")
    assert task.combined == "(G !a.obs) && (G F (a.home & b.hall))"


@pytest.mark.parametrize("formula, message", [
    ("[]<>hal", "did you mean 'hall'"),
    ("[]<>c.home", "no robot 'c'"),
    ("[]<>b.obs", "no region of robot 'b' carries 'obs'"),
])
def test_unknown_propositions(formula, message):
    err = _error(_with(["robots", 0, "task"], {"formula": formula}), ScenarioPropositionError)
    assert isinstance(err, UnknownPropositionError)
    assert err.field == "robots[0].task.formula" and message in str(err)


def test_a_name_only_others_have_is_ambiguous():
    err = _error(_with(["robots", 1, "task"], {"formula": "[]<>obs"}), ScenarioPropositionError)
    assert err.field == "robots[1].task.formula" and "ambiguous" in str(err) and "'a.obs'" in str(err)


@pytest.mark.parametrize("path, value, field, message", [
    (["robots", 0, "task"], {"formula": "[]<>(home"}, "robots[0].task.formula", "malformed"),
    (["robots", 0, "task"], {"formula": "<>home", "hard": "[]home"}, "robots[0].task", "not both"),
    (["robots", 0, "workspace"], ["hom"], "robots[0].workspace[0]", "did you mean 'home'"),
    (["robots", 0, "workspace"], ["hall"], "robots[0].start", "outside the robot's workspace"),
    (["robots", 1, "blind_to"], ["obz"], "robots[1].blind_to[0]", "did you mean 'obs'"),
    (["robots", 0, "name"], "a.b", "robots[0].name", "not a valid robot name"),
    (["team"], {"colisions": False}, "team.colisions", "did you mean 'collisions'"),
    (["task"], {"formula": "<>home"}, "task", "its own task"),
    (["robots", 0, "task"], {"formula": ""}, "robots[0].task.formula", "is empty"),  # not "no task"
    (["robots", 1, "task"], {"hard": "[]!obs", "soft": "  "}, "robots[1].task.soft", "is empty"),
])
def test_schema_errors_name_the_field(path, value, field, message):
    err = _error(_with(path, value))
    assert err.field == field and message in str(err)


def test_a_robot_without_task():
    data = copy.deepcopy(BASE)
    del data["robots"][1]["task"]
    err = _error(data)
    assert err.field == "robots[1].task"


def test_single_robot_loader_rejects_team_files():
    with pytest.raises(ScenarioError, match="ltl_envs.multiagent"):
        scenario_from_dict(copy.deepcopy(BASE))
    with pytest.raises(ScenarioError, match="team scenario"):
        load_scenario(str(TEAM_DIR / "FourRobots.toml"))


def test_team_builtins_are_not_single_robot_builtins():
    from ltl_envs.scenarios import builtin_names

    assert set(team_builtin_names()) == {"AerialGround", "FourRobots", "TwoAgents"}
    assert not set(team_builtin_names()) & set(builtin_names())


def _graph_without(g, prop_suffix):
    return g.subgraph([n for n, d in g.nodes(data=True) if not any(p.endswith(prop_suffix) for p in d["label"])])


def test_four_robots_layout_matches_the_case_study():
    sc = load_team_scenario("FourRobots")
    assert len(sc.workspace.regions) == 26 and sc.agents == ("r1", "r2", "r3", "r4")
    for name in ("r2", "r3", "r4"):
        assert len(sc.robot(name).regions) == 6 and sc.robot(name).confined
    # transition cost 8 between adjacent regions (5 in the thesis; raised in issue 9.6, see four_robots_v0), 1 to stay
    g1 = sc.region_graph("r1")
    assert {w for u, v, w in g1.edges(data="weight") if u != v} == {8.0}
    assert {w for u, v, w in g1.edges(data="weight") if u == v} == {1.0}
    # brute force on the FTS: storage and unloading on one obstacle-free cycle for r2 and r4, not r3
    for name, feasible in (("r2", True), ("r3", False), ("r4", True)):
        g = sc.region_graph(name)
        free = _graph_without(g, ".obs")
        start = g.graph["initial"]
        reach = nx.descendants(free, start) | {start}
        ok = any(f"{name}.storage" in free.nodes[n]["label"] for n in reach) and \
            any(f"{name}.unload" in free.nodes[n]["label"] for n in reach)
        assert ok == feasible, name
    # r1 reaches c1, c2, c3 and the meeting region u4p, which r4 reaches too
    reach1 = nx.descendants(g1, "h2") | {"h2"}
    assert {"c1", "c2", "c3", "u4p"} <= reach1
    assert "u4p" in nx.descendants(sc.region_graph("r4"), "w4")
    assert sc.robot("r1").reads == {"r1.c1", "r1.c2", "r1.c3", "r1.u4p", "r4.u4p"}


def test_two_agents_is_example_4_1():
    sc = load_team_scenario("TwoAgents")
    assert sc.robot("agent1").reads == {"agent1.a1", "agent1.a2", "agent2.b1"}
    assert sc.robot("agent2").reads == {"agent2.b1"}


def test_team_grid_is_seeded_and_meets_by_fraction():
    a, b = team_grid_scenario(5, 4, seed=7), team_grid_scenario(5, 4, seed=7)
    assert [r.task for r in a.robots] == [r.task for r in b.robots]
    none = team_grid_scenario(5, 4, seed=7, meet_fraction=0.0)
    every = team_grid_scenario(5, 4, seed=7, meet_fraction=1.0)
    for r in none.robots:
        assert all(p.startswith(r.name + ".") for p in r.reads)
    for i, r in enumerate(every.robots):
        others = {p.split(".")[0] for p in r.reads} - {r.name}
        assert others == {f"r{j}" for j in range(i + 1, 4)}


def test_unknown_builtin_names_and_bad_generator_arguments():
    from ltl_envs.errors import ParameterError, UnknownNameError
    from ltl_envs import multiagent

    with pytest.raises(UnknownNameError, match="did you mean 'four_robots_v0'"):
        multiagent.parallel_env("four_robot_v0")
    with pytest.raises(ScenarioError, match="did you mean 'FourRobots'"):
        load_team_scenario("FourRobot")
    for kwargs in ({"n": 1}, {"n": 2, "n_robots": 5}, {"meet_fraction": 1.5}):
        with pytest.raises(ParameterError):
            team_grid_scenario(**kwargs)
