"""Supporting surfaces ``X_c``: closest point and distance (thesis 3.33b ``xi_c in X_c``)."""

from __future__ import annotations

import numpy as np

from .task_spec import Surface


def closest_point(surface: Surface, p: np.ndarray) -> np.ndarray:
    """Point of ``X_c`` nearest to ``p`` [m] (plane region: projection clipped to its bounds)."""
    if surface.kind == "bar":
        a, b = surface.point, surface.end
        d = b - a
        t = np.clip((p - a) @ d / (d @ d), 0.0, 1.0)
        return a + t * d
    n = surface.normal
    x = p - ((p - surface.point) @ n) * n
    if surface.u_axis is not None:
        u, v = surface.u_axis, surface.v_axis
        r = x - surface.point
        cu, cv = r @ u, r @ v
        if surface.u_bounds is not None:
            cu = np.clip(cu, *surface.u_bounds)
        if surface.v_bounds is not None:
            cv = np.clip(cv, *surface.v_bounds)
        x = surface.point + cu * u + cv * v
    return x


def surface_error(surface: Surface, p: np.ndarray) -> float:
    """Distance from ``p`` to ``X_c`` [m]."""
    return float(np.linalg.norm(p - closest_point(surface, p)))
