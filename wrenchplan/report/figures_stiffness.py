"""Stiffness figures: eigenvalues of ``Kbar`` and its parts (3.15), of ``K_e`` (3.28), and the
active stiffness ``K_a*`` against its bounds (3.34e). Pure functions on matrices."""

from __future__ import annotations

from typing import Dict, Sequence, Tuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

PART_STYLE = {
    "Kbar": ("k", "o", r"$\bar K$ (total)"),
    "K_f": ("#8c564b", "s", r"$S_f K_f S_f^T$ (base)"),
    "K_a": ("#9467bd", "^", r"$S_a K_a S_a^T$ (active)"),
    "K_geo": ("#e377c2", "D", r"$K_{geo}$ (total)"),
    "gravity": ("#17becf", "v", r"$K_{geo}$ gravity $\partial g/\partial q$"),
    "contact": ("#2ca02c", "<", r"$K_{geo}$ support $\partial(J_c^T f_c)/\partial q$"),
    "task": ("#1f77b4", ">", r"$K_{geo}$ task $\partial(J_e^T f_e)/\partial q$"),
}


def sym_eigenvalues(K: np.ndarray) -> np.ndarray:
    """Eigenvalues of the symmetric part ``(K + K^T)/2``, descending."""
    K = np.asarray(K, dtype=float)
    return np.sort(np.linalg.eigvalsh(0.5 * (K + K.T)))[::-1]


def _symlog_threshold(values) -> float:
    v = np.abs(np.concatenate([np.ravel(x) for x in values]))
    v = v[v > 0]
    return float(max(np.percentile(v, 10), 1e-6)) if v.size else 1.0


def figure_stiffness_eigenvalues(parts: Dict[str, np.ndarray], K_e: Sequence[Tuple[str, np.ndarray]],
                                 units: Tuple[str, str]) -> plt.Figure:
    """Three panels: (a) ``Kbar``, base, active and geometric parts; (b) the parts of
    ``K_geo``; (c) ``K_e`` of each state. ``units``: joint-space and task-space units."""
    fig, axs = plt.subplots(1, 3, figsize=(15, 4.6), gridspec_kw={"width_ratios": [1.3, 1.3, 0.8]})
    for ax, keys, title in ((axs[0], ("Kbar", "K_f", "K_a", "K_geo"), r"(a) $\bar K = S_f K_f S_f^T + S_a K_a S_a^T + K_{geo}$"),
                            (axs[1], ("gravity", "contact", "task"), r"(b) parts of $K_{geo}$ (forces fixed in the world)")):
        vals = []
        for k in keys:
            if k not in parts:
                continue
            ev = sym_eigenvalues(parts[k])
            vals.append(ev)
            c, m, lab = PART_STYLE[k]
            ax.plot(np.arange(1, len(ev) + 1), ev, marker=m, color=c, ls="-" if k == "Kbar" else ":", ms=5,
                    lw=1.2, label=lab)
        ax.set_yscale("symlog", linthresh=_symlog_threshold(vals))
        ax.axhline(0.0, color="0.3", lw=0.8)
        ax.set_xlabel("eigenvalue index (descending)")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_ylabel(f"eigenvalue [{units[0]}]")
        if vals and not np.any(np.concatenate(vals)):
            title += " (all zero)"
        ax.set_title(title, fontsize=10)
        ax.grid(True, lw=0.4, alpha=0.5)
        ax.legend(fontsize=8)
    ax = axs[2]
    width = 0.8 / max(len(K_e), 1)
    n_e = len(K_e[0][1]) if K_e else 0
    for i, (label, K) in enumerate(K_e):
        ev = sym_eigenvalues(K)
        ax.bar(np.arange(1, n_e + 1) - 0.4 + (i + 0.5) * width, ev, width, label=label,
               color=("#d62728", "#7f7f7f", "#bcbd22")[i % 3])
    ax.set_yscale("log" if all(sym_eigenvalues(K).min() > 0 for _, K in K_e) else "symlog")
    ax.set_xticks(np.arange(1, n_e + 1))
    ax.set_xlabel("eigenvalue index (descending)")
    ax.set_ylabel(f"eigenvalue of $K_e$ [{units[1]}]")
    ax.set_title(r"(c) task-space stiffness $K_e = \Lambda^{-1}$ (3.28)", fontsize=10)
    ax.grid(True, axis="y", lw=0.4, alpha=0.5)
    ax.legend(fontsize=8)
    fig.suptitle("Stiffness at the nominal state: eigenvalues (symmetric parts; log scale, linear near 0)", fontsize=12)
    fig.subplots_adjust(left=0.06, right=0.99, bottom=0.12, top=0.85, wspace=0.3)
    return fig


