"""Regenerate the shipped aerodynamic models (package data in morphdrone/aero/data):

    PYTHONPATH=python python -m morphdrone.aero.build_shipped [--keep-databases DIR]

builds the databases of every body (`morphdrone aero build`), fits each one
(`morphdrone aero fit`), identifies each body's rate-damping terms (`morphdrone aero rates`: VLM
with body rates) and writes fuselage.yaml and wing_ar<AR>.yaml. A few minutes.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from importlib import resources
from pathlib import Path

from morphdrone.aero.build import add_rate_terms, body_list, build_all, database_name
from morphdrone.aero.fit import fit_database, format_metrics
from morphdrone.aero.models import SHIPPED_PACKAGE, shipped_name


def source_info(geo) -> dict:
    import aerosandbox
    import neuralfoil

    return {
        "database": f"morphdrone aero build ({database_name(geo)})",
        "analysis": "AeroSandbox VortexLatticeMethod (quadratic forms) + NeuralFoil section drag",
        "aerosandbox": aerosandbox.__version__,
        "neuralfoil": getattr(neuralfoil, "__version__", "unknown"),
        "reference_point": "wing: centroid at mid-span, 0.172 c behind the leading edge"
        if geo.body == "wing"
        else "fuselage: centre of mass, 0.344 m behind the nose",
        "reference": {"area": geo.s_ref, "chord": geo.c_ref, "span": geo.b_ref},
        **({"tails": geo.notes} if geo.notes else {}),
    }


def build_shipped(out_dir: Path | None = None, database_dir: Path | None = None) -> list[Path]:
    out_dir = Path(out_dir or resources.files(SHIPPED_PACKAGE))
    with tempfile.TemporaryDirectory() as tmp:
        db_dir = Path(database_dir or tmp)
        paths = build_all(db_dir)
        written = []
        for geo in body_list():
            model = fit_database(
                paths[database_name(geo)],
                body=geo.body,
                aspect_ratio=geo.aspect_ratio,
                source_info=source_info(geo),
            )
            model.source["database"] = f"morphdrone aero build ({database_name(geo)})"
            add_rate_terms(model, geo)
            target = out_dir / shipped_name(geo.body, geo.aspect_ratio)
            model.to_yaml(target)
            print(f"{target.name}\n{format_metrics(model)}")
            written.append(target)
    return written


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m morphdrone.aero.build_shipped", description=__doc__
    )
    ap.add_argument("--out", type=Path, default=None, help="output directory (default: package)")
    ap.add_argument("--keep-databases", type=Path, default=None, help="also keep the CSVs here")
    args = ap.parse_args(argv)
    build_shipped(args.out, args.keep_databases)
    return 0


if __name__ == "__main__":
    sys.exit(main())
