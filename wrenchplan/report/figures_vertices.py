"""Per-vertex figures of ``W_e^d``: normalized joint torques (thesis Figs. 3.21c/d), the support
force against its box or friction cone, and the slack of every constraint.

Pure functions on arrays (as stored in ``solution.json``: ``check.vertices``); the binding
(vertex, constraint) pair is highlighted in each.
"""

from __future__ import annotations

from typing import List, Sequence, Tuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import TwoSlopeNorm  # noqa: E402
from matplotlib.patches import Patch, Rectangle  # noqa: E402

from ..model import RobotModel  # noqa: E402
from ..statics.slack_groups import kind_of  # noqa: E402

BINDING = "#d62728"
VERTEX_CMAP = "viridis"


def arm_groups(model: RobotModel) -> List[Tuple[str, np.ndarray]]:
    """Actuated joints split by chain: ``support arm`` (towards the support frame), ``task
    arm`` (towards the task frame), ``shared`` (both, e.g. a torso); indices into ``tau_a``."""
    m = model.model
    chain = {}
    for key, frame in (("support", model.support_frame), ("task", model.task_frame)):
        chain[key] = set(m.supports[m.frames[frame].parentJoint])
    groups = {"support arm": [], "task arm": [], "shared": []}
    for k, name in enumerate(model.spec.actuated_joints):
        j = m.getJointId(name)
        s, t = j in chain["support"], j in chain["task"]
        groups["shared" if s == t else ("support arm" if s else "task arm")].append(k)
    return [(label, np.array(idx, dtype=int)) for label, idx in groups.items() if idx]


MANY = 12  # above this many vertices: a colour bar instead of one legend entry per vertex


def _vertex_colours(n: int) -> np.ndarray:
    return plt.get_cmap(VERTEX_CMAP)(np.linspace(0.0, 0.92, max(n, 1)))


def _vertex_key(fig, n: int, x: float = 0.95) -> None:
    """A colour bar of the vertex index at ``x`` (figure fraction; for many vertices; call
    after the layout, leaving the axes' ``right`` below ``x``)."""
    sm = plt.cm.ScalarMappable(cmap=VERTEX_CMAP, norm=plt.Normalize(0, (n - 1) / 0.92))
    fig.colorbar(sm, cax=fig.add_axes((x, 0.15, 0.012, 0.5)), label="vertex index")


def figure_vertex_torques(tau: np.ndarray, tau0: np.ndarray, tau_min: np.ndarray, tau_max: np.ndarray,
                          margin: float, names: Sequence[str], groups: Sequence[Tuple[str, np.ndarray]],
                          binding: dict, unit: str = "N m") -> plt.Figure:
    """Bars of ``(tau_i(v) - mid) / tau_lim`` per joint and vertex against +/-1 (the limits)."""
    mid, half = 0.5 * (tau_max + tau_min), 0.5 * (tau_max - tau_min)
    norm = (tau - mid) / half
    n_v = len(tau)
    cols = _vertex_colours(n_v)
    fig, axs = plt.subplots(len(groups), 1, figsize=(13, 3.4 * len(groups)), squeeze=False)
    width = 0.8 / n_v
    bind_name = binding.get("constraint", "")
    for ax, (label, idx) in zip(axs[:, 0], groups):
        x = np.arange(len(idx))
        for i in range(n_v):
            bars = ax.bar(x - 0.4 + (i + 0.5) * width, norm[i, idx], width, color=cols[i],
                          label=f"vertex {i}" if n_v <= MANY else None)
            if i == binding.get("vertex"):
                for b, k in zip(bars, idx):
                    if f"tau[{names[k]}]" in bind_name:
                        b.set_edgecolor(BINDING)
                        b.set_linewidth(2.5)
                        ax.annotate("binding", (b.get_x() + b.get_width() / 2, b.get_height()), color=BINDING,
                                    ha="center", va="bottom" if b.get_height() >= 0 else "top", fontsize=8)
        ax.scatter(x, ((tau0 - mid) / half)[idx], marker="_", s=300, color="k", zorder=3, label=r"nominal $\tau_a^*$")
        lim = 1.0 - margin / half[idx]
        ax.hlines([1, -1], -0.5, len(idx) - 0.5, colors="k", linewidth=1.2)
        ax.step(np.r_[x - 0.5, x[-1] + 0.5], np.r_[lim, lim[-1]], where="post", color="k", ls=":", lw=1)
        ax.step(np.r_[x - 0.5, x[-1] + 0.5], -np.r_[lim, lim[-1]], where="post", color="k", ls=":", lw=1)
        ax.set_xticks(x, [names[k] for k in idx], rotation=15, fontsize=8)
        ax.set_xlim(-0.5, len(idx) - 0.5)
        ax.set_ylim(min(-1.15, norm[:, idx].min() - 0.1), max(1.15, norm[:, idx].max() + 0.1))
        ax.set_ylabel(r"$(\tau - \tau_{mid}) / \tau_{lim}$ [-]")
        ax.set_title(f"{label}: normalized joint torque at each vertex of " + r"$W_e^d$"
                     + f" (limits ±1, dotted: torque margin {margin:g} {unit})", fontsize=10)
        ax.grid(True, axis="y", lw=0.4, alpha=0.5)
    handles, labels = axs[0, 0].get_legend_handles_labels()
    fig.suptitle(r"Joint torques predicted at the vertices of $W_e^d$ (thesis Figs. 3.21c/d)", fontsize=12)
    h = fig.get_figheight()
    # the legend sits right of the axes, never over the +/-1 limit lines
    fig.subplots_adjust(left=0.07, right=0.86, bottom=1.0 / h, top=1 - 0.8 / h, hspace=1.1 / 3.4 * 2)
    fig.legend(handles, labels, loc="upper left", bbox_to_anchor=(0.87, 1 - 0.8 / h), ncol=1, fontsize=8, frameon=False)
    if n_v > MANY:
        _vertex_key(fig, n_v, x=0.9)
    return fig


