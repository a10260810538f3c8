"""A plane support ``X_c = {x : n . (x - p) = 0}`` (a wall, a table top, a ceiling),
optionally a rectangle of it: ``u_bounds``/``v_bounds`` [m] along ``u_axis`` and
``v_axis = normal x u_axis``.

Task-file keys (``support:``): ``surface: plane``, ``point``, ``normal`` (inward, robot ->
surface), ``u_axis``, ``u_bounds``, ``v_bounds``; the support body (``body``, ``thickness``)
is a half-space behind the plane or a panel spanning the rectangle.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar, Optional, Tuple

import numpy as np

from ..arrays import readonly
from ..contacts.base import tangent_basis
from ..environment import DEFAULT_PANEL_THICKNESS, HalfSpace, Panel
from .base import Surface, vec


@dataclass(frozen=True)
class PlaneSurface(Surface):
    """A plane region.

    Attributes:
        point: a point of the plane [m].
        normal: unit normal pointing from the robot into the surface (made unit).
        u_axis: in-plane axis of the rectangular bounds (made orthogonal to ``normal`` and
            unit), or ``None``.
        u_bounds, v_bounds: ``(min, max)`` along ``u_axis`` and ``v_axis`` [m], or ``None``.
        v_axis: ``normal x u_axis`` (derived).
    """

    normal: np.ndarray = field()
    u_axis: Optional[np.ndarray] = None
    u_bounds: Optional[Tuple[float, float]] = None
    v_bounds: Optional[Tuple[float, float]] = None

    v_axis: Optional[np.ndarray] = field(default=None, init=False)

    kind: ClassVar[str] = "plane"
    keys: ClassVar[Tuple[str, ...]] = ("point", "normal", "u_axis", "u_bounds", "v_bounds")

    def __post_init__(self) -> None:
        super().__post_init__()
        for name in ("normal", "u_axis"):
            object.__setattr__(self, name, readonly(getattr(self, name)))
        # unit normal; u made orthogonal to it and unit
        object.__setattr__(self, "normal", readonly(self.normal / np.linalg.norm(self.normal)))
        if self.u_axis is not None:
            u = self.u_axis - (self.u_axis @ self.normal) * self.normal
            object.__setattr__(self, "u_axis", readonly(u / np.linalg.norm(u)))
            object.__setattr__(self, "v_axis", readonly(np.cross(self.normal, self.u_axis)))

    # ---------------------------------------------------------------- parsing and record
    @classmethod
    def from_section(cls, sec) -> "PlaneSurface":
        n = sec.array("normal", (3,), unit=True)
        u = sec.array("u_axis", (3,), unit=True) if sec.has("u_axis") else None
        if u is None and (sec.has("u_bounds") or sec.has("v_bounds")):
            raise sec.error("u_axis", "needed with u_bounds/v_bounds")
        if u is not None:
            u = u - (u @ n) * n
            if np.linalg.norm(u) < 1e-6:
                raise sec.error("u_axis", "must not be parallel to the normal")
            u /= np.linalg.norm(u)
        bounds = []
        for key in ("u_bounds", "v_bounds"):
            b = sec.array(key, (2,)) if sec.has(key) else None
            if b is not None and b[1] <= b[0]:
                raise sec.error(key, "must be [min, max] with min < max")
            bounds.append(None if b is None else (float(b[0]), float(b[1])))
        return cls(sec.array("point", (3,)), n, u, bounds[0], bounds[1])

    def to_record(self) -> dict:
        return {"kind": self.kind, "point": vec(self.point), "normal": vec(self.normal), "u_axis": vec(self.u_axis),
                "u_bounds": None if self.u_bounds is None else list(self.u_bounds),
                "v_bounds": None if self.v_bounds is None else list(self.v_bounds)}

    @classmethod
    def from_record(cls, record: dict) -> "PlaneSurface":
        def pair(b):
            return None if b is None else (float(b[0]), float(b[1]))
        u = record.get("u_axis")
        return cls(np.asarray(record["point"], dtype=float), np.asarray(record["normal"], dtype=float),
                   None if u is None else np.asarray(u, dtype=float),
                   pair(record.get("u_bounds")), pair(record.get("v_bounds")))

    # ---------------------------------------------------------------- geometry [m]
    def closest_point(self, p: np.ndarray) -> np.ndarray:
        """Projection of ``p`` on the plane, clipped to the bounds in ``(u, v)``."""
        n = self.normal
        x = p - ((p - self.point) @ n) * n
        if self.u_axis is not None:
            u, v = self.u_axis, self.v_axis
            r = x - self.point
            cu, cv = r @ u, r @ v
            if self.u_bounds is not None:
                cu = np.clip(cu, *self.u_bounds)
            if self.v_bounds is not None:
                cv = np.clip(cv, *self.v_bounds)
            x = self.point + cu * u + cv * v
        return x

    # ---------------------------------------------------------------- problem 3.33
    def equalities(self, p: np.ndarray) -> np.ndarray:
        """``n . (p - point) = 0`` [m] (one row)."""
        return np.array([(p - self.point) @ self.normal])

    def equality_jacobian(self, p: np.ndarray) -> np.ndarray:
        """``n^T`` (constant)."""
        return self.normal[None, :]

    def inequalities(self, p: np.ndarray) -> np.ndarray:
        """``u_min <= (p - point) . u <= u_max`` and the same along ``v`` [m], where bounded."""
        out = []
        r = p - self.point
        if self.u_bounds is not None:
            out += [self.u_bounds[0] - r @ self.u_axis, r @ self.u_axis - self.u_bounds[1]]
        if self.v_bounds is not None:
            out += [self.v_bounds[0] - r @ self.v_axis, r @ self.v_axis - self.v_bounds[1]]
        return np.array(out)

    # ---------------------------------------------------------------- the rest of the tool
    def side_plane(self) -> "PlaneSurface":
        return self

    def support_body(self, s):
        """A half-space behind the plane (default), a panel over the rectangle
        (``body: panel`` or a ``thickness`` [m]), or none; depth 0."""
        bounded = self.u_bounds is not None and self.v_bounds is not None
        body = s.string("body", "panel" if s.has("thickness") else "half_space", choices=("panel", "half_space", "none"))
        if s.has("radius"):
            raise s.error("radius", "is for a bar support; a plane has 'thickness'")
        if body == "panel":
            if not bounded:
                raise s.error("body", "a panel support needs u_axis, u_bounds and v_bounds (its extent)")
            thickness = s.number("thickness", DEFAULT_PANEL_THICKNESS, positive=True)
            return Panel(self.point, self.normal, self.u_axis, self.u_bounds, self.v_bounds, thickness, "support"), 0.0
        if s.has("thickness"):
            raise s.error("thickness", f"a {body} support has no thickness (use body: panel)")
        return (None if body == "none" else HalfSpace(self.point, self.normal, "support")), 0.0

    def drawing(self, contact_point: np.ndarray) -> dict:
        """The rectangle of the bounds, or 0.6 m around the contact point where unbounded."""
        cp = contact_point
        u, v = (self.u_axis, self.v_axis) if self.u_axis is not None else tangent_basis(self.normal)
        ub = self.u_bounds or (-0.3 + (cp - self.point) @ u, 0.3 + (cp - self.point) @ u)
        vb = self.v_bounds or (-0.3 + (cp - self.point) @ v, 0.3 + (cp - self.point) @ v)
        c = self.point + 0.5 * (ub[0] + ub[1]) * u + 0.5 * (vb[0] + vb[1]) * v
        return {"rectangle": (c, u, v, 0.5 * (ub[1] - ub[0]), 0.5 * (vb[1] - vb[0])), "label": "support surface X_c"}

    def describe(self) -> str:
        text = f"plane through {np.round(self.point, 4).tolist()} m, inward normal {np.round(self.normal, 4).tolist()}"
        if self.u_axis is not None:
            text += (f", u {self.u_bounds if self.u_bounds else '(unbounded)'} m along {np.round(self.u_axis, 4).tolist()}"
                     f", v {self.v_bounds if self.v_bounds else '(unbounded)'} m")
        return text
