"""``wrenchplan modes ROBOT_SPEC``: mast POD (Sec. 2.2.2) and IMU placement/estimation (Sec. 2.3.4)."""

from __future__ import annotations

import logging
import math
import time
from pathlib import Path

import click
import numpy as np

from ..io.atomic import atomic_output_dir, check_writable, default_out
from ..io.results import dumps
from ..io.robot_file import read_robot_spec
from .options import json_option, library_errors, out_option, overwrite_option

log = logging.getLogger("wrenchplan")
# [s] shortest simulated run: at the 1 ms step, a snapshot every 10 ms after a 25 % settle, a
# run this long gives 7 snapshots (the POD and the velocity estimate need at least 3)
MIN_DURATION = 0.1


def _duration(ctx, param, value):
    if not (math.isfinite(value) and value >= MIN_DURATION):
        raise click.BadParameter(f"must be a number of seconds >= {MIN_DURATION:g}, got {value:g}")
    return value


def _noise(ctx, param, value):
    if not (math.isfinite(value) and value >= 0):
        raise click.BadParameter(f"must be >= 0, got {value:g}")
    return value


def _summary(st, robot_name: str, seconds: float) -> dict:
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


def _dataset(st, heights, shapes):
    import xarray as xr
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


@click.command("modes")
@click.argument("robot_spec", type=click.Path(dir_okay=False))
@out_option
@overwrite_option
@json_option
@click.option("--imus", default=2, show_default=True, type=click.IntRange(min=1),
              help="Number of IMUs for the headline estimate.")
@click.option("--max-imus", default=6, show_default=True, type=click.IntRange(min=1),
              help="Placement and errors for 1..N IMUs (at most one per mast segment).")
@click.option("--modes", "n_modes", default=4, show_default=True, type=click.IntRange(min=1),
              help="Dominant modes r (2.22), at most the mast's flexible joints.")
@click.option("--estimator", type=click.Choice(["pinv", "map", "modal-map"]), default="map", show_default=True,
              help="pinv: (2.25); map: (2.25)+(2.26); modal-map: Gaussian posterior of the r modes.")
@click.option("--weighted", is_flag=True, help="M^1/2-weighted POD (mast inertia) instead of plain.")
@click.option("--duration", default=60.0, show_default=True, type=float, callback=_duration,
              help="Training excitation [s].")
@click.option("--validation-duration", default=30.0, show_default=True, type=float, callback=_duration,
              help="Ground-truth run [s].")
@click.option("--training", type=click.Choice(["open-loop", "mixed"]), default="mixed", show_default=True,
              help="POD data: the open-loop excitation, or it plus a closed-loop run of the proposed controller.")
@click.option("--closed-loop-duration", default=30.0, show_default=True, type=float, callback=_duration,
              help="Closed-loop part of the training data (--training mixed) [s].")
@click.option("--tilt-noise", default=0.02, show_default=True, type=float, callback=_noise,
              help="IMU tilt noise std [deg].")
@click.option("--rate-noise", default=0.05, show_default=True, type=float, callback=_noise,
              help="Gyro noise std [deg/s].")
@click.option("--seed", default=0, show_default=True, type=click.IntRange(min=0),
              help="Seed of the excitations and the sensor noise.")
@library_errors
def modes(robot_spec, out, overwrite, as_json, imus, max_imus, n_modes, estimator, weighted, duration,
          validation_duration, training, closed_loop_duration, tilt_noise, rate_noise, seed):
    """Mast modes and IMU-based mast estimation for ROBOT_SPEC (a mast robot, e.g. robots/mast_iiwa.yaml).

    Simulates a task-emulating excitation (arm/stage motions, tool impacts), takes the POD of
    the mast angles, places 1..MAX_IMUS IMUs by the trace of the output error covariance and
    measures the mast-end estimation error on a second simulated run. With --training mixed
    (default) the POD data also hold a closed-loop run of the proposed vibration controller
    under pushes, so that an observer built from it serves that controller. Writes summary.json,
    modes.nc and PNG figures to --out (default reports/modes_<robot>). Exit 0, 2 bad input.
    """
    from ..mast.modes_study import ModesStudySpec, mode_shapes, run_modes_study
    from ..mast.robot import MAST_SEGMENT_FRAMES, MastRobot
    from . import modes_figures as figs

    spec_path = Path(robot_spec)
    spec = read_robot_spec(spec_path)
    final = Path(out) if out is not None else default_out("reports", f"modes_{spec.name}")
    check_writable(final, overwrite)
    robot = MastRobot(spec)
    n_segments = len(MAST_SEGMENT_FRAMES) - 1  # the segments above the base, one IMU each at most
    if imus > n_segments:
        raise click.BadParameter(f"the number of IMUs must be in 1..{n_segments} (one per mast segment), "
                                 f"got {imus}", param_hint="'--imus'")
    if n_modes > len(robot.mast):
        raise click.BadParameter(f"the number of modes must be in 1..{len(robot.mast)} (the mast's flexible "
                                 f"joints), got {n_modes}", param_hint="'--modes'")
    study_spec = ModesStudySpec(duration=duration, validation_duration=validation_duration, seed=seed, r=n_modes,
                                method=estimator, weighted=weighted, tilt_std=math.radians(tilt_noise),
                                rate_std=math.radians(rate_noise), n_imus=imus,
                                max_imus=max(imus, min(max_imus, len(robot.mast) // 2)), training=training,
                                closed_loop_duration=closed_loop_duration)
    t0 = time.perf_counter()
    log.info("simulating %.0f s + %.0f s of mast excitation%s ...", duration, validation_duration,
             f" + {closed_loop_duration:.0f} s closed loop" if training == "mixed" else "")
    st = run_modes_study(robot, study_spec)
    summary = _summary(st, spec.name, time.perf_counter() - t0)
    heights, shapes = mode_shapes(robot, st.pod.modes, 4)
    with atomic_output_dir(final, overwrite) as tmp:
        _dataset(st, heights, shapes).to_netcdf(tmp / "modes.nc")
        base = float(heights[0] - (heights[1] - heights[0]))
        for name, fig in (
            ("modes.png", figs.figure_modes(heights, shapes, base, np.asarray(st.pod.energy_fractions))),
            ("singular_values.png", figs.figure_singular_values(np.asarray(st.pod.singular_values),
                                                               np.asarray(st.pod.energy_fractions))),
            ("estimate.png", figs.figure_estimate(
                st.validation.t, st.psi_true, st.psi_est, [r.n_imus for r in st.rows],
                {k: [r.measured_rms[k] for r in st.rows] for k in st.rows[0].measured_rms},
                f"{estimator}, {imus} IMUs")),
        ):
            fig.savefig(tmp / name, dpi=110)
            figs.plt.close(fig)
        (tmp / "summary.json").write_text(dumps(summary), encoding="utf-8")
    summary["out"] = str(final)
    if as_json:
        click.echo(dumps(summary))
    else:
        e = summary["energy"]
        click.echo(f"{spec.name}: energy of 2 / 4 modes {e['first_2']:.4f} / {e['first_4']:.4f} "
                   f"(thesis 0.943 / 0.987)")
        for r in summary["imus"]:
            click.echo(f"  {r['n_imus']} IMU(s) on {', '.join(r['segments'])}: mast-end RMS error "
                       f"{1e3 * r['measured_rms_m'][estimator]:.2f} mm "
                       f"(predicted {1e3 * r['predicted_rms_m'][estimator]:.2f} mm)")
        click.echo(f"-> {final}")
