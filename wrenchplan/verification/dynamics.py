"""The closed loop of ``verify --simulate`` on the simulation core (:mod:`wrenchplan.sim`).

Equations of motion (pinocchio ABA, ``pin.aba`` with external forces ``fext``)::

    M(q) qddot + C(q, qdot) qdot + g(q) = S_a tau_a - S_f (K_f q_f + B_f qdot_f)
                                          - J_c^T w_c - J_e^T w_e + tau_d

``w_c``, ``w_e`` are the wrenches the robot applies on the support and the wall (docs/method.md;
3 rows: a force [N], 6 rows: ``[force; moment]`` [N; N m] at the frame origin, world frame,
``J`` the LOCAL_WORLD_ALIGNED Jacobians), so the environment acts on the robot with ``-w``;
``tau_d`` an optional constant disturbance [N m]. Integrated with the **semi-implicit
(symplectic) Euler** rule at a fixed step ``h`` (1 ms = a 1 kHz controller):
``qdot+ = qdot + h qddot(q, qdot)``, ``q+ = q + h qdot+``. The contact wrenches and the
control are evaluated once per step (zero-order hold), as a 1 kHz controller would.
Symplectic Euler keeps the energy error of a conservative system bounded (no drift), with
an oscillation of order ``h``. The loop, the ABA step, the ``fext`` attachment of the contact
wrenches and the recorder are the core's (:func:`wrenchplan.sim.integrator.integrate`); this
module states what one step loads and what is recorded.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
import pinocchio as pin

from ..arrays import readonly
from ..model import RobotModel
from ..sim.integrator import integrate, semi_implicit_velocity
from ..sim.robot import Dynamics, FrameWrench, contiguous
from ..sim.series import TimeSeries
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
    dyn = Dynamics(model.model, model.data)
    M, d = dyn.model, dyn.data
    fi, ai = contiguous(model.flex_idx), contiguous(model.act_idx)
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
    fext = dyn.external_forces()
    at_c, at_e = FrameWrench(M, fc_id), FrameWrench(M, fe_id)
    ref_c, ref_e = fext[at_c.joint], fext[at_e.joint]  # set in place through .vector
    shared = at_c.joint == at_e.joint
    rec = TimeSeries(("t", "q", "v", "f_e", "f_d", "f_r", "f_c", "ratio", "slip", "slipping", "contact", "tau",
                      "energy"))
    peak = np.zeros(model.n_a)
    tau = np.zeros(model.nv)
    s = {"w_c": np.zeros(6), "slip_steps": 0, "sep_steps": 0, "fc_peak": np.zeros(n_c), "diverged": False}

    def load(k, t, q, v):
        """Contact wrenches into ``fext``, base spring/damper and control into ``tau`` (zero-order hold)."""
        dyn.kinematics(q, v)
        f_c = np.zeros(n_c)
        f_e = np.zeros(n_e)
        if support is not None:
            oMc = dyn.frame_placement(fc_id)
            f_c = support.wrench(oMc, dyn.frame_velocity(fc_id).vector)
            s["w_c"] = at_c.wrench(d, f_c)
            ref_c.vector = s["w_c"]
            s["slip_steps"] += support.slipping
            s["sep_steps"] += not support.in_contact
            np.maximum(s["fc_peak"], np.abs(f_c), out=s["fc_peak"])
        if wall is not None or controller is not None:
            oMe = dyn.frame_placement(fe_id)
        if wall is not None:
            f_e = wall.wrench(oMe, dyn.frame_velocity(fe_id).vector)
            w_e = at_e.wrench(d, f_e)
            ref_e.vector = w_e + s["w_c"] if shared else w_e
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
        s["last"] = (f_c, f_e, f_r, cmd)
        return tau

    def sample(k, t, q, v):
        if not (np.all(np.isfinite(v)) and np.abs(v).max() < max_speed):
            s["diverged"] = True
            return False
        f_c, f_e, f_r, cmd = s["last"]
        ratio = support.friction_ratio(f_c) if support is not None else 0.0
        slip = support.slip if support is not None else 0.0
        rec.add(t=k * dt, q=q.copy(), v=v.copy(), f_e=f_e, f_d=f_d[k], f_r=np.array(f_r), f_c=f_c, ratio=ratio,
                slip=slip, tau=cmd, slipping=bool(support is not None and support.slipping),
                contact=bool(support is None or support.in_contact), energy=mechanical_energy(model, q, v))
        return True

    def velocity(q, v, tau):
        return semi_implicit_velocity(v, dyn.aba(q, v, tau, fext), dt)

    integrate(q0, v0, dt, steps, load, velocity, sample, record_every)
    arr = rec.arrays()
    fc_peak = s["fc_peak"]
    return SimulationRun(
        arr["t"], arr["q"], arr["v"], arr["q"][:, fi], arr["f_e"], arr["f_d"], arr["f_r"], arr["f_c"], arr["ratio"],
        arr["slip"], arr["slipping"], arr["contact"], arr["tau"], arr["energy"], peak,
        s["slip_steps"] * dt, s["sep_steps"] * dt, float(fc_peak[:3].max()), float(fc_peak[3:].max(initial=0.0)),
        s["diverged"], dt,
    )
