"""``wrenchplan verify`` as a library call: a plan checked beyond its linearization.

1. Nonlinear static check: at every vertex of ``W_e^d`` (and ``samples`` points on its
   surface) the full equilibrium (E) with both contacts held rigidly, once with the
   least-effort ``tau'`` (METHOD.md) and once with ``tau'`` in the range of
   ``S_e^dagger(q*)`` (what the PI feedback (3.30) realises at rest; :mod:`.nonlinear_static`);
   torque and contact slacks with the task's torque and contact margins and no wrench ball
   (the solve replaces the linear prediction the ball pads). A point fails when either
   closure has no equilibrium or a negative slack.
2. Closed-loop simulation (:func:`simulate_plan`): the controller (3.9)+(3.30) driving the
   vertex tour and the drilling ramp (:mod:`.trajectory`) on the compliant contacts.

Nothing is written here (see :mod:`wrenchplan.io.verify_output`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional, Tuple

import numpy as np

from ..analysis import StateAnalysis, analyze_state
from ..check import load_task_and_model
from ..errors import InputError
from ..feasibility import check_vertices
from ..io.solution_file import read_solution
from ..model import RobotModel
from ..state import State
from ..task_spec import Margins, TaskSpec
from .contact_model import ContactParams, FrictionContact, SpringContact
from .controller import ControllerGains, build_controller, feedback_map
from . import dynamics
from .dynamics import SimulationRun, SimulationSummary, summarize_run
from .nonlinear_static import Equilibrium, solve_with_continuation
from .trajectory import WrenchTrajectory, drilling_ramp, surface_samples, vertex_tour

STATES = ("optimized", "unoptimized")
VERDICTS = ("verified", "fails-nonlinear", "fails-simulation")


@dataclass(frozen=True)
class LoadedPlan:
    """A solution folder turned back into objects: the task, the model, one of its states."""

    folder: Path
    record: dict
    task: TaskSpec
    model: RobotModel
    state_name: str
    state: State
    analysis: StateAnalysis


def load_plan(folder: Path, state_name: str = "optimized") -> LoadedPlan:
    """Read ``solution.json``, rebuild task and model from its ``task_file``, pick a state."""
    if state_name not in STATES:
        raise InputError(f"unknown state '{state_name}'", key="--state", choices=STATES)
    record = read_solution(Path(folder))
    path = Path(folder) / "solution.json" if Path(folder).is_dir() else Path(folder)
    task_file = record.get("task_file")
    if not task_file or not Path(task_file).is_file():
        raise InputError(f"task file not found: {task_file}", path, "task_file")
    task, model = load_task_and_model(Path(task_file))
    src = record if state_name == "optimized" else record.get("unoptimized")
    if not isinstance(src, dict):
        raise InputError("no unoptimized state in this solution", path, "unoptimized")
    try:
        state = State(src["q"], src["tau_a"], src["f_c"], src["K_a"])
    except KeyError as exc:
        prefix = "" if state_name == "optimized" else "unoptimized."
        raise InputError("missing required key", path, f"{prefix}{exc.args[0]}") from None
    shapes = (state.q.shape, state.K_a.shape, state.f_c.shape)
    if shapes != ((model.nv,), (model.n_a, model.n_a), (task.contact.rows,)):
        raise InputError("state does not match the robot model of its task file", path, "q")
    return LoadedPlan(Path(folder), record, task, model, state_name, state, analyze_state(model, task, state))


# ---------------------------------------------------------------- nonlinear statics
@dataclass(frozen=True)
class PointResult:
    """The nonlinear equilibrium at one task wrench and its comparison with the linear maps.

    ``equilibrium``: least-effort ``tau'`` (the check of METHOD.md); ``controller``: ``tau'``
    restricted to the range of ``S_e^dagger(q*)``, what the PI feedback (3.30) realises at
    rest. ``slacks``, ``controller_slacks`` and ``linear_slacks`` (order of
    ``NonlinearCheck.names``) use the same margins; ``linear_*`` from ``B_tau``, ``B_c``.
    """

    label: str
    f_e: np.ndarray
    equilibrium: Equilibrium
    slacks: np.ndarray
    controller: Equilibrium
    controller_slacks: np.ndarray
    linear_tau_a: np.ndarray
    linear_f_c: np.ndarray
    linear_slacks: np.ndarray

    @property
    def min_slack(self) -> float:
        return float(self.slacks.min())

    @property
    def controller_min_slack(self) -> float:
        return float(self.controller_slacks.min()) if self.controller.converged else float("nan")

    @property
    def tau_difference(self) -> float:
        """max ``|tau_a - tau_a^lin|`` [N m] (least-effort solution)."""
        return float(np.abs(self.equilibrium.tau_a - self.linear_tau_a).max())

    @property
    def f_c_difference(self) -> float:
        """max ``|f_c - f_c^lin|`` [N] (least-effort solution)."""
        return float(np.abs(self.equilibrium.f_c - self.linear_f_c).max())

    @property
    def ok(self) -> bool:
        return (self.equilibrium.converged and self.min_slack >= 0.0
                and self.controller.converged and self.controller_min_slack >= 0.0)


@dataclass(frozen=True)
class NonlinearCheck:
    points: Tuple[PointResult, ...]
    names: tuple
    units: tuple

    @property
    def passed(self) -> bool:
        return all(p.ok for p in self.points)

    def failures(self) -> list:
        """Text of each failing point: no equilibrium, or its most violated constraint."""
        out = []
        for p in self.points:
            for eq, s, what in ((p.equilibrium, p.slacks, "least-effort tau'"),
                                (p.controller, p.controller_slacks, "controller tau' in range S_e^dagger(q*)")):
                if not eq.converged:
                    out.append(f"{p.label}: no equilibrium with {what} (residual {eq.residual:.3g} N m "
                               "after continuation)")
                elif s.min() < 0.0:
                    j = int(np.argmin(s))
                    out.append(f"{p.label}: {self.names[j]} slack {s[j]:.4g} {self.units[j]} with {what} "
                               f"(linear prediction {p.linear_slacks[j]:.4g})")
        return out


def _slacks(plan: LoadedPlan, f_e, tau_a, f_c):
    t, m = plan.task, plan.model
    marg = Margins(t.margins.torque, t.margins.contact, 0.0)
    c = check_vertices(np.atleast_2d(f_e), f_e, tau_a, np.zeros((m.n_a, len(f_e))), m.tau_min, m.tau_max,
                       m.spec.actuated_joints, marg, f_c, np.zeros((len(f_c), len(f_e))), t.contact, m.torque_units)
    return c.slacks[0], c.names, c.units


def check_nonlinear(plan: LoadedPlan, samples: int = 0, seed: int = 0) -> NonlinearCheck:
    """Nonlinear equilibrium at every vertex of ``W_e^d`` and ``samples`` surface points,
    both closures, started from the linear prediction (``tau' = S_e^dagger df_e``)."""
    ws, st, mp = plan.task.wrench_set, plan.state, plan.analysis.maps
    P = feedback_map(mp)
    pts = [(f"vertex {i}", v) for i, v in enumerate(ws.vertices)]
    pts += [(f"sample {i}", v) for i, v in enumerate(surface_samples(ws.vertices, samples, seed))]
    out, names, units = [], (), ()
    for label, f_e in pts:
        df = f_e - ws.nominal
        q0, fc0 = st.q + mp.B_q @ df, st.f_c + mp.B_c @ df
        eq = solve_with_continuation(plan.model, st, ws.nominal, f_e, np.concatenate([q0, fc0, P @ df]))
        ctl = solve_with_continuation(plan.model, st, ws.nominal, f_e, np.concatenate([q0, fc0, df]),
                                      closure="controller", P=P)
        lin_tau, lin_fc = st.tau_a + mp.B_tau @ df, st.f_c + mp.B_c @ df
        s, names, units = _slacks(plan, f_e, eq.tau_a, eq.f_c)
        s_ctl = _slacks(plan, f_e, ctl.tau_a, ctl.f_c)[0]
        s_lin = _slacks(plan, f_e, lin_tau, lin_fc)[0]
        out.append(PointResult(label, np.array(f_e), eq, s, ctl, s_ctl, lin_tau, lin_fc, s_lin))
    return NonlinearCheck(tuple(out), names, units)


# ---------------------------------------------------------------- simulation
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
class SimulationResult:
    """A simulated plan: the run, the trajectory it followed, and its summary."""

    run: SimulationRun
    trajectory: WrenchTrajectory
    summary: SimulationSummary


def plan_trajectory(plan: LoadedPlan, options: SimulationOptions = SimulationOptions()) -> WrenchTrajectory:
    ws = plan.task.wrench_set
    traj = vertex_tour(ws.vertices, ws.nominal, options.ramp, options.hold)
    return traj.then(drilling_ramp(ws.vertices, ws.nominal)) if options.drilling else traj


def build_contacts(plan: LoadedPlan, options: SimulationOptions = SimulationOptions()):
    """Support and wall models pre-loaded at the plan's ``(p_c*, f_c*)`` and ``(p_e*, f_e*)``."""
    m, st, c = plan.model, plan.state, plan.task.contact
    if c.rows != 3 or plan.task.task_rows != 3:
        raise InputError("the simulation supports point contacts and force-space tasks (3 rows) only",
                         plan.task.source, "contact.rows" if c.rows != 3 else "task.space")
    p_c = m.placement(st.q, m.support_frame).translation
    p_e = m.placement(st.q, m.task_frame).translation
    if c.type == "friction":
        support = FrictionContact.preloaded(options.support, c.normal, c.mu, p_c, st.f_c)
    else:
        support = SpringContact.preloaded(options.support, p_c, st.f_c)
    return support, SpringContact.preloaded(options.wall, p_e, plan.task.wrench_set.nominal), p_e


def simulate_plan(plan: LoadedPlan, options: SimulationOptions = SimulationOptions(),
                  trajectory: Optional[WrenchTrajectory] = None) -> SimulationResult:
    """Run the closed loop from ``q*`` at rest along ``trajectory`` (default :func:`plan_trajectory`)."""
    traj = plan_trajectory(plan, options) if trajectory is None else trajectory
    support, wall, p_e = build_contacts(plan, options)
    ctrl = build_controller(plan.model, plan.state, plan.analysis.maps, plan.task.wrench_set.nominal, p_e,
                            options.gains)
    steps = int(round(traj.duration / options.dt)) + 1
    f_d = traj.sample(np.arange(steps) * options.dt)
    t0 = time.perf_counter()
    run = dynamics.simulate(plan.model, plan.state.q, np.zeros(plan.model.nv), options.dt, steps, ctrl, support, wall,
                   f_d, plan.model.spec.B_f, record_every=options.record_every)
    wall_time = time.perf_counter() - t0
    summary = summarize_run(plan.model, plan.task.contact, run, traj, options.slip_tol, wall_time)
    return SimulationResult(run, traj, summary)


# ---------------------------------------------------------------- verdict
@dataclass(frozen=True)
class VerifyResult:
    """Outcome of ``verify``: ``verdict`` one of :data:`VERDICTS`, with its reasons."""

    plan: LoadedPlan
    nonlinear: NonlinearCheck
    simulation: Optional[SimulationResult]
    verdict: str
    reasons: Tuple[str, ...]
    options: SimulationOptions = field(default_factory=SimulationOptions)


def verify_solution(folder: Path, samples: int = 0, simulate: bool = False, state: str = "optimized",
                    seed: int = 0, options: SimulationOptions = SimulationOptions()) -> VerifyResult:
    """Check a solution folder: nonlinear statics, then (optionally) the closed loop."""
    if samples < 0:
        raise InputError("must be >= 0", key="--samples")
    plan = load_plan(Path(folder), state)
    nl = check_nonlinear(plan, samples, seed)
    sim = simulate_plan(plan, options) if simulate else None
    reasons = tuple(nl.failures()) + (sim.summary.problems if sim is not None else ())
    if not nl.passed:
        verdict = "fails-nonlinear"
    elif sim is not None and not sim.summary.passed:
        verdict = "fails-simulation"
    else:
        verdict = "verified"
    return VerifyResult(plan, nl, sim, verdict, reasons, options)
