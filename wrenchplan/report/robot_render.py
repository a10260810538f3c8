"""The robot drawn in a configuration from its own URDF geometry, with matplotlib.

Meshes come from pinocchio's geometry model (``pin.buildGeomFromUrdf``, VISUAL), each file
loaded with trimesh. trimesh reads COLLADA (``.dae``) only with ``pycollada``; without it
the same visual mesh is taken from the copy pinocchio already loaded (coal's BVH model),
and only if that is missing too the ``meshes/collision`` STL beside it is used.
:attr:`RobotGeometry.mesh_source` says which. Links without geometry (an elastic mast, the
tiny test robot) are drawn as a skeleton: a segment from each joint to its parent and a
small box at each joint.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import List, Optional, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402
import trimesh  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection  # noqa: E402

from ..contact_set import tangent_basis  # noqa: E402
from ..io.meshes import COLOURS  # noqa: E402

LIGHT = np.array([0.4, -0.6, 0.7]) / np.linalg.norm([0.4, -0.6, 0.7])


@dataclass
class LinkMesh:
    """One geometry object: triangles in its parent joint frame."""

    joint: int
    placement: pin.SE3
    vertices: np.ndarray
    faces: np.ndarray
    colour: np.ndarray


@dataclass
class RobotGeometry:
    """A pinocchio model with decimated meshes of its visual geometry."""

    model: pin.Model
    meshes: List[LinkMesh] = field(default_factory=list)
    mesh_source: str = "none (no visual geometry in the URDF: skeleton only)"

    @property
    def n_faces(self) -> int:
        return int(sum(len(m.faces) for m in self.meshes))


def cluster_decimate(V: np.ndarray, F: np.ndarray, cell: float) -> tuple:
    """Vertex clustering: merge vertices on a grid of ``cell`` [m], drop collapsed faces."""
    if len(F) == 0:
        return V, F
    key = np.floor(V / cell).astype(np.int64)
    _, first, inv = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inv = inv.ravel()
    sums = np.zeros((len(first), 3))
    np.add.at(sums, inv, V)
    Vn = sums / np.bincount(inv, minlength=len(first))[:, None]
    Fn = inv[F]
    Fn = Fn[(Fn[:, 0] != Fn[:, 1]) & (Fn[:, 1] != Fn[:, 2]) & (Fn[:, 0] != Fn[:, 2])]
    keep = np.unique(np.sort(Fn, axis=1), axis=0, return_index=True)[1]
    return Vn, Fn[np.sort(keep)]


def _from_coal(geometry) -> Optional[tuple]:
    if not hasattr(geometry, "num_tris") or geometry.num_tris == 0:
        return None
    V = np.asarray(geometry.vertices(), dtype=float)
    F = np.array([[t[0], t[1], t[2]] for t in (geometry.tri_indices(i) for i in range(geometry.num_tris))], dtype=int)
    return V, F


def _load_mesh(obj) -> tuple:
    """``(V, F, source)`` of one geometry object, ``source`` naming where it came from."""
    path = Path(obj.meshPath) if obj.meshPath else None
    if path is not None and path.is_file():
        try:
            mesh = trimesh.load(path, force="mesh")
            return np.asarray(mesh.vertices) * obj.meshScale, np.asarray(mesh.faces), "visual meshes (trimesh)"
        except Exception:  # noqa: BLE001 - DAE without pycollada, or an unreadable file
            pass
        got = _from_coal(obj.geometry)
        if got is not None:
            return got[0], got[1], ("visual meshes (trimesh cannot read COLLADA without pycollada: "
                                    "triangles taken from pinocchio/coal's loaded copy)")
        stl = Path(str(path).replace("/visual/", "/collision/")).with_suffix(".stl")
        if stl.is_file():
            mesh = trimesh.load(stl, force="mesh")
            V = np.asarray(mesh.vertices) * obj.meshScale
            return V, np.asarray(mesh.faces), "collision STL meshes (visual meshes unreadable)"
    g = obj.geometry
    name = type(g).__name__
    if name == "Box":
        mesh = trimesh.creation.box(extents=2 * np.asarray(g.halfSide))
    elif name == "Cylinder":
        mesh = trimesh.creation.cylinder(radius=g.radius, height=2 * g.halfLength, sections=16)
    elif name == "Sphere":
        mesh = trimesh.creation.icosphere(subdivisions=1, radius=g.radius)
    else:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=int), "unsupported"
    return np.asarray(mesh.vertices), np.asarray(mesh.faces), "URDF primitives"


def load_robot_geometry(urdf: Path, package_dirs: Sequence[str], cell: float = 0.012) -> RobotGeometry:
    """Model and decimated visual meshes of ``urdf`` (``cell``: clustering grid [m])."""
    model = pin.buildModelFromUrdf(str(urdf))
    try:
        gmodel = pin.buildGeomFromUrdf(model, str(urdf), pin.GeometryType.VISUAL, package_dirs=[str(p) for p in package_dirs])
    except Exception:  # noqa: BLE001 - missing meshes: draw the skeleton only
        return RobotGeometry(model, [], "none (pinocchio could not load the visual geometry: skeleton only)")
    out = RobotGeometry(model)
    sources = set()
    for obj in gmodel.geometryObjects:
        V, F, source = _load_mesh(obj)
        if len(F) == 0:
            continue
        V, F = cluster_decimate(V, F, cell)
        sources.add(source)
        colour = np.clip(np.asarray(obj.meshColor[:3], dtype=float), 0.0, 1.0)
        out.meshes.append(LinkMesh(obj.parentJoint, obj.placement.copy(), V, F, colour))
    if sources:
        out.mesh_source = "; ".join(sorted(sources)) + f", decimated by {1000 * cell:.0f} mm vertex clustering"
    return out


def world_triangles(geo: RobotGeometry, q: np.ndarray) -> tuple:
    """``(T, 3, 3)`` world triangles and their ``(T, 3)`` shaded RGB colours at ``q``."""
    data = geo.model.createData()
    pin.forwardKinematics(geo.model, data, q)
    tris, cols = [], []
    for m in geo.meshes:
        M = data.oMi[m.joint] * m.placement
        W = m.vertices @ M.rotation.T + M.translation
        T = W[m.faces]
        n = np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0])
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
        shade = 0.45 + 0.55 * np.abs(n @ LIGHT)
        tris.append(T)
        cols.append(np.clip(m.colour[None, :] * shade[:, None], 0, 1))
    if not tris:
        return np.zeros((0, 3, 3)), np.zeros((0, 3))
    return np.concatenate(tris), np.concatenate(cols)


def skeleton(geo: RobotGeometry, q: np.ndarray, frames: Sequence[str] = ()) -> tuple:
    """Segments ``(S, 2, 3)`` parent joint -> joint (and -> named frames), joint points ``(J, 3)``."""
    model = geo.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    segs = [(data.oMi[model.parents[j]].translation, data.oMi[j].translation) for j in range(1, model.njoints)]
    for name in frames:
        if model.existFrame(name):
            f = model.frames[model.getFrameId(name)]
            segs.append((data.oMi[f.parentJoint].translation, data.oMf[model.getFrameId(name)].translation))
    pts = np.array([data.oMi[j].translation for j in range(1, model.njoints)])
    return np.array(segs), pts


def draw_robot(ax, geo: RobotGeometry, q: np.ndarray, frames: Sequence[str] = (), box: float = 0.03) -> np.ndarray:
    """Draw the robot at ``q`` on a 3D axis; return the ``(N, 3)`` points drawn (for limits)."""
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


def set_equal_3d(ax, points: np.ndarray, pad: float = 0.05, zoom: float = 1.0) -> None:
    """Equal scale on the three axes around ``points`` ``(N, 3)``."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo).max() + pad
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1, 1, 1), zoom=zoom)


