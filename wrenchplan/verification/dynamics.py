"""Forward dynamics of the whole robot and a fixed-step integrator.

Equations of motion (pinocchio ABA, ``pin.aba`` with external forces ``fext``)::

    M(q) qddot + C(q, qdot) qdot + g(q) = S_a tau_a - S_f (K_f q_f + B_f qdot_f)
                                          - J_c^T w_c - J_e^T w_e + tau_d

``w_c``, ``w_e`` are the wrenches the robot applies on the support and the wall (METHOD.md;
3 rows: a force [N], 6 rows: ``[force; moment]`` [N; N m] at the frame origin, world frame,
``J`` the LOCAL_WORLD_ALIGNED Jacobians), so the environment acts on the robot with ``-w``;
``tau_d`` an optional constant disturbance [N m]. Integrated with the **semi-implicit
(symplectic) Euler** rule at a fixed step ``h`` (1 ms = a 1 kHz controller):
``qdot+ = qdot + h qddot(q, qdot)``, ``q+ = q + h qdot+``. The contact wrenches and the
control are evaluated once per step (zero-order hold), as a 1 kHz controller would.
Symplectic Euler keeps the energy error of a conservative system bounded (no drift), with
an oscillation of order ``h``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
import pinocchio as pin

from ..arrays import readonly
from ..model import RobotModel
from .controller import WrenchController


def mechanical_energy(model: RobotModel, q: np.ndarray, v: np.ndarray) -> float:
    """Kinetic + gravity potential + base spring energy ``1/2 q_f^T K_f q_f`` [J]."""
    m, d = model.model, model.data
    ke = pin.computeKineticEnergy(m, d, q, v)
    pe = pin.computePotentialEnergy(m, d, q)
    qf = q[model.flex_idx]
    return float(ke + pe + 0.5 * qf @ model.spec.K_f @ qf)


@dataclass(frozen=True)
class SimulationRun:
    """Time series (every ``record_every`` steps) and per-step peaks of one simulation.

    Attributes:
        t: times [s]; q, v: configuration and velocity; q_f: base deflection [rad].
        f_e, f_d: measured and desired tool wrench on the wall ``(T, n_e)`` [N] ([N; N m]).
        f_r: the controller's (prefiltered) reference of ``f_d`` (``f_d`` without a prefilter).
        f_c: support wrench by the hand ``(T, n_c)`` [N] ([N; N m]) (zeros without support).
        friction_ratio: ``|f_t| / (mu f_n)`` (0 for the bilateral hold, inf when separated).
        slip: accumulated support slip [m]; slipping, in_contact: 0/1 flags at each sample.
        tau_cmd: commanded actuation (before saturation) [N m]; energy: mechanical energy [J].
        peak_utilization: per joint max ``|tau_cmd - mid| / tau_lim`` over every step [-].
        slip_time, separated_time: time sliding in contact / without contact [s].
        max_contact_force: max ``|f_c|_inf`` of the force rows over every step [N].
        max_contact_moment: the same for the moment rows of a 6-row grip [N m] (0 otherwise).
        diverged: the state became non-finite or exploded; the series stops there.
        dt: step [s].
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    q_f: np.ndarray
    f_e: np.ndarray
    f_d: np.ndarray
    f_r: np.ndarray
    f_c: np.ndarray
    friction_ratio: np.ndarray
    slip: np.ndarray
    slipping: np.ndarray
    in_contact: np.ndarray
    tau_cmd: np.ndarray
    energy: np.ndarray
    peak_utilization: np.ndarray
    slip_time: float
    separated_time: float
    max_contact_force: float
    max_contact_moment: float
    diverged: bool
    dt: float

    def __post_init__(self) -> None:
        for key, value in self.__dict__.items():
            if isinstance(value, np.ndarray):
                object.__setattr__(self, key, readonly(value))


class _Attachment:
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


def _index(idx: np.ndarray):
    """A slice when the indices are contiguous (faster in the loop), else the array."""
    if len(idx) and np.array_equal(idx, np.arange(idx[0], idx[0] + len(idx))):
        return slice(int(idx[0]), int(idx[0]) + len(idx))
    return idx


