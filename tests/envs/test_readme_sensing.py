"""The README's "Partially-known workspaces" section: its TOML is the built-in's, its code runs."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

from ltl_envs.scenarios import load_scenario
from ltl_envs.scenarios.loader import BUILTIN_DIR

README = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
SECTION = re.search(r"^## Partially-known workspaces\n(.*?)(?=^## |\Z)", README, re.S | re.M).group(1)


def test_toml_is_the_builtin_file():
    (block,) = re.findall(r"```toml\n(.*?)```", SECTION, re.S)
    shown = tomllib.loads(block)
    builtin = tomllib.loads((BUILTIN_DIR / "SurveillanceUnknown.toml").read_text(encoding="utf-8"))
    assert {k: v for k, v in builtin.items() if k != "description"} == shown
    assert load_scenario("SurveillanceUnknown").robot.sensing_radius == 1.0  # "default 1 m"


def test_code_runs():
    ns: dict = {}
    (code,) = re.findall(r"```python\n(.*?)```", SECTION, re.S)
    exec(compile(code, "README:Partially-known workspaces", "exec"), ns)  # noqa: S102
    assert ns["obs"]["belief"].shape == (12, 16) and ns["obs"]["perceived"].shape == (12,)
    assert "sensed" in ns["info"] and set(ns["fg"].nodes) == set(ns["belief"].regions)
    assert not ns["fg"].has_edge("s6", "s10")