def figure_configuration(geo: RobotGeometry, panels: Sequence[dict], surfaces: Sequence[dict], title: str,
                         frames: Sequence[str] = ()):
    """The robot in one or more states, each panel a dict with ``title``, ``q``, ``view``
    (elev, azim), ``points`` ``[(xyz, colour, label)]`` and ``arrows`` ``[(origin, vector, colour,
    label)]`` (vectors already scaled to metres). ``surfaces``: ``corners`` ``(4, 3)`` or
    ``segment`` ``(2, 3)`` with ``colour`` and ``label``."""
    fig = plt.figure(figsize=(6.5 * len(panels), 6.8))
    handles = {}
    for k, panel in enumerate(panels):
        ax = fig.add_subplot(1, len(panels), k + 1, projection="3d")
        pts = [draw_robot(ax, geo, panel["q"], frames)]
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
        for xyz, c, label in panel.get("points", ()):
            ax.scatter(*np.asarray(xyz)[:, None], color=c, s=40, depthshade=False, zorder=5)
            handles[label] = Line2D([], [], ls="none", marker="o", color=c, label=label)
        for origin, vec, c, label in panel.get("arrows", ()):
            if np.linalg.norm(vec) > 1e-9:
                ax.quiver(*origin, *vec, color=c, linewidth=2.5, arrow_length_ratio=0.25)
                pts.append(np.vstack([origin, np.asarray(origin) + vec]))
            handles[label] = Line2D([], [], color=c, lw=2.5, marker=">", label=label)
        set_equal_3d(ax, np.concatenate(pts), zoom=1.1)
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
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.13, top=0.9, wspace=0.0)
    return fig


