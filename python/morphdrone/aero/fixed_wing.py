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

from morphdrone.aero import basis, control_basis, rate_basis
from morphdrone.aero.build import (
    BodyGeometry,
    Grid,
    Surface,
    coefficients,
    fit_rates,
    rate_derivatives,
    vlm_quadratic_forms,
)
from morphdrone.aero.conventions import COEFFICIENTS
from morphdrone.aero.drag_buildup import (
    BluffPart,
    BodyPart,
    Buildup,
    DragArea,
    Finish,
    LiftingPart,
)
from morphdrone.aero.fit import fit_database, metrics
from morphdrone.aero.models import AeroModel

FORMAT = "morphdrone-fixed-wing-aero-model/1"
ODD = ("CY", "Cl", "Cn")
# Alpha within the optimiser's +-12 deg, beta within +-30 deg (as the published bix3 model),
# Reynolds for about 5-21 m/s on a 0.18 m chord.
GRID = Grid.steps((-12, 12, 2), (-30, 30, 2), (0.6e5, 2.6e5, 0.4e5))
DEFLECTIONS_DEG = (-20.0, -10.0, -5.0, 5.0, 10.0, 20.0)
# Sea-level air, as the model's environment (model/parameters.py)
AIR_DENSITY, AIR_VISCOSITY = 1.225, 1.8375e-5
# Rate derivatives: VLM solves at these angles of attack with +-RATE_STEP of each rate
RATE_ALPHAS_DEG = (-8.0, -4.0, 0.0, 4.0, 8.0, 12.0)
RATE_STEP = 0.02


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


@dataclass(frozen=True)
class DragBuildupGeometry:
    """What the drag build-up assumes of the parts outside the database (metres; interference
    factors Q; frontal drag coefficients after Hoerner). See `airframe_buildup`."""

    fuselage_width: float  # the pod's width at the wing (the wing's exposed area)
    tail_boom_length: float
    tail_boom_diameter: float
    motor_pod_length: float
    motor_pod_diameter: float
    motor_pod_interference: float
    pylon_chord: float
    pylon_height: float
    pylon_thickness_ratio: float
    pylon_interference: float
    canopy_frontal_area: float
    canopy_drag_coefficient: float
    skid_frontal_area: float
    skid_drag_coefficient: float
    wing_fuselage_interference: float
    tail_interference: float
    control_surface_gaps: bool
    roughness: float  # equivalent sand roughness of the skin [m]
    laminar_fraction: float  # of the rough skin
    smooth_laminar_fraction: float  # of the smooth surfaces NeuralFoil assumes
    leakage_fraction: float  # leakage and protuberances, fraction of the parasite total


@dataclass(frozen=True)
class DragCalibration:
    """A measured fact of the whole aircraft that the drag model is calibrated to: the zero-lift
    drag and the slope of C_D in alpha of a linear fit, at an airspeed, with its source."""

    zero_lift_drag: float
    drag_slope_per_rad: float
    airspeed: float
    source: str


