"""`morphdrone codesign`: run or resume an NSGA-II co-design search (docs/codesign.md).

Progress (one bar per generation: evaluations, failures, front size, ETA) goes to stderr, the
summary (JSON) to stdout. Exit 0 when the run finished, 2 for bad input, 130 on Ctrl-C.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130


def add_parser(subparsers) -> argparse.ArgumentParser:
    from .front import PICKS

    p = subparsers.add_parser(
        "codesign",
        help="NSGA-II co-design of wings, joints, components and psi (default: quick preset)",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    src = p.add_mutually_exclusive_group()
    src.add_argument("--preset", help="shipped run file: quick (default) or paper")
    src.add_argument("--config", type=Path, metavar="FILE", help="run file (YAML)")
    src.add_argument("--resume", type=Path, metavar="DIR", help="continue the run in DIR")
    p.add_argument("--seed", type=int, help="random seed (overrides the run file's)")
    p.add_argument("--workers", type=int, default=2, help="local worker processes (default 2)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--out", type=Path, metavar="DIR",
                   help="run folder (default: results/codesign/<name>-seed<seed>)")  # fmt: skip
    p.add_argument("--pick", choices=PICKS, help="export one front design as DIR/picked.yaml")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    from morphdrone.design import DesignError

    from .config import RunConfig, load_preset
    from .nsga import run_codesign
    from .space import CodesignError

    out = args.resume or args.out
    try:
        if args.workers < 1:
            raise CodesignError(f"--workers must be >= 1, got {args.workers}")
        if args.resume is not None:
            if args.seed is not None:
                raise CodesignError("--seed cannot change a run being resumed (it is in run.yaml)")
            if args.out is not None and args.out.resolve() != args.resume.resolve():
                raise CodesignError("--resume DIR writes into DIR; drop --out")
            config, out, resume = None, args.resume, True
        else:
            if args.config is not None:
                config = RunConfig.from_yaml(args.config)
            else:
                config = load_preset(args.preset or "quick")
            if args.seed is not None:
                config = config.replace(seed=args.seed)
            out = args.out or Path("results/codesign") / f"{config.name}-seed{config.seed}"
            resume = False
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
