"""The airframe's shapes that the aerodynamics and the mass model share: the fuselage box and the
wing section's centroid (each body's aerodynamic reference point). Lengths in metres; nothing of
a drone's masses or joints (`morphdrone.design.mass` builds those on these figures)."""

from __future__ import annotations

FUSELAGE_LENGTH = 0.75  # m, nose to tail
FUSELAGE_WIDTH = 0.10  # m
# The fuselage's centre of mass, which is also its aerodynamic reference point: 0.344 m behind
# the nose (the published URDFs' fuselage).
FUSELAGE_COM_AFT = 0.344
# The NACA0009 wing section's centroid, per unit chord behind the quarter chord (the published
# constant): the wing's centre of mass and aerodynamic reference point.
WING_SECTION_CENTROID = 0.17218332
