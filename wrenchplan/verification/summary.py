"""Summary figures of a closed-loop run and the reasons it fails (:func:`summarize_run`).

A run fails when it diverges, the support slips beyond ``slip_tol`` [m], the support
contact is lost, a commanded torque leaves its limit (``|tau_cmd - mid| > tau_lim``), or a
box-held support exceeds its box on the full wrench (``|f_c,j| > alpha`` [N] for the force
rows, ``> alpha_moment`` [N m] for the moment rows of a 6-row grip).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

import numpy as np

from ..arrays import readonly
from ..model import RobotModel
from .dynamics import SimulationRun
from .trajectory import WrenchTrajectory


def row_units(rows: int) -> Tuple[str, ...]:
    """``("N",) * 3`` plus ``("N m",) * 3`` for 6-row wrenches."""
    return ("N",) * 3 + ("N m",) * (rows - 3)


@dataclass(frozen=True)
class SimulationSummary:
    """Summary figures of a closed-loop run.

    Attributes:
        rms_error, max_error: tool wrench minus desired ``f_e^d``, per row [N] ([N m] for
            moments, see ``error_units``). rms_reference_error: tool wrench minus the
            controller's prefiltered reference (the loop's own tracking; equal to
            ``rms_error`` without a prefilter).
        peak_torque_utilization: max ``|tau_cmd - mid| / tau_lim`` over joints and time [-];
            ``per_joint`` the same per joint. max_slip_mm: support slip [mm].
        time_in_slip, time_separated: [s]. max_contact_force: max ``|f_c|_inf`` of the
        force rows [N]; max_contact_moment: of the moment rows [N m] (0 for 3 rows).
        max_base_deflection: max ``|q_f|`` [rad]. simulated_time, wall_time [s];
        real_time_factor: simulated per wall second. problems: why it fails (empty: passed).
        legs: per trajectory leg, max friction ratio, slip [mm], torque utilization, max
            force error [N] and moment error [N m].
        contact_slack_loss: how much of the support's slack the dynamics use up: max over
            time and constraints of ``slack(f_c^lin(f_r(t))) - slack(f_c(t))``, the quasi-static
            prediction ``f_c* + B_c (f_r - f_e*)`` at the controller's reference minus the
            simulated support wrench ([N], or [N m] for a grip moment row;
            ``contact_slack_loss_unit``); ``nan`` when no maps were given. A contact margin
            at least this large covers the dynamics of this tour.
    """

    rms_error: np.ndarray
    max_error: np.ndarray
    rms_reference_error: np.ndarray
    error_units: Tuple[str, ...]
    peak_torque_utilization: float
    per_joint: np.ndarray
    max_slip_mm: float
    time_in_slip: float
    time_separated: float
    max_contact_force: float
    max_contact_moment: float
    max_base_deflection: float
    diverged: bool
    simulated_time: float
    wall_time: float
    real_time_factor: float
    problems: Tuple[str, ...]
    legs: Tuple[dict, ...]
    contact_slack_loss: float = float("nan")
    contact_slack_loss_unit: str = "N"

    def __post_init__(self) -> None:
        for key in ("rms_error", "max_error", "rms_reference_error", "per_joint"):
            object.__setattr__(self, key, readonly(getattr(self, key)))

    @property
    def passed(self) -> bool:
        return not self.problems


def _leg(run: SimulationRun, traj: WrenchTrajectory, i: int, err: np.ndarray, mid, lim):
    a, b = traj.times[i], traj.times[i + 1]
    sel = (run.t >= a) & (run.t <= b)
    if not np.any(sel):
        return None
    r = run.friction_ratio[sel]
    out = {"from": traj.labels[i], "to": traj.labels[i + 1], "t": [a, b],
           "max_friction_ratio": float(np.max(np.where(np.isfinite(r), r, np.nan), initial=0.0)),
           "slip_mm": float((run.slip[sel][-1] - run.slip[sel][0]) * 1e3),
           "max_torque_utilization": float(np.max(np.abs(run.tau_cmd[sel] - mid) / lim)),
           "max_force_error": float(np.abs(err[sel][:, :3]).max())}
    if err.shape[1] == 6:
        out["max_moment_error"] = float(np.abs(err[sel][:, 3:]).max())
    return out


def contact_slack_loss(contact, run: SimulationRun, f_c0: np.ndarray, B_c: np.ndarray, f_e0: np.ndarray):
    """``(loss, unit)``: max over samples and constraints of the quasi-static contact slack at
    the controller's reference minus the simulated one (see :class:`SimulationSummary`)."""
    static = contact.slacks(f_c0 + (run.f_r - f_e0) @ np.asarray(B_c).T)
    loss = static - contact.slacks(run.f_c)
    j = int(np.argmax(loss.max(axis=0)))
    return float(loss[:, j].max()), contact.units()[j]


def summarize_run(model: RobotModel, contact, run: SimulationRun, traj: WrenchTrajectory,
                  slip_tol: float = 1e-4, wall_time: float = float("nan"), maps=None,
                  f_c0=None, f_e0=None) -> SimulationSummary:
    """Summary figures and, per trajectory leg, where the support slipped or a limit broke.

    ``contact`` is the plan's contact model (:mod:`wrenchplan.contacts`); its
    ``box_bounds()`` (``None`` for a cone) bounds the simulated support wrench. With the
    plan's stiffness ``maps`` and ``f_c0``, ``f_e0`` also the dynamic contact slack loss.
    """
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
    box = contact.box_bounds()
    if box is not None:
        if run.max_contact_force > box[0]:
            problems.append(f"support force {run.max_contact_force:.2f} N beyond alpha = {box[0]:g} N")
        if len(box) == 6 and run.max_contact_moment > box[3]:
            problems.append(f"support moment {run.max_contact_moment:.2f} N m beyond alpha_moment = {box[3]:g} N m")
    legs = [leg for i in range(len(traj.times) - 1)
            if (leg := _leg(run, traj, i, err, mid, model.tau_lim)) is not None]
    sim_t = float(run.t[-1] + run.dt) if len(run.t) else 0.0
    loss, loss_unit = float("nan"), "N"
    if maps is not None and len(run.t):
        loss, loss_unit = contact_slack_loss(contact, run, f_c0, maps.B_c, f_e0)
    return SimulationSummary(
        np.sqrt(np.mean(err ** 2, axis=0)), np.abs(err).max(axis=0),
        np.sqrt(np.mean((run.f_e - run.f_r) ** 2, axis=0)), row_units(err.shape[1]),
        float(util.max()), util, float(run.slip[-1] * 1e3), run.slip_time, run.separated_time,
        run.max_contact_force, run.max_contact_moment, float(np.abs(run.q_f).max()), run.diverged, sim_t,
        wall_time, sim_t / max(wall_time, 1e-9), tuple(problems), tuple(legs), loss, loss_unit)
