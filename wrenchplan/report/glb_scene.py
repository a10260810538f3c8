"""A glTF (GLB) scene of a plan: the robot in ``q*`` and in the unoptimised state, the bodies
(support body, task object, obstacles), the closest robot-body pair, and the wrench polytopes
drawn at the task frame, for any glTF viewer.

The scene root's children are group nodes, one per layer (:data:`GROUPS`: ``robot q*``,
``robot unoptimized``, ``polytopes``, ``bodies``, ``closest pair``, ``markers``), each mesh
node under one group with a readable name (``obstacle: shelf``, ``W_e (1 N = 0.002 m)``).

A wrench ``f`` of a set is drawn at ``p_e + scale * f`` (``p_e``: task frame origin,
``scale`` in [m/N]), so the origin of the force space sits on the tool and ``f_e*`` is the
offset of the cross. The world is Z-up; the scene root turns it into glTF's Y-up.
"""

from __future__ import annotations

from typing import Dict, Optional, Sequence

import numpy as np
import trimesh

from ..palette import COLOURS
from ..statics.polytope import Polytope
from ..io.robot_geometry import RobotGeometry, skeleton, world_mesh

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


GROUPS = ("robot q*", "robot unoptimized", "polytopes", "bodies", "closest pair", "markers")
UNOPTIMIZED_ALPHA = 0.35  # the unoptimised state's robot is translucent


def _add(scene: trimesh.Scene, group: str, mesh: trimesh.Trimesh, name: str) -> None:
    """``mesh`` as the node ``name`` under the group node ``group`` (made on first use)."""
    if group not in scene.graph.nodes:
        scene.graph.update(frame_from=scene.graph.base_frame, frame_to=group)
    scene.add_geometry(mesh, node_name=name, geom_name=name, parent_node_name=group)


def _add_robot(scene, geo: RobotGeometry, q: np.ndarray, group: str, prefix: str, alpha: float) -> None:
    """The robot's triangles at ``q`` (node ``{prefix}robot...``) and the skeleton of its bare links."""
    V, F = world_mesh(geo, q)
    if len(F):
        robot = trimesh.Trimesh(vertices=V, faces=F, process=False)
        robot.visual = trimesh.visual.TextureVisuals(material=_material((0.85, 0.85, 0.87, alpha)))
        _add(scene, group, robot, "robot" if not prefix else f"robot {prefix.strip()} (meshes)")
    # links without visual geometry (an elastic base chain, a mast): a tube per joint-to-joint
    # segment and a ball per joint, so the scene shows every link of the robot
    segs, joints = skeleton(geo, q, bare_only=True)
    for i, (a, b) in enumerate(segs):
        if np.linalg.norm(b - a) > 1e-6:
            tube = trimesh.creation.cylinder(radius=0.015, segment=np.vstack([a, b]), sections=12)
            tube.visual = trimesh.visual.TextureVisuals(material=_material((0.6, 0.6, 0.6, alpha)))
            _add(scene, group, tube, f"{prefix}link_{i}")
    for i, p in enumerate(joints):
        ball = trimesh.creation.icosphere(subdivisions=1, radius=0.025)
        ball.apply_translation(p)
        ball.visual = trimesh.visual.TextureVisuals(material=_material((0.45, 0.45, 0.45, alpha)))
        _add(scene, group, ball, f"{prefix}joint_{i}")


def _ball(xyz, radius: float, rgba) -> trimesh.Trimesh:
    ball = trimesh.creation.icosphere(subdivisions=2, radius=radius)
    ball.apply_translation(np.asarray(xyz, dtype=float))
    ball.visual = trimesh.visual.TextureVisuals(material=_material(rgba))
    return ball


