"""A shipped design of each registered model variant, for the tests that run every variant."""

from __future__ import annotations

import dataclasses

from morphdrone.design import load_builtin

KEYS = ("n0", "n1", "n2", "n3", "fw")
EXAMPLES = {"n1": "twist", "n2": "sweep_twist", "n3": "dihedral_sweep_twist", "fw": "bix3"}


def design_of(key: str):
    """The example of variant `key`. n0: the shipped rigid_wing trims nowhere (morphdrone trim
    rigid_wing), so the twist example's wing without its joint, moved aft and at 4 deg
    incidence, which flies level near 12 m/s."""
    if key == "n0":
        twist = load_builtin("twist")
        wing = dataclasses.replace(twist.wing, x=-0.37, pitch=-4.0)
        return dataclasses.replace(twist, joints=(), wing=wing, name="rigid_twist_wing")
    return load_builtin(EXAMPLES[key])
