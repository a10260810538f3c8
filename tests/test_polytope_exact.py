"""Polytopes with known answers (issue 27): wrenchplan/statics/polytope.py against hand-made
sets whose vertices, facets, volume, interior point and Chebyshev centre / radius are known
exactly, and against the thresholds of the module hit exactly at their boundary value.

docs/method.md ("The polytopes themselves ... are halfspace intersections computed by qhull"):
``polytope_from_halfspaces`` needs a strictly interior point (the first hint with slack above
``1e3`` times the floor ``1e-9 max(1, max|b|)``, else the Chebyshev centre), drops rows whose
normal is below ``1e-12 max(1, max |a_i|)`` (as ``0 <= b_i``, the set empty when ``b_i <
-1e-9``), returns unit normals, treats a set whose inner radius is at most the floor as flat
(no vertices) and reports vertices rounded to 9 decimals. ``convex_hull`` runs qhull with its
defaults below 5-D (retrying a topology error with ``Qx Q12``) and with ``Qx Q12`` from 5-D on.
Every expected number here is written out by hand or computed by a few lines of the test.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.spatial import ConvexHull, QhullError

from wrenchplan.errors import NumericalError
from wrenchplan.statics.polytope import (
    box_halfspaces,
    chebyshev_center,
    convex_hull,
    polytope_from_halfspaces,
    polytope_from_vertices,
)

SQUARE_A = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])


def _corners(lower, upper):
    """All ``2^d`` corners of the box ``lower <= x <= upper``, written out by itertools."""
    return np.array(list(itertools.product(*zip(lower, upper))), dtype=float)


def _sorted_rows(X):
    return X[np.lexsort(X.T[::-1])]


def _flat(d):
    """``d + 3`` points of R^d with last coordinate 0 (a hyperplane: not full-dimensional)."""
    V = np.zeros((d + 3, d))
    V[:, : d - 1] = np.random.default_rng(d).normal(size=(d + 3, d - 1))
    return V


# ---------------------------------------------------------------- chebyshev_center (LP)

def test_chebyshev_centre_of_a_simplex():
    """``x >= 0, y >= 0, x + y <= 1``: the incircle of the right triangle with legs 1 has radius
    ``r = 1 / (2 + sqrt 2)`` and centre ``(r, r)`` (unique); the rows need not be unit (the LP
    divides by ``|a_i|``)."""
    A = np.array([[-3.0, 0.0], [0.0, -0.5], [2.0, 2.0]])  # scaled rows of the same triangle
    b = np.array([0.0, 0.0, 2.0])
    centre, radius = chebyshev_center(A, b)
    r = 1.0 / (2.0 + np.sqrt(2.0))
    assert radius == pytest.approx(r, abs=1e-12)
    np.testing.assert_allclose(centre, [r, r], atol=1e-12)


def test_chebyshev_radius_of_an_offset_box_is_half_its_smallest_side():
    """The box ``[1, 5] x [-2, 0] x [3, 6]``: radius 1 (half the 2-wide side); the centre has
    ``y = -1`` and lies at least 1 away from every face (the other coordinates are not unique)."""
    A, b = box_halfspaces(np.array([1.0, -2.0, 3.0]), np.array([5.0, 0.0, 6.0]))
    centre, radius = chebyshev_center(A, b)
    assert radius == pytest.approx(1.0, abs=1e-12)
    assert centre[1] == pytest.approx(-1.0, abs=1e-12)
    assert 2.0 - 1e-12 <= centre[0] <= 4.0 + 1e-12 and 4.0 - 1e-12 <= centre[2] <= 5.0 + 1e-12


def test_chebyshev_of_an_empty_set_is_nan_and_minus_infinity():
    """``x <= 0`` and ``x >= 1``: no ball fits; the function reports a NaN (float) centre and
    radius ``-inf`` (so that ``radius <= floor`` reads "empty")."""
    centre, radius = chebyshev_center(np.array([[1.0, 0.0], [-1.0, 0.0]]), np.array([0.0, -1.0]))
    assert radius == -np.inf
    assert centre.shape == (2,) and centre.dtype == np.float64 and np.all(np.isnan(centre))


# ---------------------------------------------------------------- polytope_from_halfspaces

def test_offset_box_with_a_redundant_halfspace():
    """The box ``[1, 3] x [-1, 0] x [0, 4]`` plus the redundant row ``x + y + z <= 100``
    (given unnormalised, 5x): its 8 corners, volume ``2 * 1 * 4 = 8``, unit normals in ``A`` (the
    offsets divided by the same norm), the default name ``""`` and the Chebyshev centre (radius
    1/2, ``y = -1/2``) as interior point when no hint is given."""
    lo, hi = np.array([1.0, -1.0, 0.0]), np.array([3.0, 0.0, 4.0])
    A, b = box_halfspaces(lo, hi)
    A = np.vstack([A, [[5.0, 5.0, 5.0]]])
    b = np.append(b, 500.0)
    P = polytope_from_halfspaces(A, b)
    assert P.name == ""
    np.testing.assert_array_equal(_sorted_rows(P.vertices), _sorted_rows(_corners(lo, hi)))
    assert P.volume == pytest.approx(8.0, rel=1e-12)
    np.testing.assert_allclose(P.A[-1], np.ones(3) / np.sqrt(3.0), rtol=0, atol=1e-15)
    assert P.b[-1] == pytest.approx(100.0 / np.sqrt(3.0), rel=1e-15)
    np.testing.assert_array_equal(P.A[:6], A[:6])
    assert P.interior[1] == pytest.approx(-0.5, abs=1e-12)
    assert np.min(P.b - P.A @ P.interior) == pytest.approx(0.5, abs=1e-12)


def test_vertices_are_reported_on_the_nine_decimal_grid():
    """qhull's duplicate intersections are merged by rounding to 9 decimals: the box
    ``[0, 1/3] x [0, 2/3]`` has the corners ``0.333333333`` and ``0.666666667`` (not 1/3, 2/3)."""
    P = polytope_from_halfspaces(*box_halfspaces(np.zeros(2), np.array([1.0 / 3.0, 2.0 / 3.0])), "W_e")
    assert P.name == "W_e"
    expected = np.array([[0.0, 0.0], [0.0, 0.666666667], [0.333333333, 0.0], [0.333333333, 0.666666667]])
    np.testing.assert_array_equal(_sorted_rows(P.vertices), expected)


def test_six_d_box_from_halfspaces_and_from_vertices():
    """A 6-D wrench box with sides 2, 1, 4, 0.5, 3, 1 around an offset centre: 64 corners, volume
    ``2 * 1 * 4 * 0.5 * 3 * 1 = 12`` (qhull in 6-D runs with ``Qx Q12``), the same set both ways;
    the vertex polytope's interior point is the mean of its input points (the centre)."""
    centre = np.array([10.0, -5.0, 2.0, 0.0, 1.0, -1.0])
    half = np.array([1.0, 0.5, 2.0, 0.25, 1.5, 0.5])
    H = polytope_from_halfspaces(*box_halfspaces(centre - half, centre + half), "W_e")
    C = _corners(centre - half, centre + half)
    assert len(H.vertices) == 64
    np.testing.assert_array_equal(_sorted_rows(H.vertices), _sorted_rows(C))
    assert H.volume == pytest.approx(12.0, rel=1e-12)
    V = polytope_from_vertices(C, "W_e")
    assert V.volume == pytest.approx(12.0, rel=1e-12) and len(V.vertices) == 64
    np.testing.assert_allclose(V.interior, centre, rtol=0, atol=1e-14)