# ------------------------------------------------------------------ report section
def scene_surfaces(task, record: dict) -> list:
    """The support surface (its bounds, or 0.6 m around the contact point) and the task wall.

    Task files give no task wall: it is drawn through ``xi_e^d`` facing the mean desired
    force (the tool pushes on it), or facing the support surface when that mean is zero.
    """
    s = task.surface
    cp = np.array(record["contact"]["point"], float)
    out = []
    if s.kind == "plane":
        u, v = (s.u_axis, s.v_axis) if s.u_axis is not None else tangent_basis(s.normal)
        ub, vb = s.u_bounds or (-0.3 + (cp - s.point) @ u, 0.3 + (cp - s.point) @ u), s.v_bounds or (
            -0.3 + (cp - s.point) @ v, 0.3 + (cp - s.point) @ v)
        c = s.point + 0.5 * (ub[0] + ub[1]) * u + 0.5 * (vb[0] + vb[1]) * v
        out.append({"corners": rectangle(c, u, v, 0.5 * (ub[1] - ub[0]), 0.5 * (vb[1] - vb[0])),
                    "colour": (0.55, 0.45, 0.3, 0.3), "label": "support surface X_c"})
    else:
        out.append({"segment": np.vstack([s.point, s.end]), "colour": (0.55, 0.45, 0.3, 1.0), "label": "support bar X_c"})
    mean = np.asarray(task.wrench_set.vertices, float)[:, :3].mean(axis=0)
    n = mean if np.linalg.norm(mean) > 1e-6 else (-s.normal if s.normal is not None else np.array([1.0, 0, 0]))
    n = n / np.linalg.norm(n)
    u, v = tangent_basis(n)
    out.append({"corners": rectangle(task.position, u, v, 0.3, 0.3), "colour": (0.4, 0.5, 0.65, 0.25),
                "label": "task wall (drawn, not in the task file)"})
    return out


def configuration_blocks(a, geo: RobotGeometry, to_figure) -> list:
    """Blocks of the configuration section: the robot in ``q*`` (and unoptimised) with the
    surfaces, the contact point and the nominal wrenches as arrows."""
    from . import Heading, Paragraph, fmt_vec

    rec, task, model = a.record, a.opt.task, a.opt.model
    frames = (rec["task_frame"], rec["contact_frame"])
    surfaces = scene_surfaces(task, rec)

    def panel(r, title, view, pc):
        tool = task.position + pc.analysis.task_position_error
        f_e, f_c = np.asarray(task.wrench_set.nominal[:3]), np.asarray(r["f_c"][:3], float)
        top = max(np.linalg.norm(f_e), np.linalg.norm(f_c), 1e-9)
        k = 0.3 / top
        return {"title": f"{title}\narrows: 0.3 m = {top:.1f} N", "q": np.array(r["q"], float), "view": view,
                "points": [(r["contact"]["point"], "k", "support contact point")],
                "arrows": [(tool, k * f_e, np.array(COLOURS["W_e_d"][:3]) / 255, "f_e* on the task object"),
                           (np.array(r["contact"]["point"], float), k * f_c, np.array(COLOURS["W_e_c"][:3]) / 255,
                            "f_c* on the support surface")]}

    q = np.array(rec["q"], float)
    q0 = q.copy()
    q0[model.flex_idx] = 0.0
    shift = model.placement(q, model.task_frame).translation - model.placement(q0, model.task_frame).translation
    unit = "rad" if all(u == "N m" for u in model.torque_units) else "rad or m"
    text = (f"Base deflection q_f* = {fmt_vec(rec['q_f'], 4)} {unit} (flexible joints {', '.join(rec['flexible_joints'])}); "
            f"it moves the task frame by {1000 * np.linalg.norm(shift):.1f} mm against the rigid base. "
            f"Support contact point xi_c = {fmt_vec(rec['contact']['point'], 3)} m; f_c* = {fmt_vec(rec['f_c'], 2)} N. "
            f"Robot drawn from its URDF: {geo.mesh_source}; links without geometry as a grey skeleton (joint to joint).")
    fig = figure_configuration(geo, [panel(rec, "optimized q*, oblique", (20, -60), a.opt),
                                     panel(rec, "optimized q*, front (x-z)", (0, -90), a.opt)], surfaces,
                               "Optimized configuration q*", frames)
    cmp = figure_configuration(geo, [panel(rec, "optimized q*", (20, -60), a.opt),
                                     panel(rec["unoptimized"], "unoptimized q", (20, -60), a.unopt)], surfaces,
                               "Optimized vs. unoptimized configuration (thesis Figs. 3.19a/c, 3.24a/c)", frames)
    return [Heading("Configuration"), Paragraph(text),
            to_figure("configuration", fig, "The robot in q* with the support surface, the task wall, the contact point and "
                      "the nominal wrenches (applied by the robot) as arrows."),
            to_figure("configuration_optimized_vs_unoptimized", cmp, "Optimized q* (left) and the unoptimized "
                      "configuration (right).")]
