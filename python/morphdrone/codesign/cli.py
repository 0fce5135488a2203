"""`morphdrone codesign`: run or resume an NSGA-II co-design search (docs/codesign.md).

Progress (one bar per generation: evaluations, failures, front size, ETA) goes to stderr, the
summary (JSON) to stdout. Failed trajectory optimisations are part of a search (they get the
failure value as fitness) and are counted in the summary. Presets and what each departs from
the paper: docs/presets.md. Output folders and exit codes: docs/cli.md.

exit status: 0 the run finished; 2 bad input (the message names it) or a broken evaluator;
130 interrupted (continue with --resume DIR).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130
SCREENING_CHOICES = {"off": False, "first": True, "all": "all"}


def add_parser(subparsers) -> argparse.ArgumentParser:
    from morphdrone.cli import HelpFormatter, add_solver_flags

    from .config import DEFAULT_PRESET, preset_names
    from .front import PICKS

    p = subparsers.add_parser(
        "codesign",
        help=f"NSGA-II co-design of wings, joints, components and psi (default: the "
        f"{DEFAULT_PRESET} preset)",
        description=__doc__,
        formatter_class=HelpFormatter,
    )
    src = p.add_mutually_exclusive_group()
    src.add_argument("--preset", choices=preset_names(), metavar="NAME",
                     help=f"shipped run file: {', '.join(preset_names())} (default: "
                          f"{DEFAULT_PRESET}; docs/presets.md)")  # fmt: skip
    src.add_argument("--config", type=Path, metavar="FILE", help="run file (YAML)")
    src.add_argument("--resume", type=Path, metavar="DIR",
                     help="continue the run in DIR with its own run.yaml")  # fmt: skip
    p.add_argument("--seed", type=int, help="random seed (default: the run file's)")
    p.add_argument("--workers", type=int, default=2, help="local worker processes")
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="Dask scheduler, e.g. tcp://host:8786 (default: local processes)",
    )
    p.add_argument("--out", type=Path, metavar="DIR",
                   help="run folder; a folder holding the same run is continued (default: "
                        "results/codesign/<name>-seed<seed>)")  # fmt: skip
    p.add_argument(
        "--overwrite", action="store_true", help="delete the co-design run in --out first"
    )
    p.add_argument("--pick", choices=PICKS, help="export one front design as DIR/picked.yaml")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    g = p.add_argument_group("search shortcuts (docs/presets.md; they change the run's results)")
    g.add_argument(
        "--precheck",
        action=argparse.BooleanOptionalAction,
        help="judge a design that cannot fly level at the mission's speeds +- 2 m/s "
        "failed without a trajectory optimisation (default: the run file's)",
    )
    g.add_argument("--screening", choices=list(SCREENING_CHOICES),
                   help="off: every design flies every scenario; first: only designs that fly "
                        "the first scenario fly the others; all: the scenarios in turn, a design "
                        "stops at the first it fails (default: the run file's)")  # fmt: skip
    r = p.add_argument_group("memetic search (docs/refine.md; they change the run's results)")
    r.add_argument("--refine", type=int, metavar="K",
                   help="refine K designs spread along the front by gradient and add them to "
                        "the population (default: the run file's refine.designs, 0 in the "
                        "presets)")  # fmt: skip
    r.add_argument("--refine-every", type=int, metavar="G",
                   help="refine after every G generations as well as after the last (default: "
                        "the run file's, 0: after the last only)")  # fmt: skip
    r.add_argument("--refine-steps", type=int, metavar="N",
                   help="BFGS steps per refined design (default: the run file's, 8)")  # fmt: skip
    add_solver_flags(p, defaults="run file", psi=False)
    p.set_defaults(func=run)
    return p


def _overrides(args: argparse.Namespace, config):
    """The run file with the command line's search and solver flags on top."""
    from morphdrone.cli import solve_options, solver_settings

    from .config import RunConfig
    from .space import CodesignError

    changes = {}
    if args.seed is not None:
        changes["seed"] = args.seed
    if args.precheck is not None:
        changes["precheck"] = args.precheck
    if args.screening is not None:
        changes["screening"] = SCREENING_CHOICES[args.screening]
    refine = {k: v for k, v in (("designs", args.refine), ("every", args.refine_every),
                                ("steps", args.refine_steps)) if v is not None}  # fmt: skip
    if refine:
        changes["refine"] = {**config.refine.to_dict(), **refine}
        if not changes["refine"]["designs"]:
            raise CodesignError(
                "--refine-every and --refine-steps need designs to refine: give --refine K "
                "(K >= 1), or refine.designs in the run file"
            )
    given = solver_settings(args)
    if given:
        solve_options(args, config.solver)  # one clear error for a bad value
        solver = {**config.solver, **given}
        if "ipopt" in given and "ipopt" in config.solver:
            solver["ipopt"] = {**config.solver["ipopt"], **given["ipopt"]}
        changes["solver"] = solver
    if not changes:
        return config
    # through from_dict, so that the combination is checked like a run file
    return RunConfig.from_dict({**config.to_dict(), **_as_file(changes)}, where="command line")


