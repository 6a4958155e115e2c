"""Is a task satisfiable in this layout? Non-emptiness of abstraction × Büchi automaton (issue 19).

``LtlEnv(task_sampler=..., feasible_only=True)`` keeps only the drawn tasks that some run of the
robot can satisfy in the episode's layout. The question is decided here, inside ``ltl_envs`` (which
never imports a planner), on the layout's :func:`~ltl_envs.world.abstraction.region_abstraction`:
the task is feasible iff, from every initial node, the product of the abstraction with the task's
Büchi automaton (thesis Def. 2.9: product state ⟨n, q⟩ after reading L(n); the run reads L(n₀)
first, as the env's monitor reads σ₀ at reset) has a reachable accepting state on a cycle — an
accepting lasso (Def. 2.10). Cycles come from :func:`ltl_envs.logic.scc.cyclic_components`.

:class:`FeasibleTasks` is the env's hook: the abstraction of the current layout, the verdict cached
per (task text, abstraction), and the bounded redraw: after :data:`MAX_DRAWS` infeasible draws in a
row the reset raises :class:`~ltl_envs.errors.ResourceLimitError` naming ``feasible_only``.
"""

from __future__ import annotations

from typing import Any

from ltl_envs.logic.buchi import Buchi
from ltl_envs.logic.scc import cyclic_components
from ltl_envs.world.abstraction import RegionAbstraction, region_abstraction

__all__ = ["lasso_exists", "FeasibleTasks", "MAX_DRAWS"]

#: draws of the sampler a reset tries before giving up on feasible_only
MAX_DRAWS = 100


def lasso_exists(buchi: Buchi, abstraction: RegionAbstraction, initial: int) -> bool:
    """Whether the product of ``abstraction`` started in node ``initial`` with ``buchi`` has an accepting lasso."""
    nq = buchi.n_states
    labels = [buchi.label(lab) for lab in abstraction.labels]
    start = [initial * nq + q for q in buchi.step(buchi.initial, labels[initial])]
    index: dict[int, int] = {}
    order: list[int] = []
    for s in start:
        if s not in index:
            index[s] = len(order)
            order.append(s)
    succ: list[list[int]] = []
    k = 0
    while k < len(order):
        n, q = divmod(order[k], nq)
        out = []
        for m in abstraction.succ[n]:
            for q2 in buchi.successors(q, labels[m]):
                s = m * nq + q2
                j = index.get(s)
                if j is None:
                    j = index[s] = len(order)
                    order.append(s)
                out.append(j)
        succ.append(out)
        k += 1
    if not order:
        return False
    comp, cyclic = cyclic_components(succ)
    accepting = buchi.accepting
    return any(s % nq in accepting and cyclic[comp[i]] for i, s in enumerate(order))


class FeasibleTasks:
    """The env's ``feasible_only`` hook (module docstring)."""

    def __init__(self) -> None:
        self._verdicts: dict[tuple[str, RegionAbstraction], bool] = {}
        self.abstraction: RegionAbstraction | None = None

    def use(self, scenario: Any, initial: tuple[int, ...]) -> None:
        """The abstraction of ``scenario``'s workspace for its robot, started in the region indices
        ``initial`` (-1: free space)."""
        self.abstraction = region_abstraction(scenario.workspace, float(scenario.robots[0].radius), initial)

    def feasible(self, text: str, buchi: Buchi) -> bool:
        """Whether ``buchi`` (the automaton of ``text``) has an accepting lasso from every initial node."""
        key = (text, self.abstraction)
        hit = self._verdicts.get(key)
        if hit is None:
            ab = self.abstraction
            hit = self._verdicts[key] = all(lasso_exists(buchi, ab, n) for n in ab.initial)
            if len(self._verdicts) > 100_000:  # many layouts: keep the cache bounded
                self._verdicts.clear()
        return hit
