"""The robot model: a thin wrapper of pinocchio's ``model``/``data`` for equation (E).

Conventions (docs/method.md): ``q = [q_f; q_a]`` in the *pinocchio joint order*, with the index
arrays :attr:`RobotModel.flex_idx` and :attr:`RobotModel.act_idx` playing the role of the
selection matrices ``S_f`` and ``S_a``. Wrenches are applied *by the robot on the
environment*, expressed in the world frame at the frame origin, ``[force; moment]``.
Jacobians are ``pin.LOCAL_WORLD_ALIGNED`` frame Jacobians.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence, Tuple

import numpy as np
import pinocchio as pin

from .errors import FrameNotFound, InputError, JointNotFound
from .native import native_stdout
from .spec.robot_spec import RobotSpec


def skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrix ``[v]x`` with ``[v]x w = v x w``."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _world_fixed_correction(J: np.ndarray, w6: np.ndarray) -> np.ndarray:
    """``J_lin^T [f]x J_ang + J_ang^T [m]x J_ang`` (LWA Jacobian ``J`` (6, n), ``w6 = [f; m]``):
    what keeping the wrench fixed in the world adds to pinocchio's body-following derivative."""
    Jl, Ja = J[:3], J[3:]
    return Jl.T @ skew(w6[:3]) @ Ja + Ja.T @ skew(w6[3:]) @ Ja


@dataclass(frozen=True)
class GeometricStiffness:
    """Parts of ``K_geo`` (thesis 3.16, docs/method.md sign convention), each ``(n, n)`` [N m/rad].

    ``gravity = dg/dq``, ``contact = d(J_c^T f_c)/dq``, ``task = d(J_e^T f_e)/dq`` with the
    forces held fixed in the world frame.
    """

    gravity: np.ndarray
    contact: np.ndarray
    task: np.ndarray

    @property
    def total(self) -> np.ndarray:
        return self.gravity + self.contact + self.task



def joint_path(m: pin.Model, joint: int) -> Tuple[int, ...]:
    """``joint`` and its ancestors in the kinematic tree, nearest first, up to but without the
    universe (joint 0)."""
    out = []
    while joint > 0:
        out.append(joint)
        joint = m.parents[joint]
    return tuple(out)

