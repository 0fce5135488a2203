"""The project's own aerodynamic databases, computed with AeroSandbox (docs/aerodynamics.md).

Per body: the vortex lattice method (VLM) for the inviscid forces and moments, plus NeuralFoil
section drag at each surface's local Reynolds number.

* The VLM of AeroSandbox is linear in the freestream (fixed geometry, trailing legs along the
  geometry x axis): circulations are linear in the freestream direction d, and the
  Kutta-Joukowski forces (freestream + induced velocity) x circulation are exact quadratic forms
  d^T Q d. Eight solves per geometry fix the symmetric Q of every force and moment component,
  which then gives every (alpha, beta) of the grid exactly. Reynolds enters only the section drag.
* Section drag, by the independence principle: each surface's sections see the freestream
  component normal to its span, at the section angle (reduced to an effective angle by the
  Helmbold lift-slope ratio of the surface: the induced angle does not load the section) and the
  Reynolds number of that component and the section chord. The spanwise component adds flat-plate
  friction on both faces.
* Sideslip beyond about +-60 deg: no analysis holds there. The database still covers
  the paper's wing grid (+-130 deg) with the same linear model, which is what thin-wing theory
  says to first order (lift ~ cos^2 beta, zero at 90 deg). For |beta| > 90 deg the trailing
  edge leads: the inviscid wind-axis coefficients are those of the mirror point 180 - beta
  (the paper's flow5 tables have the same symmetry about 90 deg) and NeuralFoil is evaluated
  on the reversed section. Those points are an extrapolation: they keep the fitted functions smooth
  and bounded out to the optimiser's constraint (|beta| <= 120 deg for wings); they are not
  validated. The fuselage grid stops at +-30 deg.

Frames: AeroSandbox geometry axes are x back, y right, z up; ours are FRD (a rotation by pi
about y) and the conversion is done here, once, with morphdrone.aero.conventions.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from morphdrone.aero import rate_basis
from morphdrone.aero.conventions import COEFFICIENTS, wind_axes
from morphdrone.aero.database import COLUMNS, write_database
from morphdrone.aero.geometry import FUSELAGE_COM_AFT, WING_SECTION_CENTROID
from morphdrone.aero.geometry import FUSELAGE_LENGTH as FUSELAGE_LENGTH
from morphdrone.aero.geometry import FUSELAGE_WIDTH as FUSELAGE_WIDTH

WING_ASPECT_RATIOS = tuple(np.round(np.arange(1.0, 5.0001, 0.5), 1))
GEO_TO_FRD = np.diag([-1.0, 1.0, -1.0])  # AeroSandbox geometry axes -> FRD (rotation pi about y)


@dataclass(frozen=True)
class Grid:
    alpha_deg: tuple[float, ...]
    beta_deg: tuple[float, ...]
    reynolds: tuple[float, ...]

    @classmethod
    def steps(cls, alpha, beta, reynolds) -> Grid:
        def rng(lo, hi, step):
            return tuple(float(x) for x in np.round(np.arange(lo, hi + step / 2, step), 6))

        return cls(rng(*alpha), rng(*beta), rng(*reynolds))

    @property
    def size(self) -> int:
        return len(self.alpha_deg) * len(self.beta_deg) * len(self.reynolds)


# The paper's grids (paper III.C)
WING_GRID = Grid.steps((-10, 10, 2), (-130, 130, 2), (0.8e5, 6.0e5, 0.4e5))
FUSELAGE_GRID = Grid.steps((-10, 10, 2), (-30, 30, 2), (2e5, 15e5, 1e5))


@dataclass(frozen=True)
class Surface:
    """A rectangular lifting surface in AeroSandbox geometry axes (x back, y right, z up)."""

    name: str
    airfoil: str
    chord: float
    span: float  # length of one side (or of the single panel when not mirrored)
    root_le: tuple[float, float, float]
    vertical: bool = False  # span along +z instead of +y
    mirrored: bool = False  # a copy mirrored in y (horizontal) or in z (vertical)
    incidence_deg: float = 0.0  # leading edge up
    viscous: bool = True  # add its section drag
    spanwise_panels: int = 8
    chordwise_panels: int = 6

    @property
    def area(self) -> float:
        return self.chord * self.span * (2 if self.mirrored else 1)

    @property
    def aspect_ratio(self) -> float:
        # Effective aspect ratio for the Helmbold lift-slope ratio of its sections.
        full_span = self.span * (2 if self.mirrored else 1)
        return full_span / self.chord


@dataclass(frozen=True)
class BodyGeometry:
    body: str  # "wing" | "fuselage"
    surfaces: tuple[Surface, ...]
    s_ref: float
    c_ref: float
    b_ref: float
    xyz_ref: tuple[float, float, float]  # aerodynamic reference point, geometry axes
    aspect_ratio: float | None = None
    notes: dict = field(default_factory=dict)


def wing_geometry(aspect_ratio: float, chord: float = 0.2) -> BodyGeometry:
    """One rectangular NACA0009 wing, span = AR * chord, reference point its centroid at
    mid-span: 0.172 c behind the QUARTER chord (0.422 c behind the leading edge), where the drone
    model applies the wing's wrench (morphdrone.design.mass.wing_centroid)."""
    span = aspect_ratio * chord
    # The lift slope of low-AR wings needs spanwise resolution: 6 cosine-spaced panels put
    # AR 1 12% high, 20 or more converge to within 1% (checked up to 30).
    n_span = 24
    s = Surface(
        "wing", "naca0009", chord, span, (0.0, 0.0, 0.0), spanwise_panels=n_span, chordwise_panels=8
    )
    return BodyGeometry(
        "wing",
        (s,),
        chord * span,
        chord,
        span,
        ((0.25 + WING_SECTION_CENTROID) * chord, span / 2, 0.0),
        aspect_ratio=float(aspect_ratio),
    )


