"""The sweep results store: one SQLite file (stdlib ``sqlite3``, WAL mode), one row per job.

Table ``jobs(key TEXT PRIMARY KEY, spec TEXT, params TEXT NOT NULL, metrics TEXT, status TEXT NOT
NULL, started REAL, finished REAL, seconds REAL, host TEXT, code_version TEXT, error TEXT)``:
``params`` and ``metrics`` are JSON (:mod:`benchmarks.sweep.spec`, :mod:`benchmarks.sweep.jobs`),
``status`` is ``done`` or ``failed``, ``started``/``finished`` are Unix times, ``seconds`` the
job's wall time in its worker. The sweep driver is the only writer and commits each row as its
job finishes (one transaction per row; WAL keeps the committed rows through a crash of the
driver), so a killed run loses at most the jobs in flight. Readers (reports, a second shell) may
read while a sweep writes.

This module is the one reader of that schema: the sweep driver opens the store read-write
(creating the table), ``benchmarks report`` (:mod:`benchmarks.report.store`) opens it with
``read_only=True`` (a ``mode=ro`` URI: never creates, never writes); both check the columns with
:func:`schema_problem` and read rows with :meth:`Store.rows`.

Every SQLite failure is a :class:`StoreError` of one line naming the file: not a database
(garbage bytes, a truncated file), locked by another process beyond ``timeout`` seconds, no table
``jobs`` or one with other columns, a row that is not a sweep's (a NULL, BLOB or non-text key,
``params`` that are not a JSON object, ``metrics`` that are not JSON, a NULL status: checked for
every row when the store is opened, so a sweep refuses the store before any job runs and a report
or an export never meets it midway), a row whose key is known with other parameters. A ``--db``
that is a folder (or, read-only, does not exist) is a :class:`~ltl_envs.errors.ParameterError`.
"""

from __future__ import annotations

import csv
import json
import sqlite3
from pathlib import Path
from typing import Any, Iterable
from urllib.parse import quote

from benchmarks.harness import atomic_path
from ltl_envs.errors import LtlEnvsError, MissingDependencyError, ParameterError

__all__ = ["StoreError", "Store", "COLUMNS", "schema_problem"]

COLUMNS = ("key", "spec", "params", "metrics", "status", "started", "finished", "seconds", "host",
           "code_version", "error")
_SCHEMA = ("CREATE TABLE IF NOT EXISTS jobs (key TEXT PRIMARY KEY, spec TEXT, params TEXT NOT NULL, "
           "metrics TEXT, status TEXT NOT NULL, started REAL, finished REAL, seconds REAL, host TEXT, "
           "code_version TEXT, error TEXT)")
#: default seconds to wait for another connection's lock before giving up
DEFAULT_TIMEOUT = 10.0


def schema_problem(columns: Iterable[str], tables: Iterable[str] = ()) -> str | None:
    """Why a table ``jobs`` with ``columns`` is not a sweep store's (None if it is: the columns of
    :data:`COLUMNS`, in any order); ``tables`` are the file's tables, named when ``jobs`` is absent.

    >>> schema_problem(COLUMNS[::-1]) is None, schema_problem(["key", "params", "extra"])[:40]
    (True, "its table 'jobs' lacks column(s) spec, m")
    """
    cols = list(columns)
    if not cols:
        return (f"has no table 'jobs' (tables: {', '.join(tables) or 'none'}); is it a sweep store? "
                f"(table jobs({', '.join(COLUMNS)}))")
    missing = [c for c in COLUMNS if c not in cols]
    extra = [c for c in cols if c not in COLUMNS]
    if not missing and not extra:
        return None
    parts = ([f"lacks column(s) {', '.join(missing)}"] if missing else []) + \
        ([f"has other column(s) {', '.join(extra)}"] if extra else [])
    return f"its table 'jobs' {' and '.join(parts)}: not a sweep store (columns {', '.join(COLUMNS)})"


class StoreError(LtlEnvsError, RuntimeError):
    """The results store cannot be used (corrupt, locked, another schema, a key collision)."""


