"""Aerodynamic database and identification of a fixed-wing airframe with control surfaces.

The airframe (wing with ailerons, horizontal tail with elevator, vertical tail with rudder, and
the fuselage side) is analysed as ONE body with the pipeline of `morphdrone.aero.build`:
AeroSandbox's vortex lattice method on the whole airplane (so the wing's downwash on the tail is
in), plus NeuralFoil section drag. AeroSandbox 4.2's VLM ignores `ControlSurface` objects; it does
mesh each section's camber line, so a deflected surface is a section whose airfoil carries the
deflected flap (`Airfoil.add_control_surface`), with its own NeuralFoil drag. Boundaries of a
flap are surface boundaries (the ailerons are separate panels), so the flap starts and stops
sharply. The VLM stays linear in the freestream for each geometry: eight solves per deflection
setting give every (alpha, beta) exactly (build.vlm_quadratic_forms).

Deflections are varied one surface at a time (the others at zero), and the model is

    C = A phi(alpha, beta, Re) + D psi(alpha, beta, delta)

with phi the 70-term basis, fitted by the project's identification (relaxed Lasso with intercept,
mirrored in beta) on the delta = 0 data, and psi the control terms of `control_basis`, fitted by
least squares on the increments C(delta) - C(0) (the terms with the right mirror parity only).
Signs, aeronautical: elevator and aileron positive trailing edge down (right aileron; the left
one moves opposite), rudder positive trailing edge left.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml

from morphdrone.aero import control_basis
from morphdrone.aero.build import BodyGeometry, Grid, Surface, coefficients, vlm_quadratic_forms
from morphdrone.aero.conventions import COEFFICIENTS
from morphdrone.aero.fit import fit_database, metrics
from morphdrone.aero.models import AeroModel

FORMAT = "morphdrone-fixed-wing-aero-model/1"
ODD = ("CY", "Cl", "Cn")
# Alpha within the optimiser's +-12 deg, beta within +-30 deg (as the published bix3 model),
# Reynolds for about 5-21 m/s on a 0.18 m chord.
GRID = Grid.steps((-12, 12, 2), (-30, 30, 2), (0.6e5, 2.6e5, 0.4e5))
DEFLECTIONS_DEG = (-20.0, -10.0, -5.0, 5.0, 10.0, 20.0)


@dataclass(frozen=True)
class ControlSurfacePanel(Surface):
    """A rectangular panel, optionally with a trailing-edge flap: `flap` = (hinge x/c, deflection
    deg, trailing edge toward minus the section normal). `helmbold_aspect_ratio` is the aspect
    ratio of the whole lifting surface the panel belongs to (for its sections' effective angle)."""

    flap: tuple[float, float] | None = None
    helmbold_aspect_ratio: float | None = None
    inviscid: bool = True  # False: section drag only, not in the VLM

    @property
    def aspect_ratio(self) -> float:
        if self.helmbold_aspect_ratio is not None:
            return self.helmbold_aspect_ratio
        return Surface.aspect_ratio.fget(self)


@dataclass(frozen=True)
class AirframeGeometry:
    """A conventional airframe, dimensions in metres, x aft of the nose (geometry axes: x back,
    y right, z up). Wing: rectangular inner panel, aileron panel and tip panel with the quarter
    chord straight; tails: rectangular; fuselage: its side as a vertical thick surface."""

    span: float
    wing_root_chord: float
    wing_aileron_chord: float
    wing_tip_chord: float
    wing_quarter_chord_x: float
    wing_z: float
    wing_airfoil: str
    wing_incidence_deg: float
    aileron_span: tuple[float, float]  # y from, y to (one side)
    aileron_hinge: float  # x/c
    htail_chord: float
    htail_half_span: float
    htail_le_x: float
    htail_z: float
    htail_incidence_deg: float
    elevator_hinge: float
    vtail_chord: float
    vtail_height: float
    vtail_le_x: float
    vtail_z: float
    rudder_hinge: float
    tail_airfoil: str
    fuselage_length: float
    fuselage_height: float
    fuselage_airfoil: str

    @property
    def wing_area(self) -> float:
        a0, a1 = self.aileron_span
        half = self.span / 2
        return 2 * (self.wing_root_chord * a0 + self.wing_aileron_chord * (a1 - a0)
                    + self.wing_tip_chord * (half - a1))  # fmt: skip

    @property
    def mean_chord(self) -> float:
        return self.wing_area / self.span


def airframe_body(geo: AirframeGeometry, xyz_ref, aileron=0.0, elevator=0.0, rudder=0.0):
    """BodyGeometry of the airframe with deflections in degrees (aeronautical signs), reference
    area the wing area, chord its mean chord, span the span; xyz_ref in geometry axes."""
    ar = geo.span**2 / geo.wing_area
    a0, a1 = geo.aileron_span
    half = geo.span / 2

    def wing_panel(name, y0, y1, chord, flap=None, panels=6):
        le = geo.wing_quarter_chord_x - 0.25 * chord
        return ControlSurfacePanel(
            name, geo.wing_airfoil, chord, y1 - y0, (le, y0, geo.wing_z),
            incidence_deg=geo.wing_incidence_deg, spanwise_panels=panels, chordwise_panels=10,
            flap=flap, helmbold_aspect_ratio=ar,
        )  # fmt: skip

    surfaces = [
        # inner and tip panels are symmetric pairs; the ailerons are one panel per side
        ControlSurfacePanel(
            "wing_inner", geo.wing_airfoil, geo.wing_root_chord, a0,
            (geo.wing_quarter_chord_x - 0.25 * geo.wing_root_chord, 0.0, geo.wing_z),
            mirrored=True, incidence_deg=geo.wing_incidence_deg, spanwise_panels=5,
            chordwise_panels=10, helmbold_aspect_ratio=ar,
        ),
        wing_panel("aileron_right", a0, a1, geo.wing_aileron_chord,
                   (geo.aileron_hinge, aileron), panels=7),
        wing_panel("aileron_left", -a1, -a0, geo.wing_aileron_chord,
                   (geo.aileron_hinge, -aileron), panels=7),
        ControlSurfacePanel(
            "wing_tip", geo.wing_airfoil, geo.wing_tip_chord, half - a1,
            (geo.wing_quarter_chord_x - 0.25 * geo.wing_tip_chord, a1, geo.wing_z),
            mirrored=True, incidence_deg=geo.wing_incidence_deg, spanwise_panels=2,
            chordwise_panels=10, helmbold_aspect_ratio=ar,
        ),
        ControlSurfacePanel(
            "htail", geo.tail_airfoil, geo.htail_chord, geo.htail_half_span,
            (geo.htail_le_x, 0.0, geo.htail_z), mirrored=True,
            incidence_deg=geo.htail_incidence_deg, spanwise_panels=5, chordwise_panels=10,
            flap=(geo.elevator_hinge, elevator),
        ),
        # The section "up" of a vertical surface is -y (geometry, i.e. left): a positive
        # AeroSandbox deflection moves its trailing edge right, so rudder TE left is negative.
        ControlSurfacePanel(
            "vtail", geo.tail_airfoil, geo.vtail_chord, geo.vtail_height,
            (geo.vtail_le_x, 0.0, geo.vtail_z), vertical=True, spanwise_panels=5,
            chordwise_panels=10, flap=(geo.rudder_hinge, -rudder),
        ),
        # The fuselage side: a thick vertical surface centred on the axis whose section drag is
        # the fuselage's skin and form drag. It is left out of the VLM: its wake sheet lies in
        # the fin's plane, and the deflected rudder then sits a camber height from it (an
        # artefact of tens in C_D); the fuselage's side force is thus not modelled.
        ControlSurfacePanel(
            "fuselage", geo.fuselage_airfoil, geo.fuselage_length, geo.fuselage_height / 2,
            (0.0, 0.0, 0.0), vertical=True, mirrored=True, spanwise_panels=2, chordwise_panels=10,
            inviscid=False,
        ),
    ]  # fmt: skip
    return BodyGeometry(
        "airframe", tuple(surfaces), geo.wing_area, geo.mean_chord, geo.span, tuple(xyz_ref),
        notes={"aileron": aileron, "elevator": elevator, "rudder": rudder},
    )  # fmt: skip


def deflection_settings(deflections_deg=DEFLECTIONS_DEG) -> list[tuple[float, float, float]]:
    """(aileron, elevator, rudder) in degrees: all zero, then one surface at a time."""
    out = [(0.0, 0.0, 0.0)]
    for k in range(3):
        for d in deflections_deg:
            setting = [0.0, 0.0, 0.0]
            setting[k] = float(d)
            out.append(tuple(setting))
    return out


def build_database(
    geo: AirframeGeometry, xyz_ref, grid: Grid = GRID, deflections_deg=DEFLECTIONS_DEG,
    progress: bool = True,
) -> pd.DataFrame:  # fmt: skip
    """Rows alpha, beta, reynolds, aileron, elevator, rudder (degrees), CD..Cn (our convention)."""
    from tqdm import tqdm

    A, B, R = np.meshgrid(grid.alpha_deg, grid.beta_deg, grid.reynolds, indexing="ij")
    frames = []
    t0 = time.perf_counter()
    settings = deflection_settings(deflections_deg)
    for da, de, dr in tqdm(settings, desc="fixed-wing aero", unit="setting", file=sys.stderr,
                           disable=not progress):  # fmt: skip
        body = airframe_body(geo, xyz_ref, da, de, dr)
        df = coefficients(body, vlm_quadratic_forms(body), A.ravel(), B.ravel(), R.ravel())
        df.insert(3, "aileron", da)
        df.insert(4, "elevator", de)
        df.insert(5, "rudder", dr)
        frames.append(df)
    if progress:
        print(f"fixed-wing aero: {len(settings)} settings in {time.perf_counter() - t0:.1f} s",
              file=sys.stderr)  # fmt: skip
    return pd.concat(frames, ignore_index=True)


@dataclass
class FixedWingAeroModel:
    """The clean-airframe model (product basis) plus the control terms."""

    clean: AeroModel
    control: dict[str, np.ndarray]  # each (N_CONTROL,), in control_basis.TERMS order
    reference: dict[str, Any] = field(default_factory=dict)  # area, chord, span, point
    deflection_limits_deg: tuple[float, float] = (-20.0, 20.0)
    fit_metrics: dict[str, dict[str, float]] = field(default_factory=dict)

    def control_matrix(self) -> np.ndarray:
        return np.stack([np.asarray(self.control[k], dtype=float) for k in COEFFICIENTS])

    def evaluate(self, alpha_deg, beta_deg, reynolds, aileron_deg=0.0, elevator_deg=0.0,
                 rudder_deg=0.0) -> dict[str, np.ndarray]:  # fmt: skip
        a, b, re, da, de, dr = np.broadcast_arrays(
            *[
                np.asarray(x, float)
                for x in (alpha_deg, beta_deg, reynolds, aileron_deg, elevator_deg, rudder_deg)
            ]  # fmt: skip
        )
        clean = self.clean.evaluate(a, b, re)
        psi = control_basis.design_matrix(np.radians(a), np.radians(b), np.radians(da),
                                          np.radians(de), np.radians(dr))  # fmt: skip
        inc = psi @ self.control_matrix().T
        return {k: clean[k] + inc[..., i] for i, k in enumerate(COEFFICIENTS)}

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "clean": self.clean.to_dict(),
            "control": {
                "terms": control_basis.term_names(),
                "deflections": "radians; aileron, elevator positive trailing edge down (right "
                "aileron), rudder positive trailing edge left",
                "coefficients": {k: [float(x) for x in self.control[k]] for k in COEFFICIENTS},
                "deflection_limits_deg": [float(x) for x in self.deflection_limits_deg],
            },
            "reference": {
                k: (list(map(float, v)) if isinstance(v, (list, tuple)) else float(v))
                for k, v in self.reference.items()
            },  # fmt: skip
            "fit_metrics": {
                k: {m: float(x) for m, x in v.items()} for k, v in self.fit_metrics.items()
            },  # fmt: skip
        }

    def to_yaml(self, path=None) -> str:
        text = yaml.safe_dump(self.to_dict(), sort_keys=False, default_flow_style=None, width=100)
        if path is not None:
            Path(path).write_text(text)
        return text

    @classmethod
    def from_dict(cls, d: dict[str, Any], name: str = "model") -> FixedWingAeroModel:
        from morphdrone.aero.models import AeroModelError

        if not isinstance(d, dict) or d.get("format") != FORMAT:
            raise AeroModelError(f"{name}: not a {FORMAT} file")
        ctrl = d.get("control") or {}
        if ctrl.get("terms") != control_basis.term_names():
            raise AeroModelError(f"{name}: control.terms must be {control_basis.term_names()}")
        coeffs = ctrl.get("coefficients") or {}
        control = {}
        for k in COEFFICIENTS:
            v = np.asarray(coeffs.get(k, []), dtype=float)
            if v.shape != (control_basis.N_CONTROL,) or not np.all(np.isfinite(v)):
                raise AeroModelError(f"{name}: control.coefficients.{k} needs "
                                     f"{control_basis.N_CONTROL} finite numbers")  # fmt: skip
            control[k] = v
        return cls(
            clean=AeroModel.from_dict(d.get("clean"), name + " (clean)"),
            control=control,
            reference=d.get("reference", {}),
            deflection_limits_deg=tuple(ctrl.get("deflection_limits_deg", (-20.0, 20.0))),
            fit_metrics=d.get("fit_metrics", {}),
        )

    @classmethod
    def from_yaml(cls, path) -> FixedWingAeroModel:
        return cls.from_dict(yaml.safe_load(Path(path).read_text()), str(path))


