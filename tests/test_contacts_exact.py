"""Exact numbers of the contact models (issue 27; wrenchplan/contacts/): the tangent basis, and
the rows each kind reports (slacks, their gradient bounds, the polytope ``A f_c <= b``, the
configuration inequalities, names and units) compared with independent hand computations
written here with plain scalar arithmetic and finite differences, far from the boundary of
``W_c`` as well as exactly on it and a hair on either side.

Sets (docs/method.md, "contact wrench set"): the box ``|f_c,j| <= alpha`` of a bilateral grip
(thesis 3.5), the friction cone ``|f_t| <= mu f_c . n_c`` (3.6) whose mesh is an *inscribed*
pyramid, and the frictionless push (``f_c . n_c >= margin``, ``|f_c . t_i| <= tangential_tol``).
The gradient bounds enter the wrench-ball margin of (3.25).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from wrenchplan.contacts import BilateralContact, FrictionContact, UnilateralContact, tangent_basis
from wrenchplan.statics.wrench_set import cone_set
from finite_differences import central_jacobian as _fd_gradient


# ------------------------------------------------------------------ hand arithmetic
def _dot(a, b):
    return sum(float(x) * float(y) for x, y in zip(a, b))


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _unit(a):
    s = math.sqrt(_dot(a, a))
    return [float(x) / s for x in a]


def _hand_basis(n):
    """The documented construction: ``t1 = n x h / |n x h|`` with ``h = e_x`` unless
    ``|n_x| >= 0.9`` (then ``h = e_y``), ``t2 = n x t1`` (``n`` normalised first)."""
    a = _unit(n)
    h = [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0]
    t1 = _unit(_cross(a, h))
    return np.array([t1, _cross(a, t1)])


def _spectral_norm_3x2(M):
    """Largest singular value of a ``(3, 2)`` matrix from the 2x2 Gram matrix in closed form."""
    a = sum(M[i][0] ** 2 for i in range(3))
    d = sum(M[i][1] ** 2 for i in range(3))
    b = sum(M[i][0] * M[i][1] for i in range(3))
    return math.sqrt(0.5 * (a + d) + math.sqrt(0.25 * (a - d) ** 2 + b * b))


# ------------------------------------------------------------------ tangent basis
@pytest.mark.parametrize("n", [
    [0.0, 0.0, 3.0],            # not unit: the basis is of n / |n|
    [0.2, -5.0, 1.0],
    [1.0, 0.0, 1.0],            # |n_x| < 0.9 and n parallel to e_x + e_z
    [1.0, 1.0, 0.0],
    [0.0, 1.0, 1.0],
    [-4.0, 0.5, 0.25],          # |n_x| >= 0.9 after normalisation
    [1.0, 0.0, 0.0],
    [0.0, -1.0, 0.0],
    [0.9, math.sqrt(0.19), 0.0],  # |n_x| exactly 0.9
])
def test_tangent_basis_is_orthonormal_and_right_handed_about_the_normalised_normal(n):
    """``tangent_basis(n)`` returns two unit vectors orthogonal to each other and to ``n`` with
    ``t1 x t2 = n / |n|`` for any length and direction of ``n`` (the friction pyramid and the
    unilateral slab are built on it)."""
    n = np.array(n)
    T = tangent_basis(n)
    a = _unit(n)
    assert T.shape == (2, 3)
    np.testing.assert_allclose(T @ T.T, np.eye(2), rtol=0, atol=1e-14)
    np.testing.assert_allclose(T @ np.array(a), np.zeros(2), rtol=0, atol=1e-14)
    np.testing.assert_allclose(_cross(T[0], T[1]), a, rtol=0, atol=1e-14)


@pytest.mark.parametrize("n", [
    [0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [0.3, -0.4, 0.2], [0.8, 0.1, -0.5],
    [0.9 - 1e-6, math.sqrt(1 - (0.9 - 1e-6) ** 2), 0.0],          # a hair below the switch: h = e_x
    [0.9, math.sqrt(0.19), 0.0], [0.9, 0.0, math.sqrt(0.19)],      # exactly at it: h = e_y
    [-0.9, math.sqrt(0.19), 0.0],
    [0.9 + 1e-6, math.sqrt(1 - (0.9 + 1e-6) ** 2), 0.0],          # a hair above: h = e_y
    [0.95, 0.3, 0.1], [-0.97, 0.1, -0.2], [1.0, 0.0, 0.0], [3.0, 0.5, -0.7],
])
def test_tangent_basis_equals_the_helper_axis_construction(n):
    """``t1, t2`` equal the hand construction exactly (helper axis ``e_x``, switched to ``e_y``
    once ``|n_x| >= 0.9``). The orientation is observable: it places the facets of the friction
    pyramid (the meshes of ``W_e^c``), the rows of the unilateral slab and the ring vertices of a
    cone task wrench set, so a different (still orthonormal) basis changes reported numbers."""
    n = np.array(n)
    nx = (n / np.linalg.norm(n))[0]
    if abs(n[0]) == 0.9:
        assert abs(nx) == 0.9          # the case really sits on the switch
    np.testing.assert_allclose(tangent_basis(n), _hand_basis(n), rtol=0, atol=1e-15)


def test_cone_task_set_ring_is_placed_on_the_tangent_basis():
    """The first ring vertex of a cone task wrench set lies along ``t1`` of the axis (at the
    circumscribing radius ``tangential / cos(pi/k)``), for an axis with ``|a_x| >= 0.9``."""
    axis = np.array([0.95, 0.3, 0.1])
    ws = cone_set(np.zeros(3), axis, 20.0, 4.0, facets=6)
    t1 = _hand_basis(axis)[0]
    a = np.array(_unit(axis))
    np.testing.assert_allclose(ws.vertices[1], 20.0 * a + 4.0 / math.cos(math.pi / 6) * t1, rtol=0, atol=1e-12)


# ------------------------------------------------------------------ friction cone (3.6)
def _hand_cone_slack(f, n, mu, margin=0.0):
    fn = _dot(f, n)
    ft = [f[i] - fn * n[i] for i in range(3)]
    return mu * fn - math.sqrt(_dot(ft, ft)) - margin


N_TILTED = np.array([2.0, 3.0, 6.0]) / 7.0     # a unit normal off the axes


def test_friction_slack_exactly_on_the_cone_and_a_hair_either_side():
    """``mu f_n - |f_t| - margin`` (3.6): zero on the cone (``f = (3, 4, 10)``, ``mu = 0.5``:
    ``|f_t| = 5 = mu f_n``), positive a hair inside, negative a hair outside, and exactly
    ``-margin`` on the cone with an active margin."""
    c = FrictionContact(3, np.array([0.0, 0.0, 1.0]), mu=0.5)
    assert c.slacks(np.array([3.0, 4.0, 10.0]))[0, 0] == 0.0
    assert c.slacks(np.array([3.0, 4.0, 10.0]), margin=1.0)[0, 0] == -1.0
    assert c.slacks(np.array([3.0, 4.0, 12.0]), margin=1.0)[0, 0] == 0.0
    inside = c.slacks(np.array([3.0, 4.0, 10.0 + 2e-9]))[0, 0]
    outside = c.slacks(np.array([3.0, 4.0 + 1e-9, 10.0]))[0, 0]
    assert inside > 0 and inside == pytest.approx(1e-9, rel=1e-5)
    assert outside < 0 and outside == pytest.approx(-0.8e-9, rel=1e-5)
    # the configuration rows (problem 3.33) are -slack / force_scale, <= 0 inside
    assert c.config_inequalities(np.array([3.0, 4.0, 10.0]))[0] == 0.0
    assert c.config_inequalities(np.array([3.0, 4.0, 10.0 + 2e-9]))[0] < 0 < \
        c.config_inequalities(np.array([3.0, 4.0 + 1e-9, 10.0]))[0]


def test_friction_slacks_and_config_rows_equal_the_hand_computation_on_a_tilted_normal():
    """On a tilted normal: forces built as ``f_n n + f_t t`` give ``mu f_n - f_t`` (on, inside,
    outside, pulling), batch rows equal the per-force hand number, and ``config_inequalities``
    is ``(|f_t| - mu f_n + margin) / 50``."""
    mu, n = 0.6, N_TILTED
    c = FrictionContact(3, n, mu=mu)
    t = np.array(_unit(_cross(n, [1.0, 0.0, 0.0])))
    F = np.array([10.0 * n + 6.0 * t, 10.0 * n + 2.0 * t, 10.0 * n + 9.0 * t, -3.0 * n + 0.5 * t,
                  [1.0, -2.0, 4.0], [0.0, 0.0, 0.0]])
    expected = [0.0, 4.0, -3.0, -2.3, None, 0.0]
    S = c.slacks(F, margin=0.25)
    assert S.shape == (len(F), 1)
    for k, f in enumerate(F):
        hand = _hand_cone_slack(f, n, mu, 0.25)
        if expected[k] is not None:
            assert hand == pytest.approx(expected[k] - 0.25, abs=1e-12)
        assert S[k, 0] == pytest.approx(hand, abs=1e-12)
        assert c.config_inequalities(f, 0.25)[0] == pytest.approx(-hand / 50.0, abs=1e-14)


def test_friction_slack_gradient_matches_finite_differences_and_its_bound():
    """The slack's gradient in ``f_c`` is ``mu n - f_t / |f_t|`` (finite differences away from
    the cone axis), and through ``f_c = f_c* + B_c df_e`` its norm never exceeds
    :meth:`slack_gradient_norms`, which equals ``mu |B_c^T n| + ||P B_c||_2`` (ball margin 3.25;
    spectral norm computed here from the 2x2 Gram matrix)."""
    mu, n = 0.6, N_TILTED
    c = FrictionContact(3, n, mu=mu)
    rng = np.random.default_rng(7)
    for f in 10.0 * n + rng.normal(scale=4.0, size=(6, 3)):
        g = _fd_gradient(lambda x: c.slacks(x)[0, 0], f)
        fn = _dot(f, n)
        ft = np.array([f[i] - fn * n[i] for i in range(3)])
        np.testing.assert_allclose(g, mu * n - ft / np.linalg.norm(ft), rtol=0, atol=1e-7)

    B = np.array([[0.5, 0.0], [0.2, -1.0], [0.3, 0.4]])
    bound = c.slack_gradient_norms(B)
    Pb = [[B[i][j] - n[i] * sum(n[k] * B[k][j] for k in range(3)) for j in range(2)] for i in range(3)]
    btn = [sum(B[k][j] * n[k] for k in range(3)) for j in range(2)]
    hand = mu * math.sqrt(btn[0] ** 2 + btn[1] ** 2) + _spectral_norm_3x2(Pb)
    assert bound.shape == (1,) and bound[0] == pytest.approx(hand, rel=1e-12)
    f0 = 10.0 * n
    for df in rng.normal(scale=3.0, size=(20, 2)):
        g = _fd_gradient(lambda x: c.slacks(f0 + B @ x)[0, 0], df)
        assert np.linalg.norm(g) <= bound[0] + 1e-7


def test_friction_pyramid_halfspaces_are_the_inscribed_polygon_of_the_cone():
    """``A f <= b``: facet ``j`` has outward tangential direction ``u_j`` at angle
    ``2 pi (j + 1/2) / k`` in ``(t1, t2)`` and apothem ``mu cos(pi/k) f_n``, ``b = -margin``.
    Its edges (angle ``2 pi j / k``, radius ``mu f_n``) lie exactly on the cone and on two facets;
    a facet's midpoint is inside the cone by ``mu f_n (1 - cos(pi/k))``; a cone point in the
    direction ``u_j`` violates facet ``j`` by that amount (the pyramid is inner, not exact)."""
    mu, k, n = 0.5, 6, N_TILTED
    c = FrictionContact(3, n, mu=mu, pyramid_facets=k)
    assert c.polytope_is_exact is False
    A, b = c.halfspaces(margin=0.3)
    T = _hand_basis(n)
    assert A.shape == (k, 3)
    np.testing.assert_array_equal(b, np.full(k, -0.3))
    for j in range(k):
        th = 2.0 * math.pi * (j + 0.5) / k
        row = [math.cos(th) * T[0][i] + math.sin(th) * T[1][i] - mu * math.cos(math.pi / k) * n[i] for i in range(3)]
        np.testing.assert_allclose(A[j], row, rtol=0, atol=1e-14)
    A, b = c.halfspaces()
    fn = 8.0
    for j in range(k):
        th = 2.0 * math.pi * j / k
        edge = fn * n + mu * fn * (math.cos(th) * T[0] + math.sin(th) * T[1])
        assert c.slacks(edge)[0, 0] == pytest.approx(0.0, abs=1e-12)
        r = A @ edge - b
        assert r.max() == pytest.approx(0.0, abs=1e-12)
        assert int(np.sum(np.abs(r) < 1e-12)) == 2          # the two adjacent facets
        u = math.cos(th + math.pi / k) * T[0] + math.sin(th + math.pi / k) * T[1]
        mid = fn * n + mu * fn * math.cos(math.pi / k) * u
        assert (A @ mid - b).max() == pytest.approx(0.0, abs=1e-12)
        assert c.slacks(mid)[0, 0] == pytest.approx(mu * fn * (1 - math.cos(math.pi / k)), abs=1e-12)
        on_cone = fn * n + mu * fn * u
        assert (A @ on_cone - b)[(j) % k] == pytest.approx(mu * fn * (1 - math.cos(math.pi / k)), abs=1e-12)
    # every point of the pyramid is in the cone (inner approximation)
    rng = np.random.default_rng(3)
    P = rng.normal(scale=5.0, size=(400, 3)) + 6.0 * n
    inside = P[(P @ A.T - b).max(axis=1) <= 0]
    assert len(inside) > 20 and c.slacks(inside).min() >= -1e-12


def test_friction_presentation_and_helpers():
    """Names, units, labels, record and the small helpers by hand (reported to users)."""
    c = FrictionContact(3, np.array([0.0, 0.0, 1.0]), mu=0.4, pyramid_facets=5)
    assert c.names() == ("friction cone",) and c.units() == ("N",)
    assert c.describe() == "frictional point contact, mu = 0.4"
    assert c.mesh_note() == "inscribed pyramid, 5 facets"
    assert c.tangential_bound_label() == "mu f_n"
    assert c.simulated_description() == \
        "unilateral normal spring-damper + tangential stick anchor, Coulomb mu = 0.4"
    assert c.force_scale == 50.0
    np.testing.assert_allclose(c.tangential_bound(np.array([0.0, 10.0, -5.0])), [0.0, 4.0, -2.0], atol=1e-15)
    np.testing.assert_allclose(c.slack_scales(np.array([3.0, 0.0, 4.0])), [2.0])
    np.testing.assert_allclose(c.slack_scales(np.array([0.0, 0.0, 1.0])), [1.0])
    rec = c.record()
    assert rec["type"] == "friction" and rec["rows"] == 3 and rec["mu"] == 0.4
    np.testing.assert_array_equal(rec["normal"], [0.0, 0.0, 1.0])
    fn, ft = c.normal_tangential(np.array([[3.0, 4.0, 10.0], [0.0, 0.0, -2.0]]))
    np.testing.assert_allclose(fn, [10.0, -2.0])
    np.testing.assert_allclose(ft, [5.0, 0.0])
    # preload: raised to margin + 5 N along n where below, left as is where not
    np.testing.assert_allclose(c.preload(np.array([1.0, 2.0, 3.0]), 1.0), [1.0, 2.0, 6.0])
    np.testing.assert_allclose(c.preload(np.array([1.0, 2.0, 6.0]), 1.0), [1.0, 2.0, 6.0])
    np.testing.assert_allclose(c.preload(np.array([1.0, 2.0, 9.0]), 1.0), [1.0, 2.0, 9.0])


# ------------------------------------------------------------------ bilateral box (3.5)
def test_bilateral_names_units_and_box_bounds():
    """Rows are interleaved ``upper, lower`` per axis; moments (rows 4-6) in N m with ``alpha_moment``."""
    c3 = BilateralContact(3, np.array([0.0, 0.0, 1.0]), alpha=7.0)
    c6 = BilateralContact(6, np.array([0.0, 0.0, 1.0]), alpha=7.0, alpha_moment=2.0)
    assert c3.names() == ("f_c[fx] upper", "f_c[fx] lower", "f_c[fy] upper", "f_c[fy] lower",
                          "f_c[fz] upper", "f_c[fz] lower")
    assert c6.names()[6:] == ("f_c[mx] upper", "f_c[mx] lower", "f_c[my] upper", "f_c[my] lower",
                              "f_c[mz] upper", "f_c[mz] lower")
    assert c3.units() == ("N",) * 6 and c6.units() == ("N",) * 6 + ("N m",) * 6
    np.testing.assert_array_equal(c6.box_bounds(), [7.0, 7.0, 7.0, 2.0, 2.0, 2.0])
    np.testing.assert_array_equal(c6.slack_scales(np.zeros(6)), [7.0] * 6 + [2.0] * 6)
    assert c6.describe() == "bilateral holding, 6 rows, alpha = 7 N, alpha_moment = 2 N m"
    assert c3.describe() == "bilateral holding, 3 rows, alpha = 7 N"
    assert c6.record()["alpha_moment"] == 2.0 and "alpha_moment" not in c3.record()
    assert c3.simulated_description() == "bilateral 3D spring-damper"
    assert c6.simulated_description() == "bilateral 6-D pose spring-damper"
    assert c3.force_scale == 7.0


def test_bilateral_slacks_halfspaces_and_config_rows_at_the_box_face():
    """``alpha - margin - f_j`` / ``alpha - margin + f_j`` by hand: zero on a face, signs a hair
    either side; the halfspaces ``[I; -I] f <= [b; b]`` give the same numbers (stacked instead
    of interleaved) and ``config_inequalities`` is their negative over ``alpha``."""
    c = BilateralContact(6, np.array([0.0, 0.0, 1.0]), alpha=7.0, alpha_moment=2.0)
    m = 0.5
    bound = [6.5, 6.5, 6.5, 1.5, 1.5, 1.5]
    F = np.array([[6.5, -6.5, 0.0, 1.5, -1.5, 0.0],             # on four faces
                  [6.5 + 1e-9, 0.0, 0.0, 0.0, 0.0, 1.5 - 1e-9],  # a hair out / in
                  [1.0, -2.0, 3.0, 0.2, -0.3, 0.4]])
    S = c.slacks(F, margin=m)
    A, b = c.halfspaces(margin=m)
    np.testing.assert_array_equal(A, np.vstack([np.eye(6), -np.eye(6)]))
    np.testing.assert_array_equal(b, bound + bound)
    for k, f in enumerate(F):
        hand = []
        for j in range(6):
            hand += [bound[j] - f[j], bound[j] + f[j]]
        np.testing.assert_allclose(S[k], hand, rtol=0, atol=1e-15)
        np.testing.assert_allclose(b - A @ f, hand[0::2] + hand[1::2], rtol=0, atol=1e-15)
        np.testing.assert_allclose(c.config_inequalities(f, m), -np.array(hand[0::2] + hand[1::2]) / 7.0,
                                   rtol=0, atol=1e-15)
    assert S[0, 0] == 0 and S[0, 3] == 0 and S[0, 6] == 0 and S[0, 9] == 0
    assert S[1, 0] < 0 < S[1, 10] and S[1, 10] == pytest.approx(1e-9, rel=1e-6)


def test_bilateral_slack_gradient_norms_equal_finite_differences():
    """Each slack is linear in ``f_e`` through ``f_c* + B_c f_e``: its gradient norm (finite
    differences) is exactly the bound of :meth:`slack_gradient_norms` (row norms of ``B_c``)."""
    c = BilateralContact(3, np.array([0.0, 0.0, 1.0]), alpha=7.0)
    B = np.array([[0.5, 0.0], [0.2, -1.0], [0.3, 0.4]])
    bound = c.slack_gradient_norms(B)
    x0 = np.array([0.3, -0.2])
    for j in range(6):
        g = _fd_gradient(lambda x: c.slacks(B @ x)[0, j], x0)
        assert bound[j] == pytest.approx(np.linalg.norm(g), rel=1e-8)
    np.testing.assert_allclose(bound, [0.5, 0.5, math.sqrt(1.04), math.sqrt(1.04), 0.5, 0.5], rtol=1e-15)


# ------------------------------------------------------------------ frictionless push
def test_unilateral_rows_and_slacks_on_a_tilted_normal_at_the_boundary():
    """Halfspace rows ``[-n, t1, -t1, t2, -t2]`` (hand basis), ``b = [-margin, tol x 4]``; the
    slacks ``b - A f`` are zero with ``f . n = margin`` or ``f . t1 = tol`` exactly, signs a hair
    either side, and the base ``config_inequalities`` is ``-slack / 50``."""
    n, tol, m = N_TILTED, 2.0, 1.0
    c = UnilateralContact(3, n, tangential_tol=tol)
    T = _hand_basis(n)
    A, b = c.halfspaces(m)
    np.testing.assert_allclose(A, np.vstack([-n, T[0], -T[0], T[1], -T[1]]), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(b, [-1.0, 2.0, 2.0, 2.0, 2.0])
    for f in (m * n, 5.0 * n + tol * T[0], 5.0 * n - tol * T[1], (m - 1e-9) * n, 5.0 * n + (tol + 1e-9) * T[0],
              np.array([1.0, -3.0, 2.0])):
        s = c.slacks(f, m)[0]
        hand = [_dot(f, n) - m, tol - _dot(f, T[0]), tol + _dot(f, T[0]), tol - _dot(f, T[1]), tol + _dot(f, T[1])]
        np.testing.assert_allclose(s, hand, rtol=0, atol=1e-14)
        np.testing.assert_allclose(c.config_inequalities(f, m), -np.array(hand) / 50.0, rtol=0, atol=1e-15)
    assert c.slacks(m * n, m)[0, 0] == pytest.approx(0.0, abs=1e-15)
    assert c.slacks((m - 1e-9) * n, m)[0, 0] < 0 < c.slacks((m + 1e-9) * n, m)[0, 0]
    assert c.slacks(5.0 * n + (tol + 1e-9) * T[0], m)[0, 1] < 0 < c.slacks(5.0 * n + (tol - 1e-9) * T[0], m)[0, 1]


def test_unilateral_gradient_norms_names_and_helpers():
    """Gradient norms ``|B_c^T a_j|`` equal finite differences of each (linear) slack; names,
    units, labels, preload and the tangential bound by hand."""
    n = N_TILTED
    c = UnilateralContact(3, n, tangential_tol=0.5)
    B = np.array([[0.5, 0.0], [0.2, -1.0], [0.3, 0.4]])
    bound = c.slack_gradient_norms(B)
    for j in range(5):
        g = _fd_gradient(lambda x: c.slacks(B @ x)[0, j], np.array([0.1, 0.2]))
        assert bound[j] == pytest.approx(np.linalg.norm(g), rel=1e-8)
    assert bound[0] == pytest.approx(math.sqrt(sum(_dot(B[:, j], n) ** 2 for j in range(2))), rel=1e-14)
    assert c.names() == ("f_c normal >= 0", "f_c[t1] upper", "f_c[t1] lower", "f_c[t2] upper", "f_c[t2] lower")
    assert c.units() == ("N",) * 5 and c.tangential_bound_label() == "tangential_tol"
    assert c.describe() == "frictionless unilateral contact (push only, tangential |f_t| <= 0.5 N)"
    np.testing.assert_array_equal(c.tangential_bound(np.array([-1e-12, 0.0, 3.0])), [0.0, 0.5, 0.5])
    np.testing.assert_allclose(c.preload(2.0 * n + np.array([1.0, 0.0, 0.0]), 1.0), 6.0 * n, atol=1e-15)
    f = 9.0 * n + 0.3 * _hand_basis(n)[0]
    np.testing.assert_allclose(c.preload(f, 1.0), 9.0 * n, atol=1e-14)
    assert c.force_scale == 50.0 and c.polytope_is_exact is True
