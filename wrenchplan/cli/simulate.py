"""``wrenchplan simulate SCENARIO``: closed-loop simulation of the mast telerobot (thesis Ch. 2)."""

from __future__ import annotations

import json

import click

from .options import json_option, library_errors, out_option, overwrite_option, verbosity_options


@click.command("simulate")
@click.argument("scenario", type=click.Path(dir_okay=False))
@out_option
@overwrite_option
@json_option
@verbosity_options
@library_errors
def simulate(scenario, out, overwrite, as_json):
    """Simulate SCENARIO (scenarios/*.yaml) under each of its controllers.

    Writes to --out (default reports/sim_<scenario name>): timeseries.nc (NetCDF: q, v, tau_a, x_s,
    EE errors over controller x time), x_s_error.png, ee_error.png, torque_use.png
    (ee_path.png for moving tools) and summary.json (RMS errors in mm, ratios to the
    proposed controller). Exit code 0, or 2 on bad input.
    """
    from ..api import simulate_scenario

    summary, final = simulate_scenario(scenario, out, overwrite)
    if as_json:
        click.echo(json.dumps(summary, indent=2))
    else:
        click.echo(f"{'controller':<22} {'x_s RMS [mm]':>13} {'EE RMS [mm]':>12} {'stage use':>10} {'arm use':>8} "
                   f"{'speed use':>10}  over a velocity limit")
        for name, m in summary["controllers"].items():
            v_use = max(m["peak_velocity_use_stage"], m["peak_velocity_use_arms"])
            over = (f"{m['velocity_limit_violations']} samples (worst {m['peak_velocity_use_joint']})"
                    if m["velocity_limit_violations"] else "none")
            click.echo(f"{name:<22} {m['x_s_error_rms_mm']:>13.3f} {m['ee_error_rms_mm']:>12.3f} "
                       f"{m['peak_torque_use_stage']:>10.3f} {m['peak_torque_use_arms']:>8.3f} {v_use:>10.3f}  {over}")
        click.echo(f"written to {final}")
