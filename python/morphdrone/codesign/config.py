"""Run files of the co-design: search settings, scenarios, solver options and the design space.

    population: 24              # a multiple of 4 (selTournamentDCD takes the whole population)
    generations: 6              # offspring generations after the initial population
    crossover_probability: 0.9  # per pair, single point at a gene-group boundary
    mutation_probability: 1/15  # per gene, uniform over the gene's values
    seed: 1
    scenarios: [slalom:v=8,pitch=0, ...]   # built-in names or scenario YAML files
    solver: {max_cpu_time: 60}             # any SolveOptions field
    warm_start: false           # true: start a child's solve from a parent's trajectory;
                                # own: start each scenario after the first from the design's own
                                # trajectory of the first scenario (needs screening)
    screening: false            # true: fly the first scenario first; a design that fails it is
                                # not flown through the others, which count as failed. all: fly
                                # the scenarios one after the other in the listed order; a design
                                # is not flown through the scenarios after one it fails
    precheck: false             # true: a design that cannot fly level (trim) at the mission's
                                # speeds +- 2 m/s is judged failed without trajectory optimisation
    initial_designs: [twist]    # built-in names or design YAML files in generation 0 (the rest
                                # random); each must lie in the design space
    failure_value: 1.0e6        # energy and time of a failed scenario
    evaluator: solver           # or surrogate (closed form, for tests and benchmarks)
    refine:                     # memetic search: refine front designs by gradient (docs/refine.md)
      designs: 0                # how many front designs each refinement takes (0: none)
      every: 0                  # after every this many generations, and after the last (0: the
                                # last only)
      steps: 8                  # BFGS steps per refined design
      parameters: [chord, x, z, roll, pitch, yaw]
    design_space: {...}         # see morphdrone.codesign.space.DesignSpace.from_dict

Presets (`preset_names()`, docs/presets.md): `paper` (the paper's search and solver settings),
`paper-fast` (the paper's search with the options that buy speed) and `quick` (paper-fast made
small, the default of `morphdrone codesign`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass, field
from fractions import Fraction
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from morphdrone.scenarios import Scenario, ScenarioError, load_scenario
from morphdrone.solver import SolveOptions

from .space import CodesignError, DesignSpace, choices

EVALUATORS = ("solver", "surrogate")
_KEYS = {
    "population",
    "generations",
    "crossover_probability",
    "mutation_probability",
    "seed",
    "scenarios",
    "solver",
    "warm_start",
    "screening",
    "precheck",
    "initial_designs",
    "failure_value",
    "evaluator",
    "evaluator_delay",
    "hypervolume_reference",
    "refine",
    "design_space",
    "name",
    "preset",
}


def load_initial_design(text: str, where: str = "initial_designs") -> Any:
    """A morphing design by built-in name or YAML file, for the initial population."""
    from morphdrone.design import Design, DesignError, example_names, load_example

    try:
        if text.endswith((".yaml", ".yml")):
            return Design.from_yaml(text)
        if text in example_names():
            return load_example(text)
    except (DesignError, OSError, ValueError) as exc:
        raise CodesignError(f"{where} = {text!r}: {exc}") from exc
    raise CodesignError(
        f"{where} = {text!r} is neither a design YAML file nor a shipped morphing example "
        f"({', '.join(example_names())})"
    )


@dataclass(frozen=True)
class RefineSettings:
    """The memetic part of a run: after some generations, the `designs` designs spread along the
    front are refined by gradient (`morphdrone.refine`, `steps` BFGS steps over `parameters`)
    and join the population as new individuals, off the grid."""

    designs: int = 0  # 0: no refinement
    every: int = 0  # refine after generations every, 2 every, ...; and always after the last
    steps: int = 8
    parameters: tuple[str, ...] = ("chord", "x", "z", "roll", "pitch", "yaw")

    def due(self, generation: int, generations: int) -> bool:
        """Whether a refinement follows this generation."""
        if self.designs == 0:
            return False
        if generation == generations:
            return True
        return self.every > 0 and generation > 0 and generation % self.every == 0

    def to_dict(self) -> dict[str, Any]:
        return {"designs": self.designs, "every": self.every, "steps": self.steps,
                "parameters": list(self.parameters)}  # fmt: skip

    @classmethod
    def from_dict(cls, data: Any, where: str = "refine") -> RefineSettings:
        from morphdrone.sensitivity import PARAMETERS

        if data is None:
            return cls()
        if not isinstance(data, dict):
            raise CodesignError(
                f"{where} must be a mapping {{designs, every, steps, parameters}}, got {data!r}"
            )
        unknown = sorted(set(map(str, data)) - {"designs", "every", "steps", "parameters"})
        if unknown:
            raise CodesignError(
                f"{where}: unknown key(s) {', '.join(unknown)} (allowed: designs, every, steps, "
                "parameters)"
            )
        default = cls()
        params = choices(data.get("parameters", list(default.parameters)), list(PARAMETERS),
                         f"{where}.parameters", "parameter")  # fmt: skip
        return cls(
            designs=_int(data.get("designs", default.designs), f"{where}.designs", 0),
            every=_int(data.get("every", default.every), f"{where}.every", 0),
            steps=_int(data.get("steps", default.steps), f"{where}.steps", 1),
            parameters=tuple(params),
        )


@dataclass(frozen=True)
class RunConfig:
    """Everything that determines a co-design run's result (workers and scheduler do not)."""

    population: int = 24
    generations: int = 6
    crossover_probability: float = 0.9
    mutation_probability: float | None = None  # per gene; None = 1 / number of genes
    seed: int = 1
    scenarios: tuple[str, ...] = ()
    solver: dict[str, Any] = field(default_factory=dict)
    warm_start: bool | str = False  # False, True (from a parent) or "own" (first scenario)
    screening: bool | str = False  # False, True (the first scenario) or "all" (each in turn)
    precheck: bool = False
    initial_designs: tuple[str, ...] = ()
    failure_value: float = 1.0e6
    evaluator: str = "solver"
    evaluator_delay: float = 0.0  # surrogate only: seconds of sleep per evaluation
    hypervolume_reference: tuple[float, float] | None = None
    refine: RefineSettings = field(default_factory=RefineSettings)
    design_space: DesignSpace = field(default_factory=DesignSpace.paper)
    name: str = "codesign"

    @property
    def mutation_rate(self) -> float:
        if self.mutation_probability is not None:
            return self.mutation_probability
        return 1.0 / self.design_space.n_genes

    def solve_options(self) -> SolveOptions:
        return SolveOptions(**self.solver)

    def load_scenarios(self) -> list[Scenario]:
        return [load_scenario(s) for s in self.scenarios]

    def sweep_options(self) -> dict[str, Any]:
        """What keys a result in the store besides design and scenario: same options, same
        result (so a run never reuses results computed with other solver settings)."""
        opts: dict[str, Any] = {"evaluator": self.evaluator, "warm_start": self.warm_start}
        if self.precheck:  # only when on, so stores of runs without it keep their keys
            opts["precheck"] = True
        if self.evaluator == "solver":
            opts["solver"] = self.solve_options().to_dict()
        else:
            opts["delay"] = self.evaluator_delay
        return opts

    def to_dict(self) -> dict[str, Any]:
        out = {
            "name": self.name,
            "population": self.population,
            "generations": self.generations,
            "crossover_probability": self.crossover_probability,
            "mutation_probability": self.mutation_probability,
            "seed": self.seed,
            "scenarios": list(self.scenarios),
            "solver": dict(self.solver),
            "warm_start": self.warm_start,
            "screening": self.screening,
            "initial_designs": list(self.initial_designs),
            "failure_value": self.failure_value,
            "evaluator": self.evaluator,
            "evaluator_delay": self.evaluator_delay,
            "hypervolume_reference": (
                None if self.hypervolume_reference is None else list(self.hypervolume_reference)
            ),
            "design_space": self.design_space.to_dict(),
        }
        # only when on: the run.yaml (and hash) of older runs stay the same
        if self.precheck:
            out["precheck"] = True
        if self.refine.designs:
            out["refine"] = self.refine.to_dict()
        return out

    def to_yaml(self) -> str:
        return yaml.safe_dump(self.to_dict(), sort_keys=False)

    def config_hash(self) -> str:
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def replace(self, **changes: Any) -> RunConfig:
        return dataclasses.replace(self, **changes)

    # ---- parsing ----------------------------------------------------------------------------

    @classmethod
    def from_dict(
        cls, data: Any, source_dir: Path | None = None, where: str = "run file"
    ) -> RunConfig:
        if data is None:
            data = {}
        if not isinstance(data, dict):
            raise CodesignError(f"{where} must be a mapping, got {type(data).__name__}")
        unknown = sorted(set(map(str, data)) - _KEYS)
        if unknown:
            raise CodesignError(
                f"{where}: unknown key(s) {', '.join(unknown)} "
                f"(allowed: {', '.join(sorted(_KEYS))})"
            )
        base: dict[str, Any] = {}
        if data.get("preset") is not None:  # a run file may start from a preset and override
            base = _preset_dict(str(data["preset"]), "preset")
        merged = {**base, **{k: v for k, v in data.items() if k != "preset"}}
        if "design_space" in data and "design_space" in base:
            merged["design_space"] = {
                **(base["design_space"] or {}),
                **(data["design_space"] or {}),
            }

        space = DesignSpace.from_dict(merged.get("design_space"), source_dir)
        population = _int(merged.get("population", 24), "population", 4)
        if population % 4:
            lo, hi = population - population % 4, population - population % 4 + 4
            raise CodesignError(
                f"population = {population}: must be a multiple of 4 because parents are picked "
                f"by selTournamentDCD over the whole population (e.g. {max(lo, 4)} or {hi})"
            )
        generations = _int(merged.get("generations", 6), "generations", 0)
        cx = _prob(merged.get("crossover_probability", 0.9), "crossover_probability")
        mut = merged.get("mutation_probability")
        mut = None if mut is None else _prob(mut, "mutation_probability")
        seed = _int(merged.get("seed", 1), "seed", 0)
        scen = merged.get("scenarios")
        if scen is None:
            raise CodesignError("scenarios is missing: give a list of scenario names or YAML files")
        if not isinstance(scen, list) or not scen:
            raise CodesignError("scenarios must be a non-empty list of names or YAML files")
        names = []
        for i, s in enumerate(scen):
            if not isinstance(s, str) or not s:
                raise CodesignError(f"scenarios[{i}] must be a name or a file path, got {s!r}")
            p = Path(s).expanduser()
            if s.endswith((".yaml", ".yml")) and not p.is_absolute() and source_dir is not None:
                s = str((Path(source_dir) / p).resolve())
            try:
                load_scenario(s)
            except (ScenarioError, FileNotFoundError, ValueError) as exc:
                raise CodesignError(f"scenarios[{i}] = {scen[i]!r}: {exc}") from exc
            names.append(s)
        if len(set(names)) != len(names):
            raise CodesignError(f"scenarios lists a scenario twice: {names}")
        solver = merged.get("solver") or {}
        if not isinstance(solver, dict):
            raise CodesignError(f"solver must be a mapping of SolveOptions fields, got {solver!r}")
        allowed = [f.name for f in dataclasses.fields(SolveOptions)]
        for k in solver:
            if k not in allowed:
                raise CodesignError(
                    f"solver.{k} is not a solver option (allowed: {', '.join(allowed)})"
                )
        try:
            SolveOptions(**solver).validate()
        except (TypeError, ValueError) as exc:
            raise CodesignError(f"solver: {exc}") from exc
        warm = merged.get("warm_start", False)
        if not isinstance(warm, bool) and warm != "own":
            raise CodesignError(
                f"warm_start must be false, true (from a parent's trajectory) or own (from the "
                f"design's trajectory of the first scenario), got {warm!r}"
            )
        screening = merged.get("screening", False)
        if not isinstance(screening, bool) and screening != "all":
            raise CodesignError(
                f"screening must be true (the first scenario), false or all (each scenario in "
                f"turn), got {screening!r}"
            )
        if warm == "own" and not screening:
            # the first scenario must be solved before the others start from it; without
            # screening they run side by side and whether the trajectory exists yet is a race
            raise CodesignError(
                "warm_start: own needs screening (true or all): the first scenario is flown "
                "before the others start from its trajectory"
            )
        precheck = _bool(merged.get("precheck", False), "precheck")
        initial = merged.get("initial_designs") or []
        if not isinstance(initial, list):
            raise CodesignError(f"initial_designs must be a list of designs, got {initial!r}")
        if len(initial) > population:
            raise CodesignError(
                f"initial_designs lists {len(initial)} designs, more than the population "
                f"({population})"
            )
        initial_names = []
        for i, text in enumerate(initial):
            if not isinstance(text, str) or not text:
                raise CodesignError(
                    f"initial_designs[{i}] must be a name or a YAML file, got {text!r}"
                )
            p = Path(text).expanduser()
            if text.endswith((".yaml", ".yml")) and not p.is_absolute() and source_dir is not None:
                text = str((Path(source_dir) / p).resolve())
            try:  # in the design space?
                space.encode(load_initial_design(text, f"initial_designs[{i}]"))
            except CodesignError as exc:
                raise CodesignError(f"initial_designs[{i}] = {initial[i]!r}: {exc}") from exc
            initial_names.append(text)
        failure = _positive(merged.get("failure_value", 1.0e6), "failure_value")
        evaluator = merged.get("evaluator", "solver")
        if evaluator not in EVALUATORS:
            raise CodesignError(f"evaluator = {evaluator!r} is not one of {', '.join(EVALUATORS)}")
        delay = merged.get("evaluator_delay", 0.0)
        if isinstance(delay, bool) or not isinstance(delay, (int, float)) or delay < 0:
            raise CodesignError(f"evaluator_delay must be a number of seconds >= 0, got {delay!r}")
        ref = merged.get("hypervolume_reference")
        if ref is not None:
            if not (isinstance(ref, list) and len(ref) == 2):
                raise CodesignError(
                    f"hypervolume_reference must be [energy, time] or null, got {ref!r}"
                )
            ref = (
                _positive(ref[0], "hypervolume_reference[0]"),
                _positive(ref[1], "hypervolume_reference[1]"),
            )
        refine = RefineSettings.from_dict(merged.get("refine"))
        if refine.designs and evaluator != "solver":
            raise CodesignError(
                f"refine.designs = {refine.designs} needs evaluator: solver (a refinement follows "
                f"the trajectory optimisations' gradients; the {evaluator} evaluator has none)"
            )
        name = merged.get("name", "codesign")
        if not isinstance(name, str) or not name:
            raise CodesignError(f"name must be a non-empty string, got {name!r}")
        return cls(
            population=population,
            generations=generations,
            crossover_probability=cx,
            mutation_probability=mut,
            seed=seed,
            scenarios=tuple(names),
            solver=dict(solver),
            warm_start=warm,
            screening=screening,
            precheck=precheck,
            initial_designs=tuple(initial_names),
            failure_value=failure,
            evaluator=evaluator,
            evaluator_delay=float(delay),
            hypervolume_reference=ref,
            refine=refine,
            design_space=space,
            name=name,
        )

    @classmethod
    def from_yaml(cls, path: str | Path) -> RunConfig:
        path = Path(path)
        try:
            data = yaml.safe_load(path.read_text())
        except OSError as exc:
            raise CodesignError(f"run file {path}: cannot read ({exc.strerror})") from exc
        except yaml.YAMLError as exc:
            raise CodesignError(f"run file {path}: not valid YAML ({exc})") from exc
        try:
            return cls.from_dict(data, source_dir=path.resolve().parent)
        except CodesignError as exc:
            raise CodesignError(f"run file {path}: {exc}") from None


