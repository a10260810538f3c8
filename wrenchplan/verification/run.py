"""``wrenchplan verify`` as a library call: a plan checked beyond its linearization.

1. Nonlinear static check (:mod:`.static_check`): the full equilibrium (E) at every vertex
   of ``W_e^d`` (and ``samples`` surface points), contacts held rigidly, least-effort and
   controller ``tau'``, task margins, no wrench ball.
2. Closed-loop simulation (:func:`simulate_plan`): the controller (3.9)+(3.30) driving the
   vertex tour and the drilling ramp (:mod:`.trajectory`) on the compliant support and
   wall (:mod:`.contact_model`; 3 or 6 rows each: force tasks and wrench tasks, point
   contacts and 6-row grips).

The static check always runs; a plan the simulation cannot model (a contact kind without a
simulated model) gets its static result and a dynamic part that did not pass, with the
reason. The outcome is the stored verdict of the state joined with both parts
(:meth:`wrenchplan.verdict.Verdict.with_verification`): the one decision. Nothing is read
or written here: :func:`wrenchplan.api.verify` loads the stored plan.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from ..collision.clearance import collision_model
from ..errors import InputError
from ..progress import progress
from ..verdict import Verdict
from . import dynamics
from .contact_model import ContactParams, SimulationUnsupported, support_contact, task_wall
from .controller import ControllerGains, build_controller
from .dynamics import SimulationRun
from .plan import STATES, VerifyPlan
from ..statics.slack_groups import min_by_group
from .static_check import NonlinearCheck, check_nonlinear
from .summary import SimulationSummary, summarize_run
from .trajectory import WrenchTrajectory, drilling_ramp, vertex_tour

log = logging.getLogger("wrenchplan")
__all__ = ["STATES", "SimulationOptions", "VerifyPlan", "VerifyResult", "VerifySimulation", "check_nonlinear",
           "simulate_plan", "verify_plan"]


@dataclass(frozen=True)
class SimulationOptions:
    """Closed-loop simulation set-up (defaults stated in the CLI help and the report).

    Attributes:
        dt: integration and control step [s]. support, wall: contact stiffness/damping.
        gains: controller gains. ramp, hold: vertex-tour timing [s]. drilling: append the
        drilling ramp. slip_tol: slip [m] beyond which the support counts as slipped.
        record_every: time-series sampling [steps].
    """

    dt: float = 1e-3
    support: ContactParams = field(default_factory=ContactParams)
    wall: ContactParams = field(default_factory=ContactParams)
    gains: ControllerGains = field(default_factory=ControllerGains)
    ramp: float = 1.0
    hold: float = 0.5
    drilling: bool = True
    slip_tol: float = 1e-4
    record_every: int = 10


@dataclass(frozen=True)
class VerifySimulation:
    """A simulated plan: the run, the trajectory it followed, and its summary."""

    run: SimulationRun
    trajectory: WrenchTrajectory
    summary: SimulationSummary


def plan_trajectory(plan: VerifyPlan, options: SimulationOptions = SimulationOptions()) -> WrenchTrajectory:
    ws = plan.task.wrench_set
    traj = vertex_tour(ws.vertices, ws.nominal, options.ramp, options.hold)
    return traj.then(drilling_ramp(ws.vertices, ws.nominal)) if options.drilling else traj


def build_contacts(plan: VerifyPlan, options: SimulationOptions = SimulationOptions()):
    """Support and wall models pre-loaded at the plan's ``(xi_c*, f_c*)`` and ``(xi_e*, f_e*)``
    (3 or 6 rows each), and the tool pose ``oMe*``. Raises :class:`SimulationUnsupported`."""
    m, st = plan.model, plan.state
    oMc, oMe = m.placement(st.q, m.support_frame), m.placement(st.q, m.task_frame)
    support = support_contact(plan.task.contact, options.support, oMc, st.f_c)
    wall = task_wall(options.wall, oMe, plan.task.wrench_set.nominal)
    return support, wall, oMe


def simulate_plan(plan: VerifyPlan, options: SimulationOptions = SimulationOptions(),
                  trajectory: Optional[WrenchTrajectory] = None) -> VerifySimulation:
    """Run the closed loop from ``q*`` at rest along ``trajectory`` (default :func:`plan_trajectory`)."""
    traj = plan_trajectory(plan, options) if trajectory is None else trajectory
    support, wall, oMe = build_contacts(plan, options)
    ctrl = build_controller(plan.model, plan.state, plan.analysis.maps, plan.task.wrench_set.nominal,
                            oMe.translation, options.gains, R_e0=oMe.rotation)
    steps = int(round(traj.duration / options.dt)) + 1
    f_d = traj.sample(np.arange(steps) * options.dt)
    t0 = time.perf_counter()
    run = dynamics.simulate(plan.model, plan.state.q, np.zeros(plan.model.nv), options.dt, steps, ctrl, support,
                            wall, f_d, plan.model.spec.B_f, record_every=options.record_every)
    wall_time = time.perf_counter() - t0
    summary = summarize_run(plan.model, plan.task.contact, run, traj, options.slip_tol, wall_time,
                            plan.analysis.maps, plan.state.f_c, plan.task.wrench_set.nominal)
    return VerifySimulation(run, traj, summary)


def dynamic_record(summary: Optional[SimulationSummary], error: Optional[str] = None) -> dict:
    """The simulation's part of the verdict (``passed``, ``max_slip_mm``, ``rms_error`` ...);
    with ``error`` (the simulation could not run) a part that did not pass, saying why."""
    if summary is None:
        return {"passed": False, "ran": False, "max_slip_mm": None, "rms_error": [], "rms_error_units": [],
                "peak_torque_utilization": None, "failures": [f"simulation could not run: {error}"]}
    units = list(summary.error_units)
    return {"passed": summary.passed, "ran": True, "max_slip_mm": summary.max_slip_mm,
            "rms_error": [float(v) for v in summary.rms_error], "max_error": [float(v) for v in summary.max_error],
            "rms_reference_error": [float(v) for v in summary.rms_reference_error],
            "rms_error_units": units, "error_unit": " / ".join(dict.fromkeys(units)),
            "peak_torque_utilization": summary.peak_torque_utilization,
            "max_contact_force": summary.max_contact_force, "max_contact_moment": summary.max_contact_moment,
            "time_in_slip": summary.time_in_slip, "time_separated": summary.time_separated,
            "max_base_deflection": summary.max_base_deflection, "diverged": summary.diverged,
            "contact_slack_loss": summary.contact_slack_loss,
            "contact_slack_loss_unit": summary.contact_slack_loss_unit,
            "simulated_time": summary.simulated_time, "failures": list(summary.problems)}


def with_motion_clearance(dyn: dict, plan: VerifyPlan, qs: np.ndarray, every: int = 5) -> dict:
    """The simulation's record with the clearance along the motion (issue 12): the closest of
    every ``every``-th recorded state over the pairs that may not touch, by the links' convex
    hulls, then that state by the meshes. A collision on the way fails the simulation (the
    tools' own contacts are the simulation's contact springs); a robot without collision
    geometry gets a note. ``min_clearance`` [m], ``clearance_pair``, ``clearance_time`` [s]."""
    cm = collision_model(plan.model, plan.task)
    if cm is None:
        return dyn
    out = dict(dyn)
    if not cm.ran:
        out["clearance_note"] = f"clearance along the motion not checked: {cm.reason}"
        return out
    idx = np.arange(0, len(qs), max(1, every))
    i, _ = cm.worst_along([qs[k] for k in idx])
    rep = cm.mesh_report(qs[idx[i]])
    out["min_clearance"] = None if not np.isfinite(rep.min_distance) else float(rep.min_distance)
    out["clearance_pair"] = list(rep.pair)
    dt = float(dyn.get("simulated_time") or 0.0) / max(len(qs) - 1, 1)
    out["clearance_time"] = float(idx[i] * dt)
    # the tools' contacts are the simulation's compliant springs (a tool pressed into its wall
    # by f / k is the wall's compliance): only the pairs that may not touch count here
    if rep.obstructions:
        k, a, b, d = min(rep.obstructions, key=lambda c: c[3])
        out["passed"] = False
        out["failures"] = list(out.get("failures", [])) + [
            f"collision during the motion at t = {out['clearance_time']:.2f} s: {a} / {b} ({k}) {1e3 * d:.1f} mm"]
    return out


@dataclass(frozen=True)
class VerifyResult:
    """Outcome of ``verify``.

    Attributes:
        plan: the plan verified. nonlinear: the static check (always run).
        simulation: the closed-loop run, or ``None`` (not asked for, or could not run).
        simulation_error: why the simulation could not run (``None`` otherwise).
        verdict: the stored verdict joined with the nonlinear and dynamic parts.
        options: the simulation set-up.
    """

    plan: VerifyPlan
    nonlinear: NonlinearCheck
    simulation: Optional[VerifySimulation]
    simulation_error: Optional[str]
    verdict: Verdict
    options: SimulationOptions = field(default_factory=SimulationOptions)

    @property
    def linear_check_groups(self) -> dict:
        """Smallest slack of the solve's linear check (wrench ball and margins) per group."""
        c = self.plan.analysis.check
        return min_by_group(c.slacks, c.kinds, c.units)

    @property
    def reasons(self) -> tuple:
        """Every failure of the verification (nonlinear points, then the simulation's problems)."""
        out = tuple(self.nonlinear.failures())
        if self.simulation is not None:
            out += tuple(self.simulation.summary.problems)
        if self.simulation_error is not None:
            out += (f"simulation could not run: {self.simulation_error}",)
        return out


