"""The ``ltl-envs`` command line: ``translate`` here, every other subcommand found through entry points.

Subcommands
-----------
``ltl-envs translate FORMULA [--format never|hoa|dot] [--stats] [--no-simplify] [--backend own|spot]``
    Translate an LTL formula (Spot or ltl2ba syntax) to a Büchi automaton and print it on
    stdout: a Spin never claim as ltl2ba prints it (default), HOA v1, or Graphviz dot.
    ``--backend spot`` uses Spot's translator (extra ``ltl-envs[spot]``) instead of ours.
    ``--stats`` prints one line ``states N transitions T seconds S`` on **stderr**, so
    stdout stays a valid automaton file (``transitions`` counts guard cubes, as ltl2ba does).
``ltl-envs plan``, ``ltl-envs export-fts``
    The model-checking planner (registered by ``planners.cli``).
``ltl-envs bench``
    The baseline benchmark suite (registered by ``benchmarks.__main__``).

Why entry points
----------------
Dependencies point one way: ``planners`` and ``benchmarks`` import ``ltl_envs``, and ``ltl_envs``
never imports them, not even lazily. So this module does not know the planner's or the
benchmarks' commands: they register themselves in the entry-point group ``ltl_envs.commands``
(``pyproject.toml``, ``[project.entry-points."ltl_envs.commands"]``), each a function
``main(argv) -> int`` whose docstring's first line is its summary, and :func:`commands` finds
them with :func:`importlib.metadata.entry_points`. ``translate`` needs only ``ltl_envs`` and is
native. A third-party package can add its own commands the same way; the helpers they share (the
exit-status convention: ``run_command``, ``command_parser``, ``EXIT_STATUS``) are in :mod:`ltl_envs.command`.

Exit status (the same for every subcommand, run through :func:`ltl_envs.command.run_command`): 0 on success;
1 for a user error — every ``LtlEnvsError`` (bad formula, scenario, parameter, infeasible task,
missing optional dependency) and every ``OSError`` on a file the command was told to read or
write — reported as one line ``ltl-envs COMMAND: message`` on stderr, never a traceback;
2 for a usage error (unknown command or option, missing argument), with argparse's usage line.
"""

from __future__ import annotations

import sys
import time
from typing import Callable, Sequence

from .command import EXIT_STATUS, Command, command_parser, run_command  # noqa: F401 - also importable from here
from .errors import did_you_mean, one_line  # noqa: F401

__all__ = ["main", "commands", "ENTRY_POINT_GROUP"]

#: the entry-point group other packages register ``ltl-envs`` subcommands in
ENTRY_POINT_GROUP = "ltl_envs.commands"

_FORMATS = ("never", "hoa", "dot")


def _translate(argv: Sequence[str]) -> int:
    """translate an LTL formula to a Büchi automaton (never claim, HOA or dot)"""
    from .logic.translate import BACKENDS

    p = command_parser("ltl-envs translate",
                       "Translate an LTL formula (Spot or ltl2ba syntax, e.g. '[]<>a && !b U c') to a "
                       "state-based Büchi automaton.")
    p.add_argument("formula", metavar="FORMULA", help="the LTL formula (quote it for the shell)")
    p.add_argument("--format", "-f", choices=_FORMATS, default="never",
                   help="output format: Spin never claim (default), HOA v1, or Graphviz dot")
    p.add_argument("--stats", action="store_true", help="print 'states N transitions T seconds S' on stderr")
    p.add_argument("--no-simplify", dest="simplify", action="store_false",
                   help="skip the LTL rewriting before translation (automaton reductions still apply)")
    p.add_argument("--max-states", type=int, default=None, metavar="N",
                   help="refuse automata larger than N states (default: translate's DEFAULT_MAX_STATES)")
    p.add_argument("--timeout", type=float, default=None, metavar="S",
                   help="give up after S seconds (default: translate's DEFAULT_TIMEOUT)")
    p.add_argument("--backend", choices=BACKENDS, default="own",
                   help="translator: own (in-process, default) or spot (Spot 2.13, pip install 'ltl-envs[spot]')")
    ns = p.parse_args(list(argv))
    from .logic.parse import parse
    from .logic.translate import translate

    formula = parse(ns.formula)
    start = time.perf_counter()
    buchi = translate(formula, backend=ns.backend, simplify=ns.simplify, max_states=ns.max_states,
                      timeout=ns.timeout)
    seconds = time.perf_counter() - start
    text = {"never": buchi.to_never_claim, "hoa": buchi.to_hoa, "dot": buchi.to_dot}[ns.format]()
    sys.stdout.write(text)
    if ns.stats:
        print(f"states {buchi.n_states} transitions {buchi.n_transitions} seconds {seconds:.6f}",
              file=sys.stderr)
    return 0


def commands() -> dict[str, Callable[[], Command]]:
    """Command name -> loader of its function: ``translate`` and the ``ltl_envs.commands`` entry points."""
    from importlib.metadata import entry_points

    out: dict[str, Callable[[], Command]] = {"translate": lambda: _translate}
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        out.setdefault(ep.name, ep.load)
    return out


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("ltl-envs")
    except PackageNotFoundError:  # run from a checkout that is not installed
        from . import __version__

        return __version__


def _summary(fn: Command) -> str:
    doc = (fn.__doc__ or "").strip()
    return doc.splitlines()[0] if doc else ""


_USAGE = "usage: ltl-envs [-h] [--version] COMMAND [ARGS...]   (ltl-envs COMMAND --help for its options)"


def _help(cmds: dict[str, Callable[[], Command]]) -> str:
    lines = [_USAGE, "", "LTL motion and task planning (M. Guo, KTH 2014): translation, planning, benchmarks.",
             "", "commands:"]
    for name in sorted(cmds):
        try:
            summary = _summary(cmds[name]())
        except ImportError as exc:  # a registered package that cannot be imported
            summary = f"(unavailable: {exc})"
        lines.append(f"  {name:<12} {summary}")
    lines += ["", "options:", "  -h, --help   show this help and exit", "  --version    print the version and exit",
              "", EXIT_STATUS]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``ltl-envs``; returns the exit status.

    Examples
    --------
    >>> main(["translate", "G (a U )"])  # one line with the column goes to stderr
    1
    >>> main(["transalte", "G a"])       # a usage error: did you mean 'translate'?
    2
    """
    args = list(sys.argv[1:] if argv is None else argv)
    cmds = commands()
    if not args:
        print(_USAGE, file=sys.stderr)
        return 2
    if args[0] in ("-h", "--help"):
        print(_help(cmds))
        return 0
    if args[0] == "--version":
        print(f"ltl-envs {_version()}")
        return 0
    name = args[0]
    if name not in cmds:
        print(f"{_USAGE}\nltl-envs: unknown command {name!r}{did_you_mean(name, cmds)} "
              f"(commands: {', '.join(sorted(cmds))}; "
              f"plan, export-fts and bench are registered by the installed planners and benchmarks "
              f"packages: pip install -e .)", file=sys.stderr)
        return 2
    try:
        fn = cmds[name]()
    except ImportError as exc:
        print(f"ltl-envs {name}: cannot load the command: {exc}", file=sys.stderr)
        return 1
    return run_command(f"ltl-envs {name}", fn, args[1:])


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
