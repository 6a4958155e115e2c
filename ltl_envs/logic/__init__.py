"""LTL formulas and Büchi automata, in-process (no Spot or ltl2ba binary needed).

Index
-----
parse(text) -> Formula          Spot and ltl2ba (Spin) syntax; errors name the column (:mod:`.parse`)
Formula                         immutable, hash-consed syntax tree (:mod:`.formula`)
simplify(formula) -> Formula    ltl2ba's rewriting rules and further sound ones (:mod:`.simplify`)
translate(formula) -> Buchi     LTL -> VWAA -> TGBA -> BA after Gastin & Oddoux (:mod:`.translate`)
                                ``backend="spot"``: Spot's automaton as our Buchi (:mod:`.spot_backend`,
                                extra ``ltl-envs[spot]``); ``check_backend`` for ``translator=`` arguments
evaluate(formula, u, v) -> bool reference semantics on lasso words u·v^ω (:mod:`.evaluate`)
Buchi                           state-based Büchi automaton with cube guards (:mod:`.buchi`)
to_hoa / from_hoa               HOA v1 (:mod:`.hoa`)
to_never_claim / from_never_claim   Spin never claims as ltl2ba prints them (:mod:`.never`)
to_dot                          Graphviz (:mod:`.dot`)
intersect / is_empty            product and emptiness of Büchi automata (:mod:`.ops`)
product_graph / has_fair_cycle  reachable product as a sparse graph; generalised Büchi + co-Büchi
                                emptiness by SCCs (:mod:`.ops`); letter_classes (:mod:`.ops`)
strongly_connected_components   scipy.sparse.csgraph SCCs, cyclic_components (:mod:`.scc`)
to_ldba(buchi) -> Ldba          limit-deterministic automaton, Courcoubetis-Yannakakis (:mod:`.ldba`)

Labels and guards
-----------------
A label (letter) is a set of propositions; inside an automaton it is an ``int`` bitmask
over that automaton's ordered ``ap`` tuple. A guard is a DNF of cubes ``(pos, neg)``: a
letter ``l`` satisfies a cube iff ``l & pos == pos and l & neg == 0``. The distance of a
letter to a guard (thesis eq. 3.3) is the fewest propositions to flip,
``min over cubes of popcount((pos & ~l) | (neg & l))`` (:mod:`.guards`).
"""

from __future__ import annotations

from .buchi import Buchi
from .dot import to_dot
from .evaluate import evaluate
from .formula import Formula
from .hoa import from_hoa, to_hoa
from .never import from_never_claim, to_never_claim
from .parse import parse
from .simplify import simplify
from .translate import translate

__all__ = [
    "parse",
    "Formula",
    "simplify",
    "translate",
    "evaluate",
    "Buchi",
    "to_hoa",
    "from_hoa",
    "to_never_claim",
    "from_never_claim",
    "to_dot",
]
