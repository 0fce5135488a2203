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
    from .design import Design, example_names, load_example

    if text in example_names():
        return load_example(text)
    path = Path(text)
    if path.suffix == ".urdf":
        toml = path.with_suffix(".toml")
        return Design.from_urdf(path, toml if toml.exists() else None)
    if not path.exists():
        raise ValueError(
            f"design {text!r}: no such file, and not a shipped example ({', '.join(example_names())})"
        )
    return Design.from_yaml(path)


def _fly(args) -> int:
    from .scenarios import load_scenario
    from .solver import SolveOptions, solve

    design = _load_design(args.design)
    scenario = load_scenario(args.scenario)
    options = SolveOptions(max_iterations=args.max_iterations, max_cpu_time=args.max_cpu_time,
                           print_level=args.print_level)  # fmt: skip
    print(f"solving {scenario.name} for {design.name} ...", file=sys.stderr)
    trajectory = solve(design, scenario, options)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    path = trajectory.save(out / "trajectory.npz")
    summary = {"design": design.name, "scenario": scenario.name, **trajectory.summary(),
               "trajectory": str(path)}  # fmt: skip
    print(json.dumps(summary, indent=2))
    return 0 if trajectory.success else EXIT_FAILED


def _list(args) -> int:
    from .design import example_names
    from .scenarios import builtin_names

    print("designs:", " ".join(example_names()))
    print("scenarios:", " ".join(builtin_names()))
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
    fly.add_argument("--max-iterations", type=int, default=1000)
    fly.add_argument("--max-cpu-time", type=float, default=60.0, help="seconds per attempt")
    fly.add_argument("--print-level", type=int, default=0, help="Ipopt's print level (0-12)")
    fly.set_defaults(func=_fly)
    lst = sub.add_parser("list", help="list the shipped example designs and built-in scenarios")
    lst.set_defaults(func=_list)
    aero_cli.add_parser(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command == "aero":
        from .aero import cli as aero_cli

        return aero_cli.run(args)
    try:
        return args.func(args)
    except (ValueError, FileNotFoundError) as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
