"""``robot.png`` of `wrenchplan robot`: the neutral and the gravity-loaded configuration of a
robot model, front and side views (matplotlib Agg, rendered to PNG bytes)."""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..robot_build.gravity_sag import joint_points, skeleton  # noqa: E402


def robot_sag_png(model, q0, q1, exaggerate: float, dpi: int = 110) -> bytes:
    """PNG of the skeleton of the neutral (grey) and gravity-loaded (blue) configuration ``q1``
    (its deflection from ``q0`` scaled by ``exaggerate``), two views (front y-z, side x-z) [m]."""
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
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    return buf.getvalue()
