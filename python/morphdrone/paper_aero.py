"""Fly designs with the paper's aerodynamic tables instead of morphdrone's models.

The paper's published data have one CSV table per body, in the paper's conventions:

- `fuselage_<airfoils>.csv` (e.g. fuselage_naca0014_tail0009.csv): the fuselage;
- `wing_<airfoil>_ar<AR>.csv` (e.g. wing_naca0009_ar2.5.csv): one wing of aspect ratio AR;
  columns alpha_deg, beta_deg, reynolds, CD, CL, CY, Cl, Cm, Cn for both;
- `fixed_wing_<name>.csv` (fixed_wing_bix3.csv): a whole fixed-wing airframe with its control
  surfaces; columns alpha_deg, beta_deg, airspeed, aileron_deg, rudder_deg, elevator_deg and the
  six coefficients.

`PaperTables(folder)` reads such a folder; `with_paper_aero(design, tables, cache)` returns the
design flying with the tables, fitted by morphdrone's own identification (aero.fit on the table
converted by aero.conventions.from_paper, or aero.fixed_wing.fit for an airframe). Fitted models
are cached in `cache` under names that carry the table's SHA-256, so a changed table is fitted
again and flies as another design id. The package ships none of these tables.
"""

from __future__ import annotations

import dataclasses
import hashlib
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .model.variants import variant_of

COEFFICIENT_COLUMNS = ("CD", "CL", "CY", "Cl", "Cm", "Cn")
BODY_COLUMNS = ("alpha_deg", "beta_deg", "reynolds", *COEFFICIENT_COLUMNS)
AIRFRAME_COLUMNS = ("alpha_deg", "beta_deg", "airspeed", "aileron_deg", "rudder_deg",
                    "elevator_deg", *COEFFICIENT_COLUMNS)  # fmt: skip
PATTERNS = ("fuselage_<airfoils>.csv", "wing_<airfoil>_ar<AR>.csv", "fixed_wing_<design>.csv")

# The published bix3 table's reference values, facts of the published bix3.toml (chord 0.185 m,
# wing area 0.276 m^2, span 1.55 m) and bix3.urdf (aerodynamic frame at (-0.32, 0, -0.02) in its
# FRD fuselage frame, i.e. (-0.32, 0, 0.02) in our FLU base). Its coefficients mean something only
# with these.
PUBLISHED_AIRFRAME_REFERENCE: dict[str, dict[str, Any]] = {
    "bix3": {"area": 0.276, "chord": 0.185, "span": 1.55, "point": [-0.32, 0.0, 0.02]},
}

_WING = re.compile(r"^wing_(?P<airfoil>[A-Za-z0-9]+)_ar(?P<ar>[0-9]+(?:\.[0-9]+)?)\.csv$")
_FUSELAGE = re.compile(r"^fuselage_[A-Za-z0-9_]+\.csv$")
_AIRFRAME = re.compile(r"^fixed_wing_(?P<name>[A-Za-z0-9_.-]+)\.csv$")


class PaperAeroError(ValueError):
    """A folder of the paper's tables that cannot serve the designs asked for."""


def sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


