"""Chapter 2 scenarios (thesis Sec. 2.4, 2.5.2): arm trajectories, pushes, and their metrics.

* ``circle``: a tool follows a circle (Figs. 2.6-2.8);
* ``line``: the tools move back and forth along a direction (user command tracking, Fig. 2.13);
* ``hold``: the arms hold their posture (external push on the platform, Fig. 2.12).

The specs and the arm reference (computed *assuming a fixed base*, thesis Sec. 2.4) are in
:mod:`.scenario_spec` and importable from here; this module runs the controllers on them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Optional

import numpy as np

from ..progress import progress
from .controllers import default_gains, make_controller
from .robot import MastRobot
from .scenario_spec import (PLANES, EstimatorSpec, PushSpec, ScenarioSpec, TrajectorySpec,  # noqa: F401 (re-exported)
                            build_reference, initial_state, tool_offsets)
from .simulation import MastSimulation, simulate


@dataclass(frozen=True)
class ControllerRun:
    """One controller on one scenario: the recorded simulation and its metrics.

    ``ee_error`` (N, 3) task-tool position error w.r.t. the desired path [m]; ``x_s_error`` (N, 2)
    [m]; ``metrics``: RMS / max values in mm, peak torque use (|tau|/limit)."""

    controller: str
    sim: MastSimulation
    ee_desired: np.ndarray
    ee_error: np.ndarray
    x_s_error: np.ndarray
    metrics: Dict[str, float]


def _rms(e: np.ndarray) -> float:
    """RMS of the Euclidean norm of the rows of ``e`` (N, k)."""
    return float(np.sqrt(np.mean(np.sum(e ** 2, axis=1)))) if e.size else 0.0


def limit_use(v_a: np.ndarray, tau_a: np.ndarray, v_max: np.ndarray, tau_max: np.ndarray, names, stage, arms) -> dict:
    """How far a run went toward and past its actuators' limits: peak ``|tau| / tau_max`` and
    ``|v| / v_max`` of the stage and the arms, the joint of the worst velocity, and the
    violations (recorded samples x joints beyond a limit; nothing saturates velocities, so a
    run may exceed them). ``v_a``, ``tau_a``: (N, n_a) [rad/s, m/s; N m, N]; a limit <= 0
    counts as none."""
    v_max, tau_max = np.asarray(v_max, dtype=float), np.asarray(tau_max, dtype=float)
    vuse = np.abs(v_a) / np.where(v_max > 0, v_max, np.inf)
    tuse = np.abs(tau_a) / np.where(tau_max > 0, tau_max, np.inf)
    worst = int(np.argmax(vuse.max(axis=0))) if vuse.size else 0
    return {"peak_torque_use_stage": float(tuse[:, stage].max(initial=0.0)),
            "peak_torque_use_arms": float(tuse[:, arms].max(initial=0.0)),
            "peak_velocity_use_stage": float(vuse[:, stage].max(initial=0.0)),
            "peak_velocity_use_arms": float(vuse[:, arms].max(initial=0.0)),
            "peak_velocity_use_joint": names[worst] if len(names) else "",
            "velocity_limit_violations": int(np.count_nonzero(vuse > 1.0)),
            "torque_limit_violations": int(np.count_nonzero(tuse > 1.0))}


def run_controller(robot: MastRobot, spec: ScenarioSpec, name: str, q0: Optional[np.ndarray] = None,
                   reference=None, wrap=None) -> ControllerRun:
    """Simulate ``spec`` under controller ``name`` and measure EE and ``x_s`` errors; ``wrap``
    (e.g. :func:`estimated_state`) wraps the controller (it then sees estimated states)."""
    q0 = initial_state(robot, spec) if q0 is None else q0
    ref, desired = reference or build_reference(robot, q0, spec.trajectory, spec.duration, spec.dt)
    gains = default_gains(robot, q0, spec.stage_hz, spec.shape_hz)
    ctrl = make_controller(name, robot, ref, gains, q0, spec.saturate)
    if wrap is not None:
        ctrl = wrap(ctrl)
    frames = [(robot.rm.frame_id(p.frame, "disturbance.frame"), p) for p in spec.pushes]
    disturbance = (lambda t: [(fid, p.value(t)) for fid, p in frames]) if frames else None
    task_name = robot.model.frames[robot.task_frame].name
    sim = simulate(robot, q0, np.zeros(robot.nv), ctrl, spec.duration, spec.dt, disturbance,
                   record_every=spec.record_every, frames=(task_name,))
    des = desired[:: spec.record_every][: len(sim.t)]
    ee_err = sim.frames[task_name] - des
    xs_err = sim.x_s - ctrl.x_s_d
    metrics = {
        "ee_error_rms_mm": 1e3 * _rms(ee_err), "ee_error_max_mm": 1e3 * float(np.linalg.norm(ee_err, axis=1).max()),
        "x_s_error_rms_mm": 1e3 * _rms(xs_err), "x_s_error_max_mm": 1e3 * float(np.abs(xs_err).max()),
        "x_s_error_rms_x_mm": 1e3 * _rms(xs_err[:, :1]), "x_s_error_rms_y_mm": 1e3 * _rms(xs_err[:, 1:]),
        **limit_use(sim.v[:, robot.act], sim.tau_a, np.array(robot.model.velocityLimit)[robot.act], robot.tau_max,
                    robot.rm.spec.actuated_joints, robot.act_stage, robot.act_arms),
        "real_time_factor": spec.duration / sim.wall_time if sim.wall_time > 0 else float("inf"),
        "real_time_factor_cpu": spec.duration / sim.cpu_time if sim.cpu_time > 0 else float("inf"),
    }
    return ControllerRun(name, sim, des, ee_err, xs_err, metrics)


def estimated_state(robot: MastRobot, est: EstimatorSpec):
    """``(wrap, info)``: ``wrap(controller)`` runs a controller on the IMU estimate of the mast
    (:class:`~wrenchplan.mast.imu.ObservedController`), with modes, placement and estimator from a
    modes study of ``est`` (:func:`~wrenchplan.mast.modes_study.run_modes_study`); ``info`` its summary."""
    from .imu import ImuReader, ObservedController
    from .modes_study import ModesStudySpec, run_modes_study

    spec = ModesStudySpec(duration=est.training_duration, validation_duration=max(2.0, 0.25 * est.training_duration),
                          seed=est.seed, r=est.modes, method=est.method, tilt_std=float(np.radians(est.tilt_noise_deg)),
                          rate_std=float(np.radians(est.rate_noise_deg_s)), n_imus=est.imus, max_imus=est.imus,
                          training="mixed", closed_loop_duration=est.training_duration)
    study = run_modes_study(robot, spec)
    observer = study.observer
    row = study.row(est.imus)
    info = {"imus": est.imus, "segments": [int(k) + 1 for k in observer.segments], "modes": est.modes,
            "method": est.method, "predicted_rms_mm": 1e3 * row.predicted_rms[est.method],
            "validation_rms_mm": 1e3 * row.measured_rms[est.method]}

    def wrap(ctrl):
        reader = ImuReader(robot.model, study.sensing, observer.segments)
        return ObservedController(ctrl, robot.model, reader, observer, seed=est.seed)

    return wrap, info


def run_scenario(robot: MastRobot, spec: ScenarioSpec) -> Dict[str, ControllerRun]:
    """Every controller of ``spec`` on the same initial state and reference (on the IMU
    estimate of the mast when ``spec.estimator`` is set)."""
    q0 = initial_state(robot, spec)
    reference = build_reference(robot, q0, spec.trajectory, spec.duration, spec.dt)
    wrap, info = estimated_state(robot, spec.estimator) if spec.estimator is not None else (None, None)
    runs = {}
    for k, name in enumerate(spec.controllers):
        progress("simulate %s: controller %d of %d, %s, %.1f s at %.4g s steps ...", spec.name, k + 1,
                 len(spec.controllers), name, spec.duration, spec.dt)
        run = runs[name] = run_controller(robot, spec, name, q0, reference, wrap)
        progress("simulate %s: %s done in %.1f s (%.2fx real time)", spec.name, name, run.sim.wall_time,
                 run.metrics["real_time_factor"])
    if info is not None:
        for run in runs.values():
            run.metrics.update({f"estimator_{k}": v for k, v in info.items() if not isinstance(v, (list, str))})
            run.metrics["estimator_segments"] = ",".join(str(s) for s in info["segments"])
            run.metrics["estimator_method"] = info["method"]
    return runs
