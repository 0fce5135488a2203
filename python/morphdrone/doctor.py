"""`morphdrone doctor`: what the installed C++ core was built with and what it runs on.

Reports the linear solvers (our LDL^T or only Ipopt's MUMPS), the BLAS/LAPACK libraries the core
has loaded, the native-code setting (-march=native or portable) and whether this processor has
the instructions it was compiled for, Ipopt's version and the compiler. A degraded build (no
LDL^T solver, the reference BLAS, instructions this processor lacks) is printed as a warning.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
from typing import Any

from . import __version__

# /proc/cpuinfo's names of the instruction sets build_info() lists
_CPU_FLAG = {"sse4.2": "sse4_2", "avx": "avx", "avx2": "avx2", "fma": "fma", "avx512f": "avx512f"}
_BLAS_RE = re.compile(r"lib(open)?blas|liblapack|libmkl|libblis|libflexiblas|libatlas")


def _loaded_libraries(pattern: re.Pattern[str]) -> list[str]:
    """Shared libraries of this process whose file name matches, outside Python's packages (so
    numpy's own bundled OpenBLAS is not taken for the core's)."""
    try:
        with open("/proc/self/maps", encoding="utf-8") as maps:
            paths = {line.split(None, 5)[5].strip() for line in maps if len(line.split()) >= 6}
    except OSError:
        return []
    found = [
        p
        for p in paths
        if pattern.search(os.path.basename(p))
        and "site-packages" not in p
        and "dist-packages" not in p
    ]
    return sorted(found)


def _blas_kind(path: str) -> str:
    if "openblas" in path:
        for variant in ("serial", "pthread", "openmp"):
            if f"openblas-{variant}" in path:
                return f"OpenBLAS ({variant})"
        return "OpenBLAS"
    if "mkl" in path:
        return "MKL"
    if "blis" in path:
        return "BLIS"
    if "flexiblas" in path:
        return "FlexiBLAS"
    if "atlas" in path:
        return "ATLAS"
    return "reference BLAS"


def _cpu_flags() -> set[str] | None:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as info:
            for line in info:
                if line.startswith("flags"):
                    return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return None


def collect() -> dict[str, Any]:
    """Everything `morphdrone doctor` reports, as a dict (`--json`). Raises ImportError when the
    compiled core cannot be loaded."""
    import importlib

    core = importlib.import_module("morphdrone._core")
    build = dict(core.build_info())
    libraries = _loaded_libraries(_BLAS_RE)
    blas = [p for p in libraries if "lapack" not in os.path.basename(p)]
    lapack = [p for p in libraries if "lapack" in os.path.basename(p)]
    cpu = _cpu_flags()
    missing = (
        None
        if cpu is None
        else [i for i in build["instruction_sets"] if _CPU_FLAG.get(i, i) not in cpu]
    )
    solvers = (["ldl"] if build["ldl"] else []) + ["mumps"]
    warnings = []
    if not build["ldl"]:
        warnings.append(
            "no LDL^T linear solver in this build (" + build["ldl_state"] + "): every "
            "trajectory optimisation runs on MUMPS, about 3 times slower; reinstall with "
            "`bash scripts/install.sh` (docs/install.md, troubleshooting)"
        )
    if blas and all(_blas_kind(p) == "reference BLAS" for p in blas):
        warnings.append(
            "the reference BLAS is loaded: MUMPS runs about 1.6 times slower than with OpenBLAS "
            "(apt-get install libopenblas0-serial)"
        )
    if missing:
        warnings.append(
            "the core was compiled for instructions this processor lacks ("
            + ", ".join(missing)
            + "): it may crash; rebuild here or build portably "
            "(-Ccmake.define.MORPHDRONE_NATIVE=OFF)"
        )
    return {
        "version": __version__,
        "python": {
            "executable": sys.executable,
            "prefix": sys.prefix,
            "version": sys.version.split()[0],
            "package": os.path.dirname(os.path.abspath(__file__)),
            "core": core.__file__,
        },
        "linear_solvers": solvers,
        "default_linear_solver": solvers[0],
        "build": build,
        "blas": [{"path": p, "kind": _blas_kind(p)} for p in blas],
        "lapack": lapack,
        "instruction_sets_missing_here": missing,
        "warnings": warnings,
    }


def summary(info: dict[str, Any]) -> str:
    """One line: linear solvers, BLAS and native-code setting (for --version)."""
    build = info["build"]
    blas = ", ".join(sorted({b["kind"] for b in info["blas"]})) or "unknown"
    native = build["arch_flags"] or "portable"
    return (
        f"linear solvers {'+'.join(info['linear_solvers'])} (default "
        f"{info['default_linear_solver']}), BLAS {blas}, native code {native}"
    )


def _basenames(libraries: str) -> str:
    return ", ".join(os.path.basename(p.strip()) for p in libraries.split(",") if p.strip())


def report(info: dict[str, Any]) -> str:
    build, py = info["build"], info["python"]
    isa = ", ".join(build["instruction_sets"]) or "baseline only"
    if info["instruction_sets_missing_here"] is None:
        here = "this processor's instructions unknown"
    elif info["instruction_sets_missing_here"]:
        here = "this processor LACKS " + ", ".join(info["instruction_sets_missing_here"])
    else:
        here = "this processor has them all"
    ldl = ("on: " + build["ldl_state"]) if build["ldl"] else build["ldl_state"]
    blas = "; ".join(f"{b['kind']} {b['path']}" for b in info["blas"]) or "none found loaded"
    rows = [
        ("Python", f"{py['executable']} ({py['version']}), package {py['package']}"),
        ("core", py["core"]),
        (
            "linear solvers",
            ", ".join(info["linear_solvers"]) + f" (default: {info['default_linear_solver']})",
        ),
        ("LDL^T solver", ldl),
        ("BLAS", blas),
        ("LAPACK", "; ".join(info["lapack"]) or "none found loaded"),
        ("BLAS/LAPACK link", build["lapack_libraries"]),
        (
            "native code",
            f"{build['arch_flags'] or 'portable (MORPHDRONE_NATIVE=OFF)'}: {isa}, Eigen "
            f"alignment {build['eigen_max_align_bytes']} bytes; {here}",
        ),
        ("Ipopt", f"{build['ipopt_version']} (linked with {_basenames(build['ipopt_libraries'])})"),
        ("Eigen", build["eigen_version"]),
        (
            "compiler",
            f"{build['compiler']}, {build['build_type']}, generated code "
            f"{build['generated_code_optimisation']}",
        ),
    ]
    lines = [f"morphdrone {info['version']}"]
    lines += [f"  {name:<17}{value}" for name, value in rows]
    lines += [f"warning: {w}" for w in info["warnings"]]
    return "\n".join(lines)


def add_parser(sub: argparse._SubParsersAction) -> None:
    doc = sub.add_parser(
        "doctor",
        help="which linear solver, BLAS and native-code setting the installed core uses",
    )
    doc.add_argument("--json", action="store_true", help="print the facts as JSON")
    doc.add_argument(
        "--strict", action="store_true", help="exit 1 when there is a warning (default: exit 0)"
    )
    doc.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    try:
        info = collect()
    except ImportError as err:
        print(f"error: the compiled core morphdrone._core cannot be loaded: {err}", file=sys.stderr)
        return 1
    print(json.dumps(info, indent=2) if args.json else report(info))
    return 1 if args.strict and info["warnings"] else 0


class VersionAction(argparse.Action):
    """--version: the package's version and, when the core loads, its build in one line."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, **kw):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, **kw)

    def __call__(self, parser, namespace, values, option_string=None):
        try:
            line = f"morphdrone {__version__}: {summary(collect())}"
        except ImportError as err:
            line = f"morphdrone {__version__} (the compiled core cannot be loaded: {err})"
        print(line)
        parser.exit()
