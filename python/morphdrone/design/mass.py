"""Mass properties of the drone's bodies (docs/methodology.md, section 2).

Frames: the base frame B (nose, x forward, y left, z up) and the wing link frames of
`morphdrone.design.design` (origin at the wing root point, which is the quarter chord of the root
section; x along the chord towards the leading edge, the wing along -y). Every inertia here is a
`morphdrone.model.description.Inertia`: mass, COM in the frame, rotational inertia about the COM.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from morphdrone.aero import geometry
from morphdrone.design.catalogs import PropulsionUnitSpec, ServomotorSpec
from morphdrone.model.description import Inertia, Placement

# Fuselage: 0.20 kg structure + 0.35 kg payload, COM 0.344 m behind the nose. The
# principal inertia is the one of the published URDFs (rounded: 2.90e-4, 7.41e-3,
# 7.45e-3); its principal axes are the base axes.
FUSELAGE_MASS = 0.55
FUSELAGE_COM = (-geometry.FUSELAGE_COM_AFT, 0.0, 0.0)
FUSELAGE_INERTIA = (0.00029015955, 0.0074080147, 0.0074511885)
FUSELAGE_LENGTH = geometry.FUSELAGE_LENGTH
FUSELAGE_WIDTH = geometry.FUSELAGE_WIDTH

# The published URDFs give every propulsion unit the same inertia whatever its mass: a disc-like
# body at the nose, 7.5e-5 kg m^2 about the thrust axis and 3.7625e-5 about the two others.
PROPULSION_AXIAL_INERTIA = 7.5e-5
PROPULSION_TRANSVERSE_INERTIA = 3.7625e-5


@dataclass(frozen=True)
class WingSection:
    """Solid EPS extrusion of a NACA0009 section; lengths per unit chord.

    mass = density * area * c^2 * b; the section's centroid is `centroid` behind the quarter chord
    (the root point); about the wing COM, with s the spanwise, x the chordwise and z the thickness
    axis: I_x = m (b^2/12 + z2 c^2), I_y = m c^2 (x2 + z2), I_z = m (b^2/12 + x2 c^2).
    The defaults reproduce the published URDFs' wings (docs/design.md explains their derivation:
    the published figures are about 0.4-1 % off an exact integration of the NACA formula, see
    `naca4_section`).
    """

    density: float = 30.34  # kg/m^3, EPS (the published designs' value)
    area: float = 0.06103569495243243  # density * area = 1.8518229848568 kg/m^3 (published)
    centroid: float = geometry.WING_SECTION_CENTROID  # behind the quarter chord (published)
    x2: float = 0.054914394  # chordwise radius of gyration^2 about the centroid
    z2: float = 4.5866162e-4  # thickness-wise radius of gyration^2


@dataclass(frozen=True)
class SectionProperties:
    area: float  # per unit chord^2
    centroid_from_leading_edge: float  # per unit chord
    x2: float  # int (x - xc)^2 dA / area, per chord^2
    z2: float  # int z^2 dA / area, per chord^2


def naca4_section(thickness: float = 0.09, closed_trailing_edge: bool = False) -> SectionProperties:
    """Area, centroid and second moments of a symmetric NACA 4-digit section of unit chord,
    integrated exactly (Gauss-Legendre in sqrt(x), which makes the integrand polynomial)."""
    a4 = -0.1036 if closed_trailing_edge else -0.1015
    u, w = np.polynomial.legendre.leggauss(64)
    u, w = 0.5 * (u + 1.0), 0.5 * w
    x, dx = u**2, 2.0 * u * w
    yt = 5.0 * thickness * (0.2969 * u - 0.1260 * x - 0.3516 * x**2 + 0.2843 * x**3 + a4 * x**4)
    area = float(np.sum(2.0 * yt * dx))
    xc = float(np.sum(2.0 * yt * x * dx)) / area
    x2 = float(np.sum(2.0 * yt * (x - xc) ** 2 * dx)) / area
    z2 = float(np.sum(2.0 / 3.0 * yt**3 * dx)) / area
    return SectionProperties(area, xc, x2, z2)


def wing_inertia(chord: float, span: float, section: WingSection = WingSection()) -> Inertia:
    """The wing body in its link frame (root point at the quarter chord, wing along -y)."""
    m = section.density * section.area * chord**2 * span
    ib = span**2 / 12.0
    c2 = chord**2
    x2, z2 = section.x2, section.z2
    inertia = m * np.diag([ib + z2 * c2, c2 * (x2 + z2), ib + x2 * c2])
    return Inertia(m, wing_centroid(chord, span, section), inertia)


def wing_centroid(chord: float, span: float, section: WingSection = WingSection()) -> np.ndarray:
    """Centroid of the wing (its COM and aerodynamic reference point) in its link frame."""
    return np.array([-section.centroid * chord, -0.5 * span, 0.0])


def fuselage_inertia() -> Inertia:
    return Inertia(FUSELAGE_MASS, np.array(FUSELAGE_COM), np.diag(FUSELAGE_INERTIA))


def servo_inertia(servo: ServomotorSpec) -> Inertia:
    """A servomotor centred at its joint point (the origin of the link it is fixed to)."""
    return Inertia(servo.mass, np.zeros(3), servo.inertia_matrix)


def propulsion_inertia(unit: PropulsionUnitSpec) -> Inertia:
    """The propulsion unit at the nose, thrust axis = base x."""
    diag = [PROPULSION_AXIAL_INERTIA, PROPULSION_TRANSVERSE_INERTIA, PROPULSION_TRANSVERSE_INERTIA]
    return Inertia(unit.mass, np.zeros(3), np.diag(diag))


def transform(body: Inertia, placement: Placement) -> Inertia:
    """Express a body given in a child frame in the parent frame (placement: child in parent)."""
    R = np.asarray(placement.rotation, dtype=float)
    return Inertia(
        body.mass,
        R @ np.asarray(body.com, dtype=float) + np.asarray(placement.translation, dtype=float),
        R @ np.asarray(body.inertia, dtype=float) @ R.T,
    )


def combine(bodies: Iterable[Inertia]) -> Inertia:
    """One rigid body from several, all expressed in the same frame."""
    bodies = list(bodies)
    mass = sum(b.mass for b in bodies)
    if mass <= 0.0:
        return Inertia(0.0, np.zeros(3), np.zeros((3, 3)))
    com = sum(b.mass * np.asarray(b.com, dtype=float) for b in bodies) / mass
    inertia = np.zeros((3, 3))
    for b in bodies:
        d = np.asarray(b.com, dtype=float) - com
        shift = b.mass * (d @ d * np.eye(3) - np.outer(d, d))  # parallel axis
        inertia += np.asarray(b.inertia, dtype=float) + shift
    return Inertia(mass, com, inertia)


@dataclass
class MassProperties:
    """Whole-drone mass properties at zero joint positions, in the base frame."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray  # about the COM
    bodies: dict[str, Inertia] = field(default_factory=dict)  # each in the base frame
