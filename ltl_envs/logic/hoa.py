"""Read and write Büchi automata in the Hanoi Omega-Automata format, HOA v1.

:func:`to_hoa` writes a state-based Büchi automaton (``Acceptance: 1 Inf(0)``) with explicit
edge labels over AP indices, one edge per (source, target) whose label is the guard's DNF.

:func:`from_hoa` reads that, and what Spot's ``ltl2tgba`` and ``autfilt`` commonly print:
state- or transition-based Büchi acceptance and generalized Büchi (``Inf(0)&Inf(1)&...``,
``t``, ``f``), explicit labels built from ``t f ! & | ( )`` over AP indices and ``@aliases``,
and state labels. Transition marks and generalized conditions are turned into state-based
Büchi acceptance by the standard counter (degeneralisation) construction, so the result is
always a :class:`~.buchi.Buchi` (thesis Def. 2.6). Implicit labels, alternation and other
acceptance conditions (anything with ``Fin``) are reported, not guessed.
"""

from __future__ import annotations

import re
from collections import deque

from ..errors import AutomatonFormatError
from ._budget import budget as _budget, current as _current
from .buchi import Buchi
from .guards import FALSE_GUARD, TRUE_GUARD, Guard, bounded_and, bounded_not, bounded_or, guard_to_str

__all__ = ["to_hoa", "from_hoa"]


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def to_hoa(buchi: Buchi) -> str:
    """HOA v1 text of a state-based Büchi automaton.

    Examples
    --------
    >>> from ltl_envs.logic.guards import TRUE_GUARD
    >>> a = Buchi(("a",), [[(0, TRUE_GUARD), (1, ((1, 0),))], [(1, TRUE_GUARD)]], [0], [1],
    ...           formula="F a")
    >>> print(to_hoa(a), end="")
    HOA: v1
    name: "F a"
    States: 2
    Start: 0
    AP: 1 "a"
    acc-name: Buchi
    Acceptance: 1 Inf(0)
    properties: trans-labels explicit-labels state-acc
    --BODY--
    State: 0 "q0"
    [t] 0
    [0] 1
    State: 1 "q1" {0}
    [t] 1
    --END--
    """
    lines = ["HOA: v1"]
    if buchi.formula is not None:
        lines.append(f"name: {_quote(str(buchi.formula))}")
    lines.append(f"States: {buchi.n_states}")
    lines.extend(f"Start: {q}" for q in sorted(buchi.initial))
    lines.append(" ".join([f"AP: {len(buchi.ap)}", *(_quote(p) for p in buchi.ap)]))
    lines.append("acc-name: Buchi")
    lines.append("Acceptance: 1 Inf(0)")
    props = "properties: trans-labels explicit-labels state-acc"
    if buchi.is_deterministic:
        props += " deterministic"
    lines.append(props)
    lines.append("--BODY--")
    for q, out in enumerate(buchi.edges):
        acc = " {0}" if q in buchi.accepting else ""
        lines.append(f"State: {q} {_quote(buchi.names[q])}{acc}")
        for t, g in out:
            lines.append(f"[{guard_to_str(g, buchi.ap, 'hoa')}] {t}")
    lines.append("--END--")
    return "\n".join(lines) + "\n"


# ---- reading --------------------------------------------------------------------------------
_TOKEN = re.compile(r"""
    (?P<ws>[ \t\r]+) | (?P<nl>\n) | (?P<comment>/\*.*?\*/)
  | (?P<string>"(?:\\.|[^"\\])*")
  | (?P<header>[A-Za-z_][A-Za-z0-9_-]*:)
  | (?P<marker>--BODY--|--END--|--ABORT--)
  | (?P<alias>@[A-Za-z0-9_-]+)
  | (?P<ident>[A-Za-z_][A-Za-z0-9_-]*)
  | (?P<int>[0-9]+)
  | (?P<punct>[\[\]{}()&|!])
""", re.VERBOSE | re.DOTALL)


