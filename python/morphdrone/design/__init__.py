"""Engineering description of a morphing-wing drone and its conversion to a multibody model.

`Design` holds the co-design parameters (paper Table I, docs/methodology.md); the catalogs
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
from morphdrone.design.fixed_wing import (
    FixedWingDesign,
    fixed_wing_example_names,
    is_fixed_wing,
    load_fixed_wing_example,
)
from morphdrone.design.mass import MassProperties


def design_names() -> list[str]:
    """Every built-in design: the morphing examples and the fixed-wing ones (bix3)."""
    return sorted([*example_names(), *fixed_wing_example_names()])


def load_builtin(name: str):
    """A built-in design by name (see `design_names()`)."""
    if name in fixed_wing_example_names():
        return load_fixed_wing_example(name)
    return load_example(name)


def design_from_dict(data, source_dir=None):
    """A `Design` or, for `kind: fixed_wing`, a `FixedWingDesign`."""
    if is_fixed_wing(data):
        return FixedWingDesign.from_dict(data, source_dir)
    return Design.from_dict(data, source_dir)


def design_from_yaml(path):
    """A design file of either kind."""
    from pathlib import Path

    import yaml

    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError):
        return Design.from_yaml(path)  # raises the DesignError that names the problem
    if is_fixed_wing(data):
        return FixedWingDesign.from_yaml(path)
    return Design.from_yaml(path)


__all__ = [
    "CONTROLLER_WEIGHTS",
    "JOINT_KINDS",
    "RANGES",
    "AeroModels",
    "Design",
    "FixedWingDesign",
    "design_from_dict",
    "design_from_yaml",
    "design_names",
    "fixed_wing_example_names",
    "load_builtin",
    "load_fixed_wing_example",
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
