"""ProductShaping: potential-based shaping by the planner's cost-to-go in the product (issue 10, 3b).

Φ(x, i, S) = −min over q ∈ S and next regions j of [ d(x, j) + V(⟨π_j, q⟩) ], where

- V is the cost-to-go in the product automaton (thesis Def. 2.9) to the accepting state s* of
  the optimal lasso (eq. 2.10) from the episode's start region: one reverse Dijkstra from s*
  (``scipy.sparse.csgraph.dijkstra`` on the transposed product), per task and start region;
- i is the region the env labels (its membership, :mod:`ltl_envs.world.membership`), S the tracked
  automaton states S_t. S_t has already read L(π_i), so the product states it stands for are
  ⟨π_j, q⟩ for the regions j the robot goes to next: j ranges over i's successors in the region
  graph and i itself (staying reads L(π_i) again);
- d(x, j) is the continuous distance from the robot's position x to the centre of j on that
  path: straight to c_i for j = i, through the midpoint m of the opening for a partition
  (‖x − m‖ + ‖m − c_j‖), straight for regions in free space. In free space (no region) j ranges
  over every region.

Product states from which s* is unreachable get V = (largest finite V) + (diameter of the
workspace bounds), so Φ stays finite.

``potential="value"``: Φ = V̂, an estimate of the learner's optimal value (the potential Ng et al.
recommend, Φ = V*), instead of the negated cost. With τ = (d + V)/ℓ the steps to s* (ℓ = the
robot's ``max_speed``·dt, metres per step) and L = max(1, suffix cost/ℓ) the steps of the optimal
cycle, V̂ = accept_reward·γ^τ/(1 − γ^L) (an accepting visit every L steps from step τ on), or
success_reward·γ^τ when s* is a universal automaton state (a co-safe task: the episode ends there).
Along the optimal run r + γΦ(s′) − Φ(s) is then about 0 and every detour or wait is penalised
at once, whereas with Φ = −cost and γ < 1 each step spent far from the goal earns
(1 − γ)·|Φ| (see :mod:`ltl_envs.envs.shaping`). Both forms are potential-based, so both leave the
optimal policies of the γ-discounted task unchanged; the value form needs γ < 1. Terminal handling and the telescoping identity are those of
:class:`ltl_envs.envs.shaping.PotentialShaping`. Single-robot scenarios without an action model
(the product is over the region graph); the task must be feasible.

Nondeterministic automata: Φ takes the minimum over the tracked set S_t, which is optimistic. For
an ω-task whose automaton is nondeterministic, a state at s* (or next to it) can stay in S_t after
the accepting visit, so Φ keeps its maximum there and pulls the robot back instead of on to the
next goal: on ``team_grid_v0`` before translation was deterministic by default, robot r1's
``G F c1_3 & G F c2_0`` (a 3-state NBA) lost ≈ 3 m of Φ on the way from c1_3 to c2_0, and a
shared PPO policy trained on it kept r1 near c1_3 (0 accepting visits in 5 evaluation episodes
after 3·10⁵ agent-steps; earlier 2·10⁶-step runs stalled at 2 of 3 agents). Over a deterministic automaton S_t is
one state and Φ is the cost to the *next* visit. The default translator returns a deterministic
automaton whenever it finds one with no more states (:func:`ltl_envs.logic.translate`,
``deterministic=True``); check ``env.unwrapped.buchi.is_deterministic`` for other tasks.

:class:`TeamProductShaping` (issue 20) is the same potential for a team env, per agent: the
product of the agent's dependency cluster (the relaxed team product of thesis Def. 4.5, so an
infeasible task costs α per violation instead of having no plan), with the team shaping
mechanism of :mod:`ltl_envs.multiagent.shaping`.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium
import numpy as np

from ltl_envs.envs.shaping import PotentialShaping
from ltl_envs.multiagent.shaping import TeamPotentialShaping
from ltl_envs.errors import ParameterError

from .fts import compile_fts
from .product import Product, build_product
from .search import optimal_lasso

__all__ = ["ProductShaping", "TeamProductShaping", "cost_to_go", "POTENTIALS"]

#: the forms of Φ (see the module docstring)
POTENTIALS = ("cost", "value")


def cost_to_go(product: Product, target: int) -> np.ndarray:
    """Shortest-path cost from every product state to ``target`` (one reverse Dijkstra); inf if none."""
    from scipy.sparse.csgraph import dijkstra

    rev = product.csr().T.tocsr()
    return dijkstra(rev, directed=True, indices=int(target))


def _next_distances(table, x: float, y: float, region: int, js: np.ndarray, pts: np.ndarray,
                    tails: np.ndarray) -> np.ndarray:
    """d(x, j) for the next regions ``js`` of ``region``: through the opening's midpoint, except
    straight to c_j once the centre lies in j (in a partition the footprint rule labels j only
    when the whole disk is in, r past the border: measured through the midpoint, d would grow
    there and Φ would peak at the opening, a point the robot then never leaves)."""
    d = np.hypot(pts[:, 0] - x, pts[:, 1] - y) + tails
    if table.region_at is not None and region >= 0:
        at = table.region_at(x, y)
        if at >= 0 and at != region:
            d = np.where(js == at, math.hypot(table.centers[at][0] - x, table.centers[at][1] - y), d)
    return d


class _Table:
    """Per task and start region: V per (region, q) and the next-region geometry per region."""

    def __init__(self, env, buchi, start: int, plan_gamma: float) -> None:
        u = env.unwrapped
        ws = u.scenario.workspace
        radius = float(u.scenario.robots[0].radius)
        graph = ws.region_graph(radius)
        cfts = compile_fts(graph, initial=ws.region_names[start])
        product = build_product(cfts, buchi)
        lasso = optimal_lasso(product, gamma=plan_gamma)  # InfeasibleTaskError if none
        v = cost_to_go(product, lasso.accepting_state)
        finite = v[np.isfinite(v)]
        x0, y0, x1, y1 = ws.bounds
        cap = float(finite.max()) + math.hypot(x1 - x0, y1 - y0)
        v = np.where(np.isfinite(v), v, cap)
        order = [cfts.index[name] for name in ws.region_names]  # region index -> FTS index
        self.values = v.reshape(cfts.n_nodes, product.n_q)[order]  # (n_regions, n_q)
        self.target = lasso.accepting_state
        self.lasso = lasso
        self.final = int(lasso.accepting_state) % product.n_q in buchi.universal  # co-safe: the episode ends at s*
        centers = np.asarray(ws.centers, dtype=float)
        openings = ws.openings(radius) if ws.partition else {}
        self.next: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        for i, name in enumerate(ws.region_names):
            js, pts, tails = [i], [centers[i]], [0.0]
            for nb in graph.successors(name):
                j = ws.region_index(nb)
                if j == i:
                    continue
                m = np.asarray(openings[(i, j)].midpoint) if ws.partition else centers[j]
                js.append(j)
                pts.append(m)
                tails.append(float(np.hypot(*(centers[j] - m))))
            self.next.append((np.array(js), np.array(pts), np.array(tails)))
        everywhere = np.arange(len(ws.regions))
        self.free = (everywhere, centers, np.zeros(len(ws.regions)))
        self.centers = centers
        self.region_at = ws.region_at if ws.partition else None

    def value(self, x: float, y: float, region: int, states) -> float:
        js, pts, tails = self.next[region] if region >= 0 else self.free
        d = _next_distances(self, x, y, region, js, pts, tails)
        vals = self.values[np.ix_(js, list(states))]
        return float((d[:, None] + vals).min())


class ProductShaping(PotentialShaping):
    """Φ from the product cost-to-go to the optimal accepting cycle + the distance to the next region:
    its negation (``potential="cost"``, metres) or the value estimate V̂ (``"value"``).

    See the module docstring. ``plan_gamma`` is the suffix weight γ of the lasso cost (eq. 2.10)
    that picks s*; ``gamma`` the shaping discount (use the learner's); Φ is in metres times
    ``scale``.

    Examples
    --------
    >>> import gymnasium, ltl_envs
    >>> env = ProductShaping(gymnasium.make("ltl_envs/OfficeDeliver-v0"), gamma=0.99)
    >>> obs, info = env.reset(seed=0)  # a start sampled in r1
    >>> ws = env.unwrapped.scenario.workspace
    >>> r1 = ws.region_index("r1")
    >>> # metres from r1's centre to the end of the delivery, r1 -> r5 -> basket -> r1
    >>> round(env.table.value(*ws.centers[r1], r1, info["automaton_states"]), 1)
    21.5
    >>> env.close()
    """

    def __init__(self, env: gymnasium.Env, gamma: float = 0.99, scale: float = 1.0,
                 plan_gamma: float = 1.0, potential: str = "cost") -> None:
        super().__init__(env, gamma=gamma, scale=scale, plan_gamma=plan_gamma, potential=potential)
        if potential not in POTENTIALS:
            raise ParameterError(f"potential must be one of {POTENTIALS}, got {potential!r}")
        if potential == "value" and not self.gamma < 1:
            raise ParameterError(f'potential="value" discounts by gamma, which must be < 1, got {gamma!r}')
        self.potential_form = potential
        u = env.unwrapped
        if len(u.scenario.robots) != 1 or u.scenario.actions:
            raise ParameterError(
                f"ProductShaping needs a single robot and no action model; scenario {u.scenario.name!r} has "
                f"{len(u.scenario.robots)} robot(s) and {len(u.scenario.actions)} action(s) "
                f"(use AutomatonShaping there)")
        if not (isinstance(plan_gamma, (int, float)) and plan_gamma > 0):
            raise ParameterError(f"plan_gamma must be positive, got {plan_gamma!r}")
        self.plan_gamma = float(plan_gamma)
        self._tables: dict[tuple[int, int, int], tuple[Any, Any, _Table]] = {}
        self.table: _Table | None = None

    def start_episode(self, obs: Any, info: dict) -> None:
        """The cost-to-go table of this episode's task, layout and start region (built once per
        triple; a new layout, ``LtlEnv(layouts=...)``, drops the tables of the previous one).

        In free space the start region is the nearest region from which the task is feasible
        (the region graph has no free-space node; e.g. for ``!a U b`` next to an ``a`` zone, the
        nearest ``b``-side region instead)."""
        from ltl_envs.errors import InfeasibleTaskError

        u = self.env.unwrapped
        buchi = u.buchi
        ws = u.scenario.workspace
        if self._tables and next(iter(self._tables))[1] != id(ws):
            self._tables.clear()  # per-episode layouts: only the current workspace's tables are kept
        start = u.membership.current[0]
        if start >= 0:
            candidates = [start]
        else:  # free space: the regions by distance
            x, y = u.sim.position(0)
            candidates = [int(k) for k in np.argsort([reg.shape.distance_many(np.array([[x, y]]))[0]
                                                      for reg in ws.regions], kind="stable")]
        error = None
        for k in candidates:
            key = (id(buchi), id(ws), k)
            hit = self._tables.get(key)
            if hit is None or hit[0] is not buchi or hit[1] is not ws:
                try:
                    hit = self._tables[key] = (buchi, ws, _Table(self.env, buchi, k, self.plan_gamma))
                except InfeasibleTaskError as err:
                    error = err
                    continue
            self.table = hit[2]
            return
        raise error

    def potential(self, obs: Any, info: dict) -> float:
        states = info["automaton_states"]
        if not states:
            return 0.0
        u = self.env.unwrapped
        x, y = u.sim.position(0)
        cost = self.table.value(x, y, u.membership.current[0], states)
        if self.potential_form == "cost":
            return -cost
        step = float(u.scenario.robots[0].max_speed) * float(u.dt)  # metres per step at full speed
        g, tau = self.gamma, cost / step
        if self.table.final:
            return float(u.success_reward) * g ** tau
        cycle = max(1.0, float(self.table.lasso.suffix_cost) / step)
        return float(u.accept_reward) * g ** tau / (1.0 - g ** cycle)


# ---------------------------------------------------------------------------- teams (issue 20)
def _metre_graph(u, agent: str):
    """``agent``'s region graph (its regions only, qualified labels) with every move weighted by
    the distance between the region centres: the cost-to-go is in metres, like the single env's,
    whatever ``edge_weight`` the scenario gives its planner; stays keep ``stay_weight``."""
    g = u.region_graph(agent)
    for a, b, d in g.edges(data=True):
        if a != b:
            ca, cb = g.nodes[a]["center"], g.nodes[b]["center"]
            d["weight"] = float(math.hypot(ca[0] - cb[0], ca[1] - cb[1]))
    return g


class _ClusterTable:
    """Per dependency cluster and start regions: V over (joint region, Ã_Θ state) and each
    member's next-region geometry (the single-robot :class:`_Table`, member by member)."""

    def __init__(self, u, members: list[str], start: dict[str, str], alpha: float, plan_gamma: float,
                 max_states: int) -> None:
        from ltl_envs.errors import ResourceLimitError

        from .fts import compile_fts
        from .team.compose import compose_fts
        from .team.product import member_automaton, team_intersection, team_product

        ws = u.scenario.workspace
        graphs = [_metre_graph(u, a) for a in members]
        cfts = [compile_fts(g, initial=[start[a]]) for g, a in zip(graphs, members)]
        n = math.prod(c.n_nodes for c in cfts) * math.prod(u.automaton(a).n_states for a in members) * len(members)
        if n > max_states:
            raise ResourceLimitError(f"TeamProductShaping: the team product of cluster {members} would have {n} "
                                     f"states, above max_states={max_states}; pass a larger max_states or "
                                     f"shape that cluster's agents by AutomatonShaping",
                                     limit="max_states", value=max_states, reached=n)
        joint = compose_fts(cfts, method="full")
        inter = team_intersection([member_automaton(u.automaton(a), None, None) for a in members])
        product, _ = team_product(joint, inter, [1.0] * len(members), alpha=alpha)
        lasso = optimal_lasso(product, gamma=plan_gamma)
        v = cost_to_go(product, lasso.accepting_state)
        finite = v[np.isfinite(v)]
        x0, y0, x1, y1 = ws.bounds
        cap = float(finite.max()) + len(members) * math.hypot(x1 - x0, y1 - y0)
        self.values = np.where(np.isfinite(v), v, cap).reshape(joint.n_nodes, product.n_q)
        self.m = len(members)
        self.q_strides = inter.q_strides
        sizes = [c.n_nodes for c in cfts]
        strides = [1] * self.m  # joint ids: mixed radix over the members' compiled indices, first most significant
        for i in range(self.m - 2, -1, -1):
            strides[i] = strides[i + 1] * sizes[i + 1]
        centers = np.asarray(ws.centers, dtype=float)
        self.next: list[dict[int, tuple]] = []  # member -> region index -> (joint-id parts, points, tails)
        for i, (a, g, c) in enumerate(zip(members, graphs, cfts)):
            openings = ws.openings(float(u.scenario.robot(a).spec.radius)) if ws.partition else {}
            per = {}
            for name in g.nodes:
                r = ws.region_index(name)
                ids, pts, tails, js = [c.index[name] * strides[i]], [centers[r]], [0.0], [r]
                for nb in g.successors(name):
                    if nb == name:
                        continue
                    j = ws.region_index(nb)
                    mid = np.asarray(openings[(r, j)].midpoint) if ws.partition else centers[j]
                    ids.append(c.index[nb] * strides[i])
                    pts.append(mid)
                    tails.append(float(np.hypot(*(centers[j] - mid))))
                    js.append(j)
                per[r] = (np.array(ids), np.array(pts), np.array(tails), np.array(js))
            allowed = [ws.region_index(n) for n in g.nodes]
            per[-1] = (np.array([c.index[ws.region_names[r]] * strides[i] for r in allowed]), centers[allowed],
                       np.zeros(len(allowed)), np.array(allowed))
            self.next.append(per)
        self.centers = centers
        self.region_at = ws.region_at if ws.partition else None

    def value(self, poses: list, regions: list[int], state_sets: list) -> float:
        """min over the members' next regions and the Ã_Θ states of their tracked sets (any counter
        k: the potential is a function of the env's state, which has no k) of Σ d + V."""
        ids, dist = np.zeros(1, dtype=np.int64), np.zeros(1)
        for i in range(self.m):
            part, pts, tails, js = self.next[i][regions[i]]
            x, y = poses[i]
            d = _next_distances(self, x, y, regions[i], js, pts, tails)
            ids = (ids[:, None] + part[None, :]).reshape(-1)
            dist = (dist[:, None] + d[None, :]).reshape(-1)
        qs = np.zeros(1, dtype=np.int64)
        for i in range(self.m):
            s = np.fromiter(state_sets[i], dtype=np.int64) * int(self.q_strides[i])
            qs = (qs[:, None] + s[None, :]).reshape(-1)
        qs = (qs[:, None] * self.m + np.arange(self.m)[None, :]).reshape(-1)
        return float((dist[:, None] + self.values[np.ix_(ids, qs)]).min())