class _Tokens:
    def __init__(self, text: str) -> None:
        self.items: list[tuple[str, str, int]] = []  # (kind, text, line)
        line, i = 1, 0
        while i < len(text):
            m = _TOKEN.match(text, i)
            if m is None:
                raise AutomatonFormatError(f"HOA line {line}: unexpected character {text[i]!r}")
            kind = m.lastgroup
            value = m.group()
            if kind not in ("ws", "nl", "comment"):
                self.items.append((kind, value, line))
            line += value.count("\n")
            i = m.end()
        self.pos = 0
        self.last_line = line

    def peek(self) -> tuple[str, str, int]:
        if self.pos < len(self.items):
            return self.items[self.pos]
        return ("eof", "end of text", self.last_line)

    def next(self) -> tuple[str, str, int]:
        tok = self.peek()
        self.pos += 1
        return tok

    def expect(self, kind: str, what: str, value: str | None = None) -> tuple[str, str, int]:
        tok = self.next()
        if tok[0] != kind or (value is not None and tok[1] != value):
            raise AutomatonFormatError(f"HOA line {tok[2]}: expected {what}, got {tok[1]!r}")
        return tok


def _unquote(s: str) -> str:
    return re.sub(r"\\(.)", r"\1", s[1:-1])


def _int(tok: tuple[str, str, int], what: str) -> int:
    if tok[0] != "int":
        raise AutomatonFormatError(f"HOA line {tok[2]}: expected {what}, got {tok[1]!r}")
    if len(tok[1]) > 18:
        raise AutomatonFormatError(f"HOA line {tok[2]}: {what}: the number {tok[1][:20]}... is too large")
    return int(tok[1])


MAX_LABEL_DEPTH = 64
"""Deepest nesting of ``!`` and ``(`` in a label (HOA) or guard (never claim) the readers accept."""


def _label(toks: _Tokens, n_ap: int, aliases: dict[str, Guard]) -> Guard:
    """label-expr ::= disjunction of conjunctions of (t f int @alias !x (expr)), as a DNF;
    ``!`` and ``(`` may nest at most :data:`MAX_LABEL_DEPTH` deep."""
    depth = 0

    def nested(line: int, parse):
        nonlocal depth
        depth += 1
        if depth > MAX_LABEL_DEPTH:
            raise AutomatonFormatError(
                f"HOA line {line}: a label nests '!' and '(' more than {MAX_LABEL_DEPTH} deep")
        out = parse()
        depth -= 1
        return out

    def atom() -> Guard:
        kind, value, line = toks.next()
        if kind == "punct" and value == "!":
            return bounded_not(nested(line, atom), f"HOA line {line}")
        if kind == "punct" and value == "(":
            g = nested(line, disj)
            toks.expect("punct", "')' closing a label", ")")
            return g
        if kind == "ident" and value in ("t", "f"):
            return TRUE_GUARD if value == "t" else FALSE_GUARD
        if kind == "int":
            i = int(value)
            if i >= n_ap:
                raise AutomatonFormatError(
                    f"HOA line {line}: label uses AP index {i} but AP declares {n_ap} propositions")
            return ((1 << i, 0),)
        if kind == "alias":
            if value not in aliases:
                raise AutomatonFormatError(f"HOA line {line}: undefined alias {value}")
            return aliases[value]
        raise AutomatonFormatError(
            f"HOA line {line}: expected a label (t, f, an AP index, !, or '('), got {value!r}")

    def conj() -> Guard:
        g = atom()
        while toks.peek()[:2] == ("punct", "&"):
            line = toks.next()[2]
            g = bounded_and(g, atom(), f"HOA line {line}")
        return g

    def disj() -> Guard:
        g = conj()
        while toks.peek()[:2] == ("punct", "|"):
            line = toks.next()[2]
            g = bounded_or(g, conj(), f"HOA line {line}")
        return g

    return disj()


