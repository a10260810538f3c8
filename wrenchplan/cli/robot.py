"""``wrenchplan robot SPEC``: load a robot spec and show the model that would be planned with."""

from __future__ import annotations

import math

import click
import numpy as np

from .options import json_option, library_errors, out_option, overwrite_option, verbosity_options


def _num(x, fmt="{:.4g}") -> str:
    return "-" if x is None else fmt.format(x)


def joint_table(summary, sag) -> str:
    """The joint table, frames and masses as text."""
    head = f"{'joint':<28} {'kind':<9} {'type':<9} {'lower':>9} {'upper':>9} {'K_f':>9} {'B_f':>8} {'tau_min':>8} {'tau_max':>8}"
    lines = [f"robot {summary.name}: {len(summary.joints)} joints, total mass {summary.mass:.3f} kg, "
             f"COM at neutral [m] {np.round(summary.com, 3).tolist()}", head, "-" * len(head)]
    for r in summary.joints:
        if r.kind == "locked":
            lines.append(f"{r.name:<28} {'locked':<9} {'':<9} at {r.value:.6g}")
            continue
        tau = r.tau or (None, None)
        lines.append(f"{r.name:<28} {r.kind:<9} {r.type:<9} {_num(r.lower):>9} {_num(r.upper):>9} "
                     f"{_num(r.K_f):>9} {_num(r.B_f):>8} {_num(tau[0]):>8} {_num(tau[1]):>8}")
    lines.append(f"frames usable as support_frame / task_frame ({len(summary.frames)}): " + ", ".join(summary.frames))
    lines.append(f"gravity-loaded base (q_a at neutral): q_f = {np.round(sag['q_f'], 5).tolist()}, "
                 f"support frame moves {1e3 * sag['support_shift']:.2f} mm, task frame {1e3 * sag['task_shift']:.2f} mm"
                 + ("" if sag["success"] else f"  (NOT CONVERGED, residual {sag['residual']:.2e} N m)"))
    return "\n".join(lines)


def collision_table(c) -> str:
    """The collision pairs' classification and the tool-frame check as text."""
    if c.setup is None:
        return "collision pairs: the URDF has no <collision> geometry (no clearance check)"
    s, n = c.setup, c.setup.counts()
    mm = f"{1e3 * s.margin:g} mm"
    timing = "read from the cache" if s.cached else f"{c.seconds:.2f} s"
    lines = [f"collision pairs (automatic set-up: {s.samples} configurations by the fitted capsules, margin {mm}, "
             f"{timing}): adjacent {n['Adjacent']}, designed overlaps (Always) {n['Always']}, never within {mm} "
             f"(Never) {n['Never']}, checked {n['checked']}",
             "  a solve disables: " + {"automatic": "the automatic set-up's Always and Never pairs (no pairs declared)",
                                       "declared": f"the {len(c.declared)} declared pairs (collision keys of the spec)",
                                       "none": "no pair (auto_pairs: false): every non-adjacent pair is checked"}[c.in_use]]
    for p in s.pairs:
        if p.reason in ("Always", "Never"):
            lines.append(f"  {p.reason:<6} {p.link1} / {p.link2}: in collision in {100 * p.in_collision:.1f} % of the "
                         f"samples, within {mm} in {100 * p.within_margin:.1f} %, closest {1e3 * p.min_distance:.1f} mm")
    a = c.agreement
    if a is not None:
        lines.append(f"  against the declared pairs: {100 * a['agree']:.1f} % of {a['pairs']} non-adjacent link pairs agree "
                     f"({len(a['both'])} disabled by both, {a['checked_by_both']} checked by both); only automatic "
                     f"{len(a['only_auto'])}, only declared {len(a['only_declared'])}"
                     + "".join(f"\n    only declared: {x} / {y} (automatic: {r})" for x, y, r in a["only_declared"][:10])
                     + (f"\n    ... {len(a['only_declared']) - 10} more in robot.json" if len(a["only_declared"]) > 10 else ""))
    lines += [f"WARNING: {w.message()}" for w in c.tool_frames]
    return "\n".join(lines)


def _finite(ctx, param, value):
    if not math.isfinite(value):  # FloatRange lets nan and inf through
        raise click.BadParameter(f"must be a finite number > 0, got {value:g}")
    return value


def _finite_any(ctx, param, value):
    if not math.isfinite(value):
        raise click.BadParameter(f"must be a finite number >= 0, got {value:g}")
    return value


@click.command("robot")
@click.argument("spec", type=click.Path(dir_okay=False))
@out_option
@overwrite_option
@json_option
@click.option("--write-srdf", "write_srdf", type=click.Path(dir_okay=False), default=None,
              help="Write the automatic collision set-up as an SRDF (MoveIt's disable_collisions).")
@click.option("--write-pairs", "write_pairs", type=click.Path(dir_okay=False), default=None,
              help="Write the automatic set-up's disabled pairs as YAML for the spec's collision.disabled_pairs.")
@click.option("--samples", type=click.IntRange(min=1), default=5000, show_default=True,
              help="Configurations sampled for the collision set-up.")
@click.option("--clearance", type=click.FloatRange(min=0.0), default=0.02, show_default=True, callback=_finite_any,
              help="Margin of the collision set-up and the tool-frame check [m] (a task's margins.clearance).")
@click.option("--exaggerate", type=click.FloatRange(min=0.0, min_open=True), default=10.0, show_default=True,
              callback=_finite,
              help="Scale of the base deflection in the picture.")
@verbosity_options
@library_errors
def robot(spec, out, overwrite, as_json, write_srdf, write_pairs, samples, clearance, exaggerate):
    """Load robot SPEC and show the model that is planned with.

    Prints the joint table (kind flexible / actuated / locked, limits, K_f, B_f, torque
    limits), the frames usable as support and task frames and the total mass. Writes to
    --out (default reports/robot_<name>/), atomically: robot.png (skeleton of the neutral and
    the gravity-loaded configuration: S_f^T g(q) + K_f q_f = 0 with q_a at neutral),
    robot.urdf (the composed model, locked joints fixed) and robot.json.

    Classifies the robot's link pairs as MoveIt's Setup Assistant does (sampled
    configurations, by the fitted capsules): adjacent, designed overlaps (Always), never
    within the clearance (Never), checked; says which pairs a solve disables, and warns
    when a support or task frame sits inside or within the clearance of its own hand.
    --write-srdf / --write-pairs write the classification (an existing file only with
    --overwrite, and only one wrenchplan wrote).
    Exit code 0, or 2 with the file and key on bad input.
    """
    from ..api import describe_robot
    from ..io.results import dumps

    desc, out_dir = describe_robot(spec, out, overwrite, write_srdf=write_srdf, write_pairs=write_pairs,
                                   samples=samples, clearance=clearance, exaggerate=exaggerate)
    written = "".join(f"\n-> {f}" for f in desc.record["written"])
    click.echo(dumps(desc.record) if as_json else joint_table(desc.summary, desc.sag) + "\n"
               + collision_table(desc.pairs) + f"\n-> {out_dir}" + written)