def simulate(model: RobotModel, q0: np.ndarray, v0: np.ndarray, dt: float, steps: int,
             controller: Optional[WrenchController] = None, support=None, wall=None,
             f_d: Optional[np.ndarray] = None, B_f: Optional[np.ndarray] = None,
             disturbance: Optional[np.ndarray] = None, base_spring: bool = True,
             record_every: int = 10, max_speed: float = 1e3) -> SimulationRun:
    """Integrate the closed loop for ``steps`` steps of ``dt`` [s].

    Args:
        q0, v0: initial state. controller: the wrench controller, or ``None`` (zero
            actuation). support: the support contact model (hand frame ``c``) or ``None``.
        wall: the task wall holding the tool (frame ``e``) or ``None``.
        f_d: ``(steps, n_e)`` desired tool force for the controller (default ``f_e*``).
        B_f: base damping ``(n_f, n_f)`` [N m s/rad] (``None``: undamped).
        disturbance: constant generalized force ``(n,)`` added on the robot [N m].
        base_spring: apply ``K_f`` (off only for special tests).
        record_every: sampling of the time series [steps].
        max_speed: ``|qdot|_inf`` [rad/s] beyond which the run counts as diverged.
    """
    M, d = model.model, model.data
    fi, ai = _index(model.flex_idx), _index(model.act_idx)
    fc_id, fe_id = model.support_frame, model.task_frame
    nf = model.n_f
    K_f = model.spec.K_f if base_spring else np.zeros((nf, nf))
    B_f = np.zeros((nf, nf)) if B_f is None else np.asarray(B_f, float)
    tau_d = np.zeros(model.nv) if disturbance is None else np.asarray(disturbance, float)
    mid, lim = 0.5 * (model.tau_max + model.tau_min), model.tau_lim
    n_e = len(controller.f_e0) if controller is not None else (wall.rows if wall is not None else 3)
    n_c = support.rows if support is not None else 3
    if f_d is None:
        f_d = np.tile(np.zeros(n_e) if controller is None else controller.f_e0, (steps, 1))
    q, v = np.array(q0, float), np.array(v0, float)
    fext = pin.StdVec_Force()
    fext.extend([pin.Force.Zero() for _ in range(M.njoints)])
    at_c, at_e = _Attachment(M, fc_id), _Attachment(M, fe_id)
    ref_c, ref_e = fext[at_c.joint], fext[at_e.joint]  # set in place through .vector
    shared = at_c.joint == at_e.joint
    w_c = np.zeros(6)
    rec = {k: [] for k in ("t", "q", "v", "f_e", "f_d", "f_r", "f_c", "ratio", "slip", "slipping", "contact", "tau",
                           "energy")}
    peak = np.zeros(model.n_a)
    slip_steps = sep_steps = 0
    fc_peak, diverged = np.zeros(n_c), False
    tau = np.zeros(model.nv)
    world = pin.LOCAL_WORLD_ALIGNED
    for k in range(steps):
        pin.forwardKinematics(M, d, q, v)
        f_c = np.zeros(n_c)
        f_e = np.zeros(n_e)
        if support is not None:
            oMc = pin.updateFramePlacement(M, d, fc_id)
            f_c = support.wrench(oMc, pin.getFrameVelocity(M, d, fc_id, world).vector)
            w_c = at_c.wrench(d, f_c)
            ref_c.vector = w_c
            slip_steps += support.slipping
            sep_steps += not support.in_contact
            np.maximum(fc_peak, np.abs(f_c), out=fc_peak)
        if wall is not None or controller is not None:
            oMe = pin.updateFramePlacement(M, d, fe_id)
        if wall is not None:
            f_e = wall.wrench(oMe, pin.getFrameVelocity(M, d, fe_id, world).vector)
            w_e = at_e.wrench(d, f_e)
            ref_e.vector = w_e + w_c if shared else w_e
        tau[:] = tau_d
        tau[fi] -= K_f @ q[fi] + B_f @ v[fi]
        cmd = np.zeros(model.n_a)
        f_r = f_d[k]
        if controller is not None:
            applied, cmd = controller.command(q[ai], v[ai], controller.displacement(oMe), f_e, f_d[k], dt)
            tau[ai] += applied
            np.maximum(peak, np.abs(cmd - mid) / lim, out=peak)
            if controller.gains.reference_bandwidth > 0.0:
                f_r = controller.reference
        if k % record_every == 0:
            if not (np.all(np.isfinite(v)) and np.abs(v).max() < max_speed):
                diverged = True
                break
            ratio = support.friction_ratio(f_c) if support is not None else 0.0
            slip = support.slip if support is not None else 0.0
            for key, val in (("t", k * dt), ("q", q.copy()), ("v", v.copy()), ("f_e", f_e), ("f_d", f_d[k]),
                             ("f_r", np.array(f_r)), ("f_c", f_c), ("ratio", ratio), ("slip", slip), ("tau", cmd),
                             ("slipping", bool(support is not None and support.slipping)),
                             ("contact", bool(support is None or support.in_contact)),
                             ("energy", mechanical_energy(model, q, v))):
                rec[key].append(val)
        a = pin.aba(M, d, q, v, tau, fext)
        v = v + dt * a
        q = q + dt * v
    arr = {k: np.array(val) for k, val in rec.items()}
    return SimulationRun(
        arr["t"], arr["q"], arr["v"], arr["q"][:, fi], arr["f_e"], arr["f_d"], arr["f_r"], arr["f_c"], arr["ratio"],
        arr["slip"], arr["slipping"], arr["contact"], arr["tau"], arr["energy"], peak,
        slip_steps * dt, sep_steps * dt, float(fc_peak[:3].max()), float(fc_peak[3:].max(initial=0.0)),
        diverged, dt,
    )
