"""Fitted aerodynamic models: the coefficients of the six functions on the product basis of
`morphdrone.aero.basis`, their validity box and how well they fit, stored as YAML
(``format: morphdrone-aero-model/1``). Shipped models live in ``morphdrone/aero/data``."""

from __future__ import annotations

import copy
import functools
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from morphdrone.aero import basis
from morphdrone.aero.conventions import COEFFICIENTS

FORMAT = "morphdrone-aero-model/1"
CONVENTION = "morphdrone"
SHIPPED_PACKAGE = "morphdrone.aero.data"


class AeroModelError(ValueError):
    """A model file that cannot be used, or a shipped model that does not exist."""


@dataclass
class AeroModel:
    body: str  # "fuselage", "wing", or a user's name
    coefficients: dict[str, np.ndarray]  # each (N_BASIS,), in basis term order
    aspect_ratio: float | None = None
    validity: dict[str, list[float]] = field(default_factory=dict)  # alpha_deg, beta_deg, reynolds
    fit_metrics: dict[str, dict[str, float]] = field(default_factory=dict)
    source: dict[str, Any] = field(default_factory=dict)

    def coefficient_matrix(self) -> np.ndarray:
        """(6, N_BASIS), rows CD, CL, CY, Cl, Cm, Cn."""
        return np.stack([np.asarray(self.coefficients[k], dtype=float) for k in COEFFICIENTS])

    def evaluate(self, alpha_deg, beta_deg, reynolds) -> dict[str, np.ndarray]:
        """The six coefficients at (broadcast) points; angles in degrees."""
        a, b, re = np.broadcast_arrays(
            np.asarray(alpha_deg, float), np.asarray(beta_deg, float), np.asarray(reynolds, float)
        )
        phi = basis.design_matrix(np.radians(a), np.radians(b), re)
        values = phi @ self.coefficient_matrix().T
        return {k: values[..., i] for i, k in enumerate(COEFFICIENTS)}

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "body": self.body,
            "aspect_ratio": None if self.aspect_ratio is None else float(self.aspect_ratio),
            "convention": CONVENTION,
            "basis": {
                "alpha": list(basis.ALPHA_TERMS),
                "beta": list(basis.BETA_TERMS),
                "reynolds": list(basis.RE_TERMS),
            },
            "coefficients": {
                k: [float(x) for x in np.asarray(self.coefficients[k], float)] for k in COEFFICIENTS
            },
            "validity": {k: [float(x) for x in v] for k, v in self.validity.items()},
            "fit_metrics": _plain(self.fit_metrics),
            "source": _plain(self.source),
        }

    def to_yaml(self, path=None) -> str:
        text = yaml.safe_dump(self.to_dict(), sort_keys=False, default_flow_style=None, width=100)
        if path is not None:
            Path(path).parent.mkdir(parents=True, exist_ok=True)
            Path(path).write_text(text)
        return text

    @classmethod
    def from_dict(cls, d: dict[str, Any], name: str = "model") -> AeroModel:
        if not isinstance(d, dict) or d.get("format") != FORMAT:
            raise AeroModelError(f"{name}: not a {FORMAT} file")
        if d.get("convention") != CONVENTION:
            raise AeroModelError(
                f"{name}: convention {d.get('convention')!r}, expected {CONVENTION!r}"
            )
        b = d.get("basis", {})
        expected = {
            "alpha": basis.ALPHA_TERMS,
            "beta": basis.BETA_TERMS,
            "reynolds": basis.RE_TERMS,
        }
        for key, terms in expected.items():
            if tuple(b.get(key, ())) != tuple(terms):
                raise AeroModelError(f"{name}: basis.{key} {b.get(key)} differs from {list(terms)}")
        coeffs = {}
        for k in COEFFICIENTS:
            row = np.asarray(d.get("coefficients", {}).get(k, []), dtype=float)
            if row.shape != (basis.N_BASIS,) or not np.all(np.isfinite(row)):
                raise AeroModelError(
                    f"{name}: coefficients.{k} must be {basis.N_BASIS} finite numbers"
                )
            coeffs[k] = row
        ar = d.get("aspect_ratio")
        return cls(
            body=str(d.get("body", "")),
            coefficients=coeffs,
            aspect_ratio=None if ar is None else float(ar),
            validity={k: [float(x) for x in v] for k, v in (d.get("validity") or {}).items()},
            fit_metrics=d.get("fit_metrics") or {},
            source=d.get("source") or {},
        )

    @classmethod
    def from_yaml(cls, source) -> AeroModel:
        """From a path (Path, or str without a newline) or from YAML text."""
        if isinstance(source, Path) or "\n" not in str(source):
            path = Path(source)
            if not path.is_file():
                raise AeroModelError(f"{path}: no such file")
            try:
                data = yaml.safe_load(path.read_text())
            except yaml.YAMLError as err:
                raise AeroModelError(f"{path}: not valid YAML ({err})") from err
            return cls.from_dict(data, str(path))
        return cls.from_dict(yaml.safe_load(source))


