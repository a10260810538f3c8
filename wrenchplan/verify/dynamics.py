"""Forward dynamics of the whole robot and a fixed-step integrator.

Equations of motion (pinocchio ABA, ``pin.aba`` with external forces ``fext``)::

    M(q) qddot + C(q, qdot) qdot + g(q) = S_a tau_a - S_f (K_f q_f + B_f qdot_f)
                                          - J_c^T f_c - J_e^T f_e + tau_d

``f_c``, ``f_e`` are the forces the robot applies on the support and the wall (METHOD.md),
so the environment acts on the robot with ``-f``; ``tau_d`` an optional constant
disturbance [N m]. Integrated with the **semi-implicit (symplectic) Euler** rule at a fixed
step ``h`` (1 ms = a 1 kHz controller): ``qdot+ = qdot + h qddot(q, qdot)``,
``q+ = q + h qdot+``. The contact forces and the control are evaluated once per step (zero-
order hold), as a 1 kHz controller would. Symplectic Euler keeps the energy error of a
conservative system bounded (no drift), with an oscillation of order ``h``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np
import pinocchio as pin

from ..model import RobotModel
from ..task_spec import ContactSpec
from .controller import WrenchController
from .trajectory import WrenchTrajectory


def _ro(a):
    a = np.asarray(a)
    a.setflags(write=False)
    return a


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
        f_e, f_d: measured and desired tool force on the wall [N].
        f_c: support force by the hand [N] (zeros without support contact).
        friction_ratio: ``|f_t| / (mu f_n)`` (0 for the bilateral hold, inf when separated).
        slip: accumulated support slip [m]; slipping, in_contact: flags at each sample.
        tau_cmd: commanded actuation (before saturation) [N m]; energy: mechanical energy [J].
        peak_utilization: per joint max ``|tau_cmd - mid| / tau_lim`` over every step [-].
        slip_time, separated_time: time sliding in contact / without contact [s].
        max_contact_force: max ``|f_c|_inf`` over every step [N].
        diverged: the state became non-finite or exploded; the series stops there.
        dt: step [s].
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    q_f: np.ndarray
    f_e: np.ndarray
    f_d: np.ndarray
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
    diverged: bool
    dt: float

    def __post_init__(self) -> None:
        for value in self.__dict__.values():
            if isinstance(value, np.ndarray):
                value.setflags(write=False)


class _Attachment:
    """Applies the environment's reaction ``-f`` at the origin of a frame through ``fext``.

    The force on the robot, ``-f`` (world), at the frame origin is, in the parent joint's
    local frame, ``(R_i^T (-f), t_if x R_i^T (-f))`` with ``R_i`` the joint rotation and
    ``t_if`` the frame offset in the joint frame (pinocchio ``frame.placement``).
    """

    def __init__(self, model: pin.Model, frame: int) -> None:
        fr = model.frames[frame]
        self.joint = fr.parentJoint
        t = np.array(fr.placement.translation)
        self.T = np.array([[0.0, -t[2], t[1]], [t[2], 0.0, -t[0]], [-t[1], t[0], 0.0]])

    def wrench(self, data: pin.Data, f_on_env: np.ndarray) -> np.ndarray:
        """The reaction as a local spatial force ``[f; n]`` of the parent joint."""
        fj = data.oMi[self.joint].rotation.T @ (-f_on_env)
        return np.concatenate([fj, self.T @ fj])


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
    n_e = 3 if controller is None else len(controller.f_e0)
    if f_d is None:
        f_d = np.tile(np.zeros(n_e) if controller is None else controller.f_e0, (steps, 1))
    p_e0 = None if controller is None else controller.p_e0
    q, v = np.array(q0, float), np.array(v0, float)
    fext = pin.StdVec_Force()
    fext.extend([pin.Force.Zero() for _ in range(M.njoints)])
    at_c, at_e = _Attachment(M, fc_id), _Attachment(M, fe_id)
    ref_c, ref_e = fext[at_c.joint], fext[at_e.joint]  # set in place through .vector
    shared = at_c.joint == at_e.joint
    w_c = np.zeros(6)
    rec = {k: [] for k in ("t", "q", "v", "f_e", "f_d", "f_c", "ratio", "slip", "slipping", "contact", "tau", "energy")}
    peak = np.zeros(model.n_a)
    slip_steps = sep_steps = 0
    fc_peak, diverged = np.zeros(3), False
    tau = np.zeros(model.nv)
    for k in range(steps):
        pin.forwardKinematics(M, d, q, v)
        f_c = np.zeros(3)
        f_e = np.zeros(n_e)
        if support is not None:
            oMc = pin.updateFramePlacement(M, d, fc_id)
            v_c = pin.getFrameVelocity(M, d, fc_id, pin.LOCAL_WORLD_ALIGNED).linear
            f_c = support.force(oMc.translation, v_c)
            w_c = at_c.wrench(d, f_c)
            ref_c.vector = w_c
            slip_steps += support.slipping
            sep_steps += not support.in_contact
            np.maximum(fc_peak, np.abs(f_c), out=fc_peak)
        if wall is not None or controller is not None:
            oMe = pin.updateFramePlacement(M, d, fe_id)
        if wall is not None:
            v_e = pin.getFrameVelocity(M, d, fe_id, pin.LOCAL_WORLD_ALIGNED).linear
            f_e = wall.force(oMe.translation, v_e)
            w_e = at_e.wrench(d, f_e)
            ref_e.vector = w_e + w_c if shared else w_e
        tau[:] = tau_d
        tau[fi] -= K_f @ q[fi] + B_f @ v[fi]
        cmd = np.zeros(model.n_a)
        if controller is not None:
            applied, cmd = controller.command(q[ai], v[ai], oMe.translation - p_e0, f_e, f_d[k], dt)
            tau[ai] += applied
            np.maximum(peak, np.abs(cmd - mid) / lim, out=peak)
        if k % record_every == 0:
            if not (np.all(np.isfinite(v)) and np.abs(v).max() < max_speed):
                diverged = True
                break
            ratio = support.friction_ratio(f_c) if support is not None else 0.0
            slip = support.slip if support is not None else 0.0
            for key, val in (("t", k * dt), ("q", q.copy()), ("v", v.copy()), ("f_e", f_e), ("f_d", f_d[k]),
                             ("f_c", f_c), ("ratio", ratio), ("slip", slip), ("tau", cmd),
                             ("slipping", bool(support is not None and support.slipping)),
                             ("contact", bool(support is None or support.in_contact)),
                             ("energy", mechanical_energy(model, q, v))):
                rec[key].append(val)
        a = pin.aba(M, d, q, v, tau, fext)
        v = v + dt * a
        q = q + dt * v
    arr = {k: np.array(val) for k, val in rec.items()}
    return SimulationRun(
        arr["t"], arr["q"], arr["v"], arr["q"][:, fi], arr["f_e"], arr["f_d"], arr["f_c"], arr["ratio"],
        arr["slip"], arr["slipping"], arr["contact"], arr["tau"], arr["energy"], peak,
        slip_steps * dt, sep_steps * dt, float(fc_peak.max()), diverged, dt,
    )


@dataclass(frozen=True)
class SimulationSummary:
    """Summary figures of a closed-loop run.

    Attributes:
        rms_error, max_error: tool force minus desired, per axis [N].
        peak_torque_utilization: max ``|tau_cmd - mid| / tau_lim`` over joints and time [-];
            ``per_joint`` the same per joint. max_slip_mm: support slip [mm].
        time_in_slip, time_separated: [s]. max_contact_force: max ``|f_c|_inf`` [N].
        max_base_deflection: max ``|q_f|`` [rad]. simulated_time, wall_time [s];
        real_time_factor: simulated per wall second. problems: why it fails (empty: passed).
        legs: per trajectory leg, max friction ratio, slip [mm], torque utilization, force error.
    """

    rms_error: np.ndarray
    max_error: np.ndarray
    peak_torque_utilization: float
    per_joint: np.ndarray
    max_slip_mm: float
    time_in_slip: float
    time_separated: float
    max_contact_force: float
    max_base_deflection: float
    diverged: bool
    simulated_time: float
    wall_time: float
    real_time_factor: float
    problems: Tuple[str, ...]
    legs: Tuple[dict, ...]

    @property
    def passed(self) -> bool:
        return not self.problems


def summarize_run(model: RobotModel, contact: ContactSpec, run: SimulationRun, traj: WrenchTrajectory,
                  slip_tol: float = 1e-4, wall_time: float = float("nan")) -> SimulationSummary:
    """Summary figures and, per trajectory leg, where the support slipped or a limit broke.

    Problems: divergence, slip beyond ``slip_tol`` [m], contact lost, a commanded torque
    beyond its limit, a bilateral support force beyond ``alpha`` [N].
    """
    c = contact
    mid = 0.5 * (model.tau_max + model.tau_min)
    err = run.f_e - run.f_d
    util = run.peak_utilization
    problems = []
    if run.diverged:
        problems.append(f"simulation diverged at t = {run.t[-1]:.3f} s")
    if run.slip[-1] > slip_tol:
        first = run.t[np.argmax(run.slip > slip_tol)]
        problems.append(f"support slipped {run.slip[-1] * 1e3:.2f} mm "
                        f"(first beyond {slip_tol * 1e3:g} mm at t = {first:.2f} s)")
    if run.separated_time > 0.0:
        problems.append(f"support contact lost for {run.separated_time:.3f} s")
    if util.max() > 1.0:
        j = int(np.argmax(util))
        problems.append(f"torque limit exceeded: {model.spec.actuated_joints[j]} at {util[j]:.3f} of its limit")
    if c.type == "bilateral" and run.max_contact_force > c.alpha:
        problems.append(f"support force {run.max_contact_force:.2f} N beyond alpha = {c.alpha:g} N")
    legs = []
    for i in range(len(traj.times) - 1):
        a, b = traj.times[i], traj.times[i + 1]
        sel = (run.t >= a) & (run.t <= b)
        if not np.any(sel):
            continue
        r = run.friction_ratio[sel]
        legs.append({"from": traj.labels[i], "to": traj.labels[i + 1], "t": [a, b],
                     "max_friction_ratio": float(np.max(np.where(np.isfinite(r), r, np.nan), initial=0.0)),
                     "slip_mm": float((run.slip[sel][-1] - run.slip[sel][0]) * 1e3),
                     "max_torque_utilization": float(np.max(np.abs(run.tau_cmd[sel] - mid) / model.tau_lim)),
                     "max_force_error": float(np.abs(err[sel]).max())})
    sim_t = float(run.t[-1] + run.dt) if len(run.t) else 0.0
    return SimulationSummary(
        np.sqrt(np.mean(err ** 2, axis=0)), np.abs(err).max(axis=0), float(util.max()), util,
        float(run.slip[-1] * 1e3), run.slip_time, run.separated_time, run.max_contact_force,
        float(np.abs(run.q_f).max()), run.diverged, sim_t, wall_time, sim_t / max(wall_time, 1e-9),
        tuple(problems), tuple(legs))
