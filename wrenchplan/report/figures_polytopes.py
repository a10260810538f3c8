"""Wrench polytope figures: 3D views, 2D sections through a point, side-by-side comparisons.

Pure functions: polytopes in, :class:`matplotlib.figure.Figure` out. Each set has one colour
(``wrenchplan.io.meshes.COLOURS``) in every figure; legend patches are drawn opaque so the
colour of a set can be recognised in a screenshot.
"""

from __future__ import annotations

from typing import Dict, List, Optional, Sequence, Tuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Patch, Polygon  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection  # noqa: E402
from scipy.spatial import ConvexHull, QhullError  # noqa: E402

from ..errors import NumericalError  # noqa: E402
from ..io.meshes import COLOURS  # noqa: E402
from ..polytope import Polytope, box_halfspaces, polytope_from_halfspaces  # noqa: E402
from ..wrench_space import section  # noqa: E402
from .robot_render import set_equal_3d  # noqa: E402

NO_CONTACT = "W_e_nc"
LABELS = {
    "W_e_d": r"$W_e^d$ desired",
    "W_e_tau": r"$W_e^\tau$ torque limits",
    "W_e_c": r"$W_e^c$ support contact",
    "W_e": r"$W_e$ feasible",
    NO_CONTACT: r"$W_e$ without support contact",
}
ORDER = ("W_e_tau", "W_e_c", NO_CONTACT, "W_e", "W_e_d")
VIEWS = (("view from -y", 22, -58), ("view from +x", 18, 30), ("view from above", 62, -125))
# outlined sets (supersets of W_e) are drawn as edges with a faint fill, W_e and W_e^d filled
STYLE = {"W_e_tau": (0.06, "--"), "W_e_c": (0.06, "-."), NO_CONTACT: (0.10, ":"), "W_e": (0.22, "-"), "W_e_d": (0.55, "-")}
AXES = ("x", "y", "z")


def colour(key: str, alpha: Optional[float] = None) -> tuple:
    """RGBA in 0-1 of a set (``COLOURS``; grey-violet for the no-contact set)."""
    rgba = COLOURS.get(key.split(":")[0], (118, 42, 131, 120))
    a = rgba[3] / 255 if alpha is None else alpha
    return (rgba[0] / 255, rgba[1] / 255, rgba[2] / 255, a)


def legend_handles(keys: Sequence[str]) -> List[Patch]:
    return [Patch(facecolor=colour(k, 1.0), edgecolor="k", label=LABELS[k]) for k in ORDER if k in keys]


def axis_label(index: int, dim: int) -> str:
    """``f_x [N]`` ... for forces, ``m_x [N m]`` for moments of 6D wrenches."""
    if index < 3:
        return f"$f_{AXES[index]}$ [N]"
    return f"$m_{AXES[index - 3]}$ [N m]"


def hull_edges(poly: Polytope) -> np.ndarray:
    """``(E, 2, 3)`` edges of a 3D polytope (triangulation diagonals inside facets dropped)."""
    h = poly.hull
    if h is None:
        return np.zeros((0, 2, 3))
    edges = []
    for i, simplex in enumerate(h.simplices):
        for k, j in enumerate(h.neighbors[i]):
            if j > i and abs(h.equations[i, :3] @ h.equations[j, :3]) < 1 - 1e-7:
                edge = np.delete(simplex, k)
                edges.append(h.points[edge])
    return np.array(edges) if edges else np.zeros((0, 2, 3))


def polygon_2d(poly: Optional[Polytope]) -> Optional[np.ndarray]:
    """Vertices of a 2D polytope in counter-clockwise order, or ``None`` when empty/flat."""
    if poly is None or poly.is_empty or len(poly.vertices) < 3:
        return None
    try:
        hull = ConvexHull(poly.vertices)
    except QhullError:
        return None
    return poly.vertices[hull.vertices]


def section_planes(dim: int) -> List[Tuple[str, Tuple[int, int]]]:
    """Coordinate planes of the sections: xy, xz, yz (force and moment planes in 6D)."""
    planes = [("force", (0, 1)), ("force", (0, 2)), ("force", (1, 2))]
    if dim == 6:
        planes += [("moment", (3, 4)), ("moment", (3, 5)), ("moment", (4, 5))]
    return planes


