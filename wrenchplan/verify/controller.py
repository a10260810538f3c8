"""The wrench controller of the thesis (3.9) with the PI wrench feedback (3.30).

In the METHOD.md convention (wrenches by the robot on the environment) the stiffness
relation (3.27)/(3.29) at the tool reads ``K_e dxi_e = S_e tau' - df_e`` with
``S_e = K_e J_e Kbar^-1 N_c S_a``. The control law is::

    tau_a = tau_a* - K_a (q_a - q_a*) - B_a qdot_a + tau'                         (3.9)
    tau'  = S_e^dagger [ K_e dxi_e + df_e^d - K_I int_0^t (df_e - df_e^d) ds ]     (3.30)

so that ``df_e - df_e^d + K_I int (df_e - df_e^d) = 0`` (3.31): the force error decays
with rate ``K_I`` [1/s]. ``S_e^dagger = D S_e^T (S_e D S_e^T)^-1 = S^+ Lambda`` (METHOD.md
maps), ``D = diag(tau_lim)``; ``dxi_e`` is the measured tool displacement from ``xi_e*``
[m], ``df_e`` the measured tool force (what the tool pushes on the wall) minus ``f_e*`` [N].
``S_e^dagger``, ``K_e`` are frozen at ``q*``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np
import pinocchio as pin

from ..model import RobotModel
from ..state import State
from ..stiffness import StiffnessMaps


@dataclass(frozen=True)
class ControllerGains:
    """Gains not fixed by the plan.

    Attributes:
        K_I: integral gain of (3.30) [1/s] (times the identity); 0 disables the integral.
        damping_ratio: ``zeta`` of the joint damping ``B_a = 2 zeta sqrt(K_a,ii M_ii(q*))``
            [N m s/rad] (``M`` the joint-space inertia, pinocchio ``crba``).
        wrench_feedback: include ``tau'`` at all (off: pure (3.9) impedance around ``q*``).
        saturate: clip the command to ``[tau_min, tau_max]`` (the peak utilization reported
            is that of the unclipped command).
    """

    K_I: float = 10.0
    damping_ratio: float = 0.7
    wrench_feedback: bool = True
    saturate: bool = True


class WrenchController:
    """Joint torques of the actuated joints from the measured state and tool force.

    Holds the integral of the force error as its only state (:attr:`integral` [N s]).
    """

    def __init__(self, tau_a0: np.ndarray, q_a0: np.ndarray, K_a: np.ndarray, B_a: np.ndarray,
                 S_e_pinv: np.ndarray, K_e: np.ndarray, K_I: np.ndarray, f_e0: np.ndarray, p_e0: np.ndarray,
                 tau_min: np.ndarray, tau_max: np.ndarray, gains: ControllerGains = ControllerGains()) -> None:
        self.tau_a0, self.q_a0 = np.asarray(tau_a0, float), np.asarray(q_a0, float)
        self.K_a, self.B_a = np.asarray(K_a, float), np.asarray(B_a, float)
        self.S_e_pinv, self.K_e, self.K_I = np.asarray(S_e_pinv, float), np.asarray(K_e, float), np.asarray(K_I, float)
        self.f_e0, self.p_e0 = np.asarray(f_e0, float), np.asarray(p_e0, float)
        self.tau_min, self.tau_max = np.asarray(tau_min, float), np.asarray(tau_max, float)
        self.gains = gains
        self.integral = np.zeros(len(self.f_e0))

    def reset(self) -> None:
        self.integral[:] = 0.0

    def wrench_feedback(self, dxi_e: np.ndarray, f_e: np.ndarray, f_d: np.ndarray) -> np.ndarray:
        """``tau'`` of (3.30) [N m] for the current integral."""
        if not self.gains.wrench_feedback:
            return np.zeros(len(self.tau_a0))
        return self.S_e_pinv @ (self.K_e @ dxi_e + (f_d - self.f_e0) - self.K_I @ self.integral)

    def command(self, q_a: np.ndarray, v_a: np.ndarray, dxi_e: np.ndarray, f_e: np.ndarray,
                f_d: np.ndarray, dt: float) -> Tuple[np.ndarray, np.ndarray]:
        """``(tau_a applied, tau_a commanded)`` [N m]; then advances the integral by ``dt`` [s].

        Args:
            q_a, v_a: actuated joint positions [rad] and velocities [rad/s].
            dxi_e: tool displacement from ``xi_e*`` [m] (``(n_e,)``).
            f_e: measured tool force on the wall [N]; f_d: desired tool force [N].
        """
        tau = self.tau_a0 - self.K_a @ (q_a - self.q_a0) - self.B_a @ v_a
        if self.gains.wrench_feedback:
            tau += self.wrench_feedback(dxi_e, f_e, f_d)
            self.integral += dt * (f_e - f_d)
        applied = np.minimum(np.maximum(tau, self.tau_min), self.tau_max) if self.gains.saturate else tau
        return applied, tau


def joint_damping(model: RobotModel, q: np.ndarray, K_a: np.ndarray, zeta: float) -> np.ndarray:
    """``B_a = diag(2 zeta sqrt(K_a,ii M_ii(q)))`` [N m s/rad]."""
    M = pin.crba(model.model, model.data, q)
    m_aa = np.diag(M)[model.act_idx]
    return np.diag(2.0 * zeta * np.sqrt(np.maximum(np.diag(K_a), 0.0) * m_aa))


def build_controller(model: RobotModel, state: State, maps: StiffnessMaps, f_e0: np.ndarray,
                     p_e0: np.ndarray, gains: ControllerGains = ControllerGains(),
                     B_a: Optional[np.ndarray] = None) -> WrenchController:
    """The controller of a plan: ``tau_a*``, ``q_a*``, ``K_a`` from the state, ``S_e^dagger``
    and ``K_e`` from its stiffness maps at ``q*``, ``B_a`` from :func:`joint_damping`."""
    n_e = len(f_e0)
    B = joint_damping(model, state.q, state.K_a, gains.damping_ratio) if B_a is None else B_a
    return WrenchController(state.tau_a, state.q[model.act_idx], state.K_a, B,
                            maps.S_pinv @ maps.Lambda, maps.K_e, gains.K_I * np.eye(n_e), f_e0, p_e0,
                            model.tau_min, model.tau_max, gains)


def feedback_map(maps: StiffnessMaps) -> np.ndarray:
    """``S_e^dagger = S^+ Lambda`` ``(n_a, n_e)``: the range of ``tau'`` at rest (closure ``controller``)."""
    return maps.S_pinv @ maps.Lambda
