"""Aerodynamic databases: tables of the six coefficients over (alpha, beta, Reynolds), in our
convention (morphdrone.aero.conventions), angles in degrees. One row per point; CSV columns
``alpha, beta, reynolds, CD, CL, CY, Cl, Cm, Cn``. Users can bring their own (any grid)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from morphdrone.aero.basis import REYNOLDS_OFFSET
from morphdrone.aero.conventions import COEFFICIENTS, EVEN_IN_BETA

INPUTS = ("alpha", "beta", "reynolds")
COLUMNS = INPUTS + COEFFICIENTS


class AeroDatabaseError(ValueError):
    """A database that cannot be fitted; the message names the offending rows or columns."""


@dataclass(frozen=True)
class Limits:
    """What a database may contain (the basis is only defined for Re > 2.5e4)."""

    alpha_deg: tuple[float, float] = (-90.0, 90.0)
    beta_deg: tuple[float, float] = (-180.0, 180.0)
    reynolds: tuple[float, float] = (REYNOLDS_OFFSET * 1.01, 1e8)


def _rows(index, limit: int = 10) -> str:
    # CSV line numbers (header is line 1) so that users find them in their file.
    lines = [str(int(i) + 2) for i in index]
    more = f" (+{len(lines) - limit} more)" if len(lines) > limit else ""
    return ", ".join(lines[:limit]) + more


def read_database(source, limits: Limits | None = None) -> pd.DataFrame:
    """Read and validate a database (path to CSV or DataFrame). Raises AeroDatabaseError."""
    if isinstance(source, pd.DataFrame):
        df = source.copy()
        name = "database"
    else:
        path = Path(source)
        name = str(path)
        if not path.is_file():
            raise AeroDatabaseError(f"{name}: no such file")
        try:
            df = pd.read_csv(path)
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as err:
            raise AeroDatabaseError(f"{name}: not a readable CSV ({err})") from err
    validate(df, limits, name)
    return df[list(COLUMNS)].astype(float).reset_index(drop=True)


def validate(df: pd.DataFrame, limits: Limits | None = None, name: str = "database") -> None:
    limits = limits or Limits()
    missing = [c for c in COLUMNS if c not in df.columns]
    if missing:
        hint = " (the paper's tables: convert with morphdrone.aero.conventions.from_paper)"
        hint = hint if "alpha_deg" in df.columns else ""
        raise AeroDatabaseError(f"{name}: missing columns {', '.join(missing)}{hint}")
    if len(df) == 0:
        raise AeroDatabaseError(f"{name}: no rows")
    values = df[list(COLUMNS)].apply(pd.to_numeric, errors="coerce")
    bad = values.isna().any(axis=1) | ~np.isfinite(values.fillna(0.0)).all(axis=1)
    if bad.any():
        raise AeroDatabaseError(
            f"{name}: NaN, infinite or non-numeric values in rows {_rows(df.index[bad])}"
        )
    dup = values.duplicated(subset=list(INPUTS), keep=False)
    if dup.any():
        raise AeroDatabaseError(
            f"{name}: duplicated (alpha, beta, reynolds) points in rows {_rows(df.index[dup])}"
        )
    for col, (lo, hi) in zip(
        INPUTS, (limits.alpha_deg, limits.beta_deg, limits.reynolds), strict=True
    ):
        out = (values[col] < lo) | (values[col] > hi)
        if out.any():
            raise AeroDatabaseError(
                f"{name}: {col} outside [{lo:g}, {hi:g}] in rows {_rows(df.index[out])}"
            )


def mirror_in_beta(df: pd.DataFrame) -> pd.DataFrame:
    """Symmetrise a database in sideslip: every point also at -beta with the odd coefficients
    negated, then averaged where both existed. Our bodies are left-right symmetric, so this
    only removes numerical noise and fills half-grids."""
    mirrored = df.copy()
    mirrored["beta"] = -mirrored["beta"] + 0.0
    for k in COEFFICIENTS:
        if k not in EVEN_IN_BETA:
            mirrored[k] = -mirrored[k]
    both = pd.concat([df, mirrored], ignore_index=True)
    both["beta"] = both["beta"].round(9) + 0.0
    return both.groupby(list(INPUTS), as_index=False)[list(COEFFICIENTS)].mean()


def write_database(df: pd.DataFrame, path) -> None:
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    df[list(COLUMNS)].to_csv(path, index=False, float_format="%.9g")
