"""The online planner: plan revision on a partially-known workspace (thesis Sec. 3.3, Alg. 11-14 and 17).

The robot plans on its *belief* (the believed FTS: labels and passages) and revises the plan as it
senses (:class:`ltl_envs.world.knowledge.Sense`, eq. 3.17):

1. :func:`~planners.online.update.update_fts` (Alg. 11, UpdaT) folds a report into the believed FTS and returns the
   changed transitions Π̃ and the changed labels Π̂;
2. the product is adjusted in place: only the product states of the FTS nodes whose label or
   out-edges changed (:func:`~planners.online.repair.corresponding_states`, Alg. 13) get their edges recomputed
   (Alg. 4 line 5; :class:`planners.online.product.IncrementalProduct`);
3. :func:`~planners.online.repair.validate_run` (Alg. 12) finds the invalid and unsafe transitions of the current run and
   :func:`~planners.online.repair.revise` (Alg. 14) repairs them locally with bridges to later states of the run;
4. after ``n_call`` reports that changed the belief, or ``t_call`` seconds, since the last optimal
   search, it is run again on the whole product (Alg. 17 lines 13-15); so is a failed revision.

:class:`OnlinePlanner` holds the belief, the product and the run, and is what agents drive:
``observe(sense) -> Revision``, ``next_goal()``, ``advance(region)``.

Tasks: a formula is planned in the exact product (Def. 2.9). When it becomes infeasible on the
belief, the planner switches (:func:`~planners.online.tasks.task_modes`) to the least-violating plan: the formula's top-level invariants
``[] φ`` (φ propositional, e.g. ``[]!a4``) are its hard part and the rest its soft part, planned in
the safety-ensured product (Def. 3.4), which never violates the hard part (Thm. 3.3); without
invariants, the relaxed product (Def. 3.1). A :class:`~ltl_envs.scenarios.TaskSpec` with
``hard``/``soft`` is planned in the safety-ensured product from the start, as
``planners.plan(fts, hard=..., soft=..., alpha=...)`` does. A hard part the belief makes
unsatisfiable is an :class:`~ltl_envs.errors.InfeasibleTaskError`.
"""

from __future__ import annotations

import math
import numbers
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Hashable

import networkx as nx
import numpy as np

from ltl_envs.errors import InfeasibleTaskError, ParameterError, UnknownNameError
from ltl_envs.world.knowledge import Belief, Sense

from ..fts import edge_weight
from ..validation import check_alpha, check_budgets, check_calls, check_gamma, check_method, check_translator
from ..plans import Plan
from ..search import optimal_lasso
from .product import IncrementalProduct
from .repair import RunCheck, revise, validate_run
from .tasks import task_modes
from .update import update_fts

__all__ = ["OnlinePlanner", "Revision"]


