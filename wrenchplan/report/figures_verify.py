"""Figures of ``wrenchplan verify``: slack per point, tool-wrench tracking, support contact,
joint torques, base deflection. Pure functions from a :class:`~wrenchplan.verification.run.VerifyResult`
to matplotlib :class:`~matplotlib.figure.Figure` objects (Agg canvas, no display); the
caller saves them (:func:`wrenchplan.io.verify_output.write_verify_output`).
"""

from __future__ import annotations

from typing import Dict, List, Sequence, Tuple

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure

from ..statics.slack_groups import group_columns
from .configuration_section import flex_unit
from .figures_vertices import arm_groups

AXES = ("x", "y", "z", "mx", "my", "mz")
KIND_LABEL = {"torque": "joint torque slack", "contact": "support slack"}
#: one line style per joint group (support arm, task arm, shared), then more for groups of
#: more than ten joints; with the ten colours of ``tab10`` every joint gets its own pair
LINESTYLES = ("-", "--", "-.", ":", (0, (5, 1, 1, 1, 1, 1)), (0, (1, 1)), (0, (8, 2)), (0, (3, 1, 1, 1)))


def joint_styles(groups: Sequence[Tuple[str, Sequence[int]]]) -> Dict[int, Tuple[tuple, object]]:
    """``{joint index: (colour, line style)}``, every pair distinct: the joints of a group
    take the ten ``tab10`` colours in turn, each group its own line style (a group of more
    than ten joints the next styles), so a joint reads by its colour within its panel and
    by its style across panels."""
    colours = colormaps["tab10"].colors
    out, used = {}, 0
    for _, idx in groups:
        idx = list(idx)
        for i, k in enumerate(idx):
            out[int(k)] = (tuple(colours[i % 10]), LINESTYLES[(used + i // 10) % len(LINESTYLES)])
        used += max(1, -(-len(idx) // 10))
    return out


def nonlinear_figure(result) -> Figure:
    """Min slack per point and constraint kind: linear prediction, nonlinear least-effort,
    nonlinear controller ``tau'`` (same points and margins, no wrench ball)."""
    nl, plan = result.nonlinear, result.plan
    pts, groups = nl.points, group_columns(nl.kinds, nl.units)
    fig = Figure(figsize=(6.5, 2.2 + 1.8 * len(groups)))
    x = np.arange(len(pts))
    for g, (kind, _, unit, cols) in enumerate(groups):
        ax = fig.add_subplot(len(groups), 1, g + 1)
        lin = [float(p.linear_slacks[cols].min()) for p in pts]
        least = [float(p.slacks[cols].min()) for p in pts]
        ctl = [float(p.controller_slacks[cols].min()) if p.controller.converged else np.nan for p in pts]
        ax.bar(x - 0.27, lin, 0.27, label="linear prediction (B_tau, B_c)")
        ax.bar(x, least, 0.27, label="nonlinear (E), least-effort tau'")
        ax.bar(x + 0.27, ctl, 0.27, label="nonlinear (E), controller tau'")
        for i, p in enumerate(pts):
            if not (p.equilibrium.converged and p.controller.converged):
                ax.annotate("no eq.", (i, 0.0), ha="center", va="bottom", fontsize=7, color="r")
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_ylabel(f"{KIND_LABEL.get(kind, kind)}\n[{unit}]", fontsize=8)
        ax.set_xticks(x, [p.label.replace("vertex ", "v").replace("sample ", "s") for p in pts] if g == len(groups) - 1
                      else [""] * len(pts), rotation=90, fontsize=7)
        if g == 0:
            ax.legend(fontsize=7, ncol=3, loc="lower center", bbox_to_anchor=(0.5, 1.0))
    fig.suptitle(f"{plan.task.name} ({plan.state_name}): min slack per point (task margins, no wrench ball)",
                 fontsize=9)
    fig.tight_layout()
    return fig


def _tracking(sim, title: str) -> Figure:
    r, units = sim.run, sim.summary.error_units
    n = r.f_e.shape[1]
    fig = Figure(figsize=(8, 1.3 + 1.2 * n))
    for i in range(n):
        ax = fig.add_subplot(n, 1, i + 1)
        ax.plot(r.t, r.f_d[:, i], "k--", lw=1, label="desired f_e^d")
        if not np.array_equal(r.f_r, r.f_d):
            ax.plot(r.t, r.f_r[:, i], ":", color="0.45", lw=1, label="prefiltered reference")
        ax.plot(r.t, r.f_e[:, i], lw=1, label="measured")
        ax.set_ylabel(f"f_e,{AXES[i]} [{units[i]}]", fontsize=8)
        if i == 0:
            rms = ", ".join(f"{v:.2f} {u}" for v, u in zip(sim.summary.rms_error, units))
            ax.set_title(f"{title}: tool wrench (RMS error {rms})", fontsize=9)
            ax.legend(fontsize=8)
    ax.set_xlabel("t [s]")
    fig.tight_layout()
    return fig


def _contact(sim, contact, title: str) -> Figure:
    r = sim.run
    box = contact.box_bounds()
    moments = box is not None and len(box) == 6
    fig = Figure(figsize=(8, 7 if moments else 5))
    rows = 3 if moments else 2
    ax = fig.add_subplot(rows, 1, 1)
    if box is None:
        fn, ft = contact.normal_tangential(r.f_c)
        ax.plot(r.t, ft, label="|f_t|")
        bound = contact.tangential_bound(fn)
        ax.plot(r.t, fn if bound is None else bound, "k--",
                label="f_n" if bound is None else contact.tangential_bound_label())
    else:
        for i in range(3):
            ax.plot(r.t, r.f_c[:, i], label=f"f_c,{AXES[i]}")
        for s in (1, -1):
            ax.axhline(s * box[0], color="k", ls="--", lw=0.8)
    ax.set_ylabel("support force [N]")
    ax.set_title(f"{title}: support contact")
    ax.legend(fontsize=8)
    if moments:
        ax = fig.add_subplot(rows, 1, 2)
        for i in range(3, 6):
            ax.plot(r.t, r.f_c[:, i], label=f"f_c,{AXES[i]}")
        for s in (1, -1):
            ax.axhline(s * box[3], color="k", ls="--", lw=0.8)
        ax.set_ylabel("support moment [N m]")
        ax.legend(fontsize=8)
    ax = fig.add_subplot(rows, 1, rows)
    ax.plot(r.t, r.slip * 1e3)
    ax.set_ylabel("slip [mm]")
    ax.set_xlabel("t [s]")
    fig.tight_layout()
    return fig


def figure_joint_torques(t: np.ndarray, tau_norm: np.ndarray, names: Sequence[str],
                         groups: Sequence[Tuple[str, Sequence[int]]], title: str) -> Figure:
    """Normalized joint torques ``(tau - mid) / tau_lim`` [-] over ``t`` [s], one panel per
    joint group (``groups``: ``(label, indices into names)``, e.g. the support and the task
    arm, :func:`~wrenchplan.report.figures_vertices.arm_groups`), every joint its own colour
    and line style (:func:`joint_styles`), its name in the panel's legend; limits at +/-1
    (solid black)."""
    groups = [(label, list(idx)) for label, idx in groups if len(idx)] or [("joints", list(range(len(names))))]
    styles = joint_styles(groups)
    n = len(groups)
    fig = Figure(figsize=(9, 1.1 + 2.4 * n))
    axs: List = []
    for g, (label, idx) in enumerate(groups):
        ax = fig.add_subplot(n, 1, g + 1, sharex=axs[0] if axs else None)
        axs.append(ax)
        for k in idx:
            colour, ls = styles[k]
            ax.plot(t, tau_norm[:, k], color=colour, ls=ls, lw=1.0, label=names[k])
        for s in (1, -1):  # solid: the dashed style is a joint's
            ax.axhline(s, color="k", lw=1.2)
        ax.set_ylim(-1.15, 1.15)
        ax.set_ylabel("(tau - mid) / tau_lim [-]", fontsize=8)
        ax.set_title(f"{label} ({len(idx)} joints)", fontsize=9)
        ax.grid(True, lw=0.4, alpha=0.5)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False, handlelength=3.0)
    axs[-1].set_xlabel("t [s]")
    fig.suptitle(title, fontsize=10)
    fig.subplots_adjust(left=0.09, right=0.76, top=1 - 0.75 / fig.get_figheight(), bottom=0.55 / fig.get_figheight(),
                        hspace=0.55)
    return fig


def _torques(sim, model, title: str) -> Figure:
    r = sim.run
    mid = 0.5 * (model.tau_max + model.tau_min)
    tn = (r.tau_cmd - mid) / model.tau_lim
    return figure_joint_torques(r.t, tn, model.spec.actuated_joints, arm_groups(model),
                                f"{title}: normalized joint torques (peak {sim.summary.peak_torque_utilization:.2f})")


def _base(sim, model, title: str) -> Figure:
    r = sim.run
    names = model.spec.flexible_joints
    styles = joint_styles([("base", range(len(names)))])
    fig = Figure(figsize=(8, 3.5))
    ax = fig.add_subplot()
    for j, name in enumerate(names):
        colour, ls = styles[j]
        ax.plot(r.t, r.q_f[:, j], color=colour, ls=ls, label=name)
    ax.set_ylabel(f"q_f [{flex_unit(model)}]")  # the flexible joints' unit (not the actuated ones')
    ax.set_xlabel("t [s]")
    ax.set_title(f"{title}: base deflection")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def verify_figures(result) -> Dict[str, Figure]:
    """``{file name: figure}``: ``nonlinear.png`` and, with a simulation, ``tracking.png``,
    ``contact.png``, ``torques.png``, ``base.png``."""
    out = {"nonlinear.png": nonlinear_figure(result)}
    sim = result.simulation
    if sim is not None:
        plan = result.plan
        title = f"{plan.task.name} ({plan.state_name})"
        out["tracking.png"] = _tracking(sim, title)
        out["contact.png"] = _contact(sim, plan.task.contact, title)
        out["torques.png"] = _torques(sim, plan.model, title)
        out["base.png"] = _base(sim, plan.model, title)
    return out
