"""morphdrone.diagnose: failed solves flown again with one setting relaxed at a time; the first
relaxation that solves names the cause, the relaxed results go into their own store, a rerun
flies nothing again, a start the solver itself declared infeasible is not flown, and
`validate --diagnose` prints the causes and writes failures.csv."""

from __future__ import annotations

import csv

from morphdrone.cli import main
from morphdrone.design import load_example
from morphdrone.diagnose import (
    DIAGNOSIS_DIR,
    FAILURES_CSV,
    RELAXATIONS,
    Relaxation,
    diagnose_failures,
    format_causes,
)
from morphdrone.scenarios import load_scenario
from morphdrone.store import ResultStore
from morphdrone.sweep import options_hash
from morphdrone.validate import STORE_NAME, ValidateOptions, run_validation

DESIGN = "twist"
MISSION = "validation:d=30,gamma=10,r=0,v=10,pitch=0"  # solves in about 40 iterations


def test_relaxations_change_one_setting_each():
    base = {"time_step_max": 0.1, "max_iterations": 500, "max_cpu_time": 60.0}
    changed = [r.change(dict(base)) for r in RELAXATIONS]
    # the same problem first (a success proves it feasible), then its bounds
    assert changed[0] == {**base, "linear_solver": "mumps"}
    assert changed[1] == {**base, "max_iterations": 2000, "max_cpu_time": 240.0}
    assert changed[2] == {**base, "angular_rate_limit": 1.5}
    assert changed[3] == {**base, "time_step_max": 0.1 * 1.5}
    # unset options relax from the solver's defaults
    assert RELAXATIONS[3].change({})["time_step_max"] == 0.1 * 1.5


def test_first_relaxation_that_solves_names_the_cause(tmp_path):
    design, scenario = load_example(DESIGN), load_scenario(MISSION)
    solve = {"max_iterations": 3, "max_cpu_time": 30.0}  # stopped long before it converges
    summary, store, options = run_validation([design], [scenario], tmp_path, workers=1,
                                             solve=solve, progress=False)  # fmt: skip
    assert summary.failed == 1
    relaxations = (
        Relaxation("no change", lambda o: {**o, "max_cpu_time": 31.0}, "never"),
        Relaxation("enough iterations", lambda o: {**o, "max_iterations": 500}, "iterations"),
    )
    drones, scenarios = {design.design_id(): design}, {scenario.scenario_id(): scenario}
    found = diagnose_failures(store, drones, scenarios, options, tmp_path, workers=1,
                              progress=False, relaxations=relaxations)  # fmt: skip
    (f,) = found
    assert (f.design, f.scenario) == (DESIGN, MISSION)
    assert f.status == "Maximum_Iterations_Exceeded"
    assert (f.cause, f.solved_by) == ("iterations", "enough iterations")
    assert f.relaxed_energy > 0 and f.relaxed_mission_time > 0
    diag = ResultStore(tmp_path / DIAGNOSIS_DIR / STORE_NAME)
    assert diag.count() == 2  # both relaxations flown, the run's own store untouched
    assert store.count() == 1
    with (tmp_path / FAILURES_CSV).open() as fh:
        rows = list(csv.DictReader(fh))
    assert [(r["scenario"], r["cause"]) for r in rows] == [(MISSION, "iterations")]
    # a rerun flies nothing again
    again = diagnose_failures(store, drones, scenarios, options, tmp_path, workers=1,
                              progress=False, relaxations=relaxations)  # fmt: skip
    assert diag.count() == 2 and again[0].cause == "iterations"
    assert "| twist | 1 | 1 iterations |" in format_causes(found)


def test_infeasible_start_is_not_flown_again(tmp_path):
    design, scenario = load_example(DESIGN), load_scenario(MISSION)
    options = ValidateOptions(solve={"time_step_max": 0.1})
    store = ResultStore(tmp_path / STORE_NAME)
    store.put(design.design_id(), scenario.scenario_id(), options_hash(options),
              {"success": False, "status": "Initial_State_Infeasible",
               "diagnosis": "joint 3 needs 1.2 N m"})  # fmt: skip
    drones, scenarios = {design.design_id(): design}, {scenario.scenario_id(): scenario}
    (f,) = diagnose_failures(store, drones, scenarios, options, tmp_path, progress=False)
    assert f.cause.startswith("initial state") and f.solved_by == ""
    assert f.solver_diagnosis == "joint 3 needs 1.2 N m"
    assert not (tmp_path / DIAGNOSIS_DIR).exists()  # nothing flown


def test_validate_diagnose_prints_causes(tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["validate", DESIGN, "--scenarios", MISSION, "--out", str(out), "--workers", "1",
            "--no-progress", "--max-iterations", "2", "--task-timeout", "0", "--no-trajectories",
            "--diagnose"]  # fmt: skip
    assert main(argv) == 1  # the run's solve failed, whatever the diagnosis found
    text = capsys.readouterr().out
    assert "failures by cause:" in text
    assert "| twist | 1 | 1 unresolved: Maximum_Iterations_Exceeded |" in text
    assert (out / FAILURES_CSV).is_file()
