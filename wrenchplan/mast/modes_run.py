"""The ``wrenchplan modes`` study of one mast robot: settings checked against the robot, the
study run (:func:`~wrenchplan.mast.modes_study.run_modes_study`: excitation, POD of the mast
angles, thesis eq. 2.3; IMU placement by ``tr C_e`` and estimation, eqs. 2.22-2.26), its
summary record and its NetCDF dataset (xarray; written by :mod:`wrenchplan.io.modes_output`).

Units: angles [rad], mast-end errors and motions [m], velocities [m/s], durations [s]; the
noise settings arrive in degrees (the CLI's) and are converted here.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..spec.robot_spec import RobotSpec
from .modes_study import ModesStudy, ModesStudySpec, mode_shapes, run_modes_study
from .robot import MAST_SEGMENT_FRAMES, MastRobot

log = logging.getLogger("wrenchplan")


@dataclass(frozen=True)
class ModesRun:
    """A finished study: the study, its summary record (``summary.json``), the mode shapes
    (heights ``(n_seg + 1,)`` [m], shapes ``(4, n_seg + 1, 2)`` [m per unit mode coordinate])."""

    robot_name: str
    study: ModesStudy = field(repr=False)
    summary: dict = field(repr=False)
    heights: np.ndarray = field(repr=False)
    shapes: np.ndarray = field(repr=False)


def study_spec(robot: MastRobot, imus: int = 2, max_imus: int = 6, n_modes: int = 4, estimator: str = "map",
               weighted: bool = False, duration: float = 60.0, validation_duration: float = 30.0,
               training: str = "mixed", closed_loop_duration: float = 30.0, tilt_noise_deg: float = 0.02,
               rate_noise_deg: float = 0.05, seed: int = 0) -> ModesStudySpec:
    """The study settings for ``robot``; :class:`InputError` (key ``imus`` / ``modes``) when
    there are more IMUs than mast segments or more modes than flexible mast joints."""
    n_segments = len(MAST_SEGMENT_FRAMES) - 1  # the segments above the base, one IMU each at most
    if imus > n_segments:
        raise InputError(f"the number of IMUs must be in 1..{n_segments} (one per mast segment), got {imus}",
                         key="imus")
    if n_modes > len(robot.mast):
        raise InputError(f"the number of modes must be in 1..{len(robot.mast)} (the mast's flexible joints), "
                         f"got {n_modes}", key="modes")
    return ModesStudySpec(duration=duration, validation_duration=validation_duration, seed=seed, r=n_modes,
                          method=estimator, weighted=weighted, tilt_std=math.radians(tilt_noise_deg),
                          rate_std=math.radians(rate_noise_deg), n_imus=imus,
                          max_imus=max(imus, min(max_imus, len(robot.mast) // 2)), training=training,
                          closed_loop_duration=closed_loop_duration)


def run_modes(spec: RobotSpec, **settings) -> ModesRun:
    """Build the mast robot of ``spec``, check ``settings`` (:func:`study_spec`) and run the study."""
    robot = MastRobot(spec)
    s = study_spec(robot, **settings)
    t0 = time.perf_counter()
    log.info("simulating %.0f s + %.0f s of mast excitation%s ...", s.duration, s.validation_duration,
             f" + {s.closed_loop_duration:.0f} s closed loop" if s.training == "mixed" else "")
    st = run_modes_study(robot, s)
    summary = modes_summary(st, spec.name, time.perf_counter() - t0)
    heights, shapes = mode_shapes(robot, st.pod.modes, 4)
    return ModesRun(spec.name, st, summary, heights, shapes)


def modes_summary(st: ModesStudy, robot_name: str, seconds: float) -> dict:
    """The ``summary.json`` record: settings, singular values [rad^2] and energies (eq. 2.3),
    the placements and mast-end errors [m] per number of IMUs, beside the thesis' numbers."""
    segs = st.sensing.segments
    chosen = st.row(st.spec.n_imus)
    rows = [{
        "n_imus": r.n_imus,
        "segments": [segs[k] for k in r.placement.segments],
        "search": r.placement.search,
        "trace_C_e_m2": r.placement.cost,
        "predicted_rms_m": r.predicted_rms,
        "measured_rms_m": r.measured_rms,
        "measured_rms_xy_m": r.measured_rms_xy,
    } for r in st.rows]
    s = st.spec
    return {
        "robot": robot_name,
        "settings": {"duration_s": s.duration, "validation_duration_s": s.validation_duration, "seed": s.seed,
                     "modes_r": s.r, "estimator": s.method, "weighted": s.weighted, "training": s.training,
                     "closed_loop_duration_s": s.closed_loop_duration if s.training == "mixed" else 0.0,
                     "tilt_noise_rad": s.tilt_std, "rate_noise_rad_s": s.rate_std,
                     "snapshots": int(st.pod.n_samples)},
        "singular_values": st.pod.singular_values,
        "energy_fractions": st.pod.energy_fractions,
        "energy": {"first_2": st.pod.energy(2), "first_4": st.pod.energy(4),
                   "thesis_first_2": 0.943, "thesis_first_4": 0.987},
        "energy_mass_weighted": {"first_2": st.pod_weighted.energy(2), "first_4": st.pod_weighted.energy(4)},
        "energy_by_training_part": {k: {"first_2": p.energy(2), "first_4": p.energy(4)} for k, p in st.pod_parts.items()},
        "placement": {"n_imus": s.n_imus, "segments": [segs[k] for k in chosen.placement.segments],
                      "trace_C_e_m2": chosen.placement.cost},
        "mast_end_rms_error_m": chosen.measured_rms[s.method],
        "thesis_rms_error_2_imus_m": 2.82e-3,
        "mast_end_motion_rms_m": st.psi_rms_motion,
        "mast_end_velocity_rms_error_m_s": st.velocity_rms,
        "mast_end_velocity_rms_m_s": st.velocity_motion_rms,
        "imus": rows,
        "seconds": seconds,
    }


