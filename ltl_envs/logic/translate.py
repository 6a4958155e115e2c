"""LTL -> Büchi translation in-process, after Gastin & Oddoux [1] (thesis Def. 2.4 to Def. 2.6).

The pipeline is the paper's: the formula is put in negation normal form and rewritten
(:func:`~.simplify.simplify`), translated into a very weak alternating automaton whose
states are the formula, its ``U``/``R`` subformulas and the operands of its ``X``
(:mod:`._vwaa`), then into a generalized Büchi
automaton with one acceptance set per ``U`` subformula built on the fly from the initial
state, then degeneralised into a state-based Büchi automaton (:mod:`._tgba`), each stage with
the paper's simplifications. The result is then reduced further than ltl2ba does
(:mod:`._reduce`): per-SCC degeneralisation counters, trimming of unreachable and dead
states, and direct-simulation quotienting with little-brother edge removal. Last, a
deterministic automaton of the same language is looked for (:mod:`._determinize`: one target
per letter, subset and breakpoint constructions, each proven language-equivalent before it is
used, minimised) and kept when it has no more states (``deterministic=False``: fewer). On the
vendored corpus (``benchmarks/data/ltl_corpus.tsv``) no automaton has more states than ltl2ba's,
and in total they have 580 states where Spot 2.13's state-based ``"BA"`` has 562, deterministic
on all 75 formulas where Spot's is; see ``python -m benchmarks translate --vs spot``.

References
----------
.. [1] P. Gastin, D. Oddoux, "Fast LTL to Büchi Automata Translation", CAV 2001,
       LNCS 2102, pp. 53-65.
"""

from __future__ import annotations

import time

from ._budget import DEFAULT_MAX_STATES, DEFAULT_TIMEOUT, Budget, budget as _budget, current as _current_budget
from ..errors import ParameterError, ResourceLimitError
from .buchi import Buchi, ltl2ba_state_names
from .formula import Formula
from .guards import TRUE_GUARD, is_tautology, simplify_guard
from .simplify import clear_caches as _clear_simplify_caches, simplify as _simplify_formula
from ._determinize import determinize
from ._reduce import reduce_buchi, trim
from ._tgba import build_tgba, degeneralize
from ._vwaa import build_vwaa

__all__ = ["translate", "check_backend", "BACKENDS", "DEFAULT_MAX_STATES", "DEFAULT_TIMEOUT"]

BACKENDS = ("own", "spot")
"""Values of ``translate(..., backend=)``: ``"own"`` (this module, the default) and ``"spot"``
(Spot's ``translate(f, "BA", "small", "high")``, extra ``ltl-envs[spot]``; :mod:`.spot_backend`)."""



def check_backend(backend: object, name: str = "backend") -> str:
    """``backend`` if it is one of :data:`BACKENDS`, else a :class:`~ltl_envs.errors.ParameterError`
    naming the argument ``name`` (``translator`` in the envs and planners).

    >>> check_backend("spot", "translator")
    'spot'
    """
    if not isinstance(backend, str) or backend not in BACKENDS:
        raise ParameterError(f"{name} must be one of {', '.join(map(repr, BACKENDS))}, got {backend!r}")
    return backend


_BY_INPUT: dict[tuple[object, bool, bool, str], Buchi] = {}
_BY_FORMULA: dict[tuple[Formula, tuple[str, ...], str, bool], tuple] = {}
_CACHE_LIMIT = 4096