def fit(df: pd.DataFrame, name: str = "airframe", reference: dict | None = None,
        lasso_alpha: float | None = None) -> FixedWingAeroModel:  # fmt: skip
    """Identify the clean model on the zero-deflection rows, the control terms on the
    increments of the others."""
    defl = df[["aileron", "elevator", "rudder"]].to_numpy()
    zero = np.all(defl == 0.0, axis=1)
    base = df.loc[zero, ["alpha", "beta", "reynolds", *COEFFICIENTS]].reset_index(drop=True)
    kw = {} if lasso_alpha is None else {"lasso_alpha": lasso_alpha}
    clean = fit_database(base, body=name, **kw)
    key = ["alpha", "beta", "reynolds"]
    rows = df.loc[~zero].merge(base, on=key, suffixes=("", "_0"), how="left", validate="m:1")
    if rows[[k + "_0" for k in COEFFICIENTS]].isna().any().any():
        raise ValueError("every deflected point needs its zero-deflection point in the database")
    psi = control_basis.design_matrix(
        np.radians(rows["alpha"]), np.radians(rows["beta"]), np.radians(rows["aileron"]),
        np.radians(rows["elevator"]), np.radians(rows["rudder"]),
    )  # fmt: skip
    control, scores = {}, {}
    full_psi = control_basis.design_matrix(
        np.radians(df["alpha"]), np.radians(df["beta"]), np.radians(df["aileron"]),
        np.radians(df["elevator"]), np.radians(df["rudder"]),
    )  # fmt: skip
    clean_all = clean.evaluate(df["alpha"], df["beta"], df["reynolds"])
    for k in COEFFICIENTS:
        cols = list(control_basis.ODD_TERMS if k in ODD else control_basis.EVEN_TERMS)
        inc = (rows[k] - rows[k + "_0"]).to_numpy()
        sol, *_ = np.linalg.lstsq(psi[:, cols], inc, rcond=None)
        c = np.zeros(control_basis.N_CONTROL)
        c[cols] = sol
        control[k] = c
        scores[k] = metrics(df[k].to_numpy(), np.asarray(clean_all[k]) + full_psi @ c)
    ref = dict(reference or {})
    lim = float(np.max(np.abs(defl)))
    return FixedWingAeroModel(clean, control, ref, (-lim, lim), scores)


