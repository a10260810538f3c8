"""The report's wrench-polytope section: 3D views, sections, volumes, optimised against
unoptimised state, with against without the support contact (thesis Figs. 3.8, 3.19, 3.24)."""

from __future__ import annotations

from typing import Dict, List, Tuple

import numpy as np

from ..statics.polytope import Polytope
from ..statics.wrench_space import section
from . import Heading, Paragraph, Table, fmt_num, fmt_vec
from .figures_polytopes import figure_polytopes_3d, figure_sections, figure_side_by_side
from .polytope_draw import NO_CONTACT, axis_label


def sets_of(pc, keys=("W_e_d", "W_e_tau", "W_e_c", "W_e")) -> Dict[str, Polytope]:
    """The sets of a :class:`~wrenchplan.solve.check.PolytopeCheck` by key (``None`` ones dropped)."""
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
        pts.append((f"binding vertex {b['vertex']} ({b['constraint'].replace('_', ' ')})", vb))
    centre = pc.polytopes.desired.vertices.mean(axis=0)
    if all(np.linalg.norm(centre - p) > 1e-6 for _, p in pts):
        pts.append((r"centre of $W_e^d$", centre))
    return pts


def binding_candidates(pc) -> List[Tuple[str, np.ndarray]]:
    """Section points for the comparison rows: the binding vertex first, then ``f_e*`` and
    the centre of ``W_e^d`` (used where a plane through the vertex does not cut ``W_e^d``)."""
    b = pc.analysis.check.binding
    v = pc.analysis.check.vertices[b["vertex"]]
    f0 = pc.task.wrench_set.nominal
    first = [("$f_e^*$", f0)] if np.linalg.norm(v - f0) < 1e-9 else [(f"binding vertex {b['vertex']}", v), ("$f_e^*$", f0)]
    return first + [(r"centre of $W_e^d$", pc.polytopes.desired.vertices.mean(axis=0))]


