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
No id has a fixed ``max_episode_steps``: the env itself truncates at the *loaded* scenario's
``max_episode_steps`` (``LtlEnv(max_episode_steps=...)``), so ``make(id, scenario=path)`` and
``make("ltl_envs/Grid-v0", scenario_kwargs={"n": 12})`` get their own scenario's limit, and the
truncating step carries ``info["episode_task"]`` and ``info["is_success"]`` as a terminating one
does. ``make(id, max_episode_steps=N)`` overrides it; ``env.spec.max_episode_steps`` is the limit
in force. To run without a limit pass a very large ``max_episode_steps`` (Gymnasium's ``-1``
cannot be told apart from "no argument" here).

The limit is part of the env, not an ``additional_wrappers`` entry, because Gymnasium refuses
``make_vec(..., vectorization_mode="vector_entry_point")`` for a spec with additional wrappers:
every id's ``vector_entry_point`` is :class:`~ltl_envs.envs.vector.LtlVectorEnv`, which truncates
the same way. Gymnasium's ``make`` keeps ``max_episode_steps`` for its own ``TimeLimit``, which it
puts outside every wrapper and never passes to the entry point; :func:`make_env`, the entry point,
therefore reads the limit ``make`` resolved (the caller's, else the spec's) from ``make``'s frame,
so the env truncates on the same step as that ``TimeLimit`` and reports the task score there.
"""

from __future__ import annotations

import os
import re
import sys
from typing import Any, Callable

import gymnasium

from ltl_envs.envs.rendering import ENV_METADATA

__all__ = ["ENTRY_POINT", "VECTOR_ENTRY_POINT", "BUILTIN_ENVS", "GENERATOR_ENVS", "LAYOUT_ENVS", "register_envs",
           "env_ids", "register_scenario", "make_env"]

#: every id's entry point: :class:`~ltl_envs.envs.ltl_env.LtlEnv` with the time limit ``make`` resolved
ENTRY_POINT = "ltl_envs.envs.registration:make_env"
#: every id's ``vector_entry_point`` (``gymnasium.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")``)
VECTOR_ENTRY_POINT = "ltl_envs.envs.vector.vector_env:LtlVectorEnv"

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


def make_env(**kwargs: Any) -> gymnasium.Env:
    """The ids' entry point: ``LtlEnv(**kwargs)`` truncating at the limit ``gymnasium.make`` resolved
    (the caller's ``max_episode_steps``, else the spec's), else at the scenario's (module docstring).

    A ``max_episode_steps`` in ``kwargs`` (``make_vec``'s vector path passes it so) wins."""
    from ltl_envs.envs.ltl_env import LtlEnv

    if kwargs.get("max_episode_steps") is None:
        kwargs["max_episode_steps"] = _make_limit(sys._getframe(1)) or "scenario"
    return LtlEnv(**kwargs)


make_env.metadata = ENV_METADATA  # gymnasium.make reads the creator's render modes


def _make_limit(frame) -> int | None:
    """The time limit ``gymnasium.make`` applies, read from its frame (None when not called by it, or no limit)."""
    from gymnasium.envs.registration import make

    if frame is None or frame.f_code is not make.__code__:
        return None
    given = frame.f_locals.get("max_episode_steps")
    if given is not None and given != -1:
        return int(given)
    spec = frame.f_locals.get("env_spec")
    steps = getattr(spec, "max_episode_steps", None)
    return None if steps is None else int(steps)


def _register(name: str, kwargs: dict, max_episode_steps: int | None = None) -> None:
    gymnasium.register(id=f"ltl_envs/{name}-v0", entry_point=ENTRY_POINT, vector_entry_point=VECTOR_ENTRY_POINT,
                       kwargs=kwargs, max_episode_steps=max_episode_steps)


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
