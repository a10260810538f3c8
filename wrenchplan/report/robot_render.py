"""The robot drawn in a configuration with matplotlib (geometry: :mod:`wrenchplan.io.robot_geometry`).

Pure drawing: a :class:`~wrenchplan.io.robot_geometry.RobotGeometry` and configurations in, a figure
out. Bodies with meshes are drawn shaded, the joint-to-joint skeleton over them; without
any mesh, the skeleton with a small box at each joint.
"""

from __future__ import annotations

from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection  # noqa: E402

from ..io.robot_geometry import RobotGeometry, skeleton, world_triangles  # noqa: E402


def draw_robot(ax, geo: RobotGeometry, q: np.ndarray, frames: Sequence[str] = (), box: float = 0.03) -> np.ndarray:
    """Draw the robot at ``q`` on a 3D axis; return the ``(N, 3)`` points drawn [m] (for limits)."""
    segs, pts = skeleton(geo, q, frames)
    ax.add_collection3d(Line3DCollection(segs, colors="0.35", linewidths=3.0 if not geo.meshes else 2.0))
    if not geo.meshes:
        cubes = [_cube(p, box) for p in pts]
        faces = np.concatenate(cubes) if cubes else np.zeros((0, 4, 3))
        ax.add_collection3d(Poly3DCollection(faces, facecolors="0.6", edgecolors="0.25", linewidths=0.4))
    tris, cols = world_triangles(geo, q)
    if len(tris):
        ax.add_collection3d(Poly3DCollection(tris, facecolors=cols, edgecolors="none", linewidths=0))
    drawn = [segs.reshape(-1, 3), pts]
    if len(tris):
        drawn.append(tris.reshape(-1, 3))
    return np.concatenate(drawn)


def _cube(c: np.ndarray, h: float) -> np.ndarray:
    s = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=float) * h
    faces = []
    for axis in range(3):
        for sign in (-1, 1):
            quad = np.zeros((4, 3))
            others = [k for k in range(3) if k != axis]
            quad[:, axis] = sign * h
            quad[:, others[0]], quad[:, others[1]] = s[:, 0], s[:, 1]
            faces.append(quad + c)
    return np.array(faces)


def rectangle(centre, u, v, half_u: float, half_v: float) -> np.ndarray:
    """The 4 corners of a rectangle in 3D."""
    c, u, v = (np.asarray(a, dtype=float) for a in (centre, u, v))
    return np.array([c - half_u * u - half_v * v, c + half_u * u - half_v * v,
                     c + half_u * u + half_v * v, c - half_u * u + half_v * v])


def cube_limits(points: np.ndarray, pad: float = 0.05) -> np.ndarray:
    """``(3, 2)`` axis limits of a cube around ``points`` ``(N, 3)`` (equal scale on all axes)."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo).max() + pad
    return np.column_stack([mid - half, mid + half])


def set_limits_3d(ax, limits: np.ndarray, zoom: float = 1.0) -> None:
    """Apply ``(3, 2)`` limits and an equal box aspect."""
    ax.set_xlim(*limits[0])
    ax.set_ylim(*limits[1])
    ax.set_zlim(*limits[2])
    ax.set_box_aspect((1, 1, 1), zoom=zoom)


def set_equal_3d(ax, points: np.ndarray, pad: float = 0.05, zoom: float = 1.0) -> None:
    """Equal scale on the three axes around ``points`` ``(N, 3)``."""
    set_limits_3d(ax, cube_limits(points, pad), zoom)


def _draw_surfaces(ax, surfaces, handles) -> list:
    pts = []
    for s in surfaces:
        if "corners" in s:
            ax.add_collection3d(Poly3DCollection([s["corners"]], facecolors=[s["colour"]], edgecolors=[s["colour"][:3]],
                                                 linewidths=1.0))
            pts.append(s["corners"])
            handles[s["label"]] = Patch(facecolor=s["colour"][:3], alpha=0.5, label=s["label"])
        else:
            ax.plot(*np.asarray(s["segment"]).T, color=s["colour"][:3], lw=5)
            pts.append(np.asarray(s["segment"]))
            handles[s["label"]] = Line2D([], [], color=s["colour"][:3], lw=5, label=s["label"])
    return pts


def _draw_bodies(ax, bodies, handles) -> list:
    """The solid bodies (:class:`~wrenchplan.report.body_solids.BodySolid`) as translucent
    triangle patches, each collection's ``gid`` and legend entry its label."""
    pts = []
    for b in bodies:
        tris = b.triangles
        coll = Poly3DCollection(tris, facecolors=[b.rgba], edgecolors=[b.rgba[:3] + (0.25,)], linewidths=0.3)
        coll.set_gid(b.label)
        coll.set_label(b.label)
        ax.add_collection3d(coll)
        pts.append(tris.reshape(-1, 3))
        handles[b.label] = Patch(facecolor=b.rgba[:3], alpha=max(b.rgba[3], 0.4), label=f"{b.label} ({b.kind})")
    return pts


