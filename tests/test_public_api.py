"""The packages' top-level names are what their index says they are."""

from __future__ import annotations

import subprocess
import sys

import pytest

import ltl_envs
import ltl_envs.errors


def test_top_level_exports_the_whole_error_family():
    names = ltl_envs.errors.__all__
    assert "AutomatonFormatError" in names
    for name in names:
        assert name in ltl_envs.__all__
        assert getattr(ltl_envs, name) is getattr(ltl_envs.errors, name)
        assert issubclass(getattr(ltl_envs, name), ltl_envs.LtlEnvsError)


_NAMES_CODE = """
import importlib, pkgutil, sys, types
import planners
order = sys.argv[1]
if order == "scenario_fts first":
    assert isinstance(planners.scenario_fts, types.ModuleType)  # before anything imported it
names = sorted(m.name for m in pkgutil.iter_modules(planners.__path__))
for name in (names if order != "reverse" else names[::-1]):
    importlib.import_module("planners." + name)
assert callable(planners.plan) and planners.plan.__name__ == "plan", planners.plan
assert planners.plan is importlib.import_module("planners._entry").plan
assert "planners.plan" not in sys.modules
from planners import plan
assert plan is planners.plan
assert planners.scenario_fts is sys.modules["planners.scenario_fts"]
assert callable(planners.scenario_fts.scenario_fts)
"""


@pytest.mark.parametrize("order", ["forward", "reverse", "scenario_fts first"])
def test_planners_plan_is_the_function_and_scenario_fts_the_module_in_any_import_order(order):
    """No submodule shadows ``planners.plan``; ``planners.scenario_fts`` (README) needs no prior import."""
    out = subprocess.run([sys.executable, "-c", _NAMES_CODE, order], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
