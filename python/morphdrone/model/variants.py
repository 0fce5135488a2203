"""The model variants, registered once: what each generated model is and how to feed it.

A variant is one structure of the multibody model with its own generated code: the morphing drone
with 0 to 3 joints per wing (keys "n0" to "n3") and the fixed wing with aileron, elevator and
rudder ("fw"). Every description type names its variant (`ModelDescription.variant`,
`FixedWingDescription.variant`), and callers ask the registry what it can do instead of probing
attributes:

    variant = variant_of(desc)          # or of a design: every design type names its variant
    params = variant.pack(desc, env)    # the runtime parameter vector
    if variant.supports_trim: ...

The key names the generated functions (``md_model_<key>_*``, ``md_knot_<key>``, and the
``morphdrone::parameter_layout::<key>`` offsets of the C++ core), as acados prefixes every symbol
with its model's name.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from .description import ModelDescription
from .fixed_wing import (
    CONTROL_JOINTS,
    FixedWingDescription,
    FixedWingLayout,
    pack_fixed_wing,
)
from .parameters import Environment, ParameterLayout, pack_morphing

if TYPE_CHECKING:
    from .symbolic import TreeModel

Description = ModelDescription | FixedWingDescription
DESCRIPTION_TYPES = (ModelDescription, FixedWingDescription)


class HasVariant(Protocol):
    """Anything that names its model variant: every description and design type."""

    @property
    def variant(self) -> str: ...


class ModelVariant(ABC):
    """One registered model variant: its parameter layout, symbolic model, packing, compiled core
    model and capabilities."""

    key: str  # "n0".."n3", "fw"
    family: str  # "morphing" or "fixed_wing": the model file's `kind` and a trajectory's meta
    n_joints: int
    joints_per_wing: int | None  # None: not a morphing variant
    morphing_wings: bool  # two wings with mirror joint chains (right, then left)
    supports_trim: bool  # morphdrone.trim's level-flight search applies
    description_type: type

    @abstractmethod
    def layout(self) -> ParameterLayout:
        """Offsets of the named blocks of the parameter vector."""

    @abstractmethod
    def symbolic(self) -> TreeModel:
        """The CasADi expressions of the model over symbolic parameters (the build step)."""

    @abstractmethod
    def _pack(self, desc: Any, env: Environment) -> np.ndarray: ...

    @abstractmethod
    def joint_labels(self, desc: Any) -> list[str]:
        """One label per joint, in the model's joint order."""

    @abstractmethod
    def model_file_head(self) -> list[str]:
        """The entries of a model file (export.py) that select this variant in the C++ API."""

    @abstractmethod
    def _core_model(self, core: Any, parameters: np.ndarray) -> Any: ...

    def pack(self, desc: Any, env: Environment | None = None) -> np.ndarray:
        """The parameter vector of a described drone of this variant in an environment."""
        if not isinstance(desc, self.description_type):
            raise TypeError(
                f"variant {self.key} packs a {self.description_type.__name__}, "
                f"got {type(desc).__name__}"
            )
        if desc.variant != self.key:
            raise ValueError(f"{desc.name!r} is variant {desc.variant}, not {self.key}")
        return self._pack(desc, env or Environment())

    def core_model(self, parameters: np.ndarray) -> Any:
        """The compiled core's Model of this variant (`morphdrone._core.Model`)."""
        from .. import _core

        return self._core_model(_core, np.asarray(parameters, dtype=float))

    def core_parameter_count(self) -> int:
        """The parameter count of the compiled functions of this variant (the core's view)."""
        from .. import _core

        return int(self._core_parameter_count(_core))

    @abstractmethod
    def _core_parameter_count(self, core: Any) -> int: ...

    def __repr__(self) -> str:
        return f"<ModelVariant {self.key}>"


class MorphingVariant(ModelVariant):
    family = "morphing"
    morphing_wings = True
    supports_trim = True
    description_type = ModelDescription

    def __init__(self, joints_per_wing: int) -> None:
        self.joints_per_wing = joints_per_wing
        self.n_joints = 2 * joints_per_wing
        self.key = f"n{joints_per_wing}"

    def layout(self) -> ParameterLayout:
        return ParameterLayout(self.joints_per_wing)

    def symbolic(self) -> TreeModel:
        from .symbolic import SymbolicModel

        return SymbolicModel(self.joints_per_wing)

    def _pack(self, desc: Any, env: Environment) -> np.ndarray:
        return pack_morphing(desc, env)

    def joint_labels(self, desc: Any) -> list[str]:
        return [f"{w.side} {j.kind}" for w in desc.wings for j in w.joints]

    def model_file_head(self) -> list[str]:
        return [f"joints_per_wing {self.joints_per_wing}"]

    def _core_model(self, core: Any, parameters: np.ndarray) -> Any:
        return core.Model(self.joints_per_wing, parameters)

    def _core_parameter_count(self, core: Any) -> int:
        return core.Model.parameter_count(core.ModelKind.morphing, self.joints_per_wing)


class FixedWingVariant(ModelVariant):
    key = "fw"
    family = "fixed_wing"
    n_joints = len(CONTROL_JOINTS)
    joints_per_wing = None
    morphing_wings = False
    supports_trim = False  # trim searches wing joint positions; a fixed wing has control surfaces
    description_type = FixedWingDescription

    def layout(self) -> ParameterLayout:
        return FixedWingLayout()

    def symbolic(self) -> TreeModel:
        from .fixed_wing import FixedWingModel

        return FixedWingModel()

    def _pack(self, desc: Any, env: Environment) -> np.ndarray:
        return pack_fixed_wing(desc, env)

    def joint_labels(self, desc: Any) -> list[str]:
        return list(CONTROL_JOINTS)

    def model_file_head(self) -> list[str]:
        return ["kind fixed_wing"]

    def _core_model(self, core: Any, parameters: np.ndarray) -> Any:
        return core.Model.fixed_wing(parameters)

    def _core_parameter_count(self, core: Any) -> int:
        return core.Model.parameter_count(core.ModelKind.fixed_wing, 0)


VARIANTS: dict[str, ModelVariant] = {
    v.key: v for v in (*(MorphingVariant(n) for n in range(4)), FixedWingVariant())
}


def get_variant(key: str) -> ModelVariant:
    """The registered variant of a key; ValueError names the allowed keys."""
    try:
        return VARIANTS[key]
    except (KeyError, TypeError):
        raise ValueError(f"unknown model variant {key!r}; allowed: {', '.join(VARIANTS)}") from None


def variant_of(x: HasVariant) -> ModelVariant:
    """The registered variant of a description or a design."""
    try:
        key = x.variant
    except AttributeError:
        raise TypeError(
            f"{type(x).__name__} names no model variant: expected a model description or a "
            f"design (variants {', '.join(VARIANTS)})"
        ) from None
    return get_variant(key)


def as_description(x: Any) -> Description:
    """The model description of a design (its `to_description()`) or of a description (itself)."""
    try:
        to_description = x.to_description
    except AttributeError:
        raise TypeError(
            f"{type(x).__name__} is neither a design nor a model description (no to_description)"
        ) from None
    desc = to_description()
    if not isinstance(desc, DESCRIPTION_TYPES):
        raise TypeError(
            f"{type(x).__name__}.to_description() returned {type(desc).__name__}, not a model "
            "description"
        )
    return desc


def pack(description: Description, environment: Environment | None = None) -> np.ndarray:
    """The parameter vector of a described drone (any variant) in an environment."""
    return variant_of(description).pack(description, environment)