def test_a_hint_well_inside_is_used_as_the_interior_point():
    """Unit square (``max|b| = 1``: floor ``1e-9``, acceptance slack ``> 1e-6``). A hint with
    smallest slack ``1.0005e-6`` (distance to the face ``x = 0``) is accepted and stored as
    ``interior`` unchanged; the vertices are the 4 corners all the same."""
    hint = np.array([1.0005e-6, 0.5])
    P = polytope_from_halfspaces(SQUARE_A, np.array([1.0, 1.0, 0.0, 0.0]), "sq", hints=(None, hint))
    np.testing.assert_array_equal(P.interior, hint)
    np.testing.assert_array_equal(_sorted_rows(P.vertices), _sorted_rows(_corners([0.0, 0.0], [1.0, 1.0])))


def test_a_hint_exactly_at_the_acceptance_slack_is_rejected():
    """The acceptance test is strict: a hint whose smallest slack equals ``1e3 * 1e-9`` exactly
    is not used; the Chebyshev centre ``(1/2, 1/2)`` of the unit square is."""
    threshold = 1e3 * (1e-9 * max(1.0, 1.0))
    P = polytope_from_halfspaces(SQUARE_A, np.array([1.0, 1.0, 0.0, 0.0]), hints=(np.array([threshold, 0.5]),))
    np.testing.assert_allclose(P.interior, [0.5, 0.5], rtol=0, atol=1e-12)