@dataclass
class PaperTables:
    """The tables found in a folder, by body: the fuselage table, the wing tables by aspect
    ratio, the airframe tables by design name."""

    folder: Path
    fuselage: Path | None
    wings: dict[float, Path]
    airframes: dict[str, Path]

    @classmethod
    def read(cls, folder: str | Path) -> PaperTables:
        root = Path(folder)
        if not root.is_dir():
            raise PaperAeroError(f"--paper-aero {folder}: no such folder")
        fuselages, wings, airframes = [], {}, {}
        for p in sorted(root.glob("*.csv")):
            if _FUSELAGE.match(p.name):
                fuselages.append(p)
            elif m := _WING.match(p.name):
                ar = float(m["ar"])
                if ar in wings:
                    raise PaperAeroError(f"--paper-aero {folder}: two wing tables for aspect "
                                         f"ratio {ar:g} ({wings[ar].name}, {p.name}); keep "
                                         "one")  # fmt: skip
                wings[ar] = p
            elif m := _AIRFRAME.match(p.name):
                airframes[m["name"]] = p
        if len(fuselages) > 1:
            raise PaperAeroError(f"--paper-aero {folder}: {len(fuselages)} fuselage tables "
                                 f"({', '.join(p.name for p in fuselages)}); keep one")  # fmt: skip
        if not (fuselages or wings or airframes):
            raise PaperAeroError(f"--paper-aero {folder}: no table of the paper's format (allowed "
                                 f"names: {', '.join(PATTERNS)})")  # fmt: skip
        return cls(root, fuselages[0] if fuselages else None, wings, airframes)

    def files(self) -> list[Path]:
        out = [self.fuselage] if self.fuselage else []
        return out + [self.wings[a] for a in sorted(self.wings)] + list(self.airframes.values())

    def needed(self, design: Any) -> list[Path]:
        """The tables `design` flies with; PaperAeroError names what is missing."""
        name = getattr(design, "name", "?")
        if not variant_of(design).morphing_wings:
            if name not in self.airframes:
                have = ", ".join(p.name for p in self.airframes.values()) or "none"
                raise PaperAeroError(
                    f"--paper-aero {self.folder}: fixed-wing design {name!r} needs "
                    f"fixed_wing_{name}.csv (airframe tables there: {have})"
                )
            if name not in PUBLISHED_AIRFRAME_REFERENCE:
                raise PaperAeroError(
                    f"fixed_wing_{name}.csv: the reference area, chord and point of the table "
                    f"are known for {', '.join(PUBLISHED_AIRFRAME_REFERENCE)} only"
                )
            return [self.airframes[name]]
        ar = float(design.wing.aspect_ratio)
        wing = next((p for a, p in self.wings.items() if abs(a - ar) < 1e-9), None)
        missing = []
        if self.fuselage is None:
            missing.append("a fuselage table (fuselage_<airfoils>.csv)")
        if wing is None:
            have = ", ".join(f"{a:g}" for a in sorted(self.wings)) or "none"
            missing.append(f"a wing table for aspect ratio {ar:g} (wing_<airfoil>_ar{ar:.1f}.csv;"
                           f" aspect ratios there: {have})")  # fmt: skip
        if missing:
            raise PaperAeroError(f"--paper-aero {self.folder}: design {name!r} needs "
                                 + " and ".join(missing))  # fmt: skip
        return [self.fuselage, wing]  # type: ignore[list-item]


def _read_table(path: Path, columns: tuple[str, ...]) -> Any:
    import pandas as pd

    try:
        df = pd.read_csv(path)
    except (OSError, ValueError) as exc:
        raise PaperAeroError(f"{path}: cannot read as CSV ({exc})") from exc
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise PaperAeroError(f"{path.name}: not the paper's table format: missing column(s) "
                             f"{', '.join(missing)}; expected {', '.join(columns)}")  # fmt: skip
    if df.empty or df[list(columns)].isna().any().any():
        raise PaperAeroError(f"{path.name}: empty or with missing values in {', '.join(columns)}")
    return df


def _cached(cache: Path, table: Path) -> Path:
    # The name says "fitted from the paper's table with this hash": aero_source reads it back.
    return cache / f"{table.stem}.paper-{sha256(table)[:12]}.yaml"


def fit_body_table(table: Path, cache: Path, body: str, aspect_ratio: float | None) -> Path:
    """The fitted model file of a fuselage or wing table (fitted once, then read from cache)."""
    from .aero import fit_database
    from .aero.conventions import from_paper

    out = _cached(cache, table)
    if out.is_file():
        return out
    df = _read_table(table, BODY_COLUMNS)
    model = fit_database(from_paper(df), body=body, aspect_ratio=aspect_ratio,
                         source_info={"database": f"{table.name} (the paper's table)",
                                      "sha256": sha256(table)})  # fmt: skip
    cache.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".tmp")
    model.to_yaml(tmp)
    tmp.replace(out)  # whole or absent: a killed fit leaves no half file
    return out


