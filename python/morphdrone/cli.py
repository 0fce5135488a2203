"""The `morphdrone` command. Results go to stdout, logs to stderr. Exit codes (docs/cli.md): 0
success; 1 the command ran but some solves failed (the count is on stderr); 2 bad input (the
message names it); 130 interrupted."""

from __future__ import annotations

import argparse
import hashlib
import json
import re
import shutil
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130
LINEAR_SOLVERS = ("auto", "ldl", "mumps", "ma27", "ma57", "ma77", "ma86", "ma97", "pardiso")
NO_AERO = "none"  # --wing-aero none / --fuselage-aero none: fly that body without aerodynamics


class HelpFormatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """Every option's help ends with its default, except where the text already says it or there
    is none to say (None, False: the help then says what happens without the option)."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if "default" in text or action.default in (None, False, [], argparse.SUPPRESS):
            return text
        if not action.option_strings:
            return text
        return text + " (default: %(default)s)"


# ---- solver flags: the same on fly, validate and codesign ---------------------------------------

# dest of the flag -> SolveOptions field
_SOLVER_FIELDS = {
    "max_iterations": "max_iterations",
    "max_cpu_time": "max_cpu_time",
    "time_step_max": "time_step_max",
    "linear_solver": "linear_solver",
    "joint_acceleration_weight": "joint_acceleration_weight",
    "max_restoration_iterations": "max_restoration_iterations",
    "retry": "retry",
    "tolerance": "tolerance",
    "acceptable_tolerance": "acceptable_tolerance",
    "acceptable_is_success": "acceptable_is_success",
    "psi": "controller_weight",
    "print_level": "print_level",
}


def add_solver_flags(parser: argparse.ArgumentParser, *, defaults: str = "solver",
                     psi: bool = True, print_level: bool = False) -> None:  # fmt: skip
    """The trajectory optimiser's flags. Every flag defaults to None, "not given":
    `solver_settings` then takes SolveOptions' default (defaults="solver", shown in --help) or
    leaves the field to a run file (defaults="run file", codesign)."""
    from .solver import SolveOptions

    base = SolveOptions()
    PAPER_TIME_STEP = "0.1, the paper's"  # noqa: N806

    def default(field: str, shown: Any = None) -> str:
        if defaults != "solver":
            return "(default: the run file's)"
        return f"(default: {getattr(base, field) if shown is None else shown})"

    g = parser.add_argument_group("solver (trajectory optimisation, docs/optimiser.md)")
    g.add_argument("--max-iterations", type=int, metavar="N",
                   help=f"Ipopt iterations per attempt {default('max_iterations')}")  # fmt: skip
    g.add_argument("--max-cpu-time", type=float, metavar="SECONDS",
                   help=f"CPU seconds per attempt {default('max_cpu_time')}")  # fmt: skip
    g.add_argument("--time-step-max", type=float, metavar="SECONDS",
                   help="upper bound of the time steps; with N knots it caps a mission's "
                        f"duration {default('time_step_max', PAPER_TIME_STEP)}")  # fmt: skip
    g.add_argument("--linear-solver", choices=LINEAR_SOLVERS, metavar="NAME",
                   help="linear solver of Ipopt: auto (our LDL^T when built, else MUMPS), ldl, "
                        f"mumps, or an HSL/Pardiso one your Ipopt has "
                        f"{default('linear_solver')}")  # fmt: skip
    g.add_argument("--joint-acceleration-weight", type=float, metavar="W",
                   help="add W (s_ddot / s_ddot_max)^2 per knot and joint to the cost (0: the "
                        "paper's cost; the fast presets use 0.01, docs/presets.md) "
                        f"{default('joint_acceleration_weight')}")  # fmt: skip
    g.add_argument("--max-restoration-iterations", type=int, metavar="N",
                   help="end an attempt after N iterations in a row restoring feasibility, 0 "
                        f"for no limit {default('max_restoration_iterations')}")  # fmt: skip
    g.add_argument("--retry", action=argparse.BooleanOptionalAction,
                   help="after a failed attempt, a second one from the initial guess with a "
                        f"monotone barrier {default('retry', '--retry')}")  # fmt: skip
    g.add_argument("--tolerance", type=float, metavar="TOL",
                   help=f"Ipopt's tol, the converged level {default('tolerance')}")  # fmt: skip
    g.add_argument("--acceptable-tolerance", type=float, metavar="TOL",
                   help="Ipopt's acceptable_tol (with its other acceptable_* options, set by "
                        f"--ipopt) {default('acceptable_tolerance')}")  # fmt: skip
    g.add_argument("--acceptable-is-success", action=argparse.BooleanOptionalAction,
                   help="count Ipopt's Solved_To_Acceptable_Level as a success "
                        f"{default('acceptable_is_success', 'no')}")  # fmt: skip
    g.add_argument("--ipopt", action="append", metavar="NAME=VALUE",
                   help="an Ipopt option on top of morphdrone's (repeatable), e.g. "
                        "--ipopt mu_strategy=monotone (default: none)")  # fmt: skip
    if psi:
        g.add_argument("--psi", type=float, metavar="PSI",
                       help="controller weight psi of the cost psi * time + energy (default: "
                            "each design's own)")  # fmt: skip
    if defaults == "solver":
        g.add_argument("--solver-preset", metavar="PRESET",
                       help="start from the solver settings of a co-design preset (paper, "
                            "paper-fast, quick; docs/presets.md), the flags above on top "
                            "(default: morphdrone's own, as shown)")  # fmt: skip
    if print_level:
        g.add_argument("--print-level", type=int, metavar="0-12",
                       help=f"Ipopt's print level {default('print_level')}")  # fmt: skip


def ipopt_options(entries: list[str] | None) -> dict[str, str]:
    """`--ipopt NAME=VALUE` entries as SolveOptions.ipopt (names and values are checked by
    SolveOptions.validate against what Ipopt registered)."""
    out = {}
    for entry in entries or []:
        name, sep, value = entry.partition("=")
        if not sep or not name.strip() or not value.strip():
            raise ValueError(f"--ipopt {entry!r}: expected NAME=VALUE, e.g. tol=1e-7")
        out[name.strip()] = value.strip()
    return out


def solver_settings(args: argparse.Namespace, always: tuple[str, ...] = ()) -> dict[str, Any]:
    """The SolveOptions fields the solver flags give, as keyword arguments. Fields in `always`
    are present even when their flag is not given (with SolveOptions' default), so that the
    stored results of a command keep their keys."""
    from .solver import SolveOptions

    base = SolveOptions()
    out: dict[str, Any] = {}
    preset = getattr(args, "solver_preset", None)
    if preset is not None:
        from .codesign.config import load_preset, preset_names

        if preset not in preset_names():
            raise ValueError(
                f"--solver-preset {preset!r} is unknown (known: {', '.join(preset_names())})"
            )
        out.update(load_preset(preset).solver)
    for dest, name in _SOLVER_FIELDS.items():
        value = getattr(args, dest, None)
        if value is not None:
            out[name] = value
        elif name in always and name not in out:
            out[name] = getattr(base, name)
    entries = getattr(args, "ipopt", None)
    if entries:
        out["ipopt"] = {**out.get("ipopt", {}), **ipopt_options(entries)}
    return out


def solve_options(args: argparse.Namespace, base: dict[str, Any] | None = None):
    """SolveOptions from `base` (e.g. a run file's solver mapping) and the solver flags on top;
    checked, so a bad value is a one-line error before anything runs."""
    from .solver import SolveOptions

    given = solver_settings(args)
    merged = {**(base or {}), **given}
    if "ipopt" in (base or {}) and "ipopt" in given:
        merged["ipopt"] = {**base["ipopt"], **given["ipopt"]}  # flags add to the run file's
    options = SolveOptions(**merged)
    options.validate()
    return options


# ---- aerodynamic model flags ---------------------------------------------------------------------


def add_aero_flags(parser: argparse.ArgumentParser) -> None:
    g = parser.add_argument_group("aerodynamic models (docs/aerodynamics.md)")
    g.add_argument("--fuselage-aero", metavar="MODEL",
                   help="fuselage model YAML (from morphdrone aero fit) instead of the design's, "
                        "or 'none' to fly without fuselage aerodynamics (default: the design's, "
                        "else the shipped one)")  # fmt: skip
    g.add_argument("--wing-aero", metavar="MODEL",
                   help="wing model YAML for both wings instead of the design's, or 'none' to "
                        "fly without wing aerodynamics (default: the design's, else the shipped "
                        "one for its aspect ratio; none shipped is an error)")  # fmt: skip


def with_aero(design, args: argparse.Namespace):
    """The design with the aerodynamic model files given on the command line, if any."""
    import dataclasses

    from .design import AeroModels
    from .model.variants import variant_of

    fuselage, wing = getattr(args, "fuselage_aero", None), getattr(args, "wing_aero", None)
    if fuselage is None and wing is None:
        return design
    if not variant_of(design).morphing_wings:
        raise ValueError("--fuselage-aero/--wing-aero apply to morphing-wing designs only")

    def model(flag: str, text: str | None, current: str | None) -> str | None:
        if text is None:
            return current
        if text == NO_AERO:
            return NO_AERO
        if not Path(text).is_file():
            raise ValueError(
                f"{flag} {text}: no such model file (make one with morphdrone aero build and "
                f"morphdrone aero fit, or give 'none' to fly without these aerodynamics)"
            )
        return str(Path(text).resolve())

    models = AeroModels(
        fuselage=model("--fuselage-aero", fuselage, design.aero_models.fuselage),
        wing=model("--wing-aero", wing, design.aero_models.wing),
    )
    return dataclasses.replace(design, aero_models=models)


def aero_off(design) -> list[str]:
    """The bodies a design flies without aerodynamics (its explicit opt-in), else []."""
    from .model.variants import variant_of

    # only the morphing designs have per-body model files that can be "none"
    return list(design.aero_models.disabled()) if variant_of(design).morphing_wings else []


def _rate_damping(design) -> dict[str, str]:
    """Whether each aerodynamic body's model has rate-damping terms ("vlm") or none."""
    from .aero.models import rate_damping_of
    from .model.variants import as_description

    return rate_damping_of(as_description(design))


def warn_aero_off(design) -> None:
    off = aero_off(design)
    if off:
        log(f"WARNING: {design.name} flies WITHOUT {' and '.join(off)} aerodynamics "
            f"(aero_models: none): its results are not physical")  # fmt: skip


# ---- output folders: the same rules on every command -----------------------------------------

FOLDER_COMMANDS = ("fly", "validate", "codesign", "refine")


def folder_kind(out: Path) -> str | None:
    """What `out` holds: None (missing or empty), one of FOLDER_COMMANDS, or "other"."""
    if not out.exists():
        return None
    if not out.is_dir():
        return "other"
    if not any(out.iterdir()):
        return None
    if (out / "run.yaml").is_file():
        return "codesign"
    if (out / "refine.json").is_file() or (out / "refined.yaml").is_file():
        return "refine"
    if (out / "results.sqlite").is_file():
        return "validate"
    if (
        (out / "trajectory.npz").is_file()
        or (out / "summary.json").is_file()
        and (out / "scenario.yaml").is_file()
    ):
        return "fly"
    return "other"


def prepare_output(
    out: Path,
    command: str,
    *,
    resume: bool,
    overwrite: bool,
    mismatch: Callable[[Path], str | None],
    keep_hint: str = "rerun with that run's settings to continue it",
) -> bool:
    """Apply the output-folder rules and say on stderr, in one line, what is done. Returns True
    to continue (resume) the run in `out`, False for a new run. `mismatch(out)` says why the
    `command` run in `out` is not this one, or None when it is; `keep_hint` how to continue that
    run instead. Raises ValueError to refuse."""  # fmt: skip
    if resume and overwrite:
        raise ValueError("--resume and --overwrite exclude each other")
    kind = folder_kind(out)
    if overwrite and kind is not None:
        if kind not in FOLDER_COMMANDS:
            raise ValueError(
                f"--overwrite {out}: it holds files morphdrone did not write (it is not a fly, "
                f"validate, codesign or refine folder); remove them or choose another --out"
            )
        shutil.rmtree(out)
        out.mkdir(parents=True)
        log(f"output: overwriting the {kind} run in {out}")
        return False
    if kind is None:
        if resume:
            raise ValueError(f"--resume {out}: there is no {command} run to resume there")
        out.mkdir(parents=True, exist_ok=True)
        log(f"output: new {command} run in {out}")
        return False
    if kind == "other":
        raise ValueError(
            f"{out} exists and holds files that are not a morphdrone run; choose another --out "
            f"(or an empty or missing folder)"
        )
    if kind != command:
        raise ValueError(
            f"{out} holds a {kind} run, not a {command} run; choose another --out, or replace "
            f"it with --overwrite"
        )
    why = mismatch(out)
    if why is not None:
        raise ValueError(
            f"{out} holds another {command} run ({why}); choose another --out, replace it with "
            f"--overwrite, or {keep_hint}"
        )
    log(f"output: resuming the {command} run in {out} (what is stored is reused)")
    return True


def add_sweep_flags(parser: argparse.ArgumentParser, *, out: str, out_help: str) -> None:
    """The flags of a sweep over many missions (`validate`, `compare`): which missions, where they
    run, the run folder and what is stored."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--sweep", choices=["paper"],
                       help="scenario grid (default: paper, the 972 of the paper)")  # fmt: skip
    group.add_argument("--scenarios", nargs="+", metavar="NAME",
                       help="scenario names or YAML files instead of a grid")  # fmt: skip
    subset = parser.add_mutually_exclusive_group()
    subset.add_argument("--limit", type=int, metavar="N",
                        help="only the first N scenarios, a quick look (default: all)")  # fmt: skip
    subset.add_argument("--sample", type=int, metavar="N",
                        help="a random sample of N of the scenarios, drawn with --seed, in the "
                             "sweep's order (default: all)")  # fmt: skip
    parser.add_argument("--seed", type=int, default=1,
                        help="seed of --sample (Python's random.Random)")  # fmt: skip
    parser.add_argument("--workers", type=int, default=2, help="local worker processes")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="Dask scheduler address (tcp://host:8786) instead of local "
                             "processes (default: local processes)")  # fmt: skip
    parser.add_argument("--out", default=out, metavar="DIR", help=out_help)
    add_folder_flags(parser)
    parser.add_argument("--task-timeout", type=float, default=600.0, metavar="SECONDS",
                        help="kill a solve after this wall time, stored as failed; 0 for no "
                             "limit")  # fmt: skip
    parser.add_argument("--no-trajectories", action="store_true",
                        help="store figures only, no trajectory files")  # fmt: skip
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--diagnose", action="store_true",
                        help="after the sweep, fly each failed solve again with one setting "
                             "changed at a time (MUMPS, 4x iterations, angular-rate and time-step "
                             "bounds x1.5); each failure's cause goes to failures.csv")  # fmt: skip


def print_diagnoses(found: list) -> None:
    """The causes table of `--diagnose` on stdout, the file's path after it."""
    from .diagnose import format_causes

    print("failures by cause:")
    print(format_causes(found))


def check_sweep_flags(args: argparse.Namespace) -> None:
    """Refuse sweep flags out of range (ValueError naming the flag and what it allows)."""
    if args.workers < 1:
        raise ValueError(f"--workers must be >= 1, got {args.workers}")
    if args.task_timeout < 0:
        raise ValueError(f"--task-timeout must be >= 0 seconds, got {args.task_timeout}")
    if args.limit is not None and args.limit < 1:
        raise ValueError(f"--limit must be >= 1, got {args.limit}")
    if args.sample is not None and args.sample < 1:
        raise ValueError(f"--sample must be >= 1, got {args.sample}")


def sweep_scenario_names(args: argparse.Namespace, grid: list[str]) -> list[str]:
    """The missions a sweep flies: --scenarios or the grid, cut by --limit or --sample."""
    import random

    names = list(args.scenarios) if args.scenarios else grid
    if args.limit is not None:
        return names[: args.limit]
    if args.sample is not None:
        if args.sample > len(names):
            raise ValueError(f"--sample {args.sample}: there are only {len(names)} scenarios")
        picked = random.Random(args.seed).sample(range(len(names)), args.sample)
        return [names[i] for i in sorted(picked)]
    return names


def add_folder_flags(parser: argparse.ArgumentParser, resume_help: str | None = None) -> None:
    parser.add_argument("--resume", action="store_true",
                        help=resume_help or "continue the run in --out, which must hold one "
                        "(without it an existing compatible run is continued too, and said "
                        "so)")  # fmt: skip
    parser.add_argument("--overwrite", action="store_true",
                        help="delete the run in --out first (only a folder morphdrone "
                             "wrote)")  # fmt: skip


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _digest(data: Any) -> str:
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._=-]+", "_", text).strip("_") or "run"


# ---- commands ------------------------------------------------------------------------------------


def _load_design(text: str):
    from .design import Design, design_from_yaml, design_names, load_builtin

    if text in design_names():
        return load_builtin(text)
    path = Path(text)
    if path.suffix == ".urdf":
        toml = path.with_suffix(".toml")
        return Design.from_urdf(path, toml if toml.exists() else None)
    if not path.exists():
        raise ValueError(
            f"design {text!r}: no such file, and not a shipped design ({', '.join(design_names())})"
        )
    return design_from_yaml(path)


def _checked_design(text: str, args: argparse.Namespace):
    """The design with the command line's aero models, its model built once so that a missing
    aerodynamic model is a one-line error before anything is written."""
    design = with_aero(_load_design(text), args)
    design.to_description()
    return design


def _fly_mismatch(inputs: dict[str, Any]) -> Callable[[Path], str | None]:
    def mismatch(out: Path) -> str | None:
        try:
            stored = json.loads((out / "summary.json").read_text())
        except (OSError, ValueError):
            return "no readable summary.json: an interrupted solve"
        old = stored.get("inputs") if isinstance(stored, dict) else None
        if not isinstance(old, dict):
            return "its inputs are not recorded: written by an older morphdrone"
        differ = [k for k in ("design_id", "scenario_id", "options") if old.get(k) != inputs[k]]
        if not differ:
            return None
        names = {"design_id": "another design", "scenario_id": "another scenario",
                 "options": "other solver options"}  # fmt: skip
        return ", ".join(names[k] for k in differ)

    return mismatch


def _fly(args) -> int:
    from .scenarios import load_scenario
    from .solver import solve

    design = _checked_design(args.design, args)
    scenario = load_scenario(args.scenario)
    options = solve_options(args)
    inputs = {"design_id": design.design_id(), "scenario_id": scenario.scenario_id(),
              "options": options.to_dict()}  # fmt: skip
    inputs = json.loads(json.dumps(inputs, default=str))  # as it reads back from summary.json
    out = (
        Path(args.out)
        if args.out
        else Path("results/fly") / _slug(f"{design.name}_{scenario.name}")
    )
    resumed = prepare_output(out, "fly", resume=args.resume, overwrite=args.overwrite,
                             mismatch=_fly_mismatch(inputs))  # fmt: skip
    if resumed:  # the very same solve is stored: show it
        summary = json.loads((out / "summary.json").read_text())
        print(json.dumps(summary, indent=2))
        return _fly_status(summary)
    warn_aero_off(design)
    log(f"solving {scenario.name} for {design.name} ...")
    trajectory = solve(design, scenario, options)
    path = trajectory.save(out / "trajectory.npz")
    # The inputs beside the result, so `morphdrone report` can redraw the drone and the mission.
    design.to_yaml(out / "design.yaml")
    (out / "scenario.yaml").write_text(scenario.to_yaml())
    summary: dict[str, Any] = {"design": design.name, "scenario": scenario.name,
                               **trajectory.summary(), "trajectory": str(path)}  # fmt: skip
    if aero_off(design):
        summary["aerodynamics_off"] = aero_off(design)
    summary["rate_damping"] = _rate_damping(design)
    if not args.no_plots:
        from .reports.plots import write_mission_plots

        plots = write_mission_plots(trajectory, scenario, design, out)
        summary["plots"] = {k: str(v) for k, v in plots.items()}
    summary["inputs"] = inputs
    (out / "summary.json").write_text(json.dumps(summary, indent=2))  # last: the run is complete
    print(json.dumps(summary, indent=2))
    return _fly_status(summary)


def _fly_status(summary: dict[str, Any]) -> int:
    if summary.get("aerodynamics_off"):
        log(f"WARNING: solved WITHOUT {' and '.join(summary['aerodynamics_off'])} aerodynamics")
    if summary.get("success"):
        return EXIT_OK
    log(f"fly: 1 of 1 solves failed ({summary.get('status')})")
    return EXIT_FAILED


# the solver fields every validate store has keyed its results with (so older stores resume)
_VALIDATE_KEYS = ("max_iterations", "max_cpu_time", "max_restoration_iterations",
                  "time_step_max", "joint_acceleration_weight")  # fmt: skip


def _validate_mismatch(options) -> Callable[[Path], str | None]:
    def mismatch(out: Path) -> str | None:
        from . import validate as v
        from .store import ResultStore
        from .sweep import options_hash

        meta = ResultStore(out / v.STORE_NAME).get_meta("validate") or {}
        if not meta.get("options_hash") or meta["options_hash"] == options_hash(options):
            return None  # same options (or not recorded): the store computes what is missing
        old, new = meta.get("options") or {}, options.to_dict()
        flat_old = {**(old.get("solve") or {}), "task_timeout": old.get("task_timeout")}
        flat_new = {**new["solve"], "task_timeout": new.get("task_timeout")}
        differ = sorted(k for k in set(flat_old) | set(flat_new)
                        if flat_old.get(k) != flat_new.get(k))  # fmt: skip
        shown = ", ".join(f"{k} {flat_old.get(k)} there, {flat_new.get(k)} now" for k in differ)
        return f"other solver options: {shown or 'see its results.sqlite'}"

    return mismatch


def _validate(args) -> int:
    from . import validate as v
    from .scenarios import load_scenario, validation_sweep

    check_sweep_flags(args)
    designs = {}
    for text in args.designs:
        d = _checked_design(text, args)
        designs.setdefault(d.design_id(), d)  # the same drone twice is one set of tasks
    names = sweep_scenario_names(args, validation_sweep(args.sweep or "paper"))
    scenarios = [load_scenario(n) for n in names]  # every name checked before any solve
    solve = solver_settings(args, always=_VALIDATE_KEYS)
    solve_options(args)  # a bad value: a one-line error before the folder is touched
    out = Path(args.out)
    timeout = args.task_timeout or None
    key = v.ValidateOptions(solve=dict(solve), task_timeout=timeout)
    prepare_output(out, "validate", resume=args.resume, overwrite=args.overwrite,
                   mismatch=_validate_mismatch(key))  # fmt: skip
    for d in designs.values():
        warn_aero_off(d)
    where = args.scheduler or f"{args.workers} local processes"
    log(f"validate: {len(designs)} design(s) x {len(scenarios)} scenarios on {where} -> {out}")
    try:
        summary, store, options = v.run_validation(
            list(designs.values()), scenarios, out, workers=args.workers,
            scheduler=args.scheduler, solve=solve, trajectories=not args.no_trajectories,
            progress=not args.no_progress, task_timeout=timeout,
        )  # fmt: skip
    except KeyboardInterrupt:
        log(f"interrupted: results so far are in {out / v.STORE_NAME}; rerun to resume")
        return EXIT_INTERRUPTED
    log(f"validate: {summary.done} solved now, {summary.skipped} already stored, "
        f"{summary.failed} failed, {summary.errors} errors, {summary.wall_time:.1f} s "
        f"({summary.backend or 'nothing to do'})")  # fmt: skip
    keys = [(i, s.scenario_id()) for i in designs for s in scenarios]
    rows = v.summarize(store, v.options_hash(options), keys)
    boxes = v.write_boxes(rows, out / v.BOXES_NAME)
    table = v.summary_dicts(rows)
    for row in table:
        off = aero_off(designs[row["design_id"]]) if row["design_id"] in designs else []
        if off:
            row["aerodynamics_off"] = off
    (out / "summary.json").write_text(json.dumps(table, indent=2))
    print(v.format_table(rows))
    print(f"box plots: {boxes}")
    print(f"store: {out / v.STORE_NAME}")
    if args.diagnose:
        from .diagnose import FAILURES_CSV, diagnose_failures

        found = diagnose_failures(store, designs, {s.scenario_id(): s for s in scenarios},
                                  options, out, workers=args.workers, scheduler=args.scheduler,
                                  progress=not args.no_progress)  # fmt: skip
        print_diagnoses(found)
        print(f"failures: {out / FAILURES_CSV}")
    for d in designs.values():
        warn_aero_off(d)
    tasks = sum(r.tasks for r in rows)
    failed = tasks - sum(r.succeeded for r in rows)
    if failed or summary.errors:
        log(f"validate: {failed} of {tasks} solves failed ({summary.errors} of them with an "
            f"error); exit status 1")  # fmt: skip
        return EXIT_FAILED
    return EXIT_OK


def _report(args) -> int:
    from .reports.html import write_report

    path = write_report(args.run_dir, out=args.output, mission=args.mission,
                        design=args.design)  # fmt: skip
    print(path)
    return EXIT_OK


def _list(args) -> int:
    from .design import design_names
    from .scenarios import builtin_names

    print("designs:", " ".join(design_names()))
    print("scenarios:", " ".join(builtin_names()))
    return EXIT_OK


def _trim(args) -> int:
    import numpy as np

    from .trim import flight_envelope

    design = _checked_design(args.design, args)
    if args.speeds:
        speeds = args.speeds
        if any(not (np.isfinite(v) and v > 0) for v in speeds):
            raise ValueError(f"--speeds must be numbers > 0 [m/s], got {speeds}")
    else:
        speeds = None
    warn_aero_off(design)
    env = flight_envelope(design, speeds=speeds)
    print("speed_m_s,trims,pitch_deg,thrust_N,joint_positions_deg,alpha_deg,limiting")
    for t in env.trims:
        joints = " ".join(f"{v:.2f}" for v in np.degrees(t.joint_positions))
        alpha = " ".join(f"{v:.2f}" for v in t.angles_of_attack)
        print(f"{t.speed:g},{'yes' if t.feasible else 'no'},{t.pitch:.2f},{t.thrust:.3f},"
              f"{joints},{alpha},{t.limiting}")  # fmt: skip
    if env.feasible:
        log(f"{design.name}: level flight at {min(env.speeds):g}-{max(env.speeds):g} m/s")
    else:
        log(f"{design.name}: {env.reason()}")
    return EXIT_OK if env.feasible else EXIT_FAILED


def _wing_parameter_inputs(args) -> tuple[Any, list[Any], Any, list[str]]:
    """`sensitivity` and `refine`: the design, its scenarios (default: the five co-design
    slaloms), the solve options and the wing parameters (default: all)."""
    from .scenarios import codesign_scenarios, load_scenario
    from .sensitivity import PARAMETERS

    design = _checked_design(args.design, args)
    scenarios = ([load_scenario(n) for n in args.scenarios] if args.scenarios
                 else codesign_scenarios())  # fmt: skip
    return design, scenarios, solve_options(args), list(args.parameters or PARAMETERS)


def _sensitivity(args) -> int:
    from .sensitivity import NoOptimumError, design_sensitivities

    design, scenarios, options, parameters = _wing_parameter_inputs(args)
    warn_aero_off(design)
    try:
        result = design_sensitivities(design, scenarios, options, parameters)
    except NoOptimumError as err:  # ran, but a solve failed: exit 1, not bad input
        log(f"sensitivity: {err}")
        return EXIT_FAILED
    print(f"{design.name}: objective (psi * time + energy, the mean over "
          f"{len(scenarios)} scenarios) {result.objective:.4g}")  # fmt: skip
    print(f"scenarios: {', '.join(result.scenarios)}")
    print(result.table())
    return EXIT_OK


def _refine(args) -> int:
    from .refine import RefineStep, refine_design
    from .sensitivity import NoOptimumError

    design, scenarios, options, parameters = _wing_parameter_inputs(args)
    if args.steps < 1:
        raise ValueError(f"--steps must be at least 1, got {args.steps}")
    inputs = json.loads(json.dumps({
        "design_id": design.design_id(), "scenario_ids": [s.scenario_id() for s in scenarios],
        "options": options.to_dict(), "parameters": parameters, "steps": args.steps,
    }, default=str))  # fmt: skip
    out = Path(args.out) if args.out else Path("results/refine") / _slug(design.name)

    def mismatch(folder: Path) -> str | None:
        try:
            old = json.loads((folder / "refine.json").read_text()).get("inputs")
        except (OSError, ValueError, AttributeError):
            return "no readable refine.json: an interrupted refinement"
        return None if old == inputs else "other inputs (design, scenarios, options or steps)"

    if prepare_output(out, "refine", resume=args.resume, overwrite=args.overwrite,
                      mismatch=mismatch):  # fmt: skip
        summary = json.loads((out / "refine.json").read_text())
        print(summary["report"])
        return EXIT_OK
    warn_aero_off(design)

    def show(step: RefineStep) -> None:
        values = ", ".join(f"{k} {v:.4g}" for k, v in step.parameters.items())
        log(f"refine: step {step.iteration}, objective {step.objective:.4f} ({values})")

    try:
        result = refine_design(design, scenarios, options, parameters, max_iterations=args.steps,
                               progress=None if args.no_progress else show)  # fmt: skip
    except NoOptimumError as err:  # ran, but the original design failed a scenario: exit 1
        log(f"refine: {err}")
        return EXIT_FAILED
    written = result.write(out)
    report = result.report() + "\n" + f"refined design: {written['yaml']}, {written['urdf']}"
    summary = {"inputs": inputs, **result.summary(), "report": report}
    (out / "refine.json").write_text(json.dumps(summary, indent=2, default=str))  # last
    print(report)
    return EXIT_OK


def _export_model(args) -> int:
    from .model.export import export_model

    print(export_model(_checked_design(args.design, argparse.Namespace()), args.output))
    return EXIT_OK


_EPILOG = """exit status: 0 success; 1 ran, but some solves failed (the count is on stderr);
2 bad input (the message names it); 130 interrupted. See docs/cli.md."""


def _add_wing_parameter_flags(parser: argparse.ArgumentParser) -> None:
    """The inputs of `sensitivity` and `refine` (read back by _wing_parameter_inputs)."""
    parser.add_argument("design", help="design YAML, a published-family URDF, or a shipped example")
    parser.add_argument("--scenarios", nargs="+", metavar="NAME",
                        help="scenario names or YAML files (default: the five co-design "
                             "slaloms)")  # fmt: skip
    parser.add_argument("--parameters", nargs="+", metavar="NAME",
                        help="wing parameters among chord, x, z, roll, pitch, yaw "
                             "(default: all six)")  # fmt: skip


def build_parser() -> argparse.ArgumentParser:
    from . import doctor
    from .aero import cli as aero_cli

    parser = argparse.ArgumentParser(prog="morphdrone", description=__doc__, epilog=_EPILOG,
                                     formatter_class=HelpFormatter)  # fmt: skip
    parser.add_argument(
        "--version", action=doctor.VersionAction, help="version, linear solver, BLAS, native code"
    )
    sub = parser.add_subparsers(dest="command", required=True)

    fly = sub.add_parser("fly", help="solve one mission for one design", epilog=_EPILOG,
                         formatter_class=HelpFormatter,
                         description="Solve one mission for one design: trajectory.npz, the "
                         "design and scenario YAML, plots and summary.json in --out.")  # fmt: skip
    fly.add_argument("design", help="design YAML, a published-family URDF, or a shipped example")
    fly.add_argument("scenario", help="scenario YAML or built-in name (e.g. slalom:v=10,pitch=0)")
    fly.add_argument("--out", metavar="DIR",
                     help="run folder (default: results/fly/<design>_<scenario>)")  # fmt: skip
    add_folder_flags(fly)
    fly.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    add_solver_flags(fly, print_level=True)
    add_aero_flags(fly)
    fly.set_defaults(func=_fly)

    val = sub.add_parser("validate", epilog=_EPILOG, formatter_class=HelpFormatter,
                         help="fly designs across the validation scenarios (a sweep)",
                         description="Fly designs across many scenarios into a result store "
                         "(results.sqlite), with a table, box plots and summary.json.")  # fmt: skip
    val.add_argument("designs", nargs="+", metavar="DESIGN",
                     help="design YAMLs, published-family URDFs or shipped examples")  # fmt: skip
    add_sweep_flags(val, out="results/validate", out_help="run folder (store, figures)")
    add_solver_flags(val)
    add_aero_flags(val)
    val.set_defaults(func=_validate)

    rep = sub.add_parser("report", help="write a self-contained HTML report of a run folder",
                         formatter_class=HelpFormatter, epilog=_EPILOG)  # fmt: skip
    rep.add_argument("run_dir", help="a folder written by `fly` or `validate`")
    rep.add_argument("-o", "--output", help="HTML file (default: RUN_DIR/report.html)")
    rep.add_argument("--mission", metavar="SCENARIO",
                     help="scenario name of the mission shown in 3D, validate folders (default: "
                          "the first stored success)")  # fmt: skip
    rep.add_argument("--design",
                     help="design name or id of that mission, validate folders (default: the "
                          "first design)")  # fmt: skip
    rep.set_defaults(func=_report)

    trim = sub.add_parser("trim", formatter_class=HelpFormatter, epilog=_EPILOG,
                          help="steady level flight of a design at each speed (CSV on stdout; "
                               "exit 1 if none)")  # fmt: skip
    trim.add_argument("design", help="design YAML, a published-family URDF, or a shipped example")
    trim.add_argument(
        "--speeds",
        type=float,
        nargs="+",
        metavar="M_S",
        help="ground speeds [m/s] (default: 4 m/s to the limit by 1 m/s)",
    )
    add_aero_flags(trim)
    trim.set_defaults(func=_trim)

    sen = sub.add_parser("sensitivity", formatter_class=HelpFormatter, epilog=_EPILOG,
                         help="how a design's optimal objective changes with its wing's chord, "
                              "position and orientation (one solve per scenario)",
                         description="The derivative of the optimal objective (psi * time + "
                         "energy) with respect to each continuous wing parameter, at the "
                         "optimum each scenario's solve finds (docs/refine.md).")  # fmt: skip
    _add_wing_parameter_flags(sen)
    add_solver_flags(sen)
    add_aero_flags(sen)
    sen.set_defaults(func=_sensitivity)

    ref = sub.add_parser("refine", formatter_class=HelpFormatter, epilog=_EPILOG,
                         help="refine a design's wing chord, position and orientation by "
                              "gradient over several scenarios",
                         description="Move a design's continuous wing parameters off the "
                         "paper's grid, within their ranges, to lower the mean objective over "
                         "the scenarios; writes the refined design (YAML, URDF), its "
                         "trajectories and refine.json (docs/refine.md).")  # fmt: skip
    _add_wing_parameter_flags(ref)
    ref.add_argument("--steps", type=int, default=20, help="design steps at most")
    ref.add_argument("--out", metavar="DIR", help="run folder (default: results/refine/<design>)")
    ref.add_argument("--no-progress", action="store_true", help="no line per step on stderr")
    add_folder_flags(ref)
    add_solver_flags(ref)
    add_aero_flags(ref)
    ref.set_defaults(func=_refine)

    exp = sub.add_parser("export-model", help="write a design's model file for the C++ API",
                         formatter_class=HelpFormatter, epilog=_EPILOG)  # fmt: skip
    exp.add_argument("design", help="design YAML, a published-family URDF, or a shipped example")
    exp.add_argument("-o", "--output", required=True, help="model file to write")
    exp.set_defaults(func=_export_model)

    lst = sub.add_parser("list", help="list the shipped example designs and built-in scenarios",
                         formatter_class=HelpFormatter)  # fmt: skip
    lst.set_defaults(func=_list)
    aero_cli.add_parser(sub)
    __import__("morphdrone.codesign.cli").codesign.cli.add_parser(sub)
    _add_compare_parser(sub)
    doctor.add_parser(sub)
    return parser


# -- compare --------------------------------------------------------------------------------


def _add_compare_parser(subparsers: Any) -> Any:
    """The `compare` subcommand; the solver, aerodynamics and output-folder flags are the ones
    of `validate`."""
    from . import compare

    p = subparsers.add_parser(
        "compare",
        help="fly designs and a baseline across the validation missions and pair them mission "
        "by mission (the paper's comparison with bix3, Fig. 9)",
        description=compare.__doc__.split("\n\n")[0],
        formatter_class=HelpFormatter,
        epilog=_EPILOG,
    )
    p.add_argument("designs", nargs="+", metavar="DESIGN",
                   help="design YAMLs, published-family URDFs or shipped examples")  # fmt: skip
    p.add_argument(
        "--baseline", default="bix3", metavar="DESIGN", help="the drone every design is paired with"
    )
    p.add_argument("--paper-aero", metavar="DIR",
                   help="fly every drone with the paper's aerodynamic tables in DIR (CSV files "
                        "fuselage_*.csv, wing_*_arAR.csv, fixed_wing_NAME.csv), fitted into "
                        "the run folder (default: each drone's own models)")  # fmt: skip
    add_sweep_flags(p, out="results/compare", out_help="run folder (store, table, figure)")
    add_solver_flags(p)
    add_aero_flags(p)
    p.set_defaults(func=_compare)
    return p


def _compare_mismatch(settings: dict[str, Any]) -> Any:
    """For prepare_output: why the compare run in a folder is not this one (None: it is)."""

    def mismatch(out: Path) -> str | None:
        from .compare import COMPARE_META, settings_differences
        from .store import ResultStore
        from .validate import STORE_NAME

        store = ResultStore(out / STORE_NAME)
        old = store.get_meta(COMPARE_META)
        if old is None:  # a validate folder: its options must be these
            val = store.get_meta("validate") or {}
            if not val.get("options_hash"):
                return None
            old = {"aerodynamics": settings["aerodynamics"], **val,
                   "paper_tables": settings["paper_tables"]}  # fmt: skip
        diff = settings_differences(old, settings)
        return f"other settings: {'; '.join(diff)}" if diff else None

    return mismatch


def _compare(args: Any) -> int:
    """`morphdrone compare`: 0 when every solve succeeded, 1 when some failed (counted on
    stderr), 2 for bad input, 130 on Ctrl-C (rerun to resume)."""
    from . import validate as v
    from .compare import format_table, run_compare, run_settings
    from .paper_aero import PaperTables
    from .scenarios import load_scenario, validation_sweep

    check_sweep_flags(args)
    if args.paper_aero and (args.wing_aero or args.fuselage_aero):
        raise ValueError("--paper-aero gives every drone the paper's tables; it excludes "
                         "--wing-aero and --fuselage-aero")  # fmt: skip
    tables = PaperTables.read(args.paper_aero) if args.paper_aero else None
    if tables is None:  # each design's own models: built once, so a missing one is an error now
        designs = [_checked_design(t, args) for t in args.designs]
        baseline = _checked_design(args.baseline, args)
    else:
        designs = [_load_design(t) for t in args.designs]
        baseline = _load_design(args.baseline)
        for d in [baseline, *designs]:
            tables.needed(d)
    paper = validation_sweep("paper")
    names = sweep_scenario_names(args, paper)
    scenarios = [load_scenario(n) for n in names]  # every name checked before any solve
    paper_names = set(paper)
    paper_sweep = all(s.name in paper_names for s in scenarios)
    # The keys validate stores its results under: a compare run reuses a validate run's results.
    solve = solver_settings(args, always=_VALIDATE_KEYS)
    solve_options(args)  # a bad value: a one-line error before the folder is touched
    out = Path(args.out)
    timeout = args.task_timeout or None
    settings = run_settings(v.ValidateOptions(solve=dict(solve), task_timeout=timeout), tables)
    prepare_output(out, "validate", resume=args.resume, overwrite=args.overwrite,
                       mismatch=_compare_mismatch(settings))  # fmt: skip
    for d in [*designs, baseline]:
        warn_aero_off(d)
    where = args.scheduler or f"{args.workers} local processes"
    aero = f"the paper's tables in {args.paper_aero}" if tables else "their own models"
    v.log(f"compare: {len(designs)} design(s) against {baseline.name} x {len(scenarios)} "
          f"scenarios on {where}, flying with {aero} -> {out}")  # fmt: skip
    try:
        res = run_compare(designs, baseline, scenarios, out, solve=solve,
                          paper_aero=args.paper_aero, workers=args.workers,
                          scheduler=args.scheduler, trajectories=not args.no_trajectories,
                          progress=not args.no_progress, task_timeout=timeout,
                          paper_sweep=paper_sweep, diagnose=args.diagnose)  # fmt: skip
    except KeyboardInterrupt:
        v.log(f"interrupted: results so far are in {out / v.STORE_NAME}; rerun to resume")
        return 130
    shown = res.published and any(r.published_energy_change is not None for r in res.rows)
    print(format_table(res.rows, shown, res.coverage))
    if res.diagnoses is not None:
        print_diagnoses(res.diagnoses)
    for key in ("csv", "json", "figure", "store", "failures"):
        if key in res.paths:
            print(f"{key}: {res.paths[key]}")
    n_failed = sum(res.failed.values())
    if n_failed:
        per = ", ".join(f"{k} {n}" for k, n in res.failed.items())
        broke = f"; {res.errors} broke (exceptions, dead workers)" if res.errors else ""
        v.log(f"compare: {n_failed} of {res.tasks} solves failed ({per}){broke}; exit status 1")
        return 1
    return 0


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command == "aero":
        from .aero import cli as aero_cli

        return aero_cli.run(args)
    if args.command == "codesign":
        from .codesign import cli as codesign_cli

        return codesign_cli.run(args)
    try:
        return args.func(args)
    except (ValueError, FileNotFoundError) as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
