"""Outputs of ``wrenchplan verify``: ``verify.json``, the time series, the figures.

Files written into the (temporary, atomically moved) output folder:

* ``verify.json`` — :func:`verify_summary`; ``"verdict"`` is the joined
  :class:`~wrenchplan.verdict.Verdict` (``to_dict``), the one decision;
* ``timeseries.npz`` and ``timeseries.csv`` (with ``--simulate``) — sampled every
  ``record_every`` steps: tool wrench, desired and the controller's prefiltered reference
  ``f_r`` [N] ([N m] for moment rows), support
  wrench [N] ([N m]), ``|f_t|/(mu f_n)`` [-], slip [mm], normalized torques
  ``(tau - mid)/tau_lim`` [-], base deflection ``q_f`` [rad];
* the figures the caller passes (drawn by :mod:`wrenchplan.report.figures_verify`).

The result object is duck-typed (a :class:`wrenchplan.verification.run.VerifyResult`): io does
not import ``verify`` (no package cycle).
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Optional

import numpy as np

from .results import dumps

AXES = ("x", "y", "z", "mx", "my", "mz")
LINEAR_CHECK = "linear check with wrench ball and margins"


def _point_row(p, names) -> dict:
    eq = p.equilibrium
    return {
        "label": p.label, "f_e": p.f_e, "converged": eq.converged, "iterations": eq.iterations,
        "residual": eq.residual, "pose_residual": eq.pose_residual, "q": eq.q, "tau_a": eq.tau_a,
        "tau_prime": eq.tau_prime, "f_c": eq.f_c, "min_slack": p.min_slack,
        "linear_prediction_min_slack": float(p.linear_slacks.min()), "slacks": dict(zip(names, p.slacks)),
        "linear_prediction_slacks": dict(zip(names, p.linear_slacks)), "linear_tau_a": p.linear_tau_a,
        "linear_f_c": p.linear_f_c, "tau_difference": p.tau_difference, "f_c_difference": p.f_c_difference,
        "moment_difference": p.moment_difference,
        "controller": {"converged": p.controller.converged, "iterations": p.controller.iterations,
                       "residual": p.controller.residual, "tau_a": p.controller.tau_a, "f_c": p.controller.f_c,
                       "min_slack": p.controller_min_slack, "slacks": dict(zip(names, p.controller_slacks))},
    }


def verify_summary(result) -> dict:
    """Everything ``verify.json`` holds. Units: slacks in the unit of their constraint
    (``nonlinear.constraints.units``: N m joint torques, N forces, N m grip moments),
    differences in N m (torques) and N (contact), simulation errors per row (``error_units``)."""
    plan, nl, verdict = result.plan, result.nonlinear, result.verdict
    chk = plan.analysis.check
    rec = verdict.nonlinear or {}
    torque_unit = next((u for u, k in zip(nl.units, nl.kinds) if k == "torque"), "N m")
    out = {
        "verdict": verdict.to_dict(), "status": verdict.status, "accepted": verdict.accepted,
        "reasons": list(result.reasons),
        "solution": None if plan.folder is None else str(plan.folder), "task": plan.task.name,
        "robot": plan.model.spec.name, "state": plan.state_name,
        "contact": {"type": plan.task.contact.type, "rows": plan.task.contact.rows,
                    "model": plan.task.contact.describe()},
        "task_rows": plan.task.task_rows,
        "linear_check": {
            "label": LINEAR_CHECK, "fits": chk.fits, "min_slack": chk.min_slack, "unit": chk.binding["unit"],
            "binding": chk.binding, "min_slack_by_kind": chk.min_slack_by_kind(),
            "min_slack_by_group": result.linear_check_groups, "violations": chk.violations(),
            "margins": {"torque": plan.task.margins.torque, "contact": plan.task.margins.contact,
                        "wrench_ball": plan.task.margins.wrench_ball},
        },
        "nonlinear": {
            "passed": nl.passed,
            "closures": {"least-effort": "min tau'^T D^-1 tau' (docs/method.md), contacts held rigidly",
                         "controller": "tau' = S_e^dagger(q*) z (the PI feedback (3.30) at rest), "
                                       "contacts held rigidly"},
            "margins": {"torque": plan.task.margins.torque, "contact": plan.task.margins.contact, "wrench_ball": 0.0},
            "min_slack": rec.get("min_slack"), "unit": rec.get("unit"), "binding": rec.get("binding"),
            "min_slack_by_kind": rec.get("min_slack_by_kind"), "min_slack_by_group": rec.get("min_slack_by_group"),
            "controller_min_slack": rec.get("controller_min_slack"), "controller_unit": rec.get("controller_unit"),
            "controller_converged": all(p.controller.converged for p in nl.points),
            "linear_prediction": {"label": rec.get("linear_prediction"),
                                  "min_slack": rec.get("linear_prediction_min_slack"),
                                  "min_slack_by_group": rec.get("linear_prediction_min_slack_by_group")},
            "max_tau_difference": max(p.tau_difference for p in nl.points), "tau_difference_unit": torque_unit,
            "max_f_c_difference": max(p.f_c_difference for p in nl.points), "f_c_difference_unit": "N",
            "max_moment_difference": max(p.moment_difference for p in nl.points), "moment_difference_unit": "N m",
            "constraints": {"names": nl.names, "units": nl.units, "kinds": nl.kinds},
            "points": [_point_row(p, nl.names) for p in nl.points],
        },
        "simulation": None,
    }
    if result.simulation is not None:
        out["simulation"] = simulation_summary(result)
    elif result.simulation_error is not None:
        out["simulation"] = {"ran": False, "passed": False, "reason": result.simulation_error}
    return out


def simulation_summary(result) -> dict:
    sim, opts, plan = result.simulation, result.options, result.plan
    s = sim.summary
    rows_c, rows_e = plan.task.contact.rows, plan.task.task_rows

    def spring(p, rows):
        out = {"stiffness_N_per_m": p.stiffness, "damping_N_s_per_m": p.damping}
        if rows == 6:
            out.update(rotational_stiffness_N_m_per_rad=p.rotational_stiffness,
                       rotational_damping_N_m_s_per_rad=p.rotational_damping)
        return out

    return {
        "ran": True, "passed": s.passed, "problems": list(s.problems),
        "settings": {
            "integrator": "semi-implicit (symplectic) Euler, pinocchio ABA", "dt_s": opts.dt,
            "support": {"model": support_model(plan.task.contact), **spring(opts.support, rows_c)},
            "wall": {"model": f"bilateral {'6-D pose' if rows_e == 6 else '3D'} spring-damper at the tool",
                     **spring(opts.wall, rows_e)},
            "controller": {"K_I_per_s": opts.gains.K_I, "damping_ratio": opts.gains.damping_ratio,
                           "reference_bandwidth_rad_per_s": opts.gains.reference_bandwidth,
                           "wrench_feedback": opts.gains.wrench_feedback, "saturate": opts.gains.saturate},
            "trajectory": {"ramp_s": opts.ramp, "hold_s": opts.hold, "drilling": opts.drilling,
                           "knots": {"t": sim.trajectory.times, "f_e": sim.trajectory.wrenches,
                                     "labels": sim.trajectory.labels}},
            "slip_tol_mm": opts.slip_tol * 1e3,
        },
        "rms_error": s.rms_error, "max_error": s.max_error, "rms_reference_error": s.rms_reference_error,
        "error_units": list(s.error_units),
        "peak_torque_utilization": s.peak_torque_utilization,
        "peak_utilization_per_joint": dict(zip(plan.model.spec.actuated_joints, s.per_joint)),
        "max_slip_mm": s.max_slip_mm, "time_in_slip_s": s.time_in_slip, "time_separated_s": s.time_separated,
        "max_contact_force_N": s.max_contact_force, "max_contact_moment_N_m": s.max_contact_moment,
        "max_base_deflection_rad": s.max_base_deflection,
        "contact_slack_loss": s.contact_slack_loss, "contact_slack_loss_unit": s.contact_slack_loss_unit,
        "contact_slack_loss_meaning": "max over time of the quasi-static support slack at the controller's "
                                      "reference minus the simulated one (what the dynamics use of the margin)",
        "diverged": s.diverged, "simulated_time_s": s.simulated_time, "wall_time_s": s.wall_time,
        "real_time_factor": s.real_time_factor, "legs": list(s.legs),
    }


def support_model(contact) -> str:
    """The simulated support model of a contact kind, in the kind's own words
    (:meth:`~wrenchplan.contacts.ContactModel.simulated_description`)."""
    return contact.simulated_description()


def _series(sim, model) -> dict:
    r = sim.run
    mid = 0.5 * (model.tau_max + model.tau_min)
    return {"t": r.t, "f_e": r.f_e, "f_d": r.f_d, "f_r": r.f_r, "f_c": r.f_c, "friction_ratio": r.friction_ratio,
            "slip_mm": r.slip * 1e3, "slipping": r.slipping, "in_contact": r.in_contact,
            "tau_normalized": (r.tau_cmd - mid) / model.tau_lim, "q_f": r.q_f}


def write_timeseries(folder: Path, sim, model) -> list:
    """``timeseries.npz`` (plus ``q``, ``v``, ``energy``, ``tau_cmd``) and ``timeseries.csv``."""
    data = _series(sim, model)
    np.savez_compressed(folder / "timeseries.npz", q=sim.run.q, v=sim.run.v, energy=sim.run.energy,
                        tau_cmd=sim.run.tau_cmd, **data)
    cols, names = [], []
    for key, val in data.items():
        val = np.asarray(val, dtype=float)
        if val.ndim == 1:
            cols.append(val[:, None])
            names.append(key)
            continue
        labels = {"tau_normalized": model.spec.actuated_joints, "q_f": model.spec.flexible_joints}.get(key, AXES)
        cols.append(val)
        names += [f"{key}_{labels[j]}" for j in range(val.shape[1])]
    table = np.hstack(cols)
    with open(folder / "timeseries.csv", "w", encoding="utf-8") as fh:
        fh.write(",".join(names) + "\n")
        np.savetxt(fh, table, delimiter=",", fmt="%.6g")
    return ["timeseries.npz", "timeseries.csv"]


def write_verify_output(folder: Path, result, figures: Optional[Mapping] = None) -> dict:
    """Write ``verify.json``, the time series and ``figures`` (``{file name: matplotlib
    Figure}``, saved at 110 dpi) into ``folder`` (which must exist); return the summary."""
    folder = Path(folder)
    summary = verify_summary(result)
    files = []
    if result.simulation is not None:
        files += write_timeseries(folder, result.simulation, result.plan.model)
    for name, fig in (figures or {}).items():
        fig.savefig(folder / name, dpi=110)
        files.append(name)
    summary["files"] = ["verify.json"] + files
    (folder / "verify.json").write_text(dumps(summary), encoding="utf-8")
    return summary