def sections_at(sets: Dict[str, Polytope], point: np.ndarray, pair: Tuple[int, int]) -> Dict[str, Optional[np.ndarray]]:
    """The 2D slice of every set by the plane through ``point`` spanned by the axes ``pair``."""
    fixed = np.array([k for k in range(len(point)) if k not in pair])
    out = {}
    for key, poly in sets.items():
        try:
            out[key] = None if poly is None or poly.is_empty else polygon_2d(section(poly, fixed, point[fixed], key))
        except NumericalError:
            out[key] = None
    return out


def draw_sets_3d(ax, sets: Dict[str, Polytope], f0: np.ndarray, labels=("x", "y", "z")) -> np.ndarray:
    """Translucent faces and edges of 3D sets on a 3D axis; returns the points drawn."""
    pts = [np.atleast_2d(f0)]
    for key in ORDER:
        poly = sets.get(key)
        if poly is None or poly.is_empty or poly.dim != 3 or len(poly.faces) == 0:
            continue
        tris = poly.vertices[poly.faces]
        fill, dash = STYLE[key]
        ax.add_collection3d(Poly3DCollection(tris, facecolors=[colour(key, fill)], edgecolors="none"))
        ax.add_collection3d(Line3DCollection(hull_edges(poly), colors=[colour(key, 1.0)], linestyles=dash,
                                             linewidths=1.6 if key in ("W_e_d", "W_e") else 1.0))
        pts.append(poly.vertices)
    ax.scatter(*np.atleast_2d(f0).T, color="k", s=18, marker="x", depthshade=False)
    P = np.concatenate(pts)
    set_equal_3d(ax, P, pad=0.025 * np.ptp(P, axis=0).max())
    ax.set_xlabel(labels[0], labelpad=-2)
    ax.set_ylabel(labels[1], labelpad=-2)
    ax.set_zlabel(labels[2], labelpad=-2)
    ax.tick_params(labelsize=7, pad=0)
    return P


def draw_sections_2d(ax, polys: Dict[str, Optional[np.ndarray]], point2: np.ndarray, window: np.ndarray,
                     xlabel: str, ylabel: str, title: str) -> None:
    """Filled slices with solid outlines; ``window`` ``(2, 2)`` rows min/max of the view."""
    for key in ORDER:  # fills, then outlines with W_e first so a dashed limit shows on it
        if polys.get(key) is not None:
            ax.add_patch(Polygon(polys[key], closed=True, facecolor=colour(key, STYLE[key][0]), edgecolor="none"))
    for key in ("W_e", "W_e_tau", "W_e_c", NO_CONTACT, "W_e_d"):
        if polys.get(key) is not None:
            ax.add_patch(Polygon(polys[key], closed=True, fill=False, edgecolor=colour(key, 1.0), linestyle=STYLE[key][1],
                                 linewidth=2.4 if key == "W_e" else (2.0 if key == "W_e_d" else 1.5)))
    ax.plot(*point2, "kx", ms=7, mew=1.5)
    ax.set_xlim(window[0, 0], window[1, 0])
    ax.set_ylim(window[0, 1], window[1, 1])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.grid(True, lw=0.4, alpha=0.5)


def zoom_window(desired: Polytope, pair: Tuple[int, int], factor: float = 1.8, floor: float = 5.0) -> np.ndarray:
    """A view around the projection of ``W_e^d`` on the plane ``pair``, ``factor`` times its size."""
    V = desired.vertices[:, list(pair)]
    lo, hi = V.min(axis=0), V.max(axis=0)
    mid = 0.5 * (lo + hi)
    half = np.maximum(0.5 * factor * (hi - lo).max(), floor)
    return np.vstack([mid - half, mid + half])


def section_window(slices: Dict[str, Optional[np.ndarray]], desired: Polytope, pair: Tuple[int, int]) -> np.ndarray:
    """A view holding the ``W_e^d`` projection and the whole ``W_e`` slice (padded 10 %), so
    the reader sees how far the feasible set reaches beyond the desired one."""
    pts = [desired.vertices[:, list(pair)]]
    if slices.get("W_e") is not None and len(slices["W_e"]):
        pts.append(slices["W_e"])
    P = np.vstack(pts)
    lo, hi = P.min(axis=0), P.max(axis=0)
    pad = np.maximum(0.1 * (hi - lo), 2.0)
    return np.vstack([lo - pad, hi + pad])


def finish(fig: plt.Figure, keys, title: str, layout: bool = True) -> plt.Figure:
    """Title on top, the legend of ``keys`` in a strip of fixed height at the bottom."""
    h = fig.get_figheight()
    fig.legend(handles=legend_handles(keys), loc="lower center", ncol=5, fontsize=9, frameon=False)
    fig.suptitle(title, fontsize=12)
    if layout:  # fixed margins in inches: tight_layout would draw the figure twice
        w = fig.get_figwidth()
        fig.subplots_adjust(left=0.75 / w, right=1 - 0.25 / w, bottom=1.1 / h, top=1 - 1.0 / h, wspace=0.3, hspace=0.5)
    return fig


