"""The mast telerobot (thesis Sec. 2.2): joint partition, the mast-stage end ``x_s``, statics, energy.

``q = [q_f; q_s; q_l; q_r]`` in pinocchio order (12 mast, 2 stage, 7 + 7 arm joints), as in
eq. (2.1). The mast springs act as ``tau_f = B_f qdot_f + K_f (q_f - q_f^0)``, ``q_f^0 = 0``.
``x_s`` (eq. 2.10) is the horizontal (world x, y) position of the frame ``stage_end``; the thesis
names its mast axis x, so its ``[x_s^y, x_s^z]`` are our ``[x, y]``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Tuple

import numpy as np
import pinocchio as pin

from ..errors import InputError, NumericalError
from ..model import RobotModel
from ..spec.robot_spec import RobotSpec

MAST_JOINTS: Tuple[str, ...] = tuple(f"mast_j{k}{ax}" for k in range(1, 7) for ax in "xy")
STAGE_JOINTS: Tuple[str, ...] = ("stage_yaw", "stage_slide")
LEFT_ARM_JOINTS: Tuple[str, ...] = tuple(f"left_iiwa_joint{i}" for i in range(1, 8))
RIGHT_ARM_JOINTS: Tuple[str, ...] = tuple(f"right_iiwa_joint{i}" for i in range(1, 8))
STAGE_END_FRAME = "stage_end"
MAST_SEGMENT_FRAMES: Tuple[str, ...] = tuple(f"mast_seg{k}" for k in range(7))
# a working posture of each arm (tool forward and down, elbow up) [rad]
ARM_POSTURE = np.array([0.0, 0.7, 0.0, -1.4, 0.0, 0.9, 0.0])


def default_robot_path() -> Path:
    """``robots/mast_iiwa.yaml`` of a source checkout."""
    return Path(__file__).resolve().parents[2] / "robots" / "mast_iiwa.yaml"


class MastRobot:
    """A :class:`RobotModel` of the mast telerobot plus the Chapter 2 index sets.

    Attributes (velocity indices into ``q``/``v``): ``mast``, ``stage``, ``left``, ``right``,
    ``arms`` (left then right), ``base`` = mast + stage (``q_base`` of eq. 2.10), ``act``
    (stage + arms, the order of ``tau_a``); ``Kf``/``Bf`` the ``(n, n)`` embedded mast
    stiffness [N m/rad] and damping [N m s/rad]; ``tau_min``/``tau_max`` over ``act``.
    """

    def __init__(self, spec: RobotSpec) -> None:
        self.rm = RobotModel(spec)
        self.model, self.data = self.rm.model, self.rm.data
        m = self.model

        def idx(names, key):
            out = []
            for n in names:
                if not m.existJointName(n):
                    raise InputError(f"joint '{n}' missing: not a mast telerobot", spec.source, key)
                out.append(m.joints[m.getJointId(n)].idx_v)
            return np.array(out, dtype=int)

        self.mast = idx(MAST_JOINTS, "flexible_joints")
        self.stage = idx(STAGE_JOINTS, "actuated_joints")
        self.left = idx(LEFT_ARM_JOINTS, "actuated_joints")
        self.right = idx(RIGHT_ARM_JOINTS, "actuated_joints")
        if list(self.rm.flex_idx) != list(self.mast):
            raise InputError("flexible_joints must be the 12 mast joints in order", spec.source, "flexible_joints")
        self.arms = np.concatenate([self.left, self.right])
        # slices (faster than index arrays) when the arm joints are contiguous in v, else the arrays
        a = self.arms
        self.arm_sl = slice(int(a[0]), int(a[-1]) + 1) if np.array_equal(a, np.arange(a[0], a[-1] + 1)) else a
        self.base = np.concatenate([self.mast, self.stage])
        self.act = np.asarray(self.rm.act_idx, dtype=int)
        self.nv = m.nv
        self.stage_end = self.rm.frame_id(STAGE_END_FRAME, "stage_end")
        self.task_frame = self.rm.task_frame
        self.support_frame = self.rm.support_frame
        self.Kf = self.rm.K_f_full()
        self.Bf = np.zeros((self.nv, self.nv))
        self.Bf[np.ix_(self.mast, self.mast)] = spec.B_f
        self.Kf_mast, self.Bf_mast = np.array(spec.K_f), np.array(spec.B_f)   # (12, 12) blocks
        self.tau_min, self.tau_max = self.rm.tau_min, self.rm.tau_max
        self.tau_lim = self.rm.tau_lim
        # positions of stage / arm joints inside tau_a (act order)
        pos = {int(v): k for k, v in enumerate(self.act)}
        self.act_stage = np.array([pos[int(v)] for v in self.stage])
        self.act_arms = np.array([pos[int(v)] for v in self.arms])

    # -------------------------------------------------------------- configurations
    def configuration(self, stage=(0.0, 0.0), left=ARM_POSTURE, right=ARM_POSTURE, mast=None) -> np.ndarray:
        """``q`` from its parts (mast default 0) [rad, m]."""
        q = np.zeros(self.nv)
        q[self.stage] = stage
        q[self.left] = left
        q[self.right] = right
        if mast is not None:
            q[self.mast] = mast
        return q

    def static_equilibrium(self, q: np.ndarray, tol: float = 1e-10, max_iter: int = 30) -> np.ndarray:
        """``q`` with the mast at rest under gravity: ``g_f(q) + K_f q_f = 0`` (Newton) [rad]."""
        m, d = self.model, self.data
        q = np.array(q, dtype=float)
        f = self.mast
        for _ in range(max_iter):
            r = pin.computeGeneralizedGravity(m, d, q)[f] + self.Kf[np.ix_(f, f)] @ q[f]
            if np.linalg.norm(r) < tol:
                return q
            Kg = pin.computeGeneralizedGravityDerivatives(m, d, q)[np.ix_(f, f)]
            q[f] -= np.linalg.solve(Kg + self.Kf[np.ix_(f, f)], r)
        raise NumericalError(f"mast static equilibrium did not converge (residual {np.linalg.norm(r):.2e})")

    # ----------------------------------------------------------------- kinematics
    def x_s(self, q: np.ndarray) -> np.ndarray:
        """``h(q) = x_s``: horizontal position of ``stage_end`` (eq. 2.10) [m]."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self.stage_end].translation[:2].copy()

    def J_h(self, q: np.ndarray) -> np.ndarray:
        """``Omega_perp = dh/dq`` (eq. 2.11): the 2 horizontal rows of the world-aligned Jacobian."""
        J = pin.computeFrameJacobian(self.model, self.data, q, self.stage_end, pin.LOCAL_WORLD_ALIGNED)
        return np.array(J[:2])

    def frame_position(self, q: np.ndarray, frame: int) -> np.ndarray:
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[frame].translation.copy()

    # --------------------------------------------------------------------- energy
    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        M = pin.crba(self.model, self.data, q)
        return np.triu(M) + np.triu(M, 1).T

    def energy(self, q: np.ndarray, v: np.ndarray) -> float:
        """Kinetic + gravity potential + mast spring energy [J]."""
        m, d = self.model, self.data
        kin = 0.5 * v @ self.mass_matrix(q) @ v
        pot = pin.computePotentialEnergy(m, d, q)
        return float(kin + pot + 0.5 * q @ self.Kf @ q)
