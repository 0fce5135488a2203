"""`morphdrone aero build | fit | rates | plot | fixed-wing`: the aerodynamic database, its
identification, the rate-damping terms, plots, and a fixed-wing airframe's model.

Results go to stdout, logs and progress to stderr; bad input exits with code 2 and a one-line
error. `add_parser(subparsers)` registers the command in the top-level `morphdrone` CLI;
`python -m morphdrone.aero.cli ...` runs it alone."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

EXIT_BAD_INPUT = 2


class _BadInput(Exception):
    pass


def _build(args) -> int:
    from morphdrone.aero.build import WING_ASPECT_RATIOS, build_all

    ars = WING_ASPECT_RATIOS if args.aspect_ratio is None else tuple(args.aspect_ratio)
    for ar in ars:
        if not 1.0 <= ar <= 5.0:
            raise _BadInput(f"aspect ratio {ar} outside the design space 1.0..5.0")
    paths = build_all(args.out, bodies=args.body, aspect_ratios=ars, progress=not args.quiet)
    for p in paths.values():
        print(p)
    return 0


def _fit(args) -> int:
    from morphdrone.aero.database import AeroDatabaseError
    from morphdrone.aero.fit import DEFAULT_LASSO_ALPHA, fit_database, format_metrics

    terms = None
    if args.terms:
        terms = [t.strip() for t in Path(args.terms).read_text().splitlines() if t.strip()]
    try:
        database = args.database
        if args.convention == "paper":
            import pandas as pd

            from morphdrone.aero.conventions import from_paper

            columns = pd.read_csv(args.database, nrows=0).columns
            missing = {"alpha_deg", "beta_deg", "reynolds"} - set(columns)
            if missing:
                raise ValueError(
                    f"{args.database}: --convention paper needs columns alpha_deg, beta_deg, "
                    f"reynolds, CD, CL, CY, Cl, Cm, Cn; missing {', '.join(sorted(missing))}"
                )
            database = from_paper(
                pd.read_csv(args.database),
                moment_offset=args.moment_offset,
                aspect_ratio=args.aspect_ratio,
            )
        elif args.moment_offset != 0.0:
            raise ValueError("--moment-offset applies to --convention paper only")
        model = fit_database(
            database,
            body=args.body,
            aspect_ratio=args.aspect_ratio,
            terms=terms,
            lasso_alpha=args.lasso_alpha if args.lasso_alpha is not None else DEFAULT_LASSO_ALPHA,
            refit=not args.no_refit,
        )
    except (AeroDatabaseError, ValueError) as err:
        raise _BadInput(str(err)) from err
    model.to_yaml(args.output)
    print(format_metrics(model))
    print(f"wrote {args.output}", file=sys.stderr)
    return 0


def _rates(args) -> int:
    from morphdrone.aero.build import add_rate_terms
    from morphdrone.aero.models import AeroModelError, load_model

    try:
        model = load_model(args.model)
        add_rate_terms(model)
    except (AeroModelError, ValueError) as err:
        raise _BadInput(f"{args.model}: {err}") from err
    out = args.output or args.model
    model.to_yaml(out)
    d = model.rate_derivatives(0.0)
    print(f"{model.body}: rate_damping {model.rate_damping}; at alpha 0: C_l_p {d['Cl_p']:+.4f}, "
          f"C_m_q {d['Cm_q']:+.4f}, C_n_r {d['Cn_r']:+.4f}, C_L_q {d['CL_q']:+.4f}")  # fmt: skip
    print(f"wrote {out}", file=sys.stderr)
    return 0


def _plot(args) -> int:
    from morphdrone.aero.database import AeroDatabaseError, read_database
    from morphdrone.aero.models import AeroModelError, load_model
    from morphdrone.aero.plot import plot_model

    try:
        model = load_model(args.model)
        data = read_database(args.data) if args.data else None
    except (AeroModelError, AeroDatabaseError) as err:
        raise _BadInput(str(err)) from err
    print(plot_model(model, args.output, data=data, reynolds=args.reynolds))
    return 0


def _fixed_wing(args) -> int:
    import pandas as pd

    from morphdrone.aero.fixed_wing import build_model
    from morphdrone.design import DesignError
    from morphdrone.design.fixed_wing import (
        FixedWingDesign,
        fixed_wing_example_names,
        load_fixed_wing_example,
    )

    try:
        if args.design in fixed_wing_example_names():
            design = load_fixed_wing_example(args.design)
        else:
            design = FixedWingDesign.from_yaml(args.design)
    except (DesignError, OSError) as err:
        raise _BadInput(str(err)) from err
    db = None if args.from_database is None else pd.read_csv(args.from_database)
    model = build_model(design, database_out=args.database, database=db)
    model.to_yaml(args.output)
    for k, m in model.fit_metrics.items():
        print(f"{k}: R^2 {m.get('r2', float('nan')):.6f}", file=sys.stderr)
    print(args.output)
    return 0


def add_parser(subparsers) -> argparse.ArgumentParser:
    from morphdrone.cli import HelpFormatter

    aero = subparsers.add_parser("aero", help="aerodynamic databases and models",
                                 formatter_class=HelpFormatter)  # fmt: skip
    sub = aero.add_subparsers(dest="aero_command", required=True)

    b = sub.add_parser("build", help="compute the databases (AeroSandbox VLM + NeuralFoil)",
                       formatter_class=HelpFormatter)  # fmt: skip
    b.add_argument("-o", "--out", type=Path, default=Path("aero_databases"), help="directory")
    b.add_argument("--body", choices=("all", "fuselage", "wing"), default="all",
                   help="which databases")  # fmt: skip
    b.add_argument(
        "--aspect-ratio",
        type=float,
        nargs="+",
        default=None,
        help="wing aspect ratios (span of one wing / chord); default 1.0..5.0 step 0.5",
    )
    b.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    b.set_defaults(func=_build)

    f = sub.add_parser("fit", help="identify a model from a database CSV (our convention)",
                       formatter_class=HelpFormatter)  # fmt: skip
    f.add_argument("database", type=Path, help="database CSV (from morphdrone aero build)")
    f.add_argument("-o", "--output", type=Path, required=True, help="model YAML")
    f.add_argument("--body", default="custom", help="body name stored in the model")
    f.add_argument("--aspect-ratio", type=float, default=None,
                   help="wing aspect ratio stored in the model (default: none)")  # fmt: skip
    f.add_argument("--lasso-alpha", type=float, default=None,
                   help="Lasso regularisation weight (default: the fit's own, "
                        "morphdrone.aero.fit.DEFAULT_LASSO_ALPHA)")  # fmt: skip
    f.add_argument("--no-refit", action="store_true", help="pure Lasso (no least-squares refit)")
    f.add_argument(
        "--convention",
        choices=("ours", "paper"),
        default="ours",
        help="axes and signs of the CSV: ours (FRD, alpha/beta columns) or the paper's published "
        "tables (alpha_deg/beta_deg columns, converted by morphdrone.aero.conventions.from_paper)",
    )
    f.add_argument(
        "--moment-offset",
        type=float,
        default=0.0,
        metavar="CHORDS",
        help="with --convention paper: move the moment reference this many chords aft (needs "
        "--aspect-ratio); 0.085 puts the paper's wing moments at the wing's centroid, where its "
        "aero frame is (default 0: the moments as the published code applies them)",
    )
    f.add_argument(
        "--terms",
        type=Path,
        default=None,
        help="file with one basis term name per line, a subset of the basis (default: the "
        "whole basis)",
    )
    f.set_defaults(func=_fit)

    r = sub.add_parser("rates", help="identify a model's rate-damping terms (VLM with body "
                       "rates) and write them into its rates block",
                       formatter_class=HelpFormatter)  # fmt: skip
    r.add_argument("model", type=Path, help="model YAML of the project's fuselage or of a "
                   "wing (its body and aspect ratio select the geometry of morphdrone aero "
                   "build)")  # fmt: skip
    r.add_argument("-o", "--output", type=Path, default=None,
                   help="model YAML to write (default: the input, in place)")  # fmt: skip
    r.set_defaults(func=_rates)

    p = sub.add_parser("plot", help="fitted surfaces against data points",
                       formatter_class=HelpFormatter)  # fmt: skip
    p.add_argument("model", type=Path, help="model YAML")
    p.add_argument("--data", type=Path, default=None,
                   help="database CSV to overlay (default: none)")  # fmt: skip
    p.add_argument(
        "--reynolds",
        type=float,
        default=None,
        help="Reynolds number of the surfaces (default: the model's reference)",
    )
    p.add_argument("-o", "--output", type=Path, required=True, help="figure (PNG)")
    p.set_defaults(func=_plot)

    w = sub.add_parser("fixed-wing", help="build and fit the aerodynamic model of a fixed-wing "
                       "design (AeroSandbox VLM + NeuralFoil, drag build-up)",
                       formatter_class=HelpFormatter)  # fmt: skip
    w.add_argument("design", help="a fixed-wing design YAML or a shipped one (bix3)")
    w.add_argument("-o", "--output", type=Path, required=True, help="model YAML to write")
    w.add_argument("--database", type=Path, default=None,
                   help="also write the VLM + NeuralFoil database CSV here")  # fmt: skip
    w.add_argument("--from-database", type=Path, default=None,
                   help="use this database CSV (written by --database for the same airframe) "
                   "instead of building it")  # fmt: skip
    w.set_defaults(func=_fixed_wing)
    return aero


def run(args) -> int:
    try:
        return args.func(args)
    except _BadInput as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="morphdrone")
    add_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return run(args)


if __name__ == "__main__":
    sys.exit(main())