def figure_vertex_contact(f_c: np.ndarray, f_c0: np.ndarray, contact, margin: float, binding: dict) -> plt.Figure:
    """``contact``: the task's contact model (:mod:`wrenchplan.contacts`). A box set: the
    components of ``f_c`` per vertex against their bounds. A set described by a normal /
    tangential split (friction cone, push-only contact): ``|f_t|`` against the admissible
    tangential force at ``f_n`` per vertex (the set holds where the bar is below the line)."""
    n_v = len(f_c)
    cols = _vertex_colours(n_v)
    fig, ax = plt.subplots(figsize=(11, 4.2))
    bind_v = binding.get("vertex") if binding.get("kind") == "contact" else None
    bound = contact.box_bounds()
    if bound is None:
        F = np.vstack([f_c0, f_c])
        fn, ft = contact.normal_tangential(F)
        x = np.arange(len(F))
        bars = ax.bar(x - 0.2, ft, 0.4, color=[(0.5, 0.5, 0.5)] + list(cols), label=r"$|f_t|$ tangential")
        tb = contact.tangential_bound(fn)
        ax.bar(x + 0.2, tb, 0.4, color="none", edgecolor="k", hatch="//", label="admissible tangential force")
        ax.bar(x + 0.2, np.maximum(tb - margin, 0), 0.4, color="none", edgecolor="k", ls=":",
               label=f"admissible - margin {margin:g} N")
        if bind_v is not None:
            bars[bind_v + 1].set_edgecolor(BINDING)
            bars[bind_v + 1].set_linewidth(2.5)
        step = max(1, int(np.ceil(n_v / 24)))
        ax.set_xticks(x[::step], (["nominal $f_c^*$"] + [f"v{i}" for i in range(n_v)])[::step])
        ax.set_ylabel("force [N]")
        ax.set_title(f"Support force: {contact.describe()} "
                     r"(applied by the hand on the surface; $f_n = f_c \cdot n_c$)", fontsize=10)
    else:
        rows = f_c.shape[1]
        labels = ["$f_x$", "$f_y$", "$f_z$", "$m_x$", "$m_y$", "$m_z$"][:rows]
        x = np.arange(rows)
        width = 0.8 / (n_v + 1)
        ax.bar(x - 0.4 + 0.5 * width, f_c0 / bound, width, color="0.5", label="nominal $f_c^*$")
        for i in range(n_v):
            bars = ax.bar(x - 0.4 + (i + 1.5) * width, f_c[i] / bound, width, color=cols[i],
                          label=f"vertex {i}" if n_v <= MANY else None)
            if i == bind_v:
                for b, lab in zip(bars, ["fx", "fy", "fz", "mx", "my", "mz"]):
                    if f"f_c[{lab}]" in binding["constraint"]:
                        b.set_edgecolor(BINDING)
                        b.set_linewidth(2.5)
        ax.hlines([1, -1], -0.5, rows - 0.5, colors="k")
        lim = 1 - margin / bound[0]
        ax.hlines([lim, -lim], -0.5, rows - 0.5, colors="k", linestyles=":")
        ax.set_xticks(x, labels)
        ax.set_xlim(-0.5, rows - 0.5)
        ax.set_ylabel(r"$f_c$ / bound [-]")
        ax.set_title(f"Support wrench against its box: {contact.describe()} (±1; dotted: "
                     f"contact margin {margin:g} N)", fontsize=10)
    ax.grid(True, axis="y", lw=0.4, alpha=0.5)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.suptitle(r"Support contact force at the vertices of $W_e^d$", fontsize=12)
    fig.tight_layout(rect=(0, 0, 0.93 if n_v > MANY else 1.0, 1))
    if n_v > MANY and bound is not None:
        _vertex_key(fig, n_v)
    return fig


