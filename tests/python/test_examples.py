"""The worked examples of examples/ run as their READMEs say, on the files shipped there."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import morphdrone
from morphdrone.codesign.config import RunConfig
from morphdrone.design import Design, load_example
from morphdrone.scenarios import load_scenario
from morphdrone.solver import SolveOptions, solve

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
MY_DRONE = EXAMPLES / "custom_design" / "my_drone.yaml"
SPHERE_AND_GATE = EXAMPLES / "custom_scenario" / "sphere_and_gate.yaml"
SMALL = EXAMPLES / "small_codesign" / "small.yaml"


def cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """`morphdrone ARGS` of the package under test (the tree's, when run from a checkout)."""
    env = dict(os.environ)
    package_parent = str(Path(morphdrone.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [package_parent, env.get("PYTHONPATH")]))
    return subprocess.run(
        [sys.executable, "-m", "morphdrone.cli", *args],
        capture_output=True, text=True, env=env, cwd=cwd, timeout=300,
    )  # fmt: skip


def test_custom_design_is_valid_on_the_grid_and_has_a_shipped_wing_model():
    d = Design.from_yaml(MY_DRONE)
    d.check_on_grid()
    assert d.wing.aspect_ratio == 4.0 and [j.kind for j in d.joints] == ["twist"]
    desc = d.to_description(aero="require")  # a shipped model exists for its aspect ratio
    assert "zeros" not in desc.aero_bodies[1].model.name
    assert 0.8 < d.mass_properties().mass < 0.9  # the README's 0.8674 kg


def test_custom_design_flies_the_slalom_and_reports(tmp_path):
    out = tmp_path / "my_drone"
    fly = cli("fly", str(MY_DRONE), "slalom:v=10,pitch=0", "--out", str(out))
    assert fly.returncode == 0, fly.stderr
    summary = json.loads(fly.stdout)
    assert summary["success"] and summary["design"] == "my_drone"
    assert 5.0 < summary["mission_time"] < 10.0 and summary["energy"] > 0
    for name in ("trajectory.npz", "summary.json", "design.yaml", "scenario.yaml",
                 "top_view.png", "speed.png", "joint_angles.png", "joint_torques.png",
                 "thrust.png", "aero_angles.png"):  # fmt: skip
        assert (out / name).is_file(), name
    report = cli("report", str(out))
    assert report.returncode == 0, report.stderr
    page = out / "report.html"
    assert "mission report: my_drone" in page.read_text()


def test_custom_scenario_loads_and_is_flown_by_both_designs():
    s = load_scenario(SPHERE_AND_GATE)
    assert s.name == "sphere-and-gate" and s.knots == 60
    assert s.segments() == [(0, 30), (30, 60)]
    kinds = sorted(type(o).__name__ for o in s.obstacles)
    assert kinds == ["HalfSpace", "Sphere"]
    for design in (load_example("twist"), Design.from_yaml(MY_DRONE)):
        t = solve(design, s, SolveOptions())
        assert t.success, (design.name, t.status_text)
        # the end checkpoint: within 0.2 m of (50, 0, 0)
        assert abs(t.position[0, -1] - 50.0) <= 0.2 + 1e-6
        # the sphere (centre (15, 0, 0), radius 3) is kept clear by the nose at every knot
        d = ((t.position - [[15.0], [0.0], [0.0]]) ** 2).sum(axis=0) ** 0.5
        assert d.min() >= 3.0 - 1e-4


def test_custom_scenario_command(tmp_path):
    fly = cli("fly", "twist", str(SPHERE_AND_GATE), "--out", str(tmp_path / "g"), "--no-plots")
    assert fly.returncode == 0, fly.stderr
    assert json.loads(fly.stdout)["scenario"] == "sphere-and-gate"


def test_small_codesign_run_file_parses_with_its_catalog():
    cfg = RunConfig.from_yaml(SMALL)
    space = cfg.design_space
    assert cfg.population == 8 and cfg.generations == 2
    assert "my-servo-light" in space.servomotors
    assert "my-propulsion-4N" in space.propulsion_units
    assert space.catalog is not None and Path(space.catalog).name == "my_catalog.yaml"
    assert space.size == 96  # the README's count of distinct drones
    assert len(cfg.initial_designs) == 1 and cfg.initial_designs[0].endswith("my_drone.yaml")


def test_small_codesign_runs_its_initial_population(tmp_path):
    from morphdrone.codesign.nsga import run_codesign

    # the README's run without its two offspring generations: 8 designs, about 5 s when idle
    cfg = RunConfig.from_yaml(SMALL).replace(generations=0)
    result = run_codesign(cfg, tmp_path / "small", workers=1, progress=False)
    front = result.front
    assert front and all(ind.fitness.values[0] < cfg.failure_value for ind in front)
    assert (tmp_path / "small" / "front.csv").is_file()
