"""The `morphdrone` command grammar (docs/cli.md): exit codes 0 / 1 / 2 of fly and validate, the
output-folder rules (new, resume, refuse, --overwrite) of fly, validate and codesign, the missing
aerodynamic model error and its opt-in, and --help texts that say the defaults."""

from __future__ import annotations

import json

import pytest
import yaml
from morphdrone.cli import build_parser, main
from morphdrone.design import load_example

DESIGN = "twist"  # flies this mission in about a second
MISSION = "validation:d=30,gamma=10,r=0,v=10,pitch=0"
CHEAP = ["--no-plots", "--max-cpu-time", "30"]
FAIL = ["--max-iterations", "1", "--no-retry"]  # stops after one iteration: a failed solve


def _err_lines(capsys) -> list[str]:
    return capsys.readouterr().err.strip().splitlines()


def _design_yaml(tmp_path, aspect_ratio: float, aero_models: dict | None = None):
    data = load_example(DESIGN).to_dict()
    data["name"] = f"ar{aspect_ratio:g}"
    data["wing"]["aspect_ratio"] = aspect_ratio
    if aero_models is not None:
        data["aero_models"] = aero_models
    path = tmp_path / f"ar{aspect_ratio:g}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


# ---- exit codes ------------------------------------------------------------------------------


def test_fly_exit_codes(tmp_path, capsys):
    assert main(["fly", DESIGN, MISSION, "--out", str(tmp_path / "ok"), *CHEAP]) == 0
    assert json.loads(capsys.readouterr().out)["success"]
    assert main(["fly", DESIGN, MISSION, "--out", str(tmp_path / "bad"), *CHEAP, *FAIL]) == 1
    captured = capsys.readouterr()
    assert not json.loads(captured.out)["success"]
    assert "fly: 1 of 1 solves failed" in captured.err
    assert main(["fly", "no_such_design", MISSION, "--out", str(tmp_path / "x")]) == 2
    err = _err_lines(capsys)
    assert len(err) == 1 and err[0].startswith("error:") and "no_such_design" in err[0]
    assert not (tmp_path / "x").exists()
    with pytest.raises(SystemExit) as exc:  # argparse's own errors are 2 as well
        main(["fly", DESIGN, MISSION, "--linear-solver", "fastest"])
    assert exc.value.code == 2


def test_validate_exit_codes(tmp_path, capsys):
    base = ["validate", DESIGN, "--scenarios", MISSION, "--no-progress", "--workers", "1"]
    assert main([*base, "--out", str(tmp_path / "ok"), "--max-cpu-time", "30"]) == 0
    capsys.readouterr()
    # solves that fail are a result, and the exit status says so, with the count
    assert main([*base, "--out", str(tmp_path / "bad"), *FAIL]) == 1
    assert "validate: 1 of 1 solves failed" in capsys.readouterr().err
    assert main([*base, "--out", str(tmp_path / "x"), "--max-restoration-iterations", "-1"]) == 2
    err = _err_lines(capsys)
    assert len(err) == 1 and "max_restoration_iterations" in err[0], err
    assert not (tmp_path / "x").exists()


# ---- output folders --------------------------------------------------------------------------


def test_fly_folder_rules(tmp_path, capsys):
    out = tmp_path / "fly"
    argv = ["fly", DESIGN, MISSION, "--out", str(out), *CHEAP]
    assert main(argv) == 0
    assert f"output: new fly run in {out}" in capsys.readouterr().err
    stamp = (out / "trajectory.npz").stat().st_mtime_ns
    # the same solve again: shown from the folder, not solved again
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert f"output: resuming the fly run in {out}" in captured.err
    assert json.loads(captured.out)["success"]
    assert (out / "trajectory.npz").stat().st_mtime_ns == stamp
    assert main([*argv, "--resume"]) == 0
    capsys.readouterr()
    # other options: refused, saying why and what to do
    assert main([*argv, "--max-iterations", "300"]) == 2
    (err,) = _err_lines(capsys)
    assert "other solver options" in err and "--overwrite" in err and "--out" in err, err
    assert main([*argv, "--max-iterations", "300", "--overwrite"]) == 0
    assert f"output: overwriting the fly run in {out}" in capsys.readouterr().err
    assert (out / "trajectory.npz").stat().st_mtime_ns != stamp
    # --resume where there is nothing to resume
    assert main(["fly", DESIGN, MISSION, "--out", str(tmp_path / "none"), "--resume"]) == 2
    assert "no fly run to resume" in capsys.readouterr().err
    # a folder of something else is never written into, nor deleted
    other = tmp_path / "mine"
    other.mkdir()
    (other / "notes.txt").write_text("keep me")
    for extra in ([], ["--overwrite"]):
        assert main(["fly", DESIGN, MISSION, "--out", str(other), *CHEAP, *extra]) == 2
        assert "morphdrone" in capsys.readouterr().err
    assert (other / "notes.txt").read_text() == "keep me"


