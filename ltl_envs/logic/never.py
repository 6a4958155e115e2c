"""Spin never claims as ltl2ba prints them, and a reader for ltl2ba's, Spot's and Spin's.

A never claim is a Büchi automaton written in Promela (thesis Def. 2.6): one labelled block
per state, whose ``if``/``fi`` options are ``:: (guard) -> goto target``; states whose label
starts with ``accept`` are accepting; the first state is the initial one. :func:`to_never_claim`
follows ltl2ba's layout::

    never { /* G F a */
    T0_init:
    \tif
    \t:: (1) -> goto T0_init
    \t:: (a) -> goto accept_S1
    \tfi;
    accept_S1:
    \tif
    \t:: (1) -> goto T0_init
    \t:: (a) -> goto accept_S1
    \tfi;
    }

An accepting state with only a ``true`` self-loop is printed as ``accept_all:`` / ``skip``,
a state without transitions as ``false;``.

Proposition names are written as they are when Promela can carry them: a C identifier or a
dotted field reference such as ``r4.u`` (identifiers joined by ``.``) that is not a Promela
keyword; any other name (spaces, ``-``, quotes, parentheses, newlines...) makes
:func:`to_never_claim` raise :class:`~ltl_envs.errors.ParameterError` rather than print a
claim that means something else. :func:`from_never_claim` reads the same names back.
"""

from __future__ import annotations

import re

from ..errors import AutomatonFormatError, ParameterError
from ._budget import budget as _budget, current as _current
from .buchi import Buchi
from .guards import FALSE_GUARD, TRUE_GUARD, Guard, bounded_and, bounded_or, guard_to_str
from .hoa import MAX_LABEL_DEPTH

__all__ = ["to_never_claim", "from_never_claim"]

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_PROP = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z_][A-Za-z0-9_]*)*")
_PROMELA_KEYWORDS = frozenset(
    "active assert atomic bit bool break byte c_code c_decl c_expr c_state c_track chan d_step "
    "do else empty enabled eval false fi full get_priority goto hidden if init inline int len "
    "local mtype nempty never nfull np_ od of pc_value pid printf printm priority proctype "
    "provided run select set_priority short show skip timeout trace true typedef unless "
    "unsigned xr xs".split())


def promela_name(name: str) -> str:
    """``name`` when a never claim can carry it (see the module docstring), else ParameterError."""
    if not _PROP.fullmatch(name) or any(part in _PROMELA_KEYWORDS for part in name.split(".")):
        raise ParameterError(
            f"to_never_claim: the proposition {name!r} cannot be written in Promela; never claims "
            f"carry C identifiers or dotted field references such as r4.u that are not Promela "
            f"keywords; rename it (or write HOA with to_hoa, which quotes any name)")
    return name


def _state_names(buchi: Buchi, order: list[int], initial: int | None) -> dict[int, str]:
    """ltl2ba-style names; the automaton's own names are kept when they already fit."""
    names = buchi.names
    own = (
        initial is not None and len(buchi.initial) == 1
        and len(set(names)) == len(names)
        and all(_IDENT.fullmatch(x) for x in names)
        and all(x.startswith("accept") == (q in buchi.accepting) for q, x in enumerate(names))
        and not any(x in ("if", "fi", "do", "od", "goto", "skip", "false", "true", "never") for x in names)
    )
    if own:
        return {q: names[q] for q in order}
    out: dict[int, str] = {}
    used_all = False
    for q in order:
        if q == initial:
            out[q] = "accept_init" if q in buchi.accepting else "T0_init"
        elif q in buchi.accepting and not used_all and _is_accept_all(buchi, q):
            out[q] = "accept_all"
            used_all = True
        elif q in buchi.accepting:
            out[q] = f"accept_S{q}"
        else:
            out[q] = f"T0_S{q}"
    return out


def _is_accept_all(buchi: Buchi, q: int) -> bool:
    return q in buchi.accepting and buchi.edges[q] == ((q, TRUE_GUARD),)


def _guard(g: Guard, ap) -> str:
    if g == TRUE_GUARD:
        return "(1)"
    return guard_to_str(g, ap, "never")


