"""Scenarios: workspace + robots + task + action model, as files or generated.

Index
-----
load_scenario(name_or_path) -> Scenario   a built-in name or a .toml / .json file (:mod:`.loader`)
scenario_from_dict(data, path=None)       validate an already parsed file structure (:mod:`.loader`)
builtin_names() -> tuple[str, ...]        OfficeDeliver, OfficeDeliverTwo, ..., PickDrop, Surveillance (:mod:`.reading`)
check_task(task, known)                   parse a TaskSpec's parts, check their propositions (:mod:`.schema`)
Scenario, TaskSpec, ActionSpec            the data types (:mod:`.schema`, which documents the file format)
grid_scenario(n, seed=...)                n x n grid partitions for scaling studies (:mod:`.generators`)
random_partition(n_regions, seed=...)     random rectangle partitions (:mod:`.generators`)
zones_scenario(seed=..., rng=...)         DeepLTL-style open arena of coloured disk zones; zones_layout(rng)
                                          draws one per episode (:mod:`.zones`, ``ltl_envs/Zones-v0``)
ScenarioPropositionError                  ScenarioError that is also an UnknownPropositionError
load_team_scenario, TeamScenario          team files, per-robot tasks (:mod:`.team`)

Internal modules: :mod:`.reading` (TOML/JSON files, ``extends``), :mod:`.fields` (typed field reads
with precise errors), used by :mod:`.loader` and :mod:`.team`.

Propositions
------------
``Scenario.propositions`` is the sorted union of the region propositions (each region's name and
its extra labels), ``workspace.extra_props``, the internal-state propositions and the action names.
A trace letter at time t is the label of the robot's region, the internal props that hold, and the
action performed at t (thesis Sec. 3.4).
"""

from ltl_envs.scenarios.generators import grid_scenario, random_partition
from ltl_envs.scenarios.loader import (
    ScenarioPropositionError,
    builtin_names,
    check_task,
    load_scenario,
    scenario_from_dict,
)
from ltl_envs.scenarios.schema import ActionSpec, Scenario, TaskSpec
from ltl_envs.scenarios.zones import zones_layout, zones_scenario

__all__ = [
    "load_scenario",
    "scenario_from_dict",
    "builtin_names",
    "check_task",
    "Scenario",
    "TaskSpec",
    "ActionSpec",
    "ScenarioPropositionError",
    "grid_scenario",
    "random_partition",
    "zones_scenario",
    "zones_layout",
]
