"""Fitted aerodynamic models: the coefficients of the six functions on the product basis of
`morphdrone.aero.basis`, their validity box and how well they fit, stored as YAML
(``format: morphdrone-aero-model/1``). Shipped models live in ``morphdrone/aero/data``.

An optional ``rates`` block holds the body's rate-damping terms (`morphdrone.aero.rate_basis`:
C_l_p, C_m_q, C_n_r... in the nondimensional rates p b/2V, q c/2V, r b/2V about the body's
reference point, FRD). A file without it (older files, the paper's tables) has no rate terms:
its coefficients do not depend on the body's rotation, and ``rate_damping: none`` says so."""

from __future__ import annotations

import copy
import functools
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from morphdrone.aero import basis, rate_basis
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
    rates: dict[str, np.ndarray] | None = None  # each (N_RATE,), rate_basis.TERMS order
    rate_source: dict[str, Any] = field(default_factory=dict)

    @property
    def rate_damping(self) -> str:
        """The kind of rate damping: "vlm" when the model has rate terms (identified from the
        VLM with body rates), "none" when it has none (its coefficients ignore the rotation)."""
        return "none" if self.rates is None else "vlm"

    def rate_matrix(self) -> np.ndarray:
        """(6, N_RATE), rows CD, CL, CY, Cl, Cm, Cn; zeros for a model without rate terms."""
        if self.rates is None:
            return np.zeros((6, rate_basis.N_RATE))
        return np.stack([np.asarray(self.rates[k], dtype=float) for k in COEFFICIENTS])

    def rate_derivatives(self, alpha_deg: float = 0.0) -> dict[str, float]:
        """The stability derivatives in the nondimensional rates at an angle of attack, e.g.
        {"Cl_p": ..., "Cm_q": ..., "Cn_r": ...} (zeros without rate terms)."""
        E = self.rate_matrix()
        s = float(np.sin(np.radians(alpha_deg)))
        return {f"{k}_{r}": float(E[i, j] + E[i, j + 3] * s)
                for i, k in enumerate(COEFFICIENTS) for j, r in enumerate("pqr")}  # fmt: skip

    def coefficient_matrix(self) -> np.ndarray:
        """(6, N_BASIS), rows CD, CL, CY, Cl, Cm, Cn."""
        return np.stack([np.asarray(self.coefficients[k], dtype=float) for k in COEFFICIENTS])

    def evaluate(self, alpha_deg, beta_deg, reynolds, p_hat=0.0, q_hat=0.0,
                 r_hat=0.0) -> dict[str, np.ndarray]:  # fmt: skip
        """The six coefficients at (broadcast) points; angles in degrees, the nondimensional
        body rates p b/2V, q c/2V, r b/2V (FRD; default zero)."""
        a, b, re, ph, qh, rh = np.broadcast_arrays(
            *[np.asarray(x, float) for x in (alpha_deg, beta_deg, reynolds, p_hat, q_hat, r_hat)]
        )
        phi = basis.design_matrix(np.radians(a), np.radians(b), re)
        values = phi @ self.coefficient_matrix().T
        out = {k: values[..., i] for i, k in enumerate(COEFFICIENTS)}
        if self.rates is not None:
            rate = rate_basis.evaluate(self.rate_matrix(), np.sin(np.radians(a)), ph, qh, rh)
            out = {k: out[k] + rate[i] for i, k in enumerate(COEFFICIENTS)}
        return out

    def to_dict(self) -> dict[str, Any]:
        out = {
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
            "rate_damping": self.rate_damping,
        }
        if self.rates is not None:
            out["rates"] = {
                "terms": list(rate_basis.TERMS),
                "rates": RATES_TEXT,
                "coefficients": {
                    k: [float(x) for x in np.asarray(self.rates[k], float)] for k in COEFFICIENTS
                },
                "source": _plain(self.rate_source),
            }
        return out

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
        rates, rate_source = _parse_rates(d, name)
        ar = d.get("aspect_ratio")
        return cls(
            body=str(d.get("body", "")),
            coefficients=coeffs,
            aspect_ratio=None if ar is None else float(ar),
            validity={k: [float(x) for x in v] for k, v in (d.get("validity") or {}).items()},
            fit_metrics=d.get("fit_metrics") or {},
            source=d.get("source") or {},
            rates=rates,
            rate_source=rate_source,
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


RATES_TEXT = "p b/2V, q c/2V, r b/2V with p, q, r the body rates in its FRD aero frame"


def _parse_rates(d: dict[str, Any], name: str):
    """(rates, source) of a model file's optional rates block; (None, {}) without it."""
    rd = d.get("rates")
    if rd is None:
        if d.get("rate_damping", "none") != "none":
            raise AeroModelError(f"{name}: rate_damping {d.get('rate_damping')!r} but no rates "
                                 "block")  # fmt: skip
        return None, {}
    if not isinstance(rd, dict) or rd.get("terms") != list(rate_basis.TERMS):
        raise AeroModelError(f"{name}: rates.terms must be {list(rate_basis.TERMS)}")
    rates = {}
    coeffs = rd.get("coefficients") or {}
    for k in COEFFICIENTS:
        row = np.asarray(coeffs.get(k, []), dtype=float)
        if row.shape != (rate_basis.N_RATE,) or not np.all(np.isfinite(row)):
            raise AeroModelError(
                f"{name}: rates.coefficients.{k} must be {rate_basis.N_RATE} finite numbers"
            )
        rates[k] = row
    return rates, rd.get("source") or {}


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
    from morphdrone.model.description import RateAeroModelCoefficients

    name = model.body if model.aspect_ratio is None else f"{model.body}_ar{model.aspect_ratio:g}"
    return RateAeroModelCoefficients(
        coefficients=model.coefficient_matrix().copy(), name=name,
        rate_coefficients=None if model.rates is None else model.rate_matrix(),
    )  # fmt: skip


def rate_damping_of(description) -> dict[str, str]:
    """{body name: "vlm" | "none"} of a multibody description's aerodynamic bodies with a force
    model: whether each one's coefficients carry rate-damping terms (non-zero ones)."""
    out = {}
    for body in getattr(description, "aero_bodies", []):
        rates = getattr(body.model, "rate_coefficients", None)
        if "probe" in body.name:  # the fixed-wing tip probes carry no force
            continue
        out[body.name] = "none" if rates is None or not np.any(rates) else "vlm"
    return out