def _acceptance(toks: _Tokens, line: int) -> tuple[int, list[int] | None]:
    """Parse ``Acceptance: n cond``; returns (n, Inf sets), with None for ``f`` (nothing accepted).

    Only ``t``, ``f`` and conjunctions of ``Inf(i)`` (generalized Büchi) are supported.
    """
    n = _int(toks.next(), "the number of acceptance sets after 'Acceptance:'")
    items: list[tuple[str, str, int]] = []
    while toks.peek()[0] not in ("header", "marker", "eof"):
        items.append(toks.next())
    cond = "".join(f" {v} " if v in ("&", "|") else v for _, v, _ in items)
    unsupported = AutomatonFormatError(
        f"HOA line {line}: unsupported acceptance condition '{n} {cond}'; only Büchi and "
        f"generalized Büchi (t, f, or a conjunction of Inf(i)) can be read")
    pos = 0

    def take(value: str | None = None):
        nonlocal pos
        if pos >= len(items) or (value is not None and items[pos][1] != value):
            got = items[pos][1] if pos < len(items) else "end of the condition"
            raise AutomatonFormatError(
                f"HOA line {line}: malformed acceptance condition '{n} {cond}': expected "
                f"{value or 'more'}, got {got!r}")
        pos += 1
        return items[pos - 1]

    def atom() -> list[int] | None:  # Inf sets of a conjunction, None for false
        kind, value, _ = take()
        if value == "t":
            return []
        if value == "f":
            return None
        if value == "(":
            inner = conj()
            take(")")
            return inner
        if value in ("Inf", "Fin"):
            take("(")
            if pos < len(items) and items[pos][1] == "!":
                raise unsupported
            i = _int(take(), "an acceptance set number")
            take(")")
            if value == "Fin":
                raise unsupported
            if i >= n:
                raise AutomatonFormatError(f"HOA line {line}: Inf({i}) uses a set beyond the {n} declared")
            return [i]
        raise AutomatonFormatError(
            f"HOA line {line}: malformed acceptance condition '{n} {cond}': unexpected {value!r}")

    def conj() -> list[int] | None:
        out = atom()
        while pos < len(items) and items[pos][1] in ("&", "|"):
            if items[pos][1] == "|":
                raise unsupported
            take()
            nxt = atom()
            out = None if out is None or nxt is None else out + nxt
        return out

    infs = conj() if items else []
    if pos != len(items):
        if items[pos][1] == "|":
            raise unsupported
        raise AutomatonFormatError(
            f"HOA line {line}: malformed acceptance condition '{n} {cond}': unexpected {items[pos][1]!r}")
    return n, (None if infs is None else sorted(set(infs)))


def from_hoa(text: str, *, max_states: int | None = None, timeout: float | None = None) -> Buchi:
    """Read one automaton in HOA v1 format as a state-based Büchi automaton.

    ``max_states`` and ``timeout`` bound the work as in :func:`~.translate.translate`
    (defaults :data:`~.translate.DEFAULT_MAX_STATES`, :data:`~.translate.DEFAULT_TIMEOUT`):
    the declared and the used state numbers, and the states of the degeneralised result.
    Headers ``States:``, ``AP:``, ``Acceptance:`` and ``name:`` may appear once, a ``Start:``
    state once and a ``State:`` block once per state; a state count or number larger than
    the text itself could describe is refused before anything is allocated. Guards are
    kept as cube lists (:func:`~.guards.bounded_not` and friends).

    Raises
    ------
    AutomatonFormatError
        Naming the line and what was expected, or the unsupported feature.
    ResourceLimitError
        Past ``max_states``, ``timeout`` or a guard of more than
        :data:`~.guards.MAX_GUARD_CUBES` cubes.
    """
    if not isinstance(text, str):
        raise TypeError(f"from_hoa() expects the text as a str, got {type(text).__name__}")
    try:
        with _budget("from_hoa", max_states, timeout):
            return _read(text)
    except RecursionError:
        raise AutomatonFormatError("HOA: a label or guard is nested too deeply to read") from None