def test_validate_folder_rules(tmp_path, capsys):
    out = tmp_path / "val"
    argv = ["validate", DESIGN, "--scenarios", MISSION, "--no-progress", "--workers", "1",
            "--out", str(out), "--max-cpu-time", "30"]  # fmt: skip
    assert main(argv) == 0
    assert f"output: new validate run in {out}" in capsys.readouterr().err
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert f"output: resuming the validate run in {out}" in err
    assert "0 solved now, 1 already stored" in err
    assert main([*argv, "--max-iterations", "300"]) == 2
    (line,) = _err_lines(capsys)
    assert "max_iterations 500 there, 300 now" in line and "--overwrite" in line, line
    assert main([*argv, "--max-iterations", "300", "--overwrite"]) == 0
    err = capsys.readouterr().err
    assert f"output: overwriting the validate run in {out}" in err and "1 solved now" in err
    # a fly folder is not a validate folder
    fly = tmp_path / "fly"
    assert main(["fly", DESIGN, MISSION, "--out", str(fly), *CHEAP]) == 0
    capsys.readouterr()
    assert main([*argv[:-4], "--out", str(fly)]) == 2
    assert "holds a fly run, not a validate run" in capsys.readouterr().err


def _surrogate_run(tmp_path, **over) -> str:
    cfg = {"name": "tiny", "population": 4, "generations": 1, "seed": 3,
           "scenarios": [MISSION], "evaluator": "surrogate", **over}  # fmt: skip
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return str(path)


def test_codesign_folder_rules(tmp_path, capsys):
    cfg = _surrogate_run(tmp_path)
    out = tmp_path / "cd"
    argv = ["codesign", "--config", cfg, "--out", str(out), "--workers", "1", "--no-progress"]
    assert main(argv) == 0
    assert f"output: new codesign run in {out}" in capsys.readouterr().err
    assert main(argv) == 0  # the README's first command run twice: continued, not refused
    assert f"output: resuming the codesign run in {out}" in capsys.readouterr().err
    # a command-line flag makes it another run: refused with what differs
    assert main([*argv, "--max-iterations", "50"]) == 2
    err = capsys.readouterr().err
    assert "solver.max_iterations: None there, 50 now" in err and "--resume" in err, err
    assert main([*argv, "--precheck"]) == 2
    assert "precheck" in capsys.readouterr().err
    assert main([*argv, "--precheck", "--overwrite"]) == 0
    assert f"output: overwriting the codesign run in {out}" in capsys.readouterr().err
    assert yaml.safe_load((out / "run.yaml").read_text())["precheck"] is True
    # a validate folder is not a codesign folder
    val = tmp_path / "val"
    assert main(["validate", DESIGN, "--scenarios", MISSION, "--no-progress", "--workers", "1",
                 "--out", str(val), "--max-cpu-time", "30"]) == 0  # fmt: skip
    capsys.readouterr()
    assert main(["codesign", "--config", cfg, "--out", str(val), "--no-progress"]) == 2
    assert "holds a validate run, not a codesign run" in capsys.readouterr().err


# ---- aerodynamic models ----------------------------------------------------------------------


