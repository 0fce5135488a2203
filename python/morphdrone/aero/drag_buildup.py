"""Parasite-drag build-up of the parts an aerodynamic database leaves out.

A component build-up of the kind of Raymer (Aircraft Design: A Conceptual Approach, 6th ed.,
section 12.5) and Hoerner (Fluid-Dynamic Drag, 1965): each streamlined part contributes

    C_D = C_f(Re_l, finish) * FF * Q * S_wet / S_ref

with C_f the flat-plate skin friction at the part's Reynolds number (laminar 1.328 / sqrt(Re),
turbulent 0.455 / log10(Re)^2.58, weighted by the laminar fraction; the turbulent part at no more
than the roughness cut-off Reynolds number 38.21 (l/k)^1.053, Raymer eq. 12.28), FF its form factor
(lifting surface 1 + 0.6/(x/c)_m t/c + 100 (t/c)^4, body 1 + 60/f^3 + f/400, nacelle 1 + 0.35/f,
f the fineness ratio; low speed, no Mach factor), Q its interference factor and S_wet its wetted
area (lifting surface S_exposed (1.977 + 0.52 t/c), body of revolution pi d l (1 - 2/f)^(2/3)
(1 + 1/f^2) after Torenbeek, nacelle the cylinder pi d l). Bluff parts (canopy, skid) add
their frontal drag area C_D,pi A_pi (Hoerner's frontal drag coefficient), gaps and linkages a
drag area D/q.

Parts already in the database (the wing and tails, whose profile drag NeuralFoil gives for a
smooth surface with free transition) contribute two increments only:

* surface finish: [C_f(rough) - C_f(smooth)] FF S_wet / S_ref, the rough skin (laminar fraction
  `finish.laminar_fraction`, roughness k) against the smooth one the database assumes
  (`finish.smooth_laminar_fraction`);
* interference: (Q - 1) C_f(rough) FF S_wet / S_ref (wing-fuselage junction, tail junctions).

Leakage and protuberances (Raymer's "C_D,L&P") are a fraction of the flat-plate parasite total
of all parts. Every function here takes the flight condition as the Reynolds number per metre and
returns numpy arrays shaped like it, so one call gives the build-up over a whole database grid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def cf_laminar(re) -> np.ndarray:
    """Blasius mean skin friction of a flat plate."""
    return 1.328 / np.sqrt(np.maximum(np.asarray(re, float), 1e2))


def cf_turbulent(re) -> np.ndarray:
    """Turbulent mean skin friction, low speed (Raymer eq. 12.27 at M = 0)."""
    return 0.455 / np.log10(np.maximum(np.asarray(re, float), 1e3)) ** 2.58


def cutoff_reynolds(length: float, roughness: float) -> float:
    """Raymer eq. 12.28 (subsonic): above it the roughness, not the Reynolds number, sets C_f."""
    return 38.21 * (length / roughness) ** 1.053


def skin_friction(
    re, length: float, laminar_fraction: float, roughness: float | None
) -> np.ndarray:
    """Mean C_f of a surface of `length` at Reynolds number `re` (on that length): laminar over
    its first fraction, turbulent over the rest (at the cut-off Reynolds number when rough)."""
    re = np.asarray(re, float)
    re_turb = re if roughness is None else np.minimum(re, cutoff_reynolds(length, roughness))
    return laminar_fraction * cf_laminar(re) + (1.0 - laminar_fraction) * cf_turbulent(re_turb)


def form_factor_lifting(thickness_ratio: float, max_thickness_x: float) -> float:
    return 1.0 + 0.6 / max_thickness_x * thickness_ratio + 100.0 * thickness_ratio**4


def form_factor_body(fineness: float) -> float:
    return 1.0 + 60.0 / fineness**3 + fineness / 400.0


def form_factor_nacelle(fineness: float) -> float:
    return 1.0 + 0.35 / fineness


def wetted_area_lifting(exposed_area: float, thickness_ratio: float) -> float:
    return exposed_area * (1.977 + 0.52 * thickness_ratio)


def wetted_area_body(length: float, diameter: float) -> float:
    f = max(length / diameter, 2.0)  # the formula holds for slender bodies
    return np.pi * diameter * length * (1.0 - 2.0 / f) ** (2.0 / 3.0) * (1.0 + 1.0 / f**2)


@dataclass(frozen=True)
class LiftingPart:
    """A thin surface (wing, tail, pylon): exposed planform area, mean chord, section shape."""

    name: str
    chord: float
    exposed_area: float
    thickness_ratio: float
    max_thickness_x: float = 0.3
    interference: float = 1.0

    @property
    def length(self) -> float:
        return self.chord

    @property
    def form_factor(self) -> float:
        return form_factor_lifting(self.thickness_ratio, self.max_thickness_x)

    @property
    def wetted_area(self) -> float:
        return wetted_area_lifting(self.exposed_area, self.thickness_ratio)


@dataclass(frozen=True)
class BodyPart:
    """A streamlined body (fuselage pod, tail boom, motor nacelle): length and equivalent
    diameter (of the same cross-section area)."""

    name: str
    length: float
    diameter: float
    nacelle: bool = False
    interference: float = 1.0

    @property
    def fineness(self) -> float:
        return self.length / self.diameter

    @property
    def form_factor(self) -> float:
        f = self.fineness
        return form_factor_nacelle(f) if self.nacelle else form_factor_body(f)

    @property
    def wetted_area(self) -> float:
        if self.nacelle:  # short and open at the back: the cylinder
            return float(np.pi * self.diameter * self.length)
        return wetted_area_body(self.length, self.diameter)


@dataclass(frozen=True)
class BluffPart:
    """A bluff or blended protuberance by its frontal area and Hoerner's frontal C_D."""

    name: str
    frontal_area: float
    drag_coefficient: float

    @property
    def drag_area(self) -> float:
        return self.frontal_area * self.drag_coefficient