# Fuselage (the paper's VI.A): a flat box 0.75 m long, 0.10 m wide, NACA0014 profile, with a
# horizontal and a vertical NACA0009 tail. The paper gives no tail dimensions; these are chosen
# as a sensible small-drone tail and checked against the published fuselage fit (lift slope,
# C_L and C_m at zero incidence, C_Y_beta and C_n_beta: docs/aerodynamics.md).
FUSELAGE_COM = FUSELAGE_COM_AFT  # x aft of the nose (AeroSandbox's geometry axes)
HTAIL = dict(chord=0.10, half_span=0.12, le_x=0.62, incidence_deg=-3.0)
VTAIL = dict(chord=0.13, height=0.14, le_x=0.62)


def fuselage_geometry() -> BodyGeometry:
    L, W = FUSELAGE_LENGTH, FUSELAGE_WIDTH
    z_top = 0.5 * 0.14 * L  # the vertical tail stands on the top face of the NACA0014 box
    body = Surface(
        "body",
        "naca0014",
        L,
        W / 2,
        (0.0, 0.0, 0.0),
        mirrored=True,
        spanwise_panels=3,
        chordwise_panels=12,
    )
    ht = Surface(
        "htail",
        "naca0009",
        HTAIL["chord"],
        HTAIL["half_span"],
        (HTAIL["le_x"], W / 2, 0.0),
        mirrored=True,
        incidence_deg=HTAIL["incidence_deg"],
        spanwise_panels=6,
        chordwise_panels=6,
    )
    vt = Surface(
        "vtail",
        "naca0009",
        VTAIL["chord"],
        VTAIL["height"],
        (VTAIL["le_x"], 0.0, z_top),
        vertical=True,
        spanwise_panels=6,
        chordwise_panels=6,
    )
    # The box is as tall as it is wide (NACA0014 of 0.75 m: 0.105 m thick): its flanks are a
    # vertical low-AR surface too, of the profile's mean height (area 0.685 t c), centred on z=0.
    # No friction on it: the body section's NeuralFoil drag already counts the box's skin.
    h = 0.685 * 0.14 * L
    flank = Surface(
        "flank",
        "naca0014",
        L,
        h / 2,
        (0.0, 0.0, 0.0),
        vertical=True,
        mirrored=True,
        spanwise_panels=4,
        chordwise_panels=12,
        viscous=False,
    )
    return BodyGeometry(
        "fuselage",
        (body, ht, vt, flank),
        L * W,
        L,
        W,
        (FUSELAGE_COM, 0.0, 0.0),
        notes={"htail": HTAIL, "vtail": VTAIL, "flank_height": h},
    )


