"""Property tests (hypothesis) of the polytope operations (wrenchplan/statics/polytope.py,
wrenchplan/statics/wrench_space.py).

H- and V-representation are compared by two independent linear programmes (scipy linprog):
a point is in ``conv(V)`` when a convex combination of ``V`` equals it, and the support
function ``max c.x`` over ``{A x <= b}`` equals ``max c.v`` over the vertices. Checked on
random full-dimensional sets (Gaussian clouds and integer-lattice clouds with coplanar points
and duplicates), on their intersections, and on lower-dimensional (flat) sets: coordinate
slices (``section``), flat point clouds and flat halfspace systems. Examples are fixed
(``derandomize=True``, no database) so the suite is deterministic; ``@example`` pins edge cases.
"""

from __future__ import annotations

import itertools

import hypothesis.extra.numpy as hnp
import numpy as np
import pytest
from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from wrenchplan.errors import NumericalError
from wrenchplan.statics.polytope import box_halfspaces, polytope_from_halfspaces, polytope_from_vertices
from wrenchplan.statics.wrench_set import box_set, degeneracy
from wrenchplan.statics.response import TorqueBox, VertexResponse
from wrenchplan.statics.wrench_space import section, wrench_polytopes

SETTINGS = settings(max_examples=12, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow])


# ---------------------------------------------------------------- helpers (independent of polytope.py)

def in_hull(V, x, centre):
    """True when ``x`` is a convex combination of the rows of ``V``.

    LP: ``min t`` s.t. ``|V^T lam - x| <= t`` (each coordinate), ``sum lam = 1``, ``lam >= 0``
    (always feasible, so HiGHS never has to prove infeasibility); inside when ``t ~ 0``.
    """
    Vc, xc = V - centre, x - centre
    n, d = Vc.shape
    c = np.zeros(n + 1)
    c[-1] = 1.0
    A_ub = np.block([[Vc.T, -np.ones((d, 1))], [-Vc.T, -np.ones((d, 1))]])
    res = linprog(c, A_ub=A_ub, b_ub=np.concatenate([xc, -xc]), A_eq=np.append(np.ones(n), 0.0)[None],
                  b_eq=[1.0], bounds=(0, None), method="highs")
    assert res.status == 0, res.message
    return res.fun <= 1e-9 * max(size_of(V), 1e-300)


def support_lp(A, b, c, centre, A_eq=None, b_eq=None):
    """``max c.x`` over ``{A x <= b, A_eq x = b_eq}`` by an LP in coordinates centred at ``centre``."""
    d = A.shape[1]
    res = linprog(-c, A_ub=A, b_ub=b - A @ centre, A_eq=A_eq, b_eq=None if A_eq is None else b_eq - A_eq @ centre,
                  bounds=[(None, None)] * d, method="highs")
    assert res.status == 0, res.message
    return -res.fun + c @ centre


def inner_radius(A, b):
    """``max_x min_i (b_i - a_i.x) / |a_i|``: the radius of the largest ball in ``{A x <= b}``,
    negative when the set is empty (an LP of our own, always feasible)."""
    n = np.linalg.norm(A, axis=1)
    keep = n > 1e-12
    if np.any(~keep & (b < 0)):
        return -np.inf
    A, b, n = A[keep], b[keep], n[keep]
    d = A.shape[1]
    res = linprog(np.append(np.zeros(d), -1.0), A_ub=np.hstack([A, n[:, None]]), b_ub=b,
                  bounds=[(None, None)] * d + [(None, 1e12)], method="highs")
    assert res.status == 0, res.message
    return -res.fun


def slack(A, b, X):
    """Signed distance-like slack ``min_i (b_i - a_i.x) / |a_i|`` of each row of ``X``."""
    n = np.linalg.norm(A, axis=1)
    keep = n > 1e-12
    return np.min((b[keep] - np.atleast_2d(X) @ A[keep].T) / n[keep], axis=1)


def size_of(V):
    return float(np.ptp(V, axis=0).max())


def directions(rng, d, k=3):
    """Axis directions, their negatives and random unit directions."""
    D = np.vstack([np.eye(d), -np.eye(d), rng.normal(size=(k, d))])
    return D / np.linalg.norm(D, axis=1, keepdims=True)


