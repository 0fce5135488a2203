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
