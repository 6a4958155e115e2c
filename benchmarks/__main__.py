"""``python -m benchmarks [SUITE] [ARGS]``: list the suites, or run one.

:data:`SUITES` is the table of suites: name -> (module, one-line summary). A suite's module has
``main(argv=None) -> int``; it is imported only when its suite runs, so listing the suites imports
none of them (``tests/benchmarks/test_suites.py`` checks each summary against its module's
docstring). Errors follow ``ltl-envs``'s exit status (:func:`ltl_envs.command.run_command`): 0 ok,
1 a user error in one line on stderr, 2 usage.

:func:`bench_command` is ``ltl-envs bench`` (entry point ``bench`` of the group
``ltl_envs.commands``): the ``baselines`` suite.
"""

from __future__ import annotations

import importlib
import sys

from ltl_envs.command import run_command
from ltl_envs.errors import did_you_mean

__all__ = ["SUITES", "suites", "main", "bench_command"]

#: suite name -> (module with ``main``, the first line of that module's docstring)
SUITES: dict[str, tuple[str, str]] = {
    "baselines": ("benchmarks.suites.baselines",
                  "Planner baseline vs random policy on every built-in env: success, accepting visits, violations."),
    "envs": ("benchmarks.suites.envs",
             "Env throughput: steps/s of every registered ltl_envs id, through gymnasium.make and unwrapped."),
    "hostile": ("benchmarks.suites.hostile.runner",
                "Issue 8's hostile inputs, each in a fresh process under a time and address-space limit."),
    "marl": ("benchmarks.suites.marl",
             "Shared-parameter PPO (SuperSuit + stable-baselines3) on a team env, raw and shaped, against the team "
             "planner."),
    "online": ("benchmarks.suites.online",
               "Online planning in partially-known workspaces (thesis Sec. 3.3, 4.2): revisions, re-plans, "
               "knowledge transfer."),
    "region_graph": ("benchmarks.suites.region_graph",
                     "Time of ``Workspace.region_graph`` on free-space (non-partition) workspaces of n disk regions."),
    "report": ("benchmarks.report.cli",
               "Report a sweep's results store: grouped means with 95% confidence intervals, and figures."),
    "rl": ("benchmarks.suites.rl",
           "PPO (stable-baselines3) raw, with each shaping wrapper and on the LDBA, against the planner, by the "
           "task score."),
    "scaling": ("benchmarks.suites.scaling",
                "Planner scaling on n x n grids, thesis Table 2.1: translate, product, exact optimal lasso."),
    "sweep": ("benchmarks.sweep.cli",
              "Run a SPEC's grid of jobs (envs × agents × seeds) in parallel, locally or on Ray; results in SQLite."),
    "team": ("benchmarks.suites.team",
             "Team planner (thesis Ch. 4.1): clusters vs the centralised product of all agents."),
    "team_envs": ("benchmarks.suites.team_envs",
                  "Joint steps/s of the PettingZoo team envs (``parallel_env()``, monitors on, no render) vs "
                  "MPE2's simple_spread."),
    "translate": ("benchmarks.suites.translate",
                  "LTL -> Büchi translation over the corpus: our sizes and times against ltl2ba's sizes."),
    "vector": ("benchmarks.suites.vector",
               "Vector env throughput: env-steps/s against N of the single env, Sync/AsyncVectorEnv, the batched env, "
               "bare pymunk."),
    "zeroshot": ("benchmarks.suites.zeroshot",
                 "Zero-shot generalisation: PPO trained on a task sampler, scored on held-out formulas beside the "
                 "planner."),
    "zones_layouts": ("benchmarks.suites.zones_layouts",
                      "Soundness of Zones layouts at scale: ``verify_abstraction`` and the free-space start routes on "
                      "N layouts."),
    "world_step": ("benchmarks.suites.world_step",
                   "Cost of one world step: ``sim.step(a); sim.label(0)`` for one robot in each built-in workspace."),
}


def suites() -> dict[str, str]:
    """Suite name -> its one-line summary (:data:`SUITES`; imports no suite)."""
    return {name: summary for name, (_module, summary) in SUITES.items()}


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    available = suites()
    if not argv or argv[0] in ("-l", "--list", "-h", "--help"):
        print("usage: python -m benchmarks SUITE [ARGS]   (SUITE --help for its options)\n\nsuites:")
        for name, doc in sorted(available.items()):
            print(f"  {name:<14} {doc}")
        return 0
    name, rest = argv[0], argv[1:]
    if name not in available:
        print(f"unknown suite {name!r}{did_you_mean(name, available)} "
              f"(available: {', '.join(sorted(available))})", file=sys.stderr)
        return 2
    return run_command(f"python -m benchmarks {name}", importlib.import_module(SUITES[name][0]).main, rest)


def bench_command(argv: list[str]) -> int:
    """run the baseline benchmarks: planner vs random policy on every built-in env (the main job)"""
    from benchmarks.suites.baselines import main as baselines_main  # the suite only when it runs

    return baselines_main(list(argv), prog="ltl-envs bench")


if __name__ == "__main__":
    sys.exit(main())
