"""Engineering description of a morphing-wing drone and its conversion to a multibody model.

`Design` holds the co-design parameters (paper Table I, METHOD.md sections 2 and 6); the catalogs
hold the components' datasheet figures; `mass` computes mass properties; `Design.to_description()`
builds the numeric `ModelDescription` and `Design.to_urdf()` the equivalent URDF.
"""

from __future__ import annotations

from morphdrone.design.catalogs import (
    PropulsionUnitSpec,
    ServomotorSpec,
    load_propulsion_units,
    load_servomotors,
    propulsion_catalog,
    servomotor_catalog,
)
from morphdrone.design.design import (
    CONTROLLER_WEIGHTS,
    JOINT_KINDS,
    RANGES,
    AeroModels,
    Design,
    JointSpec,
    WingGeometry,
    example_names,
    load_example,
)
from morphdrone.design.errors import CatalogError, DesignError
from morphdrone.design.mass import MassProperties

__all__ = [
    "CONTROLLER_WEIGHTS",
    "JOINT_KINDS",
    "RANGES",
    "AeroModels",
    "Design",
    "JointSpec",
    "MassProperties",
    "WingGeometry",
    "example_names",
    "load_example",
    "CatalogError",
    "DesignError",
    "PropulsionUnitSpec",
    "ServomotorSpec",
    "load_propulsion_units",
    "load_servomotors",
    "propulsion_catalog",
    "servomotor_catalog",
]
