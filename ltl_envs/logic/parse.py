"""Parse LTL text in Spot and ltl2ba (Spin) syntax into :class:`~.formula.Formula` trees.

The formulas of the thesis (Def. 2.4) are written as users of Spot and ltl2ba write them:

================================  =====================================================
``G``, ``[]``                     always
``F``, ``<>``                     eventually
``X``                             next
``U`` / ``R``, ``V``              until / release
``W`` / ``M``                     weak until / strong release
``!``, ``~``                      not
``&``, ``&&``, ``/\\``             and
``|``, ``||``, ``\\/``             or
``->``, ``=>``, ``-->``           implies (right-associative)
``<->``, ``<=>``, ``<-->``        equivalence (right-associative)
``^``, ``xor``                    exclusive or
``true`` ``1``, ``false`` ``0``   constants (lowercase only: ``True`` is a proposition)
================================  =====================================================

Precedence is Spot's (the ``%right``/``%left`` table of Spot's ``parsetl.yy``), loosest
first: ``-> <->`` (right-associative), ``|``, ``xor``, ``&`` (left), ``U R V W M`` (right),
then the unary ``! X F G [] <>``; so ``F a U b`` is ``(F a) U b``, ``a U b & c`` is
``(a U b) & c`` and ``a -> b -> c`` is ``a -> (b -> c)``.

Propositions are identifiers ``[A-Za-z_][A-Za-z0-9_]*`` or double-quoted text (``"any
text"``, with ``\\"`` and ``\\\\`` escapes). As in Spot, an identifier starting with ``F``,
``G`` or ``X`` is that unary operator applied to the rest (``GFa`` is ``G F a``) unless
its second character is a digit (``X1`` is a proposition); the binary operator letters do
not break identifiers (``aUb`` and ``Room1`` are propositions).

When binary operators are mixed without parentheses, Spot's precedence applies (ltl2ba's and
Spin's may differ); ``str(f)`` parenthesises every binary operand, so printed formulas do not
depend on it.

Every malformed input raises :class:`~ltl_envs.errors.LtlSyntaxError` with the 0-based
column of the problem. The parser is an operator-precedence (shunting-yard) loop with no
recursion, so deep nesting cannot overflow Python's stack; formulas whose syntax tree is deeper
than :data:`MAX_DEPTH` (:data:`.formula.MAX_DEPTH`, counted on the built tree, where ``&``/``|``
chains are flat) are rejected because the rest of the library walks trees recursively.
"""

from __future__ import annotations

from functools import lru_cache

from ..errors import LtlSyntaxError
from .formula import (
    FALSE,
    TRUE,
    Always,
    And,
    Ap,
    Equiv,
    Eventually,
    Formula,
    Implies,
    Next,
    Not,
    Or,
    Release,
    StrongRelease,
    Until,
    WeakUntil,
    Xor,
)
from .formula import MAX_DEPTH

__all__ = ["parse", "MAX_DEPTH"]


# binary operators: canonical op -> (precedence, right-associative, constructor)
_BINARY = {
    "->": (1, True, Implies),
    "<->": (1, True, Equiv),
    "|": (2, False, Or),
    "xor": (3, False, Xor),
    "&": (4, False, And),
    "U": (5, True, Until),
    "R": (5, True, Release),
    "W": (5, True, WeakUntil),
    "M": (5, True, StrongRelease),
}
_PREFIX = {"!": Not, "X": Next, "F": Eventually, "G": Always}

# symbolic spellings, longest first so that "<->" wins over "<>" and "->" over "-"
_SYMBOLS = sorted(
    [
        ("<-->", "bin", "<->"), ("<->", "bin", "<->"), ("<=>", "bin", "<->"),
        ("-->", "bin", "->"), ("->", "bin", "->"), ("=>", "bin", "->"),
        ("&&", "bin", "&"), ("&", "bin", "&"), ("/\\", "bin", "&"),
        ("||", "bin", "|"), ("|", "bin", "|"), ("\\/", "bin", "|"),
        ("^", "bin", "xor"),
        ("!", "pre", "!"), ("~", "pre", "!"),
        ("[]", "pre", "G"), ("<>", "pre", "F"),
        ("(", "(", "("), (")", ")", ")"),
    ],
    key=lambda s: -len(s[0]),
)
_KEYWORDS = {
    "U": ("bin", "U"), "R": ("bin", "R"), "V": ("bin", "R"), "W": ("bin", "W"),
    "M": ("bin", "M"), "xor": ("bin", "xor"),
    "true": ("atom", TRUE), "false": ("atom", FALSE),
}
_IDENT_START = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ_")
_DIGITS = frozenset("0123456789")
# "." inside a name qualifies a proposition by its robot (``r4.u``: robot r4 is at u; thesis eq. 4.2)
_IDENT_CHARS = _IDENT_START | _DIGITS | {"."}

# a token: (kind, value, position, source text); kind in atom pre bin ( ) end
_Token = tuple


