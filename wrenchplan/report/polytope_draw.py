"""Drawing primitives of the wrench-polytope figures: colours, labels, 3D sets, 2D slices.

Every set has one colour (:data:`wrenchplan.palette.COLOURS`) in every figure. The desired
set ``W_e^d`` is drawn last and on top (opaque edges, ``computed_zorder`` off) so it stays
visible inside the larger feasible set. An edge that lies on the box an unbounded set is
clipped to (or on the box of a close-up) is no limit: it is drawn grey and dashed
(:data:`CLIP_COLOUR`, :data:`CLIP_DASH`), and the legend says so (:func:`clip_handle`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch, Polygon  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection  # noqa: E402
from scipy.spatial import ConvexHull, QhullError  # noqa: E402

from ..errors import NumericalError  # noqa: E402
from ..palette import COLOURS  # noqa: E402
from ..statics.polytope import Polytope  # noqa: E402
from ..statics.wrench_space import section  # noqa: E402
from .robot_render import set_equal_3d  # noqa: E402

NO_CONTACT = "W_e_nc"
LABELS = {
    "W_e_d": r"$W_e^d$ desired",
    "W_e_tau": r"$W_e^\tau$ torque limits",
    "W_e_c": r"$W_e^c$ support contact",
    "W_e": r"$W_e$ feasible",
    NO_CONTACT: r"$W_e$ without support contact",
}
ORDER = ("W_e_tau", "W_e_c", NO_CONTACT, "W_e", "W_e_d")  # drawing order: W_e^d last, on top
# (face alpha, edge style, edge width); outlined supersets of W_e get a faint fill
STYLE = {"W_e_tau": (0.05, "--", 1.0), "W_e_c": (0.05, "-.", 1.0), NO_CONTACT: (0.08, ":", 1.2),
         "W_e": (0.14, "-", 1.6), "W_e_d": (0.6, "-", 2.4)}
AXES = ("x", "y", "z")
NOT_CUT = r"$W_e^d$ not cut by this section"


CLIP_COLOUR = (0.45, 0.45, 0.45, 1.0)
CLIP_DASH = (0, (4.0, 2.5))
CLIP_LABEL = "clipping box of an unbounded set (or of the close-up), not a limit"
CLIP_GID = "clip edges"  # the gid of the collections of clipping edges (a test finds them by it)


@dataclass(frozen=True)
class Slice:
    """A 2D section of a set: ``vertices`` ``(n, 2)`` counter-clockwise and ``clip`` ``(n,)``,
    whether the edge from vertex ``i`` to ``i + 1`` lies on the clipping box."""

    vertices: np.ndarray
    clip: np.ndarray


def clip_rows(poly: Polytope) -> Tuple[np.ndarray, np.ndarray]:
    """``A, b`` of the box a set is clipped to: its last ``2 d`` halfspaces when they are
    ``[I; -I]`` (:func:`~wrenchplan.statics.wrench_space.wrench_polytopes` appends the clip
    box last, :func:`~wrenchplan.statics.wrench_space.section` and
    :func:`~wrenchplan.statics.polytope.polytope_from_halfspaces` keep the row order, and a
    close-up's box is appended after it); empty otherwise."""
    d = poly.dim
    if len(poly.A) >= 2 * d and np.array_equal(poly.A[-2 * d:], np.vstack([np.eye(d), -np.eye(d)])):
        return poly.A[-2 * d:], poly.b[-2 * d:]
    return np.zeros((0, d)), np.zeros(0)


def on_clip(edges: np.ndarray, A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``(E,)``: whether both ends of each edge ``(E, 2, d)`` lie on one plane of ``A x = b``."""
    if len(edges) == 0 or len(A) == 0:
        return np.zeros(len(edges), dtype=bool)
    tol = 1e-6 * (1.0 + np.abs(b))
    on = np.abs(edges @ A.T - b) <= tol  # (E, 2, m)
    return on.all(axis=1).any(axis=1)


def clip_handle() -> Line2D:
    """The legend entry of the clipping edges."""
    return Line2D([], [], color=CLIP_COLOUR, ls=CLIP_DASH, lw=1.2, label=CLIP_LABEL)


def shows_clip(fig) -> bool:
    """Whether any axis of ``fig`` draws clipping edges."""
    return any(c.get_gid() == CLIP_GID for ax in fig.axes for c in ax.collections)


def colour(key: str, alpha: Optional[float] = None) -> tuple:
    """RGBA in 0-1 of a set (``COLOURS``; violet for the no-contact set)."""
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
                edges.append(h.points[np.delete(simplex, k)])
    return np.array(edges) if edges else np.zeros((0, 2, 3))


def polygon_2d(poly: Optional[Polytope]) -> Optional[np.ndarray]:
    """Vertices of a 2D polytope in counter-clockwise order, or ``None`` when empty or without area."""
    if poly is None or poly.is_empty or len(poly.vertices) < 3:
        return None
    try:
        hull = ConvexHull(poly.vertices)
    except QhullError:
        return None
    return poly.vertices[hull.vertices] if hull.volume > 1e-9 else None


def section_planes(dim: int) -> List[Tuple[str, Tuple[int, int]]]:
    """Coordinate planes of the sections: xy, xz, yz (force and moment planes in 6D)."""
    planes = [("force", (0, 1)), ("force", (0, 2)), ("force", (1, 2))]
    if dim == 6:
        planes += [("moment", (3, 4)), ("moment", (3, 5)), ("moment", (4, 5))]
    return planes


def slice_of(poly: Polytope, key: str) -> Optional[Slice]:
    """The :class:`Slice` of a 2D polytope (``None`` when empty or without area); edges on its
    clipping box marked (never for ``W_e^d``, which is not clipped)."""
    V = polygon_2d(poly)
    if V is None:
        return None
    A, b = clip_rows(poly) if key != "W_e_d" else (np.zeros((0, 2)), np.zeros(0))
    return Slice(V, on_clip(np.stack([V, np.roll(V, -1, axis=0)], axis=1), A, b))


def sections_at(sets: Dict[str, Polytope], point: np.ndarray, pair: Tuple[int, int]) -> Dict[str, Optional[Slice]]:
    """The 2D slice of every set by the plane through ``point`` spanned by the axes ``pair``."""
    fixed = np.array([k for k in range(len(point)) if k not in pair])
    out = {}
    for key, poly in sets.items():
        try:
            out[key] = None if poly is None or poly.is_empty else slice_of(section(poly, fixed, point[fixed], key), key)
        except NumericalError:
            out[key] = None
    return out


def label_axes_3d(ax, labels: Sequence[str]) -> None:
    """Axis labels that read the same in every view: matplotlib's automatic rotation turns
    the z label upside down (mirrored) when a view looks from above or from +x."""
    for axis, text, rot in ((ax.xaxis, labels[0], 0), (ax.yaxis, labels[1], 0), (ax.zaxis, labels[2], 90)):
        axis.set_rotate_label(False)
        axis.set_label_text(text, rotation=rot)
        axis.labelpad = 2


def draw_sets_3d(ax, sets: Dict[str, Polytope], f0: np.ndarray, labels=("x", "y", "z")) -> np.ndarray:
    """Translucent faces and edges of 3D sets on a 3D axis, ``W_e^d`` on top; returns the points drawn."""
    ax.computed_zorder = False  # draw in ORDER: matplotlib's depth sort would bury W_e^d inside W_e
    pts = [np.atleast_2d(f0)]
    for z, key in enumerate(ORDER):
        poly = sets.get(key)
        if poly is None or poly.is_empty or poly.dim != 3 or len(poly.faces) == 0:
            continue
        fill, dash, width = STYLE[key]
        ax.add_collection3d(Poly3DCollection(poly.vertices[poly.faces], facecolors=[colour(key, fill)],
                                             edgecolors="none", zorder=2 * z))
        edges = hull_edges(poly)
        clip = on_clip(edges, *clip_rows(poly)) if key != "W_e_d" else np.zeros(len(edges), dtype=bool)
        if not clip.all():
            ax.add_collection3d(Line3DCollection(edges[~clip], colors=[colour(key, 1.0)], linestyles=dash,
                                                 linewidths=width, zorder=2 * z + 1))
        if clip.any():
            ax.add_collection3d(Line3DCollection(edges[clip], colors=[CLIP_COLOUR], linestyles=[CLIP_DASH],
                                                 linewidths=0.9, zorder=2 * z + 1, gid=CLIP_GID))
        pts.append(poly.vertices)
    ax.scatter(*np.atleast_2d(f0).T, color="k", s=18, marker="x", depthshade=False, zorder=2 * len(ORDER))
    P = np.concatenate(pts)
    set_equal_3d(ax, P, pad=0.025 * np.ptp(P, axis=0).max())
    label_axes_3d(ax, labels)
    ax.tick_params(labelsize=7, pad=0)
    return P


def draw_sections_2d(ax, polys: Dict[str, Optional[Slice]], point2: np.ndarray, window: np.ndarray,
                     xlabel: str, ylabel: str, title: str) -> bool:
    """Filled slices with their outlines in the set's style (edges on the clipping box grey
    and dashed), ``W_e^d`` on top; ``window`` ``(2, 2)`` rows min/max of the view. A section
    that does not cut ``W_e^d`` (no area) is not drawn: the panel says so instead of showing a
    window filled by the larger sets. Returns whether the slices were drawn."""
    ax.set_title(title, fontsize=9)
    if polys.get("W_e_d") is None:
        ax.text(0.5, 0.5, NOT_CUT + "\n(its slice has no area)", ha="center", va="center", transform=ax.transAxes,
                fontsize=10, color="0.3")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        return False
    for z, key in enumerate(ORDER):
        if polys.get(key) is None:
            continue
        fill, dash, width = STYLE[key]
        V, clip = polys[key].vertices, polys[key].clip
        ax.add_patch(Polygon(V, closed=True, facecolor=colour(key, fill), edgecolor="none", zorder=1 + z))
        if not clip.any():
            ax.add_patch(Polygon(V, closed=True, fill=False, edgecolor=colour(key, 1.0), linestyle=dash,
                                 linewidth=width, zorder=10 + z))
            continue
        segments = np.stack([V, np.roll(V, -1, axis=0)], axis=1)
        if not clip.all():
            ax.add_collection(LineCollection(segments[~clip], colors=[colour(key, 1.0)], linestyles=dash,
                                             linewidths=width, zorder=10 + z))
        ax.add_collection(LineCollection(segments[clip], colors=[CLIP_COLOUR], linestyles=[CLIP_DASH],
                                         linewidths=0.9, zorder=10 + z, gid=CLIP_GID))
    ax.plot(*point2, "kx", ms=7, mew=1.5, zorder=20)
    ax.set_xlim(window[0, 0], window[1, 0])
    ax.set_ylim(window[0, 1], window[1, 1])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, lw=0.4, alpha=0.5)
    return True


def zoom_window(desired: Polytope, pair: Tuple[int, int], factor: float = 1.8, floor: float = 5.0) -> np.ndarray:
    """A view around the projection of ``W_e^d`` on the plane ``pair``, ``factor`` times its size."""
    V = desired.vertices[:, list(pair)]
    lo, hi = V.min(axis=0), V.max(axis=0)
    mid = 0.5 * (lo + hi)
    half = np.maximum(0.5 * factor * (hi - lo).max(), floor)
    return np.vstack([mid - half, mid + half])


def section_window(slices: Dict[str, Optional[Slice]], desired: Polytope, pair: Tuple[int, int]) -> np.ndarray:
    """A view holding the ``W_e^d`` projection and the whole ``W_e`` slice (padded 10 %), so
    the reader sees how far the feasible set reaches beyond the desired one."""
    pts = [desired.vertices[:, list(pair)]]
    if slices.get("W_e") is not None and len(slices["W_e"].vertices):
        pts.append(slices["W_e"].vertices)
    P = np.vstack(pts)
    lo, hi = P.min(axis=0), P.max(axis=0)
    pad = np.maximum(0.1 * (hi - lo), 2.0)
    return np.vstack([lo - pad, hi + pad])