def probe_points(rng, V, k=6):
    """Points around ``conv(V)``: uniform in its enlarged bounding box and scaled convex combinations."""
    lo, hi = V.min(axis=0), V.max(axis=0)
    span = hi - lo
    box = rng.uniform(lo - 0.2 * span, hi + 0.2 * span, size=(k, V.shape[1]))
    lam = rng.dirichlet(np.full(len(V), 0.5), size=k)
    m = V.mean(axis=0)
    comb = m + rng.uniform(0.5, 1.5, size=(k, 1)) * (lam @ V - m)
    return np.vstack([box, comb])


def same_rows(X, Y, tol):
    """Every row of X is within tol of a row of Y and vice versa."""
    D = np.linalg.norm(X[:, None, :] - Y[None, :, :], axis=2)
    return bool(np.all(D.min(axis=1) <= tol) and np.all(D.min(axis=0) <= tol))


# ---------------------------------------------------------------- strategies

@st.composite
def clouds(draw, dims=(2, 3, 4)):
    """Full-dimensional ``(N, d)`` point clouds: Gaussian, or integer lattice (coplanar, duplicates)."""
    d = draw(st.sampled_from(dims))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    scale = draw(st.sampled_from([1e-2, 1.0, 50.0]))
    offset = rng.normal(size=d) * draw(st.sampled_from([0.0, 1.0, 100.0]))
    if draw(st.booleans()):
        U = rng.normal(size=(draw(st.integers(d + 1, 3 * d + 4)), d))
        s = np.linalg.svd(U - U.mean(axis=0), compute_uv=False)
        if s[-1] < 0.05 * s[0]:
            U = np.vstack([U, np.zeros(d), np.eye(d)])
    else:
        n_extra = draw(st.integers(0, 2 * d + 4))
        extra = draw(hnp.arrays(np.int64, (n_extra, d), elements=st.integers(-2, 2)))
        U = np.vstack([np.zeros((1, d)), np.eye(d), extra]).astype(float)
    return scale * (offset + U)


@st.composite
def hreps(draw, dims=(2, 3, 4)):
    """``(A, b)`` of bounded sets with an interior ball: random or lattice normals plus a box."""
    d = draw(st.sampled_from(dims))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    scale = draw(st.sampled_from([1e-2, 1.0, 50.0]))
    m = draw(st.integers(1, 3 * d + 3))
    if draw(st.booleans()):
        A = rng.normal(size=(m, d))
    else:
        A = draw(hnp.arrays(np.int64, (m, d), elements=st.integers(-2, 2))).astype(float)
    c = scale * rng.normal(size=d) * draw(st.sampled_from([0.0, 1.0, 100.0]))
    r = scale * rng.uniform(0.1, 1.0, m) * np.maximum(np.linalg.norm(A, axis=1), 1.0)
    Ab, bb = box_halfspaces(c - 1.5 * scale, c + 1.5 * scale)
    return np.vstack([A, Ab]), np.concatenate([A @ c + r, bb])


def _rot(rng, d):
    Q, R = np.linalg.qr(rng.normal(size=(d, d)))
    return Q * np.sign(np.diag(R))


@st.composite
def cloud_pairs(draw):
    """Two overlapping, nested, touching or disjoint clouds of one dimension."""
    V = draw(clouds())
    d = V.shape[1]
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    m, size = V.mean(axis=0), size_of(V)
    s = draw(st.sampled_from([0.4, 1.0, 1.3]))
    shift = draw(st.sampled_from([0.0, 0.2, 0.5, 2.0])) * size * rng.normal(size=d) / np.sqrt(d)
    W = m + shift + s * (V - m) @ _rot(rng, d)
    return V, W


CUBE = np.array(list(itertools.product((0.0, 1.0), repeat=3)))
CUBE_FACES = np.vstack([CUBE, 0.5 + 0.5 * np.vstack([np.eye(3), -np.eye(3)])])  # + coplanar face centres
OCTA_H = (np.array(list(itertools.product((-1.0, 1.0), repeat=3))), np.ones(8))  # 4 facets at each vertex
FAR_BOX = 1000.0 + box_set(np.zeros(3), np.ones(3)).vertices  # f_e* = 1 kN, a 2 N box
REDUNDANT_H = (np.vstack([np.eye(2), -np.eye(2), np.eye(2), [[0.0, 0.0]], [[1.0, 1.0]]]),
               np.array([1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 3.0, 5.0]))  # duplicates, 0 <= 3, a far facet


# ---------------------------------------------------------------- full-dimensional sets

