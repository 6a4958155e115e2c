"""The README's checkable claims: env ids and tasks, the quick start, code blocks, CLI, suites."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import gymnasium
import pytest

import ltl_envs  # noqa: F401  (registers the ids)
from ltl_envs.logic.parse import parse

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def _section(title: str) -> str:
    m = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## |\Z)", README, re.S | re.M)
    assert m, f"README has no '## {title}' section"
    return m.group(1)


def _blocks(text: str, lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", text, re.S)


def _env_rows() -> dict[str, str]:
    m = re.search(r"<!-- env-table.*?-->\n(.*?)<!-- /env-table -->", README, re.S)
    assert m, "README has no env-table markers"
    rows = {}
    for line in m.group(1).splitlines():
        cells = re.findall(r"`([^`]*)`", line)
        if line.startswith("| `ltl_envs/") and len(cells) >= 2:
            rows[cells[0]] = cells[1]
    return rows


def test_env_table_lists_exactly_the_registered_ids():
    from ltl_envs.envs.registration import env_ids

    # the ids importing ltl_envs registers (other tests may register_scenario ids of their own)
    registered = set(env_ids())
    assert registered <= {k for k in gymnasium.registry if k.startswith("ltl_envs/")}
    listed = set(_env_rows())
    assert listed == registered, f"missing from README: {sorted(registered - listed)}; " \
                                 f"not registered: {sorted(listed - registered)}"


@pytest.mark.parametrize("env_id", sorted(_env_rows()))
def test_env_table_task_is_the_envs_task(env_id):
    env = gymnasium.make(env_id)
    try:
        assert parse(_env_rows()[env_id]) is parse(env.unwrapped.scenario.task.combined)
    finally:
        env.close()


def test_your_own_scenario_runs(tmp_path, monkeypatch):
    """The section's TOML block, written to a tmp dir as kitchen.toml, then its Python block there."""
    section = _section("Your own scenario")
    tomls, pys = _blocks(section, "toml"), _blocks(section, "python")
    assert len(tomls) == 1 and len(pys) == 1
    (tmp_path / "kitchen.toml").write_text(tomls[0], encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    ns: dict = {}
    try:
        exec(compile(pys[0], "README:Your own scenario", "exec"), ns)  # noqa: S102
    finally:
        gymnasium.registry.pop("ltl_envs/Kitchen-v0", None)
    assert ns["env"].unwrapped.scenario.name == "Kitchen"
    assert ns["info"]["satisfied"] and "office" in ns["info"]["label"]


def test_quick_start_is_two_dev_commands():
    blocks = _blocks(_section("Quick start"), "sh")
    assert len(blocks) == 1
    commands = [line.split("#")[0].strip() for line in blocks[0].splitlines() if line.split("#")[0].strip()]
    assert commands == ["./dev bench", "./dev test"]
    dev = (ROOT / "dev").read_text()
    assert "bench)" in dev and "-m benchmarks baselines" in dev and "test)" in dev and "-m pytest" in dev
    assert "venv" in dev  # both commands create the virtual environment themselves


def test_python_blocks_run():
    """The Python blocks of 'Using an env', 'Planner API' and 'Translating formulas', in order."""
    ns: dict = {}
    for title in ("Using an env", "Planner API", "Translating formulas"):
        for code in _blocks(_section(title), "python"):
            exec(compile(code, f"README:{title}", "exec"), ns)  # noqa: S102
    assert ns["env"].unwrapped.scenario.name == "OfficeDeliver"


def test_translate_command(capsys):
    from ltl_envs.cli import main

    code = _blocks(_section("Translating formulas"), "sh")[0]
    line = next(ln for ln in code.splitlines() if ln.startswith("ltl-envs translate"))
    import shlex

    argv = shlex.split(line.split("#")[0])[1:]
    assert main(argv) in (0, None)
    out = capsys.readouterr().out
    assert out.lstrip().startswith("never {")


def test_benchmark_suites_exist():
    from benchmarks.__main__ import suites

    listed = re.findall(r"^\| `(\w+)` \|", _section("Benchmarks"), re.M)
    assert len(listed) == len(set(listed)) >= 10
    missing = sorted(set(listed) - set(suites()))
    assert not missing, f"README lists benchmark suites that do not exist: {missing}"
    unlisted = sorted(set(suites()) - set(listed))
    assert not unlisted, f"README's Benchmarks table does not list the suites {unlisted}"


@pytest.mark.parametrize("suite", ["baselines", "translate", "scaling", "envs", "team"])
def test_suite_options(suite):
    out = subprocess.run([sys.executable, "-m", "benchmarks", suite, "--help"], cwd=ROOT,
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    flags = ["--csv"] + (["--episodes", "--ids", "--out", "--seed"] if suite == "baselines" else [])
    for flag in flags:
        assert flag in out.stdout, f"README says {suite} takes {flag}"


def test_layout_paths_exist():
    block = _blocks(_section("Project layout"), "")[0]
    for line in block.splitlines():
        path = line.split()[0] if line.strip() and not line.startswith(" ") else None
        if path:
            assert (ROOT / path.rstrip("/")).exists(), f"README layout names {path}, which does not exist"


def test_references():
    assert "Motion and Task Planning under LTL Specifications" in README
    assert "Gastin" in README and "Oddoux" in README and "CAV 2001" in README


def test_design_document_is_linked_and_names_real_modules():
    """docs/design.md is in the repository, README links it, and every module it names exists."""
    import importlib.util

    design = (ROOT / "docs" / "design.md").read_text(encoding="utf-8")
    assert "(docs/design.md)" in README
    built = design.split("## Not built yet")[0]  # what the last section names does not exist yet
    groups = set(re.findall(r'entry-points\."([^"]+)"', (ROOT / "pyproject.toml").read_text()))
    names = set(re.findall(r"`((?:ltl_envs|planners|benchmarks)(?:\.[a-z_]+)+)`", built)) - groups
    assert len(names) >= 5
    for name in sorted(names):
        parts = name.split(".")
        # a dotted name is a module, or an attribute of the longest importable prefix
        for k in range(len(parts), 0, -1):
            module = ".".join(parts[:k])
            if importlib.util.find_spec(module) is not None:
                obj = importlib.import_module(module)
                for attr in parts[k:]:
                    assert hasattr(obj, attr), f"docs/design.md names {name!r}, but {module} has no {attr!r}"
                    obj = getattr(obj, attr)
                break
        else:
            raise AssertionError(f"docs/design.md names {name!r}, which does not exist")
