"""Identification: fitting the paper's tables, the model file, input validation."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from morphdrone.aero import basis
from morphdrone.aero.conventions import COEFFICIENTS, from_paper
from morphdrone.aero.database import AeroDatabaseError
from morphdrone.aero.fit import fit_database, parity_mask
from morphdrone.aero.models import AeroModel, as_description

WING_ARS = ("1.0", "1.5", "2.0", "2.5", "3.0", "3.5", "4.0", "4.5", "5.0")


def _paper(reference_dir, name):
    return from_paper(pd.read_csv(reference_dir / "aero" / f"{name}.csv"))


@pytest.mark.parametrize(
    "name", ["fuselage_naca0014_tail0009"] + [f"wing_naca0009_ar{a}" for a in WING_ARS]
)
def test_fit_recovers_paper_tables(reference_dir, name):
    model = fit_database(_paper(reference_dir, name))
    r2 = {k: model.fit_metrics[k]["r2"] for k in COEFFICIENTS}
    assert r2["CD"] >= 0.999, r2
    assert r2["CL"] >= 0.999 and r2["Cm"] >= 0.999, r2
    assert min(r2["CY"], r2["Cl"], r2["Cn"]) >= 0.99, r2


def test_fit_respects_parity_and_keeps_intercept(reference_dir):
    model = fit_database(_paper(reference_dir, "fuselage_naca0014_tail0009"))
    M = model.coefficient_matrix()
    assert M.shape == (6, basis.N_BASIS)
    odd = parity_mask(True)
    for i, k in enumerate(COEFFICIENTS):
        wrong = ~odd if k in ("CY", "Cl", "Cn") else odd
        assert np.all(M[i, wrong] == 0.0), k
    assert M[0, 0] != 0.0  # C_D keeps its constant term
    out = model.evaluate([2.0, 2.0], [10.0, -10.0], [6e5, 6e5])
    assert out["Cn"][0] == pytest.approx(-out["Cn"][1])
    assert out["CD"][0] == pytest.approx(out["CD"][1])


def test_yaml_roundtrip(tmp_path, reference_dir):
    model = fit_database(
        _paper(reference_dir, "wing_naca0009_ar2.0"), body="wing", aspect_ratio=2.0
    )
    path = tmp_path / "m.yaml"
    model.to_yaml(path)
    back = AeroModel.from_yaml(path)
    assert back.body == "wing" and back.aspect_ratio == 2.0
    assert back.coefficient_matrix() == pytest.approx(model.coefficient_matrix(), rel=1e-12)
    assert back.validity["beta_deg"] == [-130.0, 130.0]
    desc = as_description(back)
    assert desc.coefficients.shape == (6, basis.N_BASIS)


def _synthetic(n_alpha=5, n_beta=7):
    a, b, r = np.meshgrid(np.linspace(-10, 10, n_alpha), np.linspace(-30, 30, n_beta), [1e5, 3e5])
    df = pd.DataFrame({"alpha": a.ravel(), "beta": b.ravel(), "reynolds": r.ravel()})
    ar, br = np.radians(df.alpha), np.radians(df.beta)
    df["CD"] = 0.02 + 0.5 * np.sin(ar) ** 2 + 0.1 * np.sin(br) ** 2
    df["CL"] = 4.0 * np.sin(ar) * np.cos(br) ** 2
    df["CY"] = -0.3 * np.sin(br)
    df["Cl"] = -0.05 * np.sin(br) * np.cos(ar)
    df["Cm"] = -0.4 * np.sin(ar)
    df["Cn"] = 0.1 * np.sin(br)
    return df


def test_synthetic_fit_and_basis_subset():
    df = _synthetic()
    model = fit_database(df)
    for k in COEFFICIENTS:
        assert model.fit_metrics[k]["r2"] > 0.9999, k
    names = basis.term_names()
    keep = [n for n in names if n.endswith("*1") and "sin(2a)" not in n]
    sub = fit_database(df, terms=keep)
    used = np.flatnonzero(np.any(sub.coefficient_matrix() != 0, axis=0))
    assert all(names[i] in keep for i in used)


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda d: d.drop(columns=["Cm"]), "missing columns Cm"),
        (lambda d: d.assign(CL=d.CL.where(d.index != 3)), "NaN"),
        (lambda d: pd.concat([d, d.iloc[[5]]], ignore_index=True), "duplicated"),
        (lambda d: d.assign(reynolds=d.reynolds.where(d.index != 7, 1e4)), "reynolds outside"),
    ],
)
def test_bad_databases_are_rejected_with_rows(mutate, message):
    with pytest.raises(AeroDatabaseError, match=message) as err:
        fit_database(mutate(_synthetic()))
    if message != "missing columns Cm":
        assert "rows" in str(err.value)
    if message == "NaN":
        assert "rows 5" in str(err.value)  # CSV line = index + 2
