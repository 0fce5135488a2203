"""The design space of the co-design and its chromosome (paper IV and Table I).

A chromosome is a list of integer gene values, each an index into that gene's list of allowed
values, so mutation and crossover never leave the grid:

    0 x  1 z  2 roll  3 pitch  4 yaw  5 chord  6 aspect_ratio      (wing; y is fixed at 0.05 m)
    7 + 2k  kind of joint slot k (fixed, dihedral, sweep, twist)   k = 0 .. joint_slots - 1
    8 + 2k  servomotor of joint slot k (index into the allowed servomotors)
    then    propulsion unit (index into the allowed units), controller weight psi (index)

Canonical form: the non-fixed joints keep their order at the front of the chain, the fixed slots
go to the end with their servo gene 0. Two chromosomes decode to the same drone exactly when their
canonical forms are equal, so the canonical chromosome (or the design id) keys duplicates.

Off the grid: a design refined by gradient (`morphdrone.refine`, the co-design's `refine`
setting) has wing values between the grid's. Its chromosome holds the nearest grid index of each
(`snap`), and the exact values travel beside it as `offgrid` {gene name: value}, which `decode`
puts in place of the grid values. The key of duplicates is then the design id.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

from morphdrone.design import (
    CONTROLLER_WEIGHTS,
    RANGES,
    Design,
    DesignError,
    JointSpec,
    WingGeometry,
    propulsion_catalog,
    servomotor_catalog,
)
from morphdrone.design.errors import CatalogError

WING_GENES = ("x", "z", "roll", "pitch", "yaw", "chord", "aspect_ratio")
JOINT_KIND_CHOICES = ("fixed", "dihedral", "sweep", "twist")
FIXED = "fixed"
MAX_JOINT_SLOTS = 3
EMPTY: Mapping[str, float] = MappingProxyType({})  # no gene off the grid
# Crossover cuts only between these groups (a wing position is never half from each parent).
WING_GROUPS = (
    ("wing_position", ("x", "z")),
    ("wing_orientation", ("roll", "pitch", "yaw")),
    ("wing_size", ("chord", "aspect_ratio")),
)
PAPER_GRID: dict[str, tuple[float, float, float]] = {
    # paper Table I; aspect ratio 2..5 (our Design also accepts 1.0 and 1.5)
    "x": (-0.4, -0.1, 0.05),
    "z": (-0.03, 0.03, 0.01),
    "roll": (-10.0, 10.0, 2.0),
    "pitch": (-10.0, 10.0, 2.0),
    "yaw": (-10.0, 10.0, 2.0),
    "chord": (0.1, 0.4, 0.05),
    "aspect_ratio": (2.0, 5.0, 0.5),
}


class CodesignError(ValueError):
    """A bad run file or design space; the message names the field and what is allowed."""


def grid(lo: float, hi: float, step: float) -> tuple[float, ...]:
    """lo, lo + step, ..., hi, rounded so that equal designs hash equally (0.1 + 0.05 * 3)."""
    n = round((hi - lo) / step)
    return tuple(round(lo + k * step, 10) + 0.0 for k in range(n + 1))


def _num(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise CodesignError(f"{where} must be a number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise CodesignError(f"{where} must be finite, got {value!r}")
    return x


def parse_values(spec: Any, where: str) -> tuple[float, ...]:
    """A gene's values from {min, max, step}, a list of numbers, or one number."""
    if isinstance(spec, dict):
        unknown = sorted(set(spec) - {"min", "max", "step"})
        if unknown or not {"min", "max"} <= set(spec):
            raise CodesignError(
                f"{where} must be {{min, max, step}}, a list of values or one number; "
                f"got keys {sorted(spec)}"
            )
        lo, hi = _num(spec["min"], f"{where}.min"), _num(spec["max"], f"{where}.max")
        if lo > hi:
            raise CodesignError(f"{where} is empty: min {lo:g} > max {hi:g}")
        if lo == hi:
            return (lo,)
        if "step" not in spec:
            raise CodesignError(f"{where}.step is missing (min < max needs a step > 0)")
        step = _num(spec["step"], f"{where}.step")
        if step <= 0:
            raise CodesignError(f"{where}.step must be > 0, got {step:g}")
        n = (hi - lo) / step
        if abs(n - round(n)) > 1e-6:
            raise CodesignError(
                f"{where}: (max - min) / step = {n:g} is not an integer (min {lo:g}, "
                f"max {hi:g}, step {step:g})"
            )
        return grid(lo, hi, step)
    if isinstance(spec, (list, tuple)):
        if not spec:
            raise CodesignError(f"{where} is empty: give at least one value")
        vals = tuple(round(_num(v, f"{where}[{i}]"), 10) + 0.0 for i, v in enumerate(spec))
        if len(set(vals)) != len(vals):
            raise CodesignError(f"{where} lists a value twice: {list(vals)}")
        return vals
    return (round(_num(spec, where), 10) + 0.0,)