def to_never_claim(buchi: Buchi) -> str:
    """The automaton as a Spin never claim in ltl2ba's style.

    A never claim has a single initial state. With several initial states a fresh
    ``T0_init`` is added whose transitions are the union of theirs; it is non-accepting,
    which is sound because a run visits it only once.

    Examples
    --------
    >>> from ltl_envs.logic.guards import TRUE_GUARD
    >>> f_a = Buchi(("a",), [[(0, TRUE_GUARD), (1, ((1, 0),))], [(1, TRUE_GUARD)]], [0], [1],
    ...             formula="F a")
    >>> print(to_never_claim(f_a).expandtabs(4), end="")
    never { /* F a */
    T0_init:
        if
        :: (1) -> goto T0_init
        :: (a) -> goto accept_all
        fi;
    accept_all:
        skip
    }
    """
    ap = tuple(promela_name(p) for p in buchi.ap)
    edges = [list(out) for out in buchi.edges]
    accepting = set(buchi.accepting)
    src = buchi
    if len(buchi.initial) == 1:
        initial = next(iter(buchi.initial))
    elif not buchi.initial:
        initial = None
    else:  # fresh initial state with the union of the initial states' transitions
        initial = len(edges)
        merged: list[tuple[int, Guard]] = [e for q in sorted(buchi.initial) for e in buchi.edges[q]]
        edges.append(merged)
        src = Buchi(ap, edges, [initial], accepting,
                    names=list(buchi.names) + ["T0_init"], formula=buchi.formula)
        edges = [list(out) for out in src.edges]
    n = len(edges)
    order = ([initial] if initial is not None else []) + [q for q in range(n) if q != initial]
    names = _state_names(src, order, initial)
    comment = f" /* {_comment(buchi.formula)} */" if buchi.formula is not None else ""
    lines = [f"never {{{comment}"]
    if initial is None:
        lines += ["T0_init:", "\tfalse;"]
    for q in order:
        lines.append(f"{names[q]}:")
        if q != initial and names[q] == "accept_all" and _is_accept_all(src, q):
            lines.append("\tskip")
        elif not edges[q]:
            lines.append("\tfalse;")
        else:
            lines.append("\tif")
            for t, g in edges[q]:
                lines.append(f"\t:: {_guard(g, ap)} -> goto {names[t]}")
            lines.append("\tfi;")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _comment(text) -> str:
    return str(text).replace("*/", "* /")


# ---- reading --------------------------------------------------------------------------------
_TOKEN = re.compile(r"""
    (?P<ws>[ \t\r]+) | (?P<nl>\n) | (?P<comment>/\*.*?\*/)
  | (?P<op>::|->|&&|\|\||[{}();:!])
  | (?P<ident>[A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z_][A-Za-z0-9_]*)*)
  | (?P<int>[0-9]+)
""", re.VERBOSE | re.DOTALL)

_KEYWORDS = {"never", "if", "fi", "do", "od", "goto", "skip", "true", "false"}


def _tokenize(text: str) -> tuple[list[tuple[str, str, int]], str | None]:
    out: list[tuple[str, str, int]] = []
    first_comment: str | None = None
    line, i = 1, 0
    while i < len(text):
        m = _TOKEN.match(text, i)
        if m is None:
            raise AutomatonFormatError(f"never claim line {line}: unexpected character {text[i]!r}")
        kind, value = m.lastgroup, m.group()
        if kind == "comment" and first_comment is None and len(out) == 2:  # never { /* ... */
            first_comment = value[2:-2].strip()
        elif kind not in ("ws", "nl", "comment"):
            out.append((kind, value, line))
        line += value.count("\n")
        i = m.end()
    out.append(("eof", "end of text", line))
    return out, first_comment


