"""Shared plumbing for benchmark suites: the header line, fixed-width tables, CSV, timing.

Every suite prints one header line (suite, commit, Python, CPU, seed), then a table whose
column names carry their units, and can write the same rows as CSV (``--csv PATH``).
Suites assert nothing: they report what they measured.

Every file a suite or command writes goes through :func:`atomic_path` (a temp file in the
target's folder, then one ``os.replace``: a reader never sees half a file, a crash leaves the old
one), after :func:`check_outputs` has refused any output that is one of the command's inputs or
another of its outputs (the same file by real path or inode, so symlinks and hard links count).
Both live in :mod:`ltl_envs.files`, so the envs' plots and the planner's command use them too.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import os
import platform
import re
import statistics
import subprocess
import time
from collections import defaultdict
from pathlib import Path
from typing import Callable, Iterable, Sequence

from ltl_envs.files import atomic_path, atomic_write, check_outputs, save_figure  # noqa: F401 - re-exported

__all__ = ["header", "Table", "median_time", "add_common_args", "commit", "CHECKOUT", "atomic_path", "save_figure",
           "atomic_write", "check_outputs", "safe_stem", "stems"]

#: the folder holding ``ltl_envs``, ``planners`` and ``benchmarks`` (a subprocess's ``PYTHONPATH``)
CHECKOUT = Path(__file__).resolve().parent.parent


def commit() -> str:
    """Short git commit of the working tree, or ``unknown``."""
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                             cwd=Path(__file__).resolve().parent, timeout=5)
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def safe_stem(text: str, limit: int = 60) -> str:
    """A file-name stem for a label or id: only ``[A-Za-z0-9_.=+-]`` (no ``/``, so never a path),
    cut to ``limit`` characters, and always a short hash of the full ``text``: labels that
    sanitise alike (``a/b`` and ``a_b``, keys of any characters) still get distinct names.

    >>> safe_stem("ltl_envs/Grid-v0")
    'ltl_envs_Grid-v0-56fba8e0'
    >>> safe_stem("a/b") != safe_stem("a_b")
    True
    """
    s = re.sub(r"[^A-Za-z0-9_.=+-]+", "_", text).strip("_.") or "x"
    return s[:limit].rstrip("_.") + "-" + hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()[:8]


_PLAIN = re.compile(r"[A-Za-z0-9_.=+ -]{1,80}")


def stems(labels: Iterable[str]) -> dict[str, str]:
    """A distinct file-name stem per label: the label itself (spaces as ``_``) when it holds only
    ``[A-Za-z0-9_.=+ -]``, is at most 80 characters and no other label reads the same; otherwise
    :func:`safe_stem` (a sanitised stem and a hash of the full label). Never a path.

    >>> stems(["Grid-v0", "a/b", "a_b", "a b"])["Grid-v0"]
    'Grid-v0'
    >>> len(set(stems(["a/b", "a_b", "a b", "a\u00e9b"]).values()))
    4
    """
    labels = list(dict.fromkeys(labels))
    plain = {lab: lab.replace(" ", "_") for lab in labels if _PLAIN.fullmatch(lab)}
    counts: dict[str, int] = defaultdict(int)
    for stem in plain.values():
        counts[stem] += 1
    return {lab: plain[lab] if lab in plain and counts[plain[lab]] == 1 else safe_stem(lab) for lab in labels}


def _cpu() -> str:
    name = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                name = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{os.cpu_count()}-core {name}"


def header(suite: str, seed: int | None = None) -> str:
    """The one-line header every suite prints first."""
    parts = [f"suite {suite}", f"commit {commit()}", f"python {platform.python_version()}", f"cpu {_cpu()}"]
    if seed is not None:
        parts.append(f"seed {seed}")
    return "   ".join(parts)


def add_common_args(parser: argparse.ArgumentParser, *, seed: int = 2014) -> argparse.ArgumentParser:
    """``--seed``, ``--repeat`` (k runs, median reported), ``--csv PATH`` and ``--out DIR``."""
    parser.add_argument("--seed", type=int, default=seed, help="random seed (default %(default)s)")
    parser.add_argument("--repeat", type=int, default=5, help="runs per measurement; the median is shown")
    parser.add_argument("--csv", type=Path, default=None, help="also write the rows as CSV")
    parser.add_argument("--out", type=Path, default=Path("results"), help="folder for figures")
    return parser


def median_time(fn: Callable[[], object], repeat: int = 5, warmup: int = 1) -> float:
    """Median wall time in seconds of ``fn()`` over ``repeat`` runs after ``warmup`` runs."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(max(1, repeat)):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


class Table:
    """A fixed-width table printed row by row (so long suites show progress).

    >>> t = Table(["n", "time s"], widths=[4, 8])
    >>> print(t.header_line())
       n  time s
    >>> print(t.format_row([3, 0.25]))
       3    0.25
    """

    def __init__(self, columns: Sequence[str], widths: Sequence[int] | None = None) -> None:
        self.columns = list(columns)
        self.widths = list(widths) if widths else [max(8, len(c) + 2) for c in columns]
        self.rows: list[list] = []

    def header_line(self) -> str:
        return "".join(c.rjust(w) for c, w in zip(self.columns, self.widths))

    @staticmethod
    def format_value(v) -> str:
        """One cell: ``-`` for None, integers with thousands separators, floats to about 3
        significant digits.

        >>> [Table.format_value(v) for v in (None, 12345, 0.25, 12.34, 1234.5, 1e-4)]
        ['-', '12,345', '0.25', '12.3', '1,234', '1.00e-04']
        """
        if isinstance(v, bool) or v is None:
            return "-" if v is None else str(v)
        if isinstance(v, int):
            return f"{v:,}"
        if isinstance(v, float):
            if v != v:
                return "nan"
            a = abs(v)
            if a == 0:
                return "0"
            if a >= 1000:
                return f"{v:,.0f}"
            if a >= 10:
                return f"{v:.1f}"
            if a >= 0.01:
                return f"{v:.3g}" if a < 1 else f"{v:.2f}"
            return f"{v:.2e}"
        return str(v)

    def format_row(self, row: Iterable) -> str:
        return "".join(self.format_value(v).rjust(w) for v, w in zip(row, self.widths))

    def add(self, row: Sequence, *, echo: bool = True) -> None:
        self.rows.append(list(row))
        if echo:
            print(self.format_row(row), flush=True)

    def print_header(self) -> None:
        print(self.header_line(), flush=True)

    def write_csv(self, path: Path | None) -> None:
        if path is None:
            return
        with atomic_path(path) as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(self.columns)
            w.writerows(self.rows)
