"""What every planner shares: the :class:`Plan`, the task and FTS inputs, and lasso → Plan assembly.

The exact planner (:func:`planners.plan` in :mod:`planners.planning`, Alg. 1/4), the relaxed
planner (:mod:`planners.relaxed`, Sec. 3.2) and the hard/soft planner (:mod:`planners.hardsoft`,
Sec. 3.3) all import from here, and nothing here imports them, so the modules form no cycle:

- :class:`Plan` (eq. 2.10) and :data:`TaskLike`;
- :func:`to_buchi` (a task's automaton within the translation budgets) and :func:`as_compiled`
  (an FTS in CSR form with the given initial nodes);
- :func:`cost_scale`, :func:`scale_weights`, :func:`scale_value`, :func:`unscale_plan`: plan
  costs computed exactly in a power-of-two scaled space when the weights are huge;
- :func:`assemble_plan`: a :class:`Plan` from an optimal lasso of an exact, relaxed or
  safety-ensured product (eq. 3.8-3.9 recomputed from the FTS and the automata).

The argument checks are in :mod:`planners.validation`.

Conventions (eq. 2.10): the robot executes ``prefix`` and then repeats ``suffix`` forever; ``prefix``
runs from the initial node to the node of the accepting product state, ``suffix`` holds the nodes
after it, up to and including it again. The automaton reads each node's label when leaving it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, Callable, Hashable, Iterable, Sequence, Union

import networkx as nx
import numpy as np

from ltl_envs.errors import ParameterError
from ltl_envs.logic.buchi import Buchi
from ltl_envs.logic.formula import Formula

from .fts import CompiledFTS, compile_fts

if TYPE_CHECKING:  # pragma: no cover
    from .product import Product
    from .search import LassoResult

#: what the planners accept as a task: LTL text, a parsed Formula or a ready Büchi automaton
TaskLike = Union[str, Formula, Buchi]

__all__ = ["Plan", "TaskLike", "to_buchi", "as_compiled", "cost_scale", "scale_weights", "scale_value",
           "unscale_cost", "unscale_plan", "assemble_plan"]


@dataclass
class Plan:
    """An optimal lasso plan (thesis eq. 2.10).

    Attributes
    ----------
    prefix : list
        FTS nodes from the initial node up to and including the node of the accepting
        product state.
    suffix : list
        FTS nodes after it, up to and including it again (the robot repeats this forever;
        ``[v]`` for a self-loop at ``v``).
    prefix_run, suffix_run : list of (node, q)
        The product states of the same positions.
    prefix_cost, suffix_cost : float
        Summed edge weights of each part (for relaxed plans: motion + α·Dist).
    cost : float
        ``prefix_cost + gamma * suffix_cost``.
    gamma : float
    stats : dict
        Product sizes (``product_states``, ``product_edges``), times (``translate_s``,
        ``build_s``, ``search_s``), search counters, ``unused_props``.
    cost_tau, dist_phi, relaxed_buchi, alpha :
        Relaxed and hard/soft plans only (eq. 3.8-3.9, Alg. 8); None otherwise.
    """

    prefix: list
    suffix: list
    prefix_run: list
    suffix_run: list
    prefix_cost: float
    suffix_cost: float
    cost: float
    gamma: float
    stats: dict = field(default_factory=dict)
    cost_tau: float | None = None
    dist_phi: float | None = None
    relaxed_buchi: Buchi | None = None
    alpha: float | None = None

    def trace(self, repeats: int = 1) -> list:
        """``prefix`` followed by ``repeats`` copies of ``suffix``."""
        return list(self.prefix) + list(self.suffix) * repeats

    def __str__(self) -> str:
        return (f"prefix {self.prefix} (cost {self.prefix_cost:g})\n"
                f"suffix {self.suffix} (cost {self.suffix_cost:g}, repeated)\n"
                f"cost {self.cost:g} = {self.prefix_cost:g} + {self.gamma:g} * {self.suffix_cost:g}")


# ---- tasks and FTSs --------------------------------------------------------------------------------
def to_buchi(task: TaskLike, *, max_states: int | None = None, timeout: float | None = None,
             translator: str = "own") -> Buchi:
    """The task's Büchi automaton; text and formulas are translated by :func:`ltl_envs.logic.translate`
    with ``backend=translator`` (``"own"`` or ``"spot"``) within its budgets (``None``: its documented
    defaults); a ``Buchi`` is used as it is.

    The own backend runs with ``deterministic=False`` (a deterministic automaton only where it is
    smaller): plan costs are properties of the automaton, not only of its language. The cost of
    eq. 2.10 counts one cycle of the product, and a deterministic automaton may need several
    rounds of the FTS cycle to close one (``F a & G F b`` on one of the random FTSs of
    tests/planners/test_search.py: 2.811 with the 3-state nondeterministic automaton, 3.957 with
    the 3-state deterministic one). The relaxed distance of Def. 3.1 is measured to an edge's
    guard, and a determinised automaton splits guards (``two_agents_v0``'s team plan, thesis
    Example 4.1: cost 108 vs 208). So plans stay those of the thesis's
    automata, and the envs' monitors get the deterministic ones (one tracked state, exact)."""
    if isinstance(task, Buchi):
        return task
    if isinstance(task, (str, Formula)):
        from ltl_envs.logic.translate import translate

        return translate(task, backend=translator, deterministic=False, max_states=max_states, timeout=timeout)
    raise TypeError(f"a task is LTL text, a Formula or a Buchi, got {type(task).__name__}")


