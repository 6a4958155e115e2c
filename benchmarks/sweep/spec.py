"""The sweep SPEC (TOML): parse, validate, expand into jobs with stable keys.

A SPEC names the envs (Gymnasium ids or PettingZoo modules of :mod:`ltl_envs.multiagent`, with
kwargs), the agents (``planner``, ``random``, ``ppo``, ``ppo_team``, with kwargs), the seeds and the episodes per
job. Each entry's ``grid`` is a table of lists expanded as a cross product into its kwargs; the
jobs are the cross product envs × agents × seeds (in that order). Example::

    name = "thesis_cases"
    seeds = [0, 1, 2]                  # or { start = 0, count = 10 }
    episodes = 3                       # per job
    metrics = ["return", "is_success"]   # optional subset to keep
    [[envs]]
    id = "ltl_envs/OfficeDeliver-v0"
    kwargs = { max_episode_steps = 300 }
    [[envs]]
    name = "four_robots_v0"
    [[agents]]
    name = "planner"
    kwargs = { method = "full" }
    grid = { alpha = [1.0, 10.0, 100.0] }

A job's parameters are ``{"env": {"id" | "name": ..., "kwargs": {...}}, "agent": {"name": ...,
"kwargs": {...}}, "seed": int, "episodes": int}`` (plus ``"metrics"`` when the SPEC narrows them),
and its key is the sha256 of their canonical JSON (sorted keys, no spaces) followed by a newline
and :func:`benchmarks.sweep.version.code_version`. Every error is a :class:`SpecError` naming the
file and the key (``envs[1].kwargs.alpha``), raised before any job runs.
"""

from __future__ import annotations

import hashlib
import inspect
import itertools
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium

import ltl_envs  # noqa: F401  (registers the ids)
from benchmarks.learning import METHODS
from benchmarks.sweep.jobs import METRICS, PPO_KWARGS, PPO_TEAM_KWARGS, make_agent, make_env
from benchmarks.sweep.version import code_version
from ltl_envs.envs.ltl_env import LtlEnv
from ltl_envs.envs.registration import ENTRY_POINT
from ltl_envs.errors import LtlEnvsError, ResourceLimitError, ScenarioError, did_you_mean
from ltl_envs.multiagent import NAMES
from planners.agents import PlannerAgent, TeamPlannerAgent

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib

__all__ = ["SpecError", "Spec", "Job", "AGENTS", "MAX_JOBS", "load_spec", "parse_spec", "expand", "job_key",
           "canonical_json", "validate_spec", "count_jobs"]

#: agent names a SPEC may use
AGENTS = ("planner", "random", "ppo", "ppo_team")
_TOP = ("name", "seeds", "episodes", "metrics", "envs", "agents")
_ENV_KEYS = ("id", "name", "kwargs", "grid")
_AGENT_KEYS = ("name", "kwargs", "grid")
#: gymnasium.make's own keywords accepted in an env entry's kwargs
_MAKE_KWARGS = ("max_episode_steps", "disable_env_checker")
#: budget on the number of jobs one SPEC may expand to
MAX_JOBS = 100_000


class SpecError(ScenarioError):
    """An invalid sweep SPEC; ``path`` is the file, ``field`` the key (``agents[0].grid.alpha``)."""


@dataclass(frozen=True)
class Job:
    """One job: its stable ``key`` and its JSON-able ``params``."""

    key: str
    params: dict

    @property
    def params_json(self) -> str:
        return canonical_json(self.params)


@dataclass
class Spec:
    """A parsed SPEC (before expansion): entries keep their ``kwargs`` and ``grid`` apart."""

    name: str
    seeds: list[int]
    episodes: int
    metrics: list[str] | None
    envs: list[dict]
    agents: list[dict]
    path: str | None = None