def fit_airframe_table(table: Path, cache: Path, name: str) -> Path:
    """The fitted fixed-wing model file of an airframe table (cached like fit_body_table)."""
    import pandas as pd

    from .aero.conventions import MU_SEA_LEVEL, PAPER_SIGN, RHO_SEA_LEVEL
    from .aero.fixed_wing import fit

    out = _cached(cache, table)
    if out.is_file():
        return out
    df = _read_table(table, AIRFRAME_COLUMNS)
    ref = PUBLISHED_AIRFRAME_REFERENCE[name]
    # Their beta and aileron are minus ours; their C_l, C_n change sign (aero.compare_fixed_wing).
    ours = pd.DataFrame({
        "alpha": df["alpha_deg"].astype(float),
        "beta": -df["beta_deg"].astype(float) + 0.0,
        "reynolds": RHO_SEA_LEVEL * df["airspeed"].astype(float) * ref["chord"] / MU_SEA_LEVEL,
        "aileron": -df["aileron_deg"].astype(float) + 0.0,
        "elevator": df["elevator_deg"].astype(float),
        "rudder": df["rudder_deg"].astype(float),
    })  # fmt: skip
    for k in COEFFICIENT_COLUMNS:
        ours[k] = PAPER_SIGN[k] * df[k].astype(float)
    try:
        model = fit(ours, name=f"{name} (the paper's table {table.name})", reference=dict(ref))
    except ValueError as exc:
        raise PaperAeroError(f"{table.name}: cannot identify a model: {exc}") from exc
    cache.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".tmp")
    model.to_yaml(tmp)
    tmp.replace(out)
    return out


@dataclass(frozen=True)
class TableFixedWing:
    """A fixed-wing design flying with an airframe model that has its own reference area, chord
    and point (a published table's), which FixedWingDesign's own model file may not have.

    Everything but the airframe's aerodynamic body is the base design's. Its id is the base
    design's id combined with the model file's name (which carries the table's hash)."""

    base: Any
    model_file: str  # absolute path of the fitted FixedWingAeroModel YAML
    table: str  # the table's file name
    table_sha256: str

    @property
    def variant(self) -> str:
        """The model variant's key (morphdrone.model.variants): the base design's."""
        return self.base.variant

    @property
    def name(self) -> str:
        return self.base.name

    def design_id(self) -> str:
        blob = f"{self.base.design_id()}|paper table|{Path(self.model_file).name}"
        return hashlib.sha256(blob.encode()).hexdigest()[:16]

    def to_yaml(self, path: str | Path | None = None) -> str:
        # The base design (what `report` redraws), headed by the aerodynamics it flew with.
        head = (f"# aerodynamics: the paper's table {self.table} (sha256 {self.table_sha256}), "
                f"fitted into {Path(self.model_file).name}\n")  # fmt: skip
        text = head + self.base.to_yaml()
        if path is not None:
            Path(path).write_text(text)
        return text

    def to_description(self, aero: str = "auto") -> Any:
        import copy

        import numpy as np

        from .aero.fixed_wing import FixedWingAeroModel
        from .model.fixed_wing import ControlAeroModelCoefficients

        desc = self.base.to_description(aero="zeros")
        if aero == "zeros":
            return desc
        fm = FixedWingAeroModel.from_yaml(self.model_file)
        top = max(abs(x) for x in fm.deflection_limits_deg)
        if self.base.deflection_limit_deg > top + 1e-9:
            raise PaperAeroError(f"{self.table}: deflections up to +-{top:g} deg, the design's "
                                 f"limit is {self.base.deflection_limit_deg:g} deg")  # fmt: skip
        i = next(k for k, b in enumerate(desc.aero_bodies) if b.name == "airframe")
        body = copy.deepcopy(desc.aero_bodies[i])
        body.model = ControlAeroModelCoefficients(fm.clean.coefficient_matrix(), fm.clean.body,
                                                  fm.control_matrix())  # fmt: skip
        body.area, body.chord = float(fm.reference["area"]), float(fm.reference["chord"])
        body.span = float(fm.reference.get("span", body.span))
        body.frame.translation = np.asarray(fm.reference["point"], dtype=float)
        desc.aero_bodies[i] = body
        return desc


