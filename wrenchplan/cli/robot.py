"""``wrenchplan robot SPEC``: load a robot spec and show the model that would be planned with."""

from __future__ import annotations

from pathlib import Path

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


def draw(model, q0, q1, path: Path, exaggerate: float) -> None:
    """Skeleton of the neutral (grey) and gravity-loaded (blue) configuration, two views."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..robot_build.gravity_sag import joint_points, skeleton

    frames = (model.support_frame, model.task_frame)
    q1 = q0 + exaggerate * (np.asarray(q1) - q0)
    label1 = "gravity-loaded" + ("" if exaggerate == 1 else f" (deflection x{exaggerate:g})")
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.5))
    for ax, (i, j, name) in zip(axes, ((1, 2, "front view (y-z)"), (0, 2, "side view (x-z)"))):
        for q, color, label, ls in ((q0, "0.6", "neutral", "--"), (q1, "tab:blue", label1, "-")):
            for k, s in enumerate(skeleton(model, q, frames)):
                ax.plot(s[:, i], s[:, j], ls, color=color, lw=1.5, label=label if k == 0 else None)
            pts = joint_points(model, q)
            ax.plot(pts[model.flex_idx, i], pts[model.flex_idx, j], "o", color="tab:orange", ms=6,
                    label="elastic joints" if color != "0.6" else None)
            for f, c, lab in ((frames[0], "tab:green", "support frame"), (frames[1], "tab:red", "task frame")):
                p = model.placement(q, f).translation
                ax.plot(p[i], p[j], "s", color=c, ms=6, label=lab if color != "0.6" else None)
        ax.set_xlabel("xyz"[i] + " [m]")
        ax.set_ylabel("z [m]")
        ax.set_title(name)
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
    axes[1].legend(loc="best", fontsize=8)
    fig.suptitle(f"{model.spec.name}: neutral and gravity-loaded configuration")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


@click.command("robot")
@click.argument("spec", type=click.Path(dir_okay=False))
@out_option
@overwrite_option
@json_option
@click.option("--exaggerate", type=click.FloatRange(min=0.0, min_open=True), default=10.0, show_default=True,
              help="Scale of the base deflection in the picture.")
@verbosity_options
@library_errors
def robot(spec, out, overwrite, as_json, exaggerate):
    """Load robot SPEC and show the model that is planned with.

    Prints the joint table (kind flexible / actuated / locked, limits, K_f, B_f, torque
    limits), the frames usable as support and task frames and the total mass. Writes to
    --out (default reports/robot_<name>/), atomically: robot.png (skeleton of the neutral and
    the gravity-loaded configuration: S_f^T g(q) + K_f q_f = 0 with q_a at neutral),
    robot.urdf (the composed model, locked joints fixed) and robot.json.
    Exit code 0, or 2 with the file and key on bad input.
    """
    from ..io.atomic import atomic_output_dir, check_writable, default_out
    from ..io.results import dumps
    from ..io.robot_file import read_robot_spec
    from ..model import RobotModel
    from ..robot_build.gravity_sag import gravity_loaded
    from ..robot_build.summary import summarize

    model = RobotModel(read_robot_spec(Path(spec)))
    out_dir = Path(out) if out is not None else default_out("reports", f"robot_{model.spec.name}")
    check_writable(out_dir, overwrite)
    summary = summarize(model)
    q0 = model.neutral()
    loaded = gravity_loaded(model, q0)
    shift = [float(np.linalg.norm(model.placement(loaded.q, f).translation - model.placement(q0, f).translation))
             for f in (model.support_frame, model.task_frame)]
    sag = {"q_f": loaded.q[model.flex_idx], "residual": loaded.residual, "success": loaded.success,
           "support_shift": shift[0], "task_shift": shift[1]}
    record = {"robot": summary.name, "spec": str(Path(spec).resolve()), "mass": summary.mass, "com": summary.com,
              "joints": [{k: v for k, v in vars(r).items() if v is not None} for r in summary.joints],
              "frames": list(summary.frames), "support_frame": model.spec.support_frame,
              "task_frame": model.spec.task_frame, "locked_joints": dict(model.spec.locked_joints),
              "q_neutral": q0, "q_gravity_loaded": loaded.q, "gravity_loaded": sag, "out": str(out_dir)}
    with atomic_output_dir(out_dir, overwrite) as tmp:
        draw(model, q0, loaded.q, tmp / "robot.png", exaggerate)
        (tmp / "robot.urdf").write_text(model.urdf_text, encoding="utf-8")
        (tmp / "robot.json").write_text(dumps(record), encoding="utf-8")
    click.echo(dumps(record) if as_json else joint_table(summary, sag) + f"\n-> {out_dir}")
