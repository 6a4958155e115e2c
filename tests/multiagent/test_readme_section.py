"""The README's "Multi-robot envs" section: its code runs and its table lists the built-ins."""

from __future__ import annotations

import re
from pathlib import Path

from ltl_envs.multiagent import NAMES
from ltl_envs.multiagent.registration import BUILTIN_TEAM_ENVS

README = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
SECTION = re.search(r"^## Multi-robot envs\n(.*?)(?=^## |\Z)", README, re.S | re.M).group(1)


def test_table_lists_every_builtin_with_its_id():
    rows = re.findall(r"^\| `(\w+)` \| `([^`]+)` \|", SECTION, re.M)
    assert {m for m, _ in rows} == set(NAMES)
    assert {i for _, i in rows} == {f"ltl_envs/{k}-v0" for k in BUILTIN_TEAM_ENVS}
    assert all(BUILTIN_TEAM_ENVS[i.split("/")[1][:-3]][0] == m for m, i in rows)


def test_code_runs():
    ns: dict = {}
    for code in re.findall(r"```python\n(.*?)```", SECTION, re.S):
        exec(compile(code, "README:Multi-robot envs", "exec"), ns)  # noqa: S102
    assert ns["par"].agents == []  # the episode ran to its end
    assert ns["fts"].graph["initial"] == "h2"
    assert set(ns["tasks"]) == {"r1", "r2", "r3", "r4"}
    plan = ns["team"].plan  # the TeamPlannerAgent example: the clusters and dist values it states
    assert sorted(map(sorted, plan.clusters)) == [["r1", "r4"], ["r2"], ["r3"]]
    assert {a: p.dist_phi for a, p in plan.agents.items()} == {"r1": 0.0, "r2": 0.0, "r3": 1.0, "r4": 0.0}
    assert all(ns["visits"][a] > 0 for a in ("r1", "r2", "r4"))
