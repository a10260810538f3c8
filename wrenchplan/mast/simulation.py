"""Forward dynamics of the 28-DoF mast telerobot (thesis eq. 2.1) with mast springs and dampers.

    M(q) qddot + C(q, qdot) qdot + g(q) + S_f (B_f qdot_f + K_f q_f) = S_a tau_a + sum_i J_i^T f_i

``f_i`` are external forces on the robot (world frame, at a frame origin) [N]. Two integrators,
step ``dt`` [s]:

* ``"implicit"`` (default, for 1 kHz closed loop): the mast spring/damper is taken at the new
  velocity (linearly implicit Euler), ``(M + dt B_f + dt^2 K_f) v+ = M v + dt (S_a tau_a + J^T f
  - C qdot - g - K_f q_f)``, ``q+ = q + dt v+``. Stable for the stiff, stiffness-proportionally
  damped upper mast modes (up to 160 Hz, damping ratio up to 2), which explicit Euler is not.
* ``"symplectic"``: semi-implicit (symplectic) Euler on pinocchio's ABA, ``v+ = v + dt
  ABA(q, v, tau)``, ``q+ = q + dt v+``: its energy error stays bounded and O(dt) (the energy test).

All joints are revolute or prismatic (``nq == nv``), so ``pin.integrate`` is ``q + dt v``.
The controller is called at every step as ``controller(t, q, v, M, nle, ready) -> tau_a`` (order
of ``robot.act``) with ``M`` and ``nle = C qdot + g`` at ``(q, v)``; ``ready=True`` says that
``robot.data`` holds ``computeAllTerms(q, v)`` and the frame placements (so the controller need
not recompute kinematics).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Dict, Optional, Sequence, Tuple

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dposv

from ..errors import InputError, NumericalError
from .robot import MastRobot

Controller = Callable[[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]
Disturbance = Callable[[float], Sequence[Tuple[int, np.ndarray]]]
INTEGRATORS = ("implicit", "symplectic")


@dataclass(frozen=True)
class SimulationResult:
    """Recorded time series (every ``record_every`` steps): ``t`` (N,) [s], ``q``/``v`` (N, n),
    ``tau_a`` (N, n_a) [N m, N], ``x_s`` (N, 2) [m], ``frames``: {name: (N, 3) positions} [m]."""

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    tau_a: np.ndarray
    x_s: np.ndarray
    frames: Dict[str, np.ndarray] = field(default_factory=dict)
    wall_time: float = 0.0     # [s] of the integration loop
    cpu_time: float = 0.0      # process CPU time of the loop [s] (less sensitive to machine load)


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


def generalized_force(robot: MastRobot, q: np.ndarray, forces, ready: bool = False) -> np.ndarray:
    """``sum_i J_i(q)^T f_i`` for point forces ``f_i`` (3,) at frame origins (world) [N m, N].

    ``ready``: ``robot.data`` already holds the joint Jacobians and frame placements at ``q``."""
    m, d = robot.model, robot.data
    tau = np.zeros(robot.nv)
    for frame, f in forces:
        f = np.asarray(f, dtype=float)
        if not f.any():
            continue
        if ready:
            J = pin.getFrameJacobian(m, d, frame, pin.LOCAL_WORLD_ALIGNED)
        else:
            J = pin.computeFrameJacobian(m, d, q, frame, pin.LOCAL_WORLD_ALIGNED)
        tau += J[:3].T @ f
    return tau


def simulate(
    robot: MastRobot,
    q0: np.ndarray,
    v0: np.ndarray,
    controller: Optional[Controller],
    duration: float,
    dt: float = 1e-3,
    disturbance: Optional[Disturbance] = None,
    integrator: str = "implicit",
    damping: bool = True,
    record_every: int = 1,
    frames: Sequence[str] = (),
) -> SimulationResult:
    """Integrate eq. (2.1) for ``duration`` [s]; ``controller=None`` means ``tau_a = 0``."""
    import time

    if integrator not in INTEGRATORS:
        raise InputError(f"unknown integrator '{integrator}'", key="integrator", choices=INTEGRATORS)
    if dt <= 0 or duration <= 0:
        raise InputError("dt and duration must be > 0", key="dt")
    m, d = robot.model, robot.data
    n, act = robot.nv, robot.act
    K = robot.Kf
    B = robot.Bf if damping else np.zeros_like(robot.Bf)
    frame_ids = {name: robot.rm.frame_id(name, "frames") for name in frames}
    steps = int(round(duration / dt))
    q, v = np.array(q0, dtype=float), np.array(v0, dtype=float)
    rec_t, rec_q, rec_v, rec_tau = [], [], [], []
    tau_a = np.zeros(len(act))
    stiff = dt * B + dt * dt * K          # implicit spring/damper terms (mast block only)
    start, cpu = time.perf_counter(), time.process_time()
    for k in range(steps + 1):
        t = k * dt
        M = nle = None
        if controller is not None or integrator == "implicit":
            pin.computeAllTerms(m, d, q, v)      # M, nle, g, joint Jacobians, placements
            pin.updateFramePlacements(m, d)
            M, nle = full_mass_matrix(d.M), d.nle.copy()
        # the disturbance before the controller: a controller may leave robot.data at another
        # state (e.g. the IMU estimate of ObservedController), the push acts at the true one
        tau_d = generalized_force(robot, q, disturbance(t), ready=M is not None) if disturbance is not None else 0.0
        if controller is not None:
            tau_a = np.asarray(controller(t, q, v, M, nle, True), dtype=float)
        if k % record_every == 0:
            rec_t.append(t), rec_q.append(q.copy()), rec_v.append(v.copy()), rec_tau.append(tau_a.copy())
        if k == steps:
            break
        tau = np.zeros(n)
        tau[act] = tau_a
        tau += tau_d
        if integrator == "implicit":
            v = spd_solve(M + stiff, M @ v + dt * (tau - nle - K @ q))
        else:
            v = v + dt * pin.aba(m, d, q, v, tau - K @ q - B @ v)
        q = q + dt * v
        if not np.all(np.isfinite(v)):
            raise NumericalError(f"simulation diverged at t = {t:.3f} s")
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    Q = np.array(rec_q)
    xs, fr = [], {name: [] for name in frame_ids}
    for qk in Q:
        pin.framesForwardKinematics(m, d, qk)
        xs.append(d.oMf[robot.stage_end].translation[:2].copy())
        for name, fid in frame_ids.items():
            fr[name].append(d.oMf[fid].translation.copy())
    return SimulationResult(
        t=np.array(rec_t), q=Q, v=np.array(rec_v), tau_a=np.array(rec_tau), x_s=np.array(xs),
        frames={k: np.array(val) for k, val in fr.items()}, wall_time=wall, cpu_time=cpu,
    )
