"""The ``backend="spot"`` of :func:`~.translate.translate`: Spot's translator, read back as our ``Buchi``.

Spot (the ``spottl`` wheel, extra ``ltl-envs[spot]``) is imported only when this backend is asked
for. The formula goes to Spot as a syntax tree built with Spot's own constructors
(``spot.formula.U`` ...), never as text, so no operator spelling (ltl2ba's ``V``, ``[]``, ``<>``)
and no proposition name (``r1.a``, ``"any text"``) has to survive a round trip through Spot's
parser. Spot's ``translate(f, "BA", "small", "high")`` returns a state-based Büchi automaton; it
is checked to be one, written as HOA by Spot, and read by our HOA reader (:mod:`.hoa`) under the
translation's budget. Its guards are then re-indexed onto the input formula's sorted
propositions (Spot drops the propositions its rewriting removes and orders the rest its own
way) and its states renumbered breadth-first from the initial state, which becomes state 0, as
in the own backend.

Spot cannot be interrupted from Python, so, unless the formula is small (:data:`IN_PROCESS`),
it runs in a forked child process that is killed when the translation's ``timeout`` is up (the same :class:`~ltl_envs.errors.ResourceLimitError`,
``limit="timeout"``, as the own backend); more states than ``max_states`` in its result raise the
own backend's ``limit="max_states"`` error. Small formulas, and every formula without
``os.fork`` (Windows), run Spot in-process, the budget checked on its result.
"""

from __future__ import annotations

import os
import select
import signal
import time
import warnings

from ..errors import LtlEnvsError, MissingDependencyError
from ._budget import current as _current
from .buchi import ltl2ba_state_names
from .formula import FALSE, TRUE, Formula

__all__ = ["spot_module", "to_spot_formula", "spot_translate", "translate_spot", "SPOT_EXTRA", "SPOT_OPTIONS"]

SPOT_EXTRA = "ltl-envs[spot]"

SPOT_OPTIONS = ("BA", "sbacc", "small", "high")
"""Spot's ``translate`` options of this backend: state-based Büchi automata, as small as Spot's
"high" effort makes them (``"BA"`` already implies ``"sbacc"``; it is spelt out)."""

IN_PROCESS = (6, 48)
"""Formulas with at most this many propositions and syntax-tree nodes run Spot in-process (a
forked child costs tens of milliseconds; Spot takes well under one on such formulas, the whole
corpus's ones included); larger ones run in a child killed at the timeout."""


def spot_module():
    """The ``spot`` module, or a one-line :class:`MissingDependencyError` naming the extra."""
    try:
        with warnings.catch_warnings():  # SWIG's "builtin type ... has no __module__" on import
            warnings.simplefilter("ignore", DeprecationWarning)
            import spot
    except ImportError as exc:
        raise MissingDependencyError(
            f'the "spot" translator (backend="spot", translator="spot") needs Spot\'s Python bindings '
            f'(spottl): pip install "{SPOT_EXTRA}"'
        ) from exc
    return spot


def to_spot_formula(f: Formula):
    """The same formula as a ``spot.formula``, built node by node (shared subformulas once)."""
    spot = spot_module()
    sf = spot.formula
    memo: dict[Formula, object] = {}
    for g in f.subformulas():  # children before parents
        op, a = g.op, [memo[x] for x in g.args]
        if op == "true":
            s = sf.tt()
        elif op == "false":
            s = sf.ff()
        elif op == "ap":
            s = sf.ap(g.name)
        elif op == "!":
            s = sf.Not(a[0])
        elif op == "&":
            s = sf.And(a)
        elif op == "|":
            s = sf.Or(a)
        elif op == "->":
            s = sf.Implies(a[0], a[1])
        elif op == "<->":
            s = sf.Equiv(a[0], a[1])
        elif op == "xor":
            s = sf.Xor(a[0], a[1])
        elif op == "X":
            s = sf.X(a[0])
        elif op == "U":
            s = sf.F(a[1]) if g.args[0] is TRUE else sf.U(a[0], a[1])
        elif op == "R":
            s = sf.G(a[1]) if g.args[0] is FALSE else sf.R(a[0], a[1])
        elif op == "W":
            s = sf.W(a[0], a[1])
        elif op == "M":
            s = sf.M(a[0], a[1])
        else:  # pragma: no cover - Formula has no other operators
            raise AssertionError(op)
        memo[g] = s
    return memo[f]