class TeamProductShaping(TeamPotentialShaping):
    """Per-agent potential-based shaping of a team env by the product cost-to-go (issue 20).

    Agent a's Φ_a = −(cost-to-go, in metres, to the accepting state s* of the optimal lasso of
    its dependency cluster Θ's relaxed team product A_r,Θ = T_Θ ⊗ Ã_Θ (thesis Def. 4.5, built by
    :func:`planners.team.team_product` over the members' region graphs weighted by centre
    distances, violations at ``alpha`` per unit of Dist), plus the members' distances to their
    next regions), the single-robot :class:`ProductShaping` made joint: the product state is the
    members' labelled regions and tracked automaton states (every counter k of Ã_Θ; the min over
    the members' next regions and those states). Every member of a cluster shares one Φ; an
    agent alone in its cluster has its own single-robot product. Departed members stay where they
    parked, with their last automaton states (a violated task's: the last non-empty set). Terminal handling, ``infos`` keys and the
    telescoping identity: :mod:`ltl_envs.multiagent.shaping`.

    Parameters
    ----------
    env : pettingzoo.ParallelEnv
        A team env of :mod:`ltl_envs.multiagent` (unwrapped or wrapped).
    gamma, scale
        The discount of F (use the learner's) and Φ's factor.
    alpha : float
        Weight of a violation in the relaxed product (as the team planner's α).
    plan_gamma : float
        The suffix weight of the lasso cost that picks s* (eq. 2.10).
    max_states : int
        The largest team product built (joint regions × Ã_Θ states), else a
        :class:`~ltl_envs.errors.ResourceLimitError` before it is built (a 3-robot cluster of
        ``team_grid_v0`` with meetings has 737,280).

    Examples
    --------
    >>> from ltl_envs.multiagent import parallel_env
    >>> env = TeamProductShaping(parallel_env("team_grid_v0"), gamma=0.99)
    >>> obs, infos = env.reset(seed=0)
    >>> infos["r0"]["potential"] < 0
    True
    >>> env.close()
    """

    def __init__(self, env, gamma: float = 0.99, scale: float = 1.0, alpha: float = 100.0,
                 plan_gamma: float = 1.0, max_states: int = 200_000) -> None:
        from .team.deps import dependency_clusters, dependency_graph
        from .validation import check_alpha

        super().__init__(env, gamma=gamma, scale=scale)
        if not (isinstance(plan_gamma, (int, float)) and plan_gamma > 0):
            raise ParameterError(f"plan_gamma must be positive, got {plan_gamma!r}")
        self.alpha = check_alpha(alpha)
        self.plan_gamma = float(plan_gamma)
        if isinstance(max_states, bool) or not isinstance(max_states, int) or max_states < 1:
            raise ParameterError(f"max_states must be an integer >= 1, got {max_states!r}")
        self.max_states = max_states
        u = env.unwrapped
        agents = list(u.possible_agents)
        deps = dependency_graph({a: u.scenario.robot(a).propositions for a in agents}, u.tasks)
        self.clusters = [sorted(c, key=agents.index) for c in dependency_clusters(deps)]
        self._tables: dict[tuple, _ClusterTable] = {}
        self._states: dict[str, frozenset] = {}
        self.tables: list[_ClusterTable] = []

    def start_episode(self, observations: dict, infos: dict) -> None:
        """The cost-to-go tables of this episode's start regions (built once per cluster and start)."""
        u = self.env.unwrapped
        here = u.initial_regions()
        ws = u.scenario.workspace
        start = {}
        for a, name in here.items():
            if name is None:  # free space: the nearest of its regions
                x, y = observations[a]["state"][:2]
                own = list(u.region_graph(a).nodes)
                name = min(own, key=lambda n: ws.regions[ws.region_index(n)].shape.distance_many(
                    np.array([[x, y]]))[0])
            start[a] = name
        self.tables = []
        for members in self.clusters:
            key = tuple((a, start[a]) for a in members)
            if key not in self._tables:
                self._tables[key] = _ClusterTable(u, members, start, self.alpha, self.plan_gamma, self.max_states)
            self.tables.append(self._tables[key])
        self._states = {a: frozenset(i["automaton_states"]) or frozenset(u.automaton(a).initial)
                        for a, i in infos.items()}

    def potentials(self, observations: dict, infos: dict, agents: list[str]) -> dict[str, float]:
        u = self.env.unwrapped
        for a in agents:  # a violated member (S = ∅) keeps its last tracked states
            if infos[a]["automaton_states"]:
                self._states[a] = frozenset(infos[a]["automaton_states"])
        state, layout = u.state(), u.state_layout()
        names = u.initial_regions()
        ws = u.scenario.workspace
        live = set(agents)
        out = {}
        for members, table in zip(self.clusters, self.tables):
            if not live.intersection(members):
                continue
            poses = [tuple(state[layout[a]["pose"]][:2]) for a in members]
            regions = [ws.region_index(names[a]) if names[a] is not None else -1 for a in members]
            phi = -table.value(poses, regions, [self._states[a] for a in members])
            for a in members:
                if a in live:
                    out[a] = phi
        return out
