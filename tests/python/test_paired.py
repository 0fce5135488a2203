"""The paired comparison of two validate runs, mission by mission."""

from __future__ import annotations

import numpy as np
import pytest
from morphdrone.reports.paired import compare, main
from morphdrone.store import ResultStore


def _run(path, design, results):
    store = ResultStore(path / "results.sqlite")
    for name, (ok, energy, time) in results.items():
        store.put_scenario(name, name, None)
        store.put(design, name, "h", {"success": ok, "status": "x", "energy": energy,
                                      "mission_time": time, "design_name": design})  # fmt: skip
    return store


def test_ratios_on_the_missions_both_solved(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    none = (False, None, None)
    morph = {"m1": (True, 50.0, 5.0), "m2": (True, 90.0, 6.0), "m3": none, "m4": (True, 1, 1)}
    bix3 = {"m1": (True, 100.0, 4.0), "m2": (True, 60.0, 6.0), "m3": (True, 70, 7), "m4": none}
    a = _run(tmp_path / "a", "morph", morph)
    b = _run(tmp_path / "b", "bix3", bix3)
    c = compare(a, b)
    assert (c.design_a, c.design_b, c.missions, c.only_a, c.only_b) == ("morph", "bix3", 2, 1, 1)
    np.testing.assert_allclose(sorted(c.energy_ratio), [-0.5, 0.5])
    np.testing.assert_allclose(sorted(c.time_ratio), [0.0, 0.25])
    assert "2 missions both solved" in c.text()


def test_a_run_with_two_designs_is_refused(tmp_path, capsys):
    store = _run(tmp_path, "one", {"m1": (True, 1.0, 1.0)})
    store.put("two", "m1", "h", {"success": True, "status": "x", "energy": 1.0,
                                 "mission_time": 1.0})  # fmt: skip
    with pytest.raises(ValueError, match="holds 2 designs"):
        compare(store, store)
    assert main([str(tmp_path), str(tmp_path / "nowhere")]) == 2
    assert "no result store" in capsys.readouterr().err


def test_every_design_of_a_run_against_a_baseline(tmp_path, capsys):
    store = _run(tmp_path, "bix3", {"m1": (True, 100.0, 10.0), "m2": (True, 100.0, 10.0)})
    for design, energy in (("opt1", 50.0), ("opt2", 150.0)):
        for mission in ("m1", "m2"):
            result = {"success": True, "status": "x", "energy": energy, "mission_time": 8.0,
                      "design_name": design}  # fmt: skip
            store.put(design, mission, "h", result)
    c = compare(store, store, "opt2", "bix3")
    np.testing.assert_allclose(c.energy_ratio, [0.5, 0.5])
    assert main([str(tmp_path), "--baseline", "bix3"]) == 0
    out = capsys.readouterr().out
    assert "opt1 against bix3 on the 2 missions" in out and "energy median -50.0%" in out
    assert "opt2 against bix3" in out and "time   median -20.0%" in out
    assert main([str(tmp_path), "--baseline", "opt9"]) == 2
    assert "no design 'opt9'" in capsys.readouterr().err
    assert main([str(tmp_path)]) == 2
    assert "--baseline" in capsys.readouterr().err
    with pytest.raises(ValueError, match="no design 'opt9'.*holds bix3, opt1, opt2"):
        compare(store, store, "opt9", "bix3")


def test_a_design_flown_with_two_option_sets_is_refused(tmp_path):
    store = _run(tmp_path, "opt1", {"m1": (True, 1.0, 1.0)})
    store.put("opt1", "m1", "other", {"success": True, "status": "x", "energy": 2.0,
                                      "mission_time": 1.0, "design_name": "opt1"})  # fmt: skip
    with pytest.raises(ValueError, match="2 solver option sets"):
        compare(store, store)
