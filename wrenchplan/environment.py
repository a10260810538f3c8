"""The robot's surroundings as solid bodies: the support body, the task object, obstacles.

The thesis treats the supporting surface ``X_c`` only as a contact set (3.33b); for collision
checks (issue 12) it is also a *body*: a plane support is a wall (a half-space, or a finite
panel with a thickness), a bar support is a cylinder of a radius around its segment. The task
object is an optional plane through the task point (or a panel), and further obstacles
(half-spaces, panels, boxes, cylinders, capsules) describe the platform's surroundings.

Conventions: world frame, metres. A plane's ``normal`` points *from the robot into the solid*
(the same direction as the inward contact normal ``n_c`` of docs/method.md), so the solid is
``{x : normal . (x - point) >= 0}``. Every shape is convex; :func:`signed_distance_point`
gives the exact signed distance of a point (negative inside), used by the tests as an
independent reference for the collision library.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional, Tuple, Union

import numpy as np

from .arrays import readonly

DEFAULT_PANEL_THICKNESS = 0.05  # [m] a panel (support.body: panel) without a thickness
DEFAULT_BAR_RADIUS = 0.02  # [m] a bar support: a 2 cm radius cylinder around its segment


@dataclass(frozen=True)
class HalfSpace:
    """The solid ``{x : normal . (x - point) >= 0}`` (an infinite wall) [m]."""

    point: np.ndarray
    normal: np.ndarray
    name: str = "half_space"

    def __post_init__(self) -> None:
        object.__setattr__(self, "point", readonly(self.point))
        object.__setattr__(self, "normal", readonly(_unit(self.normal)))


@dataclass(frozen=True)
class Box:
    """A box: ``center`` [m], ``rotation`` (columns = box axes in the world), ``half_extents`` [m]."""

    center: np.ndarray
    rotation: np.ndarray
    half_extents: np.ndarray
    name: str = "box"

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", readonly(self.center))
        object.__setattr__(self, "rotation", readonly(self.rotation))
        object.__setattr__(self, "half_extents", readonly(self.half_extents))
        if np.any(self.half_extents <= 0):
            raise ValueError(f"box '{self.name}': half extents must be > 0, got {self.half_extents}")


@dataclass(frozen=True)
class Panel:
    """A finite wall: the rectangle ``point + a u + b v`` (``a in u_bounds``, ``b in v_bounds``,
    ``v = normal x u_axis``) on its front face, ``thickness`` [m] deep along ``normal``."""

    point: np.ndarray
    normal: np.ndarray
    u_axis: np.ndarray
    u_bounds: Tuple[float, float]
    v_bounds: Tuple[float, float]
    thickness: float = DEFAULT_PANEL_THICKNESS
    name: str = "panel"

    def __post_init__(self) -> None:
        n = _unit(self.normal)
        u = np.asarray(self.u_axis, dtype=float)
        u = _unit(u - (u @ n) * n)
        object.__setattr__(self, "point", readonly(self.point))
        object.__setattr__(self, "normal", readonly(n))
        object.__setattr__(self, "u_axis", readonly(u))
        if self.thickness <= 0 or self.u_bounds[1] <= self.u_bounds[0] or self.v_bounds[1] <= self.v_bounds[0]:
            raise ValueError(f"panel '{self.name}': thickness and bound widths must be > 0")

    def box(self) -> Box:
        """The panel as a :class:`Box` (axes ``u, v, normal``)."""
        n, u = self.normal, self.u_axis
        v = np.cross(n, u)
        cu, cv = 0.5 * sum(self.u_bounds), 0.5 * sum(self.v_bounds)
        center = self.point + cu * u + cv * v + 0.5 * self.thickness * n
        half = [0.5 * (self.u_bounds[1] - self.u_bounds[0]), 0.5 * (self.v_bounds[1] - self.v_bounds[0]), 0.5 * self.thickness]
        return Box(center, np.column_stack([u, v, n]), np.array(half), self.name)


@dataclass(frozen=True)
class Cylinder:
    """A solid cylinder (``capped=False``: flat ends) or capsule (``capped=True``: the segment
    ``point -> end`` swept by a ball) of ``radius`` [m]."""

    point: np.ndarray
    end: np.ndarray
    radius: float
    capped: bool = False
    name: str = "cylinder"

    def __post_init__(self) -> None:
        object.__setattr__(self, "point", readonly(self.point))
        object.__setattr__(self, "end", readonly(self.end))
        if self.radius <= 0 or np.linalg.norm(self.end - self.point) < 1e-9:
            raise ValueError(f"cylinder '{self.name}': radius and length must be > 0")

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.end - self.point))

    @property
    def axis(self) -> np.ndarray:
        return (self.end - self.point) / self.length


Obstacle = Union[HalfSpace, Box, Panel, Cylinder]


@dataclass(frozen=True)
class Environment:
    """Everything the robot may hit besides itself.

    Attributes:
        support: the support body (the support tool's links may touch it), or ``None``.
        task: the task object (the task tool's links may touch it), or ``None``.
        obstacles: further bodies nothing may touch.
        support_contact_depth: how deep the support tool frame lies inside the support body
            by construction [m]: 0 for a wall (the contact point is on its face), the radius
            for a bar (the contact point is on the bar's axis).
    """

    support: Optional[Obstacle] = None
    task: Optional[Obstacle] = None
    obstacles: Tuple[Obstacle, ...] = field(default_factory=tuple)
    support_contact_depth: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        names = [o.name for o in self.bodies()]
        if len(set(names)) != len(names):
            raise ValueError(f"environment body names must be unique, got {names}")

    def bodies(self) -> Tuple[Obstacle, ...]:
        """Support, task object and obstacles that are present, in that order."""
        return tuple(b for b in (self.support, self.task) if b is not None) + self.obstacles


def signed_distance_point(body: Obstacle, x: np.ndarray) -> float:
    """Exact signed distance [m] from the point ``x`` to ``body`` (negative inside)."""
    x = np.asarray(x, dtype=float)
    if isinstance(body, HalfSpace):
        return float(-(body.normal @ (x - body.point)))
    if isinstance(body, Panel):
        body = body.box()
    if isinstance(body, Box):
        local = body.rotation.T @ (x - body.center)
        q = np.abs(local) - body.half_extents
        outside = np.linalg.norm(np.maximum(q, 0.0))
        return float(outside + min(q.max(), 0.0))
    a, axis, length = body.point, body.axis, body.length
    t = (x - a) @ axis
    radial = np.linalg.norm(x - a - t * axis)
    if body.capped:
        tc = np.clip(t, 0.0, length)
        return float(np.linalg.norm(x - a - tc * axis) - body.radius)
    dr, da = radial - body.radius, max(-t, t - length)
    return float(np.hypot(max(dr, 0.0), max(da, 0.0)) + min(max(dr, da), 0.0))


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    n = np.linalg.norm(v)
    if n < 1e-12:
        raise ValueError("a direction must be non-zero")
    return v / n