def translate(formula: str | Formula, *, backend: str = "own", simplify: bool = True,
              deterministic: bool = True, max_states: int | None = None,
              timeout: float | None = None) -> Buchi:
    """Translate an LTL formula into a state-based Büchi automaton.

    Parameters
    ----------
    formula : str or Formula
        Text in Spot or ltl2ba (Spin) syntax, or a parsed formula.
    backend : {"own", "spot"}
        ``"own"`` (default): the in-process translator of this module, so results never
        depend on what happens to be installed. ``"spot"``: Spot's ``translate(f, "BA",
        "small", "high")`` (needs the extra ``ltl-envs[spot]``), read through our HOA reader
        into the same ``Buchi`` (same ``ap``, initial state 0, same budgets, errors and
        caching, keyed by backend); see :mod:`.spot_backend`.
    simplify : bool
        Rewrite the formula first (:func:`~.simplify.simplify`); the automaton reductions
        are always applied. The ``"spot"`` backend is given the parsed formula and always
        applies Spot's own rewriting.
    deterministic : bool
        Own backend: use a deterministic automaton of the language when one with no more
        states than the reduced automaton is found within the budget (default True;
        :mod:`._determinize`, every candidate proven equivalent first: L(D) ⊆ L(A) by emptiness
        of D × A(¬φ) or by construction, L(A) ⊆ L(D) by the emptiness of A × D's co-Büchi
        complement). Monitors then track one state, exactly. ``False``: only when it is
        strictly smaller, so the guards of automata that do not shrink stay as they were (the
        planners use this: plan costs depend on the automaton, see
        :func:`planners.plans.to_buchi`). Ignored by ``"spot"``.
    max_states : int, optional
        Most states any construction stage (alternating, generalized Büchi, Büchi) may
        build, and ``32 * max_states`` transitions; default :data:`DEFAULT_MAX_STATES`
        (20,000; the corpus needs at most a few hundred).
    timeout : float, optional
        Seconds before the translation gives up; default :data:`DEFAULT_TIMEOUT` (10 s).
        Both are checked inside the construction loops, so memory stays proportional to the
        states built. A cached result is returned whatever the (valid) budget; a refused
        translation is not cached.

    Returns
    -------
    Buchi
        ``ap`` are the sorted propositions of the input formula (also those the rewriting
        removes), ``formula`` the ``str`` of the input formula, state names as ltl2ba
        prints them (``T0_init``, ``accept_S2``, ``T1_S3``, ``accept_all``). A valid
        formula the rewriting misses (e.g. ``F (a -> G a)``) is recognised by translating its
        negation (exactly: its automaton is empty) whenever the automaton has at most 64 states
        and a complete initial state, and becomes the one-state ``true`` automaton. Results are
        cached per input and per rewritten formula; the automaton is immutable, so sharing
        it is safe.

    Raises
    ------
    LtlSyntaxError
        When ``formula`` is text that does not parse.
    ParameterError
        When the formula is nested deeper than :data:`.formula.MAX_DEPTH`, a budget
        keyword is not positive, or ``backend`` is not one of :data:`BACKENDS`.
    MissingDependencyError
        ``backend="spot"`` without Spot's Python bindings (``pip install "ltl-envs[spot]"``).
    ResourceLimitError
        When a budget is exceeded; ``limit`` is ``"max_states"`` or ``"timeout"``.

    Notes
    -----
    Stages: NNF + rewriting -> VWAA -> generalized Büchi (transition-based) -> Büchi
    (state-based) -> simulation-based reduction; see the module docstring.

    Examples
    --------
    >>> a = translate("F goal")
    >>> a
    Buchi(states=2, ap=('goal',), accepting={1}, deterministic=True)
    >>> a.names
    ('T0_init', 'accept_all')
    >>> a.accepts([set()], [{"goal"}]), a.accepts([], [set()])
    (True, False)
    """
    check_backend(backend, "translate: backend")
    Budget("translate", max_states, timeout)  # a bad budget is an error even when the result is cached
    own = backend == "own"
    key = (formula, simplify if own else True, bool(deterministic) and own, backend)
    hit = _BY_INPUT.get(key)
    if hit is not None:
        return hit
    with _budget("translate", max_states, timeout):
        return _translate(formula, simplify, key, backend, key[2])


def _translate(formula: str | Formula, simplify: bool, key, backend: str = "own",
               deterministic: bool = False) -> Buchi:
    if isinstance(formula, Formula):
        f = formula
    else:
        from .parse import parse

        f = parse(formula)
    f.check_depth("translate()")
    ap = tuple(sorted(f.props))
    if backend == "spot":
        from .spot_backend import translate_spot

        g, run = f, translate_spot
    else:
        g = _simplify_formula(f) if simplify else f.nnf()

        def run(g, ap):
            return _translate_nnf(g, ap, deterministic)
    core = _BY_FORMULA.get((g, ap, backend, deterministic))
    if core is None:
        core = run(g, ap)
        if len(_BY_FORMULA) >= _CACHE_LIMIT:
            _BY_FORMULA.clear()
        _BY_FORMULA[(g, ap, backend, deterministic)] = core
    edges, initial, accepting, names = core
    out = Buchi(ap, edges, initial, accepting, names=names, formula=str(f))
    if len(_BY_INPUT) >= _CACHE_LIMIT:
        _BY_INPUT.clear()
    _BY_INPUT[key] = out
    return out


def cache_clear() -> None:
    """Forget every cached translation, the parser's, the rewriting and the guard minimisation
    caches, and what the interned formula nodes memoise (NNF, negation, text, sort keys); for
    benchmarks, so that a timed call translates afresh, as cold as a first call (only the
    interning of the nodes stays: identity is equality for formulas)."""
    from .formula import _forget_memos
    from .guards import _SIMPLIFIED
    from .parse import _parse_cached

    _BY_INPUT.clear()
    _BY_FORMULA.clear()
    _parse_cached.cache_clear()
    _clear_simplify_caches()
    _SIMPLIFIED.clear()
    _forget_memos()


translate.cache_clear = cache_clear  # type: ignore[attr-defined]  # like functools caches


