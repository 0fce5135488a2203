"""`Design`: the co-design parameters of one drone, and its multibody model.

Conventions (docs/design.md has the figures):

* Base frame B: nose, x forward, y left, z up.
* Right wing root frame: at (x, -0.05, z), rotated by R = Rz(yaw) Ry(pitch) Rx(roll) (the URDF
  "rpy" convention: roll about x, then pitch about the fixed y, then yaw about the fixed z). Its
  origin is the quarter chord of the root section; the chord runs along x (leading edge at
  +0.25 c), the wing along -y, z is the thickness axis.
* Left wing: the mirror image through the base x-z plane. Its root frame is
  Rz(-yaw) Ry(pitch) Rx(-roll) Rx(pi) at (x, +0.05, z): x forward, the wing along -y again, so
  the wing's inertia, COM and collision points have the same coordinates in both link frames.
* Joints: all at the root point, about the root frame's x (dihedral), y (twist) or z (sweep) axis.
  Signs (right / left): dihedral -x / +x (positive lifts the tip), twist +y / -y (positive lowers
  the leading edge), sweep -z / -z (positive moves the tip aft). Symmetric commands give mirror
  images, and the published URDFs' joints have the same signs.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import warnings
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from morphdrone.design import mass as massmod
from morphdrone.design import urdf
from morphdrone.design.catalogs import (
    PropulsionUnitSpec,
    ServomotorSpec,
    propulsion_catalog,
    servomotor_catalog,
)
from morphdrone.design.errors import CatalogError, DesignError
from morphdrone.design.family import (  # noqa: F401  (re-exported: design.design's names)
    _TOL,
    ALPHA_LIMITS,
    CONTROLLER_WEIGHTS,
    FRD,
    FUSELAGE_AERO_AREA,
    FUSELAGE_AERO_CHORD,
    FUSELAGE_AERO_SPAN,
    FUSELAGE_BETA_LIMITS,
    JOINT_ACCELERATION_LIMIT,
    JOINT_AXES,
    JOINT_KINDS,
    JOINT_POSITION_LIMIT,
    LEADING_EDGE,
    MAX_JOINTS,
    NO_AERO,
    PAPER_ASPECT_RATIO_MIN,
    RANGES,
    SIDES,
    THRUST_RATE_FACTOR,
    TORQUE_RATE_FACTOR,
    TRAILING_EDGE,
    WING_BETA_LIMITS,
    WING_Y,
    AeroModels,
    JointSpec,
    Range,
    WingGeometry,
    _mapping,
    _number,
    _optional_path,
    axis_rotation,
    base_collision_points,
    joint_name,
    link_bodies,
    link_name,
    rpy_matrix,
    wing_collision_points,
)
from morphdrone.model.description import (
    AeroBody,
    AeroModelCoefficients,
    Inertia,
    Joint,
    ModelDescription,
    Placement,
    Propulsion,
    Wing,
)


@dataclass(frozen=True)
class Design:
    """One drone of the morphing-wing family (docs/methodology.md, sections 2 and 6)."""

    wing: WingGeometry
    joints: tuple[JointSpec, ...]  # the same chain on both wings, from the fuselage outwards
    propulsion_unit: str  # catalog name
    controller_weight: float = 20.0  # psi, any finite positive value (paper: CONTROLLER_WEIGHTS)
    name: str = "design"
    aero_models: AeroModels = field(default_factory=AeroModels)
    catalog: str | None = None  # user catalog file, extends the shipped catalogs
    # directory that relative paths (catalog, aero models) are relative to; not part of the design
    source_dir: Path | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise DesignError(f"name must be a non-empty string, got {self.name!r}")
        if not isinstance(self.wing, WingGeometry):
            raise DesignError(f"wing must be a WingGeometry, got {type(self.wing).__name__}")
        joints = self.joints
        if not isinstance(joints, (list, tuple)):
            raise DesignError(f"joints must be a list, got {type(joints).__name__}")
        if len(joints) > MAX_JOINTS:
            raise DesignError(f"joints has {len(joints)} entries; at most {MAX_JOINTS} per wing")
        object.__setattr__(self, "joints", tuple(joints))
        w = _number(self.controller_weight, "controller_weight")
        if w <= 0.0:
            raise DesignError(
                f"controller_weight must be positive, got {w:g} (paper set: "
                f"{', '.join(f'{c:g}' for c in CONTROLLER_WEIGHTS)})"
            )
        object.__setattr__(self, "controller_weight", w)
        object.__setattr__(self, "catalog", _optional_path(self.catalog, "catalog"))
        if not isinstance(self.aero_models, AeroModels):
            raise DesignError("aero_models must be an AeroModels")
        for f in dataclasses.fields(AeroModels):
            _optional_path(getattr(self.aero_models, f.name), f"aero_models.{f.name}")
        if self.source_dir is not None:
            object.__setattr__(self, "source_dir", Path(self.source_dir))
        servos = self.servomotor_catalog()
        for i, j in enumerate(self.joints):
            if not isinstance(j, JointSpec):
                raise DesignError(f"joints[{i}] must be a JointSpec, got {type(j).__name__}")
            if j.kind not in JOINT_KINDS:
                raise DesignError(
                    f"joints[{i}].kind = {j.kind!r} is not one of {', '.join(JOINT_KINDS)}"
                )
            if j.servomotor not in servos:
                raise DesignError(
                    f"joints[{i}].servomotor = {j.servomotor!r} is not in the catalog "
                    f"(known: {', '.join(servos)})"
                )
        units = self.propulsion_catalog()
        if self.propulsion_unit not in units:
            raise DesignError(
                f"propulsion_unit = {self.propulsion_unit!r} is not in the catalog "
                f"(known: {', '.join(units)})"
            )

    # ---- catalogs and files ----------------------------------------------------------------

    def resolve(self, path: str | None) -> Path | None:
        if path is None:
            return None
        p = Path(path).expanduser()
        if not p.is_absolute() and self.source_dir is not None:
            p = self.source_dir / p
        return p

    def _user_catalog(self) -> Path | None:
        return self.resolve(self.catalog)

    def servomotor_catalog(self) -> dict[str, ServomotorSpec]:
        try:
            return servomotor_catalog(self._user_catalog())
        except CatalogError as exc:
            raise CatalogError(f"catalog: {exc}") from exc

    def propulsion_catalog(self) -> dict[str, PropulsionUnitSpec]:
        try:
            return propulsion_catalog(self._user_catalog())
        except CatalogError as exc:
            raise CatalogError(f"catalog: {exc}") from exc

    def servomotors(self) -> list[ServomotorSpec]:
        """The servomotor of each joint of one wing, in chain order."""
        cat = self.servomotor_catalog()
        return [cat[j.servomotor] for j in self.joints]

    def propulsion(self) -> PropulsionUnitSpec:
        return self.propulsion_catalog()[self.propulsion_unit]

    # ---- dict / YAML ------------------------------------------------------------------------

    @classmethod
    def from_dict(cls, data: Any, source_dir: str | Path | None = None) -> Design:
        top = _mapping(
            data,
            "design",
            {"wing", "propulsion_unit"},
            {"name", "joints", "controller_weight", "aero_models", "catalog"},
        )
        wing_fields = {f.name for f in dataclasses.fields(WingGeometry)}
        wd = _mapping(top["wing"], "wing", {"chord", "aspect_ratio", "x"}, wing_fields)
        wing = WingGeometry(**wd)
        raw_joints = top.get("joints") or []
        if not isinstance(raw_joints, list):
            raise DesignError(f"joints must be a list, got {type(raw_joints).__name__}")
        if len(raw_joints) > MAX_JOINTS:
            raise DesignError(
                f"joints has {len(raw_joints)} entries; at most {MAX_JOINTS} per wing"
            )
        joints = []
        for i, j in enumerate(raw_joints):
            jd = _mapping(j, f"joints[{i}]", {"kind", "servomotor"}, set())
            for key in ("kind", "servomotor"):
                if not isinstance(jd[key], str):
                    raise DesignError(f"joints[{i}].{key} must be a string, got {jd[key]!r}")
            joints.append(JointSpec(jd["kind"], jd["servomotor"]))
        am = top.get("aero_models") or {}
        am = _mapping(am, "aero_models", set(), {"fuselage", "wing"})
        aero = AeroModels(
            _optional_path(am.get("fuselage"), "aero_models.fuselage"),
            _optional_path(am.get("wing"), "aero_models.wing"),
        )
        pu = top["propulsion_unit"]
        if not isinstance(pu, str):
            raise DesignError(f"propulsion_unit must be a string (catalog name), got {pu!r}")
        return cls(
            wing=wing,
            joints=tuple(joints),
            propulsion_unit=pu,
            controller_weight=top.get("controller_weight", 20.0),
            name=top.get("name", "design"),
            aero_models=aero,
            catalog=_optional_path(top.get("catalog"), "catalog"),
            source_dir=Path(source_dir) if source_dir is not None else None,
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "wing": {f.name: getattr(self.wing, f.name) for f in dataclasses.fields(WingGeometry)},
            "joints": [{"kind": j.kind, "servomotor": j.servomotor} for j in self.joints],
            "propulsion_unit": self.propulsion_unit,
            "controller_weight": self.controller_weight,
            "aero_models": {"fuselage": self.aero_models.fuselage, "wing": self.aero_models.wing},
            "catalog": self.catalog,
        }

    @classmethod
    def from_yaml(cls, path: str | Path) -> Design:
        path = Path(path)
        return cls.from_dict(read_design_file(path), source_dir=path.resolve().parent)

    def to_yaml(self, path: str | Path | None = None) -> str:
        text = yaml.safe_dump(self.to_dict(), sort_keys=False, allow_unicode=True)
        if path is not None:
            Path(path).write_text(text)
        return text

    @classmethod
    def from_urdf(cls, urdf_path: str | Path, toml_path: str | Path | None = None) -> Design:
        """A design from a URDF of the published family (see morphdrone.design.urdf)."""
        return cls(**urdf.design_fields_from_urdf(urdf_path, toml_path))

    def design_id(self) -> str:
        """Stable hash of the design (everything but its name and source directory)."""
        d = self.to_dict()
        del d["name"]

        def canon(v: Any) -> Any:
            if isinstance(v, float):
                return repr(v + 0.0)  # -0.0 -> 0.0
            if isinstance(v, dict):
                return {k: canon(x) for k, x in v.items()}
            if isinstance(v, list):
                return [canon(x) for x in v]
            return v

        blob = json.dumps(canon(d), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(blob.encode()).hexdigest()[:16]

    # ---- the co-design grid -----------------------------------------------------------------

    def off_grid(self) -> list[str]:
        """Messages for every parameter that is not on the paper's co-design grid."""
        problems = []
        for key, r in RANGES.items():
            v = getattr(self.wing, key)
            if not r.on_grid(v):
                problems.append(
                    f"wing.{key} = {v:g} is not on the grid {r.describe()} step {r.step:g}"
                )
        if self.wing.aspect_ratio < PAPER_ASPECT_RATIO_MIN - _TOL:
            problems.append(
                f"wing.aspect_ratio = {self.wing.aspect_ratio:g} is below the paper's "
                f"minimum {PAPER_ASPECT_RATIO_MIN:g}"
            )
        if not any(abs(self.controller_weight - c) < _TOL for c in CONTROLLER_WEIGHTS):
            problems.append(
                f"controller_weight = {self.controller_weight:g} is not one of "
                f"{', '.join(f'{c:g}' for c in CONTROLLER_WEIGHTS)}"
            )
        return problems

    def check_on_grid(self, paper_aspect_ratio: bool = False) -> None:
        """Raise DesignError unless the design is on the co-design grid (paper Table I steps;
        aspect ratio from 1.0 unless `paper_aspect_ratio`)."""
        problems = [p for p in self.off_grid() if paper_aspect_ratio or "paper's minimum" not in p]
        if problems:
            raise DesignError("; ".join(problems))

    # ---- models -----------------------------------------------------------------------------

    def mass_properties(self) -> massmod.MassProperties:
        """Total mass, COM and inertia about the COM in the base frame (zero joint positions),
        with each body's figures (in the base frame) in `bodies`."""
        return mass_properties(self)

    @property
    def variant(self) -> str:
        """The model variant's key (morphdrone.model.variants): "n<joints per wing>"."""
        return f"n{len(self.joints)}"

    def to_description(self, aero: str = "auto") -> ModelDescription:
        """The numeric multibody model. `aero`: "auto" (the design's or the shipped aero models;
        DesignError when a body has neither, unless its aero_models entry is "none"), "require"
        (the same, and "none" is an error too) or "zeros" (mass and kinematics only)."""
        return build_description(self, aero)

    def to_urdf(self, path: str | Path | None = None) -> str:
        return urdf.design_to_urdf(self, path)


