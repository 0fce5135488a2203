"""The drone's multibody model: described numerically, written once in CasADi, generated as C at
build time and evaluated by the C++ core. `Model` is the Python face of that core."""

from __future__ import annotations

import threading

import numpy as np

from .description import ModelDescription
from .parameters import Environment
from .variants import VARIANTS, ModelVariant, as_description, get_variant, pack, variant_of

__all__ = [
    "Model",
    "ModelDescription",
    "Environment",
    "pack",
    "VARIANTS",
    "ModelVariant",
    "as_description",
    "get_variant",
    "variant_of",
]


class Model:
    """A drone's model, numpy in and out, over the compiled core.

    Conventions follow Pinocchio's free flyer: ``qpos = [p, quaternion (w x y z), s]`` and
    ``qvel = [v, omega, s_dot]`` with v and omega in base coordinates."""

    def __init__(self, design_or_description, environment: Environment | None = None):
        desc = as_description(design_or_description)
        self.description = desc
        self.variant = variant_of(desc)
        self.environment = environment or Environment()
        self.parameters = self.variant.pack(desc, self.environment)
        self.core = self.variant.core_model(self.parameters)
        self._local = threading.local()  # one work buffer per thread

    @property
    def _data(self):
        from .. import _core

        data = getattr(self._local, "data", None)
        if data is None:
            data = self._local.data = _core.Data(self.core)
        return data

    @property
    def nq(self) -> int:
        return self.core.nq

    @property
    def nv(self) -> int:
        return self.core.nv

    @property
    def n_joints(self) -> int:
        return self.core.n_joints

    def neutral(self) -> np.ndarray:
        q = np.zeros(self.nq)
        q[3] = 1.0
        return q

    def rnea(self, qpos, qvel, qacc) -> np.ndarray:
        from .. import _core

        return _core.rnea(self.core, self._data, _vec(qpos), _vec(qvel), _vec(qacc))

    def mass_matrix(self, qpos) -> np.ndarray:
        from .. import _core

        return _core.mass_matrix(self.core, self._data, _vec(qpos))

    def bias(self, qpos, qvel) -> np.ndarray:
        """Coriolis, centrifugal, gravity and viscous joint friction."""
        from .. import _core

        return _core.bias(self.core, self._data, _vec(qpos), _vec(qvel))

    def kinematics(self, qpos):
        """World poses of the aero frames (fuselage, right, left) and propeller frame, and the
        world positions of the six collision points."""
        from .. import _core

        return _core.kinematics(self.core, self._data, _vec(qpos))

    def frame_jacobians(self, qpos) -> np.ndarray:
        """(24, nv): per frame (aero x3, propeller), world linear and angular velocity rows."""
        from .. import _core

        return _core.frame_jacobians(self.core, self._data, _vec(qpos))

    def aero(self, qpos, qvel):
        """Generalised aerodynamic force and (alpha, beta) of each body."""
        from .. import _core

        return _core.aero(self.core, self._data, _vec(qpos), _vec(qvel))

    def propulsion_wrench(self, thrust: float) -> np.ndarray:
        from .. import _core

        return _core.propulsion_wrench(self.core, self._data, float(thrust))

    def power(self, qvel, tau, thrust: float) -> np.ndarray:
        """Electrical power [W]: propeller, then each servomotor."""
        from .. import _core

        return _core.power(self.core, self._data, _vec(qvel), _vec(tau), float(thrust))


def _vec(x) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(x, dtype=float).ravel())