def derivatives(model, reynolds: float, alpha0_deg: float = 0.0) -> dict[str, float]:
    """Characteristic figures per radian at beta 0: lift slope, C_D at zero lift, C_m slope, and
    the control derivatives at zero deflection (central differences of +-1 deg). `model` is
    anything with `evaluate(alpha, beta, Re, aileron, elevator, rudder)` (degrees)."""
    h = 1.0
    rad = np.degrees(1.0)

    def ev(a=alpha0_deg, b=0.0, da=0.0, de=0.0, dr=0.0):
        out = model.evaluate(a, b, reynolds, da, de, dr)
        return {k: float(np.asarray(v).reshape(-1)[0]) for k, v in out.items()}

    def d(key, **kw):
        (name,) = kw  # the one variable to differentiate in
        p = ev(**{name: kw[name] + h})
        m = ev(**{name: kw[name] - h})
        return (p[key] - m[key]) / (2 * h) * rad

    # zero-lift angle by a secant step on C_L(alpha)
    cl0 = float(ev(a=0.0)["CL"])
    cla = d("CL", a=0.0)
    a_zl = -cl0 / cla * np.degrees(1.0)
    return {
        "CL_alpha": cla,
        "CL_0": cl0,
        "alpha_zero_lift_deg": a_zl,
        "CD_zero_lift": float(ev(a=a_zl)["CD"]),
        "Cm_alpha": d("Cm", a=0.0),
        "Cm_0": float(ev(a=0.0)["Cm"]),
        "CY_beta": d("CY", b=0.0),
        "Cl_beta": d("Cl", b=0.0),
        "Cn_beta": d("Cn", b=0.0),
        "CL_elevator": d("CL", de=0.0),
        "Cm_elevator": d("Cm", de=0.0),
        "Cl_aileron": d("Cl", da=0.0),
        "Cn_aileron": d("Cn", da=0.0),
        "CY_rudder": d("CY", dr=0.0),
        "Cn_rudder": d("Cn", dr=0.0),
        "Cl_rudder": d("Cl", dr=0.0),
    }