# ---- bodies -----------------------------------------------------------------------------------


def mass_properties(design: Design) -> massmod.MassProperties:
    bodies: dict[str, Inertia] = {
        "fuselage": massmod.fuselage_inertia(),
        "propulsion_unit": massmod.propulsion_inertia(design.propulsion()),
    }
    for side in SIDES:
        root = design.wing.root_placement(side)
        per_link = link_bodies(design)
        for k, body in enumerate(per_link[:-1]):
            bodies[f"{side}_servo_{k}"] = massmod.transform(body, root)
        bodies[f"{side}_wing"] = massmod.transform(per_link[-1], root)
    total = massmod.combine(bodies.values())
    return massmod.MassProperties(total.mass, total.com, total.inertia, bodies)


AERO_MODES = ("auto", "require", "zeros")


def _zeros_model(reason: str) -> AeroModelCoefficients:
    return AeroModelCoefficients(np.zeros((6, _n_basis())), name=f"zeros ({reason})")


def missing_wing_model_message(aspect_ratio: float, available: list[float]) -> str:
    """What to do when no shipped wing model has the design's aspect ratio."""
    shipped = ", ".join(f"{a:g}" for a in available) or "none"
    ar = f"{aspect_ratio:g}"
    return (
        f"wing.aspect_ratio = {ar} has no shipped aerodynamic model (shipped aspect ratios: "
        f"{shipped}). Build one with `morphdrone aero build --body wing --aspect-ratio {ar} "
        f"-o DIR` and `morphdrone aero fit DIR/wing_ar{aspect_ratio:.1f}.csv --body wing "
        f"--aspect-ratio {ar} -o MODEL.yaml` (docs/aerodynamics.md), then give it as "
        f"`aero_models: {{wing: MODEL.yaml}}` in the design YAML or `--wing-aero MODEL.yaml`; "
        f"or choose a shipped aspect ratio. To fly without wing aerodynamics on purpose: "
        f"`aero_models: {{wing: none}}` or `--wing-aero none`"
    )