def _read(text: str) -> Buchi:
    toks = _Tokens(text)
    tok = toks.next()
    if tok[:2] != ("header", "HOA:"):
        raise AutomatonFormatError(f"HOA line {tok[2]}: expected 'HOA: v1' at the start, got {tok[1]!r}")
    version = toks.next()
    if version[1] != "v1":
        raise AutomatonFormatError(f"HOA line {version[2]}: unsupported HOA version {version[1]!r}; expected v1")
    n_states: int | None = None
    starts: list[int] = []
    ap: list[str] | None = None
    aliases: dict[str, Guard] = {}
    acc: tuple[int, list[int] | None] | None = None
    name: str | None = None
    seen: dict[str, int] = {}
    limits = _current()
    while True:
        kind, value, line = toks.next()
        if kind == "marker" and value == "--BODY--":
            break
        if kind != "header":
            raise AutomatonFormatError(f"HOA line {line}: expected a header item or --BODY--, got {value!r}")
        limits.tick()
        if value in ("States:", "AP:", "Acceptance:", "name:"):
            if value in seen:
                raise AutomatonFormatError(
                    f"HOA line {line}: a second '{value}' header (the first is on line {seen[value]}); "
                    f"each may appear once")
            seen[value] = line
        if value == "States:":
            n_states = _state_number(toks.next(), "a state count after 'States:'", text, limits)
        elif value == "Start:":
            start = _state_number(toks.next(), "a state number after 'Start:'", text, limits)
            if start in starts:
                raise AutomatonFormatError(f"HOA line {line}: 'Start: {start}' is given twice")
            starts.append(start)
            if toks.peek()[:2] == ("punct", "&"):
                raise AutomatonFormatError(f"HOA line {line}: conjunctive initial states (alternating "
                                           f"automata) are not supported")
        elif value == "AP:":
            count = _int(toks.next(), "the number of propositions after 'AP:'")
            ap = []
            for _ in range(count):
                s = toks.expect("string", "a quoted proposition name")
                prop = _unquote(s[1])
                if prop in ap:
                    raise AutomatonFormatError(
                        f"HOA line {s[2]}: proposition {prop!r} is listed twice in 'AP:'; "
                        f"each atomic proposition must be named once")
                ap.append(prop)
        elif value == "Alias:":
            alias = toks.expect("alias", "an @alias name after 'Alias:'")[1]
            if ap is None:
                raise AutomatonFormatError(f"HOA line {line}: 'Alias:' must come after 'AP:'")
            aliases[alias] = _label(toks, len(ap), aliases)
        elif value == "Acceptance:":
            acc = _acceptance(toks, line)
        elif value == "name:":
            name = _unquote(toks.expect("string", "a quoted name after 'name:'")[1])
        else:  # acc-name, properties, tool, and any other header: ignored
            while toks.peek()[0] not in ("header", "marker", "eof"):
                toks.next()
    if acc is None:
        raise AutomatonFormatError(f"HOA line {line}: missing 'Acceptance:' header before --BODY--")
    if ap is None:
        ap = []
    n_sets, infs = acc

    # body
    edges: dict[int, list[tuple[int, Guard, frozenset[int]]]] = {}
    state_marks: dict[int, frozenset[int]] = {}
    names: dict[int, str] = {}
    current: int | None = None
    block_lines: dict[int, int] = {}
    state_label: Guard | None = None
    while True:
        kind, value, line = toks.next()
        if kind == "marker" and value == "--END--":
            break
        if kind == "marker" and value == "--ABORT--":
            raise AutomatonFormatError(f"HOA line {line}: the automaton was aborted (--ABORT--)")
        if kind == "eof":
            raise AutomatonFormatError(f"HOA line {line}: expected --END--, reached the end of the text")
        limits.tick()
        if kind == "header" and value == "State:":
            state_label = None
            if toks.peek()[:2] == ("punct", "["):
                toks.next()
                state_label = _label(toks, len(ap), aliases)
                toks.expect("punct", "']' closing the state label", "]")
            current = _state_number(toks.next(), "a state number after 'State:'", text, limits)
            if current in block_lines:
                raise AutomatonFormatError(
                    f"HOA line {line}: a second 'State: {current}' block (the first is on line "
                    f"{block_lines[current]}); each state has one block")
            block_lines[current] = line
            if toks.peek()[0] == "string":
                names[current] = _unquote(toks.next()[1])
            state_marks[current] = _marks(toks, n_sets)
            edges.setdefault(current, [])
            continue
        if current is None:
            raise AutomatonFormatError(f"HOA line {line}: expected 'State:' to start the body, got {value!r}")
        if kind == "punct" and value == "[":
            if state_label is not None:
                raise AutomatonFormatError(f"HOA line {line}: edge label on a state that has a state label")
            guard = _label(toks, len(ap), aliases)
            toks.expect("punct", "']' closing the edge label", "]")
            dst_tok = toks.next()
        elif kind == "int":
            if state_label is None:
                raise AutomatonFormatError(
                    f"HOA line {line}: implicit (unlabelled) edges are not supported; "
                    f"write explicit labels such as [0&!1]")
            guard, dst_tok = state_label, (kind, value, line)
        else:
            raise AutomatonFormatError(f"HOA line {line}: expected an edge '[label] target' or 'State:', "
                                       f"got {value!r}")
        dst = _state_number(dst_tok, "a target state after the edge label", text, limits)
        if toks.peek()[:2] == ("punct", "&"):
            raise AutomatonFormatError(f"HOA line {line}: conjunctive targets (alternating automata) "
                                       f"are not supported")
        edges[current].append((dst, guard, _marks(toks, n_sets)))
    trailing = toks.peek()
    if trailing[0] != "eof":
        raise AutomatonFormatError(f"HOA line {trailing[2]}: expected the end of the text after --END-- "
                                   f"(one automaton per text), got {trailing[1]!r}")
    used = set(edges) | set(starts) | {d for out in edges.values() for d, _, _ in out}
    n = n_states if n_states is not None else (max(used) + 1 if used else 0)
    for q in used:
        if q >= n:
            raise AutomatonFormatError(f"HOA: state {q} is used but 'States:' declares {n}")
    return _degeneralise(ap, n, starts, edges, state_marks, names, infs, name)


