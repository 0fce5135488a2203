"""Result store: one SQLite file holding every (design, scenario, options) result of a study.

Used by the validation sweep and the co-design, so that a study can be stopped and resumed: each
result is committed as soon as it is computed (a killed writer loses at most the row it was
writing), and a rerun asks `missing()` what is left to do.

Concurrency: WAL mode (readers never block the writer), a busy timeout plus our own retry loop on
"database is locked", and every write in a short `BEGIN IMMEDIATE` transaction. Several processes
may write to the same file on a local disk (WAL does not work on network file systems).

Tables
    designs(design_id PK, yaml, created_at)
    scenarios(scenario_id PK, name, yaml, created_at)
    results(design_id, scenario_id, options_hash, success, status, mission_time, energy,
            solve_time, iterations, max_violation, trajectory_path, extra, created_at,
            UNIQUE(design_id, scenario_id, options_hash))
    meta(key PK, value)     -- run metadata, values stored as JSON
"""

from __future__ import annotations

import json
import math
import os
import random
import sqlite3
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, TypeVar

STORE_SCHEMA = 1

# Result fields and their SQL types; `extra` (JSON) takes any other key an evaluator returns.
RESULT_FIELDS: dict[str, str] = {
    "success": "INTEGER NOT NULL",
    "status": "TEXT NOT NULL",
    "mission_time": "REAL",
    "energy": "REAL",
    "solve_time": "REAL",
    "iterations": "INTEGER",
    "max_violation": "REAL",
    "trajectory_path": "TEXT",
}
KEY_FIELDS = ("design_id", "scenario_id", "options_hash")
_REAL = {k for k, t in RESULT_FIELDS.items() if t.startswith("REAL")}
_INT = {"iterations"}

_SCHEMA_SQL = f"""
CREATE TABLE IF NOT EXISTS designs (
    design_id TEXT PRIMARY KEY, yaml TEXT, created_at TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS scenarios (
    scenario_id TEXT PRIMARY KEY, name TEXT, yaml TEXT, created_at TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS results (
    id INTEGER PRIMARY KEY,
    design_id TEXT NOT NULL, scenario_id TEXT NOT NULL, options_hash TEXT NOT NULL,
    {", ".join(f"{k} {t}" for k, t in RESULT_FIELDS.items())},
    extra TEXT, created_at TEXT NOT NULL,
    UNIQUE(design_id, scenario_id, options_hash));
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT);
"""

T = TypeVar("T")
Key = tuple[str, str, str]


class StoreError(RuntimeError):
    """A store that cannot be used (wrong schema, bad result record)."""


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="microseconds")


def _is_busy(err: sqlite3.OperationalError) -> bool:
    msg = str(err).lower()
    return "locked" in msg or "busy" in msg


