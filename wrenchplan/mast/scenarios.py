"""Chapter 2 scenarios (thesis Sec. 2.4, 2.5.2): arm trajectories, pushes, and their metrics.

* ``circle``: a tool follows a circle (Figs. 2.6-2.8);
* ``line``: the tools move back and forth along a direction (user command tracking, Fig. 2.13);
* ``hold``: the arms hold their posture (external push on the platform, Fig. 2.12).

The arm reference is computed *assuming a fixed base* (thesis Sec. 2.4): inverse kinematics of
the tool pose with the mast and stage frozen at the initial state. The path phase is ramped in
smoothly over ``ramp`` [s] so the reference starts at rest.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Optional, Tuple

import numpy as np
import pinocchio as pin

from ..errors import NumericalError
from .controllers import ArmReference, default_gains, make_controller
from .robot import ARM_POSTURE, MastRobot
from .simulation import SimulationResult, simulate

PLANES = {"xy": (0, 1), "yz": (1, 2), "xz": (0, 2)}


@dataclass(frozen=True)
class TrajectorySpec:
    """``kind`` hold|circle|line; ``arm`` right|left|both; ``radius`` [m], ``plane`` (circle);
    ``direction`` (3,), ``amplitude`` [m] (line); ``period`` [s]; ``ramp`` [s]."""

    kind: str = "hold"
    arm: str = "right"
    radius: float = 0.1
    plane: str = "yz"
    direction: Tuple[float, float, float] = (1.0, 0.0, 0.0)
    amplitude: float = 0.1
    period: float = 2.0
    ramp: float = 0.5


@dataclass(frozen=True)
class PushSpec:
    """A force on the robot at ``frame`` (world) [N], half-sine or step from ``start`` for ``duration`` [s]."""

    frame: str = "stage_end"
    force: Tuple[float, float, float] = (200.0, 0.0, 0.0)
    start: float = 0.2
    duration: float = 0.2
    shape: str = "half_sine"

    def value(self, t: float) -> np.ndarray:
        if not self.start <= t < self.start + self.duration:
            return np.zeros(3)
        s = np.sin(np.pi * (t - self.start) / self.duration) if self.shape == "half_sine" else 1.0
        return s * np.asarray(self.force, dtype=float)


@dataclass(frozen=True)
class EstimatorSpec:
    """Run the controllers on the IMU estimate of the mast (thesis Sec. 2.3.4) instead of its true
    state: ``imus`` IMUs placed by (2.24), ``modes`` POD modes, estimator ``method`` (2.25/2.26),
    noise ``tilt_noise_deg`` [deg] / ``rate_noise_deg_s`` [deg/s], modes learnt from a training
    excitation of ``training_duration`` [s] (plus as long with the proposed controller running)."""

    imus: int = 2
    modes: int = 4
    method: str = "map"
    tilt_noise_deg: float = 0.02
    rate_noise_deg_s: float = 0.05
    training_duration: float = 30.0
    seed: int = 0


@dataclass(frozen=True)
class ScenarioSpec:
    """A simulation scenario (scenarios/*.yaml, see wrenchplan.io.scenario_file)."""

    name: str
    robot: str
    duration: float
    dt: float = 1e-3
    controllers: Tuple[str, ...] = ("proposed", "impedance", "no_vibration_control")
    trajectory: TrajectorySpec = field(default_factory=TrajectorySpec)
    pushes: Tuple[PushSpec, ...] = ()
    stage: Tuple[float, float] = (0.0, 0.0)
    left_arm: Tuple[float, ...] = tuple(ARM_POSTURE)
    right_arm: Tuple[float, ...] = tuple(ARM_POSTURE)
    record_every: int = 10
    stage_hz: float = 5.0
    shape_hz: float = 5.0
    saturate: bool = True
    source: str = "<scenario>"
    estimator: Optional[EstimatorSpec] = None


@dataclass(frozen=True)
class ControllerRun:
    """One controller on one scenario: the recorded simulation and its metrics.

    ``ee_error`` (N, 3) task-tool position error w.r.t. the desired path [m]; ``x_s_error`` (N, 2)
    [m]; ``metrics``: RMS / max values in mm, peak torque use (|tau|/limit)."""

    controller: str
    sim: SimulationResult
    ee_desired: np.ndarray
    ee_error: np.ndarray
    x_s_error: np.ndarray
    metrics: Dict[str, float]


def _smooth_phase(t: np.ndarray, period: float, ramp: float) -> np.ndarray:
    """Phase ``phi(t) = 2 pi / T int_0^t s(tau) dtau`` with ``s`` a C1 ramp 0 -> 1 over ``ramp`` [rad]."""
    w = 2 * np.pi / period
    if ramp <= 0:
        return w * t
    u = np.clip(t / ramp, 0.0, 1.0)
    # integral of the smoothstep 3u^2 - 2u^3 is ramp * (u^3 - u^4/2); then linear
    inside = ramp * (u ** 3 - 0.5 * u ** 4)
    return w * np.where(t < ramp, inside, 0.5 * ramp + (t - ramp))


def tool_offsets(traj: TrajectorySpec, t: np.ndarray) -> np.ndarray:
    """Desired tool displacement from its initial position, (N, 3) [m]."""
    phi = _smooth_phase(t, traj.period, traj.ramp)
    out = np.zeros((len(t), 3))
    if traj.kind == "circle":
        i, j = PLANES[traj.plane]
        out[:, i] = traj.radius * (np.cos(phi) - 1.0)
        out[:, j] = traj.radius * np.sin(phi)
    elif traj.kind == "line":
        d = np.asarray(traj.direction, dtype=float)
        out = traj.amplitude * np.sin(phi)[:, None] * (d / np.linalg.norm(d))[None, :]
    return out


def _arm_ik(robot: MastRobot, q: np.ndarray, idx: np.ndarray, frame: int, target: pin.SE3) -> np.ndarray:
    """Newton steps on the 6-D tool pose error over the arm joints ``idx`` (base frozen)."""
    m, d = robot.model, robot.data
    for _ in range(20):
        pin.framesForwardKinematics(m, d, q)
        err = pin.log6(d.oMf[frame].actInv(target)).vector
        if np.linalg.norm(err) < 1e-10:
            return q
        J = pin.computeFrameJacobian(m, d, q, frame, pin.LOCAL)[:, idx]
        q = q.copy()
        q[idx] += J.T @ np.linalg.solve(J @ J.T + 1e-10 * np.eye(6), err)
    raise NumericalError("arm inverse kinematics of the scenario path did not converge")


def build_reference(robot: MastRobot, q0: np.ndarray, traj: TrajectorySpec, duration: float, dt: float):
    """``(ArmReference, desired task-tool path (N, 3))`` on the grid ``0, dt, ..., duration``."""
    t = np.arange(int(round(duration / dt)) + 1) * dt
    offsets = tool_offsets(traj, t)
    arms = {"right": [(robot.right, robot.task_frame)], "left": [(robot.left, robot.support_frame)],
            "both": [(robot.left, robot.support_frame), (robot.right, robot.task_frame)]}[traj.arm]
    pin.framesForwardKinematics(robot.model, robot.data, q0)
    start = {fr: robot.data.oMf[fr].copy() for _, fr in arms}
    task0 = robot.data.oMf[robot.task_frame].translation.copy()
    Q = np.tile(q0[robot.arms], (len(t), 1))
    if traj.kind != "hold":
        q = q0.copy()
        for k in range(len(t)):
            for idx, fr in arms:
                target = pin.SE3(start[fr].rotation, start[fr].translation + offsets[k])
                q = _arm_ik(robot, q, idx, fr, target)
            Q[k] = q[robot.arms]
    moving_task = traj.kind != "hold" and traj.arm in ("right", "both")
    desired = task0 + (offsets if moving_task else 0.0 * offsets)
    Qd = np.gradient(Q, dt, axis=0)
    Qdd = np.gradient(Qd, dt, axis=0)
    return ArmReference(dt, Q, Qd, Qdd), desired


def initial_state(robot: MastRobot, spec: ScenarioSpec) -> np.ndarray:
    """The scenario's configuration with the mast in static equilibrium."""
    return robot.static_equilibrium(robot.configuration(spec.stage, spec.left_arm, spec.right_arm))


def _rms(e: np.ndarray) -> float:
    """RMS of the Euclidean norm of the rows of ``e`` (N, k)."""
    return float(np.sqrt(np.mean(np.sum(e ** 2, axis=1)))) if e.size else 0.0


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
    use = np.abs(sim.tau_a) / robot.tau_max
    metrics = {
        "ee_error_rms_mm": 1e3 * _rms(ee_err), "ee_error_max_mm": 1e3 * float(np.linalg.norm(ee_err, axis=1).max()),
        "x_s_error_rms_mm": 1e3 * _rms(xs_err), "x_s_error_max_mm": 1e3 * float(np.abs(xs_err).max()),
        "x_s_error_rms_x_mm": 1e3 * _rms(xs_err[:, :1]), "x_s_error_rms_y_mm": 1e3 * _rms(xs_err[:, 1:]),
        "peak_torque_use_stage": float(use[:, robot.act_stage].max()),
        "peak_torque_use_arms": float(use[:, robot.act_arms].max()),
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
    runs = {name: run_controller(robot, spec, name, q0, reference, wrap) for name in spec.controllers}
    if info is not None:
        for run in runs.values():
            run.metrics.update({f"estimator_{k}": v for k, v in info.items() if not isinstance(v, (list, str))})
            run.metrics["estimator_segments"] = ",".join(str(s) for s in info["segments"])
            run.metrics["estimator_method"] = info["method"]
    return runs
