"""``wrenchplan verify DIR``: check a solved plan beyond its linearization."""

from __future__ import annotations

import logging
import sys
from pathlib import Path

import click
import numpy as np

from ..io.atomic import atomic_output_dir, check_writable
from ..io.results import dumps
from .options import json_option, library_errors, out_option, overwrite_option

log = logging.getLogger("wrenchplan")


def _positive(ctx, param, value):
    if value is not None and not value > 0:
        raise click.BadParameter("must be > 0", param_hint=f"--{param.name.replace('_', '-')}")
    return value


def _num(value) -> str:
    return "n/a (no equilibrium)" if value is None or value != value else f"{value:.3f}"


def _table(summary: dict) -> str:
    nl = summary["nonlinear"]
    lines = [f"task {summary['task']} on {summary['robot']} ({summary['contact']['type']} contact), "
             f"state {summary['state']}: {summary['verdict'].upper()}",
             f"polytope check (linear)  {'feasible' if summary['polytope_check']['feasible'] else 'INFEASIBLE':<11}"
             f" min slack {summary['polytope_check']['min_slack']:9.3f}",
             f"nonlinear statics        {'pass' if nl['passed'] else 'FAIL':<11} min slack {nl['min_slack']:9.3f}"
             f"  (linear, same margins {nl['linear_min_slack']:.3f}; controller tau' "
             f"{_num(nl['controller_min_slack'])}); {len(nl['points'])} points, "
             f"max |d tau| {nl['max_tau_difference']:.3f} N m, max |d f_c| {nl['max_f_c_difference']:.3f} N"]
    sim = summary["simulation"]
    if sim is not None:
        rms = ", ".join(f"{v:.2f}" for v in sim["rms_error"])
        lines.append(f"closed-loop simulation   {'pass' if sim['passed'] else 'FAIL':<11} RMS error [{rms}] N, "
                     f"peak torque {sim['peak_torque_utilization']:.2f}, slip {sim['max_slip_mm']:.2f} mm "
                     f"({sim['time_in_slip']:.2f} s), {sim['simulated_time']:.1f} s at "
                     f"{sim['real_time_factor']:.1f}x real time")
    for r in summary["reasons"][:12]:
        lines.append(f"  - {r}")
    if len(summary["reasons"]) > 12:
        lines.append(f"  ... {len(summary['reasons']) - 12} more in verify.json")
    lines.append(f"-> {summary['out']}")
    return "\n".join(lines)


@click.command("verify")
@click.argument("folder", metavar="DIR", type=click.Path(file_okay=False))
@click.option("--samples", default=0, show_default=True, type=click.IntRange(min=0),
              help="Extra points on the surface of W_e^d for the nonlinear check (seeded).")
@click.option("--seed", default=0, show_default=True, help="Seed of the surface samples.")
@click.option("--simulate", is_flag=True, help="Also run the closed-loop dynamic simulation.")
@click.option("--state", "state", type=click.Choice(["optimized", "unoptimized"]), default="optimized",
              show_default=True, help="Which state of the solution to verify.")
@click.option("--dt", default=1e-3, show_default=True, callback=_positive, help="Simulation/control step [s].")
@click.option("--support-stiffness", default=5e4, show_default=True, callback=_positive,
              help="Support contact stiffness [N/m].")
@click.option("--support-damping", default=500.0, show_default=True, help="Support contact damping [N s/m].")
@click.option("--wall-stiffness", default=5e4, show_default=True, callback=_positive, help="Task wall stiffness [N/m].")
@click.option("--wall-damping", default=500.0, show_default=True, help="Task wall damping [N s/m].")
@click.option("--ki", "K_I", default=10.0, show_default=True,
              help="Integral gain K_I of the wrench feedback (3.30) [1/s].")
@click.option("--no-drilling", is_flag=True, help="Skip the drilling ramp after the vertex tour.")
@click.option("--no-figures", is_flag=True, help="Do not draw the PNG figures.")
@out_option
@overwrite_option
@json_option
@library_errors
def verify(folder, samples, seed, simulate, state, dt, support_stiffness, support_damping, wall_stiffness,
           wall_damping, K_I, no_drilling, no_figures, out, overwrite, as_json):
    """Verify the plan in DIR (a folder written by `wrenchplan solve`).

    Solves the full nonlinear equilibrium (E) at every vertex of W_e^d with the contacts
    held, with the least-effort tau' and with the controller's tau' = S_e^dagger(q*) z;
    with --simulate, runs the closed loop (3.9)+(3.30)
    through every vertex and a drilling ramp (pinocchio ABA, semi-implicit Euler).
    Writes verify.json, figures and time series to --out (default DIR/verify, or
    DIR/verify_unoptimized for --state unoptimized), atomically.
    Exit code 0: verified, 1: fails-nonlinear or fails-simulation, 2: bad input.
    """
    from ..io.verify_output import write_verify_output
    from ..verify.contact_model import ContactParams
    from ..verify.controller import ControllerGains
    from ..verify.run import SimulationOptions, verify_solution

    if dt > 0.01:
        raise click.BadParameter("must be <= 0.01 s (a stiff contact needs a small step)", param_hint="--dt")
    for name, value in (("--support-damping", support_damping), ("--wall-damping", wall_damping), ("--ki", K_I)):
        if value < 0 or not np.isfinite(value):
            raise click.BadParameter("must be >= 0", param_hint=name)
    default_out = Path(folder) / ("verify" if state == "optimized" else "verify_unoptimized")
    out_dir = Path(out) if out is not None else default_out
    check_writable(out_dir, overwrite)
    options = SimulationOptions(dt=dt, support=ContactParams(support_stiffness, support_damping),
                                wall=ContactParams(wall_stiffness, wall_damping),
                                gains=ControllerGains(K_I=K_I), drilling=not no_drilling)
    log.info("verify: %s (%s state), %d surface samples%s", folder, state, samples, ", simulating" if simulate else "")
    result = verify_solution(Path(folder), samples=samples, simulate=simulate, state=state, seed=seed, options=options)
    with atomic_output_dir(out_dir, overwrite) as tmp:
        summary = write_verify_output(tmp, result, figures=not no_figures)
    summary["out"] = str(out_dir)
    click.echo(dumps(summary) if as_json else _table(summary))
    sys.exit(0 if result.verdict == "verified" else 1)
