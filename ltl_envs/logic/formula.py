"""LTL syntax trees: immutable, hash-consed ``Formula`` nodes (thesis Def. 2.4).

Every node is interned: building the same formula twice returns the same object, so
equality is identity and formulas are cheap dictionary keys (the translator caches on them).
Constructors apply only trivially sound normalisations — flattening, sorting and
deduplicating the operands of ``&``/``|``, absorbing ``true``/``false`` there, ``!!a = a``,
``F a = true U a`` and ``G a = false R a`` — so a parsed formula stays close to its text and
``parse(str(f)) is f``. The stronger rewriting of ltl2ba lives in :mod:`.simplify`.

Operators (``Formula.op``): ``true false ap ! & | -> <-> xor X U R W M``. ``F``/``G`` are
``U``/``R`` with a constant left operand and print as ``F``/``G``.
"""

from __future__ import annotations

from typing import Iterable, Iterator

from ..errors import ParameterError

__all__ = [
    "Formula",
    "rename_propositions",
    "TRUE",
    "FALSE",
    "Ap",
    "Not",
    "And",
    "Or",
    "Implies",
    "Equiv",
    "Xor",
    "Next",
    "Until",
    "Release",
    "WeakUntil",
    "StrongRelease",
    "Eventually",
    "Always",
    "MAX_DEPTH",
]

MAX_DEPTH = 48
"""Deepest syntax tree (operators on one root-to-leaf path, :attr:`Formula.depth`) that the
recursive walks of ltl-envs accept: printing, NNF, rewriting, evaluation and translation
raise :class:`~ltl_envs.errors.ParameterError` up front for deeper formulas (the parser
raises :class:`~ltl_envs.errors.LtlSyntaxError`). Building a deeper formula is allowed and
cheap (no walk recurses on construction); ``props``, ``size`` and ``depth`` are iterative.
:meth:`Formula.nnf`, :meth:`Formula.negate` and printing accept up to ``2 * MAX_DEPTH``
(the NNF of ``<->``/``xor``/``W`` is deeper than its input)."""

_WALK_DEPTH = 2 * MAX_DEPTH

_BINARY = ("->", "<->", "xor", "U", "R", "W", "M")
_TEMPORAL = ("X", "U", "R", "W", "M")


