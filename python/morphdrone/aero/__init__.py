"""Aerodynamics of morphdrone: conventions, databases, identification and fitted models.

Public API (imported lazily so that `morphdrone.aero.conventions` stays light):
``fit_database``, ``AeroModel``, ``load_model``, ``load_shipped``, ``as_description``.
"""

from __future__ import annotations

_LAZY = {
    "fit_database": "morphdrone.aero.fit",
    "AeroModel": "morphdrone.aero.models",
    "load_model": "morphdrone.aero.models",
    "load_shipped": "morphdrone.aero.models",
    "as_description": "morphdrone.aero.models",
    "read_database": "morphdrone.aero.database",
    "AeroDatabaseError": "morphdrone.aero.database",
    "AeroModelError": "morphdrone.aero.models",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'morphdrone.aero' has no attribute {name!r}")