def test_a_hint_outside_is_replaced_by_the_chebyshev_centre():
    """The box ``[0, 4] x [0, 2]`` and a hint ``(-1, 1)`` outside it (``b + A x`` would call it
    inside): the interior point is the Chebyshev centre (radius 1, ``y = 1``), not the hint."""
    A, b = box_halfspaces(np.zeros(2), np.array([4.0, 2.0]))
    P = polytope_from_halfspaces(A, b, hints=(np.array([-1.0, 1.0]),))
    assert P.interior[1] == pytest.approx(1.0, abs=1e-12)
    assert np.min(b - A @ P.interior) == pytest.approx(1.0, abs=1e-12)
    assert P.volume == pytest.approx(8.0, rel=1e-12)


def test_a_hint_of_integers_is_stored_as_floats():
    """A hint given as a list of ints ``[1, 1]`` (inside ``[0, 2]^2``) is stored as the float
    array ``[1.0, 1.0]``."""
    P = polytope_from_halfspaces(*box_halfspaces(np.zeros(2), np.full(2, 2.0)), hints=([1, 1],))
    assert isinstance(P.interior, np.ndarray) and P.interior.dtype == np.float64
    np.testing.assert_array_equal(P.interior, [1.0, 1.0])


def test_the_floor_scales_with_the_largest_offset():
    """The plate ``[0, 1e6] x [0, 1e-4]``: inner radius ``5e-5`` is below the floor
    ``1e-9 * 1e6 = 1e-3``, so the set is flat (no vertices); 10x thicker (radius ``5e-4``) it is
    still flat, 100x thicker (radius ``5e-3``) a rectangle with its 4 corners."""
    for thick, flat in ((1e-4, True), (1e-3, True), (1e-2, False)):
        P = polytope_from_halfspaces(*box_halfspaces(np.zeros(2), np.array([1e6, thick])), "plate")
        assert P.is_empty == flat and P.name == "plate"
        if not flat:
            np.testing.assert_array_equal(_sorted_rows(P.vertices), _sorted_rows(_corners([0, 0], [1e6, thick])))


def test_an_inner_radius_equal_to_the_floor_is_flat():
    """``[0, 1] x [0, 2e-9]``: inner radius exactly ``1e-9`` = the floor: flat, no vertices,
    volume 0, the (unit) rows kept; ``[0, 1] x [0, 3e-9]`` (radius 1.5e-9) has its 4 corners."""
    A, b = box_halfspaces(np.zeros(2), np.array([1.0, 2e-9]))
    P = polytope_from_halfspaces(A, b, "thin")
    assert P.is_empty and P.vertices.shape == (0, 2) and P.volume == 0.0 and P.name == "thin"
    np.testing.assert_array_equal(P.b, b)
    Q = polytope_from_halfspaces(*box_halfspaces(np.zeros(2), np.array([1.0, 3e-9])))
    np.testing.assert_array_equal(_sorted_rows(Q.vertices), [[0.0, 0.0], [0.0, 3e-9], [1.0, 0.0], [1.0, 3e-9]])


