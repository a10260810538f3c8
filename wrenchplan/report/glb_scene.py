"""A glTF (GLB) scene of a plan: the robot in ``q*``, the walls, and the wrench polytopes drawn
at the task frame, for any glTF viewer.

A wrench ``f`` of a set is drawn at ``p_e + scale * f`` (``p_e``: task frame origin,
``scale`` in [m/N]), so the origin of the force space sits on the tool and ``f_e*`` is the
offset of the cross. The world is Z-up; the scene root turns it into glTF's Y-up.
"""

from __future__ import annotations

from typing import Dict, Sequence

import numpy as np
import trimesh

from ..palette import COLOURS
from ..statics.polytope import Polytope
from ..io.robot_geometry import RobotGeometry, skeleton, world_triangles

Z_UP_TO_Y_UP = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0], [0, -1.0, 0, 0], [0, 0, 0, 1.0]])


def nice_scale(max_force: float, length: float = 0.25) -> float:
    """A round ``scale`` [m/N] (1, 2 or 5 x 10^k) drawing ``max_force`` [N] about ``length`` [m]."""
    if max_force <= 0:
        return 1e-3
    raw = length / max_force
    k = np.floor(np.log10(raw))
    for m in (5.0, 2.0, 1.0):
        if m * 10 ** k <= raw:
            return float(m * 10 ** k)
    return float(10 ** k)


def _material(rgba) -> trimesh.visual.material.PBRMaterial:
    rgba = np.asarray(rgba, dtype=float)
    rgba = rgba / 255.0 if rgba.max() > 1.0 else rgba
    return trimesh.visual.material.PBRMaterial(baseColorFactor=rgba, alphaMode="BLEND" if rgba[3] < 1 else "OPAQUE",
                                               doubleSided=True, metallicFactor=0.0, roughnessFactor=0.8)


def _mesh(V, F, rgba) -> trimesh.Trimesh:
    mesh = trimesh.Trimesh(vertices=V, faces=F, process=False)
    mesh.visual = trimesh.visual.TextureVisuals(material=_material(rgba))
    return mesh


def build_scene(geo: RobotGeometry, q: np.ndarray, polytopes: Dict[str, Polytope], task_point: np.ndarray,
                scale: float, surfaces: Sequence[dict] = (), points: Sequence[tuple] = ()) -> trimesh.Scene:
    """The scene: robot triangles at ``q`` (grey), a skeleton (``link_i`` tubes, ``joint_i``
    balls) for the bodies without meshes, 3D ``polytopes`` (``COLOURS``) at
    ``task_point + scale * f``, ``surfaces`` (``corners`` or ``segment``, ``colour``,
    ``label``) and small spheres at ``points`` ``(xyz, rgba, name)``."""
    scene = trimesh.Scene()
    tris, cols = world_triangles(geo, q)
    if len(tris):
        V = tris.reshape(-1, 3)
        F = np.arange(len(V)).reshape(-1, 3)
        robot = trimesh.Trimesh(vertices=V, faces=F, process=False)
        robot.merge_vertices()
        robot.visual = trimesh.visual.TextureVisuals(material=_material((0.85, 0.85, 0.87, 1.0)))
        scene.add_geometry(robot, node_name="robot", geom_name="robot")
    # links without visual geometry (an elastic base chain, a mast): a tube per joint-to-joint
    # segment and a ball per joint, so the scene shows every link of the robot
    segs, joints = skeleton(geo, q, bare_only=True)
    for i, (a, b) in enumerate(segs):
        if np.linalg.norm(b - a) > 1e-6:
            tube = trimesh.creation.cylinder(radius=0.015, segment=np.vstack([a, b]), sections=12)
            tube.visual = trimesh.visual.TextureVisuals(material=_material((0.6, 0.6, 0.6, 1.0)))
            scene.add_geometry(tube, node_name=f"link_{i}", geom_name=f"link_{i}")
    for i, p in enumerate(joints):
        ball = trimesh.creation.icosphere(subdivisions=1, radius=0.025)
        ball.apply_translation(p)
        ball.visual = trimesh.visual.TextureVisuals(material=_material((0.45, 0.45, 0.45, 1.0)))
        scene.add_geometry(ball, node_name=f"joint_{i}", geom_name=f"joint_{i}")
    for key, poly in polytopes.items():
        if poly is None or poly.is_empty or poly.dim != 3 or len(poly.faces) == 0:
            continue
        rgba = COLOURS.get(key.split(":")[0], (128, 128, 128, 160))
        name = f"{key.replace(':', '_')} (1 N = {scale:g} m)"
        scene.add_geometry(_mesh(task_point + scale * poly.vertices, poly.faces, rgba), node_name=name, geom_name=name)
    for s in surfaces:
        rgba = tuple(np.asarray(s["colour"], dtype=float))
        if "corners" in s:
            C = np.asarray(s["corners"], dtype=float)
            scene.add_geometry(_mesh(C, np.array([[0, 1, 2], [0, 2, 3]]), rgba), node_name=s["label"], geom_name=s["label"])
        else:
            bar = trimesh.creation.cylinder(radius=0.02, segment=np.asarray(s["segment"], dtype=float), sections=16)
            bar.visual = trimesh.visual.TextureVisuals(material=_material(rgba))
            scene.add_geometry(bar, node_name=s["label"], geom_name=s["label"])
    for xyz, rgba, name in points:
        ball = trimesh.creation.icosphere(subdivisions=2, radius=0.02)
        ball.apply_translation(np.asarray(xyz, dtype=float))
        ball.visual = trimesh.visual.TextureVisuals(material=_material(rgba))
        scene.add_geometry(ball, node_name=name, geom_name=name)
    scene.apply_transform(Z_UP_TO_Y_UP)
    scene.metadata["wrenchplan"] = {"force_scale_m_per_N": scale, "up_axis": "world z drawn as glTF +Y"}
    return scene


def scene_glb(scene: trimesh.Scene) -> bytes:
    """The GLB bytes of a scene."""
    return scene.export(file_type="glb")