def _short(name: str) -> str:
    return name.replace("tau[", "").replace("]", "", 1) if name.startswith("tau[") else name


#: the heat map's cell text [pt] (>= 7 pt to read at the report's scale) and the cell size
#: [in] that holds it; cell text up to this many vertices (beyond it the cells are too narrow)
CELL_FONT, CELL_W, CELL_H, TEXT_UP_TO = 8, 0.62, 0.3, 16
BINDING_GID = "binding cell"


def figure_vertex_slack(slacks: np.ndarray, names: Sequence[str], units: Sequence[str], kinds: Sequence[str],
                        scales: np.ndarray, binding: dict) -> plt.Figure:
    """Heat maps of the slack of every (constraint, vertex), one per kind. Colour: slack over
    the constraint's half range ``scales`` (``tau_lim``, ``alpha``); text: the slack itself
    (up to :data:`TEXT_UP_TO` vertices). The figure grows with the vertices and constraints
    so that the cell text is :data:`CELL_FONT` pt. The binding (vertex, constraint) cell is
    framed (a :class:`~matplotlib.patches.Rectangle` with gid :data:`BINDING_GID`), its text
    bold; its value and name are in the legend, above the maps, so no label covers a cell."""
    kinds_present = [k for k in ("torque", "contact") if k in kinds]
    n_v = slacks.shape[0]
    text = n_v <= TEXT_UP_TO
    rows = [sum(1 for k in kinds if k == kind) for kind in kinds_present]
    heights = [max(1.0, CELL_H * n) for n in rows]
    left, right, top, bottom, gap = 2.4, 1.3, 1.2, 0.65, 1.0  # margins [in]
    width = left + right + max(4.0, (CELL_W if text else 0.28) * n_v)
    fig, axs = plt.subplots(len(kinds_present), 1, figsize=(min(width, 16.0), sum(heights) + top + bottom
                                                            + gap * (len(kinds_present) - 1)),
                            squeeze=False, gridspec_kw={"height_ratios": heights})
    bind_j = list(names).index(binding["constraint"]) if binding.get("constraint") in names else None
    bind_text = ""
    for ax, kind in zip(axs[:, 0], kinds_present):
        cols = [j for j, k in enumerate(kinds) if k == kind]
        S = slacks[:, cols].T
        rel = S / np.asarray(scales, dtype=float)[cols][:, None]
        im = ax.imshow(rel, aspect="auto", cmap="RdYlGn", norm=TwoSlopeNorm(vmin=-1.0, vcenter=0.0, vmax=1.0),
                       interpolation="nearest")
        ax.set_yticks(range(len(cols)), [_short(names[j]) + f" [{units[j]}]" for j in cols], fontsize=CELL_FONT)
        step = max(1, int(np.ceil(S.shape[1] / 32)))
        ax.set_xticks(range(0, S.shape[1], step), [f"v{i}" for i in range(0, S.shape[1], step)], fontsize=CELL_FONT)
        ax.set_xlabel(r"vertex of $W_e^d$", fontsize=9)
        cb = fig.colorbar(im, ax=ax, fraction=0.04, pad=0.015)
        cb.set_label("slack / half range [-]", fontsize=8)
        cb.ax.tick_params(labelsize=7)
        bind_cell = (binding["vertex"], cols.index(bind_j)) if bind_j in cols else None
        for r in range(S.shape[0]):
            for c in range(S.shape[1] if text else 0):
                ax.text(c, r, f"{S[r, c]:.1f}", ha="center", va="center", fontsize=CELL_FONT,
                        fontweight="bold" if (c, r) == bind_cell else "normal",
                        color="w" if abs(rel[r, c]) > 0.6 else "k")
        if bind_cell is not None:
            c, r = bind_cell
            ax.add_patch(Rectangle((c - 0.5, r - 0.5), 1, 1, fill=False, edgecolor=BINDING, linewidth=3,
                                   gid=BINDING_GID))
            bind_text = f": {_short(names[bind_j])} at v{c}, slack {S[r, c]:.3g} {units[bind_j]}"
        ax.set_title(f"{kind} constraints (margins included" + ("; cell text: slack in its unit)" if text else ")"),
                     fontsize=10)
    w, h = fig.get_size_inches()
    fig.suptitle("Slack of each constraint at each vertex (>= 0 holds, < 0 violated)", fontsize=11,
                 x=0.2 / w, y=1 - 0.12 / h, ha="left", va="top")
    fig.legend(handles=[Patch(facecolor="none", edgecolor=BINDING, linewidth=2.5,
                              label="binding (smallest slack)" + bind_text)],
               loc="upper left", bbox_to_anchor=(0.15 / w, 1 - 0.42 / h), fontsize=9, frameon=False)
    fig.subplots_adjust(left=left / w, right=1 - right / w, bottom=bottom / h, top=1 - top / h,
                        hspace=gap / (sum(heights) / len(kinds_present)))
    return fig