def test_an_infeasible_set_is_empty_with_its_normalised_rows():
    """``2x <= 0, -x <= -1`` (``x <= 0`` and ``x >= 1``) inside ``|y| <= 1``: no point, so no
    vertices; ``A``, ``b`` are returned with unit rows (``2x <= 0`` -> ``x <= 0``), the name is
    kept and ``contains`` says no everywhere."""
    A = np.array([[2.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
    b = np.array([0.0, -1.0, 1.0, 1.0])
    P = polytope_from_halfspaces(A, b, "W_e^c")
    assert P.is_empty and P.name == "W_e^c" and P.volume == 0.0
    np.testing.assert_array_equal(P.A, [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
    np.testing.assert_array_equal(P.b, b)
    assert not P.contains(np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 0.0]])).any()


def test_a_zero_row_with_negative_offset_makes_the_set_empty_as_given():
    """``0 <= -1`` among the rows of the unit square (integer input): empty at once, with ``A``
    and ``b`` as given (not normalised, converted to float), the name kept."""
    A = [[1, 0], [0, 1], [-1, 0], [0, -1], [0, 0]]
    b = [1, 1, 0, 0, -1]
    P = polytope_from_halfspaces(A, b, "cut")
    assert P.is_empty and P.name == "cut" and P.vertices.shape == (0, 2)
    assert P.A.dtype == np.float64 and P.b.dtype == np.float64
    np.testing.assert_array_equal(P.A, np.array(A, dtype=float))
    np.testing.assert_array_equal(P.b, np.array(b, dtype=float))
    Q = polytope_from_halfspaces(A, b)
    assert Q.is_empty and Q.name == ""


def test_a_zero_row_within_the_tolerance_is_dropped():
    """``0 <= -1e-9`` is within the tolerance ``b_i < -1e-9`` of "empty": the row is dropped and
    the unit square remains (4 rows, 4 corners, area 1)."""
    A = np.vstack([SQUARE_A, [[0.0, 0.0]]])
    P = polytope_from_halfspaces(A, np.array([1.0, 1.0, 0.0, 0.0, -1e-9]))
    assert not P.is_empty and P.volume == pytest.approx(1.0, rel=1e-12)
    assert P.A.shape == (4, 2)


@pytest.mark.parametrize(
    "row_scale, box_scale, cuts",
    [
        (1e-12, 1.0, False),  # |a| = 1e-12 * max(1, 1): exactly the threshold, dropped
        (1.5e-12, 1.0, True),  # above the threshold 1e-12: a real constraint x <= 0.5
        (1e-9, 1e6, False),  # relative to the largest row 1e6: below 1e-12 * 1e6, dropped
        (2e-6, 1e6, True),  # above 1e-6: kept
    ],
)
def test_tiny_rows_are_dropped_relative_to_the_largest_row(row_scale, box_scale, cuts):
    """The square ``[-1, 1]^2`` (rows scaled by ``box_scale``) and the row ``x <= 0.5`` scaled by
    ``row_scale``: a row with ``|a_i| <= 1e-12 max(1, max_j |a_j|)`` is treated as ``0 <= b_i``
    and dropped (area 4, 4 rows); a larger one is kept as the unit row ``x <= 1/2`` (area 3)."""
    A = np.vstack([box_scale * SQUARE_A, [[row_scale, 0.0]]])
    b = np.append(box_scale * np.ones(4), 0.5 * row_scale)
    P = polytope_from_halfspaces(A, b)
    if cuts:
        assert P.volume == pytest.approx(3.0, rel=1e-12) and P.A.shape == (5, 2)
        np.testing.assert_allclose(P.A[-1], [1.0, 0.0], rtol=0, atol=1e-15)
        assert P.b[-1] == pytest.approx(0.5, rel=1e-12)
    else:
        assert P.volume == pytest.approx(4.0, rel=1e-12) and P.A.shape == (4, 2)


def test_no_constraints_is_unbounded_and_has_no_vertices():
    """No rows at all (``R^3``) and only zero rows ``0 <= 1`` (``R^2``): unbounded, the
    Chebyshev LP fails, so no vertices (and no error)."""
    P = polytope_from_halfspaces(np.zeros((0, 3)), np.zeros(0), "all")
    assert P.is_empty and P.dim == 3 and P.A.shape == (0, 3) and P.name == "all"
    Q = polytope_from_halfspaces(np.zeros((2, 2)), np.ones(2))
    assert Q.is_empty and Q.A.shape == (0, 2)


@pytest.mark.parametrize("bad", ["A", "b"])
def test_non_finite_data_is_refused_with_the_polytope_named(bad):
    """A NaN in ``A`` or an infinity in ``b`` alone: NumericalError naming the polytope."""
    A, b = box_halfspaces(np.zeros(2), np.ones(2))
    if bad == "A":
        A[1, 0] = np.nan
    else:
        b[2] = np.inf
    with pytest.raises(NumericalError) as info:
        polytope_from_halfspaces(A, b, "W_e^tau")
    assert str(info.value) == "polytope 'W_e^tau': non-finite halfspace data"


def test_qhull_failure_is_reported_with_the_polytope_named():
    """Two halfspaces in 2-D with a hint inside (the quadrant ``x, y <= 1``): qhull cannot start
    (needs 3); the NumericalError names the polytope and quotes qhull's QH6214."""
    with pytest.raises(NumericalError) as info:
        polytope_from_halfspaces(np.eye(2), np.ones(2), "quadrant", hints=(np.zeros(2),))
    msg = str(info.value)
    assert msg.startswith("polytope 'quadrant': qhull failed: QH6214 qhull input error: not enough points(2)")


# ---------------------------------------------------------------- polytope_from_vertices

def test_vertex_polytope_of_an_offset_box_with_an_inner_point():
    """Integer corners of ``[1, 3] x [-1, 0] x [0, 4]`` plus the inner point ``(2, 0, 1)`` (9
    points): the 8 corners as float vertices, volume 8, every facet row a unit normal of one of
    the 6 faces with its offset, ``interior`` = the mean of the 9 input points, the default name
    ``""``."""
    C = [[x, y, z] for x in (1, 3) for y in (-1, 0) for z in (0, 4)]
    V = C + [[2, 0, 1]]
    P = polytope_from_vertices(V)
    assert P.name == "" and P.vertices.dtype == np.float64
    np.testing.assert_array_equal(_sorted_rows(P.vertices), _sorted_rows(np.array(C, dtype=float)))
    assert P.volume == pytest.approx(8.0, rel=1e-12)
    faces = {(0, 1.0): 3.0, (0, -1.0): -1.0, (1, 1.0): 0.0, (1, -1.0): 1.0, (2, 1.0): 4.0, (2, -1.0): 0.0}
    for a, off in zip(P.A, P.b):
        k = int(np.argmax(np.abs(a)))
        np.testing.assert_allclose(a, np.sign(a[k]) * np.eye(3)[k], rtol=0, atol=1e-14)
        assert off == pytest.approx(faces[(k, float(np.sign(a[k])))], abs=1e-14)
    mean = np.array([(4 * 1 + 4 * 3 + 2) / 9, (4 * -1 + 0) / 9, (4 * 4 + 1) / 9])
    np.testing.assert_allclose(P.interior, mean, rtol=0, atol=1e-15)
    assert P.interior.shape == (3,)
    assert polytope_from_vertices(V, "W_e^d").name == "W_e^d"


def test_flat_vertex_set_message_quotes_qhulls_first_line():
    """A square in the plane ``z = 0`` of R^3: NumericalError naming the polytope and quoting the
    first line of qhull's message (QH6154, "initial simplex is flat")."""
    V = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]])
    with pytest.raises(QhullError) as ref:
        ConvexHull(V)
    first = str(ref.value).splitlines()[0]
    assert first.startswith("QH6154 Qhull precision error: Initial simplex is flat")
    with pytest.raises(NumericalError) as info:
        polytope_from_vertices(V, "flat")
    assert str(info.value) == f"polytope 'flat': points are not full-dimensional ({first})"