def modes_dataset(run: ModesRun):
    """``modes.nc`` as an :class:`xarray.Dataset`: POD (singular values [rad^2], modes, mean
    [rad], snapshots [rad]), sensing matrices ``H``, ``S`` [m/rad], mode shapes, the validation
    mast-end path true/estimated [m] and the RMS errors [m] per number of IMUs and estimator."""
    import xarray as xr

    st, heights, shapes = run.study, run.heights, run.shapes
    segs = list(st.sensing.segments)
    n = [r.n_imus for r in st.rows]
    keys = list(st.rows[0].measured_rms)
    return xr.Dataset(
        {
            "singular_values": (("mode",), np.asarray(st.pod.singular_values), {"units": "rad^2"}),
            "energy_fraction": (("mode",), np.asarray(st.pod.energy_fractions)),
            "modes": (("joint", "mode"), np.asarray(st.pod.modes)),
            "mean": (("joint",), np.asarray(st.pod.mean), {"units": "rad"}),
            "snapshots": (("time", "joint"), st.train.q[:, st.observer.flex_idx], {"units": "rad"}),
            "H": (("segment", "axis", "joint"), np.asarray(st.sensing.H)),
            "S": (("axis", "joint"), np.asarray(st.sensing.S), {"units": "m/rad"}),
            "mode_shape": (("mode4", "height", "axis"), shapes, {"units": "m per unit mode coordinate"}),
            "psi_true": (("vtime", "axis"), st.psi_true, {"units": "m"}),
            "psi_est": (("vtime", "axis"), st.psi_est, {"units": "m"}),
            "measured_rms": (("n_imus", "estimator"), [[r.measured_rms[k] for k in keys] for r in st.rows],
                             {"units": "m"}),
            "predicted_rms": (("n_imus", "estimator"), [[r.predicted_rms[k] for k in keys] for r in st.rows],
                              {"units": "m"}),
        },
        coords={"mode": np.arange(1, st.pod.n_f + 1), "time": st.train.t, "vtime": st.validation.t,
                "segment": segs, "axis": ["x", "y"], "n_imus": n, "estimator": keys, "height": heights,
                "mode4": np.arange(1, shapes.shape[0] + 1)},
        attrs={"description": "wrenchplan modes: mast POD (thesis eq. 2.3) and IMU estimation (2.22-2.26)",
               "chosen_segments": ",".join(segs[k] for k in st.observer.segments)},
    )