_VARIANT_LIMIT = (40, 400)  # variants are compared up to 40 BA states and 400 TGBA transitions


def _translate_nnf(g: Formula, ap: tuple[str, ...], deterministic: bool = False) -> tuple:
    """``(edges, initial, accepting, names)`` of the reduced Büchi automaton of NNF ``g``.

    Small automata (see ``_VARIANT_LIMIT``) are degeneralised with every counter order and
    entry level of :func:`._tgba.degeneralize` that can make a difference, and the smallest
    reduced result (states, then cubes) is kept.
    """
    tgba = build_tgba(build_vwaa(g, ap))
    best, n_raw, counters = _to_buchi(tgba, True, True)
    small = n_raw <= _VARIANT_LIMIT[0] and sum(len(ts) for ts in tgba.trans) <= _VARIANT_LIMIT[1]
    if small and counters and best[0][0] > 1:
        others = [(True, False)] if counters == 1 else [(False, True), (True, False), (False, False)]
        for reverse, enter in others:
            best = min(best, _to_buchi(tgba, reverse, enter)[0], key=lambda b: b[0])
    _, guards, acc, levels = best
    memo: list = []

    def negation():  # A(!g), built at most once per translation (validity and determinisation)
        if not memo:
            memo.append(_negation(g, ap))
        return memo[0]

    if len(guards) > 1 and _may_be_universal(guards) and (neg := negation()) is not None and not any(neg[1]):
        guards, acc, levels = [[(0, TRUE_GUARD)]], [True], [0]
    elif len(guards) > 1 and not _is_deterministic(guards):
        most = len(guards) if deterministic else len(guards) - 1
        det = _deterministic(guards, acc, negation, most, deterministic)
        if det is not None and len(det[0]) <= most:
            guards, acc = det
            levels = [0] * len(guards)
    return guards, (0,), tuple(q for q in range(len(acc)) if acc[q]), ltl2ba_state_names(guards, acc, levels)


_VALIDITY_CHECK_STATES = 64  # larger automata are not checked for validity


def _may_be_universal(guards) -> bool:
    """Cheap necessary condition for the initial state to accept every word: the automaton has
    at most ``_VALIDITY_CHECK_STATES`` states and its initial state is complete. The exact test
    is then the emptiness of the negation's automaton (:func:`_negation`), which the
    determinisation needs anyway, so it is built once per translation."""
    return len(guards) <= _VALIDITY_CHECK_STATES and is_tautology(tuple(c for _, gd in guards[0] for c in gd))


def _is_deterministic(guards) -> bool:
    for out in guards:
        cubes = [(i, c) for i, (_, gd) in enumerate(out) for c in gd]
        for x in range(len(cubes)):
            i, (pa, na) = cubes[x]
            for j, (pb, nb) in cubes[x + 1:]:
                if i != j and not (pa & nb or na & pb):
                    return False
    return True


def _negation(g: Formula, ap: tuple[str, ...]):
    """The trimmed, unreduced Büchi automaton of ``!g`` as ``(edges, accepting)``, for the
    validity test (``g`` is valid iff it has no accepting state) and the determinisation's
    exactness check; built under a budget of its own (the translation's
    ``max_states`` and remaining time), None when that budget or the depth limit refuses it."""
    outer = _current_budget()
    left = outer.deadline - time.monotonic()
    if left <= 0:
        return None
    try:
        with _budget("translate", outer.max_states, min(left, outer.timeout)):
            neg = _simplify_formula(g.negate())
            raw, acc, _, _ = degeneralize(build_tgba(build_vwaa(neg, ap)))
            raw, acc, _ = trim(raw, acc)
    except (ResourceLimitError, ParameterError):
        return None
    return [list(out.items()) for out in raw], acc


def _deterministic(guards, acc, negation, max_states: int, same_size: bool):
    """A deterministic automaton of the same language (:mod:`._determinize`), reduced, or None."""
    det = determinize(guards, acc, negation, max_states, same_size)
    if det is None:
        return None
    raw = [{t: list(gd) for t, gd in out} for out in det[0]]
    edges, d_acc, _ = reduce_buchi(raw, det[1])
    return [[(t, simplify_guard(c)) for t, c in sorted(out.items())] for out in edges], d_acc


def _to_buchi(tgba, reverse: bool, enter: bool):
    """Degeneralise and reduce: ``((size, guards, accepting, levels), raw states, counters)``."""
    raw, acc, levels, counters = degeneralize(tgba, reverse=reverse, enter_accepting=enter)
    edges, acc, old = reduce_buchi(raw, acc)
    guards = [[(t, simplify_guard(c)) for t, c in sorted(out.items())] for out in edges]
    size = (len(guards), sum(len(gd) for out in guards for _, gd in out))
    return (size, guards, acc, [levels[q] for q in old]), len(raw), counters
