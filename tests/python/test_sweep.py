"""run_sweep: local pool, resume after kill -9, failures as results, Dask LocalCluster.

The evaluator here is a real, cheap computation (a point-mass cruise estimate along the straight
legs through the scenario's checkpoints), not a fake of the optimiser: the point is the runner.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import pytest
from morphdrone.scenarios import Scenario, codesign_scenarios, get_scenario, validation_sweep
from morphdrone.store import ResultStore
from morphdrone.sweep import Task, options_hash, run_sweep

TESTS_DIR = Path(__file__).resolve().parent
PYTHON_DIR = TESTS_DIR.parents[1] / "python"
COMPARED = ("success", "status", "mission_time", "energy", "iterations", "max_violation")


@dataclass(frozen=True)
class CruiseDesign:
    """A point-mass drone: enough to give every (design, scenario) pair a distinct answer."""

    name: str
    mass: float  # kg
    drag_area: float  # C_D * S [m^2]
    lift_to_drag: float
    speed: float  # cruise airspeed [m/s]

    def design_id(self) -> str:
        return f"cruise-{self.name}"

    def to_yaml(self) -> str:
        return json.dumps(asdict(self))


def cruise_estimate(design: CruiseDesign, scenario: Scenario, options: dict) -> dict:
    """Time and energy of straight legs through the hard checkpoint positions at cruise speed."""
    if options.get("log"):  # which evaluations ran, for the resume test
        with open(options["log"], "a") as f:
            f.write(f"{design.design_id()} {scenario.scenario_id()}\n")
    if design.mass <= 0:
        raise ValueError(f"mass must be > 0, got {design.mass}")
    if options.get("crash_on") == design.name:
        os._exit(3)  # a worker dying like a segfaulting solver would
    points = [scenario.initial.position] + [
        c.position.value for c in scenario.checkpoints if c.position is not None
    ]
    legs = np.diff(np.array(points), axis=0)
    length = float(np.linalg.norm(legs, axis=1).sum())
    rho, g = scenario.environment.air_density, scenario.environment.gravity
    ground = design.speed + float(scenario.environment.wind[0])  # headwind along x
    time_s = length / ground
    power = 0.5 * rho * design.drag_area * design.speed**3 + design.mass * g * design.speed / (
        design.lift_to_drag
    )
    # Deepest penetration of an obstacle along the legs, sampled every 0.5 m.
    worst = 0.0
    for a, leg in zip(points[:-1], legs, strict=True):
        n = max(2, math.ceil(np.linalg.norm(leg) / 0.5))
        for s in np.linspace(0, 1, n):
            for ob in scenario.obstacles:
                worst = max(worst, -ob.signed_distance(a + s * leg))
    if options.get("delay"):
        time.sleep(options["delay"])
    return {
        "success": worst == 0.0,
        "status": "ok" if worst == 0.0 else "straight legs cross an obstacle",
        "mission_time": time_s,
        "energy": power * time_s,
        "iterations": len(legs),
        "max_violation": worst,
        "path_length": length,
    }


DESIGNS = [
    CruiseDesign("light", 0.8, 0.012, 9.0, 12.0),
    CruiseDesign("heavy", 1.0, 0.020, 7.0, 15.0),
    CruiseDesign("broken", -1.0, 0.02, 7.0, 15.0),
]


def _expected(tasks, options) -> dict:
    out = {}
    for t in tasks:
        try:
            r = cruise_estimate(t.design, t.scenario, options)
        except ValueError as e:
            r = {"success": False, "status": f"ValueError: {e}", "iterations": None}
        out[(t.design_id, t.scenario_id)] = {k: r.get(k) for k in COMPARED}
    return out


def _stored(store: ResultStore) -> dict:
    return {
        (r["design_id"], r["scenario_id"]): {k: r[k] for k in COMPARED} for r in store.results()
    }


def _tasks(scenarios=None, designs=DESIGNS) -> list[Task]:
    scenarios = codesign_scenarios() if scenarios is None else scenarios
    return [Task.of(d, s) for d in designs for s in scenarios]


def test_local_sweep_results_failures_and_resume(tmp_path, capfd):
    store = ResultStore(tmp_path / "r.sqlite")
    tasks = _tasks()
    summary = run_sweep(tasks, cruise_estimate, store, workers=2, options={})
    assert (summary.total, summary.skipped, summary.done) == (15, 0, 15)
    assert summary.errors == summary.failed == 5  # "broken" raises; slalom legs miss the posts
    assert _stored(store) == _expected(tasks, {})
    err = capfd.readouterr().err
    assert "15/15" in err and "task/s" in err and "<" in err  # tqdm: count, rate, ETA
    r = store.get("cruise-broken", tasks[-1].scenario_id, options_hash({}))
    assert r["status"] == "ValueError: mass must be > 0, got -1.0" and r["success"] is False
    assert "Traceback" in r["extra"]["traceback"]
    # Designs and scenarios are registered with their YAML.
    assert json.loads(store.design_yaml("cruise-light"))["mass"] == 0.8
    assert Scenario.from_yaml(store.scenario_yaml(tasks[0].scenario_id)) == tasks[0].scenario
    # Resume: nothing left to do; pairs given as plain tuples work too.
    again = run_sweep(
        [(d, s) for d in DESIGNS for s in codesign_scenarios()],
        cruise_estimate,
        store,
        progress=False,
        options={},
    )
    assert (again.skipped, again.done) == (15, 0)
    # Other options are other results.
    other = run_sweep(tasks[:2], cruise_estimate, store, progress=False, options={"delay": 0})
    assert other.done == 2 and store.count() == 17


def test_bad_arguments(tmp_path):
    store = ResultStore(tmp_path / "r.sqlite")
    with pytest.raises(TypeError, match="needs an id"):
        run_sweep([(object(), get_scenario("slalom"))], cruise_estimate, store)
    with pytest.raises(ValueError, match="workers must be an integer >= 1"):
        run_sweep(_tasks(), cruise_estimate, store, workers=0)
    with pytest.raises(TypeError, match="scheduler must be None"):
        run_sweep(_tasks(), cruise_estimate, store, scheduler=42)
    with pytest.raises(TypeError, match="JSON-serialisable"):
        run_sweep(_tasks(), cruise_estimate, store, options={"f": object()})


def test_worker_crash_is_a_failed_result(tmp_path):
    store = ResultStore(tmp_path / "r.sqlite")
    tasks = _tasks(codesign_scenarios()[:3], DESIGNS[:2])
    opts = {"crash_on": "heavy"}
    summary = run_sweep(tasks, cruise_estimate, store, workers=2, progress=False, options=opts)
    assert summary.done == 6 and summary.errors == 3
    stored = _stored(store)
    for t in tasks:
        status = stored[(t.design_id, t.scenario_id)]["status"]
        if t.design.name == "heavy":
            assert status.startswith("worker process died while evaluating this task (2 times)")
        else:
            assert status == _expected([t], {})[(t.design_id, t.scenario_id)]["status"]


def child_main(db: str, log: str) -> None:
    """Entry point of the sweep that the kill and interrupt tests stop."""
    signal.signal(signal.SIGINT, signal.default_int_handler)  # even if our parent ignores it
    tasks = _tasks(_validation_subset())
    run_sweep(
        tasks,
        cruise_estimate,
        ResultStore(db),
        workers=2,
        progress=False,
        options={"delay": 0.1, "log": log},
    )


def _validation_subset() -> list[Scenario]:
    return [get_scenario(n) for n in validation_sweep("paper")[::97]]  # 11 scenarios, r varies


def test_resume_after_kill_9(tmp_path):
    db, log = tmp_path / "r.sqlite", tmp_path / "evaluations.log"
    opts = {"delay": 0.1, "log": str(log)}
    tasks = _tasks(_validation_subset())  # 33 tasks, about 0.1 s each
    child = _start_child(db, log)
    try:
        _wait_for_results(child, db, 8)
        os.kill(child.pid, signal.SIGKILL)  # the sweep process only: its workers are orphaned
        child.wait()
    finally:
        time.sleep(0.3)  # let orphaned workers finish their task and exit, then clean up
        try:
            os.killpg(child.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    store = ResultStore(db)
    done_before = {(r["design_id"], r["scenario_id"]) for r in store.results()}
    assert 8 <= len(done_before) < len(tasks)
    log.write_text("")
    summary = run_sweep(tasks, cruise_estimate, store, workers=2, progress=False, options=opts)
    assert summary.skipped == len(done_before) and summary.done == len(tasks) - len(done_before)
    # Every task stored exactly once, none of the stored ones evaluated again...
    rows = store.results()
    assert len(rows) == len({(r["design_id"], r["scenario_id"]) for r in rows}) == len(tasks)
    rerun = {tuple(line.split()) for line in log.read_text().splitlines()}
    assert not rerun & done_before and len(rerun) == summary.done
    # ...and the same results as an uninterrupted run.
    fresh = ResultStore(tmp_path / "fresh.sqlite")
    run_sweep(tasks, cruise_estimate, fresh, workers=2, progress=False, options=opts)
    assert _stored(store) == _stored(fresh) == _expected(tasks, opts)


def test_dask_local_cluster_matches_local_pool(tmp_path):
    distributed = pytest.importorskip("distributed")
    tasks = _tasks(codesign_scenarios() + _validation_subset()[:3])
    local = ResultStore(tmp_path / "local.sqlite")
    run_sweep(tasks, cruise_estimate, local, workers=2, progress=False, options={})
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        on_dask = ResultStore(tmp_path / "dask.sqlite")
        summary = run_sweep(
            tasks, cruise_estimate, on_dask, scheduler=cluster, options={}, progress=False
        )
        assert summary.backend == "dask" and summary.done == len(tasks) and summary.errors == 8
        assert _stored(on_dask) == _stored(local)
        # A scheduler address works too, and resumes like the local pool.
        again = run_sweep(
            tasks,
            cruise_estimate,
            on_dask,
            scheduler=cluster.scheduler_address,
            options={},
            progress=False,
        )
        assert again.skipped == len(tasks) and again.done == 0
        with distributed.Client(cluster) as client:
            by_client = ResultStore(tmp_path / "client.sqlite")
            run_sweep(tasks[:4], cruise_estimate, by_client, scheduler=client, progress=False)
            assert by_client.count() == 4


def _start_child(db: Path, log: Path) -> subprocess.Popen:
    code = (
        f"import sys; sys.path[:0] = [{str(TESTS_DIR)!r}, {str(PYTHON_DIR)!r}]; "
        f"import test_sweep; test_sweep.child_main({str(db)!r}, {str(log)!r})"
    )
    return subprocess.Popen(
        [sys.executable, "-c", code], start_new_session=True, stderr=subprocess.PIPE, text=True
    )


def _wait_for_results(child: subprocess.Popen, db: Path, n: int) -> int:
    deadline, count = time.monotonic() + 60, 0
    while count < n and time.monotonic() < deadline and child.poll() is None:
        time.sleep(0.05)
        if db.exists():
            count = ResultStore(db).count()
    assert child.poll() is None, "the sweep finished before it could be stopped"
    return count


def test_ctrl_c_stops_at_once_and_keeps_what_is_stored(tmp_path):
    db, log = tmp_path / "r.sqlite", tmp_path / "evaluations.log"
    child = _start_child(db, log)
    try:
        _wait_for_results(child, db, 4)
        t0 = time.monotonic()
        child.send_signal(signal.SIGINT)
        _, err = child.communicate(timeout=20)
        stop_time = time.monotonic() - t0
        assert child.returncode != 0 and "KeyboardInterrupt" in err
        assert stop_time < 5  # running tasks are killed, not waited for
        # No worker left behind: the whole session of the child is gone.
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline:
            try:
                os.killpg(child.pid, 0)
            except ProcessLookupError:
                break
            time.sleep(0.1)
        else:
            pytest.fail("worker processes survived the interrupted sweep")
    finally:
        try:
            os.killpg(child.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    store = ResultStore(db)
    assert store.conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    n = store.count()
    assert 4 <= n < 33
    time.sleep(0.3)
    assert store.count() == n  # nothing is written after the interrupt


def test_workers_that_cannot_start_fail_loudly(tmp_path):
    # A script without the `if __name__ == "__main__":` guard: every worker dies while starting.
    # That must be an error, not 15 stored "worker died" results a resume would skip.
    db = tmp_path / "r.sqlite"
    script = tmp_path / "unguarded.py"
    script.write_text(
        f"import sys\nsys.path[:0] = [{str(TESTS_DIR)!r}, {str(PYTHON_DIR)!r}]\n"
        "import test_sweep\nfrom morphdrone.store import ResultStore\n"
        "from morphdrone.sweep import run_sweep\n"
        f"run_sweep(test_sweep._tasks(), test_sweep.cruise_estimate, ResultStore({str(db)!r}),"
        " progress=False)\n"
    )
    p = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=60)
    assert p.returncode != 0 and "die at start-up" in p.stderr and "__main__" in p.stderr
    assert ResultStore(db).count() == 0
