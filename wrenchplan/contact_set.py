"""The contact wrench set ``W_c`` (thesis 3.5, 3.6): exact slacks and polytope forms.

Forces are applied by the support hand on the surface; ``n_c`` is the inward normal, so a
pushing contact has ``f_c . n_c >= 0``.
"""

from __future__ import annotations

from typing import List, Tuple

import numpy as np

from .task_spec import ContactSpec

AXES6 = ("fx", "fy", "fz", "mx", "my", "mz")


def tangent_basis(n: np.ndarray) -> np.ndarray:
    """``(2, 3)`` orthonormal tangent directions ``t1, t2`` with ``t1 x t2 = n``."""
    n = n / np.linalg.norm(n)
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = np.cross(n, helper)
    t1 /= np.linalg.norm(t1)
    return np.vstack([t1, np.cross(n, t1)])


def contact_bounds(contact: ContactSpec) -> np.ndarray:
    """Box half-widths ``(rows,)`` of the bilateral set: ``alpha`` [N], ``alpha_moment`` [N m]."""
    return np.array([contact.alpha] * 3 + [contact.alpha_moment] * (contact.rows - 3))


def contact_constraint_names(contact: ContactSpec) -> List[str]:
    if contact.type == "friction":
        return ["friction cone"]
    names = []
    for axis in AXES6[: contact.rows]:
        names += [f"f_c[{axis}] upper", f"f_c[{axis}] lower"]
    return names


def contact_slacks(f_c: np.ndarray, contact: ContactSpec, margin: float = 0.0) -> np.ndarray:
    """Exact slacks ``(N, m)`` of the ``(N, rows)`` contact wrenches, in [N] ([N m] for moments).

    Bilateral: ``alpha - margin -/+ f_c,j`` for each component. Friction (exact cone):
    ``mu (f_c . n_c) - |f_c - (f_c . n_c) n_c| - margin``.
    """
    f_c = np.atleast_2d(f_c)
    if contact.type == "friction":
        n = contact.normal
        fn = f_c[:, :3] @ n
        ft = np.linalg.norm(f_c[:, :3] - np.outer(fn, n), axis=1)
        return (contact.mu * fn - ft - margin)[:, None]
    bound = contact_bounds(contact) - margin
    out = np.empty((len(f_c), 2 * contact.rows))
    out[:, 0::2] = bound - f_c
    out[:, 1::2] = bound + f_c
    return out


def contact_slack_gradient_norms(B_c: np.ndarray, contact: ContactSpec) -> np.ndarray:
    """Bound on ``|d slack / d f_e|`` of each contact constraint, for the ball margin (3.25)."""
    if contact.type == "friction":
        n = contact.normal
        P = np.eye(3) - np.outer(n, n)
        return np.array([contact.mu * np.linalg.norm(B_c[:3].T @ n) + np.linalg.norm(P @ B_c[:3], 2)])
    return np.repeat(np.linalg.norm(B_c, axis=1), 2)


def contact_halfspaces(contact: ContactSpec, margin: float = 0.0) -> Tuple[np.ndarray, np.ndarray]:
    """``A_c f_c <= b_c``: the box, or the *inscribed* friction pyramid with
    ``pyramid_facets`` facets (an inner, i.e. safe, approximation of the cone)."""
    if contact.type == "friction":
        n = contact.normal
        T = tangent_basis(n)
        k = contact.pyramid_facets
        angles = 2.0 * np.pi * (np.arange(k) + 0.5) / k
        U = np.cos(angles)[:, None] * T[0] + np.sin(angles)[:, None] * T[1]
        # edge of the inscribed k-gon at apothem mu cos(pi/k) f_n
        A = U - contact.mu * np.cos(np.pi / k) * n
        return A, np.full(k, -margin)
    bound = contact_bounds(contact) - margin
    rows = contact.rows
    return np.vstack([np.eye(rows), -np.eye(rows)]), np.concatenate([bound, bound])
