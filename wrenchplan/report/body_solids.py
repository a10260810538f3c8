"""The environment's solid bodies (support body, task object, obstacles) as triangle meshes and
one-line descriptions, for the configuration figures, the glTF scene and the body table.

Every shape of :mod:`wrenchplan.environment` is drawn as the solid the collision check uses
(:mod:`wrenchplan.collision.shapes`): a box (a panel is its box), a cylinder with flat ends or
a capsule; an infinite half-space is clipped to a finite slab (its face a square of
:data:`HALF_SPACE_HALF` [m] half-width around a reference point projected on the plane, or the
support surface's drawn rectangle, :data:`HALF_SPACE_DEPTH` [m] deep into the solid), and the
description says so. World frame, metres.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import numpy as np
import trimesh

from ..contacts.base import tangent_basis
from ..environment import Box, Cylinder, HalfSpace, Panel

HALF_SPACE_HALF = 0.5  # [m] half-width of the square a half-space is drawn on
HALF_SPACE_DEPTH = 0.05  # [m] depth of the slab a half-space is drawn as
OBSTACLE_COLOURS = ((0.75, 0.2, 0.2), (0.55, 0.25, 0.65), (0.85, 0.5, 0.1), (0.2, 0.55, 0.55), (0.45, 0.45, 0.2))
SUPPORT_RGBA = (0.55, 0.45, 0.3, 0.45)
TASK_RGBA = (0.4, 0.5, 0.65, 0.35)


@dataclass(frozen=True)
class BodySolid:
    """One body drawn: ``name`` (the environment's: ``support``, ``task``, an obstacle's),
    ``label`` (``support body``, ``task object``, ``obstacle: <name>``: the scene node and the
    legend entry), ``kind`` (``box``, ``panel``, ``half-space``, ``cylinder``, ``capsule``),
    ``vertices`` ``(V, 3)`` [m] and ``faces`` ``(F, 3)`` of the drawn solid, ``rgba`` (0-1)
    and ``description`` (size and pose, with units; how a half-space was clipped)."""

    name: str
    label: str
    kind: str
    vertices: np.ndarray
    faces: np.ndarray
    rgba: Tuple[float, float, float, float]
    description: str

    @property
    def triangles(self) -> np.ndarray:
        """``(F, 3, 3)`` world triangles [m]."""
        return self.vertices[self.faces]


def _v(x, digits: int = 3) -> str:
    return "[" + ", ".join(f"{float(a):.{digits}f}" for a in np.ravel(x)) + "]"


def _rpy(R: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw [rad] of ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (the task file's ``rpy``)."""
    return np.array([np.arctan2(R[2, 1], R[2, 2]), np.arcsin(np.clip(-R[2, 0], -1.0, 1.0)), np.arctan2(R[1, 0], R[0, 0])])


def _box_mesh(center, rotation, half) -> tuple:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = rotation, center
    m = trimesh.creation.box(extents=2.0 * np.asarray(half, float), transform=T)
    return np.asarray(m.vertices), np.asarray(m.faces)


def _box_text(b: Box) -> str:
    size = " x ".join(f"{2 * h:.3f}" for h in b.half_extents)
    R = np.asarray(b.rotation, float)
    pose = "axis-aligned" if np.allclose(R, np.eye(3)) else f"rpy {_v(_rpy(R))} rad"
    return f"centre {_v(b.center)} m, size {size} m, {pose}"