def _plain(x):
    # numpy scalars/arrays -> plain Python for yaml.safe_dump
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return [_plain(v) for v in x.tolist()]
    if isinstance(x, np.generic):
        return x.item()
    return x


def load_model(path) -> AeroModel:
    return AeroModel.from_yaml(Path(path))


def shipped_name(body: str, aspect_ratio: float | None) -> str:
    if body == "fuselage":
        return "fuselage.yaml"
    return f"wing_ar{float(aspect_ratio):.1f}.yaml"


def available_shipped() -> dict[str, list[float]]:
    """{"fuselage": [], "wing": [aspect ratios]} of the models shipped with the package."""
    out: dict[str, list[float]] = {"fuselage": [], "wing": []}
    for entry in resources.files(SHIPPED_PACKAGE).iterdir():
        n = entry.name
        if n == "fuselage.yaml":
            out["fuselage"] = []
        elif n.startswith("wing_ar") and n.endswith(".yaml"):
            out["wing"].append(float(n[len("wing_ar") : -len(".yaml")]))
    out["wing"].sort()
    return out


def load_shipped(body: str, aspect_ratio: float | None = None) -> AeroModel:
    """A shipped model: body "fuselage" (aspect_ratio ignored) or "wing" with an aspect ratio
    (span of one wing / chord) among the shipped ones."""
    if body not in ("fuselage", "wing"):
        raise AeroModelError(f"unknown body {body!r}: expected 'fuselage' or 'wing'")
    available = available_shipped()["wing"]
    if body == "wing":
        if aspect_ratio is None:
            raise AeroModelError(f"a wing model needs an aspect ratio; available: {available}")
        match = [a for a in available if abs(a - float(aspect_ratio)) < 1e-9]
        if not match:
            raise AeroModelError(
                f"no shipped wing model for aspect ratio {aspect_ratio}; available: {available}"
            )
        aspect_ratio = match[0]
    return copy.deepcopy(_parsed_shipped(shipped_name(body, aspect_ratio)))


@functools.cache
def _parsed_shipped(name: str) -> AeroModel:
    # Parsed once per process: every solve builds its design's model, and parsing the two YAML
    # files took 87 ms of each (a co-design solve takes 1-2 s). The package data do not change.
    entry = resources.files(SHIPPED_PACKAGE) / name
    if not entry.is_file():
        raise AeroModelError(
            f"shipped model {entry.name} missing: run python -m morphdrone.aero.build_shipped"
        )
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    data = yaml.load(entry.read_text(), Loader=loader)  # noqa: S506 (a safe loader)
    return AeroModel.from_dict(data, f"{SHIPPED_PACKAGE}/{entry.name}")


def as_description(model: AeroModel):
    """The model as the multibody description's AeroModelCoefficients."""
    from morphdrone.model.description import AeroModelCoefficients

    name = model.body if model.aspect_ratio is None else f"{model.body}_ar{model.aspect_ratio:g}"
    return AeroModelCoefficients(coefficients=model.coefficient_matrix().copy(), name=name)