def _as_list(cfts: CompiledFTS, initial: Any) -> list:
    try:
        if initial in cfts.index:
            return [initial]
    except TypeError:
        pass
    items = [initial] if isinstance(initial, str) or not isinstance(initial, Iterable) else list(initial)
    for x in items:
        if x not in cfts.index:
            raise ParameterError(f"initial node {x!r} is not a node of the FTS")
    return items


def as_compiled(fts: nx.DiGraph | CompiledFTS, initial: Hashable | Iterable[Hashable] | None) -> CompiledFTS:
    """The CSR form of ``fts`` with ``initial`` as its initial nodes (default: the FTS's own)."""
    if isinstance(fts, CompiledFTS):
        if initial is None:
            return fts
        return replace(fts, initial=np.asarray(sorted({fts.index[x] for x in _as_list(fts, initial)}),
                                               dtype=np.int64))
    if isinstance(fts, nx.DiGraph):
        return compile_fts(fts, initial=initial)
    raise TypeError(f"an FTS is a networkx.DiGraph or a CompiledFTS, got {type(fts).__name__}")


# ---- overflow-safe costs --------------------------------------------------------------------------
def cost_scale(cfts: CompiledFTS | Sequence[CompiledFTS], n_q: int, *, gamma: float, alpha: float | None,
               n_props: int | Sequence[int]) -> int:
    """An exponent ``e`` such that, with ``s = 2**-e``, every lasso cost of the product over ``s·W`` (and ``s·α``) is finite.

    A Dijkstra path of a product visits each of its ``n_fts·n_q`` states at most once, and one
    product edge costs at most ``max W + α·|AP|`` (Dist counts flipped propositions, eq. 3.3), so
    ``(1 + γ)·n_fts·n_q·(max W + α·|AP|)`` bounds every prefix + γ·suffix the search adds up.
    ``e = 0`` whenever that bound is finite (the usual case: costs are computed as given). Scaling
    by a power of two is exact in floating point, so the plan found over ``s·W`` is the plan over
    ``W``; costs are divided by ``s`` afterwards (:func:`unscale_plan`).

    The one scaling rule of every planner: given a sequence of FTSs (the members of a team
    cluster, composed into T_Θ of eq. 4.3, with ``n_props`` per member and ``alpha`` the weight
    of their summed Dist, ``α·max β``), ``n_fts`` is the product of their sizes and ``max W`` the
    sum of their heaviest edges (a joint transition moves every member).

    Raises
    ------
    ParameterError
        If no such scale exists: the weights span more than float64 can hold (the smallest
        positive weight would vanish), or γ alone makes the sums overflow; the message names the
        heaviest edge.
    """
    members = [cfts] if isinstance(cfts, CompiledFTS) else list(cfts)
    props = [n_props] if isinstance(n_props, int) else list(n_props)
    ws = [np.asarray(c.weights, dtype=float) for c in members]
    if not any(w.size for w in ws):
        return 0
    heaviest = [float(w.max()) if w.size else 0.0 for w in ws]
    n_ap = float(sum(max(k, 1) for k in props))
    alpha = 0.0 if alpha is None else float(alpha)
    with np.errstate(over="ignore"):
        w_max = float(np.sum(heaviest))  # inf when the members' heaviest edges overflow together
        a_max = float(np.float64(alpha) * n_ap)
        states = float(np.prod([float(c.n_nodes) for c in members]) * float(max(n_q, 1)))
        bound = float(np.float64(1.0 + gamma) * states * (np.float64(w_max) + a_max))
    if math.isfinite(bound):
        return 0
    m = int(np.argmax(heaviest))
    c, w = members[m], ws[m]
    k = int(np.argmax(w))
    src = int(np.searchsorted(c.indptr, k, side="right") - 1)
    where = f"edge {c.nodes[src]!r} -> {c.nodes[int(c.indices[k])]!r} (weight {heaviest[m]:g})"
    # in log2, computed in a space scaled by 2**-1000 so that no sum overflows
    log2_states = math.fsum(math.log2(max(c.n_nodes, 1)) for c in members) + math.log2(max(n_q, 1))
    log2_rest = math.log2(1.0 + gamma) + log2_states
    if log2_rest > 1000:
        raise ParameterError(
            f"plan costs overflow float64: 1 + gamma={gamma:g} times 2**{log2_states:.0f} product states "
            f"times the heaviest {where} exceeds {np.finfo(float).max:.3g}; use smaller gamma or rescale the weights")
    small = math.fsum(math.ldexp(h, -1000) for h in heaviest) + math.ldexp(alpha, -1000) * n_ap
    log2_w = math.log2(small) + 1000
    # the smallest exponent that brings the bound below 2**1000 (headroom for the sums)
    e = max(1, math.ceil(log2_rest + log2_w + 1.0) - 1000)
    positive = np.concatenate([w[w > 0] for w in ws])
    if positive.size and math.ldexp(float(positive.min()), -e) < np.finfo(float).tiny:
        raise ParameterError(
            f"FTS weights span more than float64's range: the heaviest {where} and the lightest "
            f"positive weight {float(positive.min()):g} cannot both be represented in one cost sum; "
            f"rescale the weights (e.g. divide them all by {heaviest[m]:g})")
    if alpha > 0 and math.ldexp(alpha, -e) < np.finfo(float).tiny:
        raise ParameterError(f"alpha={alpha:g} is negligible next to the heaviest {where}: their costs "
                             f"cannot be summed in float64; rescale the weights or raise alpha")
    return e