@SETTINGS
@given(V=clouds())
@example(V=CUBE_FACES)
@example(V=np.vstack([CUBE, CUBE]))  # every point twice
@example(V=FAR_BOX)
@example(V=np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1e-3]]))  # a thin triangle
def test_vertex_polytope_agrees_with_its_halfspaces(V):
    P = polytope_from_vertices(V)
    size, m = size_of(V), V.mean(axis=0)
    tol = 1e-9 * max(1.0, np.abs(V).max())
    rng = np.random.default_rng(0)
    # its vertices are input points, every input point is inside by the H-representation
    assert all(np.any(np.all(V == v, axis=1)) for v in P.vertices)
    assert P.contains(V, tol=tol).all()
    # membership: H-representation (slack) vs convex combination LP on the vertices
    eps = 1e-4 * size
    for x in probe_points(rng, V):
        s = slack(P.A, P.b, x)[0]
        if abs(s) > eps:
            assert in_hull(P.vertices, x, m) == (s > 0), (x, s)
    # support functions of the two representations agree
    for c in directions(rng, V.shape[1]):
        assert support_lp(P.A, P.b, c, m) == pytest.approx(np.max(V @ c), abs=1e-7 * size)
    # 3-D meshes: outward-oriented triangles that tile the boundary
    if P.dim == 3:
        F, X = P.faces, P.vertices
        N = np.cross(X[F[:, 1]] - X[F[:, 0]], X[F[:, 2]] - X[F[:, 0]])
        assert np.all(np.einsum("ij,ij->i", N, X[F[:, 0]] - X.mean(axis=0)) > 0)
        area = 0.5 * np.linalg.norm(N, axis=1).sum()
        assert area == pytest.approx(P.hull.area, rel=1e-9)
    else:
        assert P.faces.shape == (0, 3)
    np.testing.assert_array_equal(P.extent(), [V.min(axis=0), V.max(axis=0)])
    # the halfspaces give back the same vertices (qhull duplicates merged, no non-extreme points)
    R = polytope_from_halfspaces(P.A, P.b)
    assert len(R.vertices) == len(P.vertices)
    assert same_rows(R.vertices, P.vertices, 1e-7 * size + 1e-8)
    # (polytope_from_halfspaces rounds vertices to 1e-9 absolute: relative error ~ 1e-9 / size)
    assert R.volume == pytest.approx(P.volume, rel=1e-7 + 10 * V.shape[1] * 1e-9 / size)


@SETTINGS
@given(hrep=hreps())
@example(hrep=OCTA_H)
@example(hrep=REDUNDANT_H)
@example(hrep=box_halfspaces(np.zeros(3), np.array([1.0, 1.0, 1e-6])))  # a 1 um thick plate
@example(hrep=box_halfspaces(np.full(6, -1.0), np.full(6, 1.0)))  # a 6-D wrench box
def test_halfspace_polytope_agrees_with_its_vertices(hrep):
    A, b = hrep
    d = A.shape[1]
    P = polytope_from_halfspaces(A, b)
    assert not P.is_empty and P.volume > 0
    V = P.vertices
    size, m = size_of(V), V.mean(axis=0)
    rng = np.random.default_rng(1)
    # every vertex satisfies the original system and is tight on at least d constraints
    s_all = (b - V @ A.T) / np.maximum(np.linalg.norm(A, axis=1), 1e-300)
    assert s_all.min() >= -1e-9 * max(1.0, np.abs(V).max())
    assert np.all((np.abs(s_all) <= 1e-7 * size).sum(axis=1) >= d)
    # no duplicates, and every vertex is an extreme point
    D = np.linalg.norm(V[:, None] - V[None], axis=2) + np.eye(len(V)) * size
    assert D.min() > 1e-8  # duplicates from qhull differ by ~1e-15; genuine vertices by more
    assert len(polytope_from_vertices(V).vertices) == len(V)
    # membership and support functions: H vs V
    eps = 1e-4 * size
    for x in probe_points(rng, V):
        s = slack(A, b, x)[0]
        if abs(s) > eps:
            assert in_hull(V, x, m) == (s > 0), (x, s)
    for c in directions(rng, d):
        assert np.max(V @ c) == pytest.approx(support_lp(A, b, c, m), abs=1e-7 * size)
    assert P.contains(P.interior[None], tol=0.0)[0] and slack(A, b, P.interior)[0] > 0
    # qhull counts: a 6-D box has 64 corners, the octahedron 6 vertices
    if d == 6:
        assert len(V) == 64 and P.volume == pytest.approx(64.0)
    if A.shape == OCTA_H[0].shape and np.array_equal(A, OCTA_H[0]):
        assert len(V) == 6 and P.volume == pytest.approx(4.0 / 3.0)


