"""The affine response of a state to the task wrench, and the torque box it must stay in.

With the stiffness maps of :mod:`wrenchplan.statics.stiffness` (thesis 3.21/3.24, 3.36/3.37;
docs/method.md, "The stiffness analysis under the support contact") the joint torques and
the contact wrench are affine in the task wrench ``f_e``::

    tau_a(f_e) = tau_a0 + B_tau (f_e - f_e0),      f_c(f_e) = f_c0 + B_c (f_e - f_e0)

:class:`VertexResponse` holds those five arrays; :class:`TorqueBox` the limits they are
checked against. The vertex check (:mod:`wrenchplan.statics.feasibility`) and the polytopes
(:mod:`wrenchplan.statics.wrench_space`) take these two objects instead of long argument lists.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from ..arrays import readonly


@dataclass(frozen=True)
class VertexResponse:
    """``tau_a`` and ``f_c`` as affine functions of ``f_e`` around ``f_e0``.

    Attributes:
        f_e0: nominal task wrench ``f_e*`` ``(n_e,)`` [N] / [N m].
        tau_a0: nominal actuation ``tau_a*`` ``(n_a,)`` [N m].
        B_tau: ``d tau_a / d f_e`` ``(n_a, n_e)``.
        f_c0: nominal support wrench ``f_c*`` ``(n_c,)`` [N], or ``None`` (no contact).
        B_c: ``d f_c / d f_e`` ``(n_c, n_e)``, or ``None``.
    """

    f_e0: np.ndarray
    tau_a0: np.ndarray
    B_tau: np.ndarray
    f_c0: Optional[np.ndarray] = None
    B_c: Optional[np.ndarray] = None

    def __post_init__(self) -> None:
        for name in ("f_e0", "tau_a0", "B_tau", "f_c0", "B_c"):
            object.__setattr__(self, name, readonly(getattr(self, name)))

    @classmethod
    def from_maps(cls, maps, f_e0, tau_a0, f_c0=None) -> "VertexResponse":
        """From :class:`~wrenchplan.statics.stiffness.StiffnessMaps` (``B_c`` used when ``f_c0`` is given)."""
        return cls(f_e0, tau_a0, maps.B_tau, f_c0, None if f_c0 is None else maps.B_c)

    @property
    def with_contact(self) -> bool:
        return self.f_c0 is not None

    def tau_a(self, F: np.ndarray) -> np.ndarray:
        """Torques ``(N, n_a)`` at the wrenches ``F`` ``(N, n_e)``."""
        return self.tau_a0 + (np.atleast_2d(F) - self.f_e0) @ self.B_tau.T

    def f_c(self, F: np.ndarray) -> np.ndarray:
        """Contact wrenches ``(N, n_c)`` at the wrenches ``F`` ``(N, n_e)``."""
        return self.f_c0 + (np.atleast_2d(F) - self.f_e0) @ self.B_c.T


@dataclass(frozen=True)
class TorqueBox:
    """Joint torque limits (thesis 3.8) of the actuated joints, with names and units.

    Attributes:
        tau_min, tau_max: ``(n_a,)`` [N m] (prismatic joints: [N]).
        names: actuated joint names, in the order of ``tau_a``.
        units: ``"N m"`` or ``"N"`` per joint.
    """

    tau_min: np.ndarray
    tau_max: np.ndarray
    names: Tuple[str, ...]
    units: Tuple[str, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "tau_min", readonly(self.tau_min))
        object.__setattr__(self, "tau_max", readonly(self.tau_max))
        object.__setattr__(self, "names", tuple(self.names))
        object.__setattr__(self, "units", tuple(self.units))

    @classmethod
    def of(cls, model) -> "TorqueBox":
        """The box of a :class:`~wrenchplan.model.RobotModel`."""
        return cls(model.tau_min, model.tau_max, model.spec.actuated_joints, model.torque_units)

    @property
    def tau_lim(self) -> np.ndarray:
        """Half ranges ``(tau_max - tau_min) / 2`` (the weight ``D`` of 3.30)."""
        return 0.5 * (self.tau_max - self.tau_min)
