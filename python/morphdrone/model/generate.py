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


def functions_of_variant(n: int) -> list[ca.Function]:
    model = SymbolicModel(n)
    return [*model_functions(model), *knot_derivatives(model)]


def generate(out: Path, variants=VARIANTS) -> list[Path]:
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
    parser.add_argument("--variants", type=int, nargs="*", default=list(VARIANTS))
    args = parser.parse_args(argv)
    generate(args.out, args.variants)
    return 0


if __name__ == "__main__":
    sys.exit(main())