def _tokens(text: str) -> list[_Token]:
    out: list[_Token] = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c.isspace():
            i += 1
            continue
        if c == '"':
            j = i + 1
            chars = []
            while j < n and text[j] != '"':
                if text[j] == "\\" and j + 1 < n:
                    j += 1
                chars.append(text[j])
                j += 1
            if j >= n:
                raise LtlSyntaxError("unterminated quoted proposition (missing closing '\"')", text, i)
            name = "".join(chars)
            if not name:
                raise LtlSyntaxError("empty quoted proposition name", text, i)
            out.append(("atom", Ap(name), i, text[i:j + 1]))
            i = j + 1
            continue
        if c in _IDENT_START:
            if c in "FGX" and not (i + 1 < n and text[i + 1] in _DIGITS):
                out.append(("pre", c, i, c))  # GFa = G F a, as in Spot
                i += 1
                continue
            j = i + 1
            while j < n and text[j] in _IDENT_CHARS:
                j += 1
            word = text[i:j]
            kind, value = _KEYWORDS.get(word, ("atom", None))
            out.append((kind, Ap(word) if value is None else value, i, word))
            i = j
            continue
        if c in "01" and not (i + 1 < n and text[i + 1] in _IDENT_CHARS):
            out.append(("atom", TRUE if c == "1" else FALSE, i, c))
            i += 1
            continue
        for sym, kind, value in _SYMBOLS:
            if text.startswith(sym, i):
                out.append((kind, value, i, sym))
                i += len(sym)
                break
        else:
            hint = ""
            if c in _DIGITS:
                hint = "; the only numeric constants are 1 (true) and 0 (false)"
            elif c in "=<-":
                hint = "; did you mean '->' or '<->'?"
            raise LtlSyntaxError(f"unexpected character {c!r}{hint}", text, i)
    out.append(("end", None, len(text.rstrip()), "end of input"))
    return out


def _parse(text: str) -> Formula:
    if not text.strip():
        raise LtlSyntaxError("empty formula: expected an LTL formula such as 'G F a'", text, 0)
    tokens = _tokens(text)
    output: list[Formula] = []
    ops: list[_Token] = []  # pending prefix operators, binary operators and '('

    def reduce() -> None:
        kind, value, pos, src = ops.pop()
        if kind == "pre":
            node = _PREFIX[value](output.pop())
        else:
            b, a = output.pop(), output.pop()
            node = _BINARY[value][2](a, b)
        if node.depth > MAX_DEPTH:
            raise LtlSyntaxError(
                f"formula nested too deeply ({node.depth} levels, more than the {MAX_DEPTH} of "
                f"ltl_envs.logic.formula.MAX_DEPTH; '&'/'|' chains count as one level)", text, pos)
        output.append(node)

    expect_operand = True
    prev: _Token | None = None
    for tok in tokens:
        kind, value, pos, src = tok
        if expect_operand:
            if kind == "atom":
                output.append(value)
                expect_operand = False
            elif kind in ("pre", "("):
                ops.append(tok)
            elif prev is None:
                raise LtlSyntaxError(f"expected a formula before {src!r}", text, pos)
            else:
                got = f", got {src!r}" if kind == "bin" else ""  # the caret shows ')' or the end
                raise LtlSyntaxError(f"expected a formula after {prev[3]!r}{got}", text, pos)
        elif kind == "bin":
            prec, right, _ = _BINARY[value]
            while ops:
                top = ops[-1]
                if top[0] == "pre":
                    reduce()
                elif top[0] == "bin":
                    p = _BINARY[top[1]][0]
                    if p > prec or (p == prec and not right):
                        reduce()
                    else:
                        break
                else:
                    break
            ops.append(tok)
            expect_operand = True
        elif kind == ")":
            while ops and ops[-1][0] != "(":
                reduce()
            if not ops:
                raise LtlSyntaxError("unmatched ')'", text, pos)
            ops.pop()
        elif kind == "end":
            while ops:
                if ops[-1][0] == "(":
                    raise LtlSyntaxError("unmatched '(' (missing ')')", text, ops[-1][2])
                reduce()
        else:
            raise LtlSyntaxError(
                f"unexpected {src!r} after a complete formula (missing an operator such as '&'?)",
                text, pos)
        prev = tok
    assert len(output) == 1
    return output[0]


@lru_cache(maxsize=4096)
def _parse_cached(text: str) -> Formula:
    return _parse(text)


def parse(text: str | Formula) -> Formula:
    """Parse an LTL formula written in Spot or ltl2ba (Spin) syntax.

    Parameters
    ----------
    text : str or Formula
        The formula text (a :class:`Formula` is returned unchanged).

    Returns
    -------
    Formula
        The hash-consed syntax tree; ``parse(str(f)) is f`` for every formula ``f``.

    Raises
    ------
    LtlSyntaxError
        On malformed text; ``position`` is the 0-based column of the problem.

    Examples
    --------
    >>> str(parse("[]<>a && !(b U c)"))
    '!(b U c) & G F a'
    >>> parse("a U b & c") is parse("(a U b) & c")
    True
    """
    if isinstance(text, Formula):
        return text
    if not isinstance(text, str):
        raise TypeError(f"parse() expects the formula as a str, got {type(text).__name__}")
    return _parse_cached(text)
