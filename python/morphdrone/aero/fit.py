"""Identification of the coefficient functions from a database (paper III.C):
linear regression on the product basis of `morphdrone.aero.basis` with Lasso, keeping the
intercept (the constant term), on data mirrored in sideslip. C_Y, C_l, C_n are odd in beta and
use only the odd-in-beta terms; C_D, C_L, C_m use only the even ones."""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from morphdrone.aero import basis
from morphdrone.aero.conventions import COEFFICIENTS, ODD_IN_BETA
from morphdrone.aero.database import Limits, mirror_in_beta, read_database
from morphdrone.aero.models import AeroModel

# Lasso penalty on standardised features and targets. Small: the tables are smooth and dense.
DEFAULT_LASSO_ALPHA = 1e-6
CONSTANT_TERM = basis.term_index(0, 0, 0)


def parity_mask(odd: bool) -> np.ndarray:
    """Terms whose beta factor is odd (odd=True) or even in beta."""
    m = np.zeros(basis.N_BASIS, dtype=bool)
    for ia in range(basis.N_ALPHA):
        for ib in range(basis.N_BETA):
            for ir in range(basis.N_RE):
                m[basis.term_index(ia, ib, ir)] = (ib in basis.ODD_BETA_TERMS) == odd
    return m


def basis_mask(terms: Sequence | np.ndarray | None) -> np.ndarray:
    """A subset of the basis as a boolean mask: None (all), a mask, term indices or term names."""
    if terms is None:
        return np.ones(basis.N_BASIS, dtype=bool)
    arr = np.asarray(terms)
    if arr.dtype == bool:
        if arr.shape != (basis.N_BASIS,):
            raise ValueError(f"basis mask must have {basis.N_BASIS} entries, got {arr.shape}")
        return arr.copy()
    names = basis.term_names()
    mask = np.zeros(basis.N_BASIS, dtype=bool)
    for t in terms:
        if isinstance(t, str):
            if t not in names:
                raise ValueError(f"unknown basis term {t!r}; terms look like {names[1]!r}")
            mask[names.index(t)] = True
        else:
            if not 0 <= int(t) < basis.N_BASIS:
                raise ValueError(f"basis term index {t} outside 0..{basis.N_BASIS - 1}")
            mask[int(t)] = True
    return mask


def _lasso(
    phi: np.ndarray, y: np.ndarray, used: np.ndarray, intercept: bool, lam: float, refit: bool
):
    """Lasso on standardised columns; returns the full coefficient row (N_BASIS,).

    The basis is strongly collinear on these grids (sin^2 b, sin^2 2b, cos^3 2b, cos b ...), so
    coordinate descent stops far from its optimum (R^2 0.997 where least squares reaches 1 on
    the paper's own C_D tables). With `refit` the terms Lasso selects are refit by least squares
    (relaxed Lasso): Lasso chooses the terms, least squares removes its shrinkage."""
    from sklearn.exceptions import ConvergenceWarning
    from sklearn.linear_model import Lasso

    row = np.zeros(basis.N_BASIS)
    cols = np.flatnonzero(used & (np.arange(basis.N_BASIS) != CONSTANT_TERM))
    X = phi[:, cols]
    x_mean = X.mean(axis=0) if intercept else np.zeros(len(cols))
    y_mean = y.mean() if intercept else 0.0
    Xc = X - x_mean
    x_scale = np.sqrt((Xc**2).mean(axis=0))
    keep = x_scale > 1e-12  # a column constant on this grid is the intercept's business
    cols, Xc, x_mean, x_scale = cols[keep], Xc[:, keep], x_mean[keep], x_scale[keep]
    yc = y - y_mean
    y_scale = np.sqrt((yc**2).mean())
    if y_scale < 1e-15 or len(cols) == 0:
        if intercept:
            row[CONSTANT_TERM] = y_mean
        return row
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        reg = Lasso(alpha=lam, fit_intercept=False, max_iter=20_000, tol=1e-10, precompute=True)
        reg.fit(Xc / x_scale, yc / y_scale)
    ws = reg.coef_
    support = ws != 0
    if refit and support.any():
        sol, *_ = np.linalg.lstsq((Xc / x_scale)[:, support], yc / y_scale, rcond=1e-12)
        ws = np.zeros_like(ws)
        ws[support] = sol
    w = ws * y_scale / x_scale
    row[cols] = w
    if intercept:
        row[CONSTANT_TERM] = y_mean - float(x_mean @ w)
    return row


