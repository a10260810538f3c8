"""The mast mode and estimation study (thesis Secs. 2.2.2 and 2.3.4) on a mast robot.

1. Simulate a task-emulating excitation (training run; with ``training="mixed"`` followed by a
   closed-loop run of the proposed vibration controller under pushes), POD of the mast angles (2.3).
2. Linearise IMU tilts on the segments and the mast-end position (2.23).
3. For 1..k IMUs: optimal placement by ``tr(C_e)`` (2.24), estimators (2.25), (2.26).
4. A second excitation with another seed (validation run) is the ground truth: noisy
   nonlinear IMU readings -> estimated mast-end position vs the true one (RMS [m]).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Dict, Tuple

import numpy as np

from ..errors import InputError
from ..progress import progress
from .estimation import METHODS, MastObserver, Placement, build_estimator, place_imus
from .excitation import ExcitationData, ExcitationSpec, simulate_excitation
from .imu import MastSensing, build_mast_sensing, measure_mast
from .modes import PODResult, compute_pod
from .robot import MAST_SEGMENT_FRAMES, MastRobot

MAST_END_FRAME = "stage_base"   # top of the last mast segment (below the stage joints)
TRAINING = ("open-loop", "mixed")


def closed_loop_training(robot: MastRobot, duration: float, seed: int, dt: float = 1e-3) -> ExcitationData:
    """Snapshots (every 10 ms) of the robot under the proposed vibration controller (2.17, 2.20,
    wrenchplan.mast.controllers) holding its posture against seeded push pulses (50-300 N,
    horizontal, 0.05-0.3 s, every ~1 s) on the stage end and both tools: the mast shapes that
    appear when the controller runs, which an open-loop excitation barely contains."""
    from . import scenario_spec as sc  # not .scenarios: it runs a modes study (no cycle)
    from .controllers import default_gains, make_controller
    from .simulation import simulate

    rng = np.random.default_rng(seed + 3000)
    names = ("stage_end", "right_tool", "left_tool")
    pushes, t = [], 0.1
    while t < duration:
        ang, mag = rng.uniform(0, 2 * np.pi), rng.uniform(50.0, 300.0)
        pushes.append(sc.PushSpec(frame=names[int(rng.integers(len(names)))], start=t,
                                  force=(mag * np.cos(ang), mag * np.sin(ang), 0.0),
                                  duration=rng.uniform(0.05, 0.3)))
        t += 0.3 + rng.exponential(0.7)
    spec = sc.ScenarioSpec(name="closed-loop training", robot="", duration=duration, dt=dt)
    q0 = sc.initial_state(robot, spec)
    ref, _ = sc.build_reference(robot, q0, spec.trajectory, duration, dt)
    ctrl = make_controller("proposed", robot, ref, default_gains(robot, q0, spec.stage_hz, spec.shape_hz), q0, True)
    frames = [(robot.rm.frame_id(p.frame, "frame"), p) for p in pushes]
    sim = simulate(robot, q0, np.zeros(robot.nv), ctrl, duration, dt,
                   lambda t: [(fid, p.value(t)) for fid, p in frames], record_every=10)
    return ExcitationData(sim.t, sim.q, sim.v)


def task_excitation(n_act: int, stage: Tuple[int, int], seed: int = 0, duration: float = 60.0) -> ExcitationSpec:
    """The default excitation: arm joints +/-0.2 rad, stage yaw 0.05 rad / slide 0.017 m,
    0.2-2 Hz, tool impacts 100-300 N for 10-30 ms every ~0.7 s on the tools and the stage."""
    amp = np.full(n_act, 0.2)
    amp[stage[0]], amp[stage[1]] = 0.05, 0.017
    return ExcitationSpec(duration=duration, settle=min(2.0, 0.25 * duration), amplitude=tuple(amp), freq_range=(0.2, 2.0),
                          push_frames=("left_tool", "right_tool", "stage_end"), push_force=(100.0, 300.0),
                          push_duration=(0.01, 0.03), push_interval=0.7, seed=seed)


@dataclass(frozen=True)
class ModesStudySpec:
    """Options of :func:`run_modes_study` (noise std in [rad] and [rad/s], times in [s])."""

    duration: float = 60.0
    validation_duration: float = 30.0
    seed: int = 0
    r: int = 4
    method: str = "map"
    weighted: bool = False
    tilt_std: float = float(np.radians(0.02))   # 0.02 deg
    rate_std: float = float(np.radians(0.05))   # 0.05 deg/s
    n_imus: int = 2
    max_imus: int = 6
    training: str = "mixed"
    closed_loop_duration: float = 30.0


@dataclass(frozen=True)
class ImuRow:
    """Placement and errors for one number of IMUs: predicted ``sqrt(tr C_e)`` and measured
    RMS of ``|psi^ - psi|`` on the validation run, per estimator [m]."""

    n_imus: int
    placement: Placement
    predicted_rms: Dict[str, float]
    measured_rms: Dict[str, float]
    measured_rms_xy: Dict[str, Tuple[float, float]]


@dataclass(frozen=True)
class ModesStudy:
    spec: ModesStudySpec
    pod: PODResult
    pod_weighted: PODResult
    sensing: MastSensing
    rows: Tuple[ImuRow, ...]
    observer: MastObserver
    train: ExcitationData = field(repr=False)
    validation: ExcitationData = field(repr=False)
    psi_true: np.ndarray = field(repr=False)
    psi_est: np.ndarray = field(repr=False)
    psi_rms_motion: float = 0.0
    velocity_rms: float = 0.0
    velocity_motion_rms: float = 0.0
    pod_parts: Dict[str, PODResult] = field(default_factory=dict, repr=False)

    def row(self, n: int) -> ImuRow:
        return next(r for r in self.rows if r.n_imus == n)


def _rms(e: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.sum(e**2, axis=1))))


def run_modes_study(robot: MastRobot, spec: ModesStudySpec = ModesStudySpec()) -> ModesStudy:
    """Run steps 1-4 on ``robot``; deterministic for ``spec.seed``."""
    n_f = len(robot.mast)
    if not 1 <= spec.r <= n_f:
        raise InputError(f"number of modes must be in 1..{n_f}", key="modes")
    segs = MAST_SEGMENT_FRAMES[1:]
    if not 1 <= spec.n_imus <= len(segs) or not spec.n_imus <= spec.max_imus <= len(segs):
        raise InputError(f"number of IMUs must be in 1..{len(segs)}", key="imus", choices=None)
    if spec.method not in METHODS:
        raise InputError(f"unknown estimator '{spec.method}'", key="method", choices=METHODS)
    if spec.training not in TRAINING:
        raise InputError(f"unknown training '{spec.training}'", key="training", choices=TRAINING)
    q_start = robot.static_equilibrium(robot.configuration())
    K_f, B_f = robot.rm.spec.K_f, robot.rm.spec.B_f
    stage = tuple(int(k) for k in robot.act_stage)
    ex = task_excitation(len(robot.act), stage, spec.seed, spec.duration)
    progress("modes: training excitation, %.1f s simulated ...", spec.duration)
    train = simulate_excitation(robot.model, robot.mast, robot.act, K_f, B_f, q_start, ex)
    progress("modes: validation excitation, %.1f s simulated ...", spec.validation_duration)
    val = simulate_excitation(robot.model, robot.mast, robot.act, K_f, B_f, q_start,
                              replace(ex, seed=spec.seed + 1000, duration=spec.validation_duration,
                                      settle=min(2.0, 0.25 * spec.validation_duration)))
    parts = {"open-loop": compute_pod(train.q[:, robot.mast])}
    if spec.training == "mixed":
        progress("modes: closed-loop training run, %.1f s simulated ...", spec.closed_loop_duration)
        closed = closed_loop_training(robot, spec.closed_loop_duration, spec.seed)
        parts["closed-loop"] = compute_pod(closed.q[:, robot.mast])
        train = ExcitationData(np.r_[train.t, closed.t + train.t[-1] + 0.01], np.vstack([train.q, closed.q]),
                               np.vstack([train.v, closed.v]))
    qf, vf = train.q[:, robot.mast], train.v[:, robot.mast]
    M_f = robot.mass_matrix(q_start)[np.ix_(robot.mast, robot.mast)]
    pod_plain, pod_w = compute_pod(qf), compute_pod(qf, weight=M_f)
    pod = pod_w if spec.weighted else pod_plain
    C_q = pod.covariance()
    C_v = vf.T @ vf / len(vf)
    sensing = build_mast_sensing(robot.model, robot.configuration(), robot.mast, segs, MAST_END_FRAME,
                                 spec.tilt_std, spec.rate_std)
    S, U = sensing.S, np.array(pod.modes)
    psi_ref = sensing.psi0 + S @ pod.mean
    rng = np.random.default_rng(spec.seed + 2000)
    vq, vv = val.q[:, robot.mast], val.v[:, robot.mast]
    all_seg = tuple(range(len(segs)))
    tilt_all, rate_all, psi_true = measure_mast(robot.model, sensing, vq, vv, all_seg, rng)
    progress("modes: POD of %d snapshots, IMU placement for 1..%d IMUs", len(qf), spec.max_imus)
    rows, observer, psi_est = [], None, None
    for n in range(1, spec.max_imus + 1):
        pl = place_imus(sensing.H_list, sensing.tilt_noise(), n, U, C_q, S, spec.r, spec.method)
        cols = np.concatenate([[2 * k, 2 * k + 1] for k in pl.segments])
        H = sensing.stacked(pl.segments)
        C_w = spec.tilt_std**2 * np.eye(len(cols))
        pred, meas, meas_xy = {}, {}, {}
        variants = [(m, spec.r) for m in METHODS] + [("modal-map", n_f)]
        for method, r in variants:
            key = method if r == spec.r else f"{method}-all-modes"
            est = build_estimator(U, C_q, H, C_w, S, r, method, pod.mean, psi_ref)
            e = est.estimate_output(tilt_all[:, cols]) - psi_true
            pred[key] = float(np.sqrt(max(est.cost, 0.0)))
            meas[key] = _rms(e)
            meas_xy[key] = tuple(float(x) for x in np.sqrt(np.mean(e**2, axis=0)))
            if n == spec.n_imus and method == spec.method and r == spec.r:
                vel = build_estimator(U, C_v, H, spec.rate_std**2 * np.eye(len(cols)), S, r, method)
                observer = MastObserver(est, vel, np.array(robot.mast), pl.segments)
                psi_est = est.estimate_output(tilt_all[:, cols])
                vel_err = (vel.estimate_state(rate_all[:, cols]) - vv) @ S.T
        rows.append(ImuRow(n, pl, pred, meas, meas_xy))
    motion = _rms(psi_true - psi_true.mean(axis=0))
    return ModesStudy(spec, pod, pod_plain if spec.weighted else pod_w, sensing, tuple(rows), observer,
                      train, val, psi_true, psi_est, motion, _rms(vel_err), _rms(vv @ S.T), parts)


def mode_shapes(robot: MastRobot, modes: np.ndarray, n_modes: int = 4) -> tuple:
    """Mode shapes as mast deflections: heights ``(n_seg + 1,)`` [m] of the segment tops and
    their horizontal displacement ``(n_modes, n_seg + 1, 2)`` [m] per unit mode coordinate
    (linearised at the straight mast, eq. 2.22: ``q~ = U xi``)."""
    import pinocchio as pin
    m, d = robot.model, robot.model.createData()
    q = robot.configuration()
    pin.computeJointJacobians(m, d, q)
    pin.updateFramePlacements(m, d)
    names = list(MAST_SEGMENT_FRAMES[1:]) + [MAST_END_FRAME]
    ids = [m.getFrameId(n) for n in names]
    # a segment frame sits at the segment's bottom joint; the next frame is its top
    J = np.array([pin.getFrameJacobian(m, d, i, pin.LOCAL_WORLD_ALIGNED)[:2][:, robot.mast] for i in ids])
    heights = np.array([d.oMf[i].translation[2] for i in ids])
    U = np.asarray(modes)[:, :n_modes]
    return heights, np.einsum("kij,jm->mki", J, U)


def make_observer(study: ModesStudy, segments: Tuple[int, ...], r: int, method: str) -> MastObserver:
    """A :class:`MastObserver` for IMUs on ``segments`` (indices into ``study.sensing.segments``)
    with ``r`` modes and estimator ``method``, from the study's POD and rate covariance."""
    sensing, pod = study.sensing, study.pod
    flex = study.observer.flex_idx
    vf = study.train.v[:, flex]
    H = sensing.stacked(segments)
    m = H.shape[0]
    U = np.array(pod.modes)
    pos = build_estimator(U, pod.covariance(), H, sensing.tilt_std**2 * np.eye(m), sensing.S, r, method,
                          pod.mean, sensing.psi0 + sensing.S @ pod.mean)
    vel = build_estimator(U, vf.T @ vf / len(vf), H, sensing.rate_std**2 * np.eye(m), sensing.S, r, method)
    return MastObserver(pos, vel, np.array(flex), tuple(int(k) for k in segments))