def airframe_buildup(geo: AirframeGeometry, spec: DragBuildupGeometry) -> Buildup:
    """The component build-up of an airframe: the added parts (tail boom, motor pod, pylon,
    canopy, skid, control-surface gaps) and the finish and interference increments on the parts
    whose profile drag the database has (wing, tails, fuselage pod side)."""
    import aerosandbox.library.aerodynamics as asb_aero

    t_wing = _thickness_ratio(geo.wing_airfoil)
    t_tail = _thickness_ratio(geo.tail_airfoil)
    boom = BodyPart("tail boom", spec.tail_boom_length, spec.tail_boom_diameter)
    pod = BodyPart("motor pod", spec.motor_pod_length, spec.motor_pod_diameter, nacelle=True,
                   interference=spec.motor_pod_interference)  # fmt: skip
    pylon = LiftingPart(
        "pylon", spec.pylon_chord, spec.pylon_chord * spec.pylon_height,
        spec.pylon_thickness_ratio, interference=spec.pylon_interference,
    )  # fmt: skip
    wing = LiftingPart(
        "wing", geo.mean_chord, geo.wing_area - spec.fuselage_width * geo.wing_root_chord,
        t_wing, interference=spec.wing_fuselage_interference,
    )  # fmt: skip
    htail = LiftingPart("horizontal tail", geo.htail_chord, 2 * geo.htail_half_span *
                        geo.htail_chord, t_tail, interference=spec.tail_interference)  # fmt: skip
    vtail = LiftingPart("vertical tail", geo.vtail_chord, geo.vtail_height * geo.vtail_chord,
                        t_tail, interference=spec.tail_interference)  # fmt: skip
    fuselage = BodyPart("fuselage pod", geo.fuselage_length,
                        float(np.sqrt(spec.fuselage_width * geo.fuselage_height)))  # fmt: skip
    areas = []
    if spec.control_surface_gaps:
        a0, a1 = geo.aileron_span
        gaps = 2 * asb_aero.CDA_control_surface_gaps(
            geo.wing_aileron_chord, a1 - a0, t_wing, geo.aileron_hinge, n_side_gaps=2
        )  # both ailerons
        gaps += asb_aero.CDA_control_surface_gaps(
            geo.htail_chord, 2 * geo.htail_half_span, t_tail, geo.elevator_hinge, n_side_gaps=2
        )
        gaps += asb_aero.CDA_control_surface_gaps(
            geo.vtail_chord, geo.vtail_height, t_tail, geo.rudder_hinge, n_side_gaps=1
        )
        areas.append(DragArea("control-surface gaps", float(gaps)))
    return Buildup(
        added=(boom, pod, pylon),
        bluff=(BluffPart("canopy", spec.canopy_frontal_area, spec.canopy_drag_coefficient),
               BluffPart("skid", spec.skid_frontal_area, spec.skid_drag_coefficient)),
        drag_areas=tuple(areas),
        database_parts=(wing, htail, vtail, fuselage),
        finish=Finish(spec.roughness, spec.laminar_fraction, spec.smooth_laminar_fraction),
        leakage_fraction=spec.leakage_fraction,
    )  # fmt: skip