# ------------------------------------------------------------------ report section
def slack_scales(rec: dict, contact) -> np.ndarray:
    """Half range of each constraint of ``check.constraints``: ``tau_lim`` for the torques,
    the contact model's :meth:`~wrenchplan.contacts.base.ContactModel.slack_scales` for the rest."""
    half = 0.5 * (np.array(rec["tau_max"], float) - np.array(rec["tau_min"], float))
    return np.concatenate([np.repeat(half, 2), contact.slack_scales(np.array(rec["f_c"], float))])


def vertex_blocks(a, to_figure) -> list:
    """Blocks of the per-vertex section, from ``solution.json``'s ``check.vertices``."""
    from . import Heading, Paragraph, Table, fmt_vec

    rec = a.record
    rows = rec["check"]["vertices"]
    names = rec["check"]["constraints"]["names"]
    units = rec["check"]["constraints"]["units"]
    kinds = [kind_of(n) for n in names]
    tau = np.array([r["tau_a"] for r in rows], float)
    S = np.array([[r["slacks"][n] for n in names] for r in rows], float)
    table = []
    for r, s in zip(rows, S):
        j = int(np.argmin(s))
        fc = fmt_vec(r["f_c"], 2) if "f_c" in r else "n/a"
        table.append([str(r["vertex"]), fmt_vec(r["f_e"], 2), fc, f"{s[j]:.3f} {units[j]}", f"{names[j]}"])
    b = rec["binding"]
    six_e = len(rec["f_e_nominal"]) == 6
    six_c = rec["contact"].get("rows") == 6
    t_unit = units[0] if units else "N m"
    blocks = [Heading("Per vertex of W_e^d"), Paragraph(
        f"Joint torques and support force predicted at each vertex of W_e^d ({len(rows)} checked wrenches, those of "
        "the task's wrench set) by the linear maps of the optimized state, and the slack of every constraint (margins: "
        f"torque {rec['margins']['torque']:g} {t_unit}, contact {rec['margins']['contact']:g} N, wrench ball "
        f"{rec['margins']['wrench_ball']:g} {'N, N m' if six_e else 'N'}). Binding: {b['constraint']} at vertex "
        f"{b['vertex']}, slack {b['slack']:.3f} {b['unit']}."),
        Table("vertices", ["vertex", "f_e (N" + (", N m)" if six_e else ")"), "f_c (N" + (", N m)" if six_c else ")"),
                           "min slack", "binding constraint at this vertex"], table,
              "From solution.json (check.vertices); slack in the unit of its constraint.")]
    unit = units[0] if units else "N m"
    fig = figure_vertex_torques(tau, np.array(rec["tau_a"], float), np.array(rec["tau_min"], float),
                                np.array(rec["tau_max"], float), rec["margins"]["torque"], rec["actuated_joints"],
                                arm_groups(a.opt.model), b, unit)
    blocks.append(to_figure("vertex_torques", fig, "Normalized joint torques (tau - mid)/tau_lim of the support and task "
                            "arms at each vertex (bars), nominal tau_a* (black ticks), limits at ±1.", svg=True))
    if "f_c" in rows[0]:
        fc = np.array([r["f_c"] for r in rows], float)
        contact = a.opt.task.contact
        fig = figure_vertex_contact(fc, np.array(rec["f_c"], float), contact, rec["margins"]["contact"], b)
        what = ("|f_t| against the admissible tangential force" if contact.box_bounds() is None
                else "components against the box")
        blocks.append(to_figure("vertex_contact", fig, f"Support force at each vertex: {what}.", svg=True))
    fig = figure_vertex_slack(S, names, units, kinds, slack_scales(rec, a.opt.task.contact), b)
    blocks.append(to_figure("vertex_slack", fig, "Slack of each constraint at each vertex; colour relative to the "
                            "constraint's half range, text in its unit; the binding pair framed.", svg=True))
    return blocks