def unscale_cost(x: float, e: int, what: str) -> float:
    """``x·2**e`` (a cost of the scaled space of :func:`cost_scale` in the caller's units), or
    ParameterError naming ``what`` when it is more than float64 can hold."""
    try:
        return math.ldexp(float(x), e)
    except OverflowError:
        raise ParameterError(f"{what} costs more than float64 can hold ({np.finfo(float).max:.3g}); "
                             f"rescale the FTS weights") from None


def scale_weights(cfts: CompiledFTS, e: int) -> CompiledFTS:
    """``cfts`` with weights ``W·2**-e`` (exact: only the exponents change)."""
    return cfts if e == 0 else replace(cfts, weights=np.ldexp(np.asarray(cfts.weights, dtype=float), -e))


def scale_value(x: float | None, e: int) -> float | None:
    """``x·2**-e`` (α in the scaled space of :func:`cost_scale`)."""
    return None if x is None else math.ldexp(float(x), -e)


def unscale_plan(p: Plan, e: int, alpha: float | None) -> Plan:
    """The plan of the scaled problem with costs in the caller's units (``e`` from :func:`cost_scale`)."""
    if e == 0:
        return p
    try:
        for name in ("prefix_cost", "suffix_cost", "cost", "cost_tau"):
            v = getattr(p, name)
            if v is not None:
                setattr(p, name, math.ldexp(float(v), e))
    except OverflowError:
        raise ParameterError(f"the optimal plan (prefix {p.prefix}, suffix {p.suffix}) costs more than "
                             f"float64 can hold ({np.finfo(float).max:.3g}); rescale the FTS weights") from None
    p.alpha = alpha if p.alpha is not None else None
    p.stats["cost_scale_exponent"] = e
    return p


