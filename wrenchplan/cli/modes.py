"""``wrenchplan modes ROBOT_SPEC``: mast POD (Sec. 2.2.2) and IMU placement/estimation (Sec. 2.3.4)."""

from __future__ import annotations

import math

import click

from ..errors import InputError
from ..io.results import dumps
from .options import json_option, library_errors, out_option, overwrite_option, verbosity_options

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


FLAGS = {"imus": "'--imus'", "modes": "'--modes'"}  # library InputError keys -> options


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
@verbosity_options
@library_errors
def modes(robot_spec, out, overwrite, as_json, imus, max_imus, n_modes, estimator, weighted, duration,
          validation_duration, training, closed_loop_duration, tilt_noise, rate_noise, seed):
    """Mast modes and IMU-based mast estimation for ROBOT_SPEC (a mast robot, e.g. robots/mast_iiwa.yaml).

    Simulates a task-emulating excitation (arm/stage motions, tool impacts), takes the POD of
    the mast angles, places 1..MAX_IMUS IMUs by the trace of the output error covariance and
    measures the mast-end estimation error on a second simulated run. With --training mixed
    (default) the POD data also hold a closed-loop run of the proposed vibration controller
    under pushes, so that an observer built from it serves that controller. Writes summary.json,
    modes.nc and PNG figures to --out (default reports/modes_<robot name>). Exit 0, 2 bad input.
    """
    from ..api import modes_to

    try:
        run, final = modes_to(robot_spec, out, overwrite, imus=imus, max_imus=max_imus, n_modes=n_modes,
                              estimator=estimator, weighted=weighted, duration=duration,
                              validation_duration=validation_duration, training=training,
                              closed_loop_duration=closed_loop_duration, tilt_noise_deg=tilt_noise,
                              rate_noise_deg=rate_noise, seed=seed)
    except InputError as exc:
        if exc.file is None and exc.key in FLAGS:  # a library key that is one of our options
            raise click.BadParameter(exc.reason, param_hint=FLAGS[exc.key]) from None
        raise
    summary = dict(run.summary, out=str(final))
    if as_json:
        click.echo(dumps(summary))
    else:
        e = summary["energy"]
        click.echo(f"{run.robot_name}: energy of 2 / 4 modes {e['first_2']:.4f} / {e['first_4']:.4f} "
                   f"(thesis 0.943 / 0.987)")
        for r in summary["imus"]:
            click.echo(f"  {r['n_imus']} IMU(s) on {', '.join(r['segments'])}: mast-end RMS error "
                       f"{1e3 * r['measured_rms_m'][estimator]:.2f} mm "
                       f"(predicted {1e3 * r['predicted_rms_m'][estimator]:.2f} mm)")
        click.echo(f"-> {final}")
