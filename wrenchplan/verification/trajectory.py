"""Task wrenches to exert: points on the surface of ``W_e^d`` and desired-force trajectories.

* :func:`surface_samples` — seeded random points on the boundary of ``W_e^d`` (random
  convex combinations of the vertices of a hull facet, facets drawn by area) for the
  nonlinear static check.
* :func:`vertex_tour` — the force-tracking experiment of thesis Sec. 3.7 (Figs. 3.21, 3.27):
  from ``f_e*`` visit every vertex of ``W_e^d`` in turn with linear ramps and holds, and
  return to ``f_e*``. Every ramp joins two points of the convex set, so the whole
  trajectory stays inside ``W_e^d``.
* :func:`drilling_ramp` — the drilling experiment (Sec. 3.7.2, Figs. 3.23, 3.29): a linear
  ramp from ``f_e*`` along the push direction to the largest push inside ``W_e^d``, a hold
  at that saturation, and a ramp back.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

import numpy as np

from ..arrays import readonly
from ..statics.polytope import convex_hull


@dataclass(frozen=True)
class WrenchTrajectory:
    """Piecewise-linear desired wrench ``f_e^d(t)`` through knots.

    Attributes:
        times: ``(K,)`` increasing knot times [s], starting at 0.
        wrenches: ``(K, n_e)`` absolute wrenches at the knots [N] / [N m].
        labels: ``(K,)`` what each knot is (``"nominal"``, ``"vertex 3"``, ``"max push"``).
    """

    times: np.ndarray
    wrenches: np.ndarray
    labels: Tuple[str, ...]

    def __post_init__(self) -> None:
        for name in ("times", "wrenches"):
            object.__setattr__(self, name, readonly(getattr(self, name)))

    @property
    def duration(self) -> float:
        return float(self.times[-1])

    def sample(self, t: np.ndarray) -> np.ndarray:
        """``(len(t), n_e)`` desired wrenches at times ``t`` [s] (held after the end)."""
        t = np.asarray(t, dtype=float)
        return np.column_stack([np.interp(t, self.times, w) for w in self.wrenches.T])

    def then(self, other: "WrenchTrajectory") -> "WrenchTrajectory":
        """This trajectory followed by ``other`` (whose first knot repeats this one's last)."""
        t = np.concatenate([self.times, self.duration + other.times[1:]])
        return WrenchTrajectory(t, np.vstack([self.wrenches, other.wrenches[1:]]), self.labels + other.labels[1:])


def distinct_vertices(vertices: np.ndarray, nominal: np.ndarray, tol: float = 1e-9):
    """Vertices of ``W_e^d`` other than ``f_e*`` and without repeats, with their indices."""
    keep, out = [], []
    for i, v in enumerate(np.atleast_2d(vertices)):
        if np.linalg.norm(v - nominal) <= tol or any(np.linalg.norm(v - w) <= tol for w in out):
            continue
        keep.append(i)
        out.append(v)
    return np.array(out).reshape(-1, len(nominal)), keep


def vertex_tour(vertices: np.ndarray, nominal: np.ndarray, ramp: float = 1.0, hold: float = 0.5,
                settle: float = 0.5) -> WrenchTrajectory:
    """``f_e*`` (held ``settle`` [s]) -> vertex 1 -> ... -> vertex N -> ``f_e*``: each leg a
    ``ramp`` [s] linear ramp followed by a ``hold`` [s] hold."""
    V, idx = distinct_vertices(vertices, nominal)
    times, wr, labels = [0.0, settle], [nominal, nominal], ["nominal", "nominal"]
    t = settle
    for i, v in zip(idx + [None], list(V) + [nominal]):
        name = "nominal" if i is None else f"vertex {i}"
        t += ramp
        times.append(t), wr.append(v), labels.append(name)
        t += hold
        times.append(t), wr.append(v), labels.append(name)
    return WrenchTrajectory(np.array(times), np.array(wr), tuple(labels))


def push_direction(vertices: np.ndarray, nominal: np.ndarray) -> np.ndarray:
    """Unit push direction: along ``f_e*`` (its force part), else toward the farthest vertex."""
    f = np.asarray(nominal, float)[:3]
    if np.linalg.norm(f) > 1e-9:
        u = f / np.linalg.norm(f)
    else:
        far = max(np.atleast_2d(vertices), key=lambda v: np.linalg.norm(v[:3] - nominal[:3]))
        u = (far[:3] - nominal[:3]) / max(np.linalg.norm(far[:3] - nominal[:3]), 1e-12)
    out = np.zeros(len(nominal))
    out[:3] = u
    return out


def largest_push(vertices: np.ndarray, nominal: np.ndarray) -> np.ndarray:
    """``f_e* + s u`` with the largest ``s >= 0`` inside ``conv(W_e^d)`` (``u`` :func:`push_direction`)."""
    V = np.atleast_2d(vertices)
    u = push_direction(V, nominal)
    hull = convex_hull(V)
    A, b = hull.equations[:, :-1], -hull.equations[:, -1]
    rate = A @ u
    room = b - A @ nominal
    mask = rate > 1e-12
    s = float(np.min(np.maximum(room[mask], 0.0) / rate[mask])) if np.any(mask) else 0.0
    return nominal + s * u


def drilling_ramp(vertices: np.ndarray, nominal: np.ndarray, ramp: float = 3.0, hold: float = 1.0,
                  release: float = 1.0, settle: float = 0.5) -> WrenchTrajectory:
    """Drilling: ramp to :func:`largest_push` in ``ramp`` [s], hold, release to ``f_e*``."""
    top = largest_push(vertices, nominal)
    t = np.cumsum([0.0, settle, ramp, hold, release])
    return WrenchTrajectory(t, np.array([nominal, nominal, top, top, nominal]),
                            ("nominal", "nominal", "max push", "max push", "nominal"))


def surface_samples(vertices: np.ndarray, count: int, seed: int = 0) -> np.ndarray:
    """``count`` points on the boundary of ``conv(vertices)``: a facet drawn with probability
    proportional to its area, then Dirichlet(1) weights on its vertices. Seeded."""
    if count <= 0:
        return np.zeros((0, np.atleast_2d(vertices).shape[1]))
    V = np.atleast_2d(np.asarray(vertices, float))
    hull = convex_hull(V)
    simplices = hull.simplices
    areas = np.empty(len(simplices))
    for k, s in enumerate(simplices):
        E = V[s[1:]] - V[s[0]]
        areas[k] = np.sqrt(max(np.linalg.det(E @ E.T), 0.0))
    rng = np.random.default_rng(seed)
    facets = rng.choice(len(simplices), size=count, p=areas / areas.sum())
    w = rng.dirichlet(np.ones(simplices.shape[1]), size=count)
    return np.einsum("kj,kjd->kd", w, V[simplices[facets]])
