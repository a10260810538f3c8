"""Wrench polytope figures: 3D views, 2D sections through a point, side-by-side comparisons.

Pure functions: polytopes in, :class:`matplotlib.figure.Figure` out (primitives in
:mod:`.polytope_draw`). Legend patches are drawn opaque so the colour of a set can be
recognised in a screenshot.
"""

from __future__ import annotations

from typing import Dict, Optional, Sequence, Tuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..errors import NumericalError  # noqa: E402
from ..statics.polytope import Polytope, box_halfspaces, polytope_from_halfspaces  # noqa: E402
from .polytope_draw import (AXES, axis_label, clip_handle, draw_sections_2d, draw_sets_3d,  # noqa: E402
                            legend_handles, section_planes, section_window, sections_at, shows_clip, zoom_window)

VIEWS = (("view from -y", 22, -58), ("view from +x", 18, 30), ("view from above", 62, -125))


def finish(fig: plt.Figure, keys, title: str, layout: bool = True) -> plt.Figure:
    """Title on top, the legend of ``keys`` in a strip of fixed height at the bottom (with
    the entry of the clipping edges when the figure draws any)."""
    h = fig.get_figheight()
    handles = legend_handles(keys) + ([clip_handle()] if shows_clip(fig) else [])
    fig.legend(handles=handles, loc="lower center", ncol=3 if shows_clip(fig) else 5,
               fontsize=9, frameon=False)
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
    fig.subplots_adjust(left=0.02, right=0.98, top=1 - 0.55 / h, bottom=(0.8 if shows_clip(fig) else 0.5) / h,
                        wspace=0.12, hspace=0.15)  # a two-row legend with the clipping edges
    return finish(fig, rows[0][1].keys(), title, layout=False)


def figure_sections(sets: Dict[str, Polytope], points: Sequence[Tuple[str, np.ndarray]], title: str) -> plt.Figure:
    """2D slices through each of ``points`` (``(label, point)``), one row per point and group;
    a plane that does not cut ``W_e^d`` gets a panel saying so."""
    desired = sets["W_e_d"]
    dim = desired.dim
    planes = section_planes(dim)
    per_row = 3
    rows = [(lab, p, planes[i:i + per_row]) for lab, p in points for i in range(0, len(planes), per_row)]
    fig, axs = plt.subplots(len(rows), per_row, figsize=(13, 4.3 * len(rows)), squeeze=False)
    for r, (lab, point, row_planes) in enumerate(rows):
        for c, (group, pair) in enumerate(row_planes):
            slices = sections_at(sets, point, pair)
            plane = "".join(AXES[k % 3] for k in pair)
            draw_sections_2d(axs[r, c], slices, point[list(pair)], section_window(slices, desired, pair),
                             axis_label(pair[0], dim), axis_label(pair[1], dim), f"{group} section {plane} through\n{lab}")
    return finish(fig, sets.keys(), title)


def cutting_point(sets: Dict[str, Polytope], pair: Tuple[int, int],
                  candidates: Sequence[Tuple[str, np.ndarray]]) -> Tuple[Optional[str], np.ndarray, dict]:
    """The first of ``candidates`` ``(label, point)`` whose section by the plane ``pair``
    cuts ``W_e^d`` with an area; returns ``(label, point, slices)`` (label ``None``: none does)."""
    for label, point in candidates:
        slices = sections_at(sets, point, pair)
        if slices.get("W_e_d") is not None:
            return label, point, slices
    label, point = candidates[0]
    return None, point, sections_at(sets, point, pair)


def figure_side_by_side(columns: Sequence[tuple], f0: np.ndarray, title: str) -> plt.Figure:
    """One row per state ``(name, sets, 3D sets, candidates)`` (e.g. optimised and
    unoptimised): a 3D view of the 3D sets (force sections in 6D) and the force sections
    xy, xz, yz through the first of ``candidates`` ``[(label, point)]`` (the state's binding
    vertex, ``f_e*``, the centre of ``W_e^d``) that cuts ``W_e^d``. Same window per plane in
    every row."""
    n = len(columns)
    fig = plt.figure(figsize=(16, 4.6 * n))
    desired = columns[0][1]["W_e_d"]
    dim = desired.dim
    for r, (name, sets, sets3, candidates) in enumerate(columns):
        ax = fig.add_subplot(n, 4, 4 * r + 1, projection="3d")
        draw_sets_3d(ax, sets3, f0[:3], [axis_label(k, dim) for k in range(3)])
        ax.view_init(*VIEWS[0][1:])
        ax.set_title(f"{name}: 3D" + (" (force section)" if dim == 6 else ""), fontsize=10)
        for c, pair in enumerate(((0, 1), (0, 2), (1, 2))):
            ax = fig.add_subplot(n, 4, 4 * r + c + 2)
            plane = "".join(AXES[k % 3] for k in pair)
            where, point, slices = cutting_point(sets, pair, candidates)
            draw_sections_2d(ax, slices, point[list(pair)], zoom_window(desired, pair, 3.0),
                             axis_label(pair[0], dim), axis_label(pair[1], dim),
                             f"{name}: {plane} through {where or candidates[0][0]}")
    return finish(fig, set().union(*(c[1].keys() for c in columns)), title)