def from_never_claim(text: str, *, max_states: int | None = None,
                     timeout: float | None = None) -> Buchi:
    """Read a Spin never claim (as printed by ltl2ba, Spot or written by hand).

    Supports labelled ``if``/``fi`` and ``do``/``od`` blocks whose options are
    ``:: guard -> goto label`` (an option without ``goto`` stays in a ``do`` loop and falls
    through to the next state after an ``if``), ``skip`` (a ``true`` self-loop) and
    ``false;`` (no transitions). Guards combine ``&& || ! ( ) 1 0 true false`` and
    propositions; the automaton's ``ap`` are the propositions that appear, sorted.
    The first state is initial; states labelled ``accept...`` are accepting. ``max_states``
    and ``timeout`` bound the work as in :func:`~.translate.translate`; guards are kept as
    cube lists (:func:`~.guards.bounded_and`).

    Raises
    ------
    AutomatonFormatError
        Naming the line and what was expected.
    ResourceLimitError
        Past ``max_states``, ``timeout`` or a guard of more than
        :data:`~.guards.MAX_GUARD_CUBES` cubes.
    """
    if not isinstance(text, str):
        raise TypeError(f"from_never_claim() expects the text as a str, got {type(text).__name__}")
    try:
        with _budget("from_never_claim", max_states, timeout):
            return _read(text)
    except RecursionError:
        raise AutomatonFormatError("never claim: a label or guard is nested too deeply to read") from None


def _read(text: str) -> Buchi:
    toks, comment = _tokenize(text)
    pos = 0

    def peek():
        return toks[pos]

    def take(value: str | None = None, what: str | None = None):
        nonlocal pos
        tok = toks[pos]
        if value is not None and tok[1] != value:
            raise AutomatonFormatError(
                f"never claim line {tok[2]}: expected {what or repr(value)}, got {tok[1]!r}")
        if tok[0] != "eof":
            pos += 1
        return tok

    take("never", "'never' at the start of the claim")
    take("{", "'{' after 'never'")
    # states: list of (labels, kind, options) with options (guard_ast, target label or None, line)
    states: list[tuple[list[str], str, list]] = []
    label_lines: dict[str, list[int]] = {}
    limits = _current()
    while True:
        limits.states(len(states) + 1, "never-claim states")
        tok = peek()
        if tok[1] == "}":
            take()
            break
        if tok[0] == "eof":
            raise AutomatonFormatError(f"never claim line {tok[2]}: expected '}}' closing the claim")
        labels = []
        while (peek()[0] == "ident" and peek()[1] not in _KEYWORDS and "." not in peek()[1]
               and toks[pos + 1][1] == ":"):
            lab = take()
            labels.append(lab[1])
            label_lines.setdefault(lab[1], []).append(lab[2])
            take(":")
        if not labels:
            raise AutomatonFormatError(
                f"never claim line {tok[2]}: expected a state label such as 'T0_init:', got {tok[1]!r}")
        body = take()
        if body[1] in ("if", "do"):
            close = "fi" if body[1] == "if" else "od"
            options = []
            while peek()[1] == "::":
                opt_line = take()[2]
                guard = _guard_expr(toks, pos)
                guard_ast, pos = guard
                target = None
                if peek()[1] in ("->", ";"):
                    take()
                    if peek()[1] == "goto":
                        take()
                        tgt = take()
                        if tgt[0] != "ident" or tgt[1] in _KEYWORDS or "." in tgt[1]:
                            raise AutomatonFormatError(
                                f"never claim line {tgt[2]}: expected a state label after 'goto', got {tgt[1]!r}")
                        target = tgt[1]
                    while peek()[1] == ";":
                        take()
                options.append((guard_ast, target, opt_line))
            take(close, f"'::' or '{close}' closing the '{body[1]}' block")
            if peek()[1] == ";":
                take()
            states.append((labels, body[1], options))
        elif body[1] == "skip":
            if peek()[1] == ";":
                take()
            states.append((labels, "skip", []))
        elif body[1] in ("false", "0"):
            take(";", "';' after 'false'")
            states.append((labels, "false", []))
        else:
            raise AutomatonFormatError(
                f"never claim line {body[2]}: expected 'if', 'do', 'skip' or 'false;' after the "
                f"label {labels[-1]!r}, got {body[1]!r}")
    trailing = peek()
    if trailing[0] != "eof":
        raise AutomatonFormatError(f"never claim line {trailing[2]}: unexpected {trailing[1]!r} after the claim")
    if not states:
        raise AutomatonFormatError("never claim line 1: the claim has no states")
    index: dict[str, int] = {}
    for q, (labels, _, _) in enumerate(states):
        for lab in labels:
            if lab in index:
                first, again = label_lines[lab][:2]
                raise AutomatonFormatError(
                    f"never claim line {again}: the label {lab!r} is already defined on line {first}")
            index[lab] = q
    props: set[str] = set()
    for _, _, options in states:
        for g, _, _ in options:
            _collect(g, props)
    ap = tuple(sorted(props))
    bit = {p: 1 << i for i, p in enumerate(ap)}
    edges: list[list[tuple[int, Guard]]] = []
    for q, (labels, kind, options) in enumerate(states):
        row: list[tuple[int, Guard]] = []
        if kind == "skip":
            row.append((q, TRUE_GUARD))
        for g, target, line in options:
            if target is None:
                if kind == "do":
                    t = q
                elif q + 1 < len(states):
                    t = q + 1
                else:
                    raise AutomatonFormatError(
                        f"never claim line {line}: option without 'goto' in the last state falls off the claim")
            elif target not in index:
                raise AutomatonFormatError(
                    f"never claim line {line}: 'goto {target}' names no state; defined labels: "
                    f"{', '.join(sorted(index))}")
            else:
                t = index[target]
            row.append((t, _dnf(g, bit, False, f"never claim line {line}")))
        edges.append(row)
    accepting = [q for q, (labels, _, _) in enumerate(states) if any(x.startswith("accept") for x in labels)]
    names = [labels[0] for labels, _, _ in states]
    return Buchi(ap, edges, [0], accepting, names=names, formula=comment)