def _state_number(tok: tuple[str, str, int], what: str, text: str, limits) -> int:
    """A state count or number, refused when no text of this size could describe that many
    states (each needs a character at least) or when it passes ``max_states``."""
    k = _int(tok, what)
    if k > len(text):
        raise AutomatonFormatError(
            f"HOA line {tok[2]}: {what.split(' after')[0]} {tok[1][:20]} is larger than this "
            f"{len(text)}-character text could describe")
    limits.states(k, "states (declared or numbered)")
    return k


def _marks(toks: _Tokens, n_sets: int) -> frozenset[int]:
    if toks.peek()[:2] != ("punct", "{"):
        return frozenset()
    toks.next()
    out = set()
    while True:
        tok = toks.next()
        if tok[:2] == ("punct", "}"):
            return frozenset(out)
        i = _int(tok, "an acceptance set number or '}'")
        if i >= n_sets:
            raise AutomatonFormatError(f"HOA line {tok[2]}: acceptance set {i} beyond the {n_sets} declared")
        out.add(i)


def _degeneralise(ap, n, starts, edges, state_marks, names, infs, formula) -> Buchi:
    """State-based Büchi automaton from marked states/edges and a conjunction of Inf sets."""
    default = [names.get(q, f"q{q}") for q in range(n)]
    out_edges = [[(d, g) for d, g, _ in edges.get(q, [])] for q in range(n)]
    if infs is None:  # Acceptance f: no run is accepting
        return Buchi(ap, out_edges, starts, [], names=default, formula=formula)
    if not infs:  # Acceptance t: every infinite run is accepting
        return Buchi(ap, out_edges, starts, range(n), names=default, formula=formula)
    edge_marked = any(m for out in edges.values() for _, _, m in out)
    if len(infs) == 1 and not edge_marked:
        acc = [q for q in range(n) if infs[0] in state_marks.get(q, ())]
        return Buchi(ap, out_edges, starts, acc, names=default, formula=formula)
    # counter construction: (q, j) waits for Inf set infs[j]; level k = all seen (accepting)
    k = len(infs)

    def advance(j: int, marks: frozenset[int]) -> int:
        j = 0 if j == k else j
        while j < k and infs[j] in marks:
            j += 1
        return j

    index: dict[tuple[int, int], int] = {}
    order: deque[tuple[int, int]] = deque()
    for q in sorted(set(starts)):
        index[(q, 0)] = len(index)
        order.append((q, 0))
    rows: list[list[tuple[int, Guard]]] = []
    done: list[tuple[int, int]] = []
    limits = _current()
    while order:
        limits.states(len(index), "degeneralised states")
        q, j = order.popleft()
        done.append((q, j))
        row = []
        for d, g, m in edges.get(q, []):
            nj = advance(j, m | state_marks.get(q, frozenset()))
            key = (d, nj)
            if key not in index:
                index[key] = len(index)
                order.append(key)
            row.append((index[key], g))
        rows.append(row)
    # rows were appended in BFS order, which is the index order
    new_names = [f"{default[q]}#{j}" for q, j in done]
    accepting = [i for i, (q, j) in enumerate(done) if j == k]
    return Buchi(ap, rows, [index[(q, 0)] for q in set(starts)], accepting,
                 names=new_names, formula=formula)

