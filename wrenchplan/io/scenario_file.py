"""Read a Chapter 2 simulation scenario (``scenarios/*.yaml``) into a ScenarioSpec.

Format (every key but ``robot`` and ``duration`` optional)::

    name: push_y
    robot: ../robots/mast_iiwa.yaml          # relative to this file
    duration: 5.0                            # [s]
    dt: 0.001                                # [s] (1 kHz)
    record_every: 10                         # keep every 10th step
    controllers: [proposed, impedance, no_vibration_control]
    initial: {stage: [0, 0], left_arm: [7 values], right_arm: [7 values]}   # [rad, m]
    trajectory: {type: hold | circle | line, arm: right | left | both, radius: 0.15, plane: yz,
                 direction: [1, 0, 0], amplitude: 0.15, period: 1.2, ramp: 1.0}
    disturbance:                             # forces on the robot, world frame [N]
      - {frame: stage_end, force: [0, 300, 0], start: 0.2, duration: 0.3, shape: half_sine}
    gains: {stage_hz: 5.0, shape_hz: 5.0}    # stage lock / shape system bandwidths [Hz]
    saturate: true                           # clip tau_a to the torque limits
    estimator: {imus: 2, modes: 4, method: map, tilt_noise_deg: 0.02, rate_noise_deg_s: 0.05,
                training_duration: 30}       # optional: controllers on the IMU estimate of the mast
"""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from ..mast.controllers import CONTROLLERS
from ..mast.robot import ARM_POSTURE
from ..mast.scenarios import PLANES, EstimatorSpec, PushSpec, ScenarioSpec, TrajectorySpec
from .schema import Section, load_mapping

KEYS = ("name", "robot", "duration", "dt", "record_every", "controllers", "initial", "trajectory",
        "disturbance", "gains", "saturate", "estimator")
ESTIMATOR_KEYS = ("imus", "modes", "method", "tilt_noise_deg", "rate_noise_deg_s", "training_duration", "seed")
TRAJ_KEYS = ("type", "arm", "radius", "plane", "direction", "amplitude", "period", "ramp")
PUSH_KEYS = ("frame", "force", "start", "duration", "shape")


def _trajectory(sec: Section) -> TrajectorySpec:
    sec.allow(TRAJ_KEYS)
    d = TrajectorySpec()
    return TrajectorySpec(
        kind=sec.string("type", d.kind, choices=("hold", "circle", "line")),
        arm=sec.string("arm", d.arm, choices=("right", "left", "both")),
        radius=sec.number("radius", d.radius, positive=True),
        plane=sec.string("plane", d.plane, choices=tuple(PLANES)),
        direction=tuple(float(x) for x in sec.array("direction", (3,), d.direction, unit=True)),
        amplitude=sec.number("amplitude", d.amplitude, positive=True),
        period=sec.number("period", d.period, positive=True),
        ramp=sec.number("ramp", d.ramp, low=0.0),
    )


def _pushes(raw, path: Path):
    if raw is None:
        return ()
    if not isinstance(raw, list):
        raise InputError("must be a list of pushes", path, "disturbance")
    out = []
    for k, item in enumerate(raw):
        sec = Section(item, path, f"disturbance[{k}]")
        sec.allow(PUSH_KEYS)
        out.append(PushSpec(
            frame=sec.string("frame", "stage_end"), force=tuple(float(x) for x in sec.array("force", (3,))),
            start=sec.number("start", 0.0, low=0.0), duration=sec.number("duration", positive=True),
            shape=sec.string("shape", "half_sine", choices=("half_sine", "step")),
        ))
    return tuple(out)


def _estimator(sec: Section):
    """``estimator:`` (optional): the controllers run on the IMU estimate of the mast."""
    from ..mast.estimation import METHODS

    sec.allow(ESTIMATOR_KEYS)
    d = EstimatorSpec()
    imus = sec.number("imus", d.imus, integer=True, low=1)
    if imus > 6:
        raise sec.error("imus", f"at most 6 (one per moving mast segment), got {imus}")
    modes = sec.number("modes", d.modes, integer=True, low=1)
    if modes > 12:
        raise sec.error("modes", f"at most 12 (the mast's degrees of freedom), got {modes}")
    return EstimatorSpec(
        imus=imus, modes=modes, method=sec.string("method", d.method, choices=tuple(METHODS)),
        tilt_noise_deg=sec.number("tilt_noise_deg", d.tilt_noise_deg, low=0.0),
        rate_noise_deg_s=sec.number("rate_noise_deg_s", d.rate_noise_deg_s, low=0.0),
        training_duration=sec.number("training_duration", d.training_duration, positive=True),
        seed=sec.number("seed", d.seed, integer=True, low=0))


def read_scenario(path: Path) -> ScenarioSpec:
    """Parse and validate a scenario file; ``ScenarioSpec.robot`` is the resolved robot spec path."""
    path = Path(path)
    sec = Section(load_mapping(path), path)
    sec.allow(KEYS)
    robot = (path.parent / sec.string("robot")).resolve()
    if not robot.is_file():
        raise sec.error("robot", f"robot spec not found: {robot}")
    duration = sec.number("duration", positive=True)
    dt = sec.number("dt", 1e-3, positive=True)
    if dt > duration:
        raise sec.error("dt", f"must be <= duration ({duration})")
    controllers = sec.strings("controllers", list(CONTROLLERS))
    if not controllers:
        raise sec.error("controllers", "must name at least one controller", CONTROLLERS)
    for c in controllers:
        if c not in CONTROLLERS:
            raise sec.error("controllers", f"unknown controller '{c}'", CONTROLLERS)
    init = sec.section("initial", {})
    init.allow(("stage", "left_arm", "right_arm"))
    gains = sec.section("gains", {})
    gains.allow(("stage_hz", "shape_hz"))
    pushes = _pushes(sec.raw("disturbance", None), path)
    for k, p in enumerate(pushes):
        if p.start >= duration:
            raise InputError(f"starts after the end of the simulation ({duration} s)", path, f"disturbance[{k}].start")
    return ScenarioSpec(
        name=sec.label("name"), robot=str(robot), duration=duration, dt=dt,
        controllers=tuple(controllers), trajectory=_trajectory(sec.section("trajectory", {})), pushes=pushes,
        stage=tuple(float(x) for x in init.array("stage", (2,), [0.0, 0.0])),
        left_arm=tuple(float(x) for x in init.array("left_arm", (7,), list(ARM_POSTURE))),
        right_arm=tuple(float(x) for x in init.array("right_arm", (7,), list(ARM_POSTURE))),
        record_every=sec.number("record_every", 10, low=1, integer=True),
        stage_hz=gains.number("stage_hz", 5.0, positive=True), shape_hz=gains.number("shape_hz", 5.0, positive=True),
        saturate=sec.boolean("saturate", True), source=str(path),
        estimator=_estimator(sec.section("estimator")) if sec.has("estimator") else None,
    )
