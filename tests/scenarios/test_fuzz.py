"""Fuzzing the scenario loader (issue 8.9): random and mutated TOML/JSON files either load or
raise a member of the LtlEnvsError family, never anything else. Example budgets are fixed; CI
derandomises through its hypothesis profile (tests/conftest.py)."""

from __future__ import annotations

import copy
import json

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ltl_envs.errors import LtlEnvsError
from ltl_envs.scenarios import load_scenario, scenario_from_dict
from ltl_envs.scenarios.loader import BUILTIN_DIR
from ltl_envs.scenarios.schema import Scenario

VALID = {
    "name": "Fuzz",
    "max_episode_steps": 500,
    "dt": 0.1,
    "workspace": {
        "bounds": [0.0, 0.0, 8.0, 4.0],
        "partition": True,
        "regions": [
            {"name": "home", "rect": [0.0, 0.0, 4.0, 4.0]},
            {"name": "shop", "rect": [4.0, 0.0, 8.0, 4.0], "props": ["key"]},
        ],
        "walls": [{"a": [4.0, 0.0], "b": [4.0, 1.5], "thickness": 0.05}],
        "obstacles": [{"name": "desk", "circle": {"center": [6.5, 3.0], "radius": 0.4}},
                      {"name": "box", "polygon": [[1.0, 1.0], [2.0, 1.0], [1.5, 2.0]]}],
        "extra_props": ["ghost"],
    },
    "robots": [{"name": "r", "start": "home", "radius": 0.2, "max_speed": 1.0, "dynamics": "unicycle"},
               {"start": [6.0, 1.0], "heading": 0.5}],
    "internal": {"props": ["has_key"], "initial": []},
    "actions": [{"name": "pick", "cost": 1.0, "requires": ["key", "!has_key"], "effects": {"has_key": True}}],
    "task": {"formula": "<>(pick && <>home) && []!ghost"},
}

LEAVES = st.one_of(
    st.none(), st.booleans(), st.integers(min_value=-(10**500), max_value=10**500),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=12),
    st.sampled_from(["home", "shop", "key", "<>home", "", "[]", "r1", "single_integrator", "x y", "!key"]),
)
VALUES = st.recursive(LEAVES, lambda kids: st.one_of(st.lists(kids, max_size=5),
                                                     st.dictionaries(st.text(max_size=8), kids, max_size=4)),
                      max_leaves=12)
KEYS = st.sampled_from(["name", "start", "rect", "circle", "polygon", "bounds", "regions", "formula", "hard",
                        "soft", "props", "effects", "requires", "extends", "radius", "a", "b", "center",
                        "boundary", "partition", "initial", "heading", "cost", "zzz"])


def _paths(data, prefix=()):
    yield prefix
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _paths(v, prefix + (i,))


@st.composite
def mutated(draw):
    data = copy.deepcopy(VALID)
    for _ in range(draw(st.integers(1, 4))):
        paths = [p for p in _paths(data) if p]
        path = draw(st.sampled_from(paths))
        parent = data
        for k in path[:-1]:
            parent = parent[k]
        op = draw(st.sampled_from(["replace", "delete", "add"]))
        if op == "replace":
            parent[path[-1]] = draw(VALUES)
        elif op == "delete":
            del parent[path[-1]]
        elif isinstance(parent, dict):
            parent[draw(KEYS)] = draw(VALUES)
        else:
            parent.append(draw(VALUES))
    return data


def _check(load):
    try:
        sc = load()
    except LtlEnvsError:
        return None
    assert isinstance(sc, Scenario)
    return sc


def test_the_unmutated_scenario_loads():
    sc = scenario_from_dict(copy.deepcopy(VALID))
    assert sc.name == "Fuzz" and [s.regions for s in sc.starts] == [("home",), ()]


@settings(max_examples=300, deadline=None)
@given(mutated())
def test_mutated_structures(data):
    _check(lambda: scenario_from_dict(data, path="fuzz.json"))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(mutated())
def test_mutated_json_files(tmp_path, data):
    p = tmp_path / "fuzz.json"
    p.write_text(json.dumps(data), encoding="utf-8")
    _check(lambda: load_scenario(p))


@settings(max_examples=100, deadline=None)
@given(st.dictionaries(st.text(max_size=10), VALUES, max_size=6))
def test_random_structures(data):
    _check(lambda: scenario_from_dict(data, path="fuzz.json"))


TOML = (BUILTIN_DIR / "PickDrop.toml").read_text(encoding="utf-8")


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.tuples(st.integers(0, len(TOML)), st.integers(0, 6),
                          st.sampled_from(["", "[", "]", "{", "}", "=", '"', ",", "\n", "0", "-", "1e999", "é",
                                           "\x00", "[[robots]]\n", "99999999999999999999999"])),
                min_size=1, max_size=5))
def test_mutated_toml_text(tmp_path, edits):
    text = TOML
    for pos, cut, ins in edits:
        pos = min(pos, len(text))
        text = text[:pos] + ins + text[pos + cut:]
    p = tmp_path / "fuzz.toml"
    p.write_text(text, encoding="utf-8")
    _check(lambda: load_scenario(p))


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.binary(max_size=300))
def test_random_bytes(tmp_path, raw):
    for suffix in ("toml", "json"):
        p = tmp_path / f"fuzz.{suffix}"
        p.write_bytes(raw)
        _check(lambda: load_scenario(p))