def build_model(design, grid: Grid = GRID, deflections_deg=DEFLECTIONS_DEG, progress: bool = True,
                database_out: str | Path | None = None) -> FixedWingAeroModel:  # fmt: skip
    """Database and identification for a `FixedWingDesign` (reference point: its CG)."""
    geo = design.airframe
    df = build_database(geo, design._aero_reference_geo(), grid, deflections_deg, progress)
    if database_out is not None:
        df.to_csv(database_out, index=False, float_format="%.10g")
    reference = {"area": geo.wing_area, "chord": geo.mean_chord, "span": geo.span,
                 "point": list(design.cg)}  # fmt: skip
    model = fit(df, name=f"{design.name} airframe", reference=reference)
    model.clean.source = {
        "tool": "morphdrone.aero.fixed_wing (AeroSandbox VLM + NeuralFoil)",
        "design": design.name,
        "grid": {"alpha_deg": list(grid.alpha_deg), "beta_deg": list(grid.beta_deg),
                 "reynolds": list(grid.reynolds)},
        "deflections_deg": [float(d) for d in deflections_deg],
    }  # fmt: skip
    return model


def main(argv=None) -> int:
    import argparse

    parser = argparse.ArgumentParser(
        description="Build and fit the aerodynamic model of a fixed-wing design "
        "(`python -m morphdrone.aero.fixed_wing bix3 -o fixed_wing_bix3.yaml`)."
    )
    parser.add_argument("design", help="a fixed-wing design YAML or a shipped one (bix3)")
    parser.add_argument("-o", "--output", required=True, help="model YAML to write")
    parser.add_argument("--database", help="also write the database CSV here")
    args = parser.parse_args(argv)
    from morphdrone.design.fixed_wing import (
        FixedWingDesign,
        fixed_wing_example_names,
        load_fixed_wing_example,
    )

    if args.design in fixed_wing_example_names():
        design = load_fixed_wing_example(args.design)
    else:
        design = FixedWingDesign.from_yaml(args.design)
    model = build_model(design, database_out=args.database)
    model.to_yaml(args.output)
    for k, m in model.fit_metrics.items():
        print(f"{k}: R^2 {m.get('r2', float('nan')):.6f}", file=sys.stderr)
    print(args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
