"""Figures of a map: the margin (min slack) as a heat map with the feasible boundary
(the ``min_slack = 0`` contour) and the binding constraint as a categorical map; for a
1-D map, line plots. A map of more than two axes is drawn at index 0 of the others."""

from __future__ import annotations

from pathlib import Path
from typing import List

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import BoundaryNorm, ListedColormap, TwoSlopeNorm  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from ..io.atomic import atomic_file  # noqa: E402
from ..verdict import ERROR, FEASIBLE, INFEASIBLE, UNREACHABLE  # noqa: E402
from .dataset import CODES  # noqa: E402

MARKERS = {UNREACHABLE: ("x", "k"), ERROR: ("*", "m"), "not computed": (".", "0.5")}

#: the unit of a varied key by the last named part of its dotted path (map/grid.py: any numeric
#: key of the task file); wrench components are N (N m for a 6D wrench's moment rows 3-5)
KEY_UNITS = {
    **dict.fromkeys(("position", "point", "contact_point", "end", "center", "half_extents", "radius",
                     "thickness", "u_bounds", "v_bounds", "clearance", "pose_tol"), "m"),
    **dict.fromkeys(("rpy", "max_deflection"), "rad"),
    **dict.fromkeys(("mu", "scale", "normal", "u_axis", "axis", "quaternion", "matrix", "weights", "seed",
                     "pyramid_facets", "facets", "rows", "restoration_rounds", "ik_seeds", "ik_max_steps",
                     "xtol_rel", "tau", "f_c", "geo", "posture", "config", "stiffness"), "-"),
    **dict.fromkeys(("alpha", "contact", "wrench_ball", "tangential_tol", "max_push", "tangential"), "N"),
    **dict.fromkeys(("alpha_moment", "torque", "torque_limits"), "N m"),
    "min_stiffness_eig": "N m/rad",
}
WRENCH_KEYS = ("nominal", "deltas", "vertices", "half_widths", "samples")


def key_unit(key: str) -> str:
    """The unit of a varied task-file key: ``task.position.y`` m, ``contact.mu`` -,
    ``margins.torque`` N m, ``margins.contact`` N, ``wrench_set.scale`` -,
    ``wrench_set.deltas.1.0`` N (index 3-5 of a 6D wrench: N m); ``?`` for a key it does not know."""
    parts = key.split(".")
    names = [p for p in parts if not p.lstrip("-").isdigit() and p not in ("x", "y", "z")]
    if not names:
        return "?"
    if parts[0] == "wrench_set" and names[-1] in WRENCH_KEYS:
        last = parts[-1]
        index = {"x": 0, "y": 1, "z": 2}.get(last, int(last) if last.lstrip("-").isdigit() else 0)
        return "N m" if index >= 3 else "N"
    if parts[0] == "solver" and names[-1] == "weights":
        return "-"
    return KEY_UNITS.get(names[-1], "?")


def axis_label(key: str) -> str:
    """``key [unit]``, the label of a map axis along a varied key."""
    return f"{key} [{key_unit(key)}]"


def _slice(ds):
    """The first two dimensions of the map (others at index 0) and a note on the cut."""
    dims = list(ds["status"].dims)
    cut = {d: 0 for d in dims[2:]}
    note = ", ".join(f"{d} = {float(ds[d].values[0]):g} {key_unit(d)}" for d in cut)
    return ds.isel(cut) if cut else ds, dims[:2], note


def _categories(binding: np.ndarray) -> list:
    return sorted({str(b) for b in binding.ravel() if str(b)})


def _slack_label(ds) -> str:
    return f"min slack [{ds['min_slack'].attrs.get('units', '')}]"


def _title(ds, note: str) -> str:
    t = ds.attrs.get("title", "feasibility map")
    if int(ds.attrs.get("partial", 0)):
        t += f" (partial: {ds.attrs.get('points_done')} of {ds.attrs.get('points_total')} points)"
    return t + (f"\n{note}" if note else "")


