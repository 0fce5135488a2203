"""morphdrone: co-design of morphing-wing drones (Bergonti et al., ICRA 2024) as a tool.

The package is importable without its compiled core (the code generator runs at build time from
the source tree); the C++ evaluator and solver are loaded on first use.
"""

from __future__ import annotations

__version__ = "0.1.0"


_LAZY = {"solve": "morphdrone.solver", "SolveOptions": "morphdrone.solver",
         "Solver": "morphdrone.solver",
         "Trajectory": "morphdrone.solver", "Model": "morphdrone.model",
         "Design": "morphdrone.design"}  # fmt: skip


def __getattr__(name: str):
    # Lazy access to the compiled core and what needs it, so that `python -m
    # morphdrone.model.generate` works in the build before the extension exists.
    import importlib

    if name == "_core":
        return importlib.import_module("morphdrone._core")
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'morphdrone' has no attribute {name!r}")
