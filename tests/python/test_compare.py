"""`morphdrone compare`: the sweep of designs and a baseline, paired mission by mission; the
medians against a hand computation; the refusal to mix runs of other settings; the paper's
tables as an option; the figure and its place in the HTML report."""

from __future__ import annotations

import csv
import json
import shutil

import numpy as np
import pytest
from morphdrone import compare as c
from morphdrone.cli import main
from morphdrone.paper_aero import PaperAeroError, PaperTables, aero_source, with_paper_aero
from morphdrone.store import ResultStore

PNG = b"\x89PNG\r\n\x1a\n"
# Three quick missions of the paper's sweep (no obstacles): about 1 s per solve for each drone.
MISSIONS = ["validation:d=30,gamma=0,r=0,v=10,pitch=0", "validation:d=30,gamma=10,r=0,v=10,pitch=0",
            "validation:d=40,gamma=0,r=0,v=10,pitch=0"]  # fmt: skip
OPTS = ["--no-progress", "--workers", "2", "--max-cpu-time", "30"]
QUICK = ["--scenarios", *MISSIONS, *OPTS]
ONE = ["--scenarios", MISSIONS[0], *OPTS]


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    """`morphdrone compare twist --baseline bix3` on three missions, once for the module."""
    out = tmp_path_factory.mktemp("compare")
    rc = main(["compare", "twist", "--baseline", "bix3", "--out", str(out), *QUICK])
    return out, rc


def test_compare_runs_pairs_and_writes_its_table(quick_run, capsys):
    out, rc = quick_run
    assert rc == 0
    with (out / c.TABLE_CSV).open() as f:
        (row,) = list(csv.DictReader(f))
    assert (row["design"], row["baseline"]) == ("twist", "bix3")
    assert (row["missions"], row["solved"], row["baseline_solved"], row["paired"]) == ("3",) * 4
    assert row["aerodynamics"] == "morphdrone models"
    # The table's median is the median of the stored energies, mission by mission.
    store = ResultStore(out / "results.sqlite")
    meta = store.get_meta(c.COMPARE_META)
    ids = {d["name"]: d["id"] for d in meta["designs"]}
    energy = {(r["design_id"], r["scenario_id"]): r["energy"] for r in store.results()}
    ratios = [
        energy[(ids["twist"], s)] / energy[(ids["bix3"], s)] - 1 for s in meta["scenario_ids"]
    ]
    assert float(row["energy_change_median"]) == pytest.approx(np.median(ratios), rel=1e-12)
    data = json.loads((out / c.TABLE_JSON).read_text())
    assert data["settings"]["aerodynamics"] == "design models"
    assert data["rows"][0]["paired"] == 3
    assert (out / c.FIGURE_NAME).read_bytes()[:8] == PNG
    # A rerun resumes: nothing is solved again and the table is the same.
    capsys.readouterr()
    assert main(["compare", "twist", "--baseline", "bix3", "--out", str(out), *QUICK]) == 0
    captured = capsys.readouterr()
    assert "twist" in captured.out and "3/3" in captured.out
    assert store.count() == 6


def test_the_report_of_a_compare_run_carries_the_figure(quick_run, tmp_path):
    out, _ = quick_run
    page = tmp_path / "report.html"
    assert main(["report", str(out), "-o", str(page)]) == 0
    text = page.read_text()
    assert "<h2 id='compare'>Against the baseline</h2>" in text
    assert 'alt="compare_boxes"' in text and "data:image/png;base64," in text


def test_a_rerun_with_other_settings_is_refused(quick_run, tmp_path, capsys):
    out, _ = quick_run
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    args = ["compare", "twist", "--baseline", "bix3", "--out", str(copy), *QUICK]
    assert main([*args, "--max-iterations", "300"]) == 2
    err = capsys.readouterr().err
    assert "other settings" in err and "solve.max_iterations: 500 against 300" in err, err


def _synthetic(path, runs: dict[str, dict[str, tuple[bool, float, float]]], base="bix3"):
    """A store and compare metadata as `compare` writes them, from (success, E, t) per mission
    (missions of the paper's family with d = 30 m, so E/d = E / 30)."""
    store = ResultStore(path / "results.sqlite")
    missions = sorted({m for r in runs.values() for m in r})
    for m in missions:
        store.put_scenario(m, f"validation:d=30,gamma=0,r=0,v=10,pitch={m}", None)
    for name, results in runs.items():
        for m, (ok, e, t) in results.items():
            store.put(name, m, "h", {"success": ok, "status": "x", "energy": e,
                                     "mission_time": t, "design_name": name})  # fmt: skip
    meta = {"aerodynamics": "design models", "paper_tables": {}, "options": {}, "options_hash": "h",
            "baseline": {"id": base, "name": base}, "scenario_ids": missions, "published": True,
            "designs": [{"id": n, "name": n, "aerodynamics": {"source": "morphdrone models"}}
                        for n in runs]}  # fmt: skip
    store.set_meta(c.COMPARE_META, meta)
    return store