def clipped_to(sets: Dict[str, Polytope], lower: np.ndarray, upper: np.ndarray) -> Dict[str, Polytope]:
    """Every set intersected with the box ``[lower, upper]`` (for a close-up view)."""
    A, b = box_halfspaces(lower, upper)
    out = {}
    for key, poly in sets.items():
        try:
            out[key] = poly if key == "W_e_d" else polytope_from_halfspaces(np.vstack([poly.A, A]), np.r_[poly.b, b], key)
        except NumericalError:
            continue
    return out


def figure_polytopes_3d(sets: Dict[str, Polytope], f0: np.ndarray, title: str,
                        groups: Sequence[Tuple[str, Dict[str, Polytope], np.ndarray, Tuple[int, int, int]]] = ()) -> plt.Figure:
    """Three fixed views of 3D sets, whole and as a close-up around ``W_e^d`` (the other sets
    cut by a box 2.5 times its size). ``groups`` (6D): ``(name, 3D sets, point, axes)``."""
    rows = []
    for name, sub, point, axes in (list(groups) or [("", sets, f0, (0, 1, 2))]):
        V = sub["W_e_d"].vertices
        mid, half = 0.5 * (V.min(0) + V.max(0)), np.maximum(1.25 * (V.max(0) - V.min(0)).max(), 1e-3)
        close_up = clipped_to(sub, mid - half, mid + half)
        rows += [(f"{name} whole".strip(), sub, point, axes), (f"{name} close-up".strip(), close_up, point, axes)]
    fig = plt.figure(figsize=(13, 4.2 * len(rows)))
    for r, (name, sub, point, axes) in enumerate(rows):
        labels = [axis_label(k, 6 if groups else 3) for k in axes]
        for c, (view, elev, azim) in enumerate(VIEWS):
            ax = fig.add_subplot(len(rows), 3, 3 * r + c + 1, projection="3d")
            draw_sets_3d(ax, sub, point, labels)
            ax.view_init(elev, azim)
            ax.set_title(f"{name}, {view}", fontsize=10)
    h = fig.get_figheight()
    fig.subplots_adjust(left=0.02, right=0.98, top=1 - 0.55 / h, bottom=0.5 / h, wspace=0.12, hspace=0.15)
    return finish(fig, rows[0][1].keys(), title, layout=False)


def figure_sections(sets: Dict[str, Polytope], points: Sequence[Tuple[str, np.ndarray]], title: str) -> plt.Figure:
    """2D slices through each of ``points`` (``(label, point)``), one row per point and group."""
    desired = sets["W_e_d"]
    dim = desired.dim
    planes = section_planes(dim)
    per_row = 3
    rows = [(lab, p, planes[i:i + per_row]) for lab, p in points for i in range(0, len(planes), per_row)]
    fig, axs = plt.subplots(len(rows), per_row, figsize=(13, 4.3 * len(rows)), squeeze=False)
    for r, (lab, point, row_planes) in enumerate(rows):
        for c, (group, pair) in enumerate(row_planes):
            slices = sections_at(sets, point, pair)
            note = "" if slices.get("W_e_d") is not None else r" ($W_e^d$ slice is flat)"
            plane = "".join(AXES[k % 3] for k in pair)
            draw_sections_2d(axs[r, c], slices, point[list(pair)], section_window(slices, desired, pair),
                             axis_label(pair[0], dim), axis_label(pair[1], dim),
                             f"{group} section {plane} through\n{lab}{note}")
    return finish(fig, sets.keys(), title)