# ---------------------------------------------------------------- convex_hull (qhull options)

def _options_of(exc: QhullError) -> str:
    """qhull's "Options selected" paragraph of an error message (it names each option used)."""
    text = str(exc)
    return text[text.index("Options selected"):]


@pytest.mark.parametrize("d", [2, 3, 4, 5, 6])
def test_flat_point_sets_fail_with_the_documented_qhull_options(d):
    """A hyperplane's points: below 5-D qhull runs with its defaults and the flatness error is
    not retried (the error is that of the default run: no ``Q12``, no ``Qx``); from 5-D on it
    runs with ``Qx Q12`` at once (the error names both)."""
    with pytest.raises(QhullError) as info:
        convex_hull(_flat(d))
    opts = _options_of(info.value)
    assert str(info.value).startswith("QH6154")
    if d < 5:
        assert "Q12-allow-wide" not in opts and "Qxact-merge" not in opts
    else:
        assert "Q12-allow-wide" in opts and "Qxact-merge" in opts


def test_a_4d_topology_error_is_retried_with_q12():
    """20 points in 4-D: 10 on the unit sphere, each with a twin 2e-13 away (dupridges). qhull's
    defaults stop with a topology error (QH6271 "wide merge"); ``convex_hull`` retries with
    ``Qx Q12`` and gets the hull: every point inside it, its vertices input points, its volume
    that of the 10 sphere points alone (the twins move it by ~1e-13)."""
    rng = np.random.default_rng(301)
    P = rng.normal(size=(10, 4))
    P /= np.linalg.norm(P, axis=1, keepdims=True)
    V = np.vstack([P, P + rng.normal(size=P.shape) * 2e-13])
    with pytest.raises(QhullError, match="topology error"):
        ConvexHull(V)  # the case the retry is for (else this test checks nothing)
    hull = convex_hull(V)
    assert hull.volume == pytest.approx(ConvexHull(P).volume, rel=1e-9)
    assert np.all(V @ hull.equations[:, :-1].T + hull.equations[:, -1] <= 1e-9)
    P4 = polytope_from_vertices(V, "twins")
    assert P4.volume == pytest.approx(ConvexHull(P).volume, rel=1e-9)