def test_paired_medians_match_a_hand_computation(tmp_path):
    ok = True
    bix3 = {"0": (ok, 100.0, 10.0), "1": (ok, 200.0, 10.0), "2": (ok, 100.0, 20.0),
            "3": (ok, 50.0, 5.0), "4": (False, 0, 0)}  # fmt: skip
    opt1 = {"0": (ok, 50.0, 8.0), "1": (ok, 50.0, 11.0), "2": (ok, 90.0, 10.0),
            "3": (False, 0, 0), "4": (ok, 10.0, 1.0)}  # fmt: skip
    store = _synthetic(tmp_path, {"opt1": opt1, "bix3": bix3})
    (row,) = c.pair_rows(store)
    # Missions 0-2 both solved: energy -50 %, -75 %, -10 %; time -20 %, +10 %, -50 %.
    assert (row.missions, row.solved, row.baseline_solved, row.paired) == (5, 4, 4, 3)
    assert row.energy_change_median == pytest.approx(-0.5)
    # numpy's linear quartiles of (-0.75, -0.5, -0.1): -0.625 and -0.3
    assert (row.energy_change_q25, row.energy_change_q75) == pytest.approx((-0.625, -0.3))
    assert row.time_change_median == pytest.approx(-0.2)
    assert (row.time_change_q25, row.time_change_q75) == pytest.approx((-0.35, -0.05))
    assert row.energy_less_share == 1.0 and row.time_less_share == pytest.approx(2 / 3)
    assert row.energy_per_d == pytest.approx([50 / 30, 50 / 30, 90 / 30])
    assert row.baseline_time_per_d == pytest.approx([10 / 30, 10 / 30, 20 / 30])
    assert (row.published_energy_change, row.published_time_change) == (-75.0, -22.0)
    text = c.format_table([row], published=True, coverage=5)
    assert "-50.0% [-62.5% .. -30.0%]" in text and "-75%" in text and "37-74 %" in text
    assert "covers 5 of those 972" in text


def test_a_design_with_no_mission_in_common_is_a_row_not_a_crash(tmp_path):
    store = _synthetic(tmp_path, {"opt2": {"0": (False, 0, 0)}, "bix3": {"0": (True, 1, 1)}})
    (row,) = c.pair_rows(store)
    assert row.paired == 0 and np.isnan(row.energy_change_median)
    assert "-  " in c.format_table([row])
    path = c.write_figure([row], tmp_path / "f.png")
    assert path.read_bytes()[:8] == PNG


def test_runs_of_other_aerodynamics_are_not_paired(tmp_path, capsys):
    from morphdrone.reports.paired import main as paired_main

    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    _synthetic(tmp_path / "a", {"opt1": {"0": (True, 1.0, 1.0)}}, base="opt1")
    b = _synthetic(tmp_path / "b", {"bix3": {"0": (True, 2.0, 1.0)}})
    meta = b.get_meta(c.COMPARE_META)
    meta["designs"][0]["aerodynamics"]["source"] = "paper tables"
    b.set_meta(c.COMPARE_META, meta)
    assert paired_main([str(tmp_path / "a"), str(tmp_path / "b"), "--baseline", "bix3"]) == 2
    err = capsys.readouterr().err
    assert "not paired: aerodynamics: morphdrone models against paper tables" in err


def test_settings_differences_name_what_differs():
    old = {"aerodynamics": "design models", "paper_tables": {}, "options_hash": "a",
           "options": {"solve": {"max_iterations": 500, "time_step_max": 0.1}}}  # fmt: skip
    new = {"aerodynamics": "paper tables", "paper_tables": {"x.csv": "1"}, "options_hash": "b",
           "options": {"solve": {"max_iterations": 500, "time_step_max": 0.15}}}  # fmt: skip
    diff = c.settings_differences(old, new)
    assert diff == ["aerodynamics: design models there, paper tables now",
                    "solve.time_step_max: 0.1 against 0.15"]  # fmt: skip
    assert c.settings_differences(old, old) == []


# -- the paper's tables ------------------------------------------------------------------------