@dataclass(frozen=True)
class Gene:
    name: str
    size: int  # number of allowed values; the gene holds an index in [0, size)
    group: str


@dataclass(frozen=True)
class DesignSpace:
    """Allowed values of every gene. Build with `DesignSpace.from_dict` (validated)."""

    wing: dict[str, tuple[float, ...]]
    joint_kinds: tuple[str, ...] = JOINT_KIND_CHOICES
    joint_slots: int = MAX_JOINT_SLOTS
    servomotors: tuple[str, ...] = ()
    propulsion_units: tuple[str, ...] = ()
    controller_weights: tuple[float, ...] = CONTROLLER_WEIGHTS
    catalog: str | None = None  # user catalog file (extends the shipped catalogs)
    source_dir: Path | None = dataclasses.field(default=None, compare=False, repr=False)

    # ---- construction -----------------------------------------------------------------------

    @classmethod
    def paper(cls) -> DesignSpace:
        return cls.from_dict({})

    @classmethod
    def from_dict(cls, data: Any, source_dir: Path | None = None) -> DesignSpace:
        """The design space of a run file's `design_space` mapping; missing keys take the paper's
        values (Table I, all 4 joint kinds, 3 slots, every catalog entry, psi in
        {1, 5, 10, 20, 50, 75, 100})."""
        where = "design_space"
        data = {} if data is None else data
        if not isinstance(data, dict):
            raise CodesignError(f"{where} must be a mapping, got {type(data).__name__}")
        allowed = {
            *WING_GENES,
            "joint_kinds",
            "joint_slots",
            "servomotors",
            "propulsion_units",
            "controller_weights",
            "catalog",
        }
        unknown = sorted(set(map(str, data)) - allowed)
        if unknown:
            raise CodesignError(
                f"unknown key(s) {', '.join(f'{where}.{k}' for k in unknown)} "
                f"(allowed: {', '.join(sorted(allowed))})"
            )
        wing: dict[str, tuple[float, ...]] = {}
        for name in WING_GENES:
            lo, hi, step = PAPER_GRID[name]
            spec = data.get(name, {"min": lo, "max": hi, "step": step})
            vals = parse_values(spec, f"{where}.{name}")
            r = RANGES[name]
            bad = [v for v in vals if not r.contains(v)]
            if bad:
                raise CodesignError(
                    f"{where}.{name}: {bad[0]:g} is outside the allowed range {r.describe()}"
                )
            wing[name] = vals
        _check_wing_models(wing["aspect_ratio"], f"{where}.aspect_ratio")
        kinds = choices(
            data.get("joint_kinds", list(JOINT_KIND_CHOICES)), JOINT_KIND_CHOICES,
            f"{where}.joint_kinds", "kind",
        )  # fmt: skip
        slots = data.get("joint_slots", MAX_JOINT_SLOTS)
        if isinstance(slots, bool) or not isinstance(slots, int) or not 0 <= slots <= 3:
            raise CodesignError(f"{where}.joint_slots must be an integer 0..3, got {slots!r}")
        catalog = data.get("catalog")
        if catalog is not None and not isinstance(catalog, str):
            raise CodesignError(f"{where}.catalog must be a file path or null, got {catalog!r}")
        if catalog is not None:
            p = Path(catalog).expanduser()
            if not p.is_absolute() and source_dir is not None:
                p = Path(source_dir) / p
            if not p.is_file():
                raise CodesignError(f"{where}.catalog: no such file {p}")
            catalog = str(p.resolve())
        try:
            servo_cat = servomotor_catalog(catalog)
            prop_cat = propulsion_catalog(catalog)
        except CatalogError as exc:
            raise CodesignError(f"{where}.catalog: {exc}") from exc
        servos = _names(
            data.get("servomotors", "all"), list(servo_cat), f"{where}.servomotors", "servomotor"
        )
        units = _names(
            data.get("propulsion_units", "all"),
            list(prop_cat),
            f"{where}.propulsion_units",
            "propulsion unit",
        )
        needs_servo = slots > 0 and any(k != FIXED for k in kinds)
        if needs_servo and not servos:
            raise CodesignError(
                f"{where}.servomotors is empty but joints can be {', '.join(kinds)}: give at "
                f"least one of {', '.join(servo_cat)}"
            )
        if not units:
            raise CodesignError(
                f"{where}.propulsion_units is empty: give at least one of {', '.join(prop_cat)}"
            )
        psis = parse_values(
            data.get("controller_weights", list(CONTROLLER_WEIGHTS)), f"{where}.controller_weights"
        )
        for i, w in enumerate(psis):
            if w <= 0:
                raise CodesignError(f"{where}.controller_weights[{i}] = {w:g} must be > 0")
        return cls(
            wing=wing,
            joint_kinds=tuple(kinds),
            joint_slots=slots,
            servomotors=tuple(servos),
            propulsion_units=tuple(units),
            controller_weights=psis,
            catalog=catalog,
        )

    def to_dict(self) -> dict[str, Any]:
        """Explicit lists of values (round-trips through from_dict)."""
        out: dict[str, Any] = {k: list(v) for k, v in self.wing.items()}
        out.update(
            joint_kinds=list(self.joint_kinds),
            joint_slots=self.joint_slots,
            servomotors=list(self.servomotors),
            propulsion_units=list(self.propulsion_units),
            controller_weights=list(self.controller_weights),
            catalog=self.catalog,
        )
        return out

    # ---- genes ------------------------------------------------------------------------------

    @property
    def genes(self) -> list[Gene]:
        out: list[Gene] = []
        for group, names in WING_GROUPS:
            out += [Gene(n, len(self.wing[n]), group) for n in names]
        for k in range(self.joint_slots):
            out.append(Gene(f"joint_{k + 1}_kind", len(self.joint_kinds), f"joint_{k + 1}"))
            out.append(
                Gene(f"joint_{k + 1}_servomotor", max(1, len(self.servomotors)), f"joint_{k + 1}")
            )
        out.append(Gene("propulsion_unit", len(self.propulsion_units), "propulsion"))
        out.append(Gene("controller_weight", len(self.controller_weights), "controller"))
        return out

    @property
    def n_genes(self) -> int:
        return len(WING_GENES) + 2 * self.joint_slots + 2

    @property
    def upper(self) -> list[int]:
        """Largest index of every gene (for uniform integer mutation)."""
        return [g.size - 1 for g in self.genes]

    @property
    def cut_points(self) -> list[int]:
        """Gene indices where a new group starts (single-point crossover cuts there)."""
        gs = self.genes
        return [i for i in range(1, len(gs)) if gs[i].group != gs[i - 1].group]

    @property
    def size(self) -> int:
        """Number of distinct drones (canonical chromosomes)."""
        n = math.prod(len(v) for v in self.wing.values())
        n *= len(self.propulsion_units) * len(self.controller_weights)
        movable = [k for k in self.joint_kinds if k != FIXED]
        per = len(movable) * max(1, len(self.servomotors))
        has_fixed = FIXED in self.joint_kinds
        chains = (
            sum(per**j for j in range(self.joint_slots + 1)) if has_fixed else per**self.joint_slots
        )
        return n * chains

    def _fixed_index(self) -> int | None:
        return self.joint_kinds.index(FIXED) if FIXED in self.joint_kinds else None

    def check(self, chromosome: Sequence[int]) -> None:
        if len(chromosome) != self.n_genes:
            raise CodesignError(
                f"chromosome has {len(chromosome)} genes, this design space has {self.n_genes}"
            )
        for g, v in zip(self.genes, chromosome, strict=True):
            if not (isinstance(v, int) and 0 <= v < g.size):
                raise CodesignError(f"gene {g.name} = {v!r} is not an index in [0, {g.size})")

    def canonical(self, chromosome: Sequence[int]) -> list[int]:
        """Fixed joints moved to the end of the chain (order of the others kept), their servo
        gene 0."""
        c = [int(v) for v in chromosome]
        self.check(c)
        fixed = self._fixed_index()
        if fixed is None or self.joint_slots == 0:
            return c
        w = len(WING_GENES)
        slots = [(c[w + 2 * k], c[w + 2 * k + 1]) for k in range(self.joint_slots)]
        active = [s for s in slots if s[0] != fixed]
        slots = active + [(fixed, 0)] * (self.joint_slots - len(active))
        for k, (kind, servo) in enumerate(slots):
            c[w + 2 * k], c[w + 2 * k + 1] = kind, servo
        return c

    def canonicalize(self, chromosome: list[int]) -> None:
        """In place (DEAP individuals are lists with attributes)."""
        chromosome[:] = self.canonical(chromosome)

    def snap(self, name: str, value: float) -> int:
        """The index of the grid value of wing gene `name` nearest to `value`."""
        values = self.wing[name]
        return min(range(len(values)), key=lambda i: (abs(values[i] - value), i))

    def check_offgrid(self, offgrid: Mapping[str, float]) -> None:
        for name, value in offgrid.items():
            if name not in WING_GENES:
                raise CodesignError(
                    f"off-grid gene {name!r}: only wing genes ({', '.join(WING_GENES)}) can "
                    "leave the grid"
                )
            r = RANGES[name]
            if not (isinstance(value, float) and r.contains(value)):
                raise CodesignError(
                    f"off-grid {name} = {value!r} is outside the allowed range {r.describe()}"
                )

    def decode(self, chromosome: Sequence[int], offgrid: Mapping[str, float] = EMPTY) -> Design:
        """The drone of a chromosome, with the wing values of `offgrid` in place of the grid's,
        named after its design id."""
        c = self.canonical(chromosome)
        self.check_offgrid(offgrid)
        values = {n: offgrid.get(n, self.wing[n][c[i]]) for i, n in enumerate(WING_GENES)}
        w = len(WING_GENES)
        joints = []
        for k in range(self.joint_slots):
            kind = self.joint_kinds[c[w + 2 * k]]
            if kind != FIXED:
                joints.append(JointSpec(kind, self.servomotors[c[w + 2 * k + 1]]))
        tail = w + 2 * self.joint_slots
        try:
            design = Design(
                wing=WingGeometry(**values),
                joints=tuple(joints),
                propulsion_unit=self.propulsion_units[c[tail]],
                controller_weight=self.controller_weights[c[tail + 1]],
                name="codesign",
                catalog=self.catalog,
            )
        except DesignError as exc:  # cannot happen for a validated space; say where if it does
            raise CodesignError(f"chromosome {c}: {exc}") from exc
        return dataclasses.replace(design, name=f"cd_{design.design_id()}")

    def encode(self, design: Design) -> list[int]:
        """The canonical chromosome of a design (e.g. a shipped example); CodesignError naming
        the first parameter that is not in this design space."""

        def index(values: Sequence[Any], value: Any, what: str) -> int:
            for i, v in enumerate(values):
                if v == value or (isinstance(v, float) and abs(v - value) < 1e-9):
                    return i
            raise CodesignError(f"{what} = {value!r} is not in the design space ({list(values)})")

        c = [index(self.wing[n], getattr(design.wing, n), f"wing.{n}") for n in WING_GENES]
        if len(design.joints) > self.joint_slots:
            raise CodesignError(
                f"design has {len(design.joints)} joints, the design space {self.joint_slots} slots"
            )
        for j in design.joints:
            c += [index(self.joint_kinds, j.kind, "joint kind"),
                  index(self.servomotors, j.servomotor, "servomotor")]  # fmt: skip
        for _ in range(self.joint_slots - len(design.joints)):
            c += [index(self.joint_kinds, FIXED, "joint kind"), 0]
        c.append(index(self.propulsion_units, design.propulsion_unit, "propulsion_unit"))
        c.append(index(self.controller_weights, design.controller_weight, "controller_weight"))
        return self.canonical(c)

    def describe(
        self, chromosome: Sequence[int], offgrid: Mapping[str, float] = EMPTY
    ) -> dict[str, Any]:
        """Readable gene values (for the CSV of the front)."""
        d = self.decode(chromosome, offgrid)
        out: dict[str, Any] = {n: getattr(d.wing, n) for n in WING_GENES}
        out["span"] = round(d.wing.span, 10)
        out["joints"] = "+".join(j.kind for j in d.joints) or "none"
        out["n_joints"] = len(d.joints)
        out["servomotors"] = "+".join(j.servomotor for j in d.joints)
        out["propulsion_unit"] = d.propulsion_unit
        out["max_thrust"] = d.propulsion().max_thrust
        out["controller_weight"] = d.controller_weight
        out["mass"] = round(d.mass_properties().mass, 6)
        return out