class Store:
    """The ``jobs`` table of one SQLite file (module docstring); use as a context manager.

    >>> import tempfile, os
    >>> with tempfile.TemporaryDirectory() as d, Store(os.path.join(d, "s.sqlite")) as st:
    ...     st.write("k1", spec="demo", params='{"seed":0}', outcome={"status": "done", "metrics": {"return": 1.0}})
    ...     st.rows()["k1"]["metrics"], st.count()
    ({'return': 1.0}, 1)
    """

    def __init__(self, path: str | Path, *, timeout: float = DEFAULT_TIMEOUT, read_only: bool = False) -> None:
        self.path = Path(path)
        self.timeout = float(timeout)
        self.read_only = bool(read_only)
        self._con = None
        if self.read_only:
            if not self.path.exists():
                raise ParameterError(f"results store {str(self.path)!r} does not exist (write one with "
                                     f"'python -m benchmarks sweep SPEC --db {self.path}')")
            if not self.path.is_file():
                raise ParameterError(f"results store {str(self.path)!r} is not a file")
            try:
                with self._guard("open read-only"):
                    uri = f"file:{quote(str(self.path.resolve()))}?mode=ro"
                    self._con = sqlite3.connect(uri, uri=True, timeout=self.timeout, isolation_level=None)
                    self._check_schema()
            except StoreError:
                self.close()
                raise
            return
        if self.path.is_dir():
            raise ParameterError(f"--db {str(self.path)!r} is a folder; give a file such as {self.path / 'sweep.sqlite'}")
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ParameterError(f"--db {str(self.path)!r}: cannot create its folder ({exc.strerror or exc})") from None
        try:
            with self._guard("open"):
                self._con = sqlite3.connect(str(self.path), timeout=self.timeout, isolation_level=None)
                mode = self._con.execute("PRAGMA journal_mode=WAL").fetchone()[0]
                if str(mode).lower() != "wal":
                    raise StoreError(f"{self.path}: cannot switch to WAL mode (journal_mode is {mode!r})")
                self._con.execute("PRAGMA synchronous=NORMAL")
                self._con.execute(_SCHEMA)
                self._con.execute("BEGIN IMMEDIATE")  # fail now, not after the first job, if another writer holds it
                self._con.execute("COMMIT")
                self._check_schema()
        except StoreError:
            self.close()
            raise

    def _check_schema(self) -> None:
        cols = tuple(r[1] for r in self._con.execute("PRAGMA table_info(jobs)"))
        tables = () if cols else tuple(r[0] for r in self._con.execute(
            "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name"))
        problem = schema_problem(cols, tables)
        if problem:
            raise StoreError(f"{self.path}: {problem}; choose another --db")
        self._check_rows()

    def _check_rows(self) -> None:
        """Every row's key, status, params and metrics have the types the schema promises."""
        cur = self._con.execute("SELECT rowid, key, typeof(key), typeof(params), params, typeof(metrics), metrics, "
                                "typeof(status) FROM jobs ORDER BY rowid")
        for rowid, key, key_t, params_t, params, metrics_t, metrics, status_t in cur:
            where = f"{self.path}: table jobs, row {rowid}" + (f", job {key!r}" if key_t == "text" else "")
            if key_t != "text" or not key:
                raise StoreError(f"{where}: the key is {'empty' if key_t == 'text' else key_t.upper()}, not a "
                                 f"job key (text); not a sweep's row — move the store away or choose another --db")
            if status_t != "text":
                raise StoreError(f"{where}: status is {status_t.upper()}, not text ('done' or 'failed')")
            if params_t != "text":
                raise StoreError(f"{where}: params is {params_t.upper()}, not JSON text")
            try:
                decoded = json.loads(params)
            except ValueError:
                raise StoreError(f"{where}: params is not JSON ({params[:40]!r})") from None
            if not isinstance(decoded, dict):
                raise StoreError(f"{where}: params is not a JSON object ({params[:40]!r})")
            if metrics_t not in ("null", "text"):
                raise StoreError(f"{where}: metrics is {metrics_t.upper()}, not JSON text or NULL")
            if metrics is not None:
                try:
                    json.loads(metrics)
                except ValueError:
                    raise StoreError(f"{where}: metrics is not JSON ({metrics[:40]!r})") from None

    # ------------------------------------------------------------------ errors
    class _Guard:
        def __init__(self, store: "Store", what: str) -> None:
            self.store, self.what = store, what

        def __enter__(self):
            return self

        def __exit__(self, typ, exc, tb):
            if exc is None or not isinstance(exc, sqlite3.Error):
                return False
            store, text = self.store, str(exc)
            if store._con is not None and store._con.in_transaction:
                try:
                    store._con.execute("ROLLBACK")
                except sqlite3.Error:
                    pass
            if "locked" in text or "busy" in text:
                raise StoreError(f"{store.path}: the database is locked by another process (waited "
                                 f"{store.timeout:g} s to {self.what}); stop that process or use another --db") from None
            if isinstance(exc, sqlite3.DatabaseError) and ("not a database" in text or "malformed" in text
                                                          or "corrupt" in text):
                raise StoreError(f"{store.path}: not a usable SQLite database ({text}); move it away or "
                                 f"choose another --db") from None
            raise StoreError(f"{store.path}: SQLite error while trying to {self.what}: {text}") from None

    def _guard(self, what: str) -> "_Guard":
        return Store._Guard(self, what)

    # ------------------------------------------------------------------ reading
    def rows(self, keys: Iterable[str] | None = None, *, raw: bool = False) -> dict[str, dict[str, Any]]:
        """``key -> row`` (a dict of :data:`COLUMNS`, in rowid order) for ``keys`` (default: every
        row); ``metrics`` decoded from JSON unless ``raw`` (``params`` stays text: its canonical
        form is the job's identity)."""
        with self._guard("read"):
            if keys is None:
                cur = self._con.execute(f"SELECT {', '.join(COLUMNS)} FROM jobs ORDER BY rowid")
                found = cur.fetchall()
            else:
                keys = list(keys)
                found = []
                for k in range(0, len(keys), 500):
                    chunk = keys[k:k + 500]
                    cur = self._con.execute(f"SELECT {', '.join(COLUMNS)} FROM jobs WHERE key IN "
                                            f"({', '.join('?' * len(chunk))})", chunk)
                    found += cur.fetchall()
        out = {}
        for r in found:
            row = dict(zip(COLUMNS, r))
            if raw:
                out[row["key"]] = row
                continue
            try:
                row["metrics"] = json.loads(row["metrics"]) if row["metrics"] is not None else None
            except ValueError:
                raise StoreError(f"{self.path}: the row of key {row['key'][:12]}… has metrics that are not JSON") from None
            out[row["key"]] = row
        return out

    def count(self) -> int:
        with self._guard("read"):
            return int(self._con.execute("SELECT COUNT(*) FROM jobs").fetchone()[0])

    def check_params(self, jobs: Iterable[tuple[str, str]]) -> dict[str, dict]:
        """The stored rows of ``jobs`` (``(key, params JSON)``); a key stored with other parameters
        is a :class:`StoreError` (the SPEC is refused before anything runs)."""
        jobs = list(jobs)
        rows = self.rows([k for k, _ in jobs])
        for key, params in jobs:
            row = rows.get(key)
            if row is not None and _canonical(row["params"]) != _canonical(params):
                raise StoreError(f"{self.path}: job key {key[:12]}… is stored with other parameters "
                                 f"({row['params']}) than this SPEC's ({params}); refusing the SPEC — "
                                 f"use another --db")
        return rows

    # ------------------------------------------------------------------ writing
    def write(self, key: str, *, spec: str, params: str, outcome: dict, code_version: str | None = None) -> None:
        """Store one finished job (replacing a failed row of the same key), committed at once."""
        metrics = outcome.get("metrics")
        values = (key, spec, params, json.dumps(metrics, allow_nan=False) if metrics is not None else None,
                  outcome["status"], outcome.get("started"), outcome.get("finished"), outcome.get("seconds"),
                  outcome.get("host"), code_version, outcome.get("error"))
        with self._guard("write a row"):
            self._con.execute(f"INSERT OR REPLACE INTO jobs ({', '.join(COLUMNS)}) VALUES "
                              f"({', '.join('?' * len(COLUMNS))})", values)

    def close(self) -> None:
        if self._con is not None:
            try:
                self._con.close()
            finally:
                self._con = None

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------------ export
    def table(self) -> tuple[list[str], list[list]]:
        """Flat columns and rows: the job's identity, its parameters split out (``translator``: the
        env's LTL translator, its ``translator`` kwarg or the default ``"own"``), then its metrics."""
        rows = list(self.rows().values())
        from benchmarks.sweep.jobs import METRICS  # lazy: jobs loads the envs and planners; a report needs neither

        extra = sorted({k for r in rows for k in (r["metrics"] or {}) if k not in METRICS})
        metric_cols = [m for m in METRICS if any(m in (r["metrics"] or {}) for r in rows)] + extra
        head = ["key", "spec", "status", "env", "env_kwargs", "translator", "agent", "agent_kwargs", "seed", "episodes"]
        cols = head + metric_cols + ["started", "finished", "seconds", "host", "code_version", "error"]
        out = []
        for r in rows:
            p = json.loads(r["params"])
            env = p.get("env", {})
            agent = p.get("agent", {})
            m = r["metrics"] or {}
            vals = [r["key"], r["spec"], r["status"], env.get("id", env.get("name")),
                    json.dumps(env.get("kwargs", {}), sort_keys=True),
                    (env.get("kwargs") or {}).get("translator", "own"), agent.get("name"),
                    json.dumps(agent.get("kwargs", {}), sort_keys=True), p.get("seed"), p.get("episodes")]
            vals += [json.dumps(m[c]) if isinstance(m.get(c), (list, dict)) else m.get(c) for c in metric_cols]
            vals += [r[c] for c in ("started", "finished", "seconds", "host", "code_version", "error")]
            out.append(vals)
        return cols, out

    def export(self, path: str | Path) -> int:
        """Write every row to ``path``: ``.csv`` (stdlib csv) or ``.parquet`` (pyarrow); returns the
        number of rows."""
        path = Path(path)
        suffix = path.suffix.lower()
        if suffix not in (".csv", ".parquet"):
            raise ParameterError(f"--export {str(path)!r}: give a .csv or .parquet file name")
        cols, rows = self.table()
        if suffix == ".parquet":
            try:
                import pyarrow
                import pyarrow.parquet as pq
            except ImportError:
                raise MissingDependencyError(f"--export {str(path)!r}: Parquet needs pyarrow (pip install pyarrow); "
                                             f"or export to .csv") from None
            data = {c: [r[k] for r in rows] for k, c in enumerate(cols)}
            with atomic_path(path) as tmp:
                pq.write_table(pyarrow.table(data), str(tmp))
            return len(rows)
        with atomic_path(path) as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(cols)
            w.writerows(["" if v is None else v for v in r] for r in rows)
        return len(rows)


def _canonical(params_json: str) -> str:
    try:
        return json.dumps(json.loads(params_json), sort_keys=True, separators=(",", ":"))
    except ValueError:
        return params_json
