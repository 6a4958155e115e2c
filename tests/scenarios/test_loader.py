"""The loader: valid files (TOML, JSON, extends) and every class of error with its message."""

from __future__ import annotations

import json
import re
import textwrap

import pytest

from ltl_envs.errors import ScenarioError, UnknownPropositionError
from ltl_envs.scenarios import load_scenario, scenario_from_dict

BASE = """\
name = "Tiny"
description = "two rooms"

[workspace]
bounds = [0.0, 0.0, 8.0, 4.0]
partition = true

[[workspace.regions]]
name = "home"
rect = [0.0, 0.0, 4.0, 4.0]

[[workspace.regions]]
name = "kitchen"
rect = [4.0, 0.0, 8.0, 4.0]
props = ["food"]

[[workspace.walls]]
a = [4.0, 0.0]
b = [4.0, 1.5]

[[workspace.obstacles]]
name = "desk"
rect = [1.0, 2.5, 2.0, 3.5]

[[robots]]
name = "robot"
start = [1.0, 1.0]

[internal]
props = ["full"]

[[actions]]
name = "eat"
cost = 1.0
requires = ["food", "!full"]
effects = { full = true }

[task]
formula = "<>(kitchen && eat) && <>[]home"
"""


def write(tmp_path, text, name="tiny.toml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def load_error(tmp_path, text, name="tiny.toml") -> ScenarioError:
    p = write(tmp_path, text, name)
    with pytest.raises(ScenarioError) as info:
        load_scenario(p)
    assert info.value.path == str(p)
    return info.value


def test_valid_file_loads(tmp_path):
    sc = load_scenario(write(tmp_path, BASE))
    assert sc.name == "Tiny"
    assert sc.propositions == ("eat", "food", "full", "home", "kitchen")
    assert sc.actions[0].requires == ("food", "!full") and sc.actions[0].effects == {"full": True}
    assert sc.robot.start == (1.0, 1.0) and sc.max_episode_steps == 1000
    g = sc.workspace.region_graph(0.2)
    assert g.has_edge("home", "kitchen")


def test_json_and_toml_are_equivalent(tmp_path):
    import tomllib

    data = tomllib.loads(BASE)
    p = tmp_path / "tiny.json"
    p.write_text(json.dumps(data, indent=2))
    a, b = load_scenario(p), load_scenario(write(tmp_path, BASE))
    assert a.workspace.regions == b.workspace.regions and a.task == b.task and a.actions == b.actions
    assert scenario_from_dict(data).propositions == a.propositions


@pytest.mark.parametrize("where", ["top", "workspace", "robot"])
def test_non_string_key_in_a_dict_is_a_scenario_error(where):
    import tomllib

    data = tomllib.loads(BASE)
    table = {"top": data, "workspace": data["workspace"], "robot": data["robots"][0]}[where]
    table[7] = "x"  # only a Python dict can have one (TOML and JSON keys are strings)
    with pytest.raises(ScenarioError, match="unknown key 7"):
        scenario_from_dict(data, path="d.toml")


def test_start_as_region_name(tmp_path):
    sc = load_scenario(write(tmp_path, BASE.replace("start = [1.0, 1.0]", 'start = "kitchen"')))
    assert sc.robot.start == (6.0, 2.0)


def test_extends_merges_tables(tmp_path):
    write(tmp_path, BASE, "base.toml")
    child = write(tmp_path, 'extends = "base.toml"\nname = "Child"\n[task]\nformula = "[]<>kitchen"\n', "child.toml")
    sc = load_scenario(child)
    assert sc.name == "Child" and sc.task.formula == "[]<>kitchen"
    assert len(sc.workspace.regions) == 2 and sc.actions[0].name == "eat"
    loop = write(tmp_path, 'extends = "loop.toml"\nname = "Loop"\n', "loop.toml")
    with pytest.raises(ScenarioError, match="extends itself"):
        load_scenario(loop)


@pytest.mark.parametrize("parent", ["", ".", "sub"], ids=["empty", "dot", "directory"])
def test_extends_a_directory_names_the_child_and_field(tmp_path, parent):
    (tmp_path / "sub").mkdir()
    child = write(tmp_path, f'extends = "{parent}"\nname = "Child"\n', "child.toml")
    with pytest.raises(ScenarioError, match="is not a file") as info:
        load_scenario(child)
    assert info.value.field == "extends" and info.value.path.endswith("child.toml")


CASES = [
    # id, replace (old, new) in BASE, expected field, message regex
    ("unknown-proposition", ('formula = "<>(kitchen && eat) && <>[]home"', 'formula = "<>kitchn"'),
     "task.formula", r"uses 'kitchn', which no region, internal state or action defines; did you mean 'kitchen'\?"),
    ("malformed-formula", ('formula = "<>(kitchen && eat) && <>[]home"', 'formula = "<>(kitchen &&"'),
     "task.formula", r"malformed formula: expected a formula after '&&' at column"),
    ("overlapping-regions", ("rect = [4.0, 0.0, 8.0, 4.0]", "rect = [3.0, 0.0, 8.0, 4.0]"),
     "workspace.regions[1]", r"region 'kitchen' overlaps region 'home' .*must not overlap"),
    ("start-inside-obstacle", ("start = [1.0, 1.0]", "start = [1.5, 3.0]"),
     "robots[0].start", r"^\[1\.5, 3\.0\] lies inside obstacle 'desk'$"),
    ("start-touching-obstacle", ("start = [1.0, 1.0]", "start = [1.5, 2.4]"),
     "robots[0].start", r"a robot of radius 0\.2 at \[1\.5, 2\.4\] overlaps obstacle 'desk'"),
    ("start-outside-bounds", ("start = [1.0, 1.0]", "start = [12.0, 3.0]"),
     "robots[0].start", r"\[12\.0, 3\.0\] lies outside the workspace bounds \[0, 0, 8, 4\]"),
    ("start-in-wall", ("start = [1.0, 1.0]", "start = [4.1, 1.0]"),
     "robots[0].start", r"overlaps workspace\.walls\[0\]"),
    ("start-unknown-region", ("start = [1.0, 1.0]", 'start = "kitchn"'),
     "robots[0].start", r"no region named 'kitchn'; did you mean 'kitchen'\?"),
    ("negative-radius", ('name = "robot"\nstart', 'name = "robot"\nradius = -0.2\nstart'),
     "robots[0].radius", r"must be positive, got -0\.2"),
    ("negative-cost", ("cost = 1.0", "cost = -1.0"), "actions[0].cost", r"must not be negative, got -1\.0"),
    ("negative-thickness", ("b = [4.0, 1.5]", "b = [4.0, 1.5]\nthickness = -0.05"),
     "workspace.walls[0].thickness", r"must not be negative"),
    ("zero-dt", ('description = "two rooms"', 'description = "two rooms"\ndt = 0'), "dt", r"must be positive"),
    ("missing-task", ('[task]\nformula = "<>(kitchen && eat) && <>[]home"', ""), "task", r"required field is missing"),
    ("missing-region-name", ('name = "home"\n', ""), "workspace.regions[0].name", r"required field is missing"),
    ("missing-bounds", ("bounds = [0.0, 0.0, 8.0, 4.0]\n", ""), "workspace.bounds", r"required field is missing"),
    ("unknown-key", ('name = "robot"\nstart', 'name = "robot"\nraduis = 0.3\nstart'),
     "robots[0].raduis", r"unknown key 'raduis'; did you mean 'radius'\?"),
    ("unknown-top-key", ('description = "two rooms"', 'descripton = "two rooms"'),
     "descripton", r"did you mean 'description'\?"),
    ("wrong-type", ("bounds = [0.0, 0.0, 8.0, 4.0]", 'bounds = [0.0, 0.0, "8", 4.0]'),
     "workspace.bounds[2]", r"expected a number, got str '8'"),
    ("two-shapes", ('rect = [0.0, 0.0, 4.0, 4.0]', 'rect = [0.0, 0.0, 4.0, 4.0]\ncircle = { center = [1, 1], radius = 1 }'),
     "workspace.regions[0]", r"exactly one of rect, circle or polygon"),
    ("bad-prop-name", ('props = ["food"]', 'props = ["Food item"]'), "workspace.regions[1].props[0]",
     r"not a valid proposition name"),
    ("requires-unknown", ('requires = ["food", "!full"]', 'requires = ["fod", "!full"]'),
     "actions[0].requires[0]", r"uses 'fod', which no region or internal state defines; did you mean 'food'\?"),
    ("effect-not-internal", ("effects = { full = true }", "effects = { food = true }"),
     "actions[0].effects.food", r"'food' is not an internal proposition"),
    ("uncovered-partition", ("rect = [4.0, 0.0, 8.0, 4.0]", "rect = [4.0, 0.0, 7.0, 4.0]"),
     "workspace.regions", r"lies in no region; the regions of a partition must cover"),
    ("region-outside-bounds", ("rect = [4.0, 0.0, 8.0, 4.0]", "rect = [4.0, 0.0, 9.0, 4.0]"),
     "workspace.regions[1]", r"extends outside the workspace bounds"),
    ("bad-dynamics", ('name = "robot"\nstart', 'name = "robot"\ndynamics = "unicylce"\nstart'),
     "robots[0].dynamics", r"did you mean 'unicycle'\?"),
]


@pytest.mark.parametrize("change, field, message", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_errors_name_field_and_reason(tmp_path, change, field, message):
    old, new = change
    assert old in BASE
    err = load_error(tmp_path, BASE.replace(old, new, 1))
    assert err.field == field
    assert re.search(message, err.reason), err.reason
    assert str(err).startswith(f"{err.path}: {field}: ")


def test_unknown_proposition_is_also_unknown_proposition_error(tmp_path):
    err = load_error(tmp_path, BASE.replace("<>[]home", "<>[]hme"))
    assert isinstance(err, UnknownPropositionError) and isinstance(err, ValueError)


def test_bad_toml_syntax_names_file_and_line(tmp_path):
    err = load_error(tmp_path, BASE.replace('name = "Tiny"', 'name = "Tiny'))
    assert err.field is None
    assert re.search(r"invalid TOML: .*line 1", err.reason)
    assert str(err).startswith(str(tmp_path / "tiny.toml"))


def test_bad_json_syntax_names_line_and_column(tmp_path):
    err = load_error(tmp_path, '{\n  "name": "Tiny",\n  "workspace": {,}\n}\n', "tiny.json")
    assert re.search(r"invalid JSON: .*\(at line 3, column \d+\)", err.reason)


def test_unknown_builtin_suggests():
    with pytest.raises(ScenarioError, match="did you mean 'OfficeDeliver'"):
        load_scenario("OfficeDelivr")


def test_missing_file_and_wrong_suffix(tmp_path):
    with pytest.raises(ScenarioError, match="no such scenario file"):
        load_scenario(tmp_path / "none.toml")
    p = tmp_path / "tiny.yaml"
    p.write_text("name: x")
    with pytest.raises(ScenarioError, match="unsupported file type"):
        load_scenario(p)


def test_extra_props_make_infeasible_tasks_valid(tmp_path):
    text = BASE.replace("<>[]home", "<>[]home && <>basket")
    err = load_error(tmp_path, text)
    assert "basket" in err.reason
    sc = load_scenario(write(tmp_path, text.replace("partition = true", 'partition = true\nextra_props = ["basket"]')))
    assert "basket" in sc.propositions and all("basket" not in r.props for r in sc.workspace.regions)
