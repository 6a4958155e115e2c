"""``two_agents_v0``: Example 4.1 of the thesis (M. Guo, KTH 2014), two agents with conflicting tasks.

Three 2 m cells in a row, ``a1 | a2 | b1``. Agent ``agent1`` has φ1 = ``[]<>a1 && []<>a2 &&
[](!(a1 && agent2.b1))`` (its propositions a1, a2; b1 is agent 2's), agent ``agent2`` has φ2 =
``<>[]b1`` (it is blind to a1, a2). The tasks are dependent (φ1 reads ``agent2.b1``) and jointly
infeasible: agent 1 can visit a1 only while agent 2 is away from b1, which φ2 forbids forever
after some point; the relaxed intersection of Def. 4.4 trades them off. Scenario file:
``ltl_envs/scenarios/builtin/team/TwoAgents.toml``; ``max_cycles`` 1000.
"""

from __future__ import annotations

from ltl_envs.multiagent._builtin import make_builtin
from ltl_envs.scenarios.team import load_team_scenario

__all__ = ["raw_env", "parallel_env", "env", "MAX_CYCLES"]

MAX_CYCLES = 1000

raw_env, parallel_env, env = make_builtin("two_agents_v0", lambda: load_team_scenario("TwoAgents"), MAX_CYCLES)
