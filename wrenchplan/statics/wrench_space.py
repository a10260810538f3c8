"""Task-space wrench polytopes ``W_e^tau``, ``W_e^c``, ``W_e`` (thesis 3.21, 3.24, 3.26).

The maps are affine in ``f_e``; each set is returned as a bounded polytope, clipped to a
box around ``f_e*`` so that unbounded directions (a cone, an unconstrained axis) still give
finite meshes. ``bounded`` tells whether the clip box was touched.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from .polytope import Polytope, box_halfspaces, polytope_from_halfspaces, polytope_from_vertices
from ..contacts.base import ContactModel
from .response import TorqueBox, VertexResponse


@dataclass(frozen=True)
class WrenchPolytopes:
    """The sets of one analysis, each a :class:`~wrenchplan.statics.polytope.Polytope` in ``f_e``."""

    desired: Polytope
    torque: Polytope
    contact: Optional[Polytope]
    feasible: Polytope
    clip_lower: np.ndarray
    clip_upper: np.ndarray

    def touches_clip(self, poly: Polytope, tol: float = 1e-6) -> bool:
        """True when a vertex lies on the clip box: the set is unbounded or larger than it."""
        if poly.is_empty:
            return False
        span = self.clip_upper - self.clip_lower
        V = poly.vertices
        return bool(np.any(np.isclose(V, self.clip_lower, atol=tol * span) | np.isclose(V, self.clip_upper, atol=tol * span)))

    def coverage(self) -> float:
        """Fraction of the volume of ``W_e^d`` inside ``W_e`` (cone as inscribed pyramid)."""
        if self.desired.volume <= 0:
            return float("nan")
        inside = self.desired.intersect(self.feasible)
        return float(inside.volume / self.desired.volume)


def torque_halfspaces(tau_a0, B_tau, f_e0, tau_min, tau_max, margin=0.0):
    """``A f_e <= b`` of ``tau_min + m <= tau_a* + B_tau (f_e - f_e*) <= tau_max - m`` (3.21)."""
    A = np.vstack([B_tau, -B_tau])
    c = tau_a0 - B_tau @ f_e0
    b = np.concatenate([tau_max - margin - c, c - (tau_min + margin)])
    return A, b


def mapped_contact_halfspaces(f_c0, B_c, f_e0, contact: ContactModel, margin=0.0):
    """``A f_e <= b`` of ``f_c* + B_c (f_e - f_e*) in W_c`` (3.24), cone as pyramid."""
    Ac, bc = contact.halfspaces(margin)
    c = f_c0 - B_c @ f_e0
    return Ac @ B_c, bc - Ac @ c


def clip_box(desired_vertices: np.ndarray, nominal: np.ndarray, factor: float = 4.0, floor: float = 50.0):
    """Box around ``f_e*`` of half-width ``max(factor * extent of W_e^d, floor)`` [N]."""
    extent = np.abs(desired_vertices - nominal).max(axis=0)
    half = np.maximum(factor * extent.max(), floor)
    return nominal - half, nominal + half


def wrench_polytopes(
    desired_vertices: np.ndarray,
    response: VertexResponse,
    box: TorqueBox,
    contact: Optional[ContactModel] = None,
    clip: Optional[tuple] = None,
) -> WrenchPolytopes:
    """All task-space sets at one state (without margins: the physical sets): ``W_e^d``,
    ``W_e^tau`` (3.21), ``W_e^c`` (3.24, when the response has a contact part), ``W_e`` (3.26)."""
    nominal = response.f_e0
    lo, hi = clip if clip is not None else clip_box(desired_vertices, nominal)
    Ab, bb = box_halfspaces(lo, hi)
    At, bt = torque_halfspaces(response.tau_a0, response.B_tau, nominal, box.tau_min, box.tau_max)
    desired = polytope_from_vertices(desired_vertices, "W_e_d")
    hints = (desired.interior, nominal)  # inside W_e whenever the plan is feasible
    torque = polytope_from_halfspaces(np.vstack([At, Ab]), np.concatenate([bt, bb]), "W_e_tau", hints)
    if contact is None or not response.with_contact:
        feasible = polytope_from_halfspaces(torque.A, torque.b, "W_e", hints)
        return WrenchPolytopes(desired, torque, None, feasible, lo, hi)
    Ac, bc = mapped_contact_halfspaces(response.f_c0, response.B_c, nominal, contact)
    cont = polytope_from_halfspaces(np.vstack([Ac, Ab]), np.concatenate([bc, bb]), "W_e_c", hints)
    feasible = polytope_from_halfspaces(np.vstack([At, Ac, Ab]), np.concatenate([bt, bc, bb]), "W_e",
                                        (*hints, torque.interior, cont.interior))
    return WrenchPolytopes(desired, torque, cont, feasible, lo, hi)


def section(poly: Polytope, fixed: np.ndarray, values: np.ndarray, name: str) -> Polytope:
    """The slice ``{x in poly : x[fixed] = values}`` in the remaining coordinates.

    For 6D wrench sets: the force section (moments at ``f_e*``) and the moment section.
    """
    keep = np.setdiff1d(np.arange(poly.dim), fixed)
    b = poly.b - poly.A[:, fixed] @ values
    return polytope_from_halfspaces(poly.A[:, keep], b, name)
