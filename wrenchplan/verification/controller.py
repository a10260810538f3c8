"""The wrench controller of the thesis (3.9) with the PI wrench feedback (3.30).

In the docs/method.md convention (wrenches by the robot on the environment) the stiffness
relation (3.27)/(3.29) at the tool reads ``K_e dxi_e = S_e tau' - df_e`` with
``S_e = K_e J_e Kbar^-1 N_c S_a``. The control law is::

    tau_a = tau_a* - K_a (q_a - q_a*) - B_a qdot_a + tau'                         (3.9)
    tau'  = S_e^dagger [ K_e dxi_e + df_e^d - K_I int_0^t (df_e - df_e^d) ds ]     (3.30)

so that ``df_e - df_e^d + K_I int (df_e - df_e^d) = 0`` (3.31): the force error decays
with rate ``K_I`` [1/s].

Reference prefilter (not in the thesis): ``f_e^d`` enters (3.30) through a critically
damped second-order filter ``r'' = w_r^2 (f_e^d - r) - 2 w_r r'`` (``w_r`` =
:attr:`ControllerGains.reference_bandwidth` [rad/s]; 0 = off). Its impulse response
``w_r^2 t exp(-w_r t)`` is nonnegative with unit gain, so ``r(t)`` is a weighted mean of
past references and stays in the convex ``W_e^d`` the plan was checked for, while the kinks
of a piecewise-linear tour jolt the flexible base less (friction_I's plan of commit 2c31af6
slips 2.2 mm on the return to the apex without it, none with ``w_r`` = 10 rad/s, though
with only 0.15 N of friction slack left). Off by default: it lags the reference by
``2 / w_r`` [s]. ``S_e^dagger = D S_e^T (S_e D S_e^T)^-1 = S^+ Lambda`` (docs/method.md
maps), ``D = diag(tau_lim)``; ``dxi_e`` is the measured tool displacement from ``xi_e*``
[m] (with a 6-D task ``[dp; log3(R_e R_e*^T)]`` [m; rad], world frame, the coordinates of
the LOCAL_WORLD_ALIGNED Jacobian ``J_e``), ``df_e`` the measured tool wrench (what the tool
exerts on the wall) minus ``f_e*`` [N] ([N; N m]). ``S_e^dagger``, ``K_e`` are frozen at ``q*``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np
import pinocchio as pin

from ..model import RobotModel
from ..state import State
from ..statics.stiffness import StiffnessMaps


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
        reference_bandwidth: ``w_r`` of the reference prefilter [rad/s]; 0 feeds ``f_e^d``
            to (3.30) as it is.
    """

    K_I: float = 10.0
    damping_ratio: float = 0.7
    wrench_feedback: bool = True
    saturate: bool = True
    reference_bandwidth: float = 0.0


