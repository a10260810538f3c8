"""``wrenchplan verify DIR``: check a solved plan beyond its linearization."""

from __future__ import annotations

import math
import sys

import click

from ..errors import InputError
from ..io.results import dumps
from ..statics.slack_groups import split_key
from .options import json_option, library_errors, out_option, overwrite_option, verbosity_options

FLAGS = {"samples": "--samples", "state": "--state"}  # library InputError keys -> options


def _positive(ctx, param, value):
    if value is not None and not (value > 0 and math.isfinite(value)):
        raise click.BadParameter("must be finite and > 0", param_hint=f"--{param.name.replace('_', '-')}")
    return value


def _num(value, unit: str = "") -> str:
    return "n/a (no equilibrium)" if value is None or value != value else f"{value:.3f} {unit}".rstrip()


def _groups(by_group: dict) -> str:
    """``"torque [N m]": 1.5`` -> ``torque 1.500 N m``."""
    return ", ".join(f"{label} {v:.3f} {unit}".rstrip() for (label, unit), v in
                     ((split_key(k), v) for k, v in (by_group or {}).items()))


def _table(summary: dict) -> str:
    """The terminal summary: every number with its unit."""
    nl, lin, v = summary["nonlinear"], summary["linear_check"], summary["verdict"]
    pred = nl["linear_prediction"]
    moment = f", max |m_c - m_c^lin| {nl['max_moment_difference']:.3f} N m" if summary["contact"]["rows"] == 6 else ""
    lines = [f"task {summary['task']} on {summary['robot']} ({summary['contact']['model']}), "
             f"state {summary['state']}: {v['status'].upper()}",
             f"{lin['label']:<44} {'fits' if lin['fits'] else 'DOES NOT FIT':<6} min slack "
             f"{_num(lin['min_slack'], lin['unit'])} ({_groups(lin['min_slack_by_group'])})",
             f"{'nonlinear statics (E), least-effort tau' + chr(39):<44} {'pass' if nl['passed'] else 'FAIL':<6} "
             f"min slack {_num(nl['min_slack'], nl['unit'])} ({_groups(nl['min_slack_by_group'])}); "
             f"controller tau' {_num(nl['controller_min_slack'], nl['controller_unit'] or '')}; "
             f"{len(nl['points'])} points",
             f"  {pred['label']}: {_groups(pred['min_slack_by_group'])}",
             f"  max |tau_a - tau_a^lin| {nl['max_tau_difference']:.3f} {nl['tau_difference_unit']}, "
             f"max |f_c - f_c^lin| {nl['max_f_c_difference']:.3f} N{moment}"]
    sim = summary["simulation"]
    if sim is not None and sim.get("ran"):
        rms = ", ".join(f"{x:.2f} {u}" for x, u in zip(sim["rms_error"], sim["error_units"]))
        ref = ", ".join(f"{x:.2f} {u}" for x, u in zip(sim["rms_reference_error"], sim["error_units"]))
        moment = (f", max support moment {sim['max_contact_moment_N_m']:.2f} N m"
                  if summary["contact"]["rows"] == 6 else "")
        to_ref = "" if ref == rms else f" (to the prefiltered reference [{ref}])"
        lines.append(f"{'closed-loop simulation':<44} {'pass' if sim['passed'] else 'FAIL':<6} "
                     f"RMS error [{rms}]{to_ref}, "
                     f"peak torque use {sim['peak_torque_utilization']:.2f} of the limit, slip "
                     f"{sim['max_slip_mm']:.2f} mm ({sim['time_in_slip_s']:.2f} s), max support force "
                     f"{sim['max_contact_force_N']:.2f} N{moment}, dynamic support-slack loss "
                     f"{_num(sim['contact_slack_loss'], sim['contact_slack_loss_unit'])}; "
                     f"{sim['simulated_time_s']:.1f} s simulated at "
                     f"{sim['real_time_factor']:.1f}x real time")
    elif sim is not None:
        lines.append(f"{'closed-loop simulation':<44} {'NOT RUN':<6} {sim['reason']}")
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
@click.option("--seed", default=0, show_default=True, type=click.IntRange(min=0), help="Seed of the surface samples.")
@click.option("--simulate", is_flag=True, help="Also run the closed-loop dynamic simulation.")
@click.option("--state", "state", type=click.Choice(["optimized", "unoptimized"]), default="optimized",
              show_default=True, help="Which state of the solution to verify.")