@SETTINGS
@given(pair=cloud_pairs())
@example(pair=(CUBE, CUBE))  # identical
@example(pair=(CUBE, 0.25 + 0.5 * CUBE))  # nested
@example(pair=(CUBE, CUBE + [1.0, 0.0, 0.0]))  # sharing a facet: a flat intersection
@example(pair=(CUBE, CUBE + [1.5, 0.3, 0.0]))  # disjoint
@example(pair=(FAR_BOX, FAR_BOX + [1.0, 1.0, 1.0]))
def test_intersection_is_contained_in_both_operands(pair):
    V, W = pair
    P, Q = polytope_from_vertices(V, "P"), polytope_from_vertices(W, "Q")
    I = P.intersect(Q)
    assert I.name == "P"
    size = max(size_of(V), size_of(W))
    tol = 1e-8 * max(1.0, np.abs(np.vstack([V, W])).max())
    rng = np.random.default_rng(2)
    A, b = np.vstack([P.A, Q.A]), np.concatenate([P.b, Q.b])
    radius = inner_radius(A, b)
    event("intersection empty" if I.is_empty else "intersection full-dimensional")
    if I.is_empty:
        # no room inside both: no ball of more than qhull's floor fits in the common part
        assert radius <= 1e-6 * size
        return
    assert radius > 0
    X = I.vertices
    # V(I) and convex combinations of it are inside both operands (by their H-representations) ...
    lam = rng.dirichlet(np.ones(len(X)), size=30)
    for Z in (X, lam @ X):
        assert P.contains(Z, tol=tol).all() and Q.contains(Z, tol=tol).all()
    # ... and (pulled a little towards the centroid of I) inside both by their V-representations
    mI = X.mean(axis=0)
    for x in mI + 0.999 * (X - mI):
        assert in_hull(P.vertices, x, P.vertices.mean(axis=0)) and in_hull(Q.vertices, x, Q.vertices.mean(axis=0))
    # a point clearly inside both operands (by their V-representations) is in conv(V(I))
    eps = 1e-4 * size
    for x in probe_points(rng, np.vstack([X, V, W]), k=5):
        s = min(slack(P.A, P.b, x)[0], slack(Q.A, Q.b, x)[0])
        if abs(s) > eps:
            in_both = in_hull(P.vertices, x, P.vertices.mean(0)) and in_hull(Q.vertices, x, Q.vertices.mean(0))
            assert in_both == (s > 0)
            assert in_hull(X, x, X.mean(axis=0)) == in_both
    assert I.volume <= min(P.volume, Q.volume) * (1 + 1e-9)
    # symmetric, and P n P = P
    J = Q.intersect(P)
    assert same_rows(J.vertices, X, 1e-7 * size + 1e-8) and J.volume == pytest.approx(I.volume, rel=1e-7)
    PP = P.intersect(P)
    assert same_rows(PP.vertices, P.vertices, 1e-7 * size + 1e-8)


# ---------------------------------------------------------------- lower-dimensional (flat) sets

@st.composite
def slices(draw):
    """A full H-polytope in 3..6 D and a coordinate slice of it (fixed coordinates, values)."""
    A, b = draw(hreps(dims=(3, 4, 6)))
    d = A.shape[1]
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    k = draw(st.integers(1, d - 2))
    fixed = np.sort(rng.choice(d, size=k, replace=False))
    where = draw(st.sampled_from(["inside", "inside", "vertex", "outside"]))
    return A, b, fixed, where, int(rng.integers(0, 2**31))


