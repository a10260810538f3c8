"""coal shapes for the environment bodies and the robot's fitted capsules.

coal conventions: ``Halfspace(n, d)`` is the solid ``n . x <= d``; ``Box`` takes full side
lengths; ``Capsule(r, L)`` and ``Cylinder(r, L)`` lie along their local z axis, centred.
"""

from __future__ import annotations

from typing import Tuple

import coal
import numpy as np
import pinocchio as pin

from ..environment import Box, Cylinder, HalfSpace, Obstacle, Panel
from .capsule_fit import CapsuleFit


def _z_to(axis: np.ndarray) -> np.ndarray:
    """A rotation whose z column is the unit vector ``axis``."""
    z = axis / np.linalg.norm(axis)
    e = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(e, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def environment_shape(body: Obstacle) -> Tuple[coal.CollisionGeometry, pin.SE3]:
    """The coal shape of an environment body and its pose in the world."""
    if isinstance(body, HalfSpace):
        n = np.asarray(body.normal)
        return coal.Halfspace(-n, float(-n @ body.point)), pin.SE3.Identity()
    if isinstance(body, Panel):
        body = body.box()
    if isinstance(body, Box):
        h = 2.0 * np.asarray(body.half_extents)
        return coal.Box(float(h[0]), float(h[1]), float(h[2])), pin.SE3(np.asarray(body.rotation), np.asarray(body.center))
    if isinstance(body, Cylinder):
        shape = (coal.Capsule if body.capped else coal.Cylinder)(float(body.radius), body.length)
        return shape, pin.SE3(_z_to(body.axis), 0.5 * (body.point + body.end))
    raise TypeError(f"unknown environment body {body!r}")


def capsule_shape(fit: CapsuleFit) -> Tuple[coal.CollisionGeometry, pin.SE3]:
    """The coal capsule (a sphere if the segment is a point) and its pose in the mesh frame."""
    mid = 0.5 * (fit.a + fit.b)
    if fit.length < 1e-9:
        return coal.Sphere(fit.radius), pin.SE3(np.eye(3), mid)
    return coal.Capsule(fit.radius, fit.length), pin.SE3(_z_to(fit.b - fit.a), mid)