class ResultStore:
    """SQLite store of sweep results. Safe for several processes; one connection per process.

    `timeout` bounds how long a write waits for another writer before failing.
    """

    def __init__(self, path: str | os.PathLike, timeout: float = 60.0) -> None:
        self.path = Path(path)
        self.timeout = float(timeout)
        self._conn: sqlite3.Connection | None = None
        self._pid = -1
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._init_schema()

    # -- connection ---------------------------------------------------------------------------

    @property
    def conn(self) -> sqlite3.Connection:
        # A connection must not cross fork(): reconnect in a child process.
        if self._conn is None or self._pid != os.getpid():
            conn = sqlite3.connect(self.path, timeout=self.timeout, isolation_level=None)
            conn.row_factory = sqlite3.Row
            self._retry(lambda: conn.execute("PRAGMA journal_mode=WAL").fetchone())
            # FULL: a committed result survives even a power cut, and costs one fsync per result.
            conn.execute("PRAGMA synchronous=FULL")
            self._conn, self._pid = conn, os.getpid()
        return self._conn

    def close(self) -> None:
        if self._conn is not None and self._pid == os.getpid():
            self._conn.close()
        self._conn = None

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __getstate__(self) -> dict[str, Any]:
        # Picklable by path (e.g. to hand to a Dask worker); the connection is reopened there.
        return {"path": self.path, "timeout": self.timeout}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.path, self.timeout = state["path"], state["timeout"]
        self._conn, self._pid = None, -1

    def __repr__(self) -> str:
        return f"ResultStore({str(self.path)!r})"

    def _retry(self, fn: Callable[[], T]) -> T:
        # sqlite's busy timeout does not cover every case (e.g. WAL recovery, lock upgrades),
        # so retry "locked"/"busy" with jittered backoff until `timeout`.
        deadline = time.monotonic() + self.timeout
        delay = 0.01
        while True:
            try:
                return fn()
            except sqlite3.OperationalError as e:
                if not _is_busy(e) or time.monotonic() > deadline:
                    raise
                time.sleep(delay * (0.5 + random.random()))
                delay = min(delay * 2, 0.5)

    def _write(self, fn: Callable[[sqlite3.Connection], T]) -> T:
        """Run fn in one BEGIN IMMEDIATE ... COMMIT transaction, retried when the file is busy."""

        def attempt() -> T:
            c = self.conn
            c.execute("BEGIN IMMEDIATE")
            try:
                out = fn(c)
            except BaseException:
                c.execute("ROLLBACK")
                raise
            c.execute("COMMIT")
            return out

        return self._retry(attempt)

    def _init_schema(self) -> None:
        def create(c: sqlite3.Connection) -> None:
            for stmt in filter(str.strip, _SCHEMA_SQL.split(";")):
                c.execute(stmt)
            c.execute(
                "INSERT OR IGNORE INTO meta(key, value) VALUES ('store_schema', ?)",
                (json.dumps(STORE_SCHEMA),),
            )

        self._write(create)
        found = self.get_meta("store_schema")
        if found != STORE_SCHEMA:
            raise StoreError(
                f"{self.path}: store schema {found!r}, this version reads {STORE_SCHEMA}"
            )

    # -- designs, scenarios, metadata ---------------------------------------------------------

    def put_design(self, design_id: str, yaml_text: str | None = None) -> None:
        self.put_designs([(design_id, yaml_text)])

    def put_designs(self, rows: Iterable[tuple[str, str | None]]) -> None:
        rows = [(str(i), y, _now()) for i, y in rows]
        self._write(
            lambda c: c.executemany(
                "INSERT OR IGNORE INTO designs(design_id, yaml, created_at) VALUES (?, ?, ?)", rows
            )
        )

    def put_scenario(self, scenario_id: str, name: str | None, yaml_text: str | None) -> None:
        self.put_scenarios([(scenario_id, name, yaml_text)])

    def put_scenarios(self, rows: Iterable[tuple[str, str | None, str | None]]) -> None:
        rows = [(str(i), n, y, _now()) for i, n, y in rows]
        self._write(
            lambda c: c.executemany(
                "INSERT OR IGNORE INTO scenarios(scenario_id, name, yaml, created_at) "
                "VALUES (?, ?, ?, ?)",
                rows,
            )
        )

    def design_ids(self) -> set[str]:
        return {r[0] for r in self.conn.execute("SELECT design_id FROM designs")}

    def scenario_ids(self) -> set[str]:
        return {r[0] for r in self.conn.execute("SELECT scenario_id FROM scenarios")}

    def design_yaml(self, design_id: str) -> str | None:
        row = self.conn.execute(
            "SELECT yaml FROM designs WHERE design_id=?", (design_id,)
        ).fetchone()
        return None if row is None else row["yaml"]

    def scenario_yaml(self, scenario_id: str) -> str | None:
        row = self.conn.execute(
            "SELECT yaml FROM scenarios WHERE scenario_id=?", (scenario_id,)
        ).fetchone()
        return None if row is None else row["yaml"]

    def set_meta(self, key: str, value: Any) -> None:
        """Store a JSON-serialisable value under key (replacing any previous one)."""
        text = json.dumps(value, sort_keys=True)
        self._write(
            lambda c: c.execute(
                "INSERT OR REPLACE INTO meta(key, value) VALUES (?, ?)", (key, text)
            )
        )

    def get_meta(self, key: str, default: Any = None) -> Any:
        row = self.conn.execute("SELECT value FROM meta WHERE key=?", (key,)).fetchone()
        return default if row is None else json.loads(row["value"])

    def meta(self) -> dict[str, Any]:
        rows = self.conn.execute("SELECT key, value FROM meta ORDER BY key").fetchall()
        return {r["key"]: json.loads(r["value"]) for r in rows}

    # -- results ------------------------------------------------------------------------------

    def put(
        self,
        design_id: str,
        scenario_id: str,
        options_hash: str,
        result: Mapping[str, Any],
        *,
        replace: bool = False,
    ) -> bool:
        """Commit one result now. Returns False (and keeps the old row) when the key is already
        stored, unless replace=True. `result` needs `success` and `status`; the other fields of
        RESULT_FIELDS are optional; any other key goes to the JSON column `extra`."""
        row = _result_row(result)
        cols = [*KEY_FIELDS, *RESULT_FIELDS, "extra", "created_at"]
        values = [str(design_id), str(scenario_id), str(options_hash), *row, _now()]
        verb = "INSERT OR REPLACE" if replace else "INSERT OR IGNORE"
        sql = f"{verb} INTO results({', '.join(cols)}) VALUES ({', '.join('?' * len(cols))})"
        return self._write(lambda c: c.execute(sql, values).rowcount) == 1

    def has(self, design_id: str, scenario_id: str, options_hash: str) -> bool:
        row = self.conn.execute(
            "SELECT 1 FROM results WHERE design_id=? AND scenario_id=? AND options_hash=?",
            (design_id, scenario_id, options_hash),
        ).fetchone()
        return row is not None

    def get(self, design_id: str, scenario_id: str, options_hash: str) -> dict[str, Any] | None:
        """The stored result as a dict (keys, RESULT_FIELDS, extra, created_at), or None."""
        row = self.conn.execute(
            "SELECT * FROM results WHERE design_id=? AND scenario_id=? AND options_hash=?",
            (design_id, scenario_id, options_hash),
        ).fetchone()
        return None if row is None else _row_dict(row)

    def missing(
        self, keys: Iterable[Sequence[str]], options_hash: str | None = None
    ) -> list[tuple[str, ...]]:
        """The keys not stored yet, in the given order. Keys are (design_id, scenario_id,
        options_hash) triples, or (design_id, scenario_id) pairs with `options_hash` given."""
        norm: list[Key] = []
        for k in keys:
            k = tuple(k)
            if len(k) == 2:
                if options_hash is None:
                    raise ValueError(
                        "missing(): (design_id, scenario_id) pairs need options_hash=...; "
                        "or give (design_id, scenario_id, options_hash) triples"
                    )
                k = (*k, options_hash)
            if len(k) != 3:
                raise ValueError(f"missing(): keys are pairs or triples of ids, got {k!r}")
            norm.append(k)  # type: ignore[arg-type]
        done = {
            (r[0], r[1], r[2])
            for r in self.conn.execute("SELECT design_id, scenario_id, options_hash FROM results")
        }
        return [k if options_hash is None else k[:2] for k in norm if k not in done]

    def count(self) -> int:
        return self.conn.execute("SELECT COUNT(*) FROM results").fetchone()[0]

    def results(self) -> list[dict[str, Any]]:
        """Every result (with its scenario name) as a dict, in insertion order."""
        rows = self.conn.execute(
            "SELECT r.*, s.name AS scenario_name FROM results r "
            "LEFT JOIN scenarios s USING (scenario_id) ORDER BY r.id"
        ).fetchall()
        return [_row_dict(r) for r in rows]

    def results_frame(self, pandas: bool | None = None) -> Any:
        """`results()` as a pandas DataFrame when pandas is importable (or pandas=True), else a
        list of dicts."""
        rows = self.results()
        if pandas is False:
            return rows
        try:
            import pandas as pd
        except ImportError:
            if pandas:
                raise
            return rows
        cols = ["id", *KEY_FIELDS, "scenario_name", *RESULT_FIELDS, "extra", "created_at"]
        return pd.DataFrame(rows, columns=cols)