def _aero_model_for(
    body: str, aspect_ratio: float | None, path: Path | None, mode: str = "auto",
    disabled: bool = False,
) -> AeroModelCoefficients:  # fmt: skip
    """The fitted aero model of a body ('fuselage' or 'wing'): from `path` if given, else the
    shipped one for the aspect ratio (morphdrone.aero.models). A model that cannot be found or
    loaded is a DesignError that says how to make one; `disabled` (the design's aero_models entry
    is "none") gives zeros with a warning, an explicit opt-in. Mode "zeros" does not try (mass and
    kinematics only); "require" refuses `disabled` too."""
    if mode not in AERO_MODES:
        raise DesignError(f"aero mode {mode!r} is not one of {', '.join(AERO_MODES)}")
    if mode == "zeros" and (path is None or disabled):
        return _zeros_model(f"{body}: aero models not requested")
    if disabled:
        if mode == "require":
            raise DesignError(f"aero_models.{body} is 'none' but an aerodynamic model is required")
        # loud on purpose: results without a body's aerodynamics are not physical
        warnings.warn(
            f"flying without {body} aerodynamics (aero_models.{body}: none)", stacklevel=3
        )
        return _zeros_model(f"{body}: aero_models.{body} is none")
    if path is not None and not path.is_file():
        raise DesignError(f"aero_models.{body}: cannot read aero model file {path}")
    try:
        from morphdrone.aero import models as aero_models  # the aero work package's loader
    except ImportError as exc:
        raise DesignError(
            f"aero_models.{body}: morphdrone.aero.models (the model loader) is not available"
        ) from exc
    if path is not None:
        try:
            return aero_models.as_description(aero_models.load_model(path))
        except (OSError, ValueError) as exc:
            raise DesignError(f"aero_models.{body}: cannot load {path}: {exc}") from exc
    if body == "wing" and aspect_ratio is not None:
        available = aero_models.available_shipped()["wing"]
        if not any(abs(a - float(aspect_ratio)) < 1e-9 for a in available):
            raise DesignError(missing_wing_model_message(float(aspect_ratio), available))
    try:
        return aero_models.as_description(aero_models.load_shipped(body, aspect_ratio))
    except (OSError, ValueError) as exc:
        raise DesignError(f"aero_models.{body}: no shipped model: {exc}") from exc