class Formula:
    """An LTL formula node. Do not instantiate directly: use the constructor functions.

    Attributes
    ----------
    op : str
        One of ``true false ap ! & | -> <-> xor X U R W M``.
    args : tuple[Formula, ...]
        Operands (n-ary for ``&`` and ``|``, sorted canonically).
    name : str | None
        The proposition name for ``ap`` nodes.
    """

    __slots__ = ("op", "args", "name", "_hash", "_str", "_props", "_size", "_nnf", "_neg",
                 "_classes", "_key", "_depth", "__weakref__")

    op: str
    args: tuple["Formula", ...]
    name: str | None

    def __setattr__(self, key, value):  # immutability after construction
        if key in ("op", "args", "name") and hasattr(self, "_hash"):
            raise AttributeError("Formula is immutable")
        object.__setattr__(self, key, value)

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other: object) -> bool:
        return self is other

    def __ne__(self, other: object) -> bool:
        return self is not other

    def __reduce__(self):  # pickling goes through the constructors so interning survives
        return (_rebuild, (self.op, self.name, self.args))

    # ---- structure -------------------------------------------------------------------
    @property
    def props(self) -> frozenset[str]:
        """The atomic propositions the formula mentions (computed without recursion)."""
        if self._props is None:
            for g in self.subformulas():
                if g._props is None:
                    if g.op == "ap":
                        props = frozenset((g.name,))
                    elif len(g.args) == 1:
                        props = g.args[0]._props
                    else:
                        props = frozenset().union(*(a._props for a in g.args))
                    object.__setattr__(g, "_props", props)
        return self._props

    @property
    def size(self) -> int:
        """Number of nodes in the syntax tree (computed without recursion)."""
        if self._size is None:
            for g in self.subformulas():
                if g._size is None:
                    object.__setattr__(g, "_size", 1 + sum(a._size for a in g.args))
        return self._size

    @property
    def depth(self) -> int:
        """Operators on the longest root-to-leaf path (0 for a proposition); see :data:`MAX_DEPTH`."""
        return self._depth

    def check_depth(self, where: str = "this function", limit: int = MAX_DEPTH) -> "Formula":
        """``self``, or :class:`~ltl_envs.errors.ParameterError` when deeper than ``limit``."""
        if self._depth > limit:
            raise ParameterError(
                f"{where}: the formula is nested {self._depth} levels deep, more than the "
                f"{limit} (ltl_envs.logic.formula.MAX_DEPTH = {MAX_DEPTH}) that ltl-envs walks; build it "
                f"flatter (n-ary & and |, fewer nested operators)")
        return self

    def subformulas(self) -> Iterator["Formula"]:
        """All distinct subformulas, children before parents."""
        seen: set[int] = set()
        stack: list[tuple[Formula, bool]] = [(self, False)]
        while stack:
            f, done = stack.pop()
            if done:
                yield f
                continue
            if id(f) in seen:
                continue
            seen.add(id(f))
            stack.append((f, True))
            stack.extend((a, False) for a in reversed(f.args))

    @property
    def is_literal(self) -> bool:
        """True for ``true``, ``false``, a proposition or a negated proposition."""
        return self.op in ("true", "false", "ap") or (self.op == "!" and self.args[0].op == "ap")

    @property
    def is_propositional(self) -> bool:
        """True when the formula has no temporal operator."""
        return not any(f.op in _TEMPORAL for f in self.subformulas())

    @property
    def is_x_free(self) -> bool:
        """True when the formula has no ``X``."""
        return not any(f.op == "X" for f in self.subformulas())

    @property
    def is_syntactic_stutter_invariant(self) -> bool:
        """X-free formulas are stutter-invariant (Lamport); others may or may not be."""
        return self.is_x_free

    # ---- negation and normal form ------------------------------------------------------
    def __invert__(self) -> "Formula":
        return Not(self)

    def __and__(self, other: "Formula") -> "Formula":
        return And(self, other)

    def __or__(self, other: "Formula") -> "Formula":
        return Or(self, other)

    def negate(self) -> "Formula":
        """The negation in negation normal form (``nnf(!self)``)."""
        if self._neg is None:
            self.check_depth("Formula.negate()", _WALK_DEPTH)
            self._neg = _guarded(self, "Formula.negate()", _nnf, self, True)
            self._neg._neg = self.nnf()
        return self._neg

    def nnf(self) -> "Formula":
        """Negation normal form over ``true false ap !ap & | X U R``.

        ``->``, ``<->``, ``xor``, ``W`` and ``M`` are expanded
        (a W b = b R (a | b), a M b = b U (a & b)).
        """
        if self._nnf is None:
            self.check_depth("Formula.nnf()", _WALK_DEPTH)
            self._nnf = _guarded(self, "Formula.nnf()", _nnf, self, False)
        return self._nnf

    # ---- syntactic classes (Manna-Pnueli hierarchy, syntactic approximations) -------------
    @property
    def syntactic_classes(self) -> frozenset[str]:
        """The syntactic classes the NNF of the formula belongs to.

        Subsets of ``{"safety", "co-safety", "obligation", "recurrence", "persistence",
        "reactivity"}`` following Cerna & Pelanek's syntactic rules: safety is built from
        literals with ``& | X R``; co-safety with ``& | X U``; obligation closes both under
        ``& | X`` (plus ``U`` with a co-safety right side and ``R`` with a safety right side);
        recurrence allows ``R`` over recurrence and ``U`` with a co-safety right side;
        persistence is the dual (``U`` over persistence, ``R`` with a safety right side).
        """
        f = self.check_depth("Formula.syntactic_classes").nnf()
        if f._classes is None:
            _classify(f)
        return f._classes

    @property
    def syntactic_class(self) -> str:
        """The most specific class: co-safety, safety, obligation, recurrence, persistence or reactivity."""
        c = self.syntactic_classes
        for name in ("co-safety", "safety", "obligation", "recurrence", "persistence"):
            if name in c:
                return name
        return "reactivity"

    # ---- printing ---------------------------------------------------------------------
    def __str__(self) -> str:
        if self._str is None:
            self.check_depth("str(Formula)", _WALK_DEPTH)
            self._str = _guarded(self, "str(Formula)", _to_str, self, "spot")
        return self._str

    def to_str(self, syntax: str = "spot") -> str:
        """Print in ``"spot"`` (``G F & |``) or ``"spin"``/``"ltl2ba"`` (``[] <> && ||``) syntax."""
        if syntax == "spot":
            return str(self)
        if syntax in ("spin", "ltl2ba"):
            self.check_depth("Formula.to_str()", _WALK_DEPTH)
            return _guarded(self, "Formula.to_str()", _to_str, self, "spin")
        raise ParameterError(f"unknown syntax {syntax!r}; expected 'spot', 'spin' or 'ltl2ba'")

    def __repr__(self) -> str:
        if self._depth > _WALK_DEPTH:
            return f"<Formula {self.op} of depth {self._depth}>"
        return f"Formula({str(self)!r})"

    def translate(self, **kwargs):
        """Translate to a Büchi automaton (same as :func:`ltl_envs.logic.translate`)."""
        from .translate import translate

        return translate(self, **kwargs)


