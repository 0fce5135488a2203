"""Design: YAML round trip, validation errors (one test per kind of bad input), grid, id."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import pytest
import yaml
from morphdrone.design import (
    Design,
    DesignError,
    JointSpec,
    example_names,
    load_example,
)

BASE = {
    "name": "test",
    "wing": {
        "chord": 0.2,
        "aspect_ratio": 4.5,
        "x": -0.35,
        "z": -0.03,
        "roll": 10,
        "pitch": -6,
        "yaw": 4,
    },
    "joints": [
        {"kind": "sweep", "servomotor": "XC330-T288-T"},
        {"kind": "twist", "servomotor": "XC330-M181-T"},
    ],
    "propulsion_unit": "T-LF40 2450kv T-5150R propeller",
    "controller_weight": 100,
}


def _with(path: str, value) -> dict:
    """BASE with one entry replaced (path like 'wing.chord' or 'joints.0.kind')."""
    d = copy.deepcopy(BASE)
    *head, last = path.split(".")
    node = d
    for key in head:
        node = node[int(key)] if isinstance(node, list) else node[key]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return d


def test_round_trip_yaml(tmp_path: Path) -> None:
    d = Design.from_dict(BASE)
    path = tmp_path / "d.yaml"
    d.to_yaml(path)
    d2 = Design.from_yaml(path)
    assert d2 == d
    assert d2.to_dict() == d.to_dict()
    assert d2.design_id() == d.design_id()
    assert Design.from_dict(yaml.safe_load(d.to_yaml())) == d


@pytest.mark.parametrize("name", example_names())
def test_examples_round_trip(name: str, tmp_path: Path) -> None:
    d = load_example(name)
    d.to_yaml(tmp_path / "x.yaml")
    assert Design.from_yaml(tmp_path / "x.yaml") == d
    d.check_on_grid()


def test_examples_cover_joint_counts() -> None:
    counts = {len(load_example(n).joints) for n in example_names()}
    assert counts == {0, 1, 2, 3}


def test_design_id_stable_and_name_free() -> None:
    a = Design.from_dict(BASE)
    b = Design.from_dict(_with("name", "another"))
    c = Design.from_dict(_with("wing.chord", 0.25))
    assert a.design_id() == b.design_id() != c.design_id()
    assert len(a.design_id()) == 16
    # int and float inputs give the same design
    assert Design.from_dict(_with("wing.roll", 10.0)).design_id() == a.design_id()


def test_defaults() -> None:
    wing = {"chord": 0.2, "aspect_ratio": 2, "x": -0.2}
    d = Design.from_dict({"wing": wing, "propulsion_unit": BASE["propulsion_unit"]})
    assert d.joints == () and d.controller_weight == 20.0 and d.wing.z == 0.0
    assert d.wing.span == pytest.approx(0.4)


def test_grid() -> None:
    Design.from_dict(BASE).check_on_grid()
    off = Design.from_dict(_with("wing.chord", 0.23))
    with pytest.raises(DesignError, match=r"wing\.chord = 0\.23 is not on the grid"):
        off.check_on_grid()
    psi = Design.from_dict(_with("controller_weight", 33.3))
    assert any("controller_weight" in p for p in psi.off_grid())
    ar = Design.from_dict(_with("wing.aspect_ratio", 1.5))
    ar.check_on_grid()
    with pytest.raises(DesignError, match=r"wing\.aspect_ratio.*paper's minimum 2"):
        ar.check_on_grid(paper_aspect_ratio=True)


# ---- one test per kind of bad input ----------------------------------------------------------


def test_out_of_range() -> None:
    with pytest.raises(DesignError, match=r"wing\.chord = 0\.5 is out of range \[0\.1, 0\.4\] m"):
        Design.from_dict(_with("wing.chord", 0.5))
    with pytest.raises(DesignError, match=r"wing\.roll = 12 is out of range \[-10, 10\] deg"):
        Design.from_dict(_with("wing.roll", 12))
    with pytest.raises(DesignError, match=r"wing\.x = 0 is out of range \[-0\.4, -0\.1\]"):
        Design.from_dict(_with("wing.x", 0.0))


def test_aspect_ratio_out_of_range() -> None:
    with pytest.raises(DesignError, match=r"wing\.aspect_ratio = 0\.5 is out of range \[1, 5\]"):
        Design.from_dict(_with("wing.aspect_ratio", 0.5))


def test_unknown_servomotor() -> None:
    with pytest.raises(DesignError, match=r"joints\[1\]\.servomotor = 'XX-1' is not in the cat"):
        Design.from_dict(_with("joints.1.servomotor", "XX-1"))


def test_unknown_propulsion_unit() -> None:
    with pytest.raises(DesignError, match=r"propulsion_unit = 'none' is not in the catalog"):
        Design.from_dict(_with("propulsion_unit", "none"))


def test_unknown_joint_kind() -> None:
    with pytest.raises(DesignError, match=r"joints\[0\]\.kind = 'roll' is not one of dihedral"):
        Design.from_dict(_with("joints.0.kind", "roll"))


def test_wrong_type() -> None:
    with pytest.raises(DesignError, match=r"wing\.chord must be a number, got str"):
        Design.from_dict(_with("wing.chord", "0.2"))
    with pytest.raises(DesignError, match=r"wing\.z must be a number, got bool"):
        Design.from_dict(_with("wing.z", True))
    with pytest.raises(DesignError, match=r"wing must be a mapping"):
        Design.from_dict(_with("wing", [0.2]))


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_not_finite(bad: float) -> None:
    with pytest.raises(DesignError, match=r"wing\.pitch must be finite"):
        Design.from_dict(_with("wing.pitch", bad))


def test_unknown_key() -> None:
    with pytest.raises(DesignError, match=r"unknown key\(s\) wing\.span in wing"):
        Design.from_dict(_with("wing.span", 0.9))
    with pytest.raises(DesignError, match=r"unknown key\(s\) colour in design"):
        Design.from_dict(_with("colour", "red"))
    with pytest.raises(DesignError, match=r"unknown key\(s\) joints\[0\]\.axis"):
        joint = {"kind": "twist", "servomotor": "XL430-W250", "axis": 1}
        Design.from_dict(_with("joints.0", joint))


def test_missing_key() -> None:
    d = copy.deepcopy(BASE)
    del d["wing"]["chord"]
    with pytest.raises(DesignError, match=r"missing key\(s\) wing\.chord"):
        Design.from_dict(d)


def test_too_many_joints() -> None:
    joints = [{"kind": "twist", "servomotor": "XL430-W250"}] * 4
    with pytest.raises(DesignError, match=r"joints has 4 entries; at most 3"):
        Design.from_dict(_with("joints", joints))
    d = Design.from_dict(BASE)
    with pytest.raises(DesignError, match="at most 3"):
        Design(d.wing, (JointSpec("twist", "XL430-W250"),) * 4, d.propulsion_unit)


def test_bad_controller_weight() -> None:
    with pytest.raises(DesignError, match=r"controller_weight must be positive.*paper set: 1, 5"):
        Design.from_dict(_with("controller_weight", 0))
    assert Design.from_dict(_with("controller_weight", 33.3)).controller_weight == 33.3


def test_bad_user_catalog(tmp_path: Path) -> None:
    path = tmp_path / "cat.yaml"
    path.write_text(yaml.safe_dump({"servomotors": [{"name": "S"}]}))
    with pytest.raises(DesignError, match=r"catalog: .*'S'.*missing field"):
        Design.from_dict(_with("catalog", str(path)))


def test_user_catalog_relative_to_yaml(tmp_path: Path) -> None:
    servo = {
        "name": "MyServo",
        "stall_torque": 2.0,
        "stall_current": 1.0,
        "stall_voltage": 12.0,
        "no_load_speed_rpm": 60,
        "no_load_voltage": 12.0,
        "mass": 0.05,
        "dimensions_mm": [30, 40, 30],
    }
    (tmp_path / "cat.yaml").write_text(yaml.safe_dump({"servomotors": [servo]}))
    d = _with("joints.0.servomotor", "MyServo")
    d["catalog"] = "cat.yaml"
    (tmp_path / "d.yaml").write_text(yaml.safe_dump(d))
    design = Design.from_yaml(tmp_path / "d.yaml")
    assert design.servomotors()[0].torque_limit == 1.0
    assert design.to_description(aero="zeros").joints[0].servomotor.torque_limit == 1.0


def test_unreadable_aero_model() -> None:
    d = Design.from_dict(_with("aero_models", {"wing": "/nonexistent/wing.yaml"}))
    with pytest.raises(DesignError, match=r"aero_models\.wing: cannot read"):
        d.to_description(aero="zeros")


def test_unreadable_design_file(tmp_path: Path) -> None:
    with pytest.raises(DesignError, match="cannot read"):
        Design.from_yaml(tmp_path / "missing.yaml")