@click.option("--dt", default=1e-3, show_default=True, callback=_positive, help="Simulation/control step [s].")
@click.option("--support-stiffness", default=5e4, show_default=True, callback=_positive,
              help="Support contact stiffness [N/m].")
@click.option("--support-damping", default=500.0, show_default=True, help="Support contact damping [N s/m].")
@click.option("--wall-stiffness", default=5e4, show_default=True, callback=_positive, help="Task wall stiffness [N/m].")
@click.option("--wall-damping", default=500.0, show_default=True, help="Task wall damping [N s/m].")
@click.option("--rot-stiffness", default=500.0, show_default=True, callback=_positive,
              help="Rotational stiffness of a 6-row grip and of a 6-D task wall [N m/rad].")
@click.option("--rot-damping", default=5.0, show_default=True,
              help="Rotational damping of a 6-row grip and of a 6-D task wall [N m s/rad].")
@click.option("--ki", "K_I", default=10.0, show_default=True,
              help="Integral gain K_I of the wrench feedback (3.30) [1/s].")
@click.option("--reference-bandwidth", "reference_bandwidth", default=0.0, show_default=True,
              help="Bandwidth of the controller's critically damped reference prefilter [rad/s]; 0: off.")
@click.option("--no-drilling", is_flag=True, help="Skip the drilling ramp after the vertex tour.")
@click.option("--no-figures", is_flag=True, help="Do not draw the PNG figures.")
@out_option
@overwrite_option
@json_option
@verbosity_options
@library_errors
def verify(folder, samples, seed, simulate, state, dt, support_stiffness, support_damping, wall_stiffness,
           wall_damping, rot_stiffness, rot_damping, K_I, reference_bandwidth, no_drilling, no_figures, out, overwrite,
           as_json):
    """Verify the plan in DIR (a folder written by `wrenchplan solve`).

    Solves the full nonlinear equilibrium (E) at every vertex of W_e^d with the contacts
    held, with the least-effort tau' and with the controller's tau' = S_e^dagger(q*) z;
    with --simulate, runs the closed loop (3.9)+(3.30) through every vertex and a drilling
    ramp (pinocchio ABA, semi-implicit Euler) on a compliant support (3D spring, 6-D pose
    spring for a 6-row grip, or Coulomb stick/slip) and wall (6-D for a wrench task).
    Writes verify.json, figures and time series to --out (default DIR/verify, or
    DIR/verify_unoptimized for --state unoptimized), atomically.
    Exit code 0: verified, 1: infeasible, fails-nonlinear or fails-simulation (also when the
    simulation cannot model the plan; the static check is still reported), 2: bad input.
    """
    from ..api import verify_and_write

    if dt > 0.01:
        raise click.BadParameter("must be <= 0.01 s (a stiff contact needs a small step)", param_hint="--dt")
    for name, value in (("--support-damping", support_damping), ("--wall-damping", wall_damping),
                        ("--rot-damping", rot_damping), ("--ki", K_I),
                        ("--reference-bandwidth", reference_bandwidth)):
        if value < 0 or not math.isfinite(value):
            raise click.BadParameter("must be finite and >= 0", param_hint=name)
    try:
        summary, result = verify_and_write(
            folder, out, overwrite, samples=samples, simulate=simulate, state=state, seed=seed,
            figures=not no_figures, dt=dt, support_stiffness=support_stiffness, support_damping=support_damping,
            wall_stiffness=wall_stiffness, wall_damping=wall_damping, rot_stiffness=rot_stiffness,
            rot_damping=rot_damping, K_I=K_I, reference_bandwidth=reference_bandwidth, drilling=not no_drilling)
    except InputError as exc:
        if exc.file is None and exc.key in FLAGS:  # a library key that is one of our options
            raise click.BadParameter(exc.reason, param_hint=FLAGS[exc.key]) from None
        raise
    click.echo(dumps(summary) if as_json else _table(summary))
    sys.exit(0 if result.verdict.accepted else 1)
