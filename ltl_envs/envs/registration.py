"""Gymnasium ids ``ltl_envs/<Name>-v0``: the built-in scenarios, the generators, your own.

Plain data, as Gymnasium's own ``gymnasium/envs/__init__.py``: string entry points, so importing
``ltl_envs`` imports neither pymunk nor pygame and loads no scenario.

Ids
---
- ``ltl_envs/<Builtin>-v0`` for each built-in scenario file (``OfficeDeliver``, ...);
- ``ltl_envs/<Generator>-v0`` for each procedural generator, the CamelCase of its name
  (``grid`` -> ``Grid``, ``random_partition`` -> ``RandomPartition``), arguments in
  ``scenario_kwargs``;
- ``ltl_envs/Zones-v0`` (:data:`LAYOUT_ENVS`): a new layout of 8 coloured disk zones every reset
  (:func:`ltl_envs.scenarios.zones_scenario`, ``layouts="zones"``), with ``obs["lidar"]``;
- ``ltl_envs/Scenario-v0``: any scenario, ``scenario=`` a file path, a built-in or generator name,
  a :class:`~ltl_envs.scenarios.Scenario` or a factory;
- ``ltl_envs/<name>-v0`` for each :func:`register_scenario` call.

Time limits follow the scenario
-------------------------------
No id has a fixed ``max_episode_steps``: a wrapper (:func:`scenario_time_limit`, the ids'
``additional_wrappers``) puts a ``TimeLimit`` of the *loaded* scenario's ``max_episode_steps``
around the env, so ``make(id, scenario=path)`` and ``make("ltl_envs/Grid-v0",
scenario_kwargs={"n": 12})`` get their own scenario's limit. ``make(id, max_episode_steps=N)``
overrides it (the wrapper then adds nothing); ``env.spec.max_episode_steps`` is the limit in force.
To run without a limit pass a very large ``max_episode_steps`` (Gymnasium's ``-1`` cannot be
told apart from "no argument" here).

Outside the ``TimeLimit`` every id has :class:`~ltl_envs.envs.score.EpisodeTaskInfo` (the last
additional wrapper), so a truncated episode ends with ``info["episode_task"]`` and
``info["is_success"]`` as a terminated one does; ``env.spec`` records it, so ``make(env.spec)``
rebuilds the same stack.
"""

from __future__ import annotations

import os
import re
from typing import Any, Callable

import gymnasium
from gymnasium.envs.registration import WrapperSpec

__all__ = ["ENTRY_POINT", "BUILTIN_ENVS", "GENERATOR_ENVS", "LAYOUT_ENVS", "register_envs", "env_ids", "register_scenario",
           "scenario_time_limit"]

ENTRY_POINT = "ltl_envs.envs.ltl_env:LtlEnv"
TIME_LIMIT = WrapperSpec(name="ScenarioTimeLimit", entry_point="ltl_envs.envs.registration:scenario_time_limit",
                         kwargs={})
#: outside the TimeLimit, so truncated episodes end with info["episode_task"] too (:mod:`.score`)
EPISODE_TASK = WrapperSpec(name="EpisodeTaskInfo", entry_point="ltl_envs.envs.score:EpisodeTaskInfo", kwargs={})

#: built-in scenario name -> default LtlEnv kwargs
BUILTIN_ENVS: dict[str, dict] = {
    "OfficeDeliver": {"scenario": "OfficeDeliver"},
    # the one co-safe built-in (issue 18): the main job's ``success`` column means something for it
    "OfficeFetch": {"scenario": "OfficeFetch"},
    "OfficeDeliverTwo": {"scenario": "OfficeDeliverTwo"},
    "OfficeDeliverAssigned": {"scenario": "OfficeDeliverAssigned"},
    "OfficePatrol": {"scenario": "OfficePatrol"},
    "OfficeInfeasible": {"scenario": "OfficeInfeasible"},
    "Surveillance": {"scenario": "Surveillance"},
    "PickDrop": {"scenario": "PickDrop"},
    # partially-known workspaces (issue 11): the env senses, info["sensed"] carries what is new
    "SurveillanceUnknown": {"scenario": "SurveillanceUnknown"},
    "OfficeBlockedDoor": {"scenario": "OfficeBlockedDoor"},
}

#: id name -> (generator name, default scenario_kwargs); make(..., scenario_kwargs={...}) for others
GENERATOR_ENVS: dict[str, tuple[str, dict]] = {
    "Grid": ("grid", {"n": 4, "seed": 0}),
    "RandomPartition": ("random_partition", {"n_regions": 10, "seed": 0}),
}

#: id name -> LtlEnv kwargs of the envs whose layout is drawn anew at every reset (issue 19)
LAYOUT_ENVS: dict[str, dict] = {
    "Zones": {"scenario": "zones", "layouts": "zones", "lidar": True},
}

_NAME_RE = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")


