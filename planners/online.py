"""Online plan revision on a partially-known workspace (thesis Sec. 3.3, Alg. 11-14 and 17).

The robot plans on its *belief* (the believed FTS: labels and passages) and revises the plan as it
senses (:class:`ltl_envs.world.knowledge.Sense`, eq. 3.17):

1. :func:`update_fts` (Alg. 11, UpdaT) folds a report into the believed FTS and returns the
   changed transitions Π̃ and the changed labels Π̂;
2. the product is adjusted in place: only the product states of the FTS nodes whose label or
   out-edges changed (:func:`corresponding_states`, Alg. 13) get their edges recomputed
   (Alg. 4 line 5; :class:`planners._online_product.IncrementalProduct`);
3. :func:`validate_run` (Alg. 12) finds the invalid and unsafe transitions of the current run and
   :func:`revise` (Alg. 14) repairs them locally with bridges to later states of the run;
4. after ``n_call`` changes or ``t_call`` seconds since the last optimal search, the optimal search
   is run again on the whole product (Alg. 17 lines 13-15); a failed revision does the same.

:class:`OnlinePlanner` holds the belief, the product and the run, and is what agents drive:
``observe(sense) -> Revision``, ``next_goal()``, ``advance(region)``.

Tasks: a formula is planned in the exact product (Def. 2.9). When it becomes infeasible on the
belief, the planner switches to the least-violating plan: the formula's top-level invariants
``[] φ`` (φ propositional, e.g. ``[]!a4``) are its hard part and the rest its soft part, planned in
the safety-ensured product (Def. 3.4), which never violates the hard part (Thm. 3.3); without
invariants, the relaxed product (Def. 3.1). A :class:`~ltl_envs.scenarios.TaskSpec` with
``hard``/``soft`` is planned in the safety-ensured product from the start, as
``planners.plan(fts, hard=..., soft=..., alpha=...)`` does. A hard part the belief makes
unsatisfiable is an :class:`~ltl_envs.errors.InfeasibleTaskError`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Callable, Hashable

import networkx as nx
import numpy as np

from ltl_envs.errors import InfeasibleTaskError, ParameterError, UnknownNameError
from ltl_envs.logic.buchi import Buchi
from ltl_envs.logic.formula import And, Formula
from ltl_envs.scenarios.schema import TaskSpec
from ltl_envs.world.knowledge import Belief, Sense

from ._online_product import IncrementalProduct, TaskAutomaton
from ._online_run import RunCheck, bridge, corresponding_states, revise, validate_run
from ._plan import Plan, _check_alpha, _check_gamma, _check_method, _to_buchi
from .fts import _as_label
from .search import optimal_lasso

__all__ = ["OnlinePlanner", "Revision", "RunCheck", "update_fts", "validate_run", "corresponding_states",
           "revise", "bridge", "split_invariants"]


# ---- Alg. 11 ------------------------------------------------------------------------------------
def update_fts(fts_or_belief: nx.DiGraph | Belief, sense: Sense) -> tuple[frozenset, frozenset]:
    """UpdaT (thesis Alg. 11): fold ``sense`` into the believed FTS, in place.

    Parameters
    ----------
    fts_or_belief : networkx.DiGraph or Belief
        A region graph (nodes with ``label`` and, for passages that may appear, ``center``; both-way
        weighted edges) or a :class:`~ltl_envs.world.knowledge.Belief`.
    sense : Sense
        ``((π, S, S¬), E, E¬)`` of eq. 3.17: the propositions ``S`` are added to ``L(π)`` and
        ``S¬`` removed; the pairs of ``E`` become passable both ways (weight: the distance between
        the region centres) and those of ``E¬`` blocked.

    Returns
    -------
    (Π̃, Π̂) : (frozenset of (u, v), frozenset of regions)
        The directed FTS transitions added or removed (both directions of a pair) and the
        regions whose label changed. Both empty when the report told nothing new.

    Raises
    ------
    UnknownNameError
        The report names a region the FTS does not have.
    ParameterError
        A passage appears between regions of a graph without ``center`` attributes (no weight).

    Examples
    --------
    >>> g = Belief({"a": (), "b": ()}, [("a", "b")], {"a": (0, 0), "b": (3, 4)}).region_graph()
    >>> trans, labels = update_fts(g, Sense(labels=(("b", frozenset({"x"}), frozenset()),),
    ...                                     no_edges=frozenset({("a", "b")})))
    >>> sorted(trans), sorted(labels)
    ([('a', 'b'), ('b', 'a')], ['b'])
    >>> g.has_edge("a", "b"), sorted(g.nodes["b"]["label"])
    (False, ['b', 'x'])
    """
    if isinstance(fts_or_belief, Belief):
        d = fts_or_belief.apply(sense)
        trans = {x for u, v in d.edges | d.no_edges for x in ((u, v), (v, u))}
        return frozenset(trans), frozenset(r for r, _, _ in d.labels)
    g = fts_or_belief
    if not isinstance(g, nx.DiGraph):
        raise TypeError(f"update_fts needs a networkx.DiGraph or a Belief, got {type(g).__name__}")
    for r in [r for r, _, _ in sense.labels] + [x for p in sense.edges | sense.no_edges for x in p]:
        if r not in g:
            raise UnknownNameError(f"the report names region {r!r}, which the believed FTS does not have")
    labels = set()
    for r, holds, fails in sense.labels:
        old = _as_label(g.nodes[r].get("label"), r)
        new = (old | holds) - fails
        if new != old:
            g.nodes[r]["label"] = frozenset(new)
            labels.add(r)
    trans = set()
    for u, v in sorted(sense.edges):
        if u == v:
            continue
        for a, b in ((u, v), (v, u)):
            if not g.has_edge(a, b):
                g.add_edge(a, b, weight=_passage_weight(g, u, v))
                trans.add((a, b))
    for u, v in sorted(sense.no_edges):
        if u == v:
            continue
        for a, b in ((u, v), (v, u)):
            if g.has_edge(a, b):
                g.remove_edge(a, b)
                trans.add((a, b))
    return frozenset(trans), frozenset(labels)


def _passage_weight(g: nx.DiGraph, u: Hashable, v: Hashable) -> float:
    for a, b in ((u, v), (v, u)):  # the other direction's weight, if that one is known
        if g.has_edge(a, b):
            return float(g[a][b]["weight"])
    cu, cv = g.nodes[u].get("center"), g.nodes[v].get("center")
    if cu is None or cv is None:
        raise ParameterError(f"a passage {u!r}-{v!r} appeared, but the FTS nodes have no 'center' to "
                             f"weigh it by; give the region graph's nodes centres (Belief.region_graph does)")
    return float(math.dist(cu, cv))


# ---- tasks --------------------------------------------------------------------------------------
def split_invariants(formula: Formula) -> tuple[Formula | None, Formula | None]:
    """``(hard, soft)``: the top-level conjuncts ``G φ`` with φ propositional, and the rest
    (None where there are none), e.g. ``[]!a4`` and ``[]<>a1 && []<>a2``."""
    conj = formula.args if formula.op == "&" else (formula,)
    hard = [c for c in conj if c.op == "R" and c.args[0].op == "false" and c.args[1].is_propositional]
    soft = [c for c in conj if c not in hard]
    return (And(*hard) if hard else None), (And(*soft) if soft else None)


def _modes(task: Any, alpha: float, budgets: dict) -> tuple[list[Callable[[], TaskAutomaton]], str]:
    """The automata to plan with, in order of preference, as factories."""
    if isinstance(task, TaskSpec):
        if not task.combined:
            raise ParameterError("the TaskSpec is empty: it has no formula, hard or soft part")
        if not task.formula:
            hard = _to_buchi(task.hard, **budgets) if task.hard else None
            soft = _to_buchi(task.soft, **budgets) if task.soft else None
            return [_hard_soft(hard, soft, alpha)], f"hard {task.hard!r}, soft {task.soft!r}"
        task = task.formula
    if isinstance(task, str):
        from ltl_envs.logic import parse

        task = parse(task)
    buchi = _to_buchi(task, **budgets)
    modes = [lambda: TaskAutomaton.exact(buchi)]
    hard_f, soft_f = split_invariants(task) if isinstance(task, Formula) else (None, None)
    if hard_f is not None:
        hard = _to_buchi(hard_f, **budgets)
        soft = _to_buchi(soft_f, **budgets) if soft_f is not None else None
        if soft is not None:
            modes.append(_hard_soft(hard, soft, alpha))
    else:
        modes.append(lambda: TaskAutomaton.relaxed(buchi, alpha))
    return modes, str(task) if isinstance(task, Formula) else repr(task)


def _hard_soft(hard: Buchi | None, soft: Buchi | None, alpha: float) -> Callable[[], TaskAutomaton]:
    if hard is None:
        return lambda: TaskAutomaton.relaxed(soft, alpha)
    if soft is None:
        return lambda: TaskAutomaton.exact(hard)
    return lambda: TaskAutomaton.safety(hard, soft, alpha)


# ---- the planner --------------------------------------------------------------------------------
@dataclass
class Revision:
    """What one :meth:`OnlinePlanner.observe` did.

    ``changed``: the report changed the believed FTS; ``valid``: the run was still valid in the
    adjusted product (before any repair); ``revised``: a local revision (Alg. 14) was adopted;
    ``reoptimised``: the optimal search ran again (the N_call/T_call rule of Alg. 17, or a failed
    revision); ``seconds``: wall time of the whole call; ``cost``: total cost of the plan now.
    """

    changed: bool
    valid: bool
    revised: bool
    reoptimised: bool
    seconds: float
    cost: float


class OnlinePlanner:
    """Plans on a belief and revises the plan as reports arrive (thesis Alg. 11-14, 17).

    Parameters
    ----------
    belief : Belief or networkx.DiGraph
        The initial believed FTS (copied; the planner keeps its own).
    task : str, Formula, Buchi or TaskSpec
        See the module docstring for how formulas and hard/soft tasks are planned.
    initial : node
        The FTS node the robot starts at.
    alpha : float
        Weight of the (soft) violation when the task must be relaxed (eq. 3.4 / 3.14).
    gamma : float
        Weight of the suffix (eq. 2.10).
    n_call, t_call : int, float
        Re-run the optimal search after ``n_call`` changes of the belief, or at the first report
        ``t_call`` seconds (of ``clock``) after the last optimal search, if anything changed since
        (Alg. 17 lines 13-15).
    method : {"full", "on-the-fly"}
        Build every product block up front (Alg. 1) or only those of nodes a search reaches (Alg. 4).
    clock : callable
        Time source in seconds (inject one for deterministic tests).

    Attributes
    ----------
    plan : Plan
        The current plan from the robot's current product state (its prefix starts there).
    history : list of (float, float)
        ``(seconds since construction, plan.cost)``, one entry per adopted plan.
    mode : str
        ``"exact"``, ``"relaxed"`` or ``"safety"``: the product the plan lives in.
    stats : dict
        Counters: ``observes``, ``changes``, ``revisions``, ``reoptimisations``,
        ``failed_revisions``, ``blocks_rebuilt``.

    Examples
    --------
    >>> b = Belief({"a": (), "b": (), "c": ("goal",)}, [("a", "b"), ("b", "c"), ("a", "c")],
    ...            {"a": (0, 0), "b": (1, 0), "c": (1, 1)})
    >>> p = OnlinePlanner(b, "[]<>goal", "a", clock=lambda: 0.0)
    >>> p.next_goal()
    'c'
    >>> r = p.observe(Sense(no_edges=frozenset({("a", "c")})))      # a wall between a and c
    >>> r.changed, r.valid, r.revised, p.next_goal()
    (True, False, True, 'b')
    """

    def __init__(self, belief: Belief | nx.DiGraph, task: Any, initial: Hashable, *, alpha: float = 100.0,
                 gamma: float = 1.0, n_call: int = 3, t_call: float = 60.0, method: str = "full",
                 clock: Callable[[], float] = time.monotonic, max_states: int | None = None,
                 timeout: float | None = None) -> None:
        self.alpha = _check_alpha(alpha)
        self.gamma = _check_gamma(gamma)
        self.method = _check_method(method)
        if isinstance(n_call, bool) or not isinstance(n_call, (int, np.integer)) or n_call < 1:
            raise ParameterError(f"n_call must be an integer >= 1 (changes between optimal searches), got {n_call!r}")
        t_call = float(t_call)
        if not t_call > 0:
            raise ParameterError(f"t_call must be > 0 seconds, got {t_call!r}")
        self.n_call, self.t_call, self.clock = int(n_call), t_call, clock
        if isinstance(belief, Belief):
            self.belief: Belief | None = belief.copy()
            self.fts = self.belief.region_graph()
        elif isinstance(belief, nx.DiGraph):
            self.belief = None
            self.fts = belief.copy()
        else:
            raise TypeError(f"belief must be a Belief or a networkx.DiGraph, got {type(belief).__name__}")
        if initial not in self.fts:
            raise UnknownNameError(f"initial node {initial!r} is not a node of the believed FTS")
        for u, v, w in self.fts.edges(data="weight"):
            if w is None or not (float(w) >= 0 and math.isfinite(float(w))):
                raise ParameterError(f"FTS edge {u!r} -> {v!r} has weight {w!r}; weights must be finite and >= 0")
        self._factories, self.task_text = _modes(task, self.alpha, {"max_states": max_states, "timeout": timeout})
        self._mode_k = 0
        self._t0 = clock()
        self.history: list[tuple[float, float]] = []
        self.stats = {"observes": 0, "changes": 0, "revisions": 0, "reoptimisations": 0,
                      "failed_revisions": 0, "blocks_rebuilt": 0}
        self._set_mode(0)
        i0 = self.product.index[initial]
        self._trace = [i0]  # FTS nodes visited, to replay the run when the automaton changes
        self._start = i0 * self.product.n_q + self.product.aut.initial
        self._changes = 0
        self._optimise(initial=True)

    # ---- modes ----------------------------------------------------------------------------------
    def _set_mode(self, k: int) -> None:
        self._mode_k = k
        self.product = IncrementalProduct(self.fts, self._factories[k](), lazy=self.method == "on-the-fly")

    @property
    def mode(self) -> str:
        return self.product.aut.kind

    def _replay(self) -> np.ndarray:
        """Product states the visited trace can be in now, under the current automaton and labels."""
        p = self.product
        states = self._trace[0] * p.n_q + p.aut.initial
        for i, j in zip(self._trace, self._trace[1:]):
            states = self._step_states(states, j)
            if states.shape[0] == 0:
                break
        return states

    def _step_states(self, states: np.ndarray, j: int) -> np.ndarray:
        """The states after moving from ``states`` (one FTS node) to node ``j``, whether or not the
        belief has that passage: the automaton reads the label of the node left."""
        p = self.product
        out = set()
        for s in states.tolist():
            i, q = divmod(int(s), p.n_q)
            col = p.aut.column(p.label(i))
            e = np.flatnonzero((p.aut.q_src == q) & np.isfinite(col))
            out.update((j * p.n_q + p.aut.q_dst[e]).tolist())
        return np.asarray(sorted(out), dtype=np.int64)

    # ---- searches -------------------------------------------------------------------------------
    def _optimise(self, initial: bool = False) -> None:
        """The optimal search on the whole product from the current states (falling back to the
        relaxed / safety-ensured product when the task is infeasible on the belief)."""
        while True:
            lasso = None
            if self._start.shape[0]:
                try:
                    lasso = optimal_lasso(self.product.product(self._start), gamma=self.gamma)
                except InfeasibleTaskError as exc:
                    err = exc
            else:
                err = InfeasibleTaskError("the run so far already violates the task on the belief")
            if lasso is not None:
                break
            if self._mode_k + 1 >= len(self._factories):
                where = self.product.nodes[self._trace[-1]]
                raise InfeasibleTaskError(
                    f"task {self.task_text} has no plan on the current belief from {where!r} "
                    f"({self.mode} product): {err}; hard constraints are never relaxed (Thm. 3.3)") from err
            self._set_mode(self._mode_k + 1)
            self._start = self._replay()
        self._pre, self._cyc = [int(x) for x in lasso.prefix], [int(x) for x in lasso.suffix]
        self._changes = 0
        self._last_opt = self.clock()
        if not initial:
            self.stats["reoptimisations"] += 1
        self._adopt()

    def _adopt(self) -> None:
        self.plan = self._make_plan()
        self.history.append((float(self.clock() - self._t0), float(self.plan.cost)))

    def _make_plan(self) -> Plan:
        p = self.product
        node = p.nodes
        rs = p.aut.run_state

        def sums(seq):
            motion = dist = 0.0
            for s, t in zip(seq, seq[1:]):
                e = p.edge(s, t)
                if e is None:  # pragma: no cover - a run is always checked before it is adopted
                    raise RuntimeError(f"internal error: the run uses a missing product edge {s} -> {t}")
                motion += p.motion(s, t)
                dist += e[1]
            return motion, dist

        pm, pd = sums(self._pre)
        sm, sd = sums(self._cyc)
        a = p.aut.alpha
        pre_cost, suf_cost = pm + a * pd, sm + a * sd
        plan = Plan(prefix=[node[s // p.n_q] for s in self._pre], suffix=[node[s // p.n_q] for s in self._cyc[1:]],
                    prefix_run=[(node[s // p.n_q], rs(s % p.n_q)) for s in self._pre],
                    suffix_run=[(node[s // p.n_q], rs(s % p.n_q)) for s in self._cyc[1:]],
                    prefix_cost=pre_cost, suffix_cost=suf_cost, cost=pre_cost + self.gamma * suf_cost,
                    gamma=self.gamma, stats={"planner": "online", "mode": p.aut.kind})
        if p.aut.kind != "exact":
            plan.cost_tau = pm + self.gamma * sm
            plan.dist_phi = pd + self.gamma * sd
            plan.alpha = self.alpha
        return plan

    # ---- the public loop ------------------------------------------------------------------------
    def observe(self, sense: Sense) -> Revision:
        """Take a report in (Alg. 11), adjust the product (Alg. 4 line 5), check the run
        (Alg. 12), revise it locally (Alg. 14) or re-optimise (Alg. 17 lines 13-15)."""
        t0 = time.perf_counter()
        sense = getattr(sense, "sense", sense)  # a Reply (eq. 4.8) carries its Sense
        self.stats["observes"] += 1
        changed = False
        if sense:
            trans, labels = update_fts(self.fts, sense)
            if self.belief is not None:
                self.belief.apply(sense)
            changed = bool(trans or labels)
            if changed:
                touched = corresponding_states(self.product, {u for u, _ in trans} | set(labels))
                self.stats["blocks_rebuilt"] += self.product.update(np.unique(touched // self.product.n_q).tolist())
                self._changes += 1
                self.stats["changes"] += 1
        check = validate_run(self.product, self._pre, self._cyc) if changed else RunCheck()
        due = self._changes >= self.n_call or (self._changes > 0 and self.clock() - self._last_opt >= self.t_call)
        revised = reopt = False
        if due:
            self._optimise()
            reopt = True
        elif not check.valid:
            fixed = revise(self.product, self._pre, self._cyc, gamma=self.gamma)
            if fixed is None:
                self.stats["failed_revisions"] += 1
                self._optimise()
                reopt = True
            else:
                self._pre, self._cyc = fixed
                self.stats["revisions"] += 1
                revised = True
                self._adopt()
        elif changed:  # still valid; weights (relaxed / safety products) may have changed
            self.plan = self._make_plan()
        return Revision(changed, check.valid, revised, reopt, time.perf_counter() - t0, float(self.plan.cost))

    def next_goal(self) -> Hashable:
        """The FTS node (region) the robot should go to next; the current one for a stay."""
        s = self._pre[1] if len(self._pre) > 1 else self._cyc[1]
        return self.product.nodes[s // self.product.n_q]

    @property
    def current(self) -> Hashable:
        """The FTS node the run is at."""
        return self.product.nodes[self._pre[0] // self.product.n_q]

    def advance(self, region: Hashable) -> None:
        """The robot completed a move to ``region`` (``region`` = the current node: a stay).

        On the plan, the run moves one step. Off the plan (a region the plan did not go to next),
        the automaton reads the label left and the optimal search runs from the states reached.
        """
        if region not in self.product.index:
            raise UnknownNameError(f"region {region!r} is not a node of the believed FTS")
        j = self.product.index[region]
        if region == self.next_goal():
            self._pre = self._pre[1:] if len(self._pre) > 1 else self._cyc[1:]
            self._start = np.asarray([self._pre[0]], dtype=np.int64)
            self._trace.append(j)
            return
        self._start = self._step_states(self._start, j)
        self._trace.append(j)
        self._optimise()
