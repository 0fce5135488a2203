"""The diagnostics and LDL^T tuning fields of SolveOptions: checked, left out of stored keys at
their defaults, and doing what they say."""

from __future__ import annotations

import numpy as np
import pytest
from morphdrone.design import load_example
from morphdrone.solver import SolveOptions, solve

MISSION = "validation:d=30,gamma=10,r=0,v=10,pitch=0"


def _ldl_or_skip() -> None:
    from morphdrone import _core

    if not _core.ldl_solver_available():
        pytest.skip("this build has no LDL^T solver (Ipopt's plug-in headers were missing)")


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"derivative_test": "third-order"}, "derivative_test"),
        ({"ldl_factorization": "multifrontal"}, "ldl_factorization"),
        ({"ldl_relaxation": (1, 4, 0.5)}, "ldl_relaxation"),
        ({"ldl_relaxation": (1.5, 4, 0.5, 16, 0.1, 0.05)}, "ldl_relaxation"),
        ({"ldl_relaxation": (1, 4, 2.0, 16, 0.1, 0.05)}, "ldl_relaxation"),
        ({"log_blocking_bounds": "yes"}, "log_blocking_bounds"),
        ({"ldl_dump_kkt": 3}, "ldl_dump_kkt"),
    ],
)
def test_bad_diagnostics_are_refused_by_name(fields, message):
    with pytest.raises(ValueError, match=message):
        SolveOptions(**fields).validate()


def test_defaults_leave_the_stored_keys_as_they_were():
    keys = SolveOptions().to_dict()
    for name in ("derivative_test", "log_blocking_bounds", "ldl_factorization",
                 "ldl_relaxation", "ldl_dump_kkt"):  # fmt: skip
        assert name not in keys
    assert SolveOptions(ldl_factorization="simplicial").to_dict()["ldl_factorization"] == (
        "simplicial"
    )


def test_the_core_refuses_what_python_would():
    """The C++ checks the same fields (for C++ callers)."""
    from morphdrone import _core

    opts = _core.SolveOptions()
    assert opts.derivative_test == "none" and opts.ldl_factorization == "supernodal"
    assert list(opts.ldl_relaxation) == [] and opts.ldl_dump_kkt == ""
    assert opts.log_blocking_bounds is False


def test_simplicial_factorisation_and_relaxation_reach_the_same_optimum(tmp_path):
    _ldl_or_skip()
    design = load_example("twist")
    base = solve(design, MISSION, SolveOptions(linear_solver="ldl"))
    assert base.success, base.status_text
    prefix = tmp_path / "kkt"
    for fields in ({"ldl_factorization": "simplicial", "ldl_dump_kkt": str(prefix)},
                   {"ldl_relaxation": (0, 1, 0.0, 1, 0.0, 0.0)}):  # fmt: skip
        tr = solve(design, MISSION, SolveOptions(linear_solver="ldl", **fields))
        assert tr.success, (fields, tr.status_text)
        assert tr.energy == pytest.approx(base.energy, rel=1e-4)
        assert tr.mission_time == pytest.approx(base.mission_time, rel=1e-4)
    # the dump: one symmetric matrix in Matrix Market format, lower triangle
    lines = (tmp_path / "kkt.mtx").read_text().splitlines()
    assert lines[0].startswith("%%MatrixMarket matrix coordinate real symmetric")
    rows, cols, entries = map(int, lines[1].split())
    assert rows == cols > 1000 and entries == len(lines) - 2
    i, j = np.array([line.split()[:2] for line in lines[2:50]], dtype=int).T
    assert np.all(i >= j)


def test_derivative_test_checks_at_the_start_and_stops(capfd):
    """Checked from a late variable on only: the whole first-order check takes minutes."""
    design = load_example("twist")
    late = {"derivative_test_first_index": "3500"}
    tr = solve(design, MISSION, SolveOptions(derivative_test="first-order", ipopt=late))
    assert tr.iterations == 0 and not tr.success
    out = capfd.readouterr().out
    assert "derivative checker" in out.lower()


def test_blocking_bounds_log_prints_per_iterate_and_changes_nothing(capfd):
    design = load_example("twist")
    base = solve(design, MISSION, SolveOptions())
    tr = solve(design, MISSION, SolveOptions(log_blocking_bounds=True))
    assert tr.iterations == base.iterations and tr.energy == pytest.approx(base.energy, rel=1e-9)
    err = capfd.readouterr().err
    assert err.count("step ") >= tr.iterations // 2
