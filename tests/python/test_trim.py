"""Steady level flight (morphdrone.trim), the `morphdrone trim` command and the co-design's
level-flight precheck."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
import time

import numpy as np
import pytest
from morphdrone.codesign import RunConfig
from morphdrone.codesign.config import CodesignError
from morphdrone.codesign.evaluate import Candidate, mission_speeds, solve_candidate
from morphdrone.design import load_example
from morphdrone.design.catalogs import load_propulsion_units
from morphdrone.model import Model
from morphdrone.scenarios import load_scenario
from morphdrone.trim import TRIM_TOLERANCE, _Trimmer, flight_envelope, steady_flight


def grounded():
    """The twist example with a tiny wing (0.1 m chord, aspect ratio 2) and the weakest
    propulsion unit of the catalog (0.68 N): it cannot fly level at any speed."""
    units = load_propulsion_units()
    weak = min(units, key=lambda n: units[n].max_thrust)
    d = load_example("twist")
    wing = dataclasses.replace(d.wing, chord=0.1, aspect_ratio=2.0)
    return dataclasses.replace(d, wing=wing, propulsion_unit=weak, name="grounded")


def test_twist_trims_at_cruise_with_balanced_forces_and_limits_held():
    model = Model(load_example("twist"))
    t = _Trimmer(model)
    trim = steady_flight(model, 10.0, t)
    assert trim.feasible and trim.limiting == "" and trim.residual == 0.0
    # the knot function at the trim: forces along x and z and the pitching moment balanced
    y = t.outputs(10.0, trim.unknowns)
    weight = model.description.total_mass() * 9.81
    assert abs(y[0]) < TRIM_TOLERANCE * weight and abs(y[2]) < TRIM_TOLERANCE * weight
    assert abs(y[4]) < TRIM_TOLERANCE * weight * t.chord
    # symmetric flight: no side force or yaw moment; the roll moment is the propeller's reaction
    # torque, which the trim leaves to the optimiser (it needs asymmetric deflection)
    assert np.abs(y[[1, 5]]).max() < 1e-6 * weight
    ku = model.description.propulsion.torque_thrust_ratio
    assert abs(abs(y[3]) - ku * trim.thrust) < 1e-3 * max(ku * trim.thrust, 1e-6)
    lim = model.description
    assert 0.0 <= trim.thrust <= lim.propulsion.thrust_limit
    for b, a in enumerate(trim.angles_of_attack):
        lo, hi = lim.aero_bodies[b].alpha_limits
        assert lo - 1e-6 <= a <= hi + 1e-6
    for j, tau in enumerate(trim.joint_torques):
        assert abs(tau) <= lim.joints[j].servomotor.torque_limit
    # faster flight needs less angle of attack on the wings
    fast = steady_flight(model, 20.0, t)
    assert fast.feasible and fast.angles_of_attack[1] < trim.angles_of_attack[1]


def test_envelope_of_the_shipped_examples_covers_the_slalom_speeds():
    for name in ("twist", "sweep_twist", "dihedral_sweep_twist"):
        env = flight_envelope(load_example(name), speeds=[8.0, 10.0, 12.0])
        assert env.feasible and env.speeds == [8.0, 10.0, 12.0] and env.reason() == ""


def test_a_drone_that_cannot_fly_level_is_found_quickly_and_says_why():
    t0 = time.perf_counter()
    env = flight_envelope(grounded(), stop_at_first=True)
    assert time.perf_counter() - t0 < 20.0  # the whole range, far below a failing solve
    assert not env.feasible and env.speeds == []
    assert len(env.trims) == 22  # 4..25 m/s
    assert env.reason().startswith("no steady level flight between 4 and 25 m/s (closest at")
    assert any(k in env.reason() for k in ("force along", "pitching moment", "angle of attack"))


def test_bad_inputs():
    model = Model(load_example("twist"))
    for bad in (0.0, -3.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="speed must be a finite number > 0"):
            steady_flight(model, bad)
    with pytest.raises(ValueError, match="no speeds"):
        flight_envelope(model, speeds=[])
    from morphdrone.design import load_builtin

    with pytest.raises(ValueError, match="only morphing-wing designs"):
        flight_envelope(load_builtin("bix3"))


def test_trim_command(tmp_path):
    def run(*args):
        return subprocess.run([sys.executable, "-m", "morphdrone.cli", "trim", *args],
                              capture_output=True, text=True)  # fmt: skip

    ok = run("twist", "--speeds", "10", "14")
    assert ok.returncode == 0, ok.stderr
    lines = ok.stdout.strip().splitlines()
    assert lines[0].startswith("speed_m_s,trims,pitch_deg,thrust_N")
    assert [ln.split(",")[:2] for ln in lines[1:]] == [["10", "yes"], ["14", "yes"]]
    assert "level flight at 10-14 m/s" in ok.stderr
    path = tmp_path / "grounded.yaml"
    path.write_text(grounded().to_yaml())
    no = run(str(path), "--speeds", "10")
    assert no.returncode == 1 and ",no," in no.stdout and "no steady level flight" in no.stderr
    bad = run("twist", "--speeds", "-2")
    assert bad.returncode == 2 and "--speeds must be numbers > 0" in bad.stderr


def test_stop_at_first_ends_at_the_first_speed_that_trims():
    env = flight_envelope(load_example("twist"), stop_at_first=True)  # 4..25 m/s: 14 first
    assert env.feasible and len(env.trims) == 1 and env.trims[0].speed == 14.0
    env = flight_envelope(load_example("twist"), speeds=[8.0, 9.0, 10.0], stop_at_first=True)
    assert env.feasible and [t.speed for t in env.trims] == [9.0]  # the middle first


def test_mission_speeds():
    assert mission_speeds(load_scenario("slalom:v=10,pitch=0")) == (8.0, 12.0)
    assert mission_speeds(load_scenario("slalom:v=8,pitch=0")) == (6.0, 12.0)
    # the validation family's soft body-velocity target (10 m/s) counts too
    assert mission_speeds(load_scenario("validation:d=30,gamma=0,r=0,v=12,pitch=0")) == (8.0, 14.0)


def test_precheck_judges_designs_that_cannot_fly_the_mission_level_without_a_solve():
    scenario = load_scenario("slalom:v=10,pitch=0")
    options = {"evaluator": "solver", "warm_start": False, "precheck": True,
               "solver": {"max_iterations": 200, "retry": False}}  # fmt: skip
    out = solve_candidate(Candidate(grounded()), scenario, options)
    assert out["success"] is False and out["prechecked"] is True
    assert out["status"].startswith("not flown: no steady level flight between 8 and 12 m/s")
    assert "iterations" not in out  # no trajectory optimisation ran
    # a small wing that trims only fast (22-25 m/s), not at the slalom's 8-12 m/s
    d = load_example("twist")
    fast = dataclasses.replace(d, wing=dataclasses.replace(d.wing, chord=0.1, aspect_ratio=2.0))
    assert flight_envelope(fast, speeds=[12.0, 23.0]).speeds == [23.0]
    out = solve_candidate(Candidate(fast), scenario, options)
    assert out["prechecked"] is True and "between 8 and 12 m/s" in out["status"]
    # a design that flies level is flown as usual
    out = solve_candidate(Candidate(load_example("twist")), scenario, options)
    assert out["success"] is True and "prechecked" not in out and out["iterations"] > 0


def test_precheck_run_file_key():
    cfg = RunConfig.from_dict({"preset": "quick", "precheck": True})
    assert cfg.precheck and cfg.sweep_options()["precheck"] is True
    assert RunConfig.from_dict(cfg.to_dict()).precheck
    off = RunConfig.from_dict({"preset": "quick", "precheck": False})
    assert "precheck" not in off.sweep_options() and "precheck" not in off.to_dict()
    with pytest.raises(CodesignError, match="precheck"):
        RunConfig.from_dict({"preset": "quick", "precheck": "sometimes"})