def _vlm_surfaces(geo: BodyGeometry) -> list[Surface]:
    """The surfaces the VLM sees; a surface with `inviscid = False` only adds its section drag
    (a fixed-wing fuselage side, whose wake sheet would run through the tail)."""
    return [s for s in geo.surfaces if getattr(s, "inviscid", True)]


def _asb_airplane(geo: BodyGeometry):
    import aerosandbox as asb

    wings = []
    for s in _vlm_surfaces(geo):
        x0, y0, z0 = s.root_le
        root = (x0, y0, z0 - s.span) if (s.vertical and s.mirrored) else (x0, y0, z0)
        tip = (x0, y0, z0 + s.span) if s.vertical else (x0, y0 + s.span, z0)
        af = asb.Airfoil(s.airfoil)
        flap = getattr(s, "flap", None)  # (hinge x/c, deflection deg TE toward -normal)
        if flap is not None and flap[1] != 0.0:
            # The VLM meshes the camber line, so a deflected flap is a change of camber.
            af = af.add_control_surface(deflection=flap[1], hinge_point_x=flap[0])
        xsecs = [
            asb.WingXSec(xyz_le=list(root), chord=s.chord, twist=s.incidence_deg, airfoil=af),
            asb.WingXSec(xyz_le=list(tip), chord=s.chord, twist=s.incidence_deg, airfoil=af),
        ]
        # AeroSandbox mirrors in y only; a vertical "mirrored" surface spans -span..+span in z.
        wings.append(asb.Wing(name=s.name, xsecs=xsecs, symmetric=s.mirrored and not s.vertical))
    return asb.Airplane(wings=wings, s_ref=geo.s_ref, c_ref=geo.c_ref, b_ref=geo.b_ref)


# Directions (alpha, beta) in degrees for the quadratic-form solves: generic, well spread.
_PROBES = ((0, 0), (30, 0), (-30, 0), (0, 30), (0, -30), (20, 25), (-25, 20), (15, -40))


def vlm_quadratic_forms(geo: BodyGeometry) -> np.ndarray:
    """Q (6, 3, 3): force and moment (geometry axes, about xyz_ref, at rho = 1, |V| = 1) of the
    VLM as quadratic forms d^T Q d of the freestream direction d (geometry axes, where the air
    goes)."""
    import aerosandbox as asb

    plane = _asb_airplane(geo)
    rows, rhs = [], []
    for a, b in _PROBES:
        op = asb.OperatingPoint(
            atmosphere=asb.Atmosphere(altitude=0), velocity=1.0, alpha=a, beta=b
        )
        # run the VLM at unit density: forces scale with density, the quadratic forms absorb it
        vlm = asb.VortexLatticeMethod(
            plane, op, xyz_ref=list(geo.xyz_ref), spanwise_resolution=1, chordwise_resolution=1
        )
        vlm = _configure(vlm, geo)
        r = vlm.run()
        rho = float(op.atmosphere.density())
        d = np.asarray(vlm.steady_freestream_direction, dtype=float)
        rows.append(
            [d[0] ** 2, d[1] ** 2, d[2] ** 2, 2 * d[0] * d[1], 2 * d[0] * d[2], 2 * d[1] * d[2]]
        )
        rhs.append(np.concatenate([np.asarray(r["F_g"], float), np.asarray(r["M_g"], float)]) / rho)
    sol, *_ = np.linalg.lstsq(np.asarray(rows), np.asarray(rhs), rcond=None)  # (6 entries, 6 comps)
    Q = np.zeros((6, 3, 3))
    for k in range(6):
        q = sol[:, k]
        Q[k] = [[q[0], q[3], q[4]], [q[3], q[1], q[5]], [q[4], q[5], q[2]]]
    return Q