def _thickness_ratio(airfoil: str) -> float:
    """t/c of a NACA 4-digit name (naca2410 -> 0.10); other sections: their coordinates."""
    name = airfoil.lower()
    if name.startswith("naca") and len(name) == 8 and name[4:].isdigit():
        return int(name[6:]) / 100.0
    import aerosandbox as asb

    return float(asb.Airfoil(airfoil).max_thickness())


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
    """The clean-airframe model (product basis) plus the control terms and the rate terms.

    `drag` records where the drag comes from (which numbers are estimates and which are
    calibrations): the breakdown at zero lift and the calibration fact with its source."""

    clean: AeroModel
    control: dict[str, np.ndarray]  # each (N_CONTROL,), in control_basis.TERMS order
    reference: dict[str, Any] = field(default_factory=dict)  # area, chord, span, point
    deflection_limits_deg: tuple[float, float] = (-20.0, 20.0)
    fit_metrics: dict[str, dict[str, float]] = field(default_factory=dict)
    rates: dict[str, np.ndarray] | None = None  # each (N_RATE,), rate_basis.TERMS order
    rate_source: dict[str, Any] = field(default_factory=dict)
    drag: dict[str, Any] = field(default_factory=dict)

    def control_matrix(self) -> np.ndarray:
        return np.stack([np.asarray(self.control[k], dtype=float) for k in COEFFICIENTS])

    def rate_matrix(self) -> np.ndarray:
        """(6, N_RATE); zeros for a model without rate terms."""
        if self.rates is None:
            return np.zeros((6, rate_basis.N_RATE))
        return np.stack([np.asarray(self.rates[k], dtype=float) for k in COEFFICIENTS])

    def evaluate(
        self, alpha_deg, beta_deg, reynolds, aileron_deg=0.0, elevator_deg=0.0, rudder_deg=0.0,
        p_hat=0.0, q_hat=0.0, r_hat=0.0,
    ) -> dict[str, np.ndarray]:  # fmt: skip
        """Coefficients at angles and deflections in degrees and the nondimensional rates
        p b / 2V, q c / 2V, r b / 2V (FRD)."""
        inputs = (alpha_deg, beta_deg, reynolds, aileron_deg, elevator_deg, rudder_deg, p_hat,
                  q_hat, r_hat)  # fmt: skip
        a, b, re, da, de, dr, ph, qh, rh = np.broadcast_arrays(*[np.asarray(x, float)
                                                                for x in inputs])  # fmt: skip
        clean = self.clean.evaluate(a, b, re)
        psi = control_basis.design_matrix(np.radians(a), np.radians(b), np.radians(da),
                                          np.radians(de), np.radians(dr))  # fmt: skip
        inc = psi @ self.control_matrix().T
        rate = rate_basis.evaluate(self.rate_matrix(), np.sin(np.radians(a)), ph, qh, rh)
        return {k: clean[k] + inc[..., i] + rate[i] for i, k in enumerate(COEFFICIENTS)}

    def to_dict(self) -> dict[str, Any]:
        out = {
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
        if self.rates is not None:
            out["rates"] = {
                "terms": list(rate_basis.TERMS),
                "rates": "p b/2V, q c/2V, r b/2V with p, q, r the body rates in FRD",
                "coefficients": {k: [float(x) for x in self.rates[k]] for k in COEFFICIENTS},
                "source": _plain(self.rate_source),
            }
        if self.drag:
            out["drag"] = _plain(self.drag)
        return out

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
        control = _coefficient_rows(ctrl.get("coefficients") or {}, control_basis.N_CONTROL,
                                    f"{name}: control.coefficients")  # fmt: skip
        rates, rate_source = None, {}
        if d.get("rates") is not None:
            rd = d["rates"]
            if not isinstance(rd, dict) or rd.get("terms") != list(rate_basis.TERMS):
                raise AeroModelError(f"{name}: rates.terms must be {list(rate_basis.TERMS)}")
            rates = _coefficient_rows(rd.get("coefficients") or {}, rate_basis.N_RATE,
                                      f"{name}: rates.coefficients")  # fmt: skip
            rate_source = rd.get("source") or {}
        return cls(
            clean=AeroModel.from_dict(d.get("clean"), name + " (clean)"),
            control=control,
            reference=d.get("reference", {}),
            deflection_limits_deg=tuple(ctrl.get("deflection_limits_deg", (-20.0, 20.0))),
            fit_metrics=d.get("fit_metrics", {}),
            rates=rates,
            rate_source=rate_source,
            drag=d.get("drag") or {},
        )

    @classmethod
    def from_yaml(cls, path) -> FixedWingAeroModel:
        return cls.from_dict(yaml.safe_load(Path(path).read_text()), str(path))


def _coefficient_rows(coeffs: dict, n: int, what: str) -> dict[str, np.ndarray]:
    from morphdrone.aero.models import AeroModelError

    out = {}
    for k in COEFFICIENTS:
        v = np.asarray(coeffs.get(k, []), dtype=float)
        if v.shape != (n,) or not np.all(np.isfinite(v)):
            raise AeroModelError(f"{what}.{k} needs {n} finite numbers")
        out[k] = v
    return out


def _plain(x):
    """numpy scalars and tuples to plain YAML types."""
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, np.ndarray)):
        return [_plain(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return float(x)
    if isinstance(x, (np.integer, int)) and not isinstance(x, bool):
        return int(x)
    return x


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


def reynolds_of(airspeed: float, chord: float) -> float:
    return AIR_DENSITY * airspeed * chord / AIR_VISCOSITY


def add_buildup(df: pd.DataFrame, buildup: Buildup, s_ref: float, c_ref: float) -> pd.DataFrame:
    """The database with the build-up's C_D added to every row (at each row's Reynolds number;
    the build-up does not depend on the angles or deflections, so the control increments keep)."""
    out = df.copy()
    out["CD"] = out["CD"] + buildup.total(out["reynolds"].to_numpy() / c_ref, s_ref)
    return out


def _zero_lift_alpha(model, reynolds: float) -> float:
    """Zero-lift angle [deg] at beta 0 (Newton steps on C_L(alpha))."""
    a = 0.0
    for _ in range(20):
        cl = float(model.evaluate(a, 0.0, reynolds)["CL"])
        slope = (float(model.evaluate(a + 0.5, 0.0, reynolds)["CL"])
                 - float(model.evaluate(a - 0.5, 0.0, reynolds)["CL"]))  # fmt: skip
        step = cl / slope
        a -= step
        if abs(step) < 1e-9:
            break
    return a


def calibrate_drag(model: FixedWingAeroModel, calibration: DragCalibration, chord: float,
                   lift_coefficient: float) -> dict[str, float]:  # fmt: skip
    """Add dC_D = c0 + c1 sin(alpha) to the model's drag so that, at beta 0 and the
    calibration's airspeed, the model meets the measured line C_D = C_D0 + k (alpha - alpha_0)
    (alpha_0 our zero-lift angle) at zero lift and at the angle of `lift_coefficient` (the
    level-flight lift coefficient at that airspeed): the drag from zero lift up to cruise is the
    measured one, the lift slope our own. Returns c0, c1 and the two matched points."""
    re = reynolds_of(calibration.airspeed, chord)
    a_zl = _zero_lift_alpha(model, re)
    a_top = a_zl
    for _ in range(30):  # Newton on C_L(alpha) = lift_coefficient
        cl = float(np.ravel(model.evaluate(a_top, 0.0, re)["CL"])[0])
        slope = float(np.ravel(model.evaluate(a_top + 0.5, 0.0, re)["CL"])[0]) - float(
            np.ravel(model.evaluate(a_top - 0.5, 0.0, re)["CL"])[0]
        )
        step = (cl - lift_coefficient) / slope
        a_top -= step
        if abs(step) < 1e-9:
            break
    alphas = np.array([a_zl, a_top])
    est = np.ravel(np.asarray(model.evaluate(alphas, 0.0, re)["CD"], float))
    target = calibration.zero_lift_drag + calibration.drag_slope_per_rad * np.radians(alphas - a_zl)
    sines = np.sin(np.radians(alphas))
    c1 = float(((target[1] - est[1]) - (target[0] - est[0])) / (sines[1] - sines[0]))
    c0 = float(target[0] - est[0] - c1 * sines[0])
    A = np.array(model.clean.coefficients["CD"], dtype=float)
    A[basis.term_index(0, 0, 0)] += c0  # 1 * 1 * 1
    A[basis.term_index(2, 0, 0)] += c1  # sin(a) * 1 * 1
    model.clean.coefficients["CD"] = A
    return {"c0": c0, "c1": c1, "reynolds": re, "alpha_zero_lift_deg": a_zl,
            "lift_coefficient": lift_coefficient, "alpha_level_deg": a_top,
            "zero_lift_estimate": float(est[0]), "level_estimate": float(est[1])}  # fmt: skip


def level_lift_coefficient(mass: float, area: float, airspeed: float, g: float = 9.81) -> float:
    return 2.0 * mass * g / (AIR_DENSITY * airspeed**2 * area)


def build_model(design, grid: Grid = GRID, deflections_deg=DEFLECTIONS_DEG, progress: bool = True,
                database_out: str | Path | None = None,
                database: pd.DataFrame | None = None) -> FixedWingAeroModel:  # fmt: skip
    """Database and identification for a `FixedWingDesign` (reference point: its CG): the VLM +
    NeuralFoil database, plus the drag build-up of `design.drag_buildup` (estimates), fitted;
    then the drag calibration `design.drag_calibration` (when given) and the rate terms from
    the VLM with body rates. `database`: a VLM + NeuralFoil database of this airframe written
    before (`database_out`), instead of building it."""
    geo = design.airframe
    if database is None:
        df = build_database(geo, design._aero_reference_geo(), grid, deflections_deg, progress)
    else:
        df = database
        grid = Grid(*(tuple(float(x) for x in np.unique(df[k]))
                      for k in ("alpha", "beta", "reynolds")))  # fmt: skip
        values = np.unique(df[["aileron", "elevator", "rudder"]].to_numpy())
        deflections_deg = tuple(float(x) for x in values if x != 0.0)
    if database_out is not None:
        df.to_csv(database_out, index=False, float_format="%.10g")
    reference = {"area": geo.wing_area, "chord": geo.mean_chord, "span": geo.span,
                 "point": list(design.cg)}  # fmt: skip
    spec = getattr(design, "drag_buildup", None)
    buildup = None if spec is None else airframe_buildup(geo, spec)
    fitted = df if buildup is None else add_buildup(df, buildup, geo.wing_area, geo.mean_chord)
    model = fit(fitted, name=f"{design.name} airframe", reference=reference)
    model.clean.source = {
        "tool": "morphdrone.aero.fixed_wing (AeroSandbox VLM + NeuralFoil, drag build-up)",
        "design": design.name,
        "grid": {"alpha_deg": list(grid.alpha_deg), "beta_deg": list(grid.beta_deg),
                 "reynolds": list(grid.reynolds)},
        "deflections_deg": [float(d) for d in deflections_deg],
    }  # fmt: skip
    calibration = getattr(design, "drag_calibration", None)
    airspeed = 10.0 if calibration is None else calibration.airspeed
    re = reynolds_of(airspeed, geo.mean_chord)
    a_zl = _zero_lift_alpha(model, re)
    estimate = float(model.evaluate(a_zl, 0.0, re)["CD"])  # database + build-up, fitted
    cal = None
    if calibration is not None:
        cl_level = level_lift_coefficient(design.total_mass, geo.wing_area, calibration.airspeed)
        cal = calibrate_drag(model, calibration, geo.mean_chord, cl_level)
    model.drag = drag_breakdown(estimate, buildup, cal, calibration, geo, re, a_zl)
    t0 = time.perf_counter()
    derivs = rate_derivatives(airframe_body(geo, design._aero_reference_geo()), RATE_ALPHAS_DEG,
                              RATE_STEP)  # fmt: skip
    model.rates = fit_rates(derivs)
    model.rate_source = {
        "tool": "AeroSandbox VortexLatticeMethod with body rates p, q, r about the reference "
        "point, central differences",
        "alpha_deg": [float(a) for a in RATE_ALPHAS_DEG], "beta_deg": 0.0,
        "step": RATE_STEP,
    }  # fmt: skip
    if progress:
        print(f"fixed-wing rate derivatives: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    return model


def drag_breakdown(estimate: float, buildup: Buildup | None, cal: dict | None,
                   calibration: DragCalibration | None, geo: AirframeGeometry, reynolds: float,
                   alpha_zero_lift_deg: float) -> dict[str, Any]:  # fmt: skip
    """Where the zero-lift drag comes from, at the calibration airspeed: the database (VLM +
    NeuralFoil: estimate), each build-up component (estimate), the calibration term
    (calibration, with its source). `estimate`: the fitted database plus build-up there."""
    comps = {} if buildup is None else {
        k: float(np.asarray(v).reshape(-1)[0])
        for k, v in buildup.contributions(np.array([reynolds / geo.mean_chord]),
                                          geo.wing_area).items()
    }  # fmt: skip
    out: dict[str, Any] = {
        "at": {"reynolds": reynolds, "alpha_deg": alpha_zero_lift_deg, "beta_deg": 0.0,
               "lift": "zero lift"},
        "zero_lift": {"vlm_neuralfoil (estimate)": 0.0, "buildup (estimates)": comps},
    }  # fmt: skip
    db = estimate - sum(comps.values())
    out["zero_lift"]["vlm_neuralfoil (estimate)"] = db
    total = estimate
    if cal is not None:
        term = cal["c0"] + cal["c1"] * np.sin(np.radians(alpha_zero_lift_deg))
        out["zero_lift"]["calibration"] = float(term)
        total += term
        out["calibration"] = {
            "source": calibration.source,
            "zero_lift_drag": calibration.zero_lift_drag,
            "drag_slope_per_rad": calibration.drag_slope_per_rad,
            "airspeed": calibration.airspeed,
            "term": "dC_D = c0 + c1 sin(alpha), meeting the measured line at zero lift and at "
            "the level-flight lift coefficient",
            "c0": cal["c0"], "c1": cal["c1"],
            "lift_coefficient": cal["lift_coefficient"],
            "alpha_level_deg": cal["alpha_level_deg"],
        }  # fmt: skip
    out["zero_lift"]["total"] = float(total)
    return out