DEFAULT_PRESET = "quick"
# Presets renamed: a run folder of the old name holds these settings (its run.yaml is complete,
# so it still resumes with --resume).
RENAMED_PRESETS = {"paper": "paper-fast"}


def describe_differences(old: RunConfig, new: RunConfig, limit: int = 6) -> str:
    """The keys in which two run files differ, "key: OLD there, NEW now", for error messages."""

    def flat(d: Any, prefix: str = "") -> dict[str, Any]:
        if not isinstance(d, dict):
            return {prefix: d}
        out: dict[str, Any] = {}
        for k, v in d.items():
            out.update(flat(v, f"{prefix}.{k}" if prefix else str(k)))
        return out

    a, b = flat(old.to_dict()), flat(new.to_dict())
    keys = [k for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
    shown = [f"{k}: {a.get(k)} there, {b.get(k)} now" for k in keys[:limit]]
    more = f" and {len(keys) - limit} more" if len(keys) > limit else ""
    text = "; ".join(shown) + more
    for was, now in RENAMED_PRESETS.items():
        if old.name == was:
            try:
                renamed = load_preset(now).replace(name=was, seed=old.seed)
            except CodesignError:
                continue
            if renamed.config_hash() == old.config_hash():
                text += f" (it was written by the preset then called {was!r}, now {now!r})"
    return text


def preset_names() -> list[str]:
    root = resources.files("morphdrone.codesign") / "presets"
    return sorted(e.name[:-5] for e in root.iterdir() if e.name.endswith(".yaml"))


def _preset_dict(name: str, where: str) -> dict[str, Any]:
    if name not in preset_names():
        raise CodesignError(f"{where} = {name!r} is unknown (known: {', '.join(preset_names())})")
    text = (resources.files("morphdrone.codesign") / "presets" / f"{name}.yaml").read_text()
    return yaml.safe_load(text)


def load_preset(name: str) -> RunConfig:
    """A shipped run file: 'quick', 'paper-fast' or 'paper' (docs/presets.md)."""
    return RunConfig.from_dict(_preset_dict(name, "preset"), where=f"preset {name}")


def _bool(v: Any, name: str) -> bool:
    if not isinstance(v, bool):
        raise CodesignError(f"{name} must be true or false, got {v!r}")
    return v


def _int(v: Any, name: str, lo: int) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < lo:
        raise CodesignError(f"{name} must be an integer >= {lo}, got {v!r}")
    return v


def _prob(v: Any, name: str) -> float:
    if isinstance(v, str):  # "1/15" reads better than 0.0666...
        try:
            v = float(Fraction(v.strip()))
        except (ValueError, ZeroDivisionError):
            raise CodesignError(f"{name} = {v!r} is not a number or a fraction like 1/15") from None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0.0 <= v <= 1.0:
        raise CodesignError(f"{name} must be a probability in [0, 1], got {v!r}")
    return float(v)


def _positive(v: Any, name: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
        raise CodesignError(f"{name} must be a number > 0, got {v!r}")
    return float(v)