def test_paper_tables_fitted_cached_and_recorded(reference_dir, tmp_path):
    from morphdrone.design import load_builtin

    tables = PaperTables.read(reference_dir / "aero")
    bix3 = with_paper_aero(load_builtin("bix3"), tables, tmp_path)
    twist = with_paper_aero(load_builtin("twist"), tables, tmp_path)
    cached = sorted(p.name for p in tmp_path.glob("*.yaml"))
    assert len(cached) == 3 and cached[0].startswith("fixed_wing_bix3.")
    # Other ids than with our models, and the stored YAML says which aerodynamics they fly with.
    assert bix3.design_id() != load_builtin("bix3").design_id()
    assert twist.design_id() != load_builtin("twist").design_id()
    assert aero_source(bix3.to_yaml()) == aero_source(twist.to_yaml()) == "paper tables"
    assert aero_source(load_builtin("twist").to_yaml()) == "morphdrone models"
    # The published table's reference values are the airframe body's.
    body = next(b for b in bix3.to_description().aero_bodies if b.name == "airframe")
    assert (body.area, body.chord) == (0.276, 0.185)
    np.testing.assert_allclose(body.frame.translation, [-0.32, 0.0, 0.02])
    mtimes = {p: p.stat().st_mtime_ns for p in tmp_path.glob("*.yaml")}
    with_paper_aero(load_builtin("bix3"), tables, tmp_path)  # read from the cache, not refitted
    assert {p: p.stat().st_mtime_ns for p in tmp_path.glob("*.yaml")} == mtimes


def test_compare_with_the_paper_tables(reference_dir, tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["compare", "twist", "--baseline", "bix3", "--out", str(out), "--paper-aero",
            str(reference_dir / "aero"), *ONE]  # fmt: skip
    assert main(argv) == 0, capsys.readouterr().err
    data = json.loads((out / c.TABLE_JSON).read_text())
    assert data["settings"]["aerodynamics"] == "paper tables"
    assert "fixed_wing_bix3.csv" in data["settings"]["paper_tables"]
    assert data["rows"][0]["aerodynamics"] == "paper tables" and data["rows"][0]["paired"] == 1
    assert len(list((out / "paper_aero").glob("*.yaml"))) == 3
    # The drones refer to the fitted models relative to the run folder: a moved folder resumes.
    moved = tmp_path / "moved"
    out.rename(moved)
    assert main([*argv[:5], str(moved), *argv[6:]]) == 0
    assert ResultStore(moved / "results.sqlite").count() == 2
    out = moved
    # The same folder with our models: refused, naming the difference.
    capsys.readouterr()
    assert main(["compare", "twist", "--out", str(out), *ONE]) == 2
    assert "aerodynamics: paper tables there, design models now" in capsys.readouterr().err


def test_bad_paper_aero_folders_are_named(reference_dir, tmp_path, capsys):
    from morphdrone.design import load_builtin

    with pytest.raises(PaperAeroError, match="no such folder"):
        PaperTables.read(tmp_path / "nowhere")
    with pytest.raises(PaperAeroError, match="no table of the paper's format.*fixed_wing_"):
        PaperTables.read(tmp_path)
    shutil.copy(reference_dir / "aero" / "fuselage_naca0014_tail0009.csv", tmp_path)
    shutil.copy(reference_dir / "aero" / "wing_naca0009_ar2.5.csv", tmp_path)
    tables = PaperTables.read(tmp_path)
    with pytest.raises(PaperAeroError, match=r"aspect ratio 4 .*wing_<airfoil>_ar4.0.csv.*: 2.5"):
        tables.needed(load_builtin("twist"))
    with pytest.raises(PaperAeroError, match="needs fixed_wing_bix3.csv"):
        tables.needed(load_builtin("bix3"))
    # A table without the paper's columns.
    (tmp_path / "wing_naca0009_ar4.0.csv").write_text("alpha,beta,CD\n0,0,0.1\n")
    with pytest.raises(PaperAeroError, match="missing column.*alpha_deg"):
        with_paper_aero(load_builtin("twist"), PaperTables.read(tmp_path), tmp_path / "cache")
    # On the command line: exit 2 before any solve, nothing fitted.
    out = tmp_path / "run"
    rc = main(["compare", "twist", "--out", str(out), "--paper-aero", str(tmp_path), *QUICK])
    assert rc == 2
    assert "fixed_wing_bix3.csv" in capsys.readouterr().err
    assert not out.exists()


def test_failed_solves_exit_1_with_their_count(tmp_path, capsys):
    # Two Ipopt iterations cannot solve a mission: both drones fail, which is a result.
    argv = ["compare", "twist", "--out", str(tmp_path / "run"), *ONE, "--max-iterations", "2",
            "--no-retry"]  # fmt: skip
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert "2 of 2 solves failed (twist 1, bix3 1)" in err
    (row,) = json.loads((tmp_path / "run" / c.TABLE_JSON).read_text())["rows"]
    assert row["paired"] == 0 and row["energy_change_median"] is None