# ---- canonical form and keys ----------------------------------------------------------------------
def canonical_json(obj: Any) -> str:
    """JSON with sorted keys and no spaces; NaN/inf refused (a key must be reproducible).

    >>> canonical_json({"b": [1, 2.5], "a": {"y": True, "x": None}})
    '{"a":{"x":null,"y":true},"b":[1,2.5]}'
    """
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False, ensure_ascii=False)


def job_key(params: dict, version: str) -> str:
    """sha256 (hex) of the canonical JSON of ``params``, a newline, and the code ``version``."""
    return hashlib.sha256((canonical_json(params) + "\n" + version).encode()).hexdigest()


# ---- parsing ---------------------------------------------------------------------------------------
def load_spec(path: str | Path) -> Spec:
    """Read and parse a SPEC file (:func:`parse_spec`); syntax errors name the line."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SpecError("no such file", path=str(p)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(f"cannot be read ({getattr(exc, 'strerror', None) or exc})", path=str(p)) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"not valid TOML: {exc}", path=str(p)) from None
    return parse_spec(data, path=str(p))


def _json_value(value: Any, path: str | None, field: str) -> Any:
    """The value as plain JSON data (TOML dates and non-finite floats are refused)."""
    if isinstance(value, bool) or value is None or isinstance(value, (int, str)):
        return value
    if isinstance(value, float):
        if not math.isfinite(value):
            raise SpecError(f"non-finite number {value!r} (a job key needs plain JSON numbers)", path, field)
        return value
    if isinstance(value, list):
        return [_json_value(v, path, f"{field}[{k}]") for k, v in enumerate(value)]
    if isinstance(value, dict):
        return {str(k): _json_value(v, path, f"{field}.{k}") for k, v in value.items()}
    raise SpecError(f"a {type(value).__name__} value ({value!r}) cannot be a job parameter; "
                    f"use a string or a number", path, field)


def _table(value: Any, path: str | None, field: str) -> dict:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise SpecError(f"must be a table, got {type(value).__name__} {value!r}", path, field)
    return _json_value(value, path, field)


def _unknown(entry: dict, allowed: tuple[str, ...], path: str | None, where: str) -> None:
    for k in entry:
        if k not in allowed:
            raise SpecError(f"unknown key {k!r}{did_you_mean(k, allowed)} (allowed: {', '.join(allowed)})",
                            path, f"{where}.{k}" if where else k)


def _int(value: Any, path: str | None, field: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise SpecError(f"must be an integer, got {value!r}", path, field)
    if value < minimum:
        raise SpecError(f"must be >= {minimum}, got {value}", path, field)
    return value


def _seeds(value: Any, path: str | None) -> list[int]:
    if isinstance(value, dict):
        _unknown(value, ("start", "count"), path, "seeds")
        start = _int(value.get("start", 0), path, "seeds.start", 0)
        if "count" not in value:
            raise SpecError("missing key 'count'", path, "seeds")
        count = _int(value["count"], path, "seeds.count", 1)
        _over_limit(count, path, "seeds.count", "seeds")
        return list(range(start, start + count))
    if not isinstance(value, list) or not value:
        raise SpecError(f"must be a non-empty list of integers or {{ start = S, count = N }}, got {value!r}",
                        path, "seeds")
    _over_limit(len(value), path, "seeds", "listed seeds")
    seeds = [_int(s, path, f"seeds[{k}]", 0) for k, s in enumerate(value)]
    seen: set[int] = set()
    for s in seeds:  # one pass (a set), not a count per seed
        if s in seen:
            raise SpecError(f"seed {s} is listed twice", path, "seeds")
        seen.add(s)
    return seeds


def _over_limit(n: int, path: str | None, field: str, what: str) -> None:
    """Refuse ``n`` jobs (or a factor of them) over :data:`MAX_JOBS`, before anything is built."""
    if n > MAX_JOBS:
        raise ResourceLimitError(f"{path or 'SPEC'}: {field}: {n:,} {what} make more than the limit of "
                                 f"{MAX_JOBS:,} jobs (benchmarks.sweep.spec.MAX_JOBS); split the SPEC",
                                 limit="MAX_JOBS", value=MAX_JOBS, reached=n)


def count_jobs(spec: "Spec") -> int:
    """The number of jobs ``spec`` expands to, counted from the grid lengths (nothing is built).

    >>> count_jobs(Spec("t", [0, 1], 1, None, [{"id": "x", "kwargs": {}, "grid": {"a": [1] * 1000, "b": [1] * 1000}}],
    ...                 [{"name": "random", "kwargs": {}, "grid": {}}]))
    2000000
    """
    def combos(entries: list[dict]) -> int:
        return sum(math.prod(len(v) for v in e["grid"].values()) for e in entries)
    return combos(spec.envs) * combos(spec.agents) * len(spec.seeds)


def _grid(value: Any, kwargs: dict, path: str | None, where: str) -> dict:
    grid = _table(value, path, f"{where}.grid")
    for k, v in grid.items():
        if not isinstance(v, list) or not v:
            raise SpecError(f"a grid entry must be a non-empty list of values, got {v!r}", path, f"{where}.grid.{k}")
        if k in kwargs:
            raise SpecError(f"{k!r} is both in kwargs and in grid; keep one", path, f"{where}.grid.{k}")
    return grid


def parse_spec(data: dict, path: str | None = None) -> Spec:
    """The :class:`Spec` of a SPEC's TOML data; every structural error is a :class:`SpecError`.

    >>> s = parse_spec({"name": "t", "seeds": {"start": 3, "count": 2}, "episodes": 1,
    ...                 "envs": [{"id": "ltl_envs/Grid-v0"}], "agents": [{"name": "random"}]})
    >>> s.seeds, s.envs[0]["kwargs"], s.agents[0]["name"]
    ([3, 4], {}, 'random')
    >>> parse_spec({"name": "t", "seeds": [0], "envs": [{"id": "x"}], "agents": [{"name": "plan"}]})
    Traceback (most recent call last):
    ...
    benchmarks.sweep.spec.SpecError: agents[0].name: unknown agent 'plan'; did you mean 'planner'? (one of planner, random, ppo, ppo_team)
    """
    if not isinstance(data, dict):
        raise SpecError("a SPEC is a TOML table", path)
    _unknown(data, _TOP, path, "")
    for k in ("name", "seeds", "envs", "agents"):
        if k not in data:
            raise SpecError(f"missing required key {k!r}", path, k)
    name = data["name"]
    if not isinstance(name, str) or not name.strip():
        raise SpecError(f"must be a non-empty string, got {name!r}", path, "name")
    seeds = _seeds(data["seeds"], path)
    episodes = _int(data.get("episodes", 1), path, "episodes", 1)
    metrics = data.get("metrics")
    if metrics is not None:
        if not isinstance(metrics, list) or not metrics or not all(isinstance(m, str) for m in metrics):
            raise SpecError(f"must be a non-empty list of metric names, got {metrics!r}", path, "metrics")
        for k, m in enumerate(metrics):
            if m not in METRICS:
                raise SpecError(f"unknown metric {m!r}{did_you_mean(m, METRICS)} (one of {', '.join(METRICS)})",
                                path, f"metrics[{k}]")
        metrics = list(dict.fromkeys(metrics))
    envs, agents = [], []
    for key, out, allowed in (("envs", envs, _ENV_KEYS), ("agents", agents, _AGENT_KEYS)):
        items = data[key]
        if not isinstance(items, list) or not items or not all(isinstance(e, dict) for e in items):
            raise SpecError(f"must be a non-empty array of tables ([[{key}]]), got {items!r}", path, key)
        for k, entry in enumerate(items):
            where = f"{key}[{k}]"
            _unknown(entry, allowed, path, where)
            kwargs = _table(entry.get("kwargs"), path, f"{where}.kwargs")
            grid = _grid(entry.get("grid"), kwargs, path, where)
            if key == "envs":
                has = [f for f in ("id", "name") if f in entry]
                if len(has) != 1:
                    raise SpecError("give exactly one of 'id' (a Gymnasium id) or 'name' (a module of "
                                    "ltl_envs.multiagent)", path, where)
                value = entry[has[0]]
                if not isinstance(value, str) or not value:
                    raise SpecError(f"must be a non-empty string, got {value!r}", path, f"{where}.{has[0]}")
                out.append({has[0]: value, "kwargs": kwargs, "grid": grid})
            else:
                if "name" not in entry:
                    raise SpecError("missing required key 'name'", path, where)
                if entry["name"] not in AGENTS:
                    raise SpecError(f"unknown agent {entry['name']!r}{did_you_mean(entry['name'], AGENTS)} "
                                    f"(one of {', '.join(AGENTS)})", path, f"{where}.name")
                out.append({"name": entry["name"], "kwargs": kwargs, "grid": grid})
    spec = Spec(name.strip(), seeds, episodes, metrics, envs, agents, path)
    n = count_jobs(spec)
    if n > MAX_JOBS:  # before validate_spec or expand builds a single combination
        raise ResourceLimitError(f"{path or 'SPEC'}: expands to {n:,} jobs (envs × agents × seeds, grids "
                                 f"expanded), over the limit of {MAX_JOBS:,} (benchmarks.sweep.spec.MAX_JOBS); "
                                 f"split it", limit="MAX_JOBS", value=MAX_JOBS, reached=n)
    return spec


# ---- expansion -------------------------------------------------------------------------------------
def _combos(entry: dict) -> list[dict]:
    grid = entry["grid"]
    keys = list(grid)
    return [{**entry["kwargs"], **dict(zip(keys, values))} for values in itertools.product(*(grid[k] for k in keys))]


def expand(spec: Spec, version: str | None = None) -> list[Job]:
    """The jobs of ``spec`` (envs × agents × seeds, grids expanded), each with its stable key.

    Two entries that expand to the same job are a :class:`SpecError` (one job, one row).
    """
    version = code_version() if version is None else version
    env_configs = []
    for k, e in enumerate(spec.envs):
        field = "id" if "id" in e else "name"
        env_configs += [(k, {field: e[field], "kwargs": kw}) for kw in _combos(e)]
    agent_configs = [(k, {"name": a["name"], "kwargs": kw}) for k, a in enumerate(spec.agents) for kw in _combos(a)]
    n = len(env_configs) * len(agent_configs) * len(spec.seeds)
    if n > MAX_JOBS:
        raise ResourceLimitError(f"{spec.path or 'SPEC'}: expands to {n:,} jobs, over the limit of {MAX_JOBS:,} "
                                 f"(benchmarks.sweep.spec.MAX_JOBS); split it", limit="MAX_JOBS", value=MAX_JOBS,
                                 reached=n)
    jobs, seen = [], {}
    for (ek, env), (ak, agent), seed in itertools.product(env_configs, agent_configs, spec.seeds):
        params = {"env": env, "agent": agent, "seed": seed, "episodes": spec.episodes}
        if spec.metrics is not None:
            params["metrics"] = spec.metrics
        key = job_key(params, version)
        if key in seen:
            raise SpecError(f"envs[{ek}] × agents[{ak}] × seed {seed} is the same job as "
                            f"envs[{seen[key][0]}] × agents[{seen[key][1]}]; remove the duplicate entry",
                            spec.path, f"envs[{ek}]" if seen[key][0] != ek else f"agents[{ak}]")
        seen[key] = (ek, ak)
        jobs.append(Job(key, params))
    return jobs


# ---- validation against the real envs and agents ---------------------------------------------------
def _accepted(fn) -> tuple[list[str], bool]:
    """Keyword names of ``fn`` (minus ``self``/``env``/``scenario``) and whether it takes ``**kw``."""
    sig = inspect.signature(fn)
    names = [p.name for p in sig.parameters.values()
             if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY) and p.name not in ("self", "env", "scenario")]
    return names, any(p.kind is p.VAR_KEYWORD for p in sig.parameters.values())


def _check_names(kwargs: dict, allowed: list[str], path, where: str, what: str) -> None:
    for k in kwargs:
        if k not in allowed:
            raise SpecError(f"{what} takes no keyword {k!r}{did_you_mean(k, allowed)} "
                            f"(accepted: {', '.join(allowed) or 'none'})", path, f"{where}.{k}")


def validate_spec(spec: Spec) -> None:
    """Check every env and agent configuration against the real thing, before any job runs.

    Unknown Gymnasium ids and multi-robot names are errors with a suggestion; env kwargs are
    checked by name against the env's constructor and then by building each distinct env
    configuration once (so a bad value fails here, not in a worker); agent kwargs by name against
    :class:`planners.agents.PlannerAgent` / :class:`~planners.agents.TeamPlannerAgent` (or the
    ``ppo`` keywords :data:`PPO_KWARGS`) and by constructing the agent on that env.
    """
    path = spec.path
    kinds = set()
    for k, e in enumerate(spec.envs):
        where = f"envs[{k}]"
        if "id" in e:
            ids = [i for i in gymnasium.registry if isinstance(i, str)]
            if e["id"] not in gymnasium.registry:
                ltl = sorted(i for i in ids if i.startswith("ltl_envs/"))
                raise SpecError(f"unknown Gymnasium id {e['id']!r}{did_you_mean(e['id'], ids)} "
                                f"(ltl_envs ids: {', '.join(ltl)})", path, f"{where}.id")
            ep = gymnasium.spec(e["id"]).entry_point
            if ep != ENTRY_POINT:
                raise SpecError(f"{e['id']!r} is not an ltl_envs env (entry point {ep!r}): its episodes "
                                f"carry no task score; use an ltl_envs/ id or ltl_envs.envs.register_scenario",
                                path, f"{where}.id")
            names, _ = _accepted(LtlEnv.__init__)
            names = ["scenario"] + names + list(_MAKE_KWARGS)
            for kw in _combos(e):
                _check_names(kw, names, path, f"{where}.kwargs", e["id"])
            kinds.add("single")
        else:
            if e["name"] not in NAMES:
                raise SpecError(f"unknown multi-robot env {e['name']!r}{did_you_mean(e['name'], NAMES)} "
                                f"(modules of ltl_envs.multiagent: {', '.join(NAMES)})", path, f"{where}.name")
            kinds.add("team")
    for k, a in enumerate(spec.agents):
        where = f"agents[{k}]"
        if a["name"] == "random":
            for kw in _combos(a):
                _check_names(kw, [], path, f"{where}.kwargs", "the random agent (seeded from the job's seed)")
        elif a["name"] == "ppo":
            for kw in _combos(a):
                _check_names(kw, list(PPO_KWARGS), path, f"{where}.kwargs", "the ppo agent")
                method = kw.get("method", PPO_KWARGS["method"])
                if method not in METHODS:
                    raise SpecError(f"unknown ppo method {method!r}{did_you_mean(str(method), METHODS)} "
                                    f"(one of {', '.join(METHODS)})", path, f"{where}.kwargs.method")
                for name, low, high in (("gamma", 0.0, 1.0), ("shaping_scale", 0.0, math.inf)):
                    v = kw.get(name, PPO_KWARGS[name])
                    if isinstance(v, bool) or not isinstance(v, (int, float)) or not (low < v <= high) \
                            or not math.isfinite(v):
                        raise SpecError(f"ppo {name} must be a finite number in ({low:g}, {high:g}], got {v!r}",
                                        path, f"{where}.kwargs.{name}")
                if method == "product_value" and not kw.get("gamma", PPO_KWARGS["gamma"]) < 1:
                    raise SpecError("ppo method product_value discounts its potential by gamma, which must be < 1",
                                    path, f"{where}.kwargs.gamma")
            if "team" in kinds:
                raise SpecError("the ppo agent runs single-robot Gymnasium ids only (benchmarks.learning); "
                                "the SPEC also has multi-robot envs", path, f"{where}.name")
            for ek, e in enumerate(spec.envs):
                for kw in _combos(e):
                    _check_names(kw, ["max_episode_steps"], path, f"envs[{ek}].kwargs",
                                 f"{e['id']} with the ppo agent (benchmarks.learning.make_env)")
        elif a["name"] == "ppo_team":
            from benchmarks.team_learning import TEAM_METHODS

            for kw in _combos(a):
                _check_names(kw, list(PPO_TEAM_KWARGS), path, f"{where}.kwargs", "the ppo_team agent")
                method = kw.get("method", PPO_TEAM_KWARGS["method"])
                if method not in TEAM_METHODS:
                    raise SpecError(f"unknown ppo_team method {method!r}{did_you_mean(str(method), TEAM_METHODS)} "
                                    f"(one of {', '.join(TEAM_METHODS)})", path, f"{where}.kwargs.method")
                for name, low, high in (("gamma", 0.0, 1.0), ("shaping_scale", 0.0, math.inf)):
                    v = kw.get(name, PPO_TEAM_KWARGS[name])
                    if isinstance(v, bool) or not isinstance(v, (int, float)) or not (low < v <= high) \
                            or not math.isfinite(v):
                        raise SpecError(f"ppo_team {name} must be a finite number in ({low:g}, {high:g}], got {v!r}",
                                        path, f"{where}.kwargs.{name}")
                for name in ("budget", "n_steps", "batch_size", "num_vec_envs"):
                    v = kw.get(name, PPO_TEAM_KWARGS[name])
                    if isinstance(v, bool) or not isinstance(v, int) or v < (2 if name in ("n_steps", "batch_size") else 1):
                        raise SpecError(f"ppo_team {name} must be an integer >= "
                                        f"{2 if name in ('n_steps', 'batch_size') else 1}, got {v!r}",
                                        path, f"{where}.kwargs.{name}")
            if "single" in kinds:
                raise SpecError("the ppo_team agent runs multi-robot envs only (benchmarks.team_learning); "
                                "the SPEC also has single-robot ids", path, f"{where}.name")
        else:
            for kind, cls in (("single", PlannerAgent), ("team", TeamPlannerAgent)):
                if kind in kinds:
                    names, _ = _accepted(cls.__init__)
                    for kw in _combos(a):
                        _check_names(kw, names, path, f"{where}.kwargs", f"planner ({cls.__name__})")
    # build each distinct env configuration once, and every agent configuration on it
    for k, e in enumerate(spec.envs):
        field = "id" if "id" in e else "name"
        for kw in _combos(e):
            env_params = {field: e[field], "kwargs": kw}
            try:
                env, kind = make_env(env_params)
            except LtlEnvsError as exc:
                raise SpecError(f"{e[field]} with kwargs {canonical_json(kw)}: {exc}", path, f"envs[{k}]") from None
            except (TypeError, ValueError) as exc:
                raise SpecError(f"{e[field]} with kwargs {canonical_json(kw)}: {type(exc).__name__}: {exc}",
                                path, f"envs[{k}].kwargs") from None
            try:
                for ak, a in enumerate(spec.agents):
                    if a["name"] in ("ppo", "ppo_team"):
                        continue  # its kwargs are checked by name; training is the job
                    for akw in _combos(a):
                        try:
                            make_agent({"name": a["name"], "kwargs": akw}, env, kind, seed=0)
                        except LtlEnvsError as exc:
                            raise SpecError(f"{a['name']} with kwargs {canonical_json(akw)} on {e[field]}: {exc}",
                                            path, f"agents[{ak}].kwargs") from None
                        except (TypeError, ValueError) as exc:
                            raise SpecError(f"{a['name']} with kwargs {canonical_json(akw)} on {e[field]}: "
                                            f"{type(exc).__name__}: {exc}", path, f"agents[{ak}].kwargs") from None
            finally:
                env.close()