def _guard_expr(toks, pos):
    """Parse a guard ``|| && ! ( ) 1 0 true false ident``; returns (ast, new position)."""

    depth = 0

    def fail(tok, what):
        raise AutomatonFormatError(f"never claim line {tok[2]}: expected {what}, got {tok[1]!r}")

    def nested(tok, parse, p):
        nonlocal depth
        depth += 1
        if depth > MAX_LABEL_DEPTH:
            raise AutomatonFormatError(
                f"never claim line {tok[2]}: a guard nests '!' and '(' more than {MAX_LABEL_DEPTH} deep")
        out = parse(p)
        depth -= 1
        return out

    def atom(p):
        tok = toks[p]
        if tok[1] == "!":
            a, p = nested(tok, atom, p + 1)
            return ("!", a), p
        if tok[1] == "(":
            a, p = nested(tok, disj, p + 1)
            if toks[p][1] != ")":
                fail(toks[p], "')' in a guard")
            return a, p + 1
        if tok[1] in ("true", "1"):
            return ("t",), p + 1
        if tok[1] in ("false", "0"):
            return ("f",), p + 1
        if tok[0] == "ident" and tok[1] not in _KEYWORDS:
            return ("ap", tok[1]), p + 1
        fail(tok, "a guard (a proposition, 1, 0, true, false, '!' or '(')")

    def conj(p):  # n-ary nodes, so long chains do not nest
        a, p = atom(p)
        items = [a]
        while toks[p][1] == "&&":
            b, p = atom(p + 1)
            items.append(b)
        return (items[0] if len(items) == 1 else ("&", *items)), p

    def disj(p):
        a, p = conj(p)
        items = [a]
        while toks[p][1] == "||":
            b, p = conj(p + 1)
            items.append(b)
        return (items[0] if len(items) == 1 else ("|", *items)), p

    return disj(pos)


def _collect(g, props: set[str]) -> None:
    stack = [g]
    while stack:
        x = stack.pop()
        if x[0] == "ap":
            props.add(x[1])
        else:
            stack.extend(y for y in x[1:] if isinstance(y, tuple))


def _dnf(g, bit: dict[str, int], neg: bool, where: str) -> Guard:
    """The guard AST as a cube list (negations pushed to the propositions), bounded by
    :data:`~.guards.MAX_GUARD_CUBES`."""
    _current().tick()
    op = g[0]
    if op == "t":
        return FALSE_GUARD if neg else TRUE_GUARD
    if op == "f":
        return TRUE_GUARD if neg else FALSE_GUARD
    if op == "ap":
        return ((0, bit[g[1]]),) if neg else ((bit[g[1]], 0),)
    if op == "!":
        return _dnf(g[1], bit, not neg, where)
    combine = bounded_and if (op == "&") != neg else bounded_or
    out = _dnf(g[1], bit, neg, where)
    for x in g[2:]:
        out = combine(out, _dnf(x, bit, neg, where), where)
    return out