def with_paper_aero(design: Any, tables: PaperTables, cache: str | Path) -> Any:
    """`design` flying with the paper's tables, fitted into the folder `cache`. A morphing
    design refers to the models relative to the cache's parent folder (its source_dir)."""
    from .design import AeroModels

    cache = Path(cache).resolve()
    needed = tables.needed(design)
    if not variant_of(design).morphing_wings:
        (table,) = needed
        model = fit_airframe_table(table, cache, design.name)
        return TableFixedWing(design, str(model), table.name, sha256(table))
    fuselage, wing = needed
    # Paths relative to the cache's parent (the run folder), so that the design id does not
    # change when the run folder moves; the user's catalog, if relative, is made absolute.
    rel = lambda p: f"{cache.name}/{p.name}"  # noqa: E731
    models = AeroModels(
        fuselage=rel(fit_body_table(fuselage, cache, "fuselage", None)),
        wing=rel(fit_body_table(wing, cache, "wing", float(design.wing.aspect_ratio))),
    )
    catalog = design.catalog
    if catalog is not None:
        catalog = str(Path(design.resolve(catalog)).resolve())
    return dataclasses.replace(design, aero_models=models, catalog=catalog,
                               source_dir=cache.parent)  # fmt: skip


CACHE_DIR = "paper_aero"  # the cache's folder name inside a run folder
NO_AERO = "none"  # aero_models entry of a body flown without aerodynamics (cli.NO_AERO)
_CACHED = re.compile(r"^.+\.paper-[0-9a-f]{12}\.yaml$")
_TABLE_HEAD = "# aerodynamics: the paper's table "


def _file_source(path: str | None) -> str:
    if path is None:
        return "morphdrone models"
    if path == NO_AERO:
        return "no aerodynamics"
    return "paper tables" if _CACHED.match(Path(path).name) else "model files"


def aero_source(design_yaml: str | None) -> str:
    """Which aerodynamics a design flew with, from its YAML in a store: "paper tables",
    "morphdrone models" (the shipped ones), "model files" (the user's), or "unknown"."""
    import yaml

    if not design_yaml:
        return "unknown"
    if design_yaml.startswith(_TABLE_HEAD):
        return "paper tables"
    try:
        data = yaml.safe_load(design_yaml) or {}
    except yaml.YAMLError:
        return "unknown"
    if data.get("kind") == "fixed_wing":
        return _file_source(data.get("aero_model"))
    models = data.get("aero_models") or {}
    kinds = {_file_source(models.get(b)) for b in ("fuselage", "wing")}
    return kinds.pop() if len(kinds) == 1 else "mixed: " + ", ".join(sorted(kinds))


def aero_record(design: Any) -> dict[str, Any]:
    """Which aerodynamics `design` flies with, for the run folder: its `source` (as
    aero_source) and, per body, the model file (or the table) with its SHA-256."""
    from importlib import resources

    def entry(path: Path | None, body: str) -> dict[str, str]:
        if path is None:  # shipped
            from .aero.models import shipped_name
            from .design.fixed_wing import SHIPPED_AERO

            if body == "airframe":
                name = SHIPPED_AERO.get(design.name, "?")
            else:
                name = shipped_name(body, None if body == "fuselage" else design.wing.aspect_ratio)
            ref = resources.files("morphdrone.aero.data").joinpath(name)
            return {"file": name, "shipped": "yes",
                    "sha256": hashlib.sha256(ref.read_bytes()).hexdigest() if ref.is_file()
                    else "missing"}  # fmt: skip
        return {"file": path.name, "sha256": sha256(path) if path.is_file() else "missing"}

    if isinstance(design, TableFixedWing):
        return {"source": "paper tables",
                "airframe": {"table": design.table, "sha256": design.table_sha256,
                             "file": Path(design.model_file).name}}  # fmt: skip
    out: dict[str, Any] = {"source": aero_source(design.to_yaml())}
    if not variant_of(design).morphing_wings:
        path = None
        if design.aero_model is not None:
            path = Path(design.aero_model)
            if not path.is_absolute() and design.source_dir is not None:
                path = Path(design.source_dir) / path
        out["airframe"] = entry(path, "airframe")
        return out
    for body in ("fuselage", "wing"):
        given = getattr(design.aero_models, body)
        out[body] = ({"file": NO_AERO} if given == NO_AERO else
                     entry(design.resolve(given), body))  # fmt: skip
    return out