def figure_side_by_side(columns: Sequence[tuple], f0: np.ndarray, title: str) -> plt.Figure:
    """One row per state ``(name, sets, 3D sets, point, point label)`` (e.g. optimised and
    unoptimised): a 3D view of the 3D sets (force sections in 6D) and the force sections
    xy, xz, yz through ``point`` (``f_e*`` or the state's binding vertex)."""
    n = len(columns)
    fig = plt.figure(figsize=(16, 4.6 * n))
    desired = columns[0][1]["W_e_d"]
    dim = desired.dim
    for r, (name, sets, sets3, point, where) in enumerate(columns):
        ax = fig.add_subplot(n, 4, 4 * r + 1, projection="3d")
        draw_sets_3d(ax, sets3, f0[:3], [axis_label(k, dim) for k in range(3)])
        ax.view_init(*VIEWS[0][1:])
        ax.set_title(f"{name}: 3D" + (" (force section)" if dim == 6 else ""), fontsize=10)
        for c, pair in enumerate(((0, 1), (0, 2), (1, 2))):
            ax = fig.add_subplot(n, 4, 4 * r + c + 2)
            plane = "".join(AXES[k % 3] for k in pair)
            draw_sections_2d(ax, sections_at(sets, point, pair), point[list(pair)], zoom_window(desired, pair, 3.0),
                             axis_label(pair[0], dim), axis_label(pair[1], dim), f"{name}: {plane} through {where}")
    return finish(fig, set().union(*(c[1].keys() for c in columns)), title)


def binding_point(pc) -> Tuple[np.ndarray, str]:
    """The binding vertex of a check and its label (``f_e*`` when it is the nominal)."""
    b = pc.analysis.check.binding
    v = pc.analysis.check.vertices[b["vertex"]]
    f0 = pc.task.wrench_set.nominal
    return (f0, "$f_e^*$") if np.linalg.norm(v - f0) < 1e-9 else (v, f"binding vertex {b['vertex']}")


