"""Desired task wrench sets ``W_e^d`` (thesis 3.4, Fig. 3.2) built from task-file parameters.

All functions return absolute wrench vertices ``(N, n_e)`` applied by the tool, world frame.
"""

from __future__ import annotations

import itertools
from typing import Optional

import numpy as np

from ..contacts.base import tangent_basis
from ..spec.task_spec import WrenchSet, unique_rows


def simplex_set(nominal: np.ndarray, deltas: np.ndarray) -> WrenchSet:
    """``f_e* + conv{0, df_e^i}`` (3.4): vertices ``f_e*`` and ``f_e* + df_e^i``."""
    V = np.vstack([nominal, nominal + np.atleast_2d(deltas)])
    return WrenchSet(V, nominal, "simplex")


def vertex_set(vertices: np.ndarray, nominal: Optional[np.ndarray] = None) -> WrenchSet:
    """Explicit absolute vertices; ``f_e*`` given, or the vertices' mean."""
    V = unique_rows(vertices)  # a vertex listed twice must not pull the mean towards it
    return WrenchSet(V, V.mean(axis=0) if nominal is None else nominal, "vertices")


def box_set(nominal: np.ndarray, half_widths: np.ndarray) -> WrenchSet:
    """The box ``f_e* +/- half_widths``: its ``2^n_e`` corners."""
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=len(nominal))))
    return WrenchSet(nominal + signs * half_widths, nominal, "box")


def cone_set(nominal: np.ndarray, axis: np.ndarray, max_push: float, tangential: float, facets: int = 8) -> WrenchSet:
    """A push cone (thesis drilling sets): from ``f_e*`` to a ring at ``max_push`` along ``axis``.

    The ring polygon *circumscribes* the circle of radius ``tangential`` [N], so the set
    contains the round cone it stands for. Force space only (``n_e = 3``).
    """
    a = axis / np.linalg.norm(axis)
    T = tangent_basis(a)
    ang = 2.0 * np.pi * np.arange(facets) / facets
    r = tangential / np.cos(np.pi / facets)
    centre = nominal + (max_push - nominal @ a) * a
    ring = centre + r * (np.cos(ang)[:, None] * T[0] + np.sin(ang)[:, None] * T[1])
    return WrenchSet(np.vstack([nominal, ring]), nominal, "cone")


def sample_set(samples: np.ndarray, weights: Optional[np.ndarray] = None) -> WrenchSet:
    """Convex hull of wrench samples; ``f_e*`` is their weighted mean (thesis Sec. 3.2.2)."""
    from .polytope import convex_hull

    P = np.atleast_2d(samples)
    w = np.ones(len(P)) if weights is None else np.asarray(weights, dtype=float)
    nominal = (w[:, None] * P).sum(axis=0) / w.sum()
    hull = convex_hull(P)
    return WrenchSet(P[hull.vertices], nominal, "samples")


def degeneracy(vertices: np.ndarray) -> Optional[str]:
    """Why ``conv(vertices)`` is not full-dimensional, or ``None`` when it is."""
    V = np.atleast_2d(vertices)
    d = V.shape[1]
    if len(V) < d + 1:
        return f"needs at least {d + 1} points for a {d}-D set, got {len(V)}"
    s = np.linalg.svd(V - V.mean(axis=0), compute_uv=False)
    if s[-1] <= 1e-9 * max(s[0], 1.0):
        return f"points span only {int(np.sum(s > 1e-9 * max(s[0], 1.0)))} of {d} dimensions"
    return None
