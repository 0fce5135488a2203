"""`morphdrone validate`: a real sweep on cheap scenarios writes the store, the table and the box
plots; a rerun recomputes nothing; bad input exits 2; the summaries are right on known rows."""

from __future__ import annotations

import json
import math
import statistics

import pytest
from morphdrone.cli import main
from morphdrone.scenarios import get_scenario, load_scenario
from morphdrone.store import ResultStore
from morphdrone.sweep import options_hash
from morphdrone.validate import (
    BOXES_NAME,
    STORE_NAME,
    ValidateOptions,
    format_table,
    scenario_length,
    summarize,
)

DESIGN = "twist"  # the example the optimiser's own tests use: these missions solve in 1-3 s
CHEAP = [
    "validation:d=30,gamma=10,r=0,v=10,pitch=0",
    "validation:d=30,gamma=10,r=2,v=10,pitch=0",
]
PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """One validate run of DESIGN over two cheap scenarios on 2 local workers."""
    out = tmp_path_factory.mktemp("validate")
    argv = ["validate", DESIGN, "--scenarios", *CHEAP, "--out", str(out), "--workers", "2",
            "--no-progress", "--max-cpu-time", "30"]  # fmt: skip
    return out, argv


def test_validate_writes_store_table_and_boxes(run, capsys):
    out, argv = run
    assert main(argv) == 0
    captured = capsys.readouterr()
    store = ResultStore(out / STORE_NAME)
    rows = store.results()
    assert len(rows) == 2  # every task stored, success or not
    ok = [r for r in rows if r["success"]]
    # The table is on stdout, the log on stderr.
    assert DESIGN in captured.out and f"{len(ok)}/2" in captured.out
    assert "E/d med" in captured.out
    assert "2 solved now, 0 already stored" in captured.err
    assert {r["scenario_name"] for r in rows} == set(CHEAP)
    for r in rows:
        assert r["status"] and r["solve_time"] > 0 and r["iterations"] > 0
        assert r["energy"] > 0 and r["mission_time"] > 0
        assert r["extra"]["design_name"] == DESIGN
        assert (out / r["trajectory_path"]).is_file()  # relative to the run folder
    assert ok, "neither cheap mission solved: the optimiser regressed?"
    assert all(r["status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level") for r in ok)
    assert (out / BOXES_NAME).read_bytes()[:8] == PNG
    summary = json.loads((out / "summary.json").read_text())
    assert summary[0]["succeeded"] == len(ok) and summary[0]["success_rate"] == len(ok) / 2
    # The printed median is that of the stored energies over d = 30 (successes only).
    energies = sorted(r["energy"] / 30 for r in ok)
    assert summary[0]["energy_per_d_median"] == pytest.approx(statistics.median(energies))