class WrenchController:
    """Joint torques of the actuated joints from the measured state and tool force.

    State: the integral of the force error (:attr:`integral` [N s]) and the reference
    prefilter (:attr:`reference`, its rate; started at ``f_e*`` at rest).
    """

    def __init__(self, tau_a0: np.ndarray, q_a0: np.ndarray, K_a: np.ndarray, B_a: np.ndarray,
                 S_e_pinv: np.ndarray, K_e: np.ndarray, K_I: np.ndarray, f_e0: np.ndarray, p_e0: np.ndarray,
                 tau_min: np.ndarray, tau_max: np.ndarray, gains: ControllerGains = ControllerGains(),
                 R_e0: Optional[np.ndarray] = None) -> None:
        self.tau_a0, self.q_a0 = np.asarray(tau_a0, float), np.asarray(q_a0, float)
        self.K_a, self.B_a = np.asarray(K_a, float), np.asarray(B_a, float)
        self.S_e_pinv, self.K_e, self.K_I = np.asarray(S_e_pinv, float), np.asarray(K_e, float), np.asarray(K_I, float)
        self.f_e0, self.p_e0 = np.asarray(f_e0, float), np.asarray(p_e0, float)
        self.R_e0 = np.eye(3) if R_e0 is None else np.asarray(R_e0, float)
        self.tau_min, self.tau_max = np.asarray(tau_min, float), np.asarray(tau_max, float)
        self.gains = gains
        self.integral = np.zeros(len(self.f_e0))
        self.reference, self.reference_rate = self.f_e0.copy(), np.zeros(len(self.f_e0))

    def reset(self) -> None:
        self.integral[:] = 0.0
        self.reference[:], self.reference_rate[:] = self.f_e0, 0.0

    def filter_reference(self, f_d: np.ndarray, dt: float) -> np.ndarray:
        """Advance the prefilter by ``dt`` [s] toward ``f_d``; return the filtered reference
        (``f_d`` itself when the bandwidth is 0)."""
        w = self.gains.reference_bandwidth
        if w <= 0.0:
            return f_d
        self.reference_rate += dt * (w * w * (f_d - self.reference) - 2.0 * w * self.reference_rate)
        self.reference += dt * self.reference_rate
        return self.reference

    def displacement(self, oMe: pin.SE3) -> np.ndarray:
        """``dxi_e`` ``(n_e,)``: ``p_e - p_e*`` [m], with 6 rows also ``log3(R_e R_e*^T)`` [rad]."""
        dp = oMe.translation - self.p_e0
        if len(self.f_e0) == 3:
            return dp
        return np.concatenate([dp, pin.log3(oMe.rotation @ self.R_e0.T)])

    def wrench_feedback(self, dxi_e: np.ndarray, f_d: np.ndarray) -> np.ndarray:
        """``tau'`` of (3.30) [N m] for the current integral (``f_d`` the desired wrench)."""
        if not self.gains.wrench_feedback:
            return np.zeros(len(self.tau_a0))
        return self.S_e_pinv @ (self.K_e @ dxi_e + (f_d - self.f_e0) - self.K_I @ self.integral)

    def command(self, q_a: np.ndarray, v_a: np.ndarray, dxi_e: np.ndarray, f_e: np.ndarray,
                f_d: np.ndarray, dt: float) -> Tuple[np.ndarray, np.ndarray]:
        """``(tau_a applied, tau_a commanded)`` [N m]; advances the prefilter and the integral by ``dt`` [s].

        Args:
            q_a, v_a: actuated joint positions [rad] and velocities [rad/s].
            dxi_e: tool displacement from ``xi_e*`` (:meth:`displacement`, ``(n_e,)``).
            f_e: measured tool wrench on the wall [N] ([N; N m]); f_d: desired tool wrench.
        """
        tau = self.tau_a0 - self.K_a @ (q_a - self.q_a0) - self.B_a @ v_a
        if self.gains.wrench_feedback:
            r = self.filter_reference(f_d, dt)
            tau += self.wrench_feedback(dxi_e, r)
            self.integral += dt * (f_e - r)
        applied = np.minimum(np.maximum(tau, self.tau_min), self.tau_max) if self.gains.saturate else tau
        return applied, tau


def joint_damping(model: RobotModel, q: np.ndarray, K_a: np.ndarray, zeta: float) -> np.ndarray:
    """``B_a = diag(2 zeta sqrt(K_a,ii M_ii(q)))`` [N m s/rad]."""
    M = pin.crba(model.model, model.data, q)
    m_aa = np.diag(M)[model.act_idx]
    return np.diag(2.0 * zeta * np.sqrt(np.maximum(np.diag(K_a), 0.0) * m_aa))


def build_controller(model: RobotModel, state: State, maps: StiffnessMaps, f_e0: np.ndarray,
                     p_e0: np.ndarray, gains: ControllerGains = ControllerGains(),
                     B_a: Optional[np.ndarray] = None, R_e0: Optional[np.ndarray] = None) -> WrenchController:
    """The controller of a plan: ``tau_a*``, ``q_a*``, ``K_a`` from the state, ``S_e^dagger``
    and ``K_e`` from its stiffness maps at ``q*``, ``B_a`` from :func:`joint_damping`;
    ``p_e0`` [m] (and ``R_e0`` for a 6-D task) the tool pose ``xi_e*``."""
    n_e = len(f_e0)
    B = joint_damping(model, state.q, state.K_a, gains.damping_ratio) if B_a is None else B_a
    return WrenchController(state.tau_a, state.q[model.act_idx], state.K_a, B,
                            maps.S_pinv @ maps.Lambda, maps.K_e, gains.K_I * np.eye(n_e), f_e0, p_e0,
                            model.tau_min, model.tau_max, gains, R_e0)


def feedback_map(maps: StiffnessMaps) -> np.ndarray:
    """``S_e^dagger = S^+ Lambda`` ``(n_a, n_e)``: the range of ``tau'`` at rest (closure ``controller``)."""
    return maps.S_pinv @ maps.Lambda