def _as_file(changes: dict) -> dict:
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in changes.items()}


def _config_mismatch(config):
    def mismatch(out: Path) -> str | None:
        from .config import RunConfig, describe_differences

        stored = RunConfig.from_yaml(out / "run.yaml")
        if stored.config_hash() == config.config_hash():
            return None
        return f"its run.yaml differs: {describe_differences(stored, config)}"

    return mismatch


def run(args: argparse.Namespace) -> int:
    from morphdrone.cli import prepare_output
    from morphdrone.design import DesignError

    from .config import DEFAULT_PRESET, RunConfig, load_preset
    from .nsga import run_codesign
    from .space import CodesignError

    out = args.resume or args.out
    try:
        if args.workers < 1:
            raise CodesignError(f"--workers must be >= 1, got {args.workers}")
        if args.resume is not None:
            flags = ("seed", "precheck", "screening", "refine", "refine_every", "refine_steps")
            changed = [f for f in flags if getattr(args, f) is not None]
            from morphdrone.cli import solver_settings

            if changed or solver_settings(args):
                flags = ", ".join(f"--{f.replace('_', '-')}" for f in changed) or "solver flags"
                raise CodesignError(
                    f"{flags} cannot change a run being resumed (its settings are in run.yaml); "
                    "start a new run with another --out instead"
                )
            if args.out is not None and args.out.resolve() != args.resume.resolve():
                raise CodesignError("--resume DIR writes into DIR; drop --out")
            if args.overwrite:
                raise CodesignError("--resume and --overwrite exclude each other")
            if not (args.resume / "run.yaml").is_file():
                raise CodesignError(
                    f"--resume {args.resume}: no run.yaml there (not a co-design run folder)"
                )
            print(f"output: resuming the codesign run in {args.resume}", file=sys.stderr)
            config, out, resume = None, args.resume, True
        else:
            if args.config is not None:
                config = RunConfig.from_yaml(args.config)
            else:
                config = load_preset(args.preset or DEFAULT_PRESET)
            config = _overrides(args, config)
            out = args.out or Path("results/codesign") / f"{config.name}-seed{config.seed}"
            try:
                resume = prepare_output(out, "codesign", resume=False, overwrite=args.overwrite,
                                        mismatch=_config_mismatch(config),
                                        keep_hint=f"continue it with --resume {out}")  # fmt: skip
            except ValueError as exc:
                raise CodesignError(str(exc)) from None
        result = run_codesign(config, out, workers=args.workers, scheduler=args.scheduler,
                              progress=not args.no_progress, resume=resume,
                              pick=args.pick)  # fmt: skip
    except (CodesignError, DesignError) as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        # every finished result is in the store; the last checkpoint is complete
        print(f"\ninterrupted; continue with: morphdrone codesign --resume {out}", file=sys.stderr)
        return EXIT_INTERRUPTED
    print(json.dumps(result.extra, indent=2, default=str))
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="morphdrone")
    add_parser(parser.add_subparsers(dest="command", required=True))
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