def build_scene(geo: RobotGeometry, q: np.ndarray, polytopes: Dict[str, Polytope], task_point: np.ndarray,
                scale: float, surfaces: Sequence[dict] = (), points: Sequence[tuple] = (), bodies: Sequence = (),
                q_unoptimized: Optional[np.ndarray] = None, closest: Optional[tuple] = None) -> trimesh.Scene:
    """The scene, one group node per layer (:data:`GROUPS`), every mesh node named:

    * ``robot q*``: robot triangles at ``q`` (grey, node ``robot``), a skeleton (``link_i``
      tubes, ``joint_i`` balls) for the bodies without meshes;
    * ``robot unoptimized``: the same at ``q_unoptimized`` (translucent; ``unoptimized link_i``, ...);
    * ``polytopes``: 3D ``polytopes`` (``COLOURS``) at ``task_point + scale * f``;
    * ``bodies``: the solids ``bodies`` (:class:`~wrenchplan.report.body_solids.BodySolid`,
      node = its label, e.g. ``obstacle: shelf``) and the drawn ``surfaces`` (``corners`` or
      ``segment``, ``colour``, ``label``);
    * ``closest pair``: ``closest`` = ``(point on the robot, point on the body, robot link,
      body label, distance [m])``, a thin segment between the witness points (node
      ``closest pair: <link> / <body> (<d> mm)``) and a small sphere on each (``witness point on <link>``, ...);
    * ``markers``: small spheres at ``points`` ``(xyz, rgba, name)``.
    """
    scene = trimesh.Scene()
    _add_robot(scene, geo, q, "robot q*", "", 1.0)
    if q_unoptimized is not None:
        _add_robot(scene, geo, np.asarray(q_unoptimized, float), "robot unoptimized", "unoptimized ", UNOPTIMIZED_ALPHA)
    for key, poly in polytopes.items():
        if poly is None or poly.is_empty or poly.dim != 3 or len(poly.faces) == 0:
            continue
        rgba = COLOURS.get(key.split(":")[0], (128, 128, 128, 160))
        name = f"{key.replace(':', '_')} (1 N = {scale:g} m)"
        _add(scene, "polytopes", _mesh(task_point + scale * poly.vertices, poly.faces, rgba), name)
    for b in bodies:
        _add(scene, "bodies", _mesh(b.vertices, b.faces, b.rgba), b.label)
    for s in surfaces:
        rgba = tuple(np.asarray(s["colour"], dtype=float))
        if "corners" in s:
            C = np.asarray(s["corners"], dtype=float)
            _add(scene, "bodies", _mesh(C, np.array([[0, 1, 2], [0, 2, 3]]), rgba), s["label"])
        else:
            bar = trimesh.creation.cylinder(radius=0.02, segment=np.asarray(s["segment"], dtype=float), sections=16)
            bar.visual = trimesh.visual.TextureVisuals(material=_material(rgba))
            _add(scene, "bodies", bar, s["label"])
    if closest is not None:
        pa, pb, link, body, d = closest
        pa, pb = np.asarray(pa, float), np.asarray(pb, float)
        red = (0.8, 0.0, 0.0, 1.0)
        if np.linalg.norm(pb - pa) > 1e-6:
            seg = trimesh.creation.cylinder(radius=0.003, segment=np.vstack([pa, pb]), sections=8)
            seg.visual = trimesh.visual.TextureVisuals(material=_material(red))
            _add(scene, "closest pair", seg, f"closest pair: {link} / {body} ({1e3 * d:.1f} mm)")
        _add(scene, "closest pair", _ball(pa, 0.008, red), f"witness point on {link}")
        _add(scene, "closest pair", _ball(pb, 0.008, red), f"witness point on {body}")
    for xyz, rgba, name in points:
        _add(scene, "markers", _ball(xyz, 0.02, rgba), name)
    scene.apply_transform(Z_UP_TO_Y_UP)  # on every group node: the root's children
    scene.metadata["wrenchplan"] = {"force_scale_m_per_N": scale, "up_axis": "world z drawn as glTF +Y",
                                    "groups": [g for g in GROUPS if g in scene.graph.nodes]}
    return scene


def scene_glb(scene: trimesh.Scene) -> bytes:
    """The GLB bytes of a scene."""
    return scene.export(file_type="glb")
