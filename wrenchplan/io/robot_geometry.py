"""The robot's visual geometry as triangles in its joint frames, for the figures and the scene.

Meshes come from pinocchio's geometry model of the *planned* URDF (``model.urdf_text``, the
copy in the results folder's ``inputs/``, built on the same ``pin.Model`` the plan was
analysed with), each mesh file read with trimesh; COLLADA files trimesh cannot read are
taken from the copy pinocchio/coal already loaded, or from the collision STL beside them.
:attr:`RobotGeometry.mesh_source` says which. Bodies without visual geometry (an elastic
base chain, a mast, the tiny test robot) are drawn as a skeleton: a segment from each joint
to its parent (:func:`skeleton`, ``bare_only=True``).

This is the one reader of mesh files for the report (through pinocchio and trimesh); it takes a
:class:`~wrenchplan.model.RobotModel`, never a path of its own.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import List, Optional, Sequence

import numpy as np
import pinocchio as pin
import trimesh

from ..native import native_stdout

LIGHT = np.array([0.4, -0.6, 0.7]) / np.linalg.norm([0.4, -0.6, 0.7])


@dataclass
class LinkMesh:
    """One geometry object: triangles in its parent joint frame [m]."""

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

    @property
    def joints_with_meshes(self) -> set:
        """Joint ids whose body carries at least one mesh."""
        return {m.joint for m in self.meshes}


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


def _primitive(g) -> Optional[trimesh.Trimesh]:
    name = type(g).__name__
    if name == "Box":
        return trimesh.creation.box(extents=2 * np.asarray(g.halfSide))
    if name == "Cylinder":
        return trimesh.creation.cylinder(radius=g.radius, height=2 * g.halfLength, sections=16)
    if name == "Sphere":
        return trimesh.creation.icosphere(subdivisions=1, radius=g.radius)
    return None


def _load_mesh(obj) -> tuple:
    """``(V, F, source)`` of one geometry object, ``source`` naming where it came from."""
    path = Path(obj.meshPath) if obj.meshPath else None
    if path is not None and path.is_file():
        try:
            mesh = trimesh.load(path, force="mesh")
            return np.asarray(mesh.vertices) * obj.meshScale, np.asarray(mesh.faces), "visual meshes"
        except Exception:  # noqa: BLE001 - a format trimesh cannot read: take coal's copy below
            pass
        got = _from_coal(obj.geometry)
        if got is not None:
            return got[0], got[1], "visual meshes"
        stl = Path(str(path).replace("/visual/", "/collision/")).with_suffix(".stl")
        if stl.is_file():
            mesh = trimesh.load(stl, force="mesh")
            return np.asarray(mesh.vertices) * obj.meshScale, np.asarray(mesh.faces), "collision meshes"
    mesh = _primitive(obj.geometry)
    if mesh is None:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=int), "unsupported"
    return np.asarray(mesh.vertices), np.asarray(mesh.faces), "URDF primitives"


def load_robot_geometry(model, cell: float = 0.012) -> RobotGeometry:
    """Decimated visual meshes of a :class:`~wrenchplan.model.RobotModel` (its planned URDF
    text and package folders); ``cell``: clustering grid [m]."""
    pm = model.model
    dirs = [str(p) for p in model.spec.package_dirs]
    try:
        with native_stdout():
            gmodel = pin.buildGeomFromUrdfString(pm, model.urdf_text, pin.GeometryType.VISUAL, package_dirs=dirs)
    except Exception:  # noqa: BLE001 - missing meshes: draw the skeleton only
        return RobotGeometry(pm, [], "none (pinocchio could not load the visual geometry: skeleton only)")
    out = RobotGeometry(pm)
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
    """``(T, 3, 3)`` world triangles [m] and their ``(T, 3)`` shaded RGB colours at ``q``."""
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


def world_mesh(geo: RobotGeometry, q: np.ndarray) -> tuple:
    """The robot's meshes at ``q`` as one indexed mesh: ``(V, 3)`` world vertices [m] and
    ``(F, 3)`` faces (each link's own vertex indexing kept, no vertex merging needed)."""
    data = geo.model.createData()
    pin.forwardKinematics(geo.model, data, q)
    Vs, Fs, n = [], [], 0
    for m in geo.meshes:
        M = data.oMi[m.joint] * m.placement
        Vs.append(m.vertices @ M.rotation.T + M.translation)
        Fs.append(np.asarray(m.faces) + n)
        n += len(m.vertices)
    if not Vs:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=int)
    return np.concatenate(Vs), np.concatenate(Fs)


def skeleton(geo: RobotGeometry, q: np.ndarray, frames: Sequence[str] = (), bare_only: bool = False) -> tuple:
    """Segments ``(S, 2, 3)`` parent joint -> joint (and -> named frames), joint points ``(J, 3)`` [m].

    ``bare_only``: only the segments and joints of bodies without a mesh (the segment
    parent -> j belongs to the parent's body), so meshes and skeleton together show every link.
    """
    model = geo.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    meshed = geo.joints_with_meshes if bare_only else set()
    segs, pts = [], []
    for j in range(1, model.njoints):
        parent = model.parents[j]
        if parent not in meshed:
            segs.append((data.oMi[parent].translation, data.oMi[j].translation))
        if j not in meshed or parent not in meshed:
            pts.append(data.oMi[j].translation)
    for name in frames:
        if model.existFrame(name):
            f = model.frames[model.getFrameId(name)]
            if f.parentJoint not in meshed:
                segs.append((data.oMi[f.parentJoint].translation, data.oMf[model.getFrameId(name)].translation))
    return np.array(segs).reshape(-1, 2, 3), np.array(pts).reshape(-1, 3)
