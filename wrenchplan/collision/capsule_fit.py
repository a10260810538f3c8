"""Capsules that contain a link's collision mesh: the simple shapes of the optimiser's rows.

A capsule is the segment ``a -> b`` swept by a ball of radius ``r``. For a fixed axis line
(unit direction ``w`` through the point ``c``) the smallest containing capsule of radius ``r``
is exact: a vertex ``p`` at axial coordinate ``s = w.p`` and radial distance ``rho`` lies
inside iff ``rho <= r`` and ``t_lo - h <= s <= t_hi + h`` with ``h = sqrt(r^2 - rho^2)``, so the
segment ``[t_lo, t_hi] = [max(s - h), min(s + h)]`` (flipped) is the shortest one. The volume
``pi r^2 L + 4/3 pi r^3`` is minimised over the axis, the offset and ``r`` with Nelder-Mead from
the first principal axis. Containment holds by construction for every vertex, hence for the convex
hull and the mesh; a padding (0.1 mm) covers round-off in the distance queries.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Tuple

import numpy as np

PADDING = 1e-4  # [m]


@dataclass(frozen=True)
class CapsuleFit:
    """A capsule in the mesh's own frame: segment ``a -> b`` [m], ``radius`` [m]."""

    a: np.ndarray
    b: np.ndarray
    radius: float

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.b - self.a))

    @property
    def volume(self) -> float:
        return float(np.pi * self.radius ** 2 * self.length + 4.0 / 3.0 * np.pi * self.radius ** 3)

    def distance_to_points(self, P: np.ndarray) -> np.ndarray:
        """Signed distance of each point of ``P`` (N, 3) to the capsule [m] (negative inside)."""
        d = self.b - self.a
        L2 = float(d @ d)
        t = np.zeros(len(P)) if L2 < 1e-18 else np.clip((P - self.a) @ d / L2, 0.0, 1.0)
        return np.linalg.norm(P - self.a - t[:, None] * d, axis=1) - self.radius


def _cross(a, b) -> np.ndarray:
    """``a x b`` for 3-vectors, the operations of ``np.cross`` in its order (the same bits)
    without its per-call overhead (the fit evaluates the volume ~10^4 times per robot)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _basis(w: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    e = (1.0, 0.0, 0.0) if abs(w[0]) < 0.9 else (0.0, 1.0, 0.0)
    e1 = _cross(w, e)
    e1 /= np.sqrt(e1 @ e1)
    return e1, _cross(w, e1)


def _capsule_for(x: np.ndarray, P: np.ndarray, frame: Tuple[np.ndarray, np.ndarray, np.ndarray]):
    """Capsule of parameters ``x = (alpha, beta, c1, c2, delta)`` in the principal frame."""
    R0 = np.column_stack(frame)
    alpha, beta, c1, c2, delta = x
    w = R0 @ np.array([np.sin(alpha) * np.cos(beta), np.sin(alpha) * np.sin(beta), np.cos(alpha)])
    e1, e2 = _basis(w)
    s = P @ w
    perp = P - s[:, None] * w[None, :]
    c = c1 * e1 + c2 * e2
    rho = np.linalg.norm(perp - c, axis=1)
    r = rho.max() + delta * delta
    h = np.sqrt(np.maximum(r * r - rho * rho, 0.0))
    t_a, t_b = float(np.max(s - h)), float(np.min(s + h))
    if t_a > t_b:  # segment from t_b to t_a
        t_a, t_b = t_b, t_a
    else:  # every vertex fits a ball of radius r centred anywhere in [t_a, t_b]
        t_a = t_b = 0.5 * (t_a + t_b)
    return c + t_a * w, c + t_b * w, r


def fit_capsule(vertices: np.ndarray) -> CapsuleFit:
    """The (near) smallest-volume capsule containing ``vertices`` (N, 3) [m], padded by 0.1 mm."""
    from scipy.optimize import minimize  # 0.15-0.3 s to import; not needed when the fits are cached

    P = np.atleast_2d(np.asarray(vertices, dtype=float))
    if len(P) < 3:  # one or two points (a degenerate mesh): the SVD below needs three rows
        P = np.vstack([P, np.repeat(P[-1:], 3 - len(P), axis=0)])
    center = 0.5 * (P.min(0) + P.max(0))
    Q = P - center
    _, _, Vt = np.linalg.svd(Q - Q.mean(0), full_matrices=False)
    frames = [(Vt[(k + 1) % 3], Vt[(k + 2) % 3], Vt[k]) for k in range(3)]

    def volume(x, frame):
        a, b, r = _capsule_for(x, Q, frame)
        return np.pi * r * r * np.linalg.norm(b - a) + 4.0 / 3.0 * np.pi * r ** 3

    # start along the first principal axis (best on every Panda link), and along the axis of the
    # smallest initial capsule when that is another one
    starts = sorted({0, int(np.argmin([volume(np.zeros(5), f) for f in frames]))})
    best = None
    for k in starts:
        res = minimize(volume, np.zeros(5), args=(frames[k],), method="Nelder-Mead",
                       options={"xatol": 1e-6, "fatol": 1e-10, "maxiter": 2000})
        if best is None or res.fun < best[0]:
            best = (res.fun, res.x, frames[k])
    a, b, r = _capsule_for(best[1], Q, best[2])
    return CapsuleFit(a + center, b + center, float(r + PADDING))


#: changes whenever :func:`fit_capsule` would give another capsule (invalidates the disk cache)
FIT_VERSION = "1"


def fit_tags() -> Tuple[str, ...]:
    import scipy

    return (f"capsule-fit {FIT_VERSION}", f"padding {PADDING!r}", f"numpy {np.__version__}", f"scipy {scipy.__version__}")


def _fit_arrays(V: np.ndarray):
    fit = fit_capsule(V)
    return fit.a, fit.b, fit.radius


@lru_cache(maxsize=256)
def _fit_cached(key: bytes, shape: Tuple[int, int]) -> CapsuleFit:
    from ..io.fit_cache import cached_fit

    a, b, r = cached_fit(np.frombuffer(key, dtype=float).reshape(shape), fit_tags(), _fit_arrays)
    return CapsuleFit(np.array(a), np.array(b), float(r))


def fit_capsule_cached(vertices: np.ndarray) -> CapsuleFit:
    """:func:`fit_capsule`, computed once per distinct vertex set in this process (the two arms
    of the dual Panda share their meshes) and kept on disk for the next process
    (:mod:`wrenchplan.io.fit_cache`: the same bits, about 1 s saved per process for the dual Panda)."""
    V = np.ascontiguousarray(vertices, dtype=float)
    return _fit_cached(V.tobytes(), V.shape)