def scenario_time_limit(env: gymnasium.Env) -> gymnasium.Env:
    """``TimeLimit(env, scenario.max_episode_steps)``, unless ``env`` already has a TimeLimit
    (the caller passed ``max_episode_steps``), which then stands."""
    inner = env
    while isinstance(inner, gymnasium.Wrapper):
        if isinstance(inner, gymnasium.wrappers.TimeLimit):
            return env
        inner = inner.env
    return gymnasium.wrappers.TimeLimit(env, int(env.unwrapped.scenario.max_episode_steps))


def _register(name: str, kwargs: dict, max_episode_steps: int | None = None) -> None:
    gymnasium.register(id=f"ltl_envs/{name}-v0", entry_point=ENTRY_POINT, kwargs=kwargs,
                       max_episode_steps=max_episode_steps,
                       additional_wrappers=(EPISODE_TASK,) if max_episode_steps else (TIME_LIMIT, EPISODE_TASK))


def env_ids() -> tuple[str, ...]:
    """The Gymnasium ids this module registers at import (not those of :func:`register_scenario`)."""
    names = list(BUILTIN_ENVS) + list(GENERATOR_ENVS) + list(LAYOUT_ENVS) + ["Scenario"]
    return tuple(f"ltl_envs/{name}-v0" for name in names)


def register_envs() -> None:
    """Register every built-in env (idempotent: ids already registered are left alone)."""
    registry = gymnasium.envs.registration.registry
    table = {name: dict(kw) for name, kw in BUILTIN_ENVS.items()}
    table.update({name: {"scenario": gen, "scenario_kwargs": dict(kw)} for name, (gen, kw) in GENERATOR_ENVS.items()})
    table.update({name: dict(kw) for name, kw in LAYOUT_ENVS.items()})
    table["Scenario"] = {}
    for name, kwargs in table.items():
        if f"ltl_envs/{name}-v0" not in registry:
            _register(name, kwargs)


def register_scenario(name: str, source: "str | os.PathLike | Any | Callable[..., Any]", **defaults: Any) -> str:
    """Register ``ltl_envs/<name>-v0`` for a scenario of your own; returns the id.

    ``source`` is a ``.toml``/``.json`` path (loaded now, so a bad file fails here), a
    :class:`~ltl_envs.scenarios.Scenario`, or a factory: a callable returning a Scenario, called with
    ``scenario_kwargs`` on every ``make``. ``defaults`` are default :class:`LtlEnv` arguments
    (``task=``, ``dynamics=``, ``scenario_kwargs=``, ...); ``max_episode_steps=`` fixes the time
    limit instead of taking the scenario's.

    Raises
    ------
    ScenarioError
        ``name`` is not a valid name, or ``ltl_envs/<name>-v0`` is already registered.
    ParameterError
        ``source`` is none of the above.

    Examples
    --------
    >>> import gymnasium, ltl_envs
    >>> from ltl_envs.scenarios import grid_scenario
    >>> ltl_envs.register_scenario("DocGrid", grid_scenario, scenario_kwargs={"n": 3})
    'ltl_envs/DocGrid-v0'
    >>> gymnasium.make("ltl_envs/DocGrid-v0").unwrapped.scenario.name
    'Grid3x3'
    >>> ltl_envs.register_scenario("DocGrid", grid_scenario)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ltl_envs.errors.ScenarioError: ltl_envs/DocGrid-v0 is already registered (...); ...
    >>> del gymnasium.registry["ltl_envs/DocGrid-v0"]
    """
    from ltl_envs.errors import ParameterError, ScenarioError
    from ltl_envs.scenarios import Scenario, load_scenario

    if not isinstance(name, str) or not _NAME_RE.match(name):
        raise ScenarioError(f"{name!r} is not a valid scenario id name: use letters, digits and _, starting "
                            f"with a letter (it becomes ltl_envs/<name>-v0)")
    env_id = f"ltl_envs/{name}-v0"
    if env_id in gymnasium.envs.registration.registry:
        old = gymnasium.spec(env_id).kwargs.get("scenario")
        raise ScenarioError(f"{env_id} is already registered (scenario {old!r}); choose another name, or "
                            f"remove it first with `del gymnasium.registry[{env_id!r}]`")
    if isinstance(source, (str, os.PathLike)):
        if not str(source).lower().endswith((".toml", ".json")):
            raise ParameterError(f"source {str(source)!r} is not a .toml or .json path; built-ins already "
                                 f"have ids, and a generator is registered by passing the function")
        load_scenario(source)  # a bad file fails now, with its ScenarioError
        source = os.path.abspath(os.fspath(source))
    elif not isinstance(source, Scenario) and not callable(source):
        raise ParameterError(f"source must be a .toml/.json path, a Scenario or a factory (a callable "
                             f"returning a Scenario), got {type(source).__name__}")
    steps = defaults.pop("max_episode_steps", None)
    _register(name, {"scenario": source, **defaults}, steps)
    return env_id


register_envs()