@dataclass(frozen=True)
class DragArea:
    """A drag area D/q [m^2] (control-surface gaps, linkages)."""

    name: str
    area: float


@dataclass(frozen=True)
class Finish:
    """Surface finish: equivalent sand roughness k [m] and the laminar fractions of the rough
    surface and of the smooth one the database assumes."""

    roughness: float
    laminar_fraction: float = 0.0
    smooth_laminar_fraction: float = 0.5


StreamlinedPart = LiftingPart | BodyPart


def flat_plate_drag(part: StreamlinedPart, re_per_metre, s_ref: float, finish: Finish,
                    smooth: bool = False) -> np.ndarray:  # fmt: skip
    """C_f FF S_wet / S_ref of one part (without Q), rough or smooth skin."""
    re = np.asarray(re_per_metre, float) * part.length
    if smooth:
        cf = skin_friction(re, part.length, finish.smooth_laminar_fraction, None)
    else:
        cf = skin_friction(re, part.length, finish.laminar_fraction, finish.roughness)
    return cf * part.form_factor * part.wetted_area / s_ref


@dataclass(frozen=True)
class Buildup:
    """The parts outside the database and the increments on the parts inside it."""

    added: tuple[StreamlinedPart, ...]  # streamlined parts outside the database
    bluff: tuple[BluffPart, ...]
    drag_areas: tuple[DragArea, ...]
    database_parts: tuple[StreamlinedPart, ...]  # in the database: finish and interference only
    finish: Finish
    leakage_fraction: float = 0.0

    def contributions(self, re_per_metre, s_ref: float) -> dict[str, np.ndarray]:
        """C_D of each contribution (name -> array like re_per_metre), in a stable order: the
        added parts, the bluff parts, the drag areas, then "surface finish", "interference",
        "leakage and protuberances"."""
        re = np.asarray(re_per_metre, float)
        out: dict[str, np.ndarray] = {}
        parasite = np.zeros_like(re)
        for p in self.added:
            cd = flat_plate_drag(p, re, s_ref, self.finish)
            out[p.name] = p.interference * cd
            parasite = parasite + out[p.name]
        for p in self.bluff:
            out[p.name] = np.full_like(re, p.drag_area / s_ref)
            parasite = parasite + out[p.name]
        for p in self.drag_areas:
            out[p.name] = np.full_like(re, p.area / s_ref)
            parasite = parasite + out[p.name]
        finish = np.zeros_like(re)
        interference = np.zeros_like(re)
        for p in self.database_parts:
            rough = flat_plate_drag(p, re, s_ref, self.finish)
            finish = finish + rough - flat_plate_drag(p, re, s_ref, self.finish, smooth=True)
            interference = interference + (p.interference - 1.0) * rough
            parasite = parasite + p.interference * rough
        out["surface finish"] = finish
        out["interference"] = interference
        out["leakage and protuberances"] = self.leakage_fraction * parasite
        return out

    def total(self, re_per_metre, s_ref: float) -> np.ndarray:
        return sum(self.contributions(re_per_metre, s_ref).values())