def _guarded(f: Formula, where: str, fn, *args):
    """``fn(*args)``, with Python's recursion limit reported as a depth error (a safety net:
    the depth checks keep the walks well inside the default limit)."""
    try:
        return fn(*args)
    except RecursionError:
        raise ParameterError(
            f"{where}: the formula (nested {f.depth} levels) is too deep to walk from this call "
            f"stack; keep formulas within ltl_envs.logic.formula.MAX_DEPTH = {MAX_DEPTH}") from None


_TABLE: dict[tuple, Formula] = {}


def _make(op: str, args: tuple[Formula, ...] = (), name: str | None = None) -> Formula:
    key = (op, name, args)
    f = _TABLE.get(key)
    if f is None:
        f = object.__new__(Formula)
        object.__setattr__(f, "op", op)
        object.__setattr__(f, "args", args)
        object.__setattr__(f, "name", name)
        for slot in _MEMO_SLOTS:
            object.__setattr__(f, slot, None)
        object.__setattr__(f, "_depth", 1 + max((a._depth for a in args), default=-1))
        object.__setattr__(f, "_hash", hash(key))
        _TABLE[key] = f
    return f


_MEMO_SLOTS = ("_str", "_props", "_size", "_nnf", "_neg", "_classes", "_key")


def _forget_memos() -> None:
    """Reset what every interned node memoises (text, propositions, size, NNF, negation, sort
    key), so that a benchmark's timed translation computes them afresh (the nodes stay interned:
    identity is equality). The values are pure functions of the node, recomputed on demand."""
    for f in _TABLE.values():
        for slot in _MEMO_SLOTS:
            object.__setattr__(f, slot, None)


def _rebuild(op: str, name: str | None, args: tuple[Formula, ...]) -> Formula:
    return _make(op, args, name)


TRUE = _make("true")
FALSE = _make("false")


def Ap(name: str) -> Formula:
    """An atomic proposition."""
    if not isinstance(name, str) or not name:
        raise ParameterError(f"a proposition name must be a non-empty string, got {name!r}")
    if name in ("true", "false"):
        return TRUE if name == "true" else FALSE
    return _make("ap", (), name)


def Not(f: Formula) -> Formula:
    """``!f`` (kept as written; see :meth:`Formula.nnf`)."""
    if f is TRUE:
        return FALSE
    if f is FALSE:
        return TRUE
    if f.op == "!":
        return f.args[0]
    return _make("!", (f,))


_RANK = {op: i for i, op in enumerate(("true", "false", "ap", "!", "X", "U", "R", "W", "M",
                                        "&", "|", "->", "<->", "xor"))}


_STR_KEY_SIZE = 256  # formulas up to this size are ordered by their text


def _sort_key(f: Formula) -> tuple:
    """Canonical operand order: by size, then operator, then text; cached on the node.

    Formulas larger than ``_STR_KEY_SIZE`` nodes compare their operands' keys instead of
    their text (which can be exponentially longer than the shared DAG, e.g. for the NNF of
    nested ``<->``); keys of equal size always have the same kind, so the order stays total.
    Formulas deeper than ``_WALK_DEPTH`` (which nothing prints or walks) are ordered by
    their identity, which is fixed for the process because nodes are interned for good.
    """
    k = f._key
    if k is None:
        if f._depth > _WALK_DEPTH:
            k = (f.size, _RANK[f.op], 2, id(f))
        elif f.size <= _STR_KEY_SIZE:
            k = (f.size, _RANK[f.op], 0, str(f))
        else:
            k = (f.size, _RANK[f.op], 1, tuple(_sort_key(a) for a in f.args))
        object.__setattr__(f, "_key", k)
    return k


def _nary(op: str, unit: Formula, zero: Formula, items: Iterable[Formula]) -> Formula:
    flat: dict[Formula, None] = {}
    for f in items:
        if f is zero:
            return zero
        if f is unit:
            continue
        if f.op == op:
            for g in f.args:
                flat[g] = None
        else:
            flat[f] = None
    if not flat:
        return unit
    if len(flat) == 1:
        return next(iter(flat))
    for f in flat:  # a & !a = false, a | !a = true (for any subformula a)
        if f.op == "!" and f.args[0] in flat:
            return zero
    return _make(op, tuple(sorted(flat, key=_sort_key)))


def And(*items: Formula) -> Formula:
    """Conjunction (n-ary, flattened, operands sorted and deduplicated)."""
    return _nary("&", TRUE, FALSE, items)