def test_missing_wing_model_is_an_error(tmp_path, capsys):
    design = _design_yaml(tmp_path, 3.2)
    out = tmp_path / "fly"
    assert main(["fly", str(design), MISSION, "--out", str(out), *CHEAP]) == 2
    (err,) = _err_lines(capsys)
    assert "wing.aspect_ratio = 3.2" in err and "1, 1.5, 2, 2.5, 3, 3.5, 4, 4.5, 5" in err
    assert "morphdrone aero build" in err and "morphdrone aero fit" in err
    assert "aero_models: {wing: none}" in err and "--wing-aero none" in err
    assert not out.exists()
    assert main(["validate", str(design), "--scenarios", MISSION, "--out", str(out)]) == 2
    assert "wing.aspect_ratio = 3.2" in capsys.readouterr().err and not out.exists()
    # a co-design space with such an aspect ratio is refused before the run starts
    cfg = _surrogate_run(tmp_path, design_space={"aspect_ratio": [3.2, 4.0]})
    assert main(["codesign", "--config", cfg, "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "design_space.aspect_ratio: 3.2 has no shipped wing" in err and not out.exists()


@pytest.mark.filterwarnings("ignore:flying without wing aerodynamics")
def test_flying_without_wing_aerodynamics_is_an_explicit_opt_in(tmp_path, capsys):
    cheap = [*CHEAP, "--max-iterations", "5", "--no-retry"]  # the result, not its quality
    by_flag = ["fly", str(_design_yaml(tmp_path, 3.2)), MISSION, "--wing-aero", "none"]
    by_yaml = ["fly", str(_design_yaml(tmp_path, 3.6, {"wing": "none"})), MISSION]
    for i, argv in enumerate((by_flag, by_yaml)):
        assert main([*argv, "--out", str(tmp_path / f"fly{i}"), *cheap]) in (0, 1)
        captured = capsys.readouterr()
        assert "WARNING" in captured.err and "WITHOUT wing aerodynamics" in captured.err
        assert json.loads(captured.out)["aerodynamics_off"] == ["wing"]
        stored = json.loads((tmp_path / f"fly{i}" / "summary.json").read_text())
        assert stored["aerodynamics_off"] == ["wing"]


# ---- help ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "command, needles",
    [
        ("fly", ["--max-iterations N    Ipopt iterations per attempt (default: 500)",
                 "(default: results/fly/<design>_<scenario>)", "exit status"]),
        ("validate", ["(default: 2)", "(default: 600.0)", "(default: results/validate)",
                      "(default: 0.1, the paper's)"]),
        ("codesign", ["(default: quick", "(default: the run file's)", "(default: 2)"]),
    ],
)  # fmt: skip
def test_help_says_the_defaults(command, needles, capsys):
    with pytest.raises(SystemExit) as exc:
        main([command, "--help"])
    assert exc.value.code == 0
    text = " ".join(capsys.readouterr().out.split())  # argparse wraps lines
    for needle in needles:
        assert " ".join(needle.split()) in text, needle


def test_the_solver_flags_are_shared():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command").choices
    shared = {"--max-iterations", "--max-cpu-time", "--time-step-max", "--linear-solver",
              "--joint-acceleration-weight", "--max-restoration-iterations", "--ipopt",
              "--retry", "--tolerance", "--acceptable-tolerance"}  # fmt: skip
    for command in ("fly", "validate", "codesign"):
        flags = {s for a in sub[command]._actions for s in a.option_strings}
        assert shared <= flags, (command, shared - flags)
    for command in ("fly", "validate", "trim"):
        flags = {s for a in sub[command]._actions for s in a.option_strings}
        assert {"--wing-aero", "--fuselage-aero"} <= flags
    assert "--psi" in {s for a in sub["fly"]._actions for s in a.option_strings}


def test_solver_preset_and_flags_on_top():
    from morphdrone.cli import solve_options, solver_settings

    argv = ["fly", DESIGN, MISSION, "--solver-preset", "paper-fast", "--max-iterations", "50",
            "--ipopt", "mu_init=0.01"]  # fmt: skip
    args = build_parser().parse_args(argv)
    got = solver_settings(args)
    assert got["max_iterations"] == 50 and got["joint_acceleration_weight"] == 0.01
    assert got["ipopt"]["mu_init"] == "0.01" and got["ipopt"]["acceptable_iter"] == 5
    assert solve_options(args).acceptable_is_success
    paper = solve_options(build_parser().parse_args(["fly", DESIGN, MISSION,
                                                     "--solver-preset", "paper"]))  # fmt: skip
    assert (paper.tolerance, paper.max_iterations, paper.retry) == (1e-3, 1000, False)
    assert main(["fly", DESIGN, MISSION, "--solver-preset", "fastest"]) == 2


def test_sweep_sample_is_seeded_ordered_and_checked():
    import argparse

    from morphdrone import cli
    from morphdrone.scenarios import validation_sweep

    parser = argparse.ArgumentParser()
    cli.add_sweep_flags(parser, out="x", out_help="run folder")
    grid = validation_sweep("paper")
    args = parser.parse_args(["--sample", "30", "--seed", "7"])
    cli.check_sweep_flags(args)
    picked = cli.sweep_scenario_names(args, grid)
    assert len(picked) == 30 == len(set(picked))
    assert picked == sorted(picked, key=grid.index)  # in the sweep's order
    assert picked == cli.sweep_scenario_names(args, grid)  # the same seed, the same missions
    other = cli.sweep_scenario_names(parser.parse_args(["--sample", "30", "--seed", "8"]), grid)
    assert other != picked
    with pytest.raises(ValueError, match="only 972 scenarios"):
        cli.sweep_scenario_names(parser.parse_args(["--sample", "973"]), grid)
    with pytest.raises(ValueError, match="--sample must be >= 1"):
        cli.check_sweep_flags(parser.parse_args(["--sample", "0"]))
    with pytest.raises(SystemExit):  # --limit and --sample exclude each other
        parser.parse_args(["--limit", "3", "--sample", "3"])