def figure_map_2d(ds) -> plt.Figure:
    """(a) min slack, diverging at 0, with the ``min_slack = 0`` contour (the feasible
    boundary); (b) the binding constraint per point. Unreachable / error points marked."""
    sub, (dx, dy), note = _slice(ds)
    x, y = sub[dx].values, sub[dy].values
    slack = np.asarray(sub["min_slack"].values, dtype=float).T
    status = np.asarray(sub["status"].values).T
    fig, axs = plt.subplots(1, 2, figsize=(13, 5.2))
    finite = slack[np.isfinite(slack)]
    lim = float(np.max(np.abs(finite))) if finite.size else 1.0
    lim = lim if lim > 0 else 1.0
    norm = TwoSlopeNorm(vcenter=0.0, vmin=-lim, vmax=lim)
    ax = axs[0]
    ax.set_facecolor("0.85")
    mesh = ax.pcolormesh(x, y, np.ma.masked_invalid(slack), cmap="RdBu", norm=norm, shading="nearest")
    fig.colorbar(mesh, ax=ax, label=_slack_label(ds))
    if finite.size and len(x) > 1 and len(y) > 1 and finite.min() < 0 < finite.max():
        cs = ax.contour(x, y, np.ma.masked_invalid(slack), levels=[0.0], colors="k", linewidths=2)
        ax.clabel(cs, fmt={0.0: "feasible boundary"}, fontsize=8)
    ax.set_title("(a) margin: min slack (blue feasible, red infeasible)")
    ax2 = axs[1]
    cats = _categories(np.asarray(sub["binding_constraint"].values))
    codes = np.full(slack.shape, np.nan)
    bind = np.asarray(sub["binding_constraint"].values).T
    for k, name in enumerate(cats):
        codes[bind == name] = k
    ax2.set_facecolor("0.85")
    if cats:
        colors = plt.get_cmap("tab10" if len(cats) <= 10 else "tab20").colors[: len(cats)]
        cmap = ListedColormap(colors)
        ax2.pcolormesh(x, y, np.ma.masked_invalid(codes), cmap=cmap,
                       norm=BoundaryNorm(np.arange(len(cats) + 1) - 0.5, len(cats)), shading="nearest")
        ax2.legend(handles=[Patch(color=c, label=n) for c, n in zip(colors, cats)], fontsize=7,
                   loc="upper left", bbox_to_anchor=(1.01, 1.0), title="binding constraint")
    ax2.set_title("(b) binding constraint")
    shown = []
    for a in axs:
        for name, (marker, color) in MARKERS.items():
            code = CODES.get(name, -1)
            jj, ii = np.nonzero(status == code)
            if ii.size:
                a.scatter(x[ii], y[jj], marker=marker, c=color, s=40, label=name, zorder=3)
                if a is ax and marker not in shown:
                    shown.append(f"{marker} {name}")
        a.set_xlabel(axis_label(dx))
        a.set_ylabel(axis_label(dy))
    if shown:
        ax.set_title(ax.get_title() + "\n(" + ", ".join(shown) + ")", fontsize=10)
    fig.suptitle(_title(ds, note), fontsize=10)
    fig.tight_layout()
    return fig


def figure_map_1d(ds) -> plt.Figure:
    """Min slack along the one varied key (feasible where >= 0), and the binding constraint."""
    (d,) = ds["status"].dims
    x = ds[d].values
    slack = np.asarray(ds["min_slack"].values, dtype=float)
    status = np.asarray(ds["status"].values)
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    ax.plot(x, slack, "-", color="0.4")
    for name, color in ((FEASIBLE, "tab:blue"), (INFEASIBLE, "tab:red")):
        m = status == CODES[name]
        ax.scatter(x[m], slack[m], c=color, label=name, zorder=3)
    for name, (marker, color) in MARKERS.items():
        m = status == CODES.get(name, -1)
        if m.any():
            ax.scatter(x[m], np.zeros(m.sum()), marker=marker, c=color, label=name, zorder=3)
    ax.axhline(0.0, color="k", lw=1)
    ax.set_ylabel(_slack_label(ds))
    ax.legend(fontsize=8)
    cats = _categories(np.asarray(ds["binding_constraint"].values))
    bind = np.asarray(ds["binding_constraint"].values)
    for k, name in enumerate(cats):
        m = bind == name
        ax2.scatter(x[m], np.full(m.sum(), k), s=30)
    ax2.set_yticks(range(len(cats)))
    ax2.set_yticklabels(cats, fontsize=7)
    ax2.set_ylabel("binding constraint")
    ax2.set_xlabel(axis_label(d))
    fig.suptitle(_title(ds, ""), fontsize=10)
    fig.tight_layout()
    return fig


def write_figures(ds, folder: Path) -> List[Path]:
    """``folder/map.png`` (the map figure); returns the paths written."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    fig = figure_map_1d(ds) if ds["status"].ndim == 1 else figure_map_2d(ds)
    path = folder / "map.png"
    try:
        with atomic_file(path, suffix=".png") as tmp:
            fig.savefig(tmp, dpi=110)
    finally:
        plt.close(fig)
    return [path]