# ---- lasso -> Plan --------------------------------------------------------------------------------
@dataclass
class _Part:
    """Sums along a product-state path: motion cost, distance, and the (i, q, q2) steps taken."""

    motion: float
    dist: float
    steps: list


def _walk(cfts: CompiledFTS, path: Sequence[int], n_q: int,
          edge_dist: Callable[[int, int, int], Any] | None) -> _Part:
    motion = dist = 0.0
    steps = []
    for s, t in zip(path, path[1:]):
        i, q = divmod(int(s), n_q)
        j, q2 = divmod(int(t), n_q)
        motion += cfts.weight(i, j)
        if edge_dist is not None:
            d = edge_dist(i, q, q2)
            if d is None or not math.isfinite(d):
                raise RuntimeError(f"the plan uses automaton edge {q} -> {q2} from FTS state "
                                   f"{cfts.nodes[i]!r}, which the product does not allow")
            dist += d
        steps.append((i, q, q2))
    return _Part(motion, dist, steps)


def assemble_plan(cfts: CompiledFTS, product: "Product", lasso: "LassoResult", n_q: int, *, gamma: float,
              stats: dict, alpha: float | None = None,
              edge_dist: Callable[[int, int, int], Any] | None = None,
              run_state: Callable[[int], Any] = int,
              relaxed_of: Callable[[list], Buchi | None] | None = None) -> Plan:
    """A :class:`Plan` from an optimal lasso of an exact, relaxed or safety-ensured product.

    ``prefix`` runs from the initial node to the accepting one (inclusive), ``suffix`` holds the
    nodes after it up to and including it again; runs are ``(node, run_state(q))``. For an exact
    plan (``alpha is None``) the costs are the lasso's. Otherwise the motion cost and the distance
    of every step are recomputed from the FTS and the automata (``edge_dist``), so cost_τ
    (eq. 3.8) and dist_φ (eq. 3.9) do not depend on the product's weights, and checked against
    the lasso's cost.
    """
    pre, cyc = list(lasso.prefix), list(lasso.suffix)
    node = cfts.nodes
    run = lambda xs: [(node[int(x) // n_q], run_state(int(x) % n_q)) for x in xs]  # noqa: E731
    st = dict(stats)
    st.setdefault("method", product.stats.get("method"))
    st.setdefault("product_states", product.stats.get("states"))
    st.setdefault("product_edges", product.stats.get("edges"))
    st.setdefault("build_s", product.stats.get("seconds"))
    st.update({k: v for k, v in (getattr(lasso, "stats", None) or {}).items() if k != "seconds"})
    out = Plan(prefix=[node[int(x) // n_q] for x in pre], suffix=[node[int(x) // n_q] for x in cyc[1:]],
               prefix_run=run(pre), suffix_run=run(cyc[1:]), prefix_cost=float(lasso.prefix_cost),
               suffix_cost=float(lasso.suffix_cost), cost=float(lasso.cost), gamma=gamma, stats=st)
    if alpha is None:
        return out
    p = _walk(cfts, pre, n_q, edge_dist)
    s = _walk(cfts, cyc, n_q, edge_dist)
    cost_tau = p.motion + gamma * s.motion
    dist_phi = p.dist + gamma * s.dist
    cost = cost_tau + alpha * dist_phi
    if not math.isclose(cost, float(lasso.cost), rel_tol=1e-9, abs_tol=1e-9):
        raise RuntimeError(f"internal inconsistency: the lasso's product cost {lasso.cost} differs from "
                           f"cost_tau + alpha * dist_phi = {cost} recomputed from the FTS and automaton")
    out.prefix_cost = p.motion + alpha * p.dist
    out.suffix_cost = s.motion + alpha * s.dist
    out.cost, out.cost_tau, out.dist_phi, out.alpha = cost, cost_tau, dist_phi, alpha
    out.relaxed_buchi = relaxed_of(p.steps + s.steps) if relaxed_of is not None else None
    return out