def _result_row(result: Mapping[str, Any]) -> list[Any]:
    if not isinstance(result, Mapping):
        raise StoreError(f"result: expected a mapping of fields, got {type(result).__name__}")
    for k in ("success", "status"):
        if k not in result:
            raise StoreError(f"result: missing {k!r}; a result needs success and status")
    row: list[Any] = []
    for k in RESULT_FIELDS:
        v = result.get(k)
        if v is None:
            row.append(None)
        elif k == "success":
            row.append(int(bool(v)))
        elif k in _REAL:
            x = float(v)
            row.append(None if math.isnan(x) else x)  # SQLite has no NaN; inf is kept
        elif k in _INT:
            row.append(int(v))
        else:
            row.append(str(v))
    extra = {k: v for k, v in result.items() if k not in RESULT_FIELDS and k not in KEY_FIELDS}
    row.append(json.dumps(extra, sort_keys=True, default=_json_default) if extra else None)
    return row


def _json_default(x: Any) -> Any:
    # numpy scalars and arrays without importing numpy here
    if hasattr(x, "tolist"):
        return x.tolist()
    return str(x)


def _row_dict(row: sqlite3.Row) -> dict[str, Any]:
    d = dict(row)
    d["success"] = bool(d["success"])
    d["extra"] = json.loads(d["extra"]) if d.get("extra") else {}
    return d
