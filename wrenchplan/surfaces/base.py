"""The supporting surface ``X_c`` of the support hand (thesis 3.33b ``xi_c in X_c``).

One subclass per surface kind (:mod:`.plane`, :mod:`.bar`), registered in
:data:`wrenchplan.surfaces.SURFACE_KINDS`; every other module asks the surface, never the
kind's name. A kind provides: its task-file keys and parser (``support:``), the closest
point and distance [m], the equality rows of ``xi_c in X_c`` and their Jacobian and the
bound inequalities of the configuration problem (3.33), the plane whose solid side the
robot must not start in (input sanity), its drawing and description for the report, the
solid body the collision check uses, and a record (``to_record`` / ``from_record``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Optional, Tuple

import numpy as np

from ..arrays import readonly


@dataclass(frozen=True)
class Surface:
    """Base of every surface kind.

    Attributes:
        point: the kind's reference point of ``X_c`` (a point of the plane, the start of the
            segment) [m], world frame.
        kind: the kind's name in task files (``support.surface``; class attribute).
        keys: the task-file keys of ``support:`` the kind reads, besides ``surface``
            (class attribute).
        normal: the inward unit normal ``n_c`` (robot -> surface) where the kind has one
            normal (a plane; the default of ``contact.normal``), else ``None``.
    """

    point: np.ndarray

    kind: ClassVar[str] = ""
    keys: ClassVar[Tuple[str, ...]] = ("point",)
    normal: ClassVar[Optional[np.ndarray]] = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "point", readonly(self.point))

    # ---------------------------------------------------------------- parsing and record
    @classmethod
    def from_section(cls, sec) -> "Surface":
        """Build from the task file's ``support:`` section (a :class:`wrenchplan.io.schema.Section`;
        its keys are already checked against :attr:`keys`)."""
        raise NotImplementedError

    def to_record(self) -> dict:
        """The surface as plain JSON values (``kind`` and the constructor's fields)."""
        raise NotImplementedError

    @classmethod
    def from_record(cls, record: dict) -> "Surface":
        """The inverse of :meth:`to_record`."""
        raise NotImplementedError

    # ---------------------------------------------------------------- geometry [m]
    def closest_point(self, p: np.ndarray) -> np.ndarray:
        """Point of ``X_c`` nearest to ``p`` [m]."""
        raise NotImplementedError

    def distance(self, p: np.ndarray) -> float:
        """Distance from ``p`` to ``X_c`` [m]."""
        return float(np.linalg.norm(p - self.closest_point(p)))

    # ---------------------------------------------------------------- problem 3.33
    def equalities(self, p: np.ndarray) -> np.ndarray:
        """``xi_c in X_c`` as rows ``= 0`` [m] of the contact point ``p`` (the directions
        normal to ``X_c``; the configuration problem scales them to [mm])."""
        raise NotImplementedError

    def equality_jacobian(self, p: np.ndarray) -> np.ndarray:
        """``d equalities / d p`` at the contact point ``p``, ``(k, 3)`` [-] (for the
        Gauss-Newton polish of 3.33's equalities)."""
        raise NotImplementedError

    def inequalities(self, p: np.ndarray) -> np.ndarray:
        """The bounds of ``X_c`` within its equality manifold as values ``<= 0`` [m]
        (empty when unbounded)."""
        raise NotImplementedError

    # ---------------------------------------------------------------- the rest of the tool
    def side_plane(self) -> Optional[object]:
        """A plane (``point``, ``normal``, optional ``u_axis``, ``u_bounds``, ``v_bounds``)
        whose solid side ``n . (x - p) >= 0`` the robot's anchors must stay out of, or ``None``
        (a kind with no such side)."""
        return None

    def support_body(self, sec) -> Tuple[Optional[object], float]:
        """The solid body of the support for the collision check (a
        :mod:`wrenchplan.environment` body, or ``None``) and the depth [m] the support
        tool may reach into it, from ``support.body``/``thickness``/``radius`` of ``sec``."""
        raise NotImplementedError

    def drawing(self, contact_point: np.ndarray) -> dict:
        """What the report draws: ``{"rectangle": (centre, u, v, half_u, half_v)}`` or
        ``{"segment": (2, 3) array}`` [m], with a ``label``."""
        raise NotImplementedError

    def describe(self) -> str:
        """One line for reports and tables."""
        raise NotImplementedError


def vec(a) -> list:
    """A 3-vector as a JSON list (``None`` stays ``None``)."""
    return None if a is None else [float(x) for x in a]