def extent_ratios(with_contact: Polytope, without: Polytope) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per axis: extent (max - min) of ``W_e`` with and without the support, and their ratio."""
    e1 = np.diff(with_contact.extent(), axis=0)[0]
    e0 = np.diff(without.extent(), axis=0)[0]
    with np.errstate(divide="ignore", invalid="ignore"):
        return e1, e0, np.where(e0 > 0, e1 / e0, np.nan)


# ------------------------------------------------------------------ report section
def sets_of(pc, keys=("W_e_d", "W_e_tau", "W_e_c", "W_e")) -> Dict[str, Polytope]:
    """The sets of a :class:`~wrenchplan.check.PolytopeCheck` by key (``None`` ones dropped)."""
    p = pc.polytopes
    sets = dict(zip(("W_e_d", "W_e_tau", "W_e_c", "W_e"), (p.desired, p.torque, p.contact, p.feasible)))
    return {k: sets[k] for k in keys if sets[k] is not None}


def sets3_of(pc, group: str = "force") -> Dict[str, Polytope]:
    """3D sets: the sets themselves, or their force (moment) sections for 6D wrenches."""
    if pc.task.task_rows == 3:
        return sets_of(pc)
    return {k.split(":")[0]: v for k, v in pc.mesh_polytopes().items() if k.endswith(":" + group)}


def section_points(pc) -> List[Tuple[str, np.ndarray]]:
    """``f_e*``, the binding vertex and the centre of ``W_e^d``, each once."""
    f0 = pc.task.wrench_set.nominal
    b = pc.analysis.check.binding
    pts = [("$f_e^*$", f0)]
    vb = pc.analysis.check.vertices[b["vertex"]]
    if np.linalg.norm(vb - f0) > 1e-6:
        pts.append((f"binding vertex {b['vertex']} ({b['constraint'].replace('_', ' ')})", vb))  # noqa: E501
    centre = pc.polytopes.desired.vertices.mean(axis=0)
    if all(np.linalg.norm(centre - p) > 1e-6 for _, p in pts):
        pts.append((r"centre of $W_e^d$", centre))
    return pts


def polytope_blocks(a, to_figure) -> list:
    """Blocks of the report's polytope section for the analyses ``a`` (see ``report.build``)."""
    from . import Heading, Paragraph, Table, fmt_num, fmt_vec

    opt, unopt, rec = a.opt, a.unopt, a.record
    f0 = opt.task.wrench_set.nominal
    six = opt.task.task_rows == 6
    clip = rec["check"]["polytopes"]["clip_box"]
    blocks = [Heading("Wrench polytopes"), Paragraph(
        "Sets of task wrenches f_e (applied by the tool on the task object, world frame, N): W_e^d desired (blue), "
        "W_e^tau reachable within the joint torque limits (orange, dashed), W_e^c keeping the support force in W_c "
        "(green, dash-dot), W_e = W_e^tau ∩ W_e^c feasible (red). Unbounded sets are clipped to the box "
        f"{fmt_vec(clip['min'], 0)} .. {fmt_vec(clip['max'], 0)} N around f_e*; the cross marks the section point."
        + (" 6D wrenches: force sets at the nominal moment and moment sets at the nominal force." if six else ""))]
    groups = [("force", sets3_of(opt, "force"), f0[:3], (0, 1, 2)), ("moment", sets3_of(opt, "moment"), f0[3:], (3, 4, 5))]
    fig = figure_polytopes_3d(sets3_of(opt), f0[:3], "Wrench polytopes at the optimized state, three fixed views",
                              groups if six else ())
    blocks.append(to_figure("polytopes_3d", fig, "W_e^d against W_e^tau, W_e^c and W_e at the optimized state, "
                            "three fixed views (axes in N" + (", N m for moments)." if six else ").")))
    pts = section_points(opt)
    fig = figure_sections(sets_of(opt), pts, "Sections of the polytopes at the optimized state")
    blocks.append(to_figure("polytopes_sections", fig, "2D sections through " + ", ".join(
        lab.replace("$", "").replace("W", "W") for lab, _ in pts)
        + ". W_e^d must lie inside the red W_e in every section; the dashed lines show which limit bounds W_e.", svg=True))
    rows = []
    for label, r in (("optimized", rec), ("unoptimized", rec["unoptimized"])):
        p = r["check"]["polytopes"]
        for key, s in p["sets"].items():
            rows.append([label, key, f"{s['volume']:.6g}", str(s["n_vertices"]), "yes" if s["clipped"] else "no"])
        rows.append([label, "fraction of W_e^d inside W_e", fmt_num(p["coverage_of_W_e_d"]), "", ""])
    unit = rec["check"]["polytopes"]["volume_unit"]
    blocks.append(Table("volumes", ["state", "set", f"volume [{unit}]", "vertices", "clipped"], rows,
                        "Volumes from solution.json (friction cone as the inscribed pyramid)."))
    blocks += [Heading("Optimized vs. unoptimized (thesis Figs. 3.19, 3.24)", 3)]
    fig = figure_side_by_side([("optimized", sets_of(opt), sets3_of(opt), *binding_point(opt)),
                               ("unoptimized", sets_of(unopt), sets3_of(unopt), *binding_point(unopt))],
                              f0, "Optimized (top) vs. unoptimized (bottom) state; sections through each one's binding vertex")
    u = rec["unoptimized"]
    blocks.append(to_figure("polytopes_optimized_vs_unoptimized", fig,
                            f"Top: optimized ({rec['verdict']}, margin {rec['min_slack']:.3f} {rec['binding']['unit']}); "
                            f"bottom: unoptimized state ({'feasible' if u['feasible'] else 'infeasible'}, margin "
                            f"{u['min_slack']:.3f} {u['binding']['unit']}, binding {u['binding']['constraint']}).", svg=False))
    blocks.append(Heading("With vs. without the support contact (thesis Fig. 3.8)", 3))
    if a.no_contact is None:
        blocks.append(Paragraph(f"Without the support contact the state cannot be analysed: {a.no_contact_error}."))
        return blocks
    nc = sets_of(a.no_contact, ("W_e",))
    both = {"W_e_d": opt.polytopes.desired, "W_e": opt.polytopes.feasible, NO_CONTACT: nc["W_e"]}
    both3 = {k: v for k, v in sets3_of(opt).items() if k in ("W_e_d", "W_e")}
    if six:
        both3[NO_CONTACT] = section(nc["W_e"], np.arange(3, 6), f0[3:], NO_CONTACT)
    else:
        both3[NO_CONTACT] = nc["W_e"]
    fig = figure_side_by_side([("with vs. without contact", both, both3, f0, "$f_e^*$")], f0,
                              "Feasible set with the support contact (red) and without it (violet), same q*, K_a*")
    blocks.append(to_figure("polytopes_contact_vs_no_contact", fig,
                            "W_e with the support contact held and W_e of the same state without it (support hand free, "
                            "K_geo without f_c*).", svg=False))
    e1, e0, ratio = extent_ratios(opt.polytopes.feasible, nc["W_e"])
    clipped = [opt.polytopes.touches_clip(opt.polytopes.feasible), a.no_contact.polytopes.touches_clip(nc["W_e"])]
    rows = [[axis_label(k, len(f0)).replace("$", ""), f"{e1[k]:.2f}", f"{e0[k]:.2f}", f"{ratio[k]:.3f}"] for k in range(len(f0))]
    note = " One set touches the clip box: a ratio near 1 may hide a larger true extent." if any(clipped) else ""
    blocks.append(Table("extent_ratios", ["axis", "extent with contact", "extent without", "ratio with/without"], rows,
                        "Extent (max - min) of W_e along each axis, in N (N m for moments)." + note))
    return blocks

