"""Controllers of thesis Sec. 2.3.3 and 2.4 for the mast telerobot.

* :class:`ProposedController` -- arm tracking (2.20) on the arms, then the passivity-based
  stage control (2.17) on the shape system ``x_s``:

      tau_lr = M_lr qdd_d + C_lr qd_d - B_lr (qd - qd_d) - K_lr (q - q_d) + G_lr            (2.20)
      D_E^s tau_s = C_EL nu_L + G_E + Delta_perp^T S_f (B_f qd + K_f q_f)
                    - D_E^l tau_l - D_E^r tau_r - B_E xd_s - K_E (x_s - x_s^d)              (2.17)
      tau_s = D_E^s+ (...),  D_E^s+ = D_tau D_E^sT (D_E^s D_tau D_E^sT)^-1,  D_tau = diag(tau_lim)

  giving ``M_E xdd_s + C_E xd_s + B_E xd_s + K_E (x_s - x_s^d) = f_E`` (2.18). (The printed
  (2.17) has the sign of the ``B_E, K_E`` bracket flipped and ``G_L`` for ``G_E``; this is the
  version that yields (2.18).)
* :class:`ImpedanceController` -- (2.27) ``tau_a = G_a - B_a (qd_a - qd_a^d) - K_a (q_a - q_a^d)``,
  stage reference = its initial configuration.
* :class:`NoVibrationController` -- the arms as in (2.20), the stage held at its initial
  configuration by a joint PD with gravity compensation: the mast is damped only by ``B_f``.

All return ``tau_a`` in the order of ``robot.act`` (stage, left, right), clipped to the
torque limits when ``saturate`` is set. Units: N m (revolute), N (prismatic), m, rad, s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..sim.robot import spd_solve
from .decomposition import coriolis_matrix, shape_projection
from .robot import MastRobot

ARM_K = np.array([1500.0, 1500.0, 800.0, 800.0, 300.0, 100.0, 60.0])   # N m/rad per arm joint


@dataclass(frozen=True)
class ArmReference:
    """Desired arm trajectory on a uniform grid: ``q``, ``qd``, ``qdd`` (N, 14) in ``robot.arms``
    order [rad, rad/s, rad/s^2], sampled every ``dt`` [s] from ``t = 0`` (held after the end)."""

    dt: float
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray

    def at(self, t: float):
        k = min(max(int(round(t / self.dt)), 0), len(self.q) - 1)
        return self.q[k], self.qd[k], self.qdd[k]

    @staticmethod
    def hold(q_arms: np.ndarray) -> "ArmReference":
        z = np.zeros((1, len(q_arms)))
        return ArmReference(1.0, np.array([q_arms], dtype=float), z, z)


@dataclass(frozen=True)
class ControlGains:
    """``arm_K``, ``arm_B`` (14,) [N m/rad, N m s/rad]; ``stage_K``, ``stage_B`` (2,) joint-space
    gains of the stage lock/impedance; ``K_E``, ``B_E`` (2, 2) shape-system gains [N/m, N s/m]."""

    arm_K: np.ndarray
    arm_B: np.ndarray
    stage_K: np.ndarray
    stage_B: np.ndarray
    K_E: np.ndarray
    B_E: np.ndarray


def default_gains(robot: MastRobot, q0: np.ndarray, stage_hz: float = 5.0, shape_hz: float = 5.0,
                  zeta: float = 1.0) -> ControlGains:
    """Gains from the inertia at ``q0``: damping ``2 zeta sqrt(K m)`` with ``m = 1/(M^-1)_ii`` the
    joint's effective inertia (the smallest one, so that the explicit 1 kHz step stays stable);
    the stage lock and the shape system at ``stage_hz`` / ``shape_hz`` [Hz]."""
    M = robot.mass_matrix(q0)
    m_arm = 1.0 / np.diag(np.linalg.inv(M))[robot.arms]
    arm_K = np.concatenate([ARM_K, ARM_K])
    m_stage = np.diag(M)[robot.stage]
    w_s = 2 * np.pi * stage_hz
    J_h, Lambda, _ = shape_projection(robot, q0, M)
    w_e = 2 * np.pi * shape_hz
    return ControlGains(
        arm_K=arm_K, arm_B=2 * zeta * np.sqrt(arm_K * m_arm),
        stage_K=w_s ** 2 * m_stage, stage_B=2 * zeta * w_s * m_stage,
        K_E=w_e ** 2 * Lambda, B_E=2 * zeta * w_e * Lambda,
    )


def _prepare(robot: MastRobot, q, v, ready: bool):
    """Kinematics and gravity at ``(q, v)`` in ``robot.data`` (skipped if ``ready``); returns ``g``."""
    if not ready:
        pin.computeAllTerms(robot.model, robot.data, q, v)
        pin.updateFramePlacements(robot.model, robot.data)
    return robot.data.g.copy()


class _Base:
    def __init__(self, robot: MastRobot, reference: ArmReference, gains: ControlGains, q0: np.ndarray,
                 saturate: bool = True) -> None:
        self.robot, self.ref, self.gains, self.saturate = robot, reference, gains, saturate
        self.q_stage0 = np.array(q0[robot.stage], dtype=float)
        self.x_s_d = robot.x_s(q0)
        W = np.diag(robot.tau_lim[robot.act_stage])
        self._W = W

    def _finish(self, tau_a: np.ndarray) -> np.ndarray:
        if self.saturate:
            tau_a = np.clip(tau_a, self.robot.tau_min, self.robot.tau_max)
        return tau_a

    def _arm_tracking(self, t, q, v, M, C, g):
        """(2.20) for both arms, (14,) in ``robot.arms`` order."""
        G, a = self.gains, self.robot.arm_sl
        qd, qd_d, qdd_d = self.ref.at(t)
        Ma = M[a, a] if isinstance(a, slice) else M[np.ix_(a, a)]
        Ca = C[a, a] if isinstance(a, slice) else C[np.ix_(a, a)]
        return Ma @ qdd_d + Ca @ qd_d - G.arm_B * (v[a] - qd_d) - G.arm_K * (q[a] - qd) + g[a]

    def _stage_lock(self, q, v, g):
        r, G = self.robot, self.gains
        s = r.stage
        return g[s] - G.stage_B * v[s] - G.stage_K * (q[s] - self.q_stage0)


def _inv2(A: np.ndarray) -> np.ndarray:
    det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
    return np.array([[A[1, 1], -A[0, 1]], [-A[1, 0], A[0, 0]]]) / det


class ProposedController(_Base):
    """Arm tracking (2.20) + passivity-based stage control of ``x_s`` (2.17)."""

    def __call__(self, t, q, v, M, nle, ready=False):
        r, G = self.robot, self.gains
        m, d = r.model, r.data
        g = _prepare(r, q, v, ready)
        J_h = pin.getFrameJacobian(m, d, r.stage_end, pin.LOCAL_WORLD_ALIGNED)[:2]
        x_s = d.oMf[r.stage_end].translation[:2].copy()
        C = coriolis_matrix(r, q, v)
        pin.computeJointJacobiansTimeVariation(m, d, q, v)
        Jdot = pin.getFrameJacobianTimeVariation(m, d, r.stage_end, pin.LOCAL_WORLD_ALIGNED)[:2]
        tau_a = np.zeros(len(r.act))
        tau_arms = self._arm_tracking(t, q, v, M, C, g)
        Minv_JT = spd_solve(M, J_h.T)
        Lambda = _inv2(J_h @ Minv_JT)
        Dp = Minv_JT @ Lambda
        nu_E = J_h @ v
        w = v - Dp @ nu_E                                  # = Delta_top nu_L
        C_EL_nuL = Dp.T @ (C @ w) - Lambda @ (Jdot @ w)    # (eq. 2.13, see decomposition.py)
        f = r.mast
        mast_force = r.Kf_mast @ q[f] + r.Bf_mast @ v[f]  # K_f q_f + B_f qdot_f
        D_s = Dp[r.stage].T
        rhs = (C_EL_nuL + Dp.T @ g + Dp[f].T @ mast_force - Dp[r.arm_sl].T @ tau_arms
               - G.B_E @ nu_E - G.K_E @ (x_s - self.x_s_d))
        W = self._W
        D_pinv = W @ D_s.T @ _inv2(D_s @ W @ D_s.T)
        tau_a[r.act_stage] = D_pinv @ rhs
        tau_a[r.act_arms] = tau_arms
        return self._finish(tau_a)


class NoVibrationController(_Base):
    """Arm tracking (2.20); stage locked at its initial configuration (joint PD + gravity)."""

    def __call__(self, t, q, v, M, nle, ready=False):
        r = self.robot
        g = _prepare(r, q, v, ready)
        C = coriolis_matrix(r, q, v)
        tau_a = np.zeros(len(r.act))
        tau_a[r.act_arms] = self._arm_tracking(t, q, v, M, C, g)
        tau_a[r.act_stage] = self._stage_lock(q, v, g)
        return self._finish(tau_a)


class ImpedanceController(_Base):
    """Joint impedance (2.27) on the arms and the stage, gravity compensated."""

    def __call__(self, t, q, v, M, nle, ready=False):
        r, G = self.robot, self.gains
        g = _prepare(r, q, v, ready)
        qd, qd_d, _ = self.ref.at(t)
        a = r.arm_sl
        tau_a = np.zeros(len(r.act))
        tau_a[r.act_arms] = g[a] - G.arm_B * (v[a] - qd_d) - G.arm_K * (q[a] - qd)
        tau_a[r.act_stage] = self._stage_lock(q, v, g)
        return self._finish(tau_a)


CONTROLLERS = {"proposed": ProposedController, "impedance": ImpedanceController,
               "no_vibration_control": NoVibrationController}


def make_controller(name: str, robot: MastRobot, reference: ArmReference, gains: ControlGains,
                    q0: np.ndarray, saturate: bool = True):
    """A controller by name (one of :data:`CONTROLLERS`)."""
    return CONTROLLERS[name](robot, reference, gains, q0, saturate)