class RobotModel:
    """Pinocchio model of the robot plus the spec's partition of joints and frames."""

    def __init__(self, spec: RobotSpec) -> None:
        self.spec = spec
        try:
            if spec.urdf_text is not None:
                self.urdf_text: str = spec.urdf_text
            else:
                self.urdf_text = Path(spec.urdf).read_text(encoding="utf-8")
            with native_stdout():
                self.model = pin.buildModelFromXML(self.urdf_text)
        except Exception as exc:  # pinocchio raises ValueError/RuntimeError on bad XML
            raise InputError(f"pinocchio cannot load the URDF: {exc}", spec.source, "urdf")
        self.data = self.model.createData()
        m = self.model
        if m.nq != m.nv:
            raise InputError(
                "only 1-DoF revolute or prismatic joints are supported (nq != nv)",
                spec.source,
                "urdf",
            )
        joint_names = list(m.names)[1:]
        for key, names in (("flexible_joints", spec.flexible_joints), ("actuated_joints", spec.actuated_joints)):
            for name in names:
                if name not in joint_names:
                    raise JointNotFound(name, joint_names, spec.source, key)
        overlap = set(spec.flexible_joints) & set(spec.actuated_joints)
        if overlap:
            raise InputError(f"joints both flexible and actuated: {sorted(overlap)}", spec.source, "actuated_joints")
        for name in spec.locked_joints:
            if name in joint_names:  # a locked joint is fixed in the URDF text; still movable = a bug
                raise InputError(f"locked joint '{name}' is still movable in the URDF", spec.source, "locked_joints")
        missing = [n for n in joint_names if n not in spec.flexible_joints and n not in spec.actuated_joints]
        if missing:
            raise InputError(
                f"joints named in none of flexible_joints, actuated_joints, locked_joints: {missing} "
                "(list each under one of these keys; locked_joints takes {joint or glob pattern: value})",
                spec.source, "actuated_joints",
            )
        self.joint_names: Tuple[str, ...] = tuple(joint_names)
        self.flex_idx = np.array([m.joints[m.getJointId(n)].idx_v for n in spec.flexible_joints], dtype=int)
        self.act_idx = np.array([m.joints[m.getJointId(n)].idx_v for n in spec.actuated_joints], dtype=int)
        self.nv = m.nv
        self.n_f = len(self.flex_idx)
        self.n_a = len(self.act_idx)
        if spec.K_f.shape != (self.n_f, self.n_f):
            raise InputError(f"K_f must be {self.n_f}x{self.n_f}, got {spec.K_f.shape}", spec.source, "K_f")
        if self.n_f and np.any(np.linalg.eigvalsh(0.5 * (spec.K_f + spec.K_f.T)) <= 0):
            raise InputError("K_f must be positive definite", spec.source, "K_f")
        self.support_frame = self.frame_id(spec.support_frame, "support_frame")
        self.task_frame = self.frame_id(spec.task_frame, "task_frame")
        self._init_limits()

    # ------------------------------------------------------------------ set-up
    def frame_id(self, name: str, key: str = "frame") -> int:
        """Frame id of ``name``, checked with ``model.existFrame``."""
        if not self.model.existFrame(name):
            links = [f.name for f in self.model.frames if f.type == pin.FrameType.BODY]
            raise FrameNotFound(name, links, self.spec.source, key)
        return self.model.getFrameId(name)

    def _init_limits(self) -> None:
        m, spec = self.model, self.spec
        lower = np.array(m.lowerPositionLimit, dtype=float)
        upper = np.array(m.upperPositionLimit, dtype=float)
        for name, (lo, hi) in spec.position_limits.items():
            if name not in self.joint_names:
                raise JointNotFound(name, self.joint_names, spec.source, "position_limits")
            i = m.joints[m.getJointId(name)].idx_q
            lower[i], upper[i] = lo, hi
        effort = np.array(m.effortLimit, dtype=float)[self.act_idx]
        tau_min, tau_max = -effort.copy(), effort.copy()
        for name, (lo, hi) in spec.torque_limits.items():
            if name not in spec.actuated_joints:
                raise JointNotFound(name, spec.actuated_joints, spec.source, "torque_limits")
            k = spec.actuated_joints.index(name)
            tau_min[k], tau_max[k] = lo, hi
        if np.any(tau_max <= tau_min):
            bad = [spec.actuated_joints[k] for k in np.flatnonzero(tau_max <= tau_min)]
            raise InputError(f"torque limits empty (max <= min) for {bad}", spec.source, "torque_limits")
        for arr in (lower, upper, tau_min, tau_max):
            arr.setflags(write=False)
        self.q_lower, self.q_upper = lower, upper
        self.tau_min, self.tau_max = tau_min, tau_max

    def is_prismatic(self, name: str) -> bool:
        """Whether the 1-DoF joint ``name`` is prismatic (else revolute)."""
        short = self.model.joints[self.model.getJointId(name)].shortname()
        return short in ("JointModelPX", "JointModelPY", "JointModelPZ") or "Prismatic" in short

    @property
    def torque_units(self) -> Tuple[str, ...]:
        """``"N m"`` for revolute, ``"N"`` for prismatic actuated joints."""
        return tuple("N" if self.is_prismatic(name) else "N m" for name in self.spec.actuated_joints)

    @property
    def tau_lim(self) -> np.ndarray:
        """Half range ``(tau_max - tau_min)/2`` of each actuated joint [N m] (thesis 3.30)."""
        return 0.5 * (self.tau_max - self.tau_min)

    @property
    def K_a_bounds(self) -> Tuple[np.ndarray, np.ndarray]:
        """Default diagonal bounds of ``K_a`` (3.34e), proportional to ``tau_lim`` [N m/rad]."""
        return self.spec.K_a_min_per_tau_lim * self.tau_lim, self.spec.K_a_max_per_tau_lim * self.tau_lim

    def K_f_full(self) -> np.ndarray:
        """``S_f K_f S_f^T`` as an ``(n, n)`` matrix (read-only, built once)."""
        if getattr(self, "_K_f_full", None) is None:
            out = np.zeros((self.nv, self.nv))
            out[np.ix_(self.flex_idx, self.flex_idx)] = self.spec.K_f
            out.setflags(write=False)
            self._K_f_full = out
        return self._K_f_full

    def embed_actuated(self, K_a: np.ndarray) -> np.ndarray:
        """``S_a K_a S_a^T`` as an ``(n, n)`` matrix."""
        if getattr(self, "_act_flat", None) is None:  # flat indices of the (act, act) block
            self._act_flat = (self.act_idx[:, None] * self.nv + self.act_idx[None, :]).ravel()
        K_a = np.asarray(K_a, dtype=float)
        if K_a.shape != (self.n_a, self.n_a):
            raise ValueError(f"K_a must be {self.n_a}x{self.n_a}, got {K_a.shape}")
        out = np.zeros((self.nv, self.nv))
        out.flat[self._act_flat] = K_a.ravel()
        return out

    def neutral(self) -> np.ndarray:
        """A configuration inside the limits: ``pin.neutral`` clipped to them."""
        return np.clip(pin.neutral(self.model), self.q_lower, self.q_upper)

    # --------------------------------------------------------------- kinematics
    def placement(self, q: np.ndarray, frame: int) -> pin.SE3:
        """``oMf``: pose of ``frame`` in the world at ``q``."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[frame].copy()

    def jacobian(self, q: np.ndarray, frame: int, rows: int = 6) -> np.ndarray:
        """World-aligned frame Jacobian ``(rows, n)``: 3 rows (point velocity) or 6."""
        J = pin.computeFrameJacobian(self.model, self.data, q, frame, pin.LOCAL_WORLD_ALIGNED)
        return np.array(J[:rows])

    def current_jacobian(self, frame: int, rows: int = 6) -> np.ndarray:
        """The world-aligned frame Jacobian ``(rows, n)`` at the configuration of the last
        kinematics pass (:meth:`static_torque`, :meth:`geometric_stiffness_total`)."""
        return np.array(pin.getFrameJacobian(self.model, self.data, frame, pin.LOCAL_WORLD_ALIGNED)[:rows])

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Generalized gravity ``g(q)`` [N m] (pinocchio ``computeGeneralizedGravity``)."""
        return np.array(pin.computeGeneralizedGravity(self.model, self.data, q))

    # ------------------------------------------------------------------ statics
    def static_torque(self, q: np.ndarray, wrenches: Sequence[Tuple[int, np.ndarray]]) -> np.ndarray:
        """``g(q) + S_f K_f q_f + sum_i J_i(q)^T w_i``: the left-hand side of (E) [N m].

        ``wrenches`` are ``(frame id, w)`` with ``w`` of length 3 (force) or 6
        (``[force; moment]``), applied by the robot, world frame, at the frame origin.
        One kinematics pass (``computeJointJacobians``) serves every frame Jacobian; after
        the call ``data.oMf`` holds the frame placements at ``q``.
        """
        m, d = self.model, self.data
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        tau = np.array(pin.computeGeneralizedGravity(m, d, q))
        tau[self.flex_idx] += self.spec.K_f @ q[self.flex_idx]
        for frame, w in wrenches:
            w = np.asarray(w, dtype=float)
            tau += pin.getFrameJacobian(m, d, frame, pin.LOCAL_WORLD_ALIGNED)[: len(w)].T @ w
        return tau

    def geometric_stiffness(
        self, q: np.ndarray, f_c: np.ndarray | None, f_e: np.ndarray | None
    ) -> GeometricStiffness:
        """``K_geo`` parts with the wrenches fixed in the world (docs/method.md, thesis 3.16).

        Pinocchio's ``computeStaticTorqueDerivatives`` differentiates ``J^T phi`` with the
        local spatial force ``phi`` following the body. For a wrench ``w = [f; m]`` fixed in the
        world, ``phi = R^T w`` and ``d(R^T v)/dq = R^T [v]x J_w`` adds
        ``J_lin^T [f]x J_ang + J_ang^T [m]x J_ang`` (LWA Jacobian blocks).
        """
        m, d = self.model, self.data
        Kg = np.array(pin.computeGeneralizedGravityDerivatives(m, d, q))
        parts = []
        for frame, w in ((self.support_frame, f_c), (self.task_frame, f_e)):
            if w is None or not np.any(w):
                parts.append(np.zeros((self.nv, self.nv)))
                continue
            w6 = np.zeros(6)
            w6[: len(w)] = w
            parts.append(self._world_wrench_stiffness(q, frame, w6, Kg))
        return GeometricStiffness(Kg, parts[0], parts[1])

    def geometric_stiffness_total(self, q: np.ndarray, f_c: np.ndarray | None, f_e: np.ndarray | None) -> np.ndarray:
        """``K_geo`` (thesis 3.16) summed, ``(n, n)`` [N m/rad]: the same matrix as
        ``geometric_stiffness(q, f_c, f_e).total`` from one ``computeStaticTorqueDerivatives``
        pass with both wrenches applied (instead of three passes), for the optimisers' inner loops."""
        m, d = self.model, self.data
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        fext = self._zero_forces()
        corr = np.zeros((self.nv, self.nv))
        touched = []
        try:  # the reused force vector is zero again on every way out, a bad wrench's error too
            for frame, w in ((self.support_frame, f_c), (self.task_frame, f_e)):
                if w is None or not np.asarray(w).any():
                    continue
                w6 = np.zeros(6)
                w6[: len(w)] = w
                joint = self._frame_parent(frame)[1]
                touched.append(joint)
                fext[joint] = fext[joint] + self._joint_force(frame, w6)
                corr += _world_fixed_correction(np.array(pin.getFrameJacobian(m, d, frame, pin.LOCAL_WORLD_ALIGNED)),
                                                w6)
            if not touched:
                return np.array(pin.computeGeneralizedGravityDerivatives(m, d, q))
            dtau = np.array(pin.computeStaticTorqueDerivatives(m, d, q, fext))
        finally:
            for j in touched:
                fext[j] = pin.Force.Zero()
        return dtau + corr

    def _zero_forces(self):
        """A reusable vector of zero spatial forces, one per joint."""
        if getattr(self, "_fext", None) is None:
            self._fext = pin.StdVec_Force()
            for _ in range(self.model.njoints):
                self._fext.append(pin.Force.Zero())
        return self._fext

    def _joint_force(self, frame: int, w6: np.ndarray) -> pin.Force:
        """The spatial force on ``frame``'s parent joint, in its frame, of the robot applying the
        world-fixed wrench ``w6`` at ``frame`` (``data.oMf`` placed): the environment pushes on
        the robot with ``-w``, and pinocchio's ``tau = g - sum J^T fext``."""
        placement, _ = self._frame_parent(frame)
        R = self.data.oMf[frame].rotation
        return -(placement.act(pin.Force(R.T @ w6[:3], R.T @ w6[3:])))

    def _frame_parent(self, frame: int):
        """``(placement in the parent joint, parent joint id)`` of ``frame``, read once."""
        cache = self.__dict__.setdefault("_frame_parents", {})
        if frame not in cache:
            fr = self.model.frames[frame]
            cache[frame] = (fr.placement.copy(), fr.parentJoint)
        return cache[frame]

    def _world_wrench_stiffness(self, q, frame, w6, Kg) -> np.ndarray:
        m, d = self.model, self.data
        pin.framesForwardKinematics(m, d, q)
        joint = self._frame_parent(frame)[1]
        fext = self._zero_forces()
        fext[joint] = self._joint_force(frame, w6)
        dtau = np.array(pin.computeStaticTorqueDerivatives(m, d, q, fext)) - Kg
        fext[joint] = pin.Force.Zero()
        return dtau + _world_fixed_correction(self.jacobian(q, frame, 6), w6)
