"""``four_robots_v0``: the four-robot case study of the thesis, Sec. 4.1 (M. Guo, KTH 2014; also
M. Guo & D. V. Dimarogonas, CDC 2013).

Workspace (``ltl_envs/scenarios/builtin/team/FourRobots.toml``, 12 m × 8 m): 26 rectangular
regions — a corridor of eight (h1, c1, h2, h3, c2, h4, c3, h5) below three rooms of six regions
each (2 m cells, 2 columns × 3 rows), one 0.9 m door per room. Room k (k = 2, 3, 4) has a
``storage`` region s_k, an ``unload`` region u_k and ``obs`` (obstacle-occupied) regions.

Robots and tasks (robot names r1–r4 prefix the propositions, ``r4.u4p``):

- r1 moves in the corridor and the region u4p of room 4 (by its door):
  φ1 = ``[]<>c1 && []<>c2 && []<>c3 && []<>(u4p && r4.u4p)`` — collect at c1, c2, c3 and meet
  robot 4 at u4p, the region where r1 *believes* r4 unloads (a4,u′ = ``r4.u4p``; r4's real
  unloading region is u4, so a4,u′ ≠ a4,u).
- r2, r3, r4, each confined to its room: φk = ``[]<>storage && []<>unload && []!obs``.
  In room 3 the storage s3 is adjacent only to obstacle regions (o3a, o3b), so φ3 is
  infeasible; r1 and r4 form one dependency cluster, r2 and r3 are independent.

FTS weights: ``[team] edge_weight = 8`` between adjacent regions, ``stay_weight = 1`` to stay, so
``env.unwrapped.region_graph(agent)`` returns each robot's FTS with exactly those edge weights.

Adjusted to show the thesis's qualitative results (issue 9.6, ``tests/planners/test_team_agent.py``
and ``python -m benchmarks team``): with α = 100, β = (1, 1) both φ1 and φ4 hold (dist 0); with
β4 = 0 robot 4's task yields (dist_φ4 > 0, φ1 holds); with α = 30 robots 1 and 4 do not meet
(dist_φ1 = 1, dist_φ4 = 0); robot 3's plan is least-violating (dist_φ3 = 1). The first guess
(edge weight 5, robot 4 starting in w4, next to u4p) gave the first two but *not* the third: at
α = 30 they still met and robot 4 skipped its storage instead (dist_φ4 = 1), because meeting
cost robot 4 almost nothing from w4. Two changes, found by a search over edge weights 5–12,
stay weights 0–4 and the start regions of robots 1 and 4 (no edge/stay weight alone works):
robot 4 starts in its storage s4 (far side of room 4 from u4p) and ``edge_weight`` is 8 (was 5).

Guesses (the thesis text was not available here; everything above the following is from the
issue's description): the region shapes and sizes, the door positions, the corridor's split
into eight regions (26 − 3 × 6), the exact form of φ2..4 (written as recurrence of storage and
unloading plus obstacle avoidance) and φ1 (recurrence of each collection point and of the
meeting), and the choice of u4p as robot 1's believed unloading region. ``max_cycles`` 2000.
"""

from __future__ import annotations

from ltl_envs.multiagent._builtin import make_builtin
from ltl_envs.scenarios.team import load_team_scenario

__all__ = ["raw_env", "parallel_env", "env", "MAX_CYCLES"]

MAX_CYCLES = 2000

raw_env, parallel_env, env = make_builtin("four_robots_v0", lambda: load_team_scenario("FourRobots"), MAX_CYCLES)
