"""The Chapter 2 scenario specs and their arm reference (thesis Sec. 2.4, 2.5.2): what
:mod:`.scenarios` runs and :mod:`.modes_study` reuses for its closed-loop training, in a module
below both (so that neither imports the other back); re-exported by :mod:`.scenarios`.

The arm reference is computed *assuming a fixed base* (thesis Sec. 2.4): inverse kinematics of
the tool pose with the mast and stage frozen at the initial state. The path phase is ramped in
smoothly over ``ramp`` [s] so the reference starts at rest.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional, Tuple

import numpy as np
import pinocchio as pin

from ..errors import NumericalError
from .controllers import ArmReference
from .robot import ARM_POSTURE, MastRobot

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