def _n_basis() -> int:
    from morphdrone.aero.basis import N_BASIS

    return N_BASIS


def aero_bodies(design: Design, aero: str = "auto") -> list[AeroBody]:
    c, b = design.wing.chord, design.wing.span
    n = len(design.joints)
    files = design.aero_models
    off = files.disabled()
    fuselage_model = _aero_model_for(
        "fuselage", None, None if "fuselage" in off else design.resolve(files.fuselage), aero,
        disabled="fuselage" in off,
    )  # fmt: skip
    wing_model = _aero_model_for(
        "wing", design.wing.aspect_ratio, None if "wing" in off else design.resolve(files.wing),
        aero, disabled="wing" in off,
    )  # fmt: skip
    out = [
        AeroBody(
            name="fuselage",
            link="base",
            frame=Placement(FRD.copy(), np.array(massmod.FUSELAGE_COM)),
            area=FUSELAGE_AERO_AREA,
            chord=FUSELAGE_AERO_CHORD,
            span=FUSELAGE_AERO_SPAN,
            model=fuselage_model,
            alpha_limits=ALPHA_LIMITS,
            beta_limits=FUSELAGE_BETA_LIMITS,
        )
    ]
    centroid = massmod.wing_centroid(c, b)
    for side in SIDES:
        # FRD axes of the wing: the right link frame is FLU-like, the left one already FRD-like
        local = Placement(FRD.copy() if side == "right" else np.eye(3), centroid.copy())
        if n == 0:
            local = _compose(design.wing.root_placement(side), local)
        out.append(
            AeroBody(
                name=f"{side}_wing",
                link=f"{side}_wing" if n else "base",
                frame=local,
                area=c * b,
                chord=c,
                span=b,
                model=wing_model,
                alpha_limits=ALPHA_LIMITS,
                beta_limits=WING_BETA_LIMITS,
            )
        )
    return out


