"""A nominal state ``(q*, tau_a*, f_c*, K_a)`` of the robot (thesis Algorithm 1 output)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class State:
    """Nominal configuration and wrenches.

    Attributes:
        q: configuration ``(n,)`` in pinocchio order [rad] / [m].
        tau_a: nominal actuation ``(n_a,)`` [N m].
        f_c: nominal support wrench ``(n_c,)`` applied by the hand on the surface [N].
        K_a: active stiffness ``(n_a, n_a)`` [N m/rad].
    """

    q: np.ndarray
    tau_a: np.ndarray
    f_c: np.ndarray
    K_a: np.ndarray

    def __post_init__(self) -> None:
        for name in ("q", "tau_a", "f_c", "K_a"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