def _configure(vlm, geo: BodyGeometry):
    """Per-surface panel counts: AeroSandbox takes one resolution per run, so we subdivide the
    surfaces ourselves and run it with resolution 1 on the pre-meshed wings."""
    import aerosandbox as asb

    wings = []
    for s, w in zip(_vlm_surfaces(geo), vlm.airplane.wings, strict=True):
        w2 = w.subdivide_sections(ratio=s.spanwise_panels, spacing_function=asb.numpy.cosspace)
        wings.append(w2)
    vlm.airplane = asb.Airplane(wings=wings, s_ref=geo.s_ref, c_ref=geo.c_ref, b_ref=geo.b_ref)
    vlm.spanwise_resolution = 1
    vlm.chordwise_resolution = max(s.chordwise_panels for s in geo.surfaces)
    return vlm


def _directions(alpha_deg: np.ndarray, beta_deg: np.ndarray) -> np.ndarray:
    """Freestream direction (where the air goes) in geometry axes for OUR alpha, beta: the
    frame moves along x_w(alpha, beta) in FRD, the air the opposite way; FRD -> geometry."""
    a, b = np.radians(alpha_deg), np.radians(beta_deg)
    v_frd = np.stack([np.cos(a) * np.cos(b), np.sin(b), np.sin(a) * np.cos(b)], axis=-1)
    return -(v_frd @ GEO_TO_FRD)  # GEO_TO_FRD is its own inverse


def _flat_plate_cf(re: np.ndarray) -> np.ndarray:
    re = np.maximum(re, 1e3)
    laminar = 1.328 / np.sqrt(re)
    mixed = 0.074 / re**0.2 - 1742.0 / re  # transition at 5e5 (Prandtl-Schlichting)
    return np.where(re < 5e5, laminar, np.maximum(mixed, laminar))


_NF_CACHE: dict[str, dict] = {}


def _section_cd(
    airfoil: str, alpha_deg: np.ndarray, reynolds: np.ndarray, flap: tuple | None = None
) -> np.ndarray:
    """NeuralFoil section drag; `flap` = (hinge x/c, deflection deg, trailing edge down) deflects
    a trailing-edge flap of the section first."""
    import aerosandbox as asb
    import neuralfoil as nf

    key = airfoil if flap is None or flap[1] == 0.0 else f"{airfoil}|{flap[0]}|{flap[1]}"
    if key not in _NF_CACHE:
        if key == airfoil:
            _NF_CACHE[key] = asb.KulfanAirfoil(airfoil).kulfan_parameters
        else:
            deflected = asb.Airfoil(airfoil).add_control_surface(
                deflection=flap[1], hinge_point_x=flap[0]
            )
            _NF_CACHE[key] = deflected.to_kulfan_airfoil().kulfan_parameters
    out = nf.get_aero_from_kulfan_parameters(
        _NF_CACHE[key], alpha=alpha_deg, Re=np.maximum(reynolds, 1e4), model_size="large"
    )
    return np.asarray(out["CD"], dtype=float)