def figure_configuration(geo: RobotGeometry, panels: Sequence[dict], surfaces: Sequence[dict], title: str,
                         frames: Sequence[str] = (), bodies: Sequence = ()):
    """The robot in one or more states, each panel a dict with ``title``, ``q``, ``view``
    (elev, azim), ``points`` ``[(xyz, colour, label)]``, ``arrows`` ``[(origin, vector, colour,
    label)]`` (vectors already scaled to metres, with ONE scale for all panels) and ``segments``
    ``[(p_a, p_b, colour, label)]`` (e.g. the closest pair of the collision check). ``surfaces``:
    ``corners`` ``(4, 3)`` or ``segment`` ``(2, 3)`` with ``colour`` and ``label``; ``bodies``:
    solids (:class:`~wrenchplan.report.body_solids.BodySolid`, e.g. the obstacles) drawn as
    patches with a legend entry each. Every panel gets the same axis limits [m], so the states
    can be compared by eye."""
    fig = plt.figure(figsize=(6.5 * len(panels), 6.8))
    handles, axes, drawn = {}, [], []
    for k, panel in enumerate(panels):
        ax = fig.add_subplot(1, len(panels), k + 1, projection="3d")
        pts = [draw_robot(ax, geo, panel["q"], frames)] + _draw_surfaces(ax, surfaces, handles)
        pts += _draw_bodies(ax, bodies, handles)
        for xyz, c, label in panel.get("points", ()):
            ax.scatter(*np.asarray(xyz)[:, None], color=c, s=40, depthshade=False, zorder=5)
            handles[label] = Line2D([], [], ls="none", marker="o", color=c, label=label)
        for p_a, p_b, c, label in panel.get("segments", ()):
            seg = np.vstack([p_a, p_b])
            ax.plot(*seg.T, color=c, lw=2.0, ls="--", marker="x", zorder=6)
            pts.append(seg)
            handles[label] = Line2D([], [], color=c, lw=2.0, ls="--", marker="x", label=label)
        for origin, vec, c, label in panel.get("arrows", ()):
            if np.linalg.norm(vec) > 1e-9:
                ax.quiver(*origin, *vec, color=c, linewidth=2.5, arrow_length_ratio=0.25)
                pts.append(np.vstack([origin, np.asarray(origin) + vec]))
            handles[label] = Line2D([], [], color=c, lw=2.5, marker=">", label=label)
        axes.append((ax, panel))
        drawn.append(np.concatenate(pts))
    limits = cube_limits(np.concatenate(drawn))
    for ax, panel in axes:
        set_limits_3d(ax, limits, zoom=1.1)
        elev, azim = panel.get("view", (20, -60))
        ax.view_init(elev, azim)
        for axis, name in ((ax.xaxis, "x"), (ax.yaxis, "y"), (ax.zaxis, "z")):
            side_on = (elev == 0 and ((name == "y" and azim % 180 == 90) or (name == "x" and azim % 180 == 0)))
            axis.set_label_text("" if side_on else f"{name} [m]")
            if side_on:
                axis.set_ticks([])
        ax.tick_params(labelsize=7)
        ax.set_title(panel["title"], fontsize=10)
    fig.legend(handles=list(handles.values()), loc="lower center", ncol=min(len(handles), 4), fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=12)
    rows = -(-len(handles) // 4)  # legend rows below the panels
    fig.subplots_adjust(left=0.0, right=1.0, bottom=max(0.13, 0.04 + 0.032 * rows), top=0.9, wspace=0.0)
    return fig
