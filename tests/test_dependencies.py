"""Dependencies point one way: nothing under ltl_envs/ imports planners or benchmarks, not even lazily.

The import graph is read statically (``ast``) from every module under ltl_envs/: ``import x``,
``from x import y`` (relative ones resolved), imports inside functions and classes, and
``importlib.import_module("x")`` / ``__import__("x")`` with a string literal. In-repo modules are
followed transitively, so a path ltl_envs -> ltl_envs.a -> planners is caught too.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FORBIDDEN = ("planners", "benchmarks")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _resolve(module: str | None, level: int, here: str, is_package: bool) -> str:
    if level == 0:
        return module or ""
    base = here.split(".") if is_package else here.split(".")[:-1]
    base = base[: len(base) - (level - 1)]
    return ".".join(base + ([module] if module else []))


def imports_of(source: str, here: str, *, is_package: bool = False) -> set[str]:
    """Every module name ``source`` (the module ``here``) imports, at any depth of its code."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(node.module, node.level, here, is_package)
            out.add(base)
            out.update(f"{base}.{alias.name}" for alias in node.names if alias.name != "*")
        elif isinstance(node, ast.Call) and node.args and isinstance(node.args[0], ast.Constant) \
                and isinstance(node.args[0].value, str):
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else f.id if isinstance(f, ast.Name) else ""
            if name in ("import_module", "__import__"):
                target = node.args[0].value
                if target.startswith("."):
                    pkg = next((k.value.value for k in node.keywords if k.arg == "package"
                                and isinstance(k.value, ast.Constant)), None)
                    if pkg is None and len(node.args) > 1 and isinstance(node.args[1], ast.Constant):
                        pkg = node.args[1].value
                    level = len(target) - len(target.lstrip("."))
                    target = _resolve(target.lstrip(".") or None, level, pkg or here, True)
                out.add(target)
    return {m for m in out if m}


def _graph() -> dict[str, set[str]]:
    graph = {}
    for path in sorted((ROOT / "ltl_envs").rglob("*.py")):
        name = _module_name(path)
        graph[name] = imports_of(path.read_text(encoding="utf-8"), name, is_package=path.name == "__init__.py")
    return graph


def _forbidden(name: str) -> bool:
    return any(name == f or name.startswith(f + ".") for f in FORBIDDEN)


def test_walker_sees_lazy_and_dynamic_imports():
    """The walker itself can fail: it catches function-level, relative and import_module imports."""
    src = ("import os\n"
           "def f():\n    from planners.agents import PlannerAgent\n"
           "class C:\n    def g(self):\n        import importlib\n"
           "        return importlib.import_module('benchmarks.baselines')\n"
           "def h():\n    return __import__('planners')\n"
           "from .logic import parse\n")
    found = imports_of(src, "ltl_envs.envs.x")
    assert {"planners.agents", "benchmarks.baselines", "planners", "ltl_envs.envs.logic", "os"} <= found
    assert imports_of("from .. import errors", "ltl_envs.envs.x") >= {"ltl_envs", "ltl_envs.errors"}
    assert imports_of("import importlib\nimportlib.import_module('.translate', package='ltl_envs.logic')",
                      "ltl_envs.cli") >= {"ltl_envs.logic.translate"}


def test_ltl_envs_never_reaches_planners_or_benchmarks():
    graph = _graph()
    assert "ltl_envs.cli" in graph and len(graph) > 20  # the walk covers the package
    bad = []
    for start in graph:  # transitive closure over in-repo modules
        seen, stack = {start}, [start]
        while stack:
            m = stack.pop()
            for dep in graph.get(m, ()):
                if _forbidden(dep):
                    bad.append(f"{start} -> ... -> {m} imports {dep}")
                elif dep not in seen and dep in graph:
                    seen.add(dep)
                    stack.append(dep)
    assert not bad, "\n".join(sorted(set(bad)))