def viscous_forces(geo: BodyGeometry, d: np.ndarray, reynolds: np.ndarray) -> np.ndarray:
    """Section drag of every surface as force coefficients (N, 3) in geometry axes, normalised
    by q S_ref (independence principle, see the module docstring)."""
    total = np.zeros_like(d)
    for s in geo.surfaces:
        if not s.viscous:
            continue
        span_dir = np.array([0.0, 0.0, 1.0]) if s.vertical else np.array([0.0, 1.0, 0.0])
        normal = np.array([0.0, 1.0, 0.0]) if s.vertical else np.array([0.0, 0.0, 1.0])
        d_c, d_n, d_s = d[:, 0], d @ normal, d @ span_dir
        speed_n = np.hypot(d_c, d_n)
        alpha_sec = np.degrees(np.arctan2(d_n, d_c)) + s.incidence_deg
        # Reversed flow (trailing edge first): the same symmetric section seen from behind.
        alpha_sec = np.where(
            np.abs(alpha_sec) > 90, np.sign(alpha_sec) * 180 - alpha_sec, alpha_sec
        )
        ar = s.aspect_ratio
        alpha_eff = alpha_sec * ar / (2 + np.sqrt(ar**2 + 4))  # Helmbold: a_3D / 2 pi
        re_sec = reynolds * speed_n * s.chord / geo.c_ref
        flap = getattr(s, "flap", None)
        if flap is not None and s.vertical:
            # A vertical surface's section "up" is -y (geometry), the angle here is about +y.
            flap = (flap[0], -flap[1])
        cd = _section_cd(s.airfoil, alpha_eff, re_sec, flap)
        area = s.area / geo.s_ref
        in_plane = (np.outer(d_c, [1.0, 0.0, 0.0]) + np.outer(d_n, normal)) / np.maximum(
            speed_n, 1e-12
        )[:, None]
        total += (area * cd * speed_n**2)[:, None] * in_plane
        re_span = reynolds * np.abs(d_s) * s.span / geo.c_ref
        total += (area * 2.0 * _flat_plate_cf(re_span) * d_s * np.abs(d_s))[:, None] * span_dir
    return total


def coefficients(geo: BodyGeometry, Q: np.ndarray, alpha_deg, beta_deg, reynolds) -> pd.DataFrame:
    """Database rows (our convention) at the given points, from the VLM quadratic forms and the
    section drag."""
    a = np.asarray(alpha_deg, float)
    b = np.asarray(beta_deg, float)
    re = np.asarray(reynolds, float)
    d = _directions(a, b)
    qs = 0.5 * geo.s_ref  # rho = 1, |V| = 1
    # Trailing edge first (|beta| > 90): the VLM keeps its Kutta condition and wake at the
    # geometric trailing edge and its body-axis forces are those at 180 - beta, but projected on
    # the reversed wind axes its induced drag would turn into thrust. We take the inviscid
    # wind-axis coefficients of the mirror point 180 - beta instead (drag stays drag).
    b_mirror = np.where(np.abs(b) > 90.0, np.sign(b) * 180.0 - b, b)
    d_inv = _directions(a, b_mirror)
    f_inv = (np.einsum("kij,ni,nj->nk", Q[:3], d_inv, d_inv) / qs) @ GEO_TO_FRD
    f_visc = viscous_forces(geo, d, re) @ GEO_TO_FRD  # rows: FRD (GEO_TO_FRD is diagonal)
    m = (np.einsum("kij,ni,nj->nk", Q[3:], d, d) / qs) @ GEO_TO_FRD
    f_w = np.einsum("nij,ni->nj", wind_axes(np.radians(a), np.radians(b_mirror)), f_inv)
    f_w += np.einsum("nij,ni->nj", wind_axes(np.radians(a), np.radians(b)), f_visc)
    out = pd.DataFrame({"alpha": a, "beta": b + 0.0, "reynolds": re})
    out["CD"], out["CY"], out["CL"] = -f_w[:, 0], f_w[:, 1], -f_w[:, 2]
    out["Cl"] = m[:, 0] / geo.b_ref
    out["Cm"] = m[:, 1] / geo.c_ref
    out["Cn"] = m[:, 2] / geo.b_ref
    return out[list(COLUMNS)]


def build_body(geo: BodyGeometry, grid: Grid) -> pd.DataFrame:
    Q = vlm_quadratic_forms(geo)
    A, B, R = np.meshgrid(grid.alpha_deg, grid.beta_deg, grid.reynolds, indexing="ij")
    return coefficients(geo, Q, A.ravel(), B.ravel(), R.ravel())


def body_list(bodies: str = "all", aspect_ratios=WING_ASPECT_RATIOS) -> list[BodyGeometry]:
    out = []
    if bodies in ("all", "fuselage"):
        out.append(fuselage_geometry())
    if bodies in ("all", "wing"):
        out += [wing_geometry(float(ar)) for ar in aspect_ratios]
    return out