@SETTINGS
@given(sl=slices())
@example(sl=(*box_halfspaces(-np.ones(6), np.ones(6)), np.array([3, 4, 5]), "inside", 0))  # 6-D force section
@example(sl=(*box_halfspaces(-np.ones(3), np.ones(3)), np.array([2]), "vertex", 0))  # a slice through a facet
def test_flat_slice_h_and_v_representations_agree(sl):
    A, b, fixed, where, seed = sl
    rng = np.random.default_rng(seed)
    P = polytope_from_halfspaces(A, b)
    d, size = P.dim, size_of(P.vertices)
    keep = np.setdiff1d(np.arange(d), fixed)
    ext = P.extent()
    if where == "inside":  # through a point well inside P
        values = (rng.dirichlet(np.ones(len(P.vertices))) @ P.vertices)[fixed]
    elif where == "vertex":  # through the extreme value of P: a face or a vertex of P
        values = ext[1, fixed]
    else:
        values = ext[1, fixed] + 0.1 * size
    S = section(P, fixed, values, "slice")
    assert S.dim == len(keep)
    # the equality rows of the flat set {A x <= b, x[fixed] = values}
    E = np.eye(d)[fixed]
    flat_radius = inner_radius(P.A[:, keep], P.b - P.A[:, fixed] @ values)
    event(f"slice {where}: " + ("empty" if S.is_empty else "non-empty"))
    if where == "inside":  # through an interior point of P: the slice has room in its own coordinates
        assert not S.is_empty and S.volume > 0
    if S.is_empty:
        assert flat_radius <= 1e-6 * size  # nothing with room inside the slice
        return
    assert where != "outside"
    # the flat set's V-representation: the section's vertices lifted back into R^d
    L = np.zeros((len(S.vertices), d))
    L[:, keep], L[:, fixed] = S.vertices, values
    assert P.contains(L, tol=1e-8 * max(1.0, np.abs(L).max())).all()
    m = L.mean(axis=0)
    # support functions over the flat set: LP on the H-representation with the equalities
    for c in directions(rng, d):
        assert np.max(L @ c) == pytest.approx(support_lp(P.A, P.b, c, m, E, values), abs=1e-7 * size)
    # membership of points of the slice: inside P by H  <=>  a convex combination of L
    eps = 1e-4 * size
    Y = probe_points(rng, S.vertices)
    X = np.zeros((len(Y), d))
    X[:, keep], X[:, fixed] = Y, values
    for x in X:
        s = slack(P.A, P.b, x)[0]
        if abs(s) > eps:
            assert in_hull(L, x, m) == (s > 0)
    # the same flat set given directly by halfspaces has no vertices (documented: flat sets have
    # no V-representation in polytope.py), but its H-representation still contains the slice
    F = polytope_from_halfspaces(np.vstack([P.A, E, -E]), np.concatenate([P.b, values, -values]))
    assert F.vertices.shape == (0, d) and F.volume == 0.0 and F.hull is None
    assert F.contains(L, tol=1e-8 * max(1.0, np.abs(L).max())).all()


@st.composite
def flat_clouds(draw):
    """Points spanning an affine subspace of dimension ``k < d``."""
    d = draw(st.sampled_from([2, 3, 4, 6]))
    k = draw(st.integers(0, d - 1))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n = draw(st.integers(d + 1, 3 * d))
    scale = draw(st.sampled_from([1e-2, 1.0, 50.0]))
    return scale * (rng.normal(size=(n, k)) @ rng.normal(size=(k, d)) + rng.normal(size=d)), k


@SETTINGS
@given(fc=flat_clouds())
@example(fc=(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0.5, 0.5, 0.0]]), 2))  # a square in 3-D
@example(fc=(np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0], [3.0, 3.0, 3.0]]), 1))
def test_flat_point_sets_are_refused_with_a_named_error(fc):
    V, k = fc
    assert degeneracy(V) == f"points span only {k} of {V.shape[1]} dimensions"
    with pytest.raises(NumericalError, match="not full-dimensional"):
        polytope_from_vertices(V, "flat")


@SETTINGS
@given(V=clouds())
def test_intersection_with_a_flat_slab_lies_in_the_slab_and_the_set(V):
    d = V.shape[1]
    P = polytope_from_vertices(V)
    size = size_of(V)
    mid = V.mean(axis=0)
    n = np.ones(d) / np.sqrt(d)
    for width in (0.0, 1e-3 * size):  # a hyperplane (flat) and a thin slab through the centroid
        slab = polytope_from_halfspaces(*_slab(n, n @ mid, width, mid, 4 * size))
        I = P.intersect(slab)
        if width == 0.0:
            assert I.is_empty and I.volume == 0.0  # flat: no V-representation
            assert I.contains(mid[None], tol=1e-9 * max(1.0, np.abs(mid).max()))[0]
        else:
            assert not I.is_empty
            X = I.vertices
            tol = 1e-8 * max(1.0, np.abs(V).max())
            assert P.contains(X, tol=tol).all() and slab.contains(X, tol=tol).all()
            assert np.all(np.abs(X @ n - n @ mid) <= width / 2 + tol)


