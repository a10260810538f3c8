"""Convex polytopes in H- and V-representation (scipy/qhull), vertices stored ``(N, d)``."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Optional

import numpy as np
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError

from ..errors import NumericalError


def chebyshev_center(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, float]:
    """Centre and radius of the largest ball in ``{x : A x <= b}`` (linear programme)."""
    norms = np.linalg.norm(A, axis=1)
    d = A.shape[1]
    c = np.zeros(d + 1)
    c[-1] = -1.0
    from scipy.optimize import linprog  # lazy: scipy.optimize costs 0.3 s to import, the LP is a fallback

    res = linprog(
        c,
        A_ub=np.hstack([A, norms[:, None]]),
        b_ub=b,
        bounds=[(None, None)] * d + [(0.0, None)],
        method="highs",
    )
    if res.status != 0:
        return np.full(d, np.nan), -np.inf
    return res.x[:d], float(res.x[-1])


@dataclass(frozen=True)
class Polytope:
    """A bounded convex polytope ``{x : A x <= b}`` with its vertices.

    Attributes:
        A: ``(m, d)`` halfspace normals.
        b: ``(m,)`` offsets.
        vertices: ``(N, d)`` vertices (empty when the set is empty or flat).
        name: a label used in reports and mesh files.
    """

    A: np.ndarray
    b: np.ndarray
    vertices: np.ndarray
    name: str = ""
    interior: Optional[np.ndarray] = field(default=None, compare=False)

    @property
    def dim(self) -> int:
        return self.A.shape[1]

    @property
    def is_empty(self) -> bool:
        return len(self.vertices) == 0

    @cached_property
    def hull(self) -> Optional[ConvexHull]:
        """qhull's hull of the vertices (:func:`convex_hull`); None when flat."""
        if len(self.vertices) <= self.dim:
            return None
        try:
            return convex_hull(self.vertices)
        except QhullError:
            return None

    @property
    def volume(self) -> float:
        """Lebesgue measure in the space's units (e.g. [N^3]); 0 when empty or flat."""
        return 0.0 if self.hull is None else float(self.hull.volume)

    @property
    def faces(self) -> np.ndarray:
        """Triangles ``(F, 3)`` of the boundary, outward oriented (3D only)."""
        if self.dim != 3 or self.hull is None:
            return np.zeros((0, 3), dtype=int)
        faces = self.hull.simplices.copy()
        V = self.vertices
        centre = V.mean(axis=0)
        for k, (i, j, l) in enumerate(faces):
            normal = np.cross(V[j] - V[i], V[l] - V[i])
            if normal @ (V[i] - centre) < 0:
                faces[k] = (i, l, j)
        return faces

    def contains(self, points: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        """Boolean mask of the ``(N, d)`` points that satisfy ``A x <= b + tol``."""
        points = np.atleast_2d(points)
        return np.all(points @ self.A.T <= self.b + tol, axis=1)

    def intersect(self, other: "Polytope", name: str = "") -> "Polytope":
        """Intersection by stacking the H-representations."""
        return polytope_from_halfspaces(
            np.vstack([self.A, other.A]), np.concatenate([self.b, other.b]), name or self.name,
            hints=(self.interior, other.interior),
        )

    def extent(self) -> np.ndarray:
        """``(2, d)``: minimum and maximum of the vertices along each axis."""
        if self.is_empty:
            return np.full((2, self.dim), np.nan)
        return np.vstack([self.vertices.min(axis=0), self.vertices.max(axis=0)])


def polytope_from_halfspaces(A: np.ndarray, b: np.ndarray, name: str = "", hints=()) -> Polytope:
    """Vertices of ``{x : A x <= b}`` by qhull halfspace intersection (must be bounded).

    qhull needs a strictly interior point: the first of ``hints`` (candidate points, e.g.
    ``f_e*``) that is well inside is used, else the Chebyshev centre (a linear programme).
    """
    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float)
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(b))):
        raise NumericalError(f"polytope {name!r}: non-finite halfspace data")
    scale = np.linalg.norm(A, axis=1)
    keep = scale > 1e-12 * max(scale.max(initial=0.0), 1.0)
    if np.any(~keep & (b < -1e-9)):
        return Polytope(A, b, np.zeros((0, A.shape[1])), name)
    A, b = A[keep] / scale[keep, None], b[keep] / scale[keep]
    floor = 1e-9 * max(1.0, np.abs(b).max(initial=1.0))
    centre = None
    for x in hints:
        if x is not None and np.min(b - A @ x) > 1e3 * floor:
            centre = np.asarray(x, dtype=float)
            break
    if centre is None:
        centre, radius = chebyshev_center(A, b)
        if not np.isfinite(radius) or radius <= floor:
            return Polytope(A, b, np.zeros((0, A.shape[1])), name)
    try:
        hs = HalfspaceIntersection(np.hstack([A, -b[:, None]]), centre)
    except QhullError as exc:
        raise NumericalError(f"polytope {name!r}: qhull failed: {exc}") from None
    V = hs.intersections
    V = V[np.all(np.isfinite(V), axis=1)]
    # qhull repeats a vertex once per incident facet set; merge duplicates
    V = np.unique(np.round(V, 9), axis=0)
    return Polytope(A, b, V, name, interior=centre)


def convex_hull(V: np.ndarray) -> ConvexHull:
    """qhull's hull of ``V`` ``(N, d)``; raises QhullError when ``V`` is flat. In 5D+ qhull's
    default can stop on a "wide dupridge" topology error for nearly degenerate vertex sets (the
    6D W_e of tasks/extra/impossible_wrist.yaml: its volume was reported as 0), so there it runs
    with ``Qx Q12`` (``Q12``: qhull's remedy for exactly that; the same facets where the default
    succeeds, and no failed first attempt: 0.10 s of that task's 0.3 s of hulls a state); in
    lower dimensions a topology error is retried with those options."""
    V = np.asarray(V, dtype=float)
    wide = "Qx Q12"
    if V.ndim == 2 and V.shape[1] >= 5:
        return ConvexHull(V, qhull_options=wide)
    try:
        return ConvexHull(V)
    except QhullError as exc:
        if "topology error" not in str(exc):
            raise
        return ConvexHull(V, qhull_options=wide)


def polytope_from_vertices(V: np.ndarray, name: str = "") -> Polytope:
    """H-representation of ``conv(V)`` by qhull (``V`` full-dimensional, ``(N, d)``)."""
    V = np.asarray(V, dtype=float)
    try:
        hull = convex_hull(V)
    except QhullError as exc:
        raise NumericalError(f"polytope {name!r}: points are not full-dimensional ({exc.args[0].splitlines()[0]})") from None
    A, b = hull.equations[:, :-1], -hull.equations[:, -1]
    return Polytope(A, b, V[hull.vertices], name, interior=V.mean(axis=0))


def box_halfspaces(lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``A, b`` of the box ``lower <= x <= upper``."""
    d = len(lower)
    return np.vstack([np.eye(d), -np.eye(d)]), np.concatenate([upper, -np.asarray(lower)])