def database_name(geo: BodyGeometry) -> str:
    return "fuselage.csv" if geo.body == "fuselage" else f"wing_ar{geo.aspect_ratio:.1f}.csv"


def build_all(
    out_dir,
    bodies: str = "all",
    aspect_ratios=WING_ASPECT_RATIOS,
    wing_grid: Grid = WING_GRID,
    fuselage_grid: Grid = FUSELAGE_GRID,
    progress: bool = True,
) -> dict[str, Path]:
    """Write one database CSV per body into out_dir; returns {name: path}."""
    from tqdm import tqdm

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    geos = body_list(bodies, aspect_ratios)
    paths = {}
    t0 = time.perf_counter()
    with tqdm(geos, desc="aero build", unit="body", file=sys.stderr, disable=not progress) as bar:
        for geo in bar:
            name = database_name(geo)
            bar.set_postfix_str(name)
            grid = fuselage_grid if geo.body == "fuselage" else wing_grid
            df = build_body(geo, grid)
            paths[name] = out_dir / name
            write_database(df, paths[name])
    if progress:
        print(
            f"aero build: {len(geos)} bodies in {time.perf_counter() - t0:.1f} s", file=sys.stderr
        )
    return paths


# Rate damping (docs/aerodynamics.md): VLM solves with body rates about the body's reference
# point at these angles of attack (inside both grids' +-10 deg), +-RATE_STEP of each rate.
RATE_ALPHAS_DEG = (-8.0, -4.0, 0.0, 4.0, 8.0)
RATE_STEP = 0.02


def _shifted(body: BodyGeometry) -> BodyGeometry:
    """The body with its reference point moved to the origin: AeroSandbox's VLM turns the
    airplane about the geometry origin, so the rates are about the reference point only there."""
    import dataclasses

    x0 = np.asarray(body.xyz_ref, float)
    surfaces = tuple(
        dataclasses.replace(s, root_le=tuple(float(v) for v in np.asarray(s.root_le) - x0))
        for s in body.surfaces
    )
    return dataclasses.replace(body, surfaces=surfaces, xyz_ref=(0.0, 0.0, 0.0))


def rate_derivatives(body: BodyGeometry, alphas_deg, step: float = RATE_STEP) -> pd.DataFrame:
    """Derivatives of the six coefficients (our convention) in p b/2V, q c/2V, r b/2V at beta 0,
    from AeroSandbox's VLM with body rates (central differences of +-step; the VLM's forces are
    quadratic in the rates, so the differences are exact). One row per (alpha, rate)."""
    import aerosandbox as asb

    geo = _shifted(body)
    plane = _asb_airplane(geo)
    qs = 0.5 * geo.s_ref  # rho = 1, V = 1
    lengths = {"p": geo.b_ref, "q": geo.c_ref, "r": geo.b_ref}

    def coeffs(alpha, p=0.0, q=0.0, r=0.0):
        op = asb.OperatingPoint(atmosphere=asb.Atmosphere(altitude=0), velocity=1.0, alpha=alpha,
                                beta=0.0, p=p, q=q, r=r)  # fmt: skip
        vlm = asb.VortexLatticeMethod(plane, op, xyz_ref=[0.0, 0.0, 0.0], spanwise_resolution=1,
                                      chordwise_resolution=1)  # fmt: skip
        res = _configure(vlm, geo).run()
        rho = float(op.atmosphere.density())
        f = (np.asarray(res["F_g"], float) / rho / qs) @ GEO_TO_FRD
        m = (np.asarray(res["M_g"], float) / rho / qs) @ GEO_TO_FRD
        fw = wind_axes(np.radians(alpha), 0.0).T @ f
        return np.array([-fw[0], -fw[2], fw[1], m[0] / geo.b_ref, m[1] / geo.c_ref,
                         m[2] / geo.b_ref])  # CD, CL, CY, Cl, Cm, Cn  # fmt: skip

    rows = []
    for a in alphas_deg:
        for name, length in lengths.items():
            rate = 2.0 * step / length  # rad/s at V = 1 for a nondimensional rate `step`
            plus, minus = coeffs(a, **{name: rate}), coeffs(a, **{name: -rate})
            d = (plus - minus) / (2 * step)
            rows.append({"alpha": a, "rate": name, **dict(zip(COEFFICIENTS, d, strict=True))})
    return pd.DataFrame(rows)


