"""The ``ltl-envs`` command line.

Subcommands
-----------
``ltl-envs translate FORMULA [--format never|hoa|dot] [--stats] [--no-simplify]``
    Translate an LTL formula (Spot or ltl2ba syntax) to a Büchi automaton and print it on
    stdout: a Spin never claim as ltl2ba prints it (default), HOA v1, or Graphviz dot.
    ``--stats`` prints one line ``states N transitions T seconds S`` on **stderr**, so
    stdout stays a valid automaton file (``transitions`` counts guard cubes, as ltl2ba does).
``ltl-envs plan ARGS...``
    The model-checking planner (``planners.cli.plan_main``).
``ltl-envs bench ARGS...``
    The baseline benchmark suite (``python -m benchmarks baselines ARGS...``).

Exit status: 0 on success, 2 for a usage or LTL syntax error (the message, with a caret
under the offending column, goes to stderr; no traceback), 1 for other ltl-envs errors.
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Sequence

from .errors import LtlEnvsError, LtlSyntaxError

__all__ = ["main", "build_parser"]

_FORMATS = ("never", "hoa", "dot")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``ltl-envs``."""
    parser = argparse.ArgumentParser(
        prog="ltl-envs",
        description="LTL motion and task planning (M. Guo, KTH 2014): translation, planning, benchmarks.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    tr = sub.add_parser("translate", help="translate an LTL formula to a Büchi automaton",
                        description="Translate an LTL formula (Spot or ltl2ba syntax, e.g. "
                                    "'[]<>a && !b U c') to a state-based Büchi automaton.")
    tr.add_argument("formula", metavar="FORMULA", help="the LTL formula (quote it for the shell)")
    tr.add_argument("--format", "-f", choices=_FORMATS, default="never",
                    help="output format: Spin never claim (default), HOA v1, or Graphviz dot")
    tr.add_argument("--stats", action="store_true",
                    help="print 'states N transitions T seconds S' on stderr")
    tr.add_argument("--no-simplify", dest="simplify", action="store_false",
                    help="skip the LTL rewriting before translation (automaton reductions still apply)")
    tr.set_defaults(handler=_translate)

    pl = sub.add_parser("plan", help="plan with the model-checking baseline (planners.cli)",
                        add_help=False)
    pl.add_argument("args", nargs=argparse.REMAINDER)
    pl.set_defaults(handler=_plan)

    be = sub.add_parser("bench", help="run the baseline benchmarks (python -m benchmarks baselines)",
                        add_help=False)
    be.add_argument("args", nargs=argparse.REMAINDER)
    be.set_defaults(handler=_bench)
    return parser


def _translate(ns: argparse.Namespace) -> int:
    from .logic.parse import parse

    formula = parse(ns.formula)  # LtlSyntaxError is reported by main()
    from .logic.translate import translate

    start = time.perf_counter()
    buchi = translate(formula, simplify=ns.simplify)
    seconds = time.perf_counter() - start
    if ns.format == "never":
        text = buchi.to_never_claim()
    elif ns.format == "hoa":
        text = buchi.to_hoa()
    else:
        text = buchi.to_dot()
    sys.stdout.write(text)
    if ns.stats:
        print(f"states {buchi.n_states} transitions {buchi.n_transitions} seconds {seconds:.6f}",
              file=sys.stderr)
    return 0


def _plan(ns: argparse.Namespace) -> int:
    try:
        from planners.cli import plan_main
    except ImportError as err:
        return _missing("plan", "planners.cli", err)
    return int(plan_main(list(ns.args)) or 0)


def _bench(ns: argparse.Namespace) -> int:
    try:
        from benchmarks.__main__ import main as bench_main
    except ImportError as err:
        return _missing("bench", "benchmarks", err)
    return int(bench_main(["baselines", *ns.args]) or 0)


def _missing(command: str, module: str, err: ImportError) -> int:
    print(f"ltl-envs {command}: cannot import {module} ({err}); run from a checkout or install "
          f"ltl-envs with its planners and benchmarks packages", file=sys.stderr)
    return 1


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``ltl-envs``; returns the exit status.

    Examples
    --------
    >>> main(["translate", "G (a U )"])  # the message and a caret go to stderr
    2
    """
    args = list(sys.argv[1:] if argv is None else argv)
    passthrough = {"plan": _plan, "bench": _bench}
    if args and args[0] in passthrough:  # hand every further argument (even --help) over
        ns = argparse.Namespace(command=args[0], args=args[1:], handler=passthrough[args[0]])
    else:
        try:
            ns = build_parser().parse_args(args)
        except SystemExit as exit_:  # argparse exits on --help and on usage errors
            return int(exit_.code or 0)
    try:
        return ns.handler(ns)
    except LtlSyntaxError as err:
        print(f"ltl-envs {ns.command}: syntax error: {err}", file=sys.stderr)
        return 2
    except LtlEnvsError as err:
        print(f"ltl-envs {ns.command}: {type(err).__name__}: {err}", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