def test_rerun_recomputes_nothing(run, capsys):
    out, argv = run
    store = ResultStore(out / STORE_NAME)
    before = {(r["design_id"], r["scenario_id"]): r["created_at"] for r in store.results()}
    if len(before) != 2:
        pytest.skip("needs the first validate run (test order)")
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert "0 solved now, 2 already stored" in captured.err
    after = {(r["design_id"], r["scenario_id"]): r["created_at"] for r in store.results()}
    assert after == before  # the very same rows, untouched
    assert "/2 " in captured.out  # the table is printed again from the store


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["validate", "no_such_design.yaml", "--scenarios", CHEAP[0]], "no_such_design.yaml"),
        (["validate", DESIGN, "--scenarios", "nowhere:d=3"], "nowhere:d=3"),
        (["validate", DESIGN, "--scenarios", "missing.yaml"], "missing.yaml"),
        (["validate", DESIGN, "--scenarios", CHEAP[0], "--workers", "0"], "workers"),
        (["validate", DESIGN, "--scenarios", CHEAP[0], "--ipopt", "tol"], "NAME=VALUE"),
        (
            ["validate", DESIGN, "--scenarios", CHEAP[0], "--ipopt", "no_such_option=1"],
            "no_such_option",
        ),
        (["validate", DESIGN, "--scenarios", CHEAP[0], "--ipopt", "tol=abc"], "takes a number"),
        (["validate", DESIGN, "--scenarios", CHEAP[0], "--max-iterations", "-1"], "max_iterations"),
    ],
)
def test_bad_input_exits_2_with_one_line(argv, needle, tmp_path, capsys):
    assert main([*argv, "--out", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and needle in err[0], err
    assert not (tmp_path / "run").exists()  # refused before anything is written


def test_options_hash_ignores_run_folder():
    a = ValidateOptions(solve={"max_cpu_time": 30.0}, run_dir="/a")
    b = ValidateOptions(solve={"max_cpu_time": 30.0}, run_dir="/elsewhere")
    c = ValidateOptions(solve={"max_cpu_time": 31.0}, run_dir="/a")
    assert options_hash(a) == options_hash(b) != options_hash(c)


def test_scenario_length():
    assert scenario_length("validation:d=50,gamma=20,r=4,v=8,pitch=5") == 50.0
    assert scenario_length("slalom:v=10,pitch=0") == 20.0
    # A custom scenario: start to the last checkpoint's position target.
    s = load_scenario("validation:d=30,gamma=0,r=0,v=10,pitch=0")
    assert scenario_length(None, s.to_yaml()) == pytest.approx(60.0)
    assert math.isnan(scenario_length(None, None))


def test_summarize_counts_and_normalises(tmp_path):
    store = ResultStore(tmp_path / STORE_NAME)
    s1, s2 = get_scenario(CHEAP[0]), get_scenario("validation:d=40,gamma=0,r=0,v=10,pitch=0")
    store.put_design("dA", "name: alpha\n")
    for s in (s1, s2):
        store.put_scenario(s.scenario_id(), s.name, s.to_yaml())
    store.put("dA", s1.scenario_id(), "h", {"success": True, "status": "ok", "energy": 60.0,
                                            "mission_time": 6.0, "solve_time": 1.0})  # fmt: skip
    store.put("dA", s2.scenario_id(), "h", {"success": False, "status": "Infeasible",
                                            "energy": 1.0, "solve_time": 3.0})  # fmt: skip
    store.put("dA", s2.scenario_id(), "other", {"success": True, "status": "ok", "energy": 5.0})
    (row,) = summarize(store, "h")
    assert (row.name, row.tasks, row.succeeded) == ("alpha", 2, 1)
    assert row.energy_per_d == [2.0] and row.time_per_d == [0.2]  # d = 30, failures left out
    st = row.stats()
    assert st["success_rate"] == 0.5 and st["solve_time_median"] == 2.0
    table = format_table([row])
    assert "alpha" in table and "1/2" in table and "50.0%" in table


def test_report_of_a_validate_folder(run, capsys):
    out, argv = run
    if not (out / STORE_NAME).is_file():
        assert main(argv) == 0
    capsys.readouterr()
    assert main(["report", str(out), "--mission", CHEAP[1]]) == 0
    path = out / "report.html"
    assert capsys.readouterr().out.strip() == str(path)
    text = path.read_text()
    assert "Summary per design" in text and "paper Fig. 9" in text
    assert f"Mission: {DESIGN} in {CHEAP[1]}" in text  # the mission asked for
    assert "Success rate by scenario parameter" in text and "Solver statuses" in text
    assert 'id="view3d-data"' in text


def test_report_bad_folder_and_mission(run, tmp_path, capsys):
    out, _ = run
    (tmp_path / "empty").mkdir()
    assert main(["report", str(tmp_path / "empty")]) == 2
    assert main(["report", str(out), "--mission", "validation:d=99,gamma=0,r=0,v=10,pitch=0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(e.startswith("error: report:") for e in err), err


def test_task_timeout_kills_a_long_solve():
    import multiprocessing

    from morphdrone.design import load_example
    from morphdrone.validate import evaluate

    design, scenario = load_example(DESIGN), get_scenario(CHEAP[1])  # ~2 s to solve
    res = evaluate(design, scenario, ValidateOptions(task_timeout=0.2))
    assert res["success"] is False and res["status"].startswith("timeout"), res
    assert res["timeout"] is True and res["solve_time"] == 0.2
    assert not multiprocessing.active_children()  # the solver process is gone
    assert options_hash(ValidateOptions(task_timeout=0.2)) != options_hash(ValidateOptions())


def test_persistent_solver_in_a_worker_gives_the_results_of_a_fresh_solve():
    import numpy as np
    from morphdrone import validate as v
    from morphdrone.design import load_example
    from morphdrone.scenarios import Checkpoint, InitialState, Scenario, Target

    def straight(end: float) -> Scenario:
        return Scenario(
            name=f"straight {end}",
            knots=20,
            initial=InitialState(velocity=np.array([10.0, 0, 0])),
            checkpoints=(Checkpoint(knot=20, position=Target(np.array([end, 0, 0]), 1.0)),),
        )

    design = load_example("twist")
    fresh = v.ValidateOptions()
    kept = v.ValidateOptions(persistent_solver=True)
    assert v.options_hash(fresh) == v.options_hash(kept)  # the same results: the same key
    v._SOLVERS.clear()
    for end in (18.0, 20.0, 22.0):
        a = v._evaluate_here(design, straight(end), fresh)
        b = v._evaluate_here(design, straight(end), kept)
        assert (a["success"], a["iterations"]) == (b["success"], b["iterations"])
        assert a["energy"] == pytest.approx(b["energy"], rel=1e-9)
    assert len(v._SOLVERS) == 1  # one structure: one solver, re-solved