def choices(value: Any, allowed: Sequence[str], where: str, what: str) -> list[str]:
    """`value` as a non-empty list of distinct entries of `allowed`; CodesignError naming the
    first entry that is not, with what is allowed."""
    if not isinstance(value, list) or not value:
        raise CodesignError(f"{where} must be a non-empty list of {', '.join(allowed)}")
    for i, v in enumerate(value):
        if v not in allowed:
            raise CodesignError(f"{where}[{i}] = {v!r} is not one of {', '.join(allowed)}")
    if len(set(value)) != len(value):
        raise CodesignError(f"{where} lists a {what} twice: {value}")
    return list(value)


def _check_wing_models(aspect_ratios: Sequence[float], where: str) -> None:
    """Every aspect ratio of the space must have a shipped wing model: a decoded design uses the
    shipped models, and one without would fail mid-run (the space takes no model files)."""
    from morphdrone.aero.models import available_shipped

    available = available_shipped()["wing"]
    for ar in aspect_ratios:
        if not any(abs(a - ar) < 1e-9 for a in available):
            raise CodesignError(
                f"{where}: {ar:g} has no shipped wing aerodynamic model, and the designs of a "
                f"co-design fly the shipped models; choose among the shipped aspect ratios "
                f"({', '.join(f'{a:g}' for a in available)}) or build and ship a model for it "
                f"(`morphdrone aero build`, `morphdrone aero fit`, docs/aerodynamics.md)"
            )


def _names(spec: Any, known: list[str], where: str, what: str) -> list[str]:
    if spec == "all":
        return list(known)
    if not isinstance(spec, list):
        raise CodesignError(f"{where} must be 'all' or a list of {what} names, got {spec!r}")
    for i, name in enumerate(spec):
        if name not in known:
            raise CodesignError(
                f"{where}[{i}] = {name!r} is not in the {what} catalog (known: {', '.join(known)})"
            )
    if len(set(spec)) != len(spec):
        raise CodesignError(f"{where} lists an entry twice: {spec}")
    return list(spec)
