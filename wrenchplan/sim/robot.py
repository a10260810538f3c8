"""What the simulation core needs from a robot, and how external wrenches enter the dynamics.

:class:`Dynamics` is the boundary between the core and a robot wrapper
(:class:`wrenchplan.model.RobotModel`, :class:`wrenchplan.mast.robot.MastRobot`; both hold a
pinocchio ``model``/``data``): the joint-space terms of

    M(q) qddot + h(q, qdot) = tau + sum_i J_i^T f_i

(``M`` by CRBA, ``h = C qdot + g`` [N m, N]), the forward dynamics ``qddot = ABA(q, qdot, tau,
fext)``, and the frame placements, world-aligned (LOCAL_WORLD_ALIGNED) velocities
``[v; omega]`` [m/s; rad/s] and Jacobians. External forces enter either as joint spatial
forces through ``fext`` of ABA (:class:`FrameWrench`) or as generalized forces ``J^T f``
(:meth:`Dynamics.generalized_force`).
"""

from __future__ import annotations

from typing import Iterable, Optional, Tuple

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dposv

WORLD = pin.LOCAL_WORLD_ALIGNED


def spd_solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``A^-1 b`` for a symmetric positive definite ``A`` (LAPACK ``dposv``: little call overhead)."""
    _, x, info = dposv(A, b)
    return x if info == 0 else np.linalg.solve(A, b)


def full_mass_matrix(M: np.ndarray) -> np.ndarray:
    """A symmetric copy of pinocchio's ``data.M`` (older versions fill the upper triangle only)."""
    M = np.array(M)
    if M[-1, 0] == 0.0 and M[0, -1] != 0.0:
        il = np.tril_indices(len(M), -1)
        M[il] = M.T[il]
    return M


def contiguous(idx: np.ndarray):
    """A slice when the indices are contiguous (faster in a loop), else the array."""
    if len(idx) and np.array_equal(idx, np.arange(idx[0], idx[0] + len(idx))):
        return slice(int(idx[0]), int(idx[0]) + len(idx))
    return idx


class Dynamics:
    """The robot as the core sees it: a pinocchio ``model`` and its ``data`` (shared with the wrapper)."""

    def __init__(self, model: pin.Model, data: Optional[pin.Data] = None) -> None:
        self.model = model
        self.data = model.createData() if data is None else data
        self.nv = model.nv

    # ------------------------------------------------------------- joint space
    def kinematics(self, q: np.ndarray, v: np.ndarray) -> None:
        """Joint placements and velocities at ``(q, v)`` in ``data``."""
        pin.forwardKinematics(self.model, self.data, q, v)

    def all_terms(self, q: np.ndarray, v: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """``(M, h)`` at ``(q, v)``; ``data`` then also holds the joint Jacobians and every frame placement."""
        m, d = self.model, self.data
        pin.computeAllTerms(m, d, q, v)
        pin.updateFramePlacements(m, d)
        return full_mass_matrix(d.M), d.nle.copy()

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """``M(q)`` by CRBA, symmetrized from its upper triangle [kg m^2, kg]."""
        M = pin.crba(self.model, self.data, q)
        return np.triu(M) + np.triu(M, 1).T

    def nonlinear_effects(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``h(q, v) = C(q, v) v + g(q)`` [N m, N]."""
        return pin.nonLinearEffects(self.model, self.data, q, v)

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """``g(q)`` [N m, N]."""
        return pin.computeGeneralizedGravity(self.model, self.data, q)

    def aba(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, fext=None) -> np.ndarray:
        """``qddot = M^-1 (tau - h + sum J^T f)`` (ABA; ``fext`` joint spatial forces or ``None``)."""
        if fext is None:
            return pin.aba(self.model, self.data, q, v, tau)
        return pin.aba(self.model, self.data, q, v, tau, fext)

    # ------------------------------------------------------------------ frames
    def frame_placement(self, frame: int) -> pin.SE3:
        """``oM_frame`` from the joint placements in ``data`` (after :meth:`kinematics`)."""
        return pin.updateFramePlacement(self.model, self.data, frame)

    def frame_velocity(self, frame: int) -> pin.Motion:
        """World-aligned velocity ``[v; omega]`` of the frame (after :meth:`kinematics` with ``v``)."""
        return pin.getFrameVelocity(self.model, self.data, frame, WORLD)

    def frame_jacobian(self, q: np.ndarray, frame: int, ready: bool = False) -> np.ndarray:
        """World-aligned ``(6, nv)`` Jacobian; ``ready``: ``data`` already holds the joint Jacobians at ``q``."""
        if ready:
            return pin.getFrameJacobian(self.model, self.data, frame, WORLD)
        return pin.computeFrameJacobian(self.model, self.data, q, frame, WORLD)

    def frame_positions(self, Q: np.ndarray, frames: Iterable[int]) -> np.ndarray:
        """``(N, len(frames), 3)`` origins [m] of ``frames`` at each configuration of ``Q``."""
        m, d = self.model, self.data
        frames = list(frames)
        out = np.zeros((len(Q), len(frames), 3))
        for i, qk in enumerate(Q):
            pin.framesForwardKinematics(m, d, qk)
            for j, fid in enumerate(frames):
                out[i, j] = d.oMf[fid].translation
        return out

    def generalized_force(self, q: np.ndarray, forces, ready: bool = False) -> np.ndarray:
        """``sum_i J_i(q)^T f_i`` for point forces ``f_i`` (3,) at frame origins (world) [N m, N]."""
        tau = np.zeros(self.nv)
        for frame, f in forces:
            f = np.asarray(f, dtype=float)
            if not f.any():
                continue
            tau += self.frame_jacobian(q, frame, ready)[:3].T @ f
        return tau

    def external_forces(self) -> pin.StdVec_Force:
        """Zero joint spatial forces, one per joint, for :meth:`aba` (set through :class:`FrameWrench`)."""
        fext = pin.StdVec_Force()
        fext.extend([pin.Force.Zero() for _ in range(self.model.njoints)])
        return fext


class FrameWrench:
    """Applies the environment's reaction ``-w`` at the origin of a frame through ``fext``.

    The wrench on the robot, ``-w = -[f; n]`` (world), at the frame origin is, in the parent
    joint's local frame, ``(R_i^T (-f), R_i^T (-n) + t_if x R_i^T (-f))`` with ``R_i`` the
    joint rotation and ``t_if`` the frame offset in the joint frame (``frame.placement``).
    """

    def __init__(self, model: pin.Model, frame: int) -> None:
        fr = model.frames[frame]
        self.joint = fr.parentJoint
        t = np.array(fr.placement.translation)
        self.T = np.array([[0.0, -t[2], t[1]], [t[2], 0.0, -t[0]], [-t[1], t[0], 0.0]])

    def wrench(self, data: pin.Data, w_on_env: np.ndarray) -> np.ndarray:
        """The reaction to ``w_on_env`` (3 or 6 rows) as a local spatial force ``[f; n]`` of the parent joint."""
        Rt = data.oMi[self.joint].rotation.T
        fj = Rt @ (-w_on_env[:3])
        nj = self.T @ fj
        if len(w_on_env) == 6:
            nj = nj + Rt @ (-w_on_env[3:])
        return np.concatenate([fj, nj])