def Or(*items: Formula) -> Formula:
    """Disjunction (n-ary, flattened, operands sorted and deduplicated)."""
    return _nary("|", FALSE, TRUE, items)


def Implies(a: Formula, b: Formula) -> Formula:
    """``a -> b``."""
    return _make("->", (a, b))


def Equiv(a: Formula, b: Formula) -> Formula:
    """``a <-> b``."""
    return _make("<->", (a, b))


def Xor(a: Formula, b: Formula) -> Formula:
    """``a xor b``."""
    return _make("xor", (a, b))


def Next(f: Formula) -> Formula:
    """``X f``."""
    return _make("X", (f,))


def Until(a: Formula, b: Formula) -> Formula:
    """``a U b``."""
    if b is TRUE or b is FALSE:
        return b
    return _make("U", (a, b))


def Release(a: Formula, b: Formula) -> Formula:
    """``a R b``."""
    if b is TRUE or b is FALSE:
        return b
    return _make("R", (a, b))


def WeakUntil(a: Formula, b: Formula) -> Formula:
    """``a W b`` = ``G a | (a U b)``."""
    return _make("W", (a, b))


def StrongRelease(a: Formula, b: Formula) -> Formula:
    """``a M b`` = ``b U (a & b)``."""
    return _make("M", (a, b))


def Eventually(f: Formula) -> Formula:
    """``F f`` = ``true U f``."""
    return Until(TRUE, f)


def Always(f: Formula) -> Formula:
    """``G f`` = ``false R f``."""
    return Release(FALSE, f)


# ---- negation normal form -----------------------------------------------------------------
def _nnf(f: Formula, neg: bool) -> Formula:
    """``nnf(!f)`` if ``neg`` else ``nnf(f)``, memoised on the node (``_neg``/``_nnf``) so that
    shared subformulas, e.g. the operands of nested ``<->``, are normalised once."""
    done = f._neg if neg else f._nnf
    if done is None:
        done = _nnf_step(f, neg)
        object.__setattr__(f, "_neg" if neg else "_nnf", done)
    return done


def _nnf_step(f: Formula, neg: bool) -> Formula:
    op = f.op
    if op == "true":
        return FALSE if neg else TRUE
    if op == "false":
        return TRUE if neg else FALSE
    if op == "ap":
        return _make("!", (f,)) if neg else f
    if op == "!":
        return _nnf(f.args[0], not neg)
    if op in ("&", "|"):
        parts = [_nnf(a, neg) for a in f.args]
        return And(*parts) if (op == "&") != neg else Or(*parts)
    a = f.args[0]
    if op == "X":
        return Next(_nnf(a, neg))
    b = f.args[1]
    if op == "->":
        return _nnf(Or(Not(a), b), neg)
    if op == "<->":
        return _nnf(Or(And(a, b), And(Not(a), Not(b))), neg)
    if op == "xor":
        return _nnf(Or(And(a, Not(b)), And(Not(a), b)), neg)
    if op == "U":
        return Release(_nnf(a, True), _nnf(b, True)) if neg else Until(_nnf(a, False), _nnf(b, False))
    if op == "R":
        return Until(_nnf(a, True), _nnf(b, True)) if neg else Release(_nnf(a, False), _nnf(b, False))
    if op == "W":
        return _nnf(Release(b, Or(a, b)), neg)
    if op == "M":
        return _nnf(Until(b, And(a, b)), neg)
    raise AssertionError(op)


# ---- syntactic classes --------------------------------------------------------------------
def _classify(f: Formula) -> frozenset[str]:
    if f._classes is not None:
        return f._classes
    all_ = {"safety", "co-safety", "obligation", "recurrence", "persistence", "reactivity"}
    op = f.op
    if f.is_literal:
        c = set(all_)
    elif op in ("&", "|", "X"):
        c = set(all_)
        for a in f.args:
            c &= _classify(a)
    elif op == "U":
        ca, cb = _classify(f.args[0]), _classify(f.args[1])
        c = {"reactivity"}
        if "co-safety" in ca and "co-safety" in cb:
            c |= {"co-safety"}
        if "obligation" in ca and "co-safety" in cb:
            c |= {"obligation"}
        if "recurrence" in ca and "co-safety" in cb:
            c |= {"recurrence"}
        if "persistence" in ca and "persistence" in cb:
            c |= {"persistence"}
    elif op == "R":
        ca, cb = _classify(f.args[0]), _classify(f.args[1])
        c = {"reactivity"}
        if "safety" in ca and "safety" in cb:
            c |= {"safety"}
        if "obligation" in ca and "safety" in cb:
            c |= {"obligation"}
        if "recurrence" in ca and "recurrence" in cb:
            c |= {"recurrence"}
        if "persistence" in ca and "safety" in cb:
            c |= {"persistence"}
    else:  # pragma: no cover - nnf has no other operators
        raise AssertionError(op)
    if c & {"safety", "co-safety"}:
        c |= {"obligation"}
    if "obligation" in c:
        c |= {"recurrence", "persistence"}
    object.__setattr__(f, "_classes", frozenset(c))
    return f._classes


