"""Build step: generate the C code of every model variant with CasADi.

Run by CMake (``python -m morphdrone.model.generate --out DIR``) with the source tree on
PYTHONPATH; the generated files live only in the build tree. One C file per function, so the build
compiles them in parallel.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import casadi as ca

from .functions import model_functions
from .knot import knot_derivatives
from .symbolic import SymbolicModel

VARIANTS = (0, 1, 2, 3)
FIXED_WING = "fw"  # the fixed-wing variant (model/fixed_wing.py): md_model_fw_*, md_knot_fw*
ALL_VARIANTS = (*VARIANTS, FIXED_WING)


def _renamed(f: ca.Function, old: str, new: str) -> ca.Function:
    args = f.sx_in()
    return ca.Function(f.name().replace(old, new), args, f.call(args), f.name_in(), f.name_out())


def functions_of_variant(n: int | str) -> list[ca.Function]:
    if n == FIXED_WING:
        from .fixed_wing import FixedWingModel

        model = FixedWingModel()
        fs = [*model_functions(model), *knot_derivatives(model)]
        # model_functions and knot_function name variants "n<N>"; this one is "fw".
        return [_renamed(f, "_nfw", "_fw") for f in fs]
    model = SymbolicModel(int(n))
    return [*model_functions(model), *knot_derivatives(model)]


def generate(out: Path, variants=ALL_VARIANTS) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for n in variants:
        for f in functions_of_variant(n):
            name = f.name()
            gen = ca.CodeGenerator(name + ".c", {"with_header": True, "casadi_int": "long long"})
            gen.add(f)
            gen.generate(str(out) + "/")
            written.append(out / (name + ".c"))
            print(f"generated {name}: {f.n_instructions()} instructions", file=sys.stderr)
    return written


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument(
        "--variants",
        nargs="*",
        default=list(ALL_VARIANTS),
        help="joints per wing 0..3 and/or 'fw' (fixed wing)",
    )
    args = parser.parse_args(argv)
    variants = [v if v == FIXED_WING else int(v) for v in map(str, args.variants)]
    generate(args.out, variants)
    return 0


if __name__ == "__main__":
    sys.exit(main())
