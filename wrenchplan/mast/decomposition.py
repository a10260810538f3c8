"""Passive decomposition of the mast telerobot (thesis Sec. 2.3.2, eqs. 2.5-2.13).

With ``h(q) = x_s`` (eq. 2.10) and ``Omega_perp = J_h`` (eq. 2.11, 2 x n):

    Lambda      = (J_h M^-1 J_h^T)^-1                      = M_E       (shape inertia, 2 x 2) [kg]
    Delta_perp  = M^-1 J_h^T Lambda                                    (n x 2)
    Delta_top   = orthonormal basis of Null(J_h) (eq. 2.12)             (n x (n-2))
    S           = [Delta_top, Delta_perp],  qdot = S [nu_L; nu_E],  nu_E = d x_s/dt
    S^T M S     = blockdiag(M_L, M_E)                                  (eq. 2.9/2.13)

``Delta_top`` is built smoothly in ``q`` (needed for ``Sdot``): with ``J_h = [J_mast, J_stage, 0]``
and ``J_stage`` invertible, ``N = [I; -J_stage^-1 J_mast]`` spans the null space of the base block
(eq. 2.12: arms untouched), orthonormalised as ``N (N^T N)^-1/2``.

Shape-system Coriolis terms without differentiating ``S`` (``J_h S = [0, I]`` gives
``Delta_perp^T M Sdot = -Lambda Jdot_h S``):

    C_E             = Delta_perp^T C Delta_perp - Lambda Jdot_h Delta_perp
    C_E nu_E + C_EL nu_L = Delta_perp^T C qdot - Lambda Jdot_h qdot
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import NumericalError
from .robot import MastRobot


@dataclass(frozen=True)
class Decomposition:
    """The decomposition at one ``q`` (all arrays in the pinocchio velocity order)."""

    J_h: np.ndarray         # (2, n) Omega_perp
    Lambda: np.ndarray      # (2, 2) M_E [kg]
    Delta_perp: np.ndarray  # (n, 2)
    Delta_top: np.ndarray   # (n, n-2)
    M: np.ndarray           # (n, n) joint-space inertia

    @property
    def S(self) -> np.ndarray:
        return np.hstack([self.Delta_top, self.Delta_perp])

    @property
    def M_L(self) -> np.ndarray:
        return self.Delta_top.T @ self.M @ self.Delta_top

    @property
    def M_E(self) -> np.ndarray:
        return self.Lambda

    def velocities(self, v: np.ndarray):
        """``(nu_L, nu_E)`` with ``qdot = S nu``; ``nu_E = J_h qdot`` (eq. 2.8)."""
        nu_E = self.J_h @ v
        Omega_top = np.linalg.solve(self.M_L, self.Delta_top.T @ self.M)
        return Omega_top @ v, nu_E

    def stage_gain(self, robot: MastRobot) -> np.ndarray:
        """``D_E^s = Delta_perp^T S_a`` restricted to the stage joints (eq. 2.14), 2 x 2."""
        return self.Delta_perp[robot.stage].T


def null_basis(robot: MastRobot, J_h: np.ndarray) -> np.ndarray:
    """Orthonormal, smooth basis of ``Null(J_h)`` of the block form (2.12), ``(n, n-2)``."""
    n = robot.nv
    J_m, J_s = J_h[:, robot.mast], J_h[:, robot.stage]
    if abs(np.linalg.det(J_s)) < 1e-9:
        raise NumericalError("the stage cannot move x_s (J_stage singular): stage radius zero?")
    base = np.vstack([np.eye(len(robot.mast)), -np.linalg.solve(J_s, J_m)])   # (14, 12)
    w, V = np.linalg.eigh(base.T @ base)
    base = base @ (V / np.sqrt(w)) @ V.T
    D = np.zeros((n, n - 2))
    D[np.ix_(robot.base, np.arange(len(robot.mast)))] = base
    rest = np.arange(len(robot.mast), n - 2)
    D[robot.arms, rest] = 1.0
    return D


def shape_projection(robot: MastRobot, q: np.ndarray, M: np.ndarray):
    """``(J_h, Lambda, Delta_perp)`` at ``q`` (eq. 2.8): all the shape system needs."""
    J_h = robot.J_h(q)
    Minv_JT = np.linalg.solve(M, J_h.T)
    Lambda = np.linalg.inv(J_h @ Minv_JT)
    Lambda = 0.5 * (Lambda + Lambda.T)
    return J_h, Lambda, Minv_JT @ Lambda


def decompose(robot: MastRobot, q: np.ndarray, M: np.ndarray | None = None) -> Decomposition:
    """The passive decomposition at ``q`` (eqs. 2.8, 2.11, 2.12)."""
    if M is None:
        M = robot.mass_matrix(q)
    J_h, Lambda, Delta_perp = shape_projection(robot, q, M)
    return Decomposition(J_h=J_h, Lambda=Lambda, Delta_perp=Delta_perp, Delta_top=null_basis(robot, J_h), M=M)


def jacobian_time_variation(robot: MastRobot, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``Jdot_h`` (2 x n): time derivative of the world-aligned ``J_h`` along ``v``."""
    m, d = robot.model, robot.data
    pin.computeJointJacobiansTimeVariation(m, d, q, v)
    pin.updateFramePlacements(m, d)
    return np.array(pin.getFrameJacobianTimeVariation(m, d, robot.stage_end, pin.LOCAL_WORLD_ALIGNED)[:2])


def coriolis_matrix(robot: MastRobot, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Pinocchio ``computeCoriolisMatrix`` ``C(q, qdot)`` with ``Mdot - 2C`` skew."""
    return np.array(pin.computeCoriolisMatrix(robot.model, robot.data, q, v))


def shape_coriolis(Lambda: np.ndarray, Delta_perp: np.ndarray, C: np.ndarray, Jdot_h: np.ndarray, v: np.ndarray):
    """``(C_E, C_E nu_E + C_EL nu_L)`` of the shape system (eq. 2.13) [kg/s, N]."""
    Dp = Delta_perp
    C_E = Dp.T @ C @ Dp - Lambda @ Jdot_h @ Dp
    bias = Dp.T @ (C @ v) - Lambda @ (Jdot_h @ v)
    return C_E, bias
