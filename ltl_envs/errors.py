"""The exception family of ltl-envs: one base, narrow subclasses.

Each subclass also derives from the builtin a generic handler would expect
(``ValueError`` for bad input), so ``except ValueError`` still catches it.
Messages say what went wrong, where, what was expected, and how to fix it.
"""

from __future__ import annotations

__all__ = [
    "LtlEnvsError",
    "LtlSyntaxError",
    "UnknownPropositionError",
    "AutomatonFormatError",
    "ScenarioError",
    "WorkspaceError",
    "InfeasibleTaskError",
]


class LtlEnvsError(Exception):
    """Base class of every error raised by ltl-envs."""


class LtlSyntaxError(LtlEnvsError, ValueError):
    """A malformed LTL formula; carries the text, the 0-based column and a caret line."""

    def __init__(self, message: str, text: str, position: int) -> None:
        self.text = text
        self.position = position
        self.reason = message
        caret = " " * position + "^"
        super().__init__(f"{message} at column {position + 1}\n    {text}\n    {caret}")


class UnknownPropositionError(LtlEnvsError, ValueError):
    """A task or label names a proposition that the workspace or automaton does not define."""


class AutomatonFormatError(LtlEnvsError, ValueError):
    """A HOA file or never claim that cannot be read; the message names the line."""


class ScenarioError(LtlEnvsError, ValueError):
    """An invalid scenario file; carries the file ``path`` and the offending ``field``."""

    def __init__(self, message: str, path: str | None = None, field: str | None = None) -> None:
        self.path = path
        self.field = field
        self.reason = message
        where = ": ".join(p for p in (path, field) if p)
        super().__init__(f"{where}: {message}" if where else message)


class WorkspaceError(LtlEnvsError, ValueError):
    """An impossible workspace: overlapping partition, start inside an obstacle, unreachable region."""


class InfeasibleTaskError(LtlEnvsError):
    """No plan exists: the hard constraints alone are unsatisfiable, or no relaxation was asked for."""