def _slab(n, offset, width, centre, half):
    """``|n.x - offset| <= width/2`` inside a box of half-width ``half`` around ``centre``."""
    Ab, bb = box_halfspaces(centre - half, centre + half)
    return np.vstack([n, -n, Ab]), np.concatenate([[offset + width / 2, -(offset - width / 2)], bb])


# ---------------------------------------------------------------- wrench_space: W_e^tau from affine maps

@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), limit=st.sampled_from([3.0, 20.0, 1e4]))
@example(seed=0, limit=1e4)  # torque limits far outside: W_e^tau is the clip box
def test_torque_polytope_matches_direct_torque_limits(seed, limit):
    rng = np.random.default_rng(seed)
    n_a = 7
    nominal = np.array([15.0, 0.0, -5.0])
    B = rng.normal(size=(n_a, 3)) * 0.3  # d tau / d f_e [m]
    tau_max = np.full(n_a, limit)
    tau_min = -tau_max
    tau_a0 = rng.uniform(-0.5, 0.5, n_a) * min(limit, 10.0)
    desired = box_set(nominal, np.array([5.0, 5.0, 5.0]))
    box = TorqueBox(tau_min, tau_max, tuple(f"j{k}" for k in range(n_a)), ("N m",) * n_a)
    W = wrench_polytopes(desired.vertices, VertexResponse(nominal, tau_a0, B), box)
    lo, hi = W.clip_lower, W.clip_upper
    np.testing.assert_allclose(hi - nominal, 50.0)  # max(4 * 5 N, 50 N floor)

    def violation(F):
        tau = tau_a0 + (np.atleast_2d(F) - nominal) @ B.T
        return np.hstack([tau - tau_max, tau_min - tau, F - hi, lo - F]).max(axis=1)

    T = W.torque
    assert not T.is_empty
    assert violation(T.vertices).max() <= 1e-8 * limit
    m, size = T.vertices.mean(axis=0), size_of(T.vertices)
    for F in probe_points(rng, T.vertices, k=8):
        v = violation(F[None])[0]
        if abs(v) > 1e-6 * limit:
            assert T.contains(F, tol=0.0)[0] == (v < 0)
            assert in_hull(T.vertices, F, m) == (v < 0)
    # without a contact, W_e = W_e^tau
    assert same_rows(W.feasible.vertices, T.vertices, 1e-7 * size)
    assert W.contact is None
    # coverage = vol(W_e^d n W_e) / vol(W_e^d): Monte Carlo over the desired box
    P = rng.uniform(nominal - 5.0, nominal + 5.0, size=(4000, 3))
    frac = float(np.mean(violation(P) <= 0))
    assert W.coverage() == pytest.approx(frac, abs=0.03)
    # the clip box is touched exactly when a vertex lies on it (the limits do not bound the set inside it)
    gap = np.minimum(np.abs(T.vertices - lo), np.abs(T.vertices - hi)).min()
    if gap > 1e-3:
        assert not W.touches_clip(T)
    elif gap < 1e-7:
        assert W.touches_clip(T)
    if limit == 1e4:
        assert W.touches_clip(T) and W.coverage() == pytest.approx(1.0)
        assert T.volume == pytest.approx(100.0**3, rel=1e-9)


def test_nearly_degenerate_6d_hull_gets_its_volume():
    """The 6D W_e of tasks/extra/impossible_wrist.yaml (209 vertices): qhull's default stops on
    a topology error there (the volume was reported as 0); with Q12 (5D+) the volume must be
    that of an independent triangulation (Delaunay, joggled: sum of |det| / 6!)."""
    from math import factorial
    from pathlib import Path

    from scipy.spatial import ConvexHull, Delaunay, QhullError

    V = np.load(Path(__file__).parent / "data" / "qhull_topology_6d.npy")
    with pytest.raises(QhullError):
        ConvexHull(V)  # the case Q12 is for (else this test checks nothing)
    poly = polytope_from_vertices(V, "W_e")
    tri = Delaunay(V, qhull_options="QJ")
    simplices = V[tri.simplices]
    dets = np.linalg.det(simplices[:, 1:, :] - simplices[:, :1, :])
    independent = np.abs(dets).sum() / factorial(6)
    assert poly.volume > 0.0
    assert poly.volume == pytest.approx(independent, rel=1e-6)
