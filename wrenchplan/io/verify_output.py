"""Outputs of ``wrenchplan verify``: ``verify.json``, the time series, the figures.

Files written into the (temporary, atomically moved) output folder:

* ``verify.json`` — :func:`verify_summary`;
* ``timeseries.npz`` and ``timeseries.csv`` (with ``--simulate``) — sampled every
  ``record_every`` steps: tool force and desired [N], support force [N],
  ``|f_t|/(mu f_n)``, slip [mm], normalized torques ``(tau - mid)/tau_lim`` [-], base
  deflection ``q_f`` [rad];
* ``nonlinear.png`` and (with ``--simulate``) ``tracking.png``, ``contact.png``,
  ``torques.png``, ``base.png`` (matplotlib, Agg canvas, no display needed).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..verify.run import SimulationResult, VerifyResult
from .results import dumps

AXES = ("x", "y", "z", "mx", "my", "mz")


def _point_row(p, names) -> dict:
    eq = p.equilibrium
    return {
        "label": p.label, "f_e": p.f_e, "converged": eq.converged, "iterations": eq.iterations,
        "residual": eq.residual, "pose_residual": eq.pose_residual, "q": eq.q, "tau_a": eq.tau_a,
        "tau_prime": eq.tau_prime, "f_c": eq.f_c, "min_slack": p.min_slack,
        "linear_min_slack": float(p.linear_slacks.min()), "slacks": dict(zip(names, p.slacks)),
        "linear_slacks": dict(zip(names, p.linear_slacks)), "linear_tau_a": p.linear_tau_a,
        "linear_f_c": p.linear_f_c, "tau_difference": p.tau_difference, "f_c_difference": p.f_c_difference,
        "controller": {"converged": p.controller.converged, "iterations": p.controller.iterations,
                       "residual": p.controller.residual, "tau_a": p.controller.tau_a, "f_c": p.controller.f_c,
                       "min_slack": p.controller_min_slack, "slacks": dict(zip(names, p.controller_slacks))},
    }


def verify_summary(result: VerifyResult) -> dict:
    """Everything ``verify.json`` holds (units in the key names' docs of :mod:`wrenchplan.verify.run`)."""
    plan, nl = result.plan, result.nonlinear
    chk = plan.analysis.check
    out = {
        "verdict": result.verdict, "verified": result.verdict == "verified", "reasons": list(result.reasons),
        "solution": str(plan.folder), "task": plan.task.name, "robot": plan.model.spec.name,
        "state": plan.state_name, "contact": {"type": plan.task.contact.type, "rows": plan.task.contact.rows},
        "polytope_check": {"feasible": chk.feasible, "min_slack": chk.min_slack, "binding": chk.binding,
                           "violations": chk.violations()},
        "nonlinear": {
            "passed": nl.passed,
            "closures": {"least-effort": "min tau'^T D^-1 tau' (METHOD.md), contacts held rigidly",
                         "controller": "tau' = S_e^dagger(q*) z (the PI feedback (3.30) at rest), "
                                       "contacts held rigidly"},
            "margins": {"torque": plan.task.margins.torque, "contact": plan.task.margins.contact, "wrench_ball": 0.0},
            "min_slack": min(p.min_slack for p in nl.points),
            "controller_min_slack": float(np.min([p.controller_min_slack for p in nl.points])),  # NaN -> null
            "controller_converged": all(p.controller.converged for p in nl.points),
            "linear_min_slack": min(float(p.linear_slacks.min()) for p in nl.points),
            "max_tau_difference": max(p.tau_difference for p in nl.points),
            "max_f_c_difference": max(p.f_c_difference for p in nl.points),
            "constraints": {"names": nl.names, "units": nl.units},
            "points": [_point_row(p, nl.names) for p in nl.points],
        },
        "simulation": None,
    }
    if result.simulation is not None:
        out["simulation"] = simulation_summary(result.simulation, result)
    return out


def simulation_summary(sim: SimulationResult, result: VerifyResult) -> dict:
    s, opts = sim.summary, result.options
    return {
        "passed": s.passed, "problems": list(s.problems),
        "settings": {
            "integrator": "semi-implicit (symplectic) Euler, pinocchio ABA", "dt": opts.dt,
            "support": {"model": plan_contact_model(result), "stiffness": opts.support.stiffness,
                        "damping": opts.support.damping},
            "wall": {"model": "bilateral 3D spring-damper at the tool", "stiffness": opts.wall.stiffness,
                     "damping": opts.wall.damping},
            "controller": {"K_I": opts.gains.K_I, "damping_ratio": opts.gains.damping_ratio,
                           "wrench_feedback": opts.gains.wrench_feedback, "saturate": opts.gains.saturate},
            "trajectory": {"ramp": opts.ramp, "hold": opts.hold, "drilling": opts.drilling,
                           "knots": {"t": sim.trajectory.times, "f_e": sim.trajectory.wrenches,
                                     "labels": sim.trajectory.labels}},
            "slip_tol_mm": opts.slip_tol * 1e3,
        },
        "rms_error": s.rms_error, "max_error": s.max_error, "error_unit": "N",
        "peak_torque_utilization": s.peak_torque_utilization,
        "peak_utilization_per_joint": dict(zip(result.plan.model.spec.actuated_joints, s.per_joint)),
        "max_slip_mm": s.max_slip_mm, "time_in_slip": s.time_in_slip, "time_separated": s.time_separated,
        "max_contact_force": s.max_contact_force, "max_base_deflection": s.max_base_deflection,
        "diverged": s.diverged, "simulated_time": s.simulated_time, "wall_time": s.wall_time,
        "real_time_factor": s.real_time_factor, "legs": list(s.legs),
    }


def plan_contact_model(result: VerifyResult) -> str:
    if result.plan.task.contact.type == "friction":
        return (f"unilateral normal spring-damper + tangential stick anchor, Coulomb mu = "
                f"{result.plan.task.contact.mu:g}")
    return "bilateral 3D spring-damper"


def _series(sim: SimulationResult, model) -> dict:
    r = sim.run
    mid = 0.5 * (model.tau_max + model.tau_min)
    return {"t": r.t, "f_e": r.f_e, "f_d": r.f_d, "f_c": r.f_c, "friction_ratio": r.friction_ratio,
            "slip_mm": r.slip * 1e3, "slipping": r.slipping, "in_contact": r.in_contact,
            "tau_normalized": (r.tau_cmd - mid) / model.tau_lim, "q_f": r.q_f}


def write_timeseries(folder: Path, sim: SimulationResult, model) -> list:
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


def _save(fig: Figure, path: Path) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def plot_nonlinear(result: VerifyResult, path: Path) -> None:
    pts = result.nonlinear.points
    fig = Figure(figsize=(6.5, 4.0))
    ax = fig.add_subplot()
    x = np.arange(len(pts))
    ax.bar(x - 0.27, [float(p.linear_slacks.min()) for p in pts], 0.27, label="linear maps (B_tau, B_c)")
    ax.bar(x, [p.min_slack for p in pts], 0.27, label="nonlinear (E), least-effort tau'")
    ax.bar(x + 0.27, [p.controller_min_slack for p in pts], 0.27, label="nonlinear (E), controller tau'")
    for i, p in enumerate(pts):
        if not (p.equilibrium.converged and p.controller.converged):
            ax.annotate("no eq.", (i, 0.0), ha="center", va="bottom", fontsize=7, color="r")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xticks(x, [p.label.replace("vertex ", "v").replace("sample ", "s") for p in pts], rotation=90, fontsize=7)
    ax.set_ylabel("min slack [N or N m]")
    ax.set_title(f"{result.plan.task.name} ({result.plan.state_name}): slack per point")
    ax.legend(fontsize=8)
    _save(fig, path)


def plot_simulation(folder: Path, sim: SimulationResult, result: VerifyResult) -> list:
    model, task, r = result.plan.model, result.plan.task, sim.run
    d = _series(sim, model)
    title = f"{task.name} ({result.plan.state_name})"
    fig = Figure(figsize=(8, 6))
    for i in range(r.f_e.shape[1]):
        ax = fig.add_subplot(r.f_e.shape[1], 1, i + 1)
        ax.plot(r.t, r.f_d[:, i], "k--", lw=1, label="desired")
        ax.plot(r.t, r.f_e[:, i], lw=1, label="measured")
        ax.set_ylabel(f"f_e,{AXES[i]} [N]")
        if i == 0:
            ax.set_title(f"{title}: tool force (RMS error {np.round(sim.summary.rms_error, 2).tolist()} N)")
            ax.legend(fontsize=8)
    ax.set_xlabel("t [s]")
    _save(fig, folder / "tracking.png")
    fig = Figure(figsize=(8, 5))
    ax = fig.add_subplot(2, 1, 1)
    if task.contact.type == "friction":
        n = task.contact.normal
        fn = r.f_c @ n
        ax.plot(r.t, np.linalg.norm(r.f_c - np.outer(fn, n), axis=1), label="|f_t|")
        ax.plot(r.t, task.contact.mu * fn, "k--", label="mu f_n")
    else:
        for i in range(3):
            ax.plot(r.t, r.f_c[:, i], label=f"f_c,{AXES[i]}")
        ax.axhline(task.contact.alpha, color="k", ls="--", lw=0.8)
        ax.axhline(-task.contact.alpha, color="k", ls="--", lw=0.8)
    ax.set_ylabel("support force [N]")
    ax.set_title(f"{title}: support contact")
    ax.legend(fontsize=8)
    ax = fig.add_subplot(2, 1, 2)
    ax.plot(r.t, d["slip_mm"])
    ax.set_ylabel("slip [mm]")
    ax.set_xlabel("t [s]")
    _save(fig, folder / "contact.png")
    fig = Figure(figsize=(8, 4))
    ax = fig.add_subplot()
    for j, name in enumerate(model.spec.actuated_joints):
        ax.plot(r.t, d["tau_normalized"][:, j], lw=0.8, label=name)
    ax.axhline(1.0, color="k", ls="--", lw=0.8)
    ax.axhline(-1.0, color="k", ls="--", lw=0.8)
    ax.set_ylabel("(tau - mid) / tau_lim [-]")
    ax.set_xlabel("t [s]")
    ax.set_title(f"{title}: normalized joint torques (peak {sim.summary.peak_torque_utilization:.2f})")
    ax.legend(fontsize=6, ncol=4)
    _save(fig, folder / "torques.png")
    fig = Figure(figsize=(8, 3.5))
    ax = fig.add_subplot()
    for j, name in enumerate(model.spec.flexible_joints):
        ax.plot(r.t, r.q_f[:, j], label=name)
    ax.set_ylabel("q_f [rad]")
    ax.set_xlabel("t [s]")
    ax.set_title(f"{title}: base deflection")
    ax.legend(fontsize=8)
    _save(fig, folder / "base.png")
    return ["tracking.png", "contact.png", "torques.png", "base.png"]


def write_verify_output(folder: Path, result: VerifyResult, figures: bool = True) -> dict:
    """Write everything into ``folder`` (which must exist); return the summary written."""
    folder = Path(folder)
    summary = verify_summary(result)
    files = []
    if result.simulation is not None:
        files += write_timeseries(folder, result.simulation, result.plan.model)
    if figures:
        plot_nonlinear(result, folder / "nonlinear.png")
        files.append("nonlinear.png")
        if result.simulation is not None:
            files += plot_simulation(folder, result.simulation, result)
    summary["files"] = ["verify.json"] + files
    (folder / "verify.json").write_text(dumps(summary), encoding="utf-8")
    return summary
