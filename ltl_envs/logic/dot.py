"""Graphviz dot text of a Büchi automaton (thesis Def. 2.6) for quick inspection.

Accepting states are double circles, the initial states have an arrow from an invisible
point, and edges are labelled with their guards in Spot syntax (``a & !b | c``).
"""

from __future__ import annotations

from .buchi import Buchi
from .guards import guard_to_str

__all__ = ["to_dot"]


def _esc(text: str) -> str:
    return text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")


def to_dot(buchi: Buchi) -> str:
    """Graphviz ``digraph`` text; render with ``dot -Tsvg``.

    Examples
    --------
    >>> from ltl_envs.logic.guards import TRUE_GUARD
    >>> a = Buchi(("a",), [[(0, TRUE_GUARD), (1, ((1, 0),))], [(1, TRUE_GUARD)]], [0], [1])
    >>> print(to_dot(a), end="")
    digraph "buchi" {
      rankdir=LR;
      node [shape=circle];
      __init0 [shape=point, style=invis, label=""];
      __init0 -> 0;
      0 [label="q0"];
      1 [label="q1", shape=doublecircle];
      0 -> 0 [label="true"];
      0 -> 1 [label="a"];
      1 -> 1 [label="true"];
    }
    """
    title = _esc(str(buchi.formula)) if buchi.formula is not None else "buchi"
    lines = [f'digraph "{title}" {{', "  rankdir=LR;", "  node [shape=circle];"]
    for k, q in enumerate(sorted(buchi.initial)):
        lines.append(f'  __init{k} [shape=point, style=invis, label=""];')
        lines.append(f"  __init{k} -> {q};")
    for q in range(buchi.n_states):
        shape = ", shape=doublecircle" if q in buchi.accepting else ""
        lines.append(f'  {q} [label="{_esc(buchi.names[q])}"{shape}];')
    for q, out in enumerate(buchi.edges):
        for t, g in out:
            lines.append(f'  {q} -> {t} [label="{_esc(guard_to_str(g, buchi.ap, "spot"))}"];')
    lines.append("}")
    return "\n".join(lines) + "\n"
