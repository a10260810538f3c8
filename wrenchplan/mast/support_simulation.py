"""Thesis Sec. 3.6.1(b), Figs. 3.6-3.7: a linearly increasing force at the right tool, held by
Chapter 2's controller without support vs Chapter 3's supported wrench control.

The robot pushes on the task with ``f_e(t) = (t / T) f_max`` (applied *by* the robot; the
environment pushes back with ``-f_e`` at the right tool). Both start at the solved plan
``(q*, tau_a*, f_c*, K_a*)`` of a ``tasks/mast`` file, shifted by the linear map to ``f_e = 0``.

* ``chapter2``: :class:`~wrenchplan.mast.controllers.ProposedController` (stage control 2.17 on
  ``x_s``, arm tracking 2.20 holding the plan's arm posture), no support contact: the force is
  unknown to it.
* ``chapter3``: the plan's control (3.9) with the feedforward (3.32) of the known force,
  ``tau_a = tau_a* + S^+ Lambda (f_e - f_e*) - K_a (q_a - q_a*) - B_a qdot_a - tau''`` (``tau''``:
  tool-position hold, see :func:`run_force_ramp`); the support hand is held by a spring-damper
  at its contact point (a 3-row :class:`~wrenchplan.sim.springs.PoseSpring`, ``k_contact`` [N/m],
  ``c_contact`` [N s/m], explicit: keep ``c_contact dt / m_tool < 2``), whose force is recorded
  to check the friction cone / grip box afterwards.

Torques are not clipped, so limit violations show as normalized torques above 1.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict

import numpy as np
import pinocchio as pin

from ..model import RobotModel
from ..sim.springs import ContactParams, PoseSpring
from ..statics.analysis import linearize
from .controllers import ArmReference, ProposedController, default_gains
from .robot import MastRobot
from .simulation import simulate


@dataclass(frozen=True)
class RampRun:
    """Time series of one controller: ``t`` [s], ``f_e`` (N, 3) [N], ``ee_error`` (N, 3) [m],
    ``tau_use`` (N, n_a) = tau_a / tau_max (signed), ``f_c`` (N, 3) [N] (zeros without support)."""

    controller: str
    t: np.ndarray
    f_e: np.ndarray
    ee_error: np.ndarray
    tau_use: np.ndarray
    f_c: np.ndarray

    def summary(self) -> Dict[str, float]:
        use = np.abs(self.tau_use)
        ee = np.linalg.norm(self.ee_error, axis=1)
        first = np.flatnonzero(use.max(axis=1) > 1.0)
        return {"final_ee_error_mm": 1e3 * float(ee[-1]), "max_ee_error_mm": 1e3 * float(ee.max()),
                "peak_torque_use": float(use.max()), "peak_stage_use": float(use[:, :2].max()),
                "first_violation_force_N": float(np.linalg.norm(self.f_e[first[0]])) if first.size else None}


def _support_force(robot: MastRobot, frame: int, spring: PoseSpring) -> np.ndarray:
    """Force of the hand at ``frame`` on the surface [N], ``k (p - a) + c v`` (the robot feels its
    opposite; ``robot.data`` must hold the placements and velocities)."""
    d = robot.data
    vel = pin.getFrameVelocity(robot.model, d, frame, pin.LOCAL_WORLD_ALIGNED).linear
    return spring.force(d.oMf[frame].translation, vel)


def run_force_ramp(robot: MastRobot, rm: RobotModel, q_star, tau_star, f_c_star, K_a, f_e_star, f_max,
                   duration: float = 5.0, dt: float = 1e-3, k_contact: float = 5e4, c_contact: float = 200.0,
                   record_every: int = 10, hold_stiffness: float = 2000.0, hold_damping: float = 100.0):
    """``{"chapter2": RampRun, "chapter3": RampRun}`` for the ramp ``f_e(t) = t/duration * f_max``.

    ``hold_stiffness`` [N/m], ``hold_damping`` [N s/m]: tool-position feedback of the Chapter 3
    controller, a virtual restoring force mapped like the task force, ``tau'' = -S^+ Lambda (K_h dxi_e
    + D_h dxi_e_dot)``, which divides the tool drift by ``1 + Lambda K_h`` (there is no task wall in
    this test to hold the tool, as (3.30) assumes; with ``K_h = 0`` the tool drifts by ``K_e^-1``
    times any model error)."""
    q_star, tau_star = np.asarray(q_star, float), np.asarray(tau_star, float)
    f_c_star, f_e_star, f_max = (np.asarray(x, float) for x in (f_c_star, f_e_star, f_max))
    K_a = np.asarray(K_a, float)
    K_a = np.diag(K_a) if K_a.ndim == 1 else K_a
    e, c = robot.task_frame, robot.support_frame
    _, maps = linearize(rm, q_star, f_c_star, f_e_star, K_a, 3, len(f_c_star))
    ff = maps.S_pinv @ maps.Lambda                       # tau' per unit df_e (3.32)
    q0 = q_star + maps.B_q @ (-f_e_star)                 # the plan's state at f_e = 0 (linear map)
    pin.framesForwardKinematics(robot.model, robot.data, q_star)
    ee_star = robot.data.oMf[e].translation.copy()
    spring = PoseSpring(ContactParams(k_contact, c_contact), robot.data.oMf[c].translation.copy())
    force = lambda t: min(max(t / duration, 0.0), 1.0) * f_max
    m_eff = 1.0 / np.diag(np.linalg.inv(robot.mass_matrix(q_star)))[robot.act]   # joint-wise effective inertia
    B_a = 2.0 * np.sqrt(np.diag(K_a) * m_eff)
    a = robot.act

    def chapter3(t, q, v, M, nle, ready=True):
        d = robot.data                                    # current after computeAllTerms (simulate)
        dxi = d.oMf[e].translation - ee_star
        dxi_dot = pin.getFrameVelocity(robot.model, d, e, pin.LOCAL_WORLD_ALIGNED).linear
        hold = ff @ (hold_stiffness * dxi + hold_damping * dxi_dot)
        return tau_star + ff @ (force(t) - f_e_star) - K_a @ (q[a] - q_star[a]) - B_a * v[a] - hold

    gains = default_gains(robot, q_star)
    chapter2 = ProposedController(robot, ArmReference.hold(q_star[robot.arms]), gains, q_star, saturate=False)
    runs = {}
    for name, ctrl, support in (("chapter2", chapter2, False), ("chapter3", chapter3, True)):
        fc_log = []

        def disturbance(t, support=support):
            out = [(e, -force(t))]
            if support:
                pin.updateFramePlacements(robot.model, robot.data)
                fc = _support_force(robot, c, spring)
                fc_log.append(fc)                        # force of the hand on the surface
                out.append((c, -fc))
            return out

        start = q0 if support else q_star
        sim = simulate(robot, start, np.zeros(robot.nv), ctrl, duration, dt, disturbance,
                       record_every=record_every, frames=(robot.model.frames[e].name,))
        f_e = np.array([force(t) for t in sim.t])
        ee_err = sim.frames[robot.model.frames[e].name] - ee_star
        fc = np.array(fc_log[::record_every])[: len(sim.t)] if support else np.zeros((len(sim.t), 3))
        if len(fc) < len(sim.t):
            fc = np.vstack([fc, np.repeat(fc[-1:], len(sim.t) - len(fc), axis=0)])
        runs[name] = RampRun(name, sim.t, f_e, ee_err, sim.tau_a / robot.tau_max, fc)
    return runs
