"""The `morphdrone` command: results on stdout, logs on stderr; exit 0 on success, 1 when a solve
did not succeed, 2 for bad input."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from . import __version__

EXIT_FAILED, EXIT_BAD_INPUT = 1, 2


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


def _with_aero(design, args):
    """The design with the aerodynamic model files given on the command line, if any."""
    import dataclasses

    from .design import AeroModels

    fuselage, wing = args.fuselage_aero, args.wing_aero
    if fuselage is None and wing is None:
        return design
    if getattr(design, "kind", "morphing") == "fixed_wing":
        raise ValueError("--fuselage-aero/--wing-aero apply to morphing-wing designs only")
    for flag, text in (("--fuselage-aero", fuselage), ("--wing-aero", wing)):
        if text is not None and not Path(text).is_file():
            raise ValueError(f"{flag} {text}: no such model file (make one: morphdrone aero fit)")
    models = AeroModels(
        fuselage=str(Path(fuselage).resolve()) if fuselage else design.aero_models.fuselage,
        wing=str(Path(wing).resolve()) if wing else design.aero_models.wing,
    )
    return dataclasses.replace(design, aero_models=models)


def _add_aero_flags(parser) -> None:
    parser.add_argument("--fuselage-aero", metavar="MODEL", default=None,
                        help="fuselage aerodynamic model YAML (from morphdrone aero fit) instead "
                             "of the design's")  # fmt: skip
    parser.add_argument("--wing-aero", metavar="MODEL", default=None,
                        help="wing aerodynamic model YAML for both wings instead of the "
                             "design's")  # fmt: skip


def _add_joint_acceleration_weight(parser) -> None:
    parser.add_argument("--joint-acceleration-weight", type=float, default=0.0, metavar="W",
                        help="add W (s_ddot / s_ddot_max)^2 per knot and joint to the cost (0, the "
                             "default: the paper's cost; the co-design presets use 0.01, which "
                             "spares three-joint designs many iterations)")  # fmt: skip


def _add_ipopt_flag(parser) -> None:
    parser.add_argument("--ipopt", action="append", default=[], metavar="NAME=VALUE",
                        help="an Ipopt option on top of morphdrone's (repeatable), e.g. "
                             "--ipopt mu_strategy=monotone")  # fmt: skip


def _ipopt_options(entries: list[str]) -> dict[str, str]:
    """`--ipopt NAME=VALUE` entries as SolveOptions.ipopt (names and values are checked by
    SolveOptions.validate against what Ipopt registered)."""
    out = {}
    for entry in entries:
        name, sep, value = entry.partition("=")
        if not sep or not name.strip() or not value.strip():
            raise ValueError(f"--ipopt {entry!r}: expected NAME=VALUE, e.g. tol=1e-7")
        out[name.strip()] = value.strip()
    return out


def _fly(args) -> int:
    from .scenarios import load_scenario
    from .solver import SolveOptions, solve

    design = _with_aero(_load_design(args.design), args)
    scenario = load_scenario(args.scenario)
    options = SolveOptions(max_iterations=args.max_iterations, max_cpu_time=args.max_cpu_time,
                           print_level=args.print_level,
                           joint_acceleration_weight=args.joint_acceleration_weight,
                           ipopt=_ipopt_options(args.ipopt))  # fmt: skip
    print(f"solving {scenario.name} for {design.name} ...", file=sys.stderr)
    trajectory = solve(design, scenario, options)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    path = trajectory.save(out / "trajectory.npz")
    # The inputs beside the result, so `morphdrone report` can redraw the drone and the mission.
    design.to_yaml(out / "design.yaml")
    (out / "scenario.yaml").write_text(scenario.to_yaml())
    summary = {"design": design.name, "scenario": scenario.name, **trajectory.summary(),
               "trajectory": str(path)}  # fmt: skip
    if not args.no_plots:
        from .reports.plots import write_mission_plots

        plots = write_mission_plots(trajectory, scenario, design, out)
        summary["plots"] = {k: str(v) for k, v in plots.items()}
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    print(json.dumps(summary, indent=2))
    return 0 if trajectory.success else EXIT_FAILED


def _validate(args) -> int:
    from . import validate as v
    from .scenarios import load_scenario, validation_sweep
    from .solver import SolveOptions

    if args.workers < 1:
        raise ValueError(f"--workers must be >= 1, got {args.workers}")
    if args.task_timeout < 0:
        raise ValueError(f"--task-timeout must be >= 0 seconds, got {args.task_timeout}")
    if args.limit is not None and args.limit < 1:
        raise ValueError(f"--limit must be >= 1, got {args.limit}")
    designs = {}
    for text in args.designs:
        d = _with_aero(_load_design(text), args)
        designs.setdefault(d.design_id(), d)  # the same drone twice is one set of tasks
    names = args.scenarios if args.scenarios else validation_sweep(args.sweep or "paper")
    scenarios = [load_scenario(n) for n in names]  # every name checked before any solve
    if args.limit is not None:
        scenarios = scenarios[: args.limit]
    solve = {"max_iterations": args.max_iterations, "max_cpu_time": args.max_cpu_time,
             "max_restoration_iterations": args.max_restoration_iterations,
             "time_step_max": args.time_step_max,
             "joint_acceleration_weight": args.joint_acceleration_weight}  # fmt: skip
    if args.ipopt:  # only when given, so that the stores of earlier runs keep their key
        solve["ipopt"] = _ipopt_options(args.ipopt)
    SolveOptions(**solve).validate()  # before the log line: a bad value is a one-line error
    out = Path(args.out)
    where = args.scheduler or f"{args.workers} local processes"
    v.log(f"validate: {len(designs)} design(s) x {len(scenarios)} scenarios on {where} -> {out}")
    try:
        summary, store, options = v.run_validation(
            list(designs.values()), scenarios, out, workers=args.workers,
            scheduler=args.scheduler, solve=solve, trajectories=not args.no_trajectories,
            progress=not args.no_progress, task_timeout=args.task_timeout or None,
        )  # fmt: skip
    except KeyboardInterrupt:
        v.log(f"interrupted: results so far are in {out / v.STORE_NAME}; rerun to resume")
        return 130
    v.log(f"validate: {summary.done} solved now, {summary.skipped} already stored, "
          f"{summary.failed} failed, {summary.errors} errors, {summary.wall_time:.1f} s "
          f"({summary.backend or 'nothing to do'})")  # fmt: skip
    keys = [(i, s.scenario_id()) for i in designs for s in scenarios]
    rows = v.summarize(store, v.options_hash(options), keys)
    boxes = v.write_boxes(rows, out / v.BOXES_NAME)
    (out / "summary.json").write_text(json.dumps(v.summary_dicts(rows), indent=2))
    print(v.format_table(rows))
    print(f"box plots: {boxes}")
    print(f"store: {out / v.STORE_NAME}")
    # Solver failures are data (the paper had ~1/3); only broken tasks (exceptions, dead
    # workers) make the exit status 1.
    return EXIT_FAILED if summary.errors else 0


def _report(args) -> int:
    from .reports.html import write_report

    path = write_report(args.run_dir, out=args.output, mission=args.mission,
                        design=args.design)  # fmt: skip
    print(path)
    return 0


def _list(args) -> int:
    from .design import design_names
    from .scenarios import builtin_names

    print("designs:", " ".join(design_names()))
    print("scenarios:", " ".join(builtin_names()))
    return 0


def _trim(args) -> int:
    import numpy as np

    from .trim import flight_envelope

    design = _with_aero(_load_design(args.design), args)
    if args.speeds:
        speeds = args.speeds
        if any(not (np.isfinite(v) and v > 0) for v in speeds):
            raise ValueError(f"--speeds must be numbers > 0 [m/s], got {speeds}")
    else:
        speeds = None
    env = flight_envelope(design, speeds=speeds)
    print("speed_m_s,trims,pitch_deg,thrust_N,joint_positions_deg,alpha_deg,limiting")
    for t in env.trims:
        joints = " ".join(f"{v:.2f}" for v in np.degrees(t.joint_positions))
        alpha = " ".join(f"{v:.2f}" for v in t.angles_of_attack)
        print(f"{t.speed:g},{'yes' if t.feasible else 'no'},{t.pitch:.2f},{t.thrust:.3f},"
              f"{joints},{alpha},{t.limiting}")  # fmt: skip
    if env.feasible:
        print(f"{design.name}: level flight at {min(env.speeds):g}-{max(env.speeds):g} m/s",
              file=sys.stderr)  # fmt: skip
    else:
        print(f"{design.name}: {env.reason()}", file=sys.stderr)
    return 0 if env.feasible else 1


def _export_model(args) -> int:
    from .model.export import export_model

    print(export_model(_load_design(args.design), args.output))
    return 0


def build_parser() -> argparse.ArgumentParser:
    from .aero import cli as aero_cli

    parser = argparse.ArgumentParser(prog="morphdrone", description=__doc__)
    parser.add_argument("--version", action="version", version=f"morphdrone {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    fly = sub.add_parser("fly", help="solve one mission for one design")
    fly.add_argument("design", help="design YAML, a published-family URDF, or a shipped example")
    fly.add_argument("scenario", help="scenario YAML or built-in name (e.g. slalom:v=10,pitch=0)")
    fly.add_argument("--out", default="results/fly", help="folder for the trajectory file")
    fly.add_argument("--max-iterations", type=int, default=500)
    fly.add_argument("--max-cpu-time", type=float, default=60.0, help="seconds per attempt")
    fly.add_argument("--print-level", type=int, default=0, help="Ipopt's print level (0-12)")
    _add_joint_acceleration_weight(fly)
    _add_ipopt_flag(fly)
    fly.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    _add_aero_flags(fly)
    fly.set_defaults(func=_fly)
    val = sub.add_parser("validate", help="fly designs across the validation scenarios (a sweep)")
    val.add_argument("designs", nargs="+", metavar="DESIGN",
                     help="design YAMLs, published-family URDFs or shipped examples")  # fmt: skip
    group = val.add_mutually_exclusive_group()
    group.add_argument("--sweep", choices=["paper"], help="scenario grid (default: paper, 972)")
    group.add_argument("--scenarios", nargs="+", metavar="NAME",
                       help="scenario names or YAML files instead of a grid")  # fmt: skip
    val.add_argument("--limit", type=int, help="only the first N scenarios (a quick look)")
    val.add_argument("--workers", type=int, default=2, help="local worker processes")
    val.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="Dask scheduler address (tcp://host:8786) instead of local processes",
    )
    val.add_argument("--out", default="results/validate", help="run folder (store, figures)")
    val.add_argument("--max-iterations", type=int, default=500)
    val.add_argument("--max-cpu-time", type=float, default=60.0, help="seconds per attempt")
    val.add_argument("--time-step-max", type=float, default=0.1, metavar="SECONDS",
                     help="upper bound of the time steps (default 0.1 s, the paper's); with N = "
                          "2d + 30 knots it caps a mission's duration")  # fmt: skip
    _add_joint_acceleration_weight(val)
    _add_ipopt_flag(val)
    val.add_argument("--max-restoration-iterations", type=int, default=0, metavar="N",
                     help="end an attempt after N iterations in a row restoring feasibility "
                          "(0: no limit)")  # fmt: skip
    val.add_argument(
        "--task-timeout",
        type=float,
        default=600.0,
        metavar="SECONDS",
        help="kill a solve after this wall time, stored as failed (0: no limit)",
    )
    val.add_argument("--no-trajectories", action="store_true",
                     help="store figures only, no trajectory files")  # fmt: skip
    val.add_argument("--no-progress", action="store_true", help="no progress bar")
    _add_aero_flags(val)
    val.set_defaults(func=_validate)
    rep = sub.add_parser("report", help="write a self-contained HTML report of a run folder")
    rep.add_argument("run_dir", help="a folder written by `fly` or `validate`")
    rep.add_argument("-o", "--output", help="HTML file (default: RUN_DIR/report.html)")
    rep.add_argument(
        "--mission",
        metavar="SCENARIO",
        help="scenario name of the mission shown in 3D (validate folders)",
    )
    rep.add_argument("--design", help="design name or id of that mission (validate folders)")
    rep.set_defaults(func=_report)
    trim = sub.add_parser(
        "trim",
        help="steady level flight of a design at each speed (CSV on stdout; exit 1 if none)",
    )
    trim.add_argument("design", help="design YAML, a published-family URDF, or a shipped example")
    trim.add_argument("--speeds", type=float, nargs="+", metavar="M_S",
                      help="ground speeds [m/s] (default 4 m/s to the limit by 1 m/s)")  # fmt: skip
    _add_aero_flags(trim)
    trim.set_defaults(func=_trim)
    exp = sub.add_parser("export-model", help="write a design's model file for the C++ API")
    exp.add_argument("design", help="design YAML, a published-family URDF, or a shipped example")
    exp.add_argument("-o", "--output", required=True, help="model file to write")
    exp.set_defaults(func=_export_model)
    lst = sub.add_parser("list", help="list the shipped example designs and built-in scenarios")
    lst.set_defaults(func=_list)
    aero_cli.add_parser(sub)
    __import__("morphdrone.codesign.cli").codesign.cli.add_parser(sub)
    return parser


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


if __name__ == "__main__":
    sys.exit(main())
