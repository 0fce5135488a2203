"""Catalogs: derived values against the published reference catalogs, and bad catalog files."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest
import yaml
from morphdrone.design import (
    CatalogError,
    DesignError,
    load_propulsion_units,
    load_servomotors,
    propulsion_catalog,
    servomotor_catalog,
)

REL = 1e-9


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open() as f:
        return list(csv.DictReader(f))


def _close(ours: float, theirs: float) -> bool:
    return math.isclose(ours, theirs, rel_tol=REL, abs_tol=0.0) or ours == theirs


def test_servomotors_match_reference(reference_dir: Path) -> None:
    rows = _rows(reference_dir / "catalogs" / "servomotors.csv")
    servos = load_servomotors()
    assert len(rows) == len(servos) == 15
    # the catalog order is the co-design's servomotor index
    assert [r["name"] for r in rows] == list(servos)
    for row in rows:
        s = servos[row["name"]]
        pairs = {
            "mass": s.mass,
            "inertia_xx": s.inertia,
            "inertia_yy": s.inertia,
            "inertia_zz": s.inertia,
            "resistance": s.resistance,
            "motor_velocity_constant": s.velocity_constant,
            "motor_torque_constant": s.torque_constant,
            "torque_limit": s.torque_limit,
            "speed_limit": s.speed_limit,
            "viscous_friction": s.viscous_friction,
        }
        for key, ours in pairs.items():
            assert _close(ours, float(row[key])), (row["name"], key, ours, row[key])
        if row["url"]:
            assert s.url == row["url"]


def test_propulsion_units_match_reference(reference_dir: Path) -> None:
    rows = _rows(reference_dir / "catalogs" / "propulsion_units.csv")
    units = load_propulsion_units()
    assert [r["name"] for r in rows] == list(units)
    for row in rows:
        u = units[row["name"]]
        pairs = {
            "mass": u.mass,
            "voltage": u.voltage,
            "max_thrust": u.thrust_limit,
            "max_power": u.max_power,
            "power_coeff_c0": u.power_coefficients[0],
            "power_coeff_c1": u.power_coefficients[1],
            "power_coeff_c2": u.power_coefficients[2],
            "ratio_torque_thrust": u.torque_thrust_ratio,
        }
        for key, ours in pairs.items():
            assert _close(ours, float(row[key])), (row["name"], key, ours, row[key])
        assert u.url == row["url"]
        assert u.thrust_rate_limit == 2 * u.thrust_limit


def test_xc330_m181_datasheet_figures() -> None:
    s = load_servomotors()["XC330-M181-T"]
    assert (s.stall_torque, s.stall_current, s.stall_voltage) == (0.6, 1.8, 5.0)
    assert s.mass == 0.023 and s.dimensions_mm == (20.0, 34.0, 26.0)
    assert s.inertia == pytest.approx(2.7259259259259264e-06, rel=1e-12)
    model = s.to_model()
    assert model.torque_limit == pytest.approx(0.3) and model.mass == 0.023


GOOD_SERVO = {
    "name": "MyServo",
    "stall_torque": 1.0,
    "stall_current": 1.0,
    "stall_voltage": 12.0,
    "no_load_speed_rpm": 60,
    "no_load_voltage": 12.0,
    "mass": 0.05,
    "dimensions_mm": [30, 40, 30],
}


def _write(tmp_path: Path, data) -> Path:
    path = tmp_path / "catalog.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_user_catalog_extends_shipped(tmp_path: Path) -> None:
    path = _write(tmp_path, {"servomotors": [GOOD_SERVO]})
    servos = servomotor_catalog(path)
    assert "MyServo" in servos and "XC330-M181-T" in servos
    assert servos["MyServo"].torque_limit == 0.5
    assert propulsion_catalog(path) == propulsion_catalog()


def test_missing_field(tmp_path: Path) -> None:
    entry = dict(GOOD_SERVO)
    del entry["stall_current"]
    with pytest.raises(CatalogError, match=r"MyServo.*stall_current"):
        load_servomotors(_write(tmp_path, {"servomotors": [entry]}))


def test_negative_value(tmp_path: Path) -> None:
    entry = dict(GOOD_SERVO, mass=-0.05)
    with pytest.raises(CatalogError, match=r"MyServo.*\.mass must be positive"):
        load_servomotors(_write(tmp_path, {"servomotors": [entry]}))


def test_nan_value(tmp_path: Path) -> None:
    path = tmp_path / "c.yaml"
    text = yaml.safe_dump({"servomotors": [GOOD_SERVO]})
    path.write_text(text.replace("mass: 0.05", "mass: .nan"))
    with pytest.raises(CatalogError, match=r"mass must be finite"):
        load_servomotors(path)


def test_duplicate_name(tmp_path: Path) -> None:
    with pytest.raises(CatalogError, match=r"duplicate name 'MyServo'"):
        load_servomotors(_write(tmp_path, {"servomotors": [GOOD_SERVO, GOOD_SERVO]}))


def test_clash_with_shipped(tmp_path: Path) -> None:
    entry = dict(GOOD_SERVO, name="XC330-M181-T")
    with pytest.raises(CatalogError, match=r"XC330-M181-T.*already shipped"):
        servomotor_catalog(_write(tmp_path, {"servomotors": [entry]}))


def test_unknown_field(tmp_path: Path) -> None:
    entry = dict(GOOD_SERVO, colour="blue")
    with pytest.raises(CatalogError, match=r"unknown field.*colour"):
        load_servomotors(_write(tmp_path, {"servomotors": [entry]}))


def test_bad_propulsion_coefficients(tmp_path: Path) -> None:
    entry = {
        "name": "P",
        "mass": 0.03,
        "voltage": 12,
        "max_thrust": 4,
        "max_power": 100,
        "power_coefficients": [0, 15],
        "torque_thrust_ratio": 0.01,
    }
    with pytest.raises(CatalogError, match=r"'P'.*power_coefficients must be a list of 3"):
        load_propulsion_units(_write(tmp_path, {"propulsion_units": [entry]}))


def test_unreadable_catalog(tmp_path: Path) -> None:
    with pytest.raises(CatalogError, match="cannot read"):
        load_servomotors(tmp_path / "nope.yaml")
    assert issubclass(CatalogError, DesignError) and issubclass(CatalogError, ValueError)