def _compose(a: Placement, b: Placement) -> Placement:
    """Frame b given in frame a, expressed in a's parent."""
    return Placement(a.rotation @ b.rotation, a.rotation @ b.translation + a.translation)


def build_description(design: Design, aero: str = "auto") -> ModelDescription:
    servos = design.servomotors()
    n = len(servos)
    per_link = link_bodies(design)
    base_parts = [
        massmod.fuselage_inertia(),
        massmod.propulsion_inertia(design.propulsion()),
    ]
    wings = []
    for side in SIDES:
        root = design.wing.root_placement(side)
        base_parts.append(massmod.transform(per_link[0], root))
        joints = []
        for k, (spec, servo) in enumerate(zip(design.joints, servos, strict=True)):
            model = servo.to_model()
            joints.append(
                Joint(
                    name=joint_name(k, spec.kind, side),
                    kind=spec.kind,
                    axis=np.array(JOINT_AXES[side][spec.kind]),
                    placement=root if k == 0 else Placement(),
                    child_inertia=per_link[k + 1],
                    servomotor=model,
                    position_limits=(-JOINT_POSITION_LIMIT, JOINT_POSITION_LIMIT),
                    acceleration_limit=JOINT_ACCELERATION_LIMIT,
                    torque_rate_limit=TORQUE_RATE_FACTOR * model.torque_limit,
                )
            )
        points = wing_collision_points(design)
        if n == 0:
            points = points @ root.rotation.T + root.translation
        wings.append(Wing(side=side, joints=joints, collision_points=points))
    unit = design.propulsion()
    return ModelDescription(
        name=design.name,
        base_inertia=massmod.combine(base_parts),
        wings=wings,
        aero_bodies=aero_bodies(design, aero),
        propulsion=Propulsion(
            frame=Placement(),
            thrust_limit=unit.thrust_limit,
            thrust_rate_limit=THRUST_RATE_FACTOR * unit.thrust_limit,
            power_coefficients=tuple(unit.power_coefficients),
            torque_thrust_ratio=unit.torque_thrust_ratio,
            mass=unit.mass,
        ),
        base_collision_points=base_collision_points(),
        controller_weight=design.controller_weight,
    )


def forward_kinematics(design: Design, side: str, q: list[float] | np.ndarray) -> Placement:
    """Pose of a wing's last link in the base frame for the joint positions q of that wing."""
    root = design.wing.root_placement(side)
    R = root.rotation.copy()
    for spec, angle in zip(design.joints, q, strict=True):
        R = R @ axis_rotation(np.array(JOINT_AXES[side][spec.kind]), float(angle))
    return Placement(R, root.translation.copy())


# ---- example designs shipped with the package -------------------------------------------------

_EXAMPLES = ("data", "examples")


def example_names() -> list[str]:
    root = resources.files("morphdrone.design").joinpath(*_EXAMPLES)
    return sorted(e.name[: -len(".yaml")] for e in root.iterdir() if e.name.endswith(".yaml"))


def read_design_file(path: Path) -> Any:
    """The YAML content of a design file, or a DesignError naming the file and the problem."""
    try:
        return yaml.safe_load(path.read_text())
    except OSError as exc:
        raise DesignError(f"design file {path}: cannot read ({exc.strerror})") from exc
    except yaml.YAMLError as exc:
        raise DesignError(f"design file {path}: not valid YAML ({exc})") from exc


def load_example(name: str) -> Design:
    """One of the example designs (see `example_names()`)."""
    if name not in example_names():
        raise DesignError(f"example {name!r} unknown (known: {', '.join(example_names())})")
    entry = resources.files("morphdrone.design").joinpath(*_EXAMPLES, f"{name}.yaml")
    return Design.from_dict(yaml.safe_load(entry.read_text()))
