"""Shipped models: every aspect ratio and the fuselage load, errors are clear, the multibody
description gets the (6, 56) matrix."""

from __future__ import annotations

import numpy as np
import pytest
from morphdrone.aero import basis, load_shipped
from morphdrone.aero.build import WING_ASPECT_RATIOS
from morphdrone.aero.models import AeroModel, AeroModelError, as_description, available_shipped


def test_all_shipped_models_load():
    assert available_shipped()["wing"] == [float(a) for a in WING_ASPECT_RATIOS]
    for ar in WING_ASPECT_RATIOS:
        m = load_shipped("wing", float(ar))
        assert m.aspect_ratio == float(ar) and m.body == "wing"
        assert m.coefficient_matrix().shape == (6, basis.N_BASIS)
        assert m.fit_metrics["CL"]["r2"] > 0.9999
    fus = load_shipped("fuselage")
    assert fus.validity["beta_deg"] == [-30.0, 30.0]


def test_unknown_aspect_ratio_lists_available():
    with pytest.raises(AeroModelError, match=r"available: \[1.0, 1.5"):
        load_shipped("wing", 2.2)
    with pytest.raises(AeroModelError, match="needs an aspect ratio"):
        load_shipped("wing")
    with pytest.raises(AeroModelError, match="unknown body"):
        load_shipped("tail")


def test_description_and_evaluate_agree():
    m = load_shipped("wing", 4.5)
    desc = as_description(m)
    assert desc.name == "wing_ar4.5"
    # The basis' symbolic-friendly evaluation (used by the generated model) agrees with ours.
    a, b, re = np.radians(4.0), np.radians(10.0), 1.5e5
    vals = basis.evaluate(
        desc.coefficients, np.cos(a), np.sin(a), np.cos(b), np.sin(b), (re - 2.5e4) ** -0.279
    )
    ev = m.evaluate(4.0, 10.0, re)
    assert vals == pytest.approx([float(ev[k]) for k in ("CD", "CL", "CY", "Cl", "Cm", "Cn")])


def test_bad_model_file(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("format: something-else\n")
    with pytest.raises(AeroModelError, match="not a morphdrone-aero-model/1"):
        AeroModel.from_yaml(p)
    with pytest.raises(AeroModelError, match="no such file"):
        AeroModel.from_yaml(tmp_path / "missing.yaml")