def extent_ratios(with_contact: Polytope, without: Polytope) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per axis: extent (max - min) of ``W_e`` with and without the support, and their ratio."""
    e1 = np.diff(with_contact.extent(), axis=0)[0]
    e0 = np.diff(without.extent(), axis=0)[0]
    with np.errstate(divide="ignore", invalid="ignore"):
        return e1, e0, np.where(e0 > 0, e1 / e0, np.nan)


def _axis_unit(k: int) -> str:
    return "N" if k < 3 else "N m"


def polytope_blocks(a, to_figure) -> list:
    """Blocks of the report's polytope section for the analyses ``a`` (see ``report.build``)."""
    opt, unopt, rec = a.opt, a.unopt, a.record
    f0 = opt.task.wrench_set.nominal
    six = opt.task.task_rows == 6
    clip = rec["check"]["polytopes"]["clip_box"]
    units = "N for forces, N m for moments" if six else "N"
    blocks = [Heading("Wrench polytopes"), Paragraph(
        f"Sets of task wrenches f_e (applied by the tool on the task object, world frame, {units}): W_e^d desired "
        "(blue, drawn on top), W_e^tau reachable within the joint torque limits (orange, dashed), W_e^c keeping the "
        "support force in W_c (green, dash-dot), W_e = W_e^tau ∩ W_e^c feasible (red). Unbounded sets are clipped to "
        f"the box {fmt_vec(clip['min'], 0)} .. {fmt_vec(clip['max'], 0)} ({units}) around f_e*; edges on that box are drawn "
        "grey and dashed: they are the clipping box, not a limit; the cross marks the section point." + (" 6D wrenches: force sets at the nominal moment and moment sets at the nominal force."
                            if six else ""))]
    groups = [("force", sets3_of(opt, "force"), f0[:3], (0, 1, 2)), ("moment", sets3_of(opt, "moment"), f0[3:], (3, 4, 5))]
    fig = figure_polytopes_3d(sets3_of(opt), f0[:3], "Wrench polytopes at the optimized state, three fixed views",
                              groups if six else ())
    blocks.append(to_figure("polytopes_3d", fig, "W_e^d against W_e^tau, W_e^c and W_e at the optimized state, "
                            "three fixed views (axes in N" + (", N m for moments)." if six else ").")))
    pts = section_points(opt)
    fig = figure_sections(sets_of(opt), pts, "Sections of the polytopes at the optimized state")
    blocks.append(to_figure("polytopes_sections", fig, "2D sections through " + ", ".join(
        lab.replace("$", "") for lab, _ in pts) + ". W_e^d must lie inside the red W_e in every section; the dashed "
        "lines show which limit bounds W_e; a plane that does not cut W_e^d (no area) is marked as such.", svg=True))
    rows = []
    for label, r in (("optimized", rec), ("unoptimized", rec["unoptimized"])):
        p = r["check"]["polytopes"]
        for key, s in p["sets"].items():
            rows.append([label, key, f"{s['volume']:.6g}", str(s["n_vertices"]), "yes" if s["clipped"] else "no"])
        rows.append([label, "fraction of W_e^d inside W_e", fmt_num(p["coverage_of_W_e_d"]), "", ""])
    unit = rec["check"]["polytopes"]["volume_unit"]
    blocks.append(Table("volumes", ["state", "set", f"volume [{unit}]", "hull vertices", "clipped"], rows,
                        "Volumes from solution.json (friction cone as the inscribed pyramid); hull vertices: "
                        "vertices of the convex hull (a checked wrench inside W_e^d, e.g. f_e*, is not one)."))
    blocks += [Heading("Optimized vs. unoptimized (thesis Figs. 3.19, 3.24)", 3)]
    fig = figure_side_by_side([("optimized", sets_of(opt), sets3_of(opt), binding_candidates(opt)),
                               ("unoptimized", sets_of(unopt), sets3_of(unopt), binding_candidates(unopt))],
                              f0, "Optimized (top) vs. unoptimized (bottom) state; sections through each one's binding vertex")
    vo, vu = a.verdicts["optimized"], a.verdicts["unoptimized"]
    blocks.append(to_figure("polytopes_optimized_vs_unoptimized", fig,
                            f"Top: optimized ({vo.status}, margin {vo.min_slack:.3f} {vo.binding.unit}); "
                            f"bottom: unoptimized state ({vu.status}, margin {vu.min_slack:.3f} {vu.binding.unit}, "
                            f"binding {vu.binding.constraint}). Sections through each state's binding vertex "
                            "(through f_e* or the centre of W_e^d where that plane does not cut W_e^d).", svg=False))
    blocks.append(Heading("With vs. without the support contact (thesis Fig. 3.8)", 3))
    if a.no_contact is None:
        blocks.append(Paragraph(f"Without the support contact the state cannot be analysed: {a.no_contact_error}."))
        return blocks
    nc = sets_of(a.no_contact, ("W_e",))
    both = {"W_e_d": opt.polytopes.desired, "W_e": opt.polytopes.feasible, NO_CONTACT: nc["W_e"]}
    both3 = {k: v for k, v in sets3_of(opt).items() if k in ("W_e_d", "W_e")}
    both3[NO_CONTACT] = section(nc["W_e"], np.arange(3, 6), f0[3:], NO_CONTACT) if six else nc["W_e"]
    centre = opt.polytopes.desired.vertices.mean(axis=0)
    fig = figure_side_by_side([("with vs. without contact", both, both3, [("$f_e^*$", f0), (r"centre of $W_e^d$", centre)])],
                              f0, "Feasible set with the support contact (red) and without it (violet), same q*, K_a*")
    blocks.append(to_figure("polytopes_contact_vs_no_contact", fig,
                            "W_e with the support contact held and W_e of the same state without it (support hand free, "
                            "K_geo without f_c*).", svg=False))
    e1, e0, ratio = extent_ratios(opt.polytopes.feasible, nc["W_e"])
    clipped = [opt.polytopes.touches_clip(opt.polytopes.feasible), a.no_contact.polytopes.touches_clip(nc["W_e"])]
    rows = [[axis_label(k, len(f0)).replace("$", ""), f"{e1[k]:.2f} {_axis_unit(k)}", f"{e0[k]:.2f} {_axis_unit(k)}",
             f"{ratio[k]:.3f}"] for k in range(len(f0))]
    note = " One set touches the clip box: a ratio near 1 may hide a larger true extent." if any(clipped) else ""
    blocks.append(Table("extent_ratios", ["axis", "extent with contact", "extent without", "ratio with/without [-]"], rows,
                        "Extent (max - min) of W_e along each axis." + note))
    return blocks