def translate_spot(f: Formula, ap: tuple[str, ...]) -> tuple:
    """``(edges, initial, accepting, names)`` of Spot's state-based Büchi automaton of ``f``,
    over ``ap`` (which must contain every proposition of ``f``)."""
    spot = spot_module()
    from .hoa import _read

    limits = _current()
    sf = to_spot_formula(f)
    small = len(f.props) <= IN_PROCESS[0] and f.size <= IN_PROCESS[1]
    if hasattr(os, "fork") and not small:
        status, text = _in_child(spot, sf, limits)
    else:  # small formulas (and no fork, on Windows): in-process, the budget checked afterwards
        status, text = _spot_hoa(spot, sf, limits.max_states)
    limits.check_time()
    if status == "states":
        limits.states(int(text), "states (Spot's Büchi automaton)")
    if status == "acceptance":
        raise LtlEnvsError(f'Spot returned acceptance {text} for "BA" with marks that are not '
                           f"state-based; expected state-based Büchi")
    b = _read(text)
    index = {p: i for i, p in enumerate(ap)}
    bits = [1 << index[p] for p in b.ap]  # Spot's AP i -> our bit

    def remap(mask: int) -> int:
        out, i = 0, 0
        while mask:
            if mask & 1:
                out |= bits[i]
            mask >>= 1
            i += 1
        return out

    if len(b.initial) != 1:
        raise LtlEnvsError(f"Spot's automaton has {len(b.initial)} initial states; expected one")
    (init,) = b.initial
    order, new = [init], {init: 0}
    for q in order:
        for t, _ in b.edges[q]:
            if t not in new:
                new[t] = len(order)
                order.append(t)
    edges = [[(new[t], tuple((remap(p), remap(n)) for p, n in g)) for t, g in b.edges[q]] for q in order]
    acc = [q in b.accepting for q in order]
    accepting = tuple(i for i, x in enumerate(acc) if x)
    return edges, (0,), accepting, ltl2ba_state_names(edges, acc, [0] * len(order))


def spot_translate(sf):
    """Spot's automaton (a ``spot.twa_graph``) of the ``spot.formula`` ``sf`` with :data:`SPOT_OPTIONS`,
    in this process and unbounded: the call the backend makes (``benchmarks translate --vs spot``
    times it alone)."""
    return spot_module().translate(sf, *SPOT_OPTIONS)


def _spot_hoa(spot, sf, max_states: int) -> tuple[str, str]:
    """Spot's automaton of ``sf``: ``("ok", HOA text)``, ``("states", n)`` past ``max_states``,
    or ``("acceptance", condition)`` when it is not state-based Büchi."""
    aut = spot_translate(sf)
    if aut.num_states() > max_states:
        return "states", str(aut.num_states())
    if not (aut.acc().is_buchi() and _state_based(aut)):
        return "acceptance", str(aut.get_acceptance())
    aut.prop_state_acc(True)  # checked: HOA then marks states, not edges
    return "ok", aut.to_str("hoa")


def _in_child(spot, sf, limits) -> tuple[str, str]:
    """:func:`_spot_hoa` in a forked child that is killed when the translation's time is up, so
    that Spot, which cannot be interrupted, stays inside the ``timeout`` budget."""
    left = limits.deadline - time.monotonic()
    if left <= 0:
        limits.check_time()
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # child: translate, write "status\ntext", exit without cleanup
        code = 0
        try:
            os.close(r)
            status, text = _spot_hoa(spot, sf, limits.max_states)
            data = (status + "\n" + text).encode()
            while data:
                data = data[os.write(w, data):]
        except BaseException:  # noqa: BLE001 - reported by the exit status
            code = 3
        os._exit(code)
    os.close(w)
    chunks, done = [], False
    try:
        while not done:
            left = limits.deadline - time.monotonic()
            ready, _, _ = select.select([r], [], [], max(0.0, min(left, 3600.0)))
            if not ready:
                os.kill(pid, signal.SIGKILL)
                break
            chunk = os.read(r, 1 << 16)
            chunks.append(chunk)
            done = not chunk
    finally:
        os.close(r)
        _, status = os.waitpid(pid, 0)
    if not done:
        limits.check_time()  # raises: the deadline has passed
    if status != 0:
        raise LtlEnvsError(f"Spot's translation failed in its child process (status {status})")
    head, _, text = b"".join(chunks).decode().partition("\n")
    return head, text


def _state_based(aut) -> bool:
    """All edges leaving a state carry the same acceptance marks (Spot's ``sbacc`` promise,
    which the ``state-acc`` property does not always record)."""
    if aut.prop_state_acc().is_true():
        return True
    for s in range(aut.num_states()):
        marks = {str(e.acc) for e in aut.out(s)}
        if len(marks) > 1:
            return False
    return True