def figure_active_stiffness(K_a: np.ndarray, K_min: np.ndarray, K_max: np.ndarray, names: Sequence[str],
                            unit: str, K_a_unopt: np.ndarray | None = None) -> plt.Figure:
    """Diagonal of ``K_a*`` per joint against ``[K_a_min, K_a_max]``; bounds met are marked."""
    d = np.diag(np.asarray(K_a, dtype=float))
    x = np.arange(len(d))
    fig, ax = plt.subplots(figsize=(13, 4.4))
    ax.bar(x, K_max - K_min, 0.7, bottom=K_min, color="0.9", edgecolor="0.6", label=r"allowed range $[K_{a,min}, K_{a,max}]$")
    at_bound = np.isclose(d, K_min, rtol=1e-3) | np.isclose(d, K_max, rtol=1e-3)
    ax.scatter(x[~at_bound], d[~at_bound], color="#9467bd", s=60, zorder=3, label=r"$K_a^*$ diagonal")
    ax.scatter(x[at_bound], d[at_bound], color="#9467bd", edgecolor="#d62728", linewidth=2, s=70, zorder=3,
               label=r"$K_a^*$ at a bound")
    if K_a_unopt is not None:
        ax.scatter(x, np.diag(K_a_unopt), marker="x", color="0.3", zorder=3, label=r"unoptimized $K_a$")
    off = np.abs(K_a - np.diag(d)).max()
    ax.set_yscale("log")
    ax.set_ylim(0.6 * min(K_min.min(), d.min()), 1.6 * max(K_max.max(), d.max()))
    ax.set_xticks(x, names, rotation=30, ha="right", fontsize=8)
    ax.set_ylabel(f"stiffness [{unit}]")
    title = r"Active stiffness $K_a^*$ (3.34) against its bounds"
    if off > 0:
        title += f" (off-diagonal entries up to {off:.3g} {unit}, not drawn)"
    ax.set_title(title, fontsize=11)
    ax.grid(True, axis="y", which="both", lw=0.3, alpha=0.5)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    return fig


# ------------------------------------------------------------------ report section
def stiffness_blocks(a, to_figure) -> list:
    """Blocks of the stiffness section: eigenvalues of ``Kbar`` and its parts, ``K_a*``."""
    from . import Heading, Paragraph, Table, fmt_vec

    rec, opt, unopt, model = a.record, a.opt, a.unopt, a.opt.model
    an = opt.analysis
    revolute = [u == "N m" for u in model.torque_units]
    q_unit = "N m/rad" if all(revolute) else ("N/m" if not any(revolute) else "N m/rad or N/m")
    e_unit = "N/m" if opt.task.task_rows == 3 else "N/m (force rows), N m/rad (moment rows)"
    parts = {"Kbar": an.maps.Kbar, "K_f": model.K_f_full(), "K_a": model.embed_actuated(opt.state.K_a),
             "K_geo": an.K_geo.total, "gravity": an.K_geo.gravity, "contact": an.K_geo.contact, "task": an.K_geo.task}
    if not an.with_contact or not np.any(an.K_geo.contact):
        parts.pop("contact")
    fig = figure_stiffness_eigenvalues(parts, [("optimized", an.maps.K_e), ("unoptimized", unopt.analysis.maps.K_e)],
                                       (q_unit, e_unit))
    sc = rec["check"]["state_checks"]
    K_min, K_max = (np.array(rec["K_a_bounds"][k], float) for k in ("min", "max"))
    d = np.diag(np.array(rec["K_a"], float))
    at_min, at_max = int(np.sum(np.isclose(d, K_min, rtol=1e-3))), int(np.sum(np.isclose(d, K_max, rtol=1e-3)))
    rows = [["min eigenvalue of Kbar (symmetric part)", f"{sc['Kbar_min_eig']:.3f} {q_unit}"],
            ["min eigenvalue of K_e (symmetric part)", f"{sc['K_e_min_eig']:.3f} {e_unit}"],
            ["eigenvalues of K_e (re-analysis)", fmt_vec(sym_eigenvalues(an.maps.K_e), 2) + f" {e_unit}"],
            ["eigenvalues of Kbar (re-analysis)", fmt_vec(sym_eigenvalues(an.maps.Kbar), 1) + f" {q_unit}"],
            ["K_a* diagonal at its lower / upper bound", f"{at_min} / {at_max} of {len(d)} joints"]]
    return [Heading("Stiffness"), Paragraph(
        "Kbar = S_f K_f S_f^T + S_a K_a S_a^T + K_geo (3.15) must be positive definite, and so must the task-space stiffness "
        "K_e = Lambda^-1 (3.28). K_geo is the derivative of g(q) + J_c^T f_c* + J_e^T f_e* with the forces fixed in the world."),
        Table("stiffness", ["quantity", "value"], rows, "Minimum eigenvalues from solution.json (check.state_checks)."),
        to_figure("stiffness_eigenvalues", fig, "Eigenvalues of the symmetric parts of Kbar, its base, active and geometric "
                  "parts, the parts of K_geo, and K_e of the optimized and unoptimized states.", svg=True),
        to_figure("stiffness_K_a", figure_active_stiffness(np.array(rec["K_a"], float), K_min, K_max, rec["actuated_joints"],
                                                           q_unit, np.array(rec["unoptimized"]["K_a"], float)),
                  f"Diagonal of K_a* per joint against its bounds [K_a_min, K_a_max] ({q_unit}); "
                  "x: the unoptimized state's K_a.", svg=True)]