def verify_plan(plan: VerifyPlan, samples: int = 0, simulate: bool = False, seed: int = 0,
                options: SimulationOptions = SimulationOptions()) -> VerifyResult:
    """Nonlinear statics, then (optionally) the closed loop; the verdict joins both."""
    if samples < 0:
        raise InputError(f"the number of surface samples must be >= 0, got {samples}", key="samples")
    n = len(plan.task.wrench_set.vertices) + samples
    progress("verify: nonlinear statics at %d points (%s state)", n, plan.state_name)
    t0 = time.perf_counter()
    nl = check_nonlinear(plan, samples, seed)
    rec = nl.record()
    log.info("verify: nonlinear statics %s in %.1f s, min slack %.4g %s", "passed" if nl.passed else "FAILED",
             time.perf_counter() - t0, rec["min_slack"], rec["unit"])
    sim, error, dyn = None, None, None
    if simulate:
        try:
            build_contacts(plan, options)
        except SimulationUnsupported as exc:
            error = str(exc)
            log.warning("warning: %s; the static check still runs, the dynamic part counts as not passed", error)
        if error is None:
            traj = plan_trajectory(plan, options)
            progress("verify: simulating %.1f s of closed loop at dt = %g s", traj.duration, options.dt)
            sim = simulate_plan(plan, options, traj)
            s = sim.summary
            log.info("verify: simulation %s: slip %.2f mm, peak torque use %.2f, %.1fx real time",
                     "passed" if s.passed else "FAILED", s.max_slip_mm, s.peak_torque_utilization, s.real_time_factor)
        dyn = dynamic_record(None if sim is None else sim.summary, error)
        if sim is not None:
            dyn = with_motion_clearance(dyn, plan, sim.run.q)
    verdict = plan.verdict.with_verification(nonlinear=rec, dynamic=dyn)
    return VerifyResult(plan, nl, sim, error, verdict, options)
