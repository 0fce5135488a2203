"""Component catalogs: Dynamixel servomotors and propulsion units (docs/design.md).

The YAML files hold the manufacturers' figures only; every model value is derived here:

* resistance R = V_stall / I_stall [ohm]
* torque constant k_t = tau_stall / I_stall [N m/A]
* velocity constant k_v = omega_noload / V_noload [rad/s/V]
* usable torque tau_max = 0.5 tau_stall, usable speed omega_max = 0.5 omega_noload
* viscous friction b_v = 0.1 tau_max / omega_max [N m s/rad]
* rotational inertia of a cube-like body m d^2 / 6, d the mean of the three dimensions
  (isotropic, about the servo's centre, which sits at the joint point)

A catalog file is a YAML mapping with a `servomotors` list and/or a `propulsion_units` list; the
shipped ones are package data. Users may pass their own file; its entries extend the shipped ones.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from morphdrone.design.errors import CatalogError
from morphdrone.model.description import Servomotor

RPM_TO_RAD_S = 2.0 * math.pi / 60.0
USABLE_FRACTION = 0.5  # tau_max and omega_max are half the stall torque and no-load speed
FRICTION_FRACTION = 0.1  # b_v = 0.1 tau_max / omega_max


@dataclass(frozen=True)
class ServomotorSpec:
    """Datasheet figures of a servomotor (SI except speed in rpm and dimensions in mm)."""

    name: str
    stall_torque: float  # N m, at stall_voltage
    stall_current: float  # A, at stall_voltage
    stall_voltage: float  # V
    no_load_speed_rpm: float  # rpm, at no_load_voltage
    no_load_voltage: float  # V
    mass: float  # kg
    dimensions_mm: tuple[float, float, float]
    url: str | None = None

    @property
    def resistance(self) -> float:
        return self.stall_voltage / self.stall_current

    @property
    def torque_constant(self) -> float:
        return self.stall_torque / self.stall_current

    @property
    def no_load_speed(self) -> float:
        """rad/s"""
        return self.no_load_speed_rpm * RPM_TO_RAD_S

    @property
    def velocity_constant(self) -> float:
        return self.no_load_speed / self.no_load_voltage

    @property
    def torque_limit(self) -> float:
        return USABLE_FRACTION * self.stall_torque

    @property
    def speed_limit(self) -> float:
        return USABLE_FRACTION * self.no_load_speed

    @property
    def viscous_friction(self) -> float:
        return FRICTION_FRACTION * self.torque_limit / self.speed_limit

    @property
    def mean_dimension(self) -> float:
        """m"""
        return sum(self.dimensions_mm) / 3.0 / 1000.0

    @property
    def inertia(self) -> float:
        """Principal moment m d^2 / 6 [kg m^2], the same about every axis."""
        return self.mass * self.mean_dimension**2 / 6.0

    @property
    def inertia_matrix(self) -> np.ndarray:
        return self.inertia * np.eye(3)

    def to_model(self) -> Servomotor:
        return Servomotor(
            resistance=self.resistance,
            velocity_constant=self.velocity_constant,
            torque_constant=self.torque_constant,
            torque_limit=self.torque_limit,
            speed_limit=self.speed_limit,
            viscous_friction=self.viscous_friction,
            mass=self.mass,
        )


@dataclass(frozen=True)
class PropulsionUnitSpec:
    """Measured figures of a motor + propeller (+ ESC) test."""

    name: str
    mass: float  # kg
    voltage: float  # V, of the test
    max_thrust: float  # N, u_max
    max_power: float  # W, at max_thrust
    power_coefficients: tuple[float, float, float]  # W_p = c0 + c1 u + c2 u^2 [W]
    torque_thrust_ratio: float  # k_u [m]
    url: str | None = None

    @property
    def thrust_limit(self) -> float:
        return self.max_thrust

    @property
    def thrust_rate_limit(self) -> float:
        """|u_dot| <= 2 u_max (docs/methodology.md, section 2)."""
        return 2.0 * self.max_thrust


_SERVO_FIELDS = {
    "stall_torque": "positive",
    "stall_current": "positive",
    "stall_voltage": "positive",
    "no_load_speed_rpm": "positive",
    "no_load_voltage": "positive",
    "mass": "positive",
}
_PROP_FIELDS = {
    "mass": "positive",
    "voltage": "positive",
    "max_thrust": "positive",
    "max_power": "positive",
    "torque_thrust_ratio": "nonnegative",
}


def _number(value: Any, where: str, sign: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise CatalogError(f"{where} must be a number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise CatalogError(f"{where} must be finite, got {value!r}")
    if sign == "positive" and x <= 0.0:
        raise CatalogError(f"{where} must be positive, got {value!r}")
    if sign == "nonnegative" and x < 0.0:
        raise CatalogError(f"{where} must be non-negative, got {value!r}")
    return x


def _numbers(value: Any, where: str, n: int, sign: str) -> tuple[float, ...]:
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise CatalogError(f"{where} must be a list of {n} numbers, got {value!r}")
    return tuple(_number(v, f"{where}[{i}]", sign) for i, v in enumerate(value))


def _check_keys(entry: dict, where: str, required: set[str], optional: set[str]) -> None:
    missing = sorted(required - entry.keys())
    if missing:
        raise CatalogError(f"{where}: missing field(s) {', '.join(missing)}")
    unknown = sorted(entry.keys() - required - optional)
    if unknown:
        allowed = ", ".join(sorted(required | optional))
        raise CatalogError(f"{where}: unknown field(s) {', '.join(unknown)} (allowed: {allowed})")


def _entry_name(entry: Any, where: str) -> str:
    if not isinstance(entry, dict):
        raise CatalogError(f"{where} must be a mapping, got {entry!r}")
    name = entry.get("name")
    if not isinstance(name, str) or not name.strip():
        raise CatalogError(f"{where}.name must be a non-empty string, got {name!r}")
    return name


def _url(entry: dict, where: str) -> str | None:
    url = entry.get("url")
    if url is not None and not isinstance(url, str):
        raise CatalogError(f"{where}.url must be a string or null, got {url!r}")
    return url


def parse_servomotor(entry: Any, where: str = "servomotor") -> ServomotorSpec:
    name = _entry_name(entry, where)
    where = f"{where} ({name!r})"
    _check_keys(entry, where, {"name", "dimensions_mm", *_SERVO_FIELDS}, {"url"})
    values = {k: _number(entry[k], f"{where}.{k}", s) for k, s in _SERVO_FIELDS.items()}
    dims = _numbers(entry["dimensions_mm"], f"{where}.dimensions_mm", 3, "positive")
    return ServomotorSpec(name=name, dimensions_mm=dims, url=_url(entry, where), **values)


def parse_propulsion_unit(entry: Any, where: str = "propulsion unit") -> PropulsionUnitSpec:
    name = _entry_name(entry, where)
    where = f"{where} ({name!r})"
    _check_keys(entry, where, {"name", "power_coefficients", *_PROP_FIELDS}, {"url"})
    values = {k: _number(entry[k], f"{where}.{k}", s) for k, s in _PROP_FIELDS.items()}
    coeffs = _numbers(entry["power_coefficients"], f"{where}.power_coefficients", 3, "nonnegative")
    url = _url(entry, where)
    return PropulsionUnitSpec(name=name, power_coefficients=coeffs, url=url, **values)


def _read_yaml(path: Path | None, default: str) -> tuple[Any, str]:
    if path is None:
        text = resources.files("morphdrone.design").joinpath("data", default).read_text()
        return yaml.safe_load(text), default
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise CatalogError(f"catalog {path}: cannot read ({exc.strerror})") from exc
    try:
        return yaml.safe_load(text), str(path)
    except yaml.YAMLError as exc:
        raise CatalogError(f"catalog {path}: not valid YAML ({exc})") from exc


def _load(path: Path | None, default: str, key: str, parse, required: bool) -> dict:
    data, label = _read_yaml(path, default)
    if not isinstance(data, dict):
        raise CatalogError(f"catalog {label}: must be a mapping with a '{key}' list")
    unknown = sorted(set(data) - {"servomotors", "propulsion_units"})
    if unknown:
        raise CatalogError(
            f"catalog {label}: unknown key(s) {', '.join(map(str, unknown))} "
            "(allowed: servomotors, propulsion_units)"
        )
    if key not in data:
        if required:
            raise CatalogError(f"catalog {label}: missing '{key}' list")
        return {}
    entries = data[key]
    if not isinstance(entries, list):
        raise CatalogError(f"catalog {label}: '{key}' must be a list")
    out: dict = {}
    for i, entry in enumerate(entries):
        spec = parse(entry, f"{label}: {key}[{i}]")
        if spec.name in out:
            raise CatalogError(f"{label}: {key}[{i}]: duplicate name {spec.name!r}")
        out[spec.name] = spec
    return out


def load_servomotors(path: str | Path | None = None) -> dict[str, ServomotorSpec]:
    """Servomotors of a catalog file (None: the shipped Dynamixel catalog), by name, in file
    order (the co-design's servomotor index is the position in the shipped catalog)."""
    return _load(path, "servomotors.yaml", "servomotors", parse_servomotor, path is None)


def load_propulsion_units(path: str | Path | None = None) -> dict[str, PropulsionUnitSpec]:
    """Propulsion units of a catalog file (None: the shipped catalog), by name, in file order."""
    return _load(
        path, "propulsion_units.yaml", "propulsion_units", parse_propulsion_unit, path is None
    )


def _merge(shipped: dict, user: dict, label: str) -> dict:
    clash = sorted(shipped.keys() & user.keys())
    if clash:
        raise CatalogError(f"user catalog: {label} {', '.join(map(repr, clash))} already shipped")
    return {**shipped, **user}


@lru_cache(maxsize=1)
def _shipped_servomotors() -> dict[str, ServomotorSpec]:
    return load_servomotors()


@lru_cache(maxsize=1)
def _shipped_propulsion_units() -> dict[str, PropulsionUnitSpec]:
    return load_propulsion_units()


def servomotor_catalog(user_path: str | Path | None = None) -> dict[str, ServomotorSpec]:
    """The shipped servomotors plus those of an optional user catalog file."""
    shipped = dict(_shipped_servomotors())
    if user_path is None:
        return shipped
    return _merge(shipped, load_servomotors(user_path), "servomotor(s)")


def propulsion_catalog(user_path: str | Path | None = None) -> dict[str, PropulsionUnitSpec]:
    """The shipped propulsion units plus those of an optional user catalog file."""
    shipped = dict(_shipped_propulsion_units())
    if user_path is None:
        return shipped
    return _merge(shipped, load_propulsion_units(user_path), "propulsion unit(s)")
