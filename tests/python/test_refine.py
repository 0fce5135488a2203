"""morphdrone.refine and `morphdrone refine`: a design's wing parameters moved by gradient over
several scenarios. The path's objective falls at every accepted step, the refined design beats
the original when both are flown by the ordinary solver, that check agrees with the path, the
parameters stay in their ranges, the written design reads back; bad input is refused; the command
writes its folder and a rerun shows the stored result."""

from __future__ import annotations

import json

import pytest
from morphdrone.cli import main
from morphdrone.design import Design, load_example
from morphdrone.design.family import RANGES
from morphdrone.refine import refine_design
from morphdrone.solver import SolveOptions

DESIGN = "twist"
MISSIONS = ["slalom:v=10,pitch=0", "slalom:v=12,pitch=0"]


def test_refinement_lowers_the_objective_and_its_check_agrees(tmp_path):
    design = load_example(DESIGN)
    result = refine_design(design, MISSIONS, parameters=["chord", "x", "yaw"], max_iterations=3)
    objectives = [s.objective for s in result.history]
    assert len(objectives) == 4 and all(
        b < a for a, b in zip(objectives[:-1], objectives[1:], strict=True)
    )
    # measured: 141.18 -> 129.54 (-8.2 %) over these two slaloms in three steps
    assert result.refined_objective < 0.97 * result.original_objective
    assert max(abs(a) for a in result.agreement) < 0.01
    for p in ("chord", "x", "yaw"):
        assert RANGES[p].contains(getattr(result.refined.wing, p))
    assert result.refined.wing.roll == design.wing.roll  # not among the parameters
    assert set(result.off_grid()) <= {"chord", "x", "yaw"}
    written = result.write(tmp_path)
    back = Design.from_yaml(written["yaml"])
    assert back.wing == result.refined.wing and back.joints == design.joints
    assert len(list((tmp_path / "trajectories").glob("*.npz"))) == 2
    assert "| chord | 0.2 m |" in result.report()
    assert json.dumps(result.summary())  # plain data


def test_bad_input_is_refused():
    design = load_example(DESIGN)
    with pytest.raises(ValueError, match="allowed are chord"):
        refine_design(design, MISSIONS, parameters=["span"])
    with pytest.raises(ValueError, match="at least one scenario"):
        refine_design(design, [])
    with pytest.raises(ValueError, match="max_iterations"):
        refine_design(design, MISSIONS, max_iterations=0)
    with pytest.raises(ValueError, match="no gradient"):
        refine_design(design, MISSIONS, SolveOptions(max_iterations=2, retry=False))


def test_command_writes_the_folder_and_a_rerun_shows_it(tmp_path, capsys):
    out = tmp_path / "refine"
    argv = ["refine", DESIGN, "--scenarios", MISSIONS[0], "--parameters", "chord", "--steps",
            "1", "--out", str(out), "--no-progress"]  # fmt: skip
    assert main(argv) == 0
    first = capsys.readouterr().out
    assert "twist: 1 steps" in first and (out / "refined.urdf").is_file()
    stored = json.loads((out / "refine.json").read_text())
    assert stored["refined_objective"] < stored["original_objective"]
    assert main(argv) == 0  # the same inputs: shown, not recomputed
    captured = capsys.readouterr()
    assert "resuming the refine run" in captured.err and captured.out == first
    assert main([*argv[:-3], "--steps", "2", "--out", str(out)]) == 2  # other inputs: refused
