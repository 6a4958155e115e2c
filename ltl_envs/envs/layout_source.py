"""Per-episode layouts: a scenario generator an env calls at every reset (issue 19).

``LtlEnv(layouts=NAME_OR_CALLABLE)`` draws the episode's layout — a new
:class:`~ltl_envs.scenarios.Scenario` with the same propositions — from the episode's generator
(``env.np_random`` right after ``super().reset(seed=...)``, *before* the task is drawn), so the same
seed gives the same layout and task. :class:`LayoutSource` is the hook:

- ``layouts`` is a name of :data:`LAYOUTS` (``"zones"``: :func:`ltl_envs.scenarios.zones_layout`),
  called as ``fn(rng, **scenario_kwargs)``, or a callable ``layouts(rng) -> Scenario``;
- :meth:`LayoutSource.draw` checks that the layout keeps what the env's spaces were built from —
  the propositions, the workspace bounds, the number of robots, the action model and internal
  propositions — (else :class:`~ltl_envs.errors.ParameterError` naming the difference) and gives it
  the env's ``dynamics`` override and task.

The env then rebuilds what depends on the workspace: the region letter masks, the region
membership and the lidar (``LtlEnv._use_layout``); the spaces, the task cache and the automata stay.
The constructor's scenario (from ``scenario=``/``scenario_kwargs``) is the layout before the first
reset. Layouts and ``sensing`` are not combined (a ParameterError).
"""

from __future__ import annotations

import dataclasses
import importlib
from typing import Any, Callable, Mapping

import numpy as np

from ltl_envs.errors import ParameterError, UnknownNameError, did_you_mean

__all__ = ["LayoutSource", "LAYOUTS"]

#: layout generators by name: ``fn(rng, **scenario_kwargs) -> Scenario``
LAYOUTS = {"zones": "ltl_envs.scenarios.zones:zones_layout"}


class LayoutSource:
    """The layouts of an env's episodes (module docstring).

    Parameters
    ----------
    layouts : str or callable
        A name of :data:`LAYOUTS` or ``layouts(rng) -> Scenario``.
    scenario_kwargs : dict or None
        Keywords of a named generator (the env's ``scenario_kwargs``).
    first : Scenario
        The env's constructor scenario: what every layout must agree with.
    dynamics : str or None
        The env's ``dynamics`` override, given to every layout's robots.
    """

    def __init__(self, layouts: str | Callable[[np.random.Generator], Any], scenario_kwargs: Mapping[str, Any] | None,
                 first: Any, dynamics: str | None = None) -> None:
        if isinstance(layouts, str):
            if layouts not in LAYOUTS:
                raise UnknownNameError(f"layouts={layouts!r} is not a layout generator{did_you_mean(layouts, LAYOUTS)} "
                                       f"(known: {', '.join(LAYOUTS)}; or pass a callable layouts(rng) -> Scenario)")
            module, func = LAYOUTS[layouts].split(":")
            fn = getattr(importlib.import_module(module), func)
            kwargs = dict(scenario_kwargs or {})
            self._draw = lambda rng: fn(rng, **kwargs)
            self.name = layouts
        elif callable(layouts):
            self._draw = layouts
            self.name = getattr(layouts, "__name__", repr(layouts))
        else:
            raise ParameterError(f"layouts must be a layout generator name ({', '.join(LAYOUTS)}), a callable "
                                 f"layouts(rng) -> Scenario or None, got {type(layouts).__name__} {layouts!r:.60}")
        self.first = first
        self.dynamics = dynamics

    def _signature(self, sc: Any) -> dict[str, Any]:
        return {"propositions": sc.propositions, "bounds": sc.workspace.bounds, "robots": len(sc.robots),
                "actions": tuple(a.name for a in sc.actions), "internal_props": tuple(sc.internal_props)}

    def draw(self, rng: np.random.Generator, task: Any) -> Any:
        """The next layout from ``rng``, checked against the first, with the env's dynamics and ``task``
        (a TaskSpec)."""
        from ltl_envs.scenarios.schema import Scenario

        sc = self._draw(rng)
        if not isinstance(sc, Scenario):
            raise ParameterError(f"layouts {self.name!r} returned {type(sc).__name__}, not a Scenario")
        want, got = self._signature(self.first), self._signature(sc)
        for key in want:
            if want[key] != got[key]:
                raise ParameterError(f"layouts {self.name!r} changed the {key} of the scenario ({want[key]!r:.80} -> "
                                     f"{got[key]!r:.80}); a layout may move regions and starts, not change the spaces")
        robots = sc.robots
        if self.dynamics is not None:
            robots = tuple(dataclasses.replace(r, dynamics=self.dynamics) for r in robots)
        return dataclasses.replace(sc, robots=robots, task=task)
