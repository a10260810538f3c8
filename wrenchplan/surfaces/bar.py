"""A bar support: ``X_c`` is the segment ``[point, end]`` (a bar, a pipe, a rung), the
hand's contact point on its axis.

Task-file keys (``support:``): ``surface: bar``, ``point``, ``end``; the support body is a
cylinder or capsule of ``radius`` [m] around the segment (``body``, ``radius``), whose
radius is also the depth the support tool reaches into it. A bar has no single normal
(``normal`` is ``None``): a contact that needs one gives ``contact.normal``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar, Optional, Tuple

import numpy as np

from ..arrays import readonly
from ..environment import DEFAULT_BAR_RADIUS, Cylinder
from .base import Surface, vec


@dataclass(frozen=True)
class BarSurface(Surface):
    """The segment from ``point`` to ``end`` [m] (non-zero length)."""

    end: np.ndarray = field()

    kind: ClassVar[str] = "bar"
    keys: ClassVar[Tuple[str, ...]] = ("point", "end")
    normal: ClassVar[Optional[np.ndarray]] = None

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "end", readonly(self.end))

    # ---------------------------------------------------------------- parsing and record
    @classmethod
    def from_section(cls, sec) -> "BarSurface":
        a, b = sec.array("point", (3,)), sec.array("end", (3,))
        if np.linalg.norm(b - a) < 1e-6:
            raise sec.error("end", "the bar must have a non-zero length")
        return cls(a, b)

    def to_record(self) -> dict:
        return {"kind": self.kind, "point": vec(self.point), "end": vec(self.end)}

    @classmethod
    def from_record(cls, record: dict) -> "BarSurface":
        return cls(np.asarray(record["point"], dtype=float), np.asarray(record["end"], dtype=float))

    # ---------------------------------------------------------------- geometry [m]
    def closest_point(self, p: np.ndarray) -> np.ndarray:
        """Projection of ``p`` on the segment's line, clipped to the segment."""
        a, b = self.point, self.end
        d = b - a
        t = np.clip((p - a) @ d / (d @ d), 0.0, 1.0)
        return a + t * d

    # ---------------------------------------------------------------- problem 3.33
    def equalities(self, p: np.ndarray) -> np.ndarray:
        """The two components [m] of ``p - point`` normal to the axis (on the line)."""
        d = (self.end - self.point) / np.linalg.norm(self.end - self.point)
        r = p - self.point
        perp = r - (r @ d) * d
        basis = np.linalg.svd(np.eye(3) - np.outer(d, d))[0][:, :2]
        return basis.T @ perp

    def equality_jacobian(self, p: np.ndarray) -> np.ndarray:
        """``B^T (I - d d^T)``, ``B`` the basis of :meth:`equalities` (constant)."""
        d = (self.end - self.point) / np.linalg.norm(self.end - self.point)
        return np.linalg.svd(np.eye(3) - np.outer(d, d))[0][:, :2].T @ (np.eye(3) - np.outer(d, d))

    def inequalities(self, p: np.ndarray) -> np.ndarray:
        """``0 <= t <= L`` [m], ``t`` the position of ``p`` along the axis, ``L`` the length."""
        L = np.linalg.norm(self.end - self.point)
        t = (p - self.point) @ (self.end - self.point) / L
        return np.array([-t, t - L])

    # ---------------------------------------------------------------- the rest of the tool
    def support_body(self, s):
        """A cylinder (default) or capsule of ``radius`` around the segment, or none; the
        depth is the radius (the hand holds the bar on its axis)."""
        body = s.string("body", "cylinder", choices=("cylinder", "capsule", "none"))
        if s.has("thickness"):
            raise s.error("thickness", "is for a plane support; a bar has 'radius'")
        radius = s.number("radius", DEFAULT_BAR_RADIUS, positive=True)
        if body == "none":
            return None, 0.0
        return Cylinder(self.point, self.end, radius, body == "capsule", "support"), radius

    def drawing(self, contact_point: np.ndarray) -> dict:
        return {"segment": np.vstack([self.point, self.end]), "label": "support bar X_c"}

    def describe(self) -> str:
        return (f"bar from {np.round(self.point, 4).tolist()} to {np.round(self.end, 4).tolist()} m "
                f"(length {float(np.linalg.norm(self.end - self.point)):.3g} m)")