@dataclass
class Revision:
    """What one :meth:`OnlinePlanner.observe` did.

    ``changed``: the report changed the believed FTS; ``valid``: the run was still valid in the
    adjusted product (before any repair); ``revised``: a local revision (Alg. 14) was adopted;
    ``reoptimised``: the optimal search ran again (the N_call/T_call rule of Alg. 17, or a failed
    revision); ``seconds``: wall time of the whole call; ``cost``: total cost of the plan now;
    ``phases``: wall seconds per phase of the call: ``update`` (Alg. 11 on the FTS and the
    belief), ``product`` (CorProd and the block rebuild, Alg. 13 / Alg. 4 line 5), ``validate``
    (Alg. 12), ``repair`` (Alg. 14, or the optimal search), ``adopt`` (the new run's step weights
    and the history entry).
    """

    changed: bool
    valid: bool
    revised: bool
    reoptimised: bool
    seconds: float
    cost: float
    phases: dict = field(default_factory=dict)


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
        Re-run the optimal search after ``n_call`` reports that changed the belief, or at the
        first report ``t_call`` seconds (of ``clock``) after the last optimal search if anything
        changed since (Alg. 17 lines 13-15).
    method : {"full", "on-the-fly"}
        Build every product block up front (Alg. 1) or only those of nodes a search reaches (Alg. 4).
    clock : callable
        Time source in seconds (inject one for deterministic tests).
    max_states, timeout : int, float, optional
        Budgets of the LTL translation (:func:`ltl_envs.logic.translate`; None: its defaults).
    translator : {"own", "spot"}
        The translation backend (:func:`planners.plan`'s ``translator``).

    Raises
    ------
    ParameterError
        A parameter of the wrong type or out of range (the message names it).
    UnknownNameError
        ``initial`` is not a node of the belief.
    InfeasibleTaskError
        The task (its hard part) has no plan on the initial belief.

    Attributes
    ----------
    plan : Plan
        The current plan: the rest of the run from the robot's current product state (its
        prefix starts there; its cost is what remains).
    history : list of (float, float)
        ``(seconds since construction, plan.cost)``, one entry per adopted plan (a revision or
        an optimal search) and per report that changes the current run's cost without changing
        the run (relaxed / safety product: a report changed its Dist weights).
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
                 timeout: float | None = None, translator: str = "own") -> None:
        self.alpha = check_alpha(alpha)
        self.gamma = check_gamma(gamma)
        self.method = check_method(method)
        n_call, t_call = check_calls(n_call, t_call)
        if not callable(clock):
            raise ParameterError(f"clock must be a callable returning seconds, got {clock!r}")
        check_budgets(max_states, timeout)
        translator = check_translator(translator)
        self.n_call, self.t_call, self.clock = int(n_call), t_call, clock
        if isinstance(belief, Belief):
            self.belief: Belief | None = belief.copy()
            self.fts = self.belief.region_graph()
        elif isinstance(belief, nx.DiGraph):
            self.belief = None
            self.fts = belief.copy()
        else:
            raise ParameterError(f"belief must be a Belief or a networkx.DiGraph, got {type(belief).__name__}")
        if initial not in self.fts:
            raise UnknownNameError(f"initial node {initial!r} is not a node of the believed FTS")
        for u, v, w in self.fts.edges(data="weight"):
            edge_weight(u, v, w)  # the planners' one weight check (ParameterError naming the edge)
        self._factories, self.task_text = task_modes(task, self.alpha, {"max_states": max_states, "timeout": timeout,
                                                                       "translator": translator})
        self._mode_k = 0
        self._t0 = self._now()
        self.history: list[tuple[float, float]] = []
        self.stats = {"observes": 0, "changes": 0, "revisions": 0, "reoptimisations": 0,
                      "failed_revisions": 0, "blocks_rebuilt": 0}
        self._set_mode(0)
        i0 = self.product.index[initial]
        self._trace = [i0]  # FTS nodes visited and the believed labels read leaving them, to replay
        self._read: list[frozenset] = []  # the run when the automaton changes
        self._start = i0 * self.product.n_q + self.product.aut.initial
        self._changes = 0
        self._plan: Plan | None = None
        self._optimise(initial=True)

    # ---- modes ----------------------------------------------------------------------------------
    def _set_mode(self, k: int) -> None:
        self._mode_k = k
        self.product = IncrementalProduct(self.fts, self._factories[k](), lazy=self.method == "on-the-fly")

    @property
    def mode(self) -> str:
        return self.product.aut.kind

    def _replay(self) -> np.ndarray:
        """Product states the visited trace can be in now under the current automaton, reading the
        labels the robot believed when it left each node."""
        p = self.product
        states = self._trace[0] * p.n_q + p.aut.initial
        for j, label in zip(self._trace[1:], self._read):
            states = self._step_states(states, j, label)
            if states.shape[0] == 0:
                break
        return states

    def _step_states(self, states: np.ndarray, j: int, label: frozenset) -> np.ndarray:
        """The states after moving from ``states`` (one FTS node) to node ``j``, whether or not the
        belief has that passage: the automaton reads ``label``, that of the node left."""
        p = self.product
        out = set()
        col = p.aut.column(label)
        for s in states.tolist():
            q = int(s) % p.n_q
            e = np.flatnonzero((p.aut.q_src == q) & np.isfinite(col))
            out.update((j * p.n_q + p.aut.q_dst[e]).tolist())
        return np.asarray(sorted(out), dtype=np.int64)

    # ---- searches -------------------------------------------------------------------------------
    def _now(self) -> float:
        """``clock()`` as a float, or ParameterError when the clock gives no finite number of seconds."""
        t = self.clock()
        if isinstance(t, (bool, np.bool_)) or not isinstance(t, numbers.Real) or not math.isfinite(float(t)):
            raise ParameterError(f"clock() must return a finite number of seconds, got {type(t).__name__} {t!r:.40} "
                                 f"from {self.clock!r:.60}")
        return float(t)

    def _optimise(self, initial: bool = False, now: float | None = None) -> None:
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
        self._set_run([int(x) for x in lasso.prefix], [int(x) for x in lasso.suffix])
        self._changes = 0
        self._last_opt = self._now() if now is None else now
        if not initial:
            self.stats["reoptimisations"] += 1
        self._adopt(now)

    @property
    def plan(self) -> Plan:
        """The current plan: the rest of the run from the robot's current product state."""
        if self._plan is None:
            self._plan = self._make_plan()
        return self._plan

    def _adopt(self, now: float | None = None) -> None:
        self.history.append(((self._now() if now is None else now) - self._t0, float(self._cost())))

    def _set_run(self, pre: list[int], cyc: list[int], changed: set | None = None) -> None:
        """Adopt the run ``(pre, cyc)`` and record the (weight, motion, Dist) of each step.

        ``changed``: after a report, the FTS nodes whose rows it changed; the steps shared with the
        old run that leave other nodes keep their (weight, motion, Dist) (:meth:`_reweigh`): a
        product edge's weight, motion and Dist depend only on the node left's label and out-edges
        (Def. 2.9, 3.1, 3.4), so this holds in every product."""
        if changed is not None:
            self._pre_w = self._reweigh(pre, self._pre, self._pre_w, changed)
            self._cyc_w = self._reweigh(cyc, self._cyc, self._cyc_w, changed)
        else:
            self._pre_w, self._cyc_w = self._step_weights(pre), self._step_weights(cyc)
        self._pre, self._cyc = pre, cyc
        self._pre_c, self._cyc_c = [x[0] for x in self._pre_w], [x[0] for x in self._cyc_w]
        self._plan = None

    def _step_weights(self, seq: list[int]) -> list[tuple[float, float, float]]:
        p = self.product
        exact = p.aut.kind == "exact"
        out = []
        for s, t in zip(seq, seq[1:]):
            e = p.edge(s, t)
            if e is None:  # pragma: no cover - a run is always checked before it is adopted
                raise RuntimeError(f"internal error: the run uses a missing product edge {s} -> {t}")
            out.append((e[0], e[0], 0.0) if exact else (e[0], p.motion(s, t), e[1]))
        return out

    def _reweigh(self, new: list[int], old: list[int], old_w: list, changed: set) -> list:
        """Step weights of ``new``, reusing those of the steps it shares with ``old`` at either
        end that leave a node outside ``changed`` (their product rows, hence weights, are as
        they were); only the bridged middle is looked up again."""
        n, o, n_q = len(new), len(old), self.product.n_q
        h = 0
        while h < min(n, o) and new[h] == old[h]:
            h += 1
        t = 0
        while t < min(n, o) - h and new[n - 1 - t] == old[o - 1 - t]:
            t += 1
        out = []
        for k in range(n - 1):
            j = k if k + 1 < h else k - n + o if k >= n - t else -1
            if j >= 0 and new[k] // n_q not in changed:
                out.append(old_w[j])
            else:
                out.extend(self._step_weights(new[k:k + 2]))
        return out

    def _cost(self) -> float:
        return sum(self._pre_c) + self.gamma * sum(self._cyc_c)

    def _make_plan(self) -> Plan:
        p = self.product
        node = p.nodes
        rs = p.aut.run_state

        pre_cost, suf_cost = sum(self._pre_c), sum(self._cyc_c)
        pm, pd = (sum(x[1] for x in self._pre_w), sum(x[2] for x in self._pre_w))
        sm, sd = (sum(x[1] for x in self._cyc_w), sum(x[2] for x in self._cyc_w))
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
        (Alg. 12), revise it locally (Alg. 14) or re-optimise (Alg. 17 lines 13-15).

        ``sense`` is a :class:`Sense` (an empty one for "nothing new": the T_call rule still
        applies) or an object carrying one in ``.sense`` (a ``Reply``, eq. 4.8). A new plan, or
        the same run at a new cost (Dist weights changed in the relaxed / safety product), is
        recorded in :attr:`history`."""
        t0 = time.perf_counter()
        report = getattr(sense, "sense", sense)  # a Reply (eq. 4.8) carries its Sense
        if not isinstance(report, Sense):
            what = type(sense).__name__ if report is sense else \
                f"{type(sense).__name__} whose .sense is a {type(report).__name__}"
            raise ParameterError(f"observe(sense): sense must be a Sense (eq. 3.17) or an object with a "
                                 f".sense (a Reply), got a {what}")
        sense = report
        now = self._now()  # the clock read before anything changes: a refused observe changes nothing
        changed = False
        clock = time.perf_counter
        t1 = t2 = clock()
        if sense:
            trans, labels = update_fts(self.fts, sense)  # checks the whole report before writing any of it
            if self.belief is not None:
                self.belief.apply(sense)  # same regions as the FTS, already checked
            changed = bool(trans or labels)
            t1 = t2 = clock()
            if changed:
                index = self.product.index  # CorProd (Alg. 13): the <π, q> (all q) of these nodes
                nodes = sorted({index[u] for u, _ in trans} | {index[u] for u in labels})
                self.stats["blocks_rebuilt"] += self.product.update(nodes)
                self._changes += 1
                self.stats["changes"] += 1
                t2 = clock()
        check = validate_run(self.product, self._pre, self._cyc, nodes) if changed else RunCheck()
        t3 = t4 = clock()
        self.stats["observes"] += 1
        due = self._changes >= self.n_call or (self._changes > 0 and now - self._last_opt >= self.t_call)
        revised = reopt = False
        if due:
            self._optimise(now=now)
            reopt = True
            t4 = clock()
        elif not check.valid:
            fixed = revise(self.product, self._pre, self._cyc, changed=nodes)
            t4 = clock()
            if fixed is None:
                self.stats["failed_revisions"] += 1
                self._optimise(now=now)
                reopt = True
                t4 = clock()
            else:
                self._set_run(*fixed, changed=set(nodes))
                self.stats["revisions"] += 1
                revised = True
                self._adopt(now)
        elif changed and self.mode != "exact":  # still valid; Dist weights may have changed
            before = self._cost()
            self._set_run(self._pre, self._cyc, changed=set(nodes))
            if self._cost() != before:  # the same run at a new cost: history records it (Fig. 4.9)
                self._adopt(now)
        t5 = clock()
        return Revision(changed, check.valid, revised, reopt, t5 - t0, float(self._cost()),
                        {"update": t1 - t0, "product": t2 - t1, "validate": t3 - t2, "repair": t4 - t3,
                         "adopt": t5 - t4})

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
        try:
            j = self.product.index[region]
        except (KeyError, TypeError):  # TypeError: unhashable
            raise UnknownNameError(f"advance(region): region {region!r} is not a node of the believed FTS") from None
        left = self.product.label(self._pre[0] // self.product.n_q)
        if region == self.next_goal():
            if len(self._pre) > 1:
                self._pre, self._pre_w, self._pre_c = self._pre[1:], self._pre_w[1:], self._pre_c[1:]
            else:
                self._pre, self._pre_w, self._pre_c = self._cyc[1:], self._cyc_w[1:], self._cyc_c[1:]
            self._plan = None
            self._start = np.asarray([self._pre[0]], dtype=np.int64)
            self._trace.append(j)
            self._read.append(left)
            return
        self._start = self._step_states(self._start, j, left)
        self._trace.append(j)
        self._read.append(left)
        self._optimise()