def fit_rates(derivs: pd.DataFrame) -> dict[str, np.ndarray]:
    """Rate terms (rate_basis.TERMS) by least squares on the derivatives over alpha, with the
    mirror parity: C_D, C_L, C_m in q^ only, C_Y, C_l, C_n in p^ and r^ only."""
    out = {}
    for k in COEFFICIENTS:
        c = np.zeros(rate_basis.N_RATE)
        names = ("q",) if k in ("CD", "CL", "Cm") else ("p", "r")
        for name in names:
            rows = derivs[derivs["rate"] == name]
            i = "pqr".index(name)
            X = np.stack([np.ones(len(rows)), np.sin(np.radians(rows["alpha"]))], axis=1)
            sol, *_ = np.linalg.lstsq(X, rows[k].to_numpy(), rcond=None)
            c[i], c[i + 3] = sol
        out[k] = c
    return out


def rate_terms(geo: BodyGeometry, alphas_deg=RATE_ALPHAS_DEG, step: float = RATE_STEP):
    """(rates, source): the body's rate terms (`morphdrone.aero.rate_basis`, one row of N_RATE
    per coefficient) identified from AeroSandbox's VLM with body rates p, q, r about its
    reference point (the same surfaces and panels as its database), and where they come from.
    The identification is also the fixed-wing airframe's (`morphdrone.aero.fixed_wing`):
    central differences at beta 0, least squares over alpha with the mirror parity."""
    derivs = rate_derivatives(geo, alphas_deg, step)
    rates = fit_rates(derivs)
    at0 = derivs[derivs["alpha"] == 0.0].set_index("rate") if 0.0 in alphas_deg else None
    source = {
        "tool": "AeroSandbox VortexLatticeMethod with body rates p, q, r about the reference "
        "point, central differences (morphdrone aero rates)",
        "alpha_deg": [float(a) for a in alphas_deg],
        "beta_deg": 0.0,
        "step": float(step),
        "reference": {"chord": geo.c_ref, "span": geo.b_ref, "point": "the model's reference"},
    }
    if at0 is not None:
        source["vlm_at_alpha_0"] = {
            "Cl_p": float(at0.loc["p", "Cl"]), "Cm_q": float(at0.loc["q", "Cm"]),
            "Cn_r": float(at0.loc["r", "Cn"]), "CL_q": float(at0.loc["q", "CL"]),
            "CY_r": float(at0.loc["r", "CY"]), "Cn_p": float(at0.loc["p", "Cn"]),
            "Cl_r": float(at0.loc["r", "Cl"]),
        }  # fmt: skip
    return rates, source


def geometry_of_model(body: str, aspect_ratio: float | None) -> BodyGeometry:
    """The database geometry of a shipped body kind: "fuselage", or "wing" with an aspect ratio."""
    if body == "fuselage":
        return fuselage_geometry()
    if body == "wing":
        if aspect_ratio is None:
            raise ValueError("a wing model needs its aspect ratio to rebuild its geometry")
        return wing_geometry(float(aspect_ratio))
    raise ValueError(f"body {body!r}: rate terms are identified for the project's own geometries "
                     "only ('fuselage', 'wing' with an aspect ratio)")  # fmt: skip


def add_rate_terms(model, geo: BodyGeometry | None = None):
    """The model (an `AeroModel`) with its rate block identified from its geometry."""
    geo = geo or geometry_of_model(model.body, model.aspect_ratio)
    model.rates, model.rate_source = rate_terms(geo)
    return model