def solid(body, label: str, rgba, face: Optional[tuple] = None, around=None) -> BodySolid:
    """The :class:`BodySolid` of an environment ``body``. A half-space is drawn on ``face``
    ``(centre, u, v, half_u, half_v)`` when given, else on a square of :data:`HALF_SPACE_HALF`
    around ``around`` (default: the plane's point) projected on its plane."""
    rgba = tuple(float(c) for c in rgba)
    if isinstance(body, Panel):
        box = body.box()
        V, F = _box_mesh(box.center, box.rotation, box.half_extents)
        text = (f"front face through {_v(body.point)} m, normal {_v(body.normal)}, u {list(body.u_bounds)} m along "
                f"{_v(body.u_axis)}, v {list(body.v_bounds)} m, thickness {1e3 * body.thickness:.0f} mm")
        return BodySolid(body.name, label, "panel", V, F, rgba, text)
    if isinstance(body, Box):
        V, F = _box_mesh(body.center, body.rotation, body.half_extents)
        return BodySolid(body.name, label, "box", V, F, rgba, _box_text(body))
    if isinstance(body, Cylinder):
        kind = "capsule" if body.capped else "cylinder"
        if body.capped:
            m = trimesh.creation.capsule(height=body.length, radius=body.radius, count=[16, 16])
            z = body.axis
            e = np.array([1.0, 0, 0]) if abs(z[0]) < 0.9 else np.array([0, 1.0, 0])
            x = np.cross(e, z) / np.linalg.norm(np.cross(e, z))
            T = np.eye(4)
            T[:3, :3], T[:3, 3] = np.column_stack([x, np.cross(z, x), z]), 0.5 * (body.point + body.end)
            m.apply_transform(T)
        else:
            m = trimesh.creation.cylinder(radius=body.radius, segment=np.vstack([body.point, body.end]), sections=24)
        text = (f"axis {_v(body.point)} -> {_v(body.end)} m, radius {1e3 * body.radius:.0f} mm, "
                f"length {body.length:.3f} m")
        return BodySolid(body.name, label, kind, np.asarray(m.vertices), np.asarray(m.faces), rgba, text)
    if isinstance(body, HalfSpace):
        n = np.asarray(body.normal, float)
        if face is None:
            u, v = tangent_basis(n)
            ref = np.asarray(body.point if around is None else around, float)
            centre = ref - ((ref - body.point) @ n) * n
            face = (centre, u, v, HALF_SPACE_HALF, HALF_SPACE_HALF)
        c, u, v, hu, hv = (np.asarray(x, float) for x in face)
        R = np.column_stack([u, np.cross(n, u), n])
        V, F = _box_mesh(c + 0.5 * HALF_SPACE_DEPTH * n, R, [float(hu), float(hv), 0.5 * HALF_SPACE_DEPTH])
        text = (f"plane through {_v(body.point)} m, normal into the solid {_v(n)} (infinite; drawn as a "
                f"{2 * float(hu):.2f} m x {2 * float(hv):.2f} m x {1e3 * HALF_SPACE_DEPTH:.0f} mm slab)")
        return BodySolid(body.name, label, "half-space", V, F, rgba, text)
    raise TypeError(f"unknown environment body {body!r}")


def environment_solids(environment, support_face: Optional[tuple] = None, task_point=None) -> Sequence[BodySolid]:
    """Every body of ``environment`` (``None``: none) as a :class:`BodySolid`: the support body
    (a half-space on ``support_face``, the support surface's drawn rectangle), the task object
    (a half-space around ``task_point``, 0.3 m half-width as the drawn task wall) and each
    obstacle (a half-space around its own point), in :meth:`~wrenchplan.environment.Environment.bodies`
    order."""
    if environment is None:
        return ()
    out = []
    if environment.support is not None:
        out.append(solid(environment.support, "support body", SUPPORT_RGBA, face=support_face))
    if environment.task is not None:
        t = environment.task
        face = None
        if isinstance(t, HalfSpace) and task_point is not None:
            n = np.asarray(t.normal, float)
            u, v = tangent_basis(n)
            p = np.asarray(task_point, float)
            face = (p - ((p - t.point) @ n) * n, u, v, 0.3, 0.3)
        out.append(solid(t, "task object", TASK_RGBA, face=face))
    for i, ob in enumerate(environment.obstacles):
        rgb = OBSTACLE_COLOURS[i % len(OBSTACLE_COLOURS)]
        out.append(solid(ob, f"obstacle: {ob.name}", rgb + (0.45,)))
    return tuple(out)