def metrics(y: np.ndarray, pred: np.ndarray) -> dict[str, float]:
    """R^2 (1 for constant data fitted exactly), NRMSE (RMSE / data range), max |error|."""
    err = pred - y
    ss_res = float(err @ err)
    ss_tot = float(((y - y.mean()) ** 2).sum())
    rng = float(y.max() - y.min())
    rmse = float(np.sqrt(ss_res / len(y)))
    if ss_tot > 1e-24:
        r2 = 1.0 - ss_res / ss_tot
    else:
        r2 = 1.0 if rmse < 1e-9 else float("nan")
    return {
        "r2": r2,
        "nrmse": rmse / rng if rng > 1e-12 else (0.0 if rmse < 1e-12 else float("inf")),
        "max_error": float(np.abs(err).max()),
    }


def fit_database(
    source: pd.DataFrame | str | Path,
    *,
    body: str = "custom",
    aspect_ratio: float | None = None,
    terms: Sequence | np.ndarray | None = None,
    lasso_alpha: float = DEFAULT_LASSO_ALPHA,
    refit: bool = True,
    mirror: bool = True,
    validity: dict[str, Sequence[float]] | None = None,
    limits: Limits | None = None,
    source_info: dict | None = None,
) -> AeroModel:
    """Fit the six coefficient functions of a database (CSV path or DataFrame in our convention).
    `terms` restricts the basis (mask, indices or names); `validity` overrides the box of the
    data (alpha_deg, beta_deg, reynolds) stored with the model; `refit` refits Lasso's terms by
    least squares (see _lasso)."""
    df = read_database(source, limits)
    data = mirror_in_beta(df) if mirror else df
    phi = basis.design_matrix(np.radians(data["alpha"]), np.radians(data["beta"]), data["reynolds"])
    user = basis_mask(terms)
    coeffs, used_terms = {}, {}
    for k in COEFFICIENTS:
        odd = k in ODD_IN_BETA
        used = user & parity_mask(odd)
        # Odd functions have no constant; even ones keep the intercept unless the user drops it.
        intercept = (not odd) and bool(user[CONSTANT_TERM])
        coeffs[k] = _lasso(phi, data[k].to_numpy(float), used, intercept, lasso_alpha, refit)
        used_terms[k] = int(np.count_nonzero(coeffs[k]))
    model = AeroModel(body=body, coefficients=coeffs, aspect_ratio=aspect_ratio)
    pred = model.evaluate(df["alpha"], df["beta"], df["reynolds"])
    model.fit_metrics = {
        k: {**metrics(df[k].to_numpy(float), pred[k]), "terms": used_terms[k]} for k in COEFFICIENTS
    }
    box = {
        "alpha_deg": [float(data["alpha"].min()), float(data["alpha"].max())],
        "beta_deg": [float(data["beta"].min()), float(data["beta"].max())],
        "reynolds": [float(data["reynolds"].min()), float(data["reynolds"].max())],
    }
    box.update({k: [float(v[0]), float(v[1])] for k, v in (validity or {}).items()})
    model.validity = box
    info = {
        "database": str(source) if not isinstance(source, pd.DataFrame) else "DataFrame",
        "points": len(df),
        "method": ("relaxed " if refit else "")
        + "Lasso on morphdrone.aero.basis, intercept kept"
        + (", data mirrored in beta" if mirror else ""),
        "lasso_alpha": float(lasso_alpha),
        "basis_mask": [int(i) for i in np.flatnonzero(user)] if terms is not None else "all",
    }
    info.update(source_info or {})
    model.source = info
    return model


def format_metrics(model: AeroModel) -> str:
    lines = [f"{'coef':<5} {'R2':>10} {'NRMSE':>10} {'max_err':>11} {'terms':>5}"]
    for k in COEFFICIENTS:
        m = model.fit_metrics[k]
        lines.append(
            f"{k:<5} {m['r2']:>10.6f} {m['nrmse']:>10.2e} {m['max_error']:>11.3e}"
            f" {m.get('terms', 0):>5d}"
        )
    return "\n".join(lines)
