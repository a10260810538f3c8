"""``wrenchplan simulate SCENARIO``: closed-loop simulation of the mast telerobot (thesis Ch. 2)."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import click

from ..io.atomic import atomic_output_dir, check_writable, default_out
from ..io.robot_file import read_robot_spec
from ..io.scenario_file import read_scenario
from .options import json_option, library_errors, out_option, overwrite_option

log = logging.getLogger("wrenchplan")


@click.command("simulate")
@click.argument("scenario", type=click.Path(dir_okay=False))
@out_option
@overwrite_option
@json_option
@library_errors
def simulate(scenario, out, overwrite, as_json):
    """Simulate SCENARIO (scenarios/*.yaml) under each of its controllers.

    Writes to --out (default runs/<scenario name>): timeseries.nc (NetCDF: q, v, tau_a, x_s,
    EE errors over controller x time), x_s_error.png, ee_error.png, torque_use.png
    (ee_path.png for moving tools) and summary.json (RMS errors in mm, ratios to the
    proposed controller). Exit code 0, or 2 on bad input.
    """
    from ..mast.figures import scenario_figures
    from ..mast.report import scenario_dataset, scenario_summary
    from ..mast.robot import MastRobot
    from ..mast.scenarios import run_scenario

    spec = read_scenario(Path(scenario))
    final = Path(out) if out is not None else default_out("runs", spec.name)
    check_writable(final, overwrite)
    robot = MastRobot(read_robot_spec(Path(spec.robot)))
    log.info("simulating %s: %s for %.1f s", spec.name, ", ".join(spec.controllers), spec.duration)
    runs = run_scenario(robot, spec)
    summary = scenario_summary(spec, runs)
    with atomic_output_dir(final, overwrite) as tmp:
        scenario_dataset(robot, spec, runs).to_netcdf(tmp / "timeseries.nc")
        for stem, fig in scenario_figures(robot, spec, runs).items():
            fig.savefig(tmp / f"{stem}.png", dpi=110, bbox_inches="tight")
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    if as_json:
        click.echo(json.dumps(summary, indent=2))
    else:
        click.echo(f"{'controller':<22} {'x_s RMS [mm]':>13} {'EE RMS [mm]':>12} {'stage use':>10} {'arm use':>8}")
        for name, m in summary["controllers"].items():
            click.echo(f"{name:<22} {m['x_s_error_rms_mm']:>13.3f} {m['ee_error_rms_mm']:>12.3f} "
                       f"{m['peak_torque_use_stage']:>10.3f} {m['peak_torque_use_arms']:>8.3f}")
        click.echo(f"written to {final}")
