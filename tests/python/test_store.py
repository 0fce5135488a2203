"""ResultStore: schema, put/get/has/missing, metadata, concurrent writers, a killed writer."""

from __future__ import annotations

import multiprocessing
import os
import pickle
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
from morphdrone.store import RESULT_FIELDS, ResultStore, StoreError

PYTHON_DIR = Path(__file__).resolve().parents[2] / "python"
OK = {"success": True, "status": "ok", "mission_time": 6.2, "energy": 80.5, "iterations": 12}


def test_schema_and_wal(tmp_path):
    s = ResultStore(tmp_path / "r.sqlite")
    tables = {r[0] for r in s.conn.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    assert {"designs", "scenarios", "results", "meta"} <= tables
    assert s.conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    cols = {r[1] for r in s.conn.execute("PRAGMA table_info(results)")}
    assert {"design_id", "scenario_id", "options_hash", "created_at", *RESULT_FIELDS} <= cols
    assert s.get_meta("store_schema") == 1
    ResultStore(tmp_path / "r.sqlite")  # reopening an existing store is fine


def test_put_get_has_missing(tmp_path):
    s = ResultStore(tmp_path / "r.sqlite")
    s.put_design("d1", "chord: 0.2\n")
    s.put_scenario("s1", "slalom:v=10,pitch=0", "name: slalom\n")
    assert s.design_yaml("d1") == "chord: 0.2\n" and s.scenario_yaml("s1") == "name: slalom\n"
    assert not s.has("d1", "s1", "o")
    assert s.put("d1", "s1", "o", {**OK, "trajectory_path": "t/d1_s1.npz", "knots_used": 90})
    assert s.has("d1", "s1", "o") and not s.has("d1", "s1", "other-options")
    got = s.get("d1", "s1", "o")
    assert got["success"] is True and got["energy"] == 80.5 and got["iterations"] == 12
    assert got["trajectory_path"] == "t/d1_s1.npz" and got["solve_time"] is None
    assert got["extra"] == {"knots_used": 90}  # unknown fields are kept, in JSON
    assert got["created_at"].endswith("+00:00")
    # First write wins unless replace=True: a duplicate never overwrites silently.
    assert not s.put("d1", "s1", "o", {"success": False, "status": "late duplicate"})
    assert s.get("d1", "s1", "o")["status"] == "ok"
    assert s.put("d1", "s1", "o", {"success": False, "status": "redo"}, replace=True)
    assert s.get("d1", "s1", "o")["status"] == "redo" and s.count() == 1
    assert s.get("nope", "s1", "o") is None
    keys = [("d1", "s1", "o"), ("d2", "s1", "o"), ("d1", "s1", "p")]
    assert s.missing(keys) == [("d2", "s1", "o"), ("d1", "s1", "p")]
    assert s.missing([("d1", "s1"), ("d2", "s1")], options_hash="o") == [("d2", "s1")]
    with pytest.raises(ValueError, match="need options_hash"):
        s.missing([("d1", "s1")])


def test_results_frame_and_bad_records(tmp_path):
    s = ResultStore(tmp_path / "r.sqlite")
    s.put_scenario("s1", "slalom:v=8,pitch=0", None)
    s.put("d1", "s1", "o", OK)
    s.put("d2", "s1", "o", {"success": 0, "status": "Infeasible_Problem_Detected", "energy": None})
    rows = s.results_frame(pandas=False)
    assert [r["design_id"] for r in rows] == ["d1", "d2"]
    assert rows[0]["scenario_name"] == "slalom:v=8,pitch=0" and rows[1]["success"] is False
    frame = s.results_frame()  # a DataFrame when pandas is installed, else the same list
    assert len(frame) == 2
    with pytest.raises(StoreError, match="missing 'status'"):
        s.put("d3", "s1", "o", {"success": True})
    with pytest.raises(StoreError, match="expected a mapping"):
        s.put("d3", "s1", "o", [1, 2])


def test_meta_and_pickle(tmp_path):
    s = ResultStore(tmp_path / "r.sqlite")
    s.set_meta("run", {"seed": 3, "generations": [1, 2]})
    s.set_meta("run", {"seed": 4})
    assert s.get_meta("run") == {"seed": 4} and s.get_meta("absent", 7) == 7
    assert s.meta()["store_schema"] == 1
    s.put("d", "s", "o", OK)
    s2 = pickle.loads(pickle.dumps(s))  # by path: reopened where it is unpickled
    assert s2.has("d", "s", "o")


def _writer(path: str, who: int, n: int) -> None:
    s = ResultStore(path, timeout=30)
    for i in range(n):
        s.put(f"d{who}", f"s{i}", "o", {**OK, "energy": float(who * 1000 + i)})
        s.set_meta(f"last-{who}", i)


def test_concurrent_writers(tmp_path):
    path = str(tmp_path / "r.sqlite")
    ResultStore(path)
    ctx = multiprocessing.get_context("spawn")
    procs = [ctx.Process(target=_writer, args=(path, w, 40)) for w in range(4)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(60)
    assert [p.exitcode for p in procs] == [0, 0, 0, 0]
    s = ResultStore(path)
    assert s.count() == 160
    assert {r["energy"] for r in s.results()} == {
        w * 1000.0 + i for w in range(4) for i in range(40)
    }
    assert s.conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"


_KILLED_WRITER = """
import sys
from morphdrone.store import ResultStore
s = ResultStore(sys.argv[1])
i = 0
while True:
    s.put("d", f"s{i}", "o", {"success": True, "status": "ok", "energy": float(i)})
    print(i, flush=True)  # reported only after the commit returned
    i += 1
"""


def test_killed_writer_loses_at_most_the_uncommitted_row(tmp_path):
    path = tmp_path / "r.sqlite"
    env = {**os.environ, "PYTHONPATH": str(PYTHON_DIR)}
    p = subprocess.Popen(
        [sys.executable, "-c", _KILLED_WRITER, str(path)],
        stdout=subprocess.PIPE,
        text=True,
        env=env,
    )
    reported = -1
    deadline = time.monotonic() + 20
    while reported < 30 and time.monotonic() < deadline:
        reported = int(p.stdout.readline())
    p.send_signal(signal.SIGKILL)
    p.wait()
    rest = p.stdout.read().split()
    reported = int(rest[-1]) if rest else reported
    assert reported >= 30
    s = ResultStore(path)
    assert s.conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    n = s.count()
    assert reported + 1 <= n <= reported + 2  # every reported commit, plus at most one more
    assert [r["energy"] for r in s.results()] == [float(i) for i in range(n)]


def test_busy_timeout_is_reported(tmp_path):
    path = tmp_path / "r.sqlite"
    s = ResultStore(path, timeout=0.2)
    blocker = sqlite3.connect(path, isolation_level=None)
    blocker.execute("BEGIN IMMEDIATE")  # another process holding the write lock
    t0 = time.monotonic()
    with pytest.raises(sqlite3.OperationalError, match="locked"):
        s.put("d", "s", "o", OK)
    assert time.monotonic() - t0 < 5
    blocker.execute("ROLLBACK")
    assert s.put("d", "s", "o", OK)