# ---- printing -------------------------------------------------------------------------------
_SPOT = {"!": "!", "&": " & ", "|": " | ", "->": " -> ", "<->": " <-> ", "xor": " xor ",
         "X": "X", "F": "F", "G": "G", "U": " U ", "R": " R ", "W": " W ", "M": " M "}
_SPIN = dict(_SPOT, **{"&": " && ", "|": " || ", "F": "<>", "G": "[]", "R": " V "})


def _quote(name: str) -> str:
    import re

    if re.fullmatch(r"[a-z_][A-Za-z0-9_.]*", name) and name not in _RESERVED:
        return name
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


_RESERVED = frozenset({"true", "false", "U", "R", "W", "M", "V", "X", "F", "G", "xor"})


def _to_str(f: Formula, syntax: str) -> str:
    sym = _SPOT if syntax == "spot" else _SPIN
    memo: dict[Formula, str] = {}  # the text is a tree, the formula a DAG: print shared nodes once

    def atom(g: Formula) -> str:
        s = go(g)
        return s if (g.op in ("true", "false", "ap", "!", "X") or _is_fg(g)) else f"({s})"

    def go(g: Formula) -> str:
        s = memo.get(g)
        if s is None:
            s = memo[g] = step(g)
            if len(s) > MAX_TEXT:
                raise ParameterError(
                    f"printing the formula needs more than {MAX_TEXT} characters (it shares "
                    f"subformulas that the text repeats); keep it as a Formula, or write its "
                    f"automaton with to_hoa")
        return s

    def step(g: Formula) -> str:
        op = g.op
        if op in ("true", "false"):
            return op
        if op == "ap":
            return _quote(g.name)
        if op == "!":
            return "!" + atom(g.args[0])
        if op == "X":
            return sym["X"] + (" " if syntax == "spot" else " ") + atom(g.args[0])
        if op == "U" and g.args[0] is TRUE:
            return sym["F"] + (" " if syntax == "spot" else "") + atom(g.args[1])
        if op == "R" and g.args[0] is FALSE:
            return sym["G"] + (" " if syntax == "spot" else "") + atom(g.args[1])
        if op in ("&", "|"):
            return sym[op].join(atom(a) for a in g.args)
        if syntax == "spin" and op in ("W", "M", "xor"):  # not in Spin's syntax: expand
            return go(_expand_for_spin(g))
        return atom(g.args[0]) + sym[op] + atom(g.args[1])

    return go(f)


MAX_TEXT = 1 << 20
"""Longest text :func:`str` and :meth:`Formula.to_str` print (ParameterError beyond)."""


def _is_fg(g: Formula) -> bool:
    return (g.op == "U" and g.args[0] is TRUE) or (g.op == "R" and g.args[0] is FALSE)


def _expand_for_spin(g: Formula) -> Formula:
    a, b = g.args
    if g.op == "W":
        return Release(b, Or(a, b))
    if g.op == "M":
        return Until(b, And(a, b))
    return Not(Equiv(a, b))  # Spin has <->; a xor b as (a & !b) | (!a & b) would repeat a and b


def rename_propositions(f: Formula, mapping: dict[str, str]) -> Formula:
    """``f`` with every proposition ``p`` replaced by ``mapping[p]``, rebuilt by the canonical
    constructors (so the result is simplified and interned as any formula built by them); every
    proposition of ``f`` must be a key. Team tasks qualify their propositions with it (``p`` ->
    ``r1.p``, thesis eq. 4.1).

    >>> from ltl_envs.logic import parse
    >>> str(rename_propositions(parse("G F a & !b"), {"a": "r1.a", "b": "r2.b"}))
    '!r2.b & G F r1.a'
    """
    if f.op == "ap":
        return Ap(mapping[f.name])
    if not f.args:
        return f
    build = {"!": Not, "&": And, "|": Or, "->": Implies, "<->": Equiv, "xor": Xor,
             "X": Next, "U": Until, "R": Release, "W": WeakUntil, "M": StrongRelease}[f.op]
    return build(*(rename_propositions(a, mapping) for a in f.args))
