"""Conventional fixed-wing drones (aileron, elevator, rudder): the baseline the co-designed
morphing drones are compared against (the paper's Bixler 3, "bix3").

`FixedWingDesign` is read from YAML (``kind: fixed_wing``; schema in docs/fixed_wing.md and the
shipped `data/fixed_wing/bix3.yaml`), validated field by field (DesignError naming the field and
what is allowed), and turned into the numeric `FixedWingDescription` of the fixed-wing model
variant (model/fixed_wing.py) and an equivalent URDF.

Frames: base FLU at the nose (x forward, z up). The airframe's aerodynamic geometry is given with
x measured AFT of the nose (AeroSandbox's geometry axes, x back, y right, z up), as a builder of
model aircraft reads it off a drawing; everything else in base coordinates.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import yaml

from morphdrone.aero.basis import N_BASIS
from morphdrone.aero.control_basis import N_CONTROL
from morphdrone.design.catalogs import propulsion_catalog, servomotor_catalog
from morphdrone.design.design import read_design_file
from morphdrone.design.errors import DesignError
from morphdrone.design.mass import MassProperties, combine
from morphdrone.model.description import (
    AeroBody,
    Inertia,
    Joint,
    Placement,
    Propulsion,
)
from morphdrone.model.fixed_wing import (
    CONTROL_JOINTS,
    ControlAeroModelCoefficients,
    FixedWingDescription,
)

KIND = "fixed_wing"  # the design file's `kind`

FRD = np.diag([1.0, -1.0, -1.0])  # FRD axes expressed in the FLU base
# Joint axes in the base (FLU) so that a positive angle is the aeronautical positive deflection:
# aileron and elevator trailing edge down (the right aileron for the linked ailerons), rudder
# trailing edge left.
JOINT_AXES = {"aileron": (0.0, -1.0, 0.0), "elevator": (0.0, -1.0, 0.0), "rudder": (0.0, 0.0, -1.0)}
SERVO_BAY_X = -0.40  # m, elevator and rudder servos in the fuselage
CONTROL_SURFACE_THICKNESS = 0.006  # m, foam surfaces (their inertia about the hinge)
ACCELERATION_LIMIT = 8.0  # rad/s^2, as the morphing joints
THRUST_RATE_FACTOR = 2.0
# Flow probes at the wing tips (bodies 1 and 2): loose bounds, they carry no force.
PROBE_ALPHA_LIMITS = (-45.0, 45.0)
PROBE_BETA_LIMITS = (-90.0, 90.0)
AIRFRAME_ALPHA_LIMITS = (-12.0, 12.0)  # deg, the range of the aerodynamic database
AIRFRAME_BETA_LIMITS = (-30.0, 30.0)
SHIPPED_AERO = {"bix3": "fixed_wing_bix3.yaml"}
_DATA = ("data", "fixed_wing")

if TYPE_CHECKING:  # imported lazily: morphdrone.aero.build imports this package
    from morphdrone.aero.fixed_wing import (
        AirframeGeometry,
        DragBuildupGeometry,
        DragCalibration,
        FixedWingAeroModel,
    )

_AIRFRAME_STRINGS = {"wing_airfoil", "tail_airfoil", "fuselage_airfoil"}
_AIRFRAME_SIGNED = {"wing_z", "htail_z", "vtail_z", "wing_incidence_deg", "htail_incidence_deg"}
_HINGES = {"aileron_hinge", "elevator_hinge", "rudder_hinge"}


def _number(value: Any, name: str, low: float | None = None, high: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise DesignError(f"{name} must be a number, got {type(value).__name__} {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise DesignError(f"{name} must be finite, got {value!r}")
    if (low is not None and x < low) or (high is not None and x > high):
        raise DesignError(f"{name} = {x:g} is out of range [{low:g}, {high:g}]")
    return x


def _vector(value: Any, name: str, n: int = 3) -> tuple[float, ...]:
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise DesignError(f"{name} must be a list of {n} numbers, got {value!r}")
    return tuple(_number(v, f"{name}[{i}]") for i, v in enumerate(value))


def _mapping(value: Any, name: str, required: set[str], optional: set[str] = frozenset()) -> dict:
    if not isinstance(value, dict):
        raise DesignError(f"{name} must be a mapping, got {type(value).__name__} {value!r}")
    unknown = sorted(map(str, set(value) - required - optional))
    if unknown:
        raise DesignError(f"unknown key(s) {', '.join(unknown)} in {name} "
                          f"(allowed: {', '.join(sorted(required | optional))})")  # fmt: skip
    missing = sorted(required - set(value))
    if missing:
        raise DesignError(f"missing key(s) {', '.join(missing)} in {name}")
    return value


def _airframe(d: Any) -> AirframeGeometry:
    from morphdrone.aero.fixed_wing import AirframeGeometry

    fields = {f.name for f in dataclasses.fields(AirframeGeometry)}
    d = _mapping(d, "airframe", fields)
    kw: dict[str, Any] = {}
    for k in sorted(fields):
        name = f"airframe.{k}"
        if k in _AIRFRAME_STRINGS:
            if not isinstance(d[k], str) or not d[k]:
                raise DesignError(f"{name} must be an airfoil name (e.g. naca2410), got {d[k]!r}")
            kw[k] = d[k]
        elif k == "aileron_span":
            a0, a1 = _vector(d[k], name, 2)
            if not 0.0 <= a0 < a1:
                raise DesignError(f"{name} = [{a0:g}, {a1:g}] must satisfy 0 <= from < to")
            kw[k] = (a0, a1)
        elif k in _HINGES:
            kw[k] = _number(d[k], name, 0.3, 0.95)
        elif k in _AIRFRAME_SIGNED:
            lim = 10.0 if "deg" in k else 0.5  # degrees of incidence, metres of height
            kw[k] = _number(d[k], name, -lim, lim)
        else:
            kw[k] = _number(d[k], name, 1e-3, 10.0)
    geo = AirframeGeometry(**kw)
    if geo.aileron_span[1] > geo.span / 2:
        raise DesignError(f"airframe.aileron_span ends at {geo.aileron_span[1]:g} m, beyond the "
                          f"half span {geo.span / 2:g} m")  # fmt: skip
    return geo


# drag_buildup: YAML section -> {key: (DragBuildupGeometry field, low, high)}; see
# aero/drag_buildup.py for the method and docs/fixed_wing.md for the figures.
_BUILDUP_SCHEMA: dict[str, dict[str, tuple[str, float, float]]] = {
    "fuselage": {"width": ("fuselage_width", 0.005, 1.0)},
    "tail_boom": {"length": ("tail_boom_length", 0.0, 5.0),
                  "diameter": ("tail_boom_diameter", 0.002, 0.5)},
    "motor_pod": {"length": ("motor_pod_length", 0.0, 1.0),
                  "diameter": ("motor_pod_diameter", 0.005, 0.5),
                  "interference": ("motor_pod_interference", 1.0, 2.0)},
    "pylon": {"chord": ("pylon_chord", 0.0, 1.0), "height": ("pylon_height", 0.0, 0.5),
              "thickness_ratio": ("pylon_thickness_ratio", 0.02, 0.5),
              "interference": ("pylon_interference", 1.0, 2.0)},
    "canopy": {"frontal_area": ("canopy_frontal_area", 0.0, 0.1),
               "drag_coefficient": ("canopy_drag_coefficient", 0.0, 1.5)},
    "skid": {"frontal_area": ("skid_frontal_area", 0.0, 0.1),
             "drag_coefficient": ("skid_drag_coefficient", 0.0, 1.5)},
    "interference": {"wing_fuselage": ("wing_fuselage_interference", 1.0, 2.0),
                     "tail": ("tail_interference", 1.0, 2.0)},
    "surface_finish": {"roughness": ("roughness", 1e-7, 2e-3),
                       "laminar_fraction": ("laminar_fraction", 0.0, 1.0),
                       "smooth_laminar_fraction": ("smooth_laminar_fraction", 0.0, 1.0)},
    "excrescences": {"leakage_fraction": ("leakage_fraction", 0.0, 0.5)},
}  # fmt: skip


def _drag_buildup(d: Any) -> DragBuildupGeometry | None:
    from morphdrone.aero.fixed_wing import DragBuildupGeometry

    if d is None:
        return None
    d = _mapping(d, "drag_buildup", set(_BUILDUP_SCHEMA) | {"control_surface_gaps"})
    kw: dict[str, Any] = {}
    for section, keys in _BUILDUP_SCHEMA.items():
        m = _mapping(d[section], f"drag_buildup.{section}", set(keys))
        for key, (field, low, high) in keys.items():
            kw[field] = _number(m[key], f"drag_buildup.{section}.{key}", low, high)
    gaps = d["control_surface_gaps"]
    if not isinstance(gaps, bool):
        raise DesignError(f"drag_buildup.control_surface_gaps must be true or false, got {gaps!r}")
    kw["control_surface_gaps"] = gaps
    return DragBuildupGeometry(**kw)


def _drag_buildup_dict(g: DragBuildupGeometry | None) -> dict | None:
    if g is None:
        return None
    out: dict[str, Any] = {
        section: {key: getattr(g, field) for key, (field, _, _) in keys.items()}
        for section, keys in _BUILDUP_SCHEMA.items()
    }
    out["control_surface_gaps"] = g.control_surface_gaps
    return out


def _drag_calibration(d: Any) -> DragCalibration | None:
    from morphdrone.aero.fixed_wing import DragCalibration

    if d is None:
        return None
    d = _mapping(d, "drag_calibration",
                 {"zero_lift_drag", "drag_slope_per_rad", "airspeed", "source"})  # fmt: skip
    source = d["source"]
    if not isinstance(source, str) or not source.strip():
        raise DesignError("drag_calibration.source must name where the measurement comes from")
    return DragCalibration(
        _number(d["zero_lift_drag"], "drag_calibration.zero_lift_drag", 1e-3, 1.0),
        _number(d["drag_slope_per_rad"], "drag_calibration.drag_slope_per_rad", 0.0, 5.0),
        _number(d["airspeed"], "drag_calibration.airspeed", 1.0, 100.0),
        source,
    )


@dataclass(frozen=True)
class Component:
    name: str
    mass: float
    center: tuple[float, float, float]
    size: tuple[float, float, float]

    def inertia(self) -> Inertia:
        lx, ly, lz = self.size
        m = self.mass
        diag = [m * (ly**2 + lz**2) / 12, m * (lx**2 + lz**2) / 12, m * (lx**2 + ly**2) / 12]
        return Inertia(m, np.asarray(self.center, float), np.diag(diag))


@dataclass
class FixedWingDesign:
    """A fixed-wing drone: airframe geometry, mass breakdown, control surfaces on servomotors,
    a propulsion unit, the controller weight and the aerodynamic model."""

    name: str
    airframe: AirframeGeometry
    total_mass: float
    cg: tuple[float, float, float]
    components: list[Component]
    balance: dict
    control_surface_masses: dict[str, float]
    servomotor: str
    deflection_limit_deg: float
    propulsion_unit: str
    thrust_limit: float | None
    propeller_position: tuple[float, float, float]
    controller_weight: float
    aero_model: str | None = None
    source_dir: str | None = None
    thrust_pitch_deg: float = 0.0  # thrust line below the body x axis (down-thrust)
    drag_buildup: DragBuildupGeometry | None = None
    drag_calibration: DragCalibration | None = None

    @property
    def variant(self) -> str:
        """The model variant's key (morphdrone.model.variants)."""
        return "fw"

    # ------------------------------------------------------------------ I/O
    @classmethod
    def from_dict(cls, data: Any, source_dir: str | Path | None = None) -> FixedWingDesign:
        top = _mapping(
            data, "design",
            {"kind", "airframe", "mass", "control_surfaces", "servomotor", "propulsion_unit"},
            {"name", "deflection_limit_deg", "thrust_limit", "propeller_position",
             "controller_weight", "aero_model", "thrust_pitch_deg", "drag_buildup",
             "drag_calibration"},
        )  # fmt: skip
        if top["kind"] != KIND:
            raise DesignError(f"kind = {top['kind']!r}: a fixed-wing design has kind {KIND}")
        name = top.get("name", "fixed_wing")
        if not isinstance(name, str) or not name:
            raise DesignError(f"name must be a non-empty string, got {name!r}")
        airframe = _airframe(top["airframe"])
        md = _mapping(top["mass"], "mass", {"total", "cg", "components", "balance"})
        total = _number(md["total"], "mass.total", 0.05, 50.0)
        cg = _vector(md["cg"], "mass.cg")
        if not isinstance(md["components"], list) or not md["components"]:
            raise DesignError("mass.components must be a non-empty list")
        comps = []
        for i, c in enumerate(md["components"]):
            n = f"mass.components[{i}]"
            c = _mapping(c, n, {"name", "mass", "center", "size"})
            comps.append(Component(str(c["name"]), _number(c["mass"], n + ".mass", 0.0, 50.0),
                                   _vector(c["center"], n + ".center"),
                                   tuple(_number(s, f"{n}.size[{k}]", 0.0, 10.0)
                                         for k, s in enumerate(_vector(c["size"], n + ".size"))))
                         )  # fmt: skip
        bal = _mapping(md["balance"], "mass.balance", {"name", "size"})
        _vector(bal["size"], "mass.balance.size")
        cs = _mapping(top["control_surfaces"], "control_surfaces", set(CONTROL_JOINTS))
        masses = {}
        for k in CONTROL_JOINTS:
            m = _mapping(cs[k], f"control_surfaces.{k}", {"mass"})
            masses[k] = _number(m["mass"], f"control_surfaces.{k}.mass", 1e-4, 1.0)
        servos = servomotor_catalog()
        if top["servomotor"] not in servos:
            raise DesignError(f"servomotor = {top['servomotor']!r} is not in the catalog "
                              f"(known: {', '.join(servos)})")  # fmt: skip
        units = propulsion_catalog()
        if top["propulsion_unit"] not in units:
            raise DesignError(f"propulsion_unit = {top['propulsion_unit']!r} is not in the "
                              f"catalog (known: {', '.join(units)})")  # fmt: skip
        thrust = top.get("thrust_limit")
        if thrust is not None:
            thrust = _number(thrust, "thrust_limit", 0.1, 200.0)
        aero = top.get("aero_model")
        if aero is not None and (not isinstance(aero, str) or not aero):
            raise DesignError(f"aero_model must be a file path or null, got {aero!r}")
        design = cls(
            name=name, airframe=airframe, total_mass=total, cg=cg, components=comps,
            balance=dict(bal), control_surface_masses=masses, servomotor=top["servomotor"],
            deflection_limit_deg=_number(top.get("deflection_limit_deg", 20.0),
                                         "deflection_limit_deg", 1.0, 45.0),
            propulsion_unit=top["propulsion_unit"], thrust_limit=thrust,
            propeller_position=_vector(top.get("propeller_position", [0.0, 0.0, 0.0]),
                                       "propeller_position"),
            controller_weight=_number(top.get("controller_weight", 10.0), "controller_weight",
                                      1e-6, 1e6),
            aero_model=aero, source_dir=None if source_dir is None else str(source_dir),
            thrust_pitch_deg=_number(top.get("thrust_pitch_deg", 0.0), "thrust_pitch_deg",
                                     -30.0, 30.0),
            drag_buildup=_drag_buildup(top.get("drag_buildup")),
            drag_calibration=_drag_calibration(top.get("drag_calibration")),
        )  # fmt: skip
        design.mass_properties()  # checks that the balance mass is positive
        return design

    def to_dict(self) -> dict[str, Any]:
        geo = dataclasses.asdict(self.airframe)
        geo["aileron_span"] = list(geo["aileron_span"])
        return {
            "kind": KIND,
            "name": self.name,
            "airframe": geo,
            "mass": {
                "total": self.total_mass,
                "cg": list(self.cg),
                "components": [
                    {"name": c.name, "mass": c.mass, "center": list(c.center), "size": list(c.size)}
                    for c in self.components
                ],  # fmt: skip
                "balance": {"name": self.balance["name"], "size": list(self.balance["size"])},
            },
            "control_surfaces": {k: {"mass": m} for k, m in self.control_surface_masses.items()},
            "servomotor": self.servomotor,
            "deflection_limit_deg": self.deflection_limit_deg,
            "propulsion_unit": self.propulsion_unit,
            "thrust_limit": self.thrust_limit,
            "propeller_position": list(self.propeller_position),
            "thrust_pitch_deg": self.thrust_pitch_deg,
            "controller_weight": self.controller_weight,
            "drag_buildup": _drag_buildup_dict(self.drag_buildup),
            "drag_calibration": (
                None if self.drag_calibration is None else dataclasses.asdict(self.drag_calibration)
            ),
            "aero_model": self.aero_model,
        }

    @classmethod
    def from_yaml(cls, path: str | Path) -> FixedWingDesign:
        path = Path(path)
        return cls.from_dict(read_design_file(path), source_dir=path.parent)

    def to_yaml(self, path: str | Path | None = None) -> str:
        text = yaml.safe_dump(self.to_dict(), sort_keys=False, allow_unicode=True)
        if path is not None:
            Path(path).write_text(text)
        return text

    def design_id(self) -> str:
        """Stable hash of the design (everything but its name)."""
        d = self.to_dict()
        del d["name"]
        text = json.dumps(d, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    # ------------------------------------------------------------------ geometry
    def _aero_reference_geo(self) -> tuple[float, float, float]:
        """The aerodynamic reference point (the CG) in AeroSandbox geometry axes."""
        x, y, z = self.cg
        return (-x, -y, z)

    def hinge(self, surface: str) -> np.ndarray:
        """Point on the hinge line of a control surface, base frame."""
        g = self.airframe
        if surface == "aileron":
            c = g.wing_aileron_chord
            x = g.wing_quarter_chord_x - 0.25 * c + g.aileron_hinge * c
            return np.array([-x, 0.0, g.wing_z])
        if surface == "elevator":
            x = g.htail_le_x + g.elevator_hinge * g.htail_chord
            return np.array([-x, 0.0, g.htail_z])
        if surface == "rudder":
            x = g.vtail_le_x + g.rudder_hinge * g.vtail_chord
            return np.array([-x, 0.0, g.vtail_z])
        raise DesignError(f"control surface {surface!r} unknown (known: {CONTROL_JOINTS})")

    def _surface_inertia(self, surface: str) -> Inertia:
        """The moving part as thin plates behind its hinge, in its link frame (at the hinge,
        FLU-aligned): COM half a flap chord aft; the ailerons one plate on each side."""
        g, m = self.airframe, self.control_surface_masses[surface]
        t = CONTROL_SURFACE_THICKNESS
        if surface == "aileron":
            c = (1 - g.aileron_hinge) * g.wing_aileron_chord
            a0, a1 = g.aileron_span
            length, y_mid = a1 - a0, (a0 + a1) / 2
            plate = [m * (length**2 / 12 + t**2 / 12 + y_mid**2), m * (c**2 + t**2) / 12,
                     m * (length**2 / 12 + c**2 / 12 + y_mid**2)]  # fmt: skip
            return Inertia(m, np.array([-c / 2, 0.0, 0.0]), np.diag(plate))
        if surface == "elevator":
            c, length = (1 - g.elevator_hinge) * g.htail_chord, 2 * g.htail_half_span
            plate = [m * (length**2 + t**2) / 12, m * (c**2 + t**2) / 12,
                     m * (length**2 + c**2) / 12]  # fmt: skip
            return Inertia(m, np.array([-c / 2, 0.0, 0.0]), np.diag(plate))
        c, h = (1 - g.rudder_hinge) * g.vtail_chord, g.vtail_height
        plate = [m * (h**2 + t**2) / 12, m * (h**2 + c**2) / 12, m * (c**2 + t**2) / 12]
        return Inertia(m, np.array([-c / 2, 0.0, h / 2]), np.diag(plate))

    def collision_points(self) -> np.ndarray:
        """Nose, tail (rudder trailing edge), right tip LE and TE, left tip LE and TE (base)."""
        g = self.airframe
        tail = g.vtail_le_x + g.vtail_chord
        le = g.wing_quarter_chord_x - 0.25 * g.wing_tip_chord
        te = le + g.wing_tip_chord
        half = g.span / 2
        return np.array([
            [0.0, 0.0, 0.0], [-tail, 0.0, 0.0],
            [-le, -half, g.wing_z], [-te, -half, g.wing_z],
            [-le, half, g.wing_z], [-te, half, g.wing_z],
        ])  # fmt: skip

    # ------------------------------------------------------------------ mass
    def _servo(self):
        return servomotor_catalog()[self.servomotor]

    def _unit(self):
        return propulsion_catalog()[self.propulsion_unit]

    def _base_bodies(self) -> dict[str, Inertia]:
        """Everything on the base except the balance mass: components, servomotors and the
        propulsion unit. The aileron servo sits at the wing centre under the hinge line, the
        elevator and rudder servos in the fuselage (push rods to the tail), as on a Bixler."""
        bodies = {c.name: c.inertia() for c in self.components}
        servo = self._servo()
        for k in CONTROL_JOINTS:
            at = self.hinge(k) if k == "aileron" else np.array([SERVO_BAY_X, 0.0, 0.0])
            bodies[f"{k}_servo"] = Inertia(servo.mass, at, servo.inertia_matrix)
        unit = self._unit()
        bodies["propulsion_unit"] = Inertia(unit.mass, np.asarray(self.propeller_position, float),
                                            np.diag([7.5e-5, 3.7625e-5, 3.7625e-5]))  # fmt: skip
        return bodies

    def mass_properties(self) -> MassProperties:
        bodies = self._base_bodies()
        for k in CONTROL_JOINTS:
            s = self._surface_inertia(k)
            bodies[f"{k}_surface"] = Inertia(s.mass, s.com + self.hinge(k), s.inertia)
        fixed = sum(b.mass for b in bodies.values())
        m_bal = self.total_mass - fixed
        if m_bal <= 0.0:
            raise DesignError(
                f"mass.total = {self.total_mass:g} kg is below the sum of the "
                f"components, servos, surfaces and propulsion unit ({fixed:g} kg)"
            )
        moment = sum(b.mass * np.asarray(b.com, float) for b in bodies.values())
        where = (self.total_mass * np.asarray(self.cg, float) - moment) / m_bal
        bodies[self.balance["name"]] = Component(
            self.balance["name"], m_bal, tuple(where), tuple(self.balance["size"])
        ).inertia()
        total = combine(bodies.values())
        return MassProperties(total.mass, total.com, total.inertia, bodies)

    # ------------------------------------------------------------------ model
    def load_aero_model(self) -> FixedWingAeroModel:
        from morphdrone.aero.fixed_wing import FixedWingAeroModel

        if self.aero_model is not None:
            path = Path(self.aero_model)
            if not path.is_absolute() and self.source_dir is not None:
                path = Path(self.source_dir) / path
            try:
                return FixedWingAeroModel.from_yaml(path)
            except OSError as exc:
                raise DesignError(f"aero_model {path}: cannot read ({exc})") from exc
        if self.name not in SHIPPED_AERO:
            raise DesignError(
                f"aero_model is null but there is no shipped aerodynamic model for "
                f"{self.name!r} (shipped: {', '.join(SHIPPED_AERO)}); build one "
                "with `python -m morphdrone.aero.fixed_wing DESIGN.yaml -o FILE`"
            )
        entry = resources.files("morphdrone.aero.data").joinpath(SHIPPED_AERO[self.name])
        return FixedWingAeroModel.from_dict(yaml.safe_load(entry.read_text()), entry.name)

    def to_description(self, aero: str = "auto") -> FixedWingDescription:
        """The numeric model. `aero`: "auto"/"require" (the design's model) or "zeros"."""
        if aero not in ("auto", "require", "zeros"):
            raise DesignError(f"aero = {aero!r}: allowed are auto, require, zeros")
        mp = self.mass_properties()
        base = combine(b for n, b in mp.bodies.items() if not n.endswith("_surface"))
        servo = self._servo()
        lim = math.radians(self.deflection_limit_deg)
        joints = [
            Joint(name=f"joint_{k}", kind=k, axis=np.array(JOINT_AXES[k]),
                  placement=Placement(np.eye(3), self.hinge(k)),
                  child_inertia=self._surface_inertia(k), servomotor=servo.to_model(),
                  position_limits=(-lim, lim), acceleration_limit=ACCELERATION_LIMIT,
                  torque_rate_limit=2.0 * servo.torque_limit)
            for k in CONTROL_JOINTS
        ]  # fmt: skip
        g = self.airframe
        if aero == "zeros":
            coeffs = ControlAeroModelCoefficients(np.zeros((6, N_BASIS)), "zeros",
                                                  np.zeros((6, N_CONTROL)))  # fmt: skip
        else:
            fm = self.load_aero_model()
            self._check_reference(fm)
            coeffs = ControlAeroModelCoefficients(
                fm.clean.coefficient_matrix(), fm.clean.body, fm.control_matrix(),
                fm.rate_matrix(),
            )  # fmt: skip
        zero = ControlAeroModelCoefficients(np.zeros((6, N_BASIS)), "probe (no force)")
        tip_x = -(g.wing_quarter_chord_x)
        bodies = [
            AeroBody("airframe", "base", Placement(FRD, np.asarray(self.cg, float)), g.wing_area,
                     g.mean_chord, g.span, coeffs, AIRFRAME_ALPHA_LIMITS, AIRFRAME_BETA_LIMITS),
            AeroBody("right_tip_probe", "base", Placement(FRD, np.array([tip_x, -g.span / 2,
                     g.wing_z])), g.wing_area, g.mean_chord, g.span, zero, PROBE_ALPHA_LIMITS,
                     PROBE_BETA_LIMITS),
            AeroBody("left_tip_probe", "base", Placement(FRD, np.array([tip_x, g.span / 2,
                     g.wing_z])), g.wing_area, g.mean_chord, g.span, zero, PROBE_ALPHA_LIMITS,
                     PROBE_BETA_LIMITS),
        ]  # fmt: skip
        unit = self._unit()
        thrust = self.thrust_limit or unit.thrust_limit
        return FixedWingDescription(
            name=self.name, base_inertia=base, control_joints=joints, aero_bodies=bodies,
            propulsion=Propulsion(Placement(self.thrust_rotation(),
                                            np.asarray(self.propeller_position, float)),
                                  thrust, THRUST_RATE_FACTOR * thrust,
                                  tuple(unit.power_coefficients), unit.torque_thrust_ratio,
                                  unit.mass),
            collision_points=self.collision_points(), controller_weight=self.controller_weight,
        )  # fmt: skip

    def thrust_rotation(self) -> np.ndarray:
        """Propeller frame in the base: its x axis is the thrust line, turned down from the body
        x axis by thrust_pitch_deg (a rotation about +y in FLU)."""
        t = math.radians(self.thrust_pitch_deg)
        c, s = math.cos(t), math.sin(t)
        return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])

    def _check_reference(self, fm: FixedWingAeroModel) -> None:
        """The model's coefficients only mean something with its own reference values."""
        g = self.airframe
        ours = {"area": g.wing_area, "chord": g.mean_chord, "span": g.span}
        for k, v in ours.items():
            theirs = fm.reference.get(k)
            if theirs is None or abs(float(theirs) - v) > 1e-6 * max(1.0, abs(v)):
                raise DesignError(
                    f"aero_model reference {k} = {theirs!r} does not match the "
                    f"airframe's {v:.6g}; rebuild the model for this airframe"
                )
        point = np.asarray(fm.reference.get("point", [np.nan] * 3), float)
        if not np.allclose(point, self.cg, atol=1e-6):
            raise DesignError(
                f"aero_model reference point {point.tolist()} is not mass.cg "
                f"{list(self.cg)}; rebuild the model for this airframe"
            )
        top = max(abs(x) for x in fm.deflection_limits_deg)
        if self.deflection_limit_deg > top + 1e-9:
            raise DesignError(
                f"deflection_limit_deg = {self.deflection_limit_deg:g} is beyond the "
                f"aerodynamic model's deflections (+-{top:g} deg)"
            )

    def airframe_body(self, aileron=0.0, elevator=0.0, rudder=0.0):
        """The AeroSandbox geometry of the airframe at deflections in degrees."""
        from morphdrone.aero.fixed_wing import airframe_body

        return airframe_body(self.airframe, self._aero_reference_geo(), aileron, elevator, rudder)

    def to_urdf(self, path: str | Path | None = None) -> str:
        from morphdrone.design.fixed_wing_urdf import fixed_wing_to_urdf

        return fixed_wing_to_urdf(self, path)


def fixed_wing_example_names() -> list[str]:
    root = resources.files("morphdrone.design").joinpath(*_DATA)
    return sorted(e.name[: -len(".yaml")] for e in root.iterdir() if e.name.endswith(".yaml"))


def load_fixed_wing_example(name: str) -> FixedWingDesign:
    if name not in fixed_wing_example_names():
        raise DesignError(f"fixed-wing example {name!r} unknown "
                          f"(known: {', '.join(fixed_wing_example_names())})")  # fmt: skip
    entry = resources.files("morphdrone.design").joinpath(*_DATA, f"{name}.yaml")
    return FixedWingDesign.from_dict(yaml.safe_load(entry.read_text()))


def is_fixed_wing(data: Any) -> bool:
    return isinstance(data, dict) and data.get("kind") == KIND
