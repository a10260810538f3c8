"""Desired wrench sets (wrenchplan/statics/wrench_set.py): simplex, vertex, box, cone and sample sets
against hand computations (vertices, nominal, volumes), and degeneracy detection."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from wrenchplan.errors import NumericalError
from wrenchplan.statics.polytope import polytope_from_vertices
from wrenchplan.statics.wrench_set import box_set, cone_set, degeneracy, sample_set, simplex_set, vertex_set

NOMINAL = np.array([15.0, 0.0, -5.0])  # [N]


def _rows(V):
    """The set of rows of ``V`` (order- and duplicate-free)."""
    return {tuple(np.round(v, 12)) for v in np.atleast_2d(V)}


def test_simplex_vertices_are_nominal_and_nominal_plus_each_delta():
    deltas = np.array([[10.0, 0.0, 0.0], [0.0, 8.0, 0.0], [-2.0, 1.0, 6.0]])
    s = simplex_set(NOMINAL, deltas)
    assert s.kind == "simplex" and s.dim == 3
    np.testing.assert_array_equal(s.nominal, NOMINAL)
    np.testing.assert_array_equal(s.vertices, np.vstack([NOMINAL, NOMINAL + deltas]))
    # volume of conv{0, d1, d2, d3} = |det| / 3!
    vol = abs(np.linalg.det(deltas)) / 6.0
    assert vol == pytest.approx(80.0)
    assert polytope_from_vertices(s.vertices).volume == pytest.approx(vol, rel=1e-12)
    # results hand out frozen arrays
    with pytest.raises(ValueError):
        s.vertices[0, 0] = 1.0
    with pytest.raises(ValueError):
        s.nominal[0] = 1.0


def test_simplex_with_a_single_delta_and_with_a_zero_delta():
    one = simplex_set(NOMINAL, np.array([0.0, 0.0, 3.0]))
    np.testing.assert_array_equal(one.vertices, [NOMINAL, NOMINAL + [0.0, 0.0, 3.0]])
    # a zero delta adds no new wrench: f_e* is listed once (issue 8: deduplicated vertices), in order
    deltas = np.array([[0.0, 0.0, 0.0], [5.0, 0.0, 0.0], [0.0, 5.0, 0.0], [0.0, 0.0, 5.0]])
    s = simplex_set(NOMINAL, deltas)
    np.testing.assert_array_equal(s.vertices, np.vstack([NOMINAL, NOMINAL + deltas[1:]]))
    np.testing.assert_array_equal(s.nominal, NOMINAL)
    assert degeneracy(s.vertices) is None
    assert polytope_from_vertices(s.vertices).volume == pytest.approx(125.0 / 6.0, rel=1e-12)


def test_vertex_set_nominal_given_or_mean():
    V = np.array([[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0, 4.0, 0.0], [0.0, 0.0, 4.0]])
    s = vertex_set(V)
    assert s.kind == "vertices"
    np.testing.assert_array_equal(s.vertices, V)
    np.testing.assert_allclose(s.nominal, [1.0, 1.0, 1.0])
    s = vertex_set(V, np.array([0.5, 0.5, 0.5]))
    np.testing.assert_array_equal(s.nominal, [0.5, 0.5, 0.5])


@pytest.mark.parametrize("d", [2, 3, 6])
def test_box_corners(d):
    nominal = np.arange(d, dtype=float) - 2.0
    half = 1.0 + 0.5 * np.arange(d)
    s = box_set(nominal, half)
    assert s.kind == "box" and s.vertices.shape == (2**d, d)
    assert len(_rows(s.vertices)) == 2**d  # all corners distinct
    expected = {tuple(np.round(nominal + np.array(sg) * half, 12)) for sg in itertools.product((-1, 1), repeat=d)}
    assert _rows(s.vertices) == expected
    np.testing.assert_allclose(s.vertices.mean(axis=0), nominal, atol=1e-12)
    np.testing.assert_array_equal(s.nominal, nominal)
    assert ConvexHull(s.vertices).volume == pytest.approx(np.prod(2 * half), rel=1e-10)


@pytest.mark.parametrize("facets", [3, 8, 16])
def test_cone_ring_circumscribes_the_round_cone(facets):
    axis = np.array([2.0, 0.0, 0.0])  # not unit: the set must use its direction only
    nominal = np.array([5.0, 1.0, -2.0])
    max_push, tangential = 30.0, 6.0
    s = cone_set(nominal, axis, max_push, tangential, facets)
    a = axis / np.linalg.norm(axis)
    assert s.kind == "cone" and s.vertices.shape == (1 + facets, 3)
    np.testing.assert_array_equal(s.vertices[0], nominal)
    np.testing.assert_array_equal(s.nominal, nominal)
    ring = s.vertices[1:]
    # the ring lies in the plane f . a = max_push, centred on the axis through f_e*
    np.testing.assert_allclose(ring @ a, max_push, atol=1e-12)
    centre = nominal + (max_push - nominal @ a) * a
    np.testing.assert_allclose(ring.mean(axis=0), centre, atol=1e-12)
    # a regular polygon whose edge midpoints touch the circle of radius `tangential`
    R = tangential / math.cos(math.pi / facets)
    np.testing.assert_allclose(np.linalg.norm(ring - centre, axis=1), R, rtol=1e-12)
    mids = 0.5 * (ring + np.roll(ring, -1, axis=0))
    np.testing.assert_allclose(np.linalg.norm(mids - centre, axis=1), tangential, rtol=1e-12)
    # pyramid volume: (1/3) * polygon area k r^2 tan(pi/k) * height
    height = max_push - nominal @ a
    vol = facets * tangential**2 * math.tan(math.pi / facets) * height / 3.0
    P = polytope_from_vertices(s.vertices)
    assert P.volume == pytest.approx(vol, rel=1e-10)
    # it contains the round cone it stands for: apex to the circle of radius `tangential`
    T = np.linalg.svd(np.eye(3) - np.outer(a, a))[0][:, :2].T  # two unit vectors orthogonal to a
    ang = np.linspace(0.0, 2 * np.pi, 361)
    circle = centre + tangential * (np.cos(ang)[:, None] * T[0] + np.sin(ang)[:, None] * T[1])
    t = np.linspace(0.0, 1.0, 11)[:, None, None]
    cone = (nominal + t * (circle - nominal)).reshape(-1, 3)
    assert P.contains(cone, tol=1e-9).all()
    # ... but only just: the circle of a slightly larger radius sticks out
    bigger = centre + 1.01 * R * (np.cos(ang)[:, None] * T[0] + np.sin(ang)[:, None] * T[1])
    assert not P.contains(bigger, tol=1e-9).any()


def test_cone_with_a_unit_or_scaled_axis_is_the_same_set():
    a = np.array([0.0, 0.6, -0.8])
    s1 = cone_set(NOMINAL, a, 20.0, 4.0)
    s2 = cone_set(NOMINAL, 7.0 * a, 20.0, 4.0)
    np.testing.assert_allclose(s1.vertices, s2.vertices, atol=1e-12)


def test_sample_set_keeps_hull_vertices_and_weighted_mean():
    cube = np.array(list(itertools.product((0.0, 2.0), repeat=3)))
    inner = np.array([[1.0, 1.0, 1.0], [0.5, 1.5, 1.0], [1.0, 1.0, 2.0]])  # the last is on a face
    P = np.vstack([cube, inner])
    s = sample_set(P)
    assert s.kind == "samples"
    assert _rows(s.vertices) == _rows(cube)  # interior and face points are not vertices
    np.testing.assert_allclose(s.nominal, P.mean(axis=0))
    w = np.zeros(len(P))
    w[8], w[9] = 3.0, 1.0  # f_e* = (3 (1,1,1) + (0.5,1.5,1)) / 4
    s = sample_set(P, w)
    np.testing.assert_allclose(s.nominal, [0.875, 1.125, 1.0])
    assert _rows(s.vertices) == _rows(cube)


@pytest.mark.parametrize("V,message", [
    (np.zeros((3, 3)), "needs at least 4 points for a 3-D set, got 3"),
    (np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2], [-3, -3, -3.0]]), "points span only 1 of 3 dimensions"),
    (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0.3, 0.2, 0.0]]), "points span only 2 of 3 dimensions"),
    (np.ones((7, 6)), "points span only 0 of 6 dimensions"),
    (np.ones((5, 6)), "needs at least 7 points for a 6-D set, got 5"),
])
def test_degenerate_sets_are_named(V, message):
    assert degeneracy(V) == message


def test_degeneracy_of_the_built_sets():
    assert degeneracy(box_set(np.zeros(6), np.full(6, 2.0)).vertices) is None
    assert degeneracy(cone_set(NOMINAL, np.array([1.0, 0.0, 0.0]), 40.0, 5.0).vertices) is None
    # a simplex in a plane (deltas without a z component)
    flat = simplex_set(NOMINAL, np.array([[5.0, 0.0, 0.0], [0.0, 5.0, 0.0], [3.0, 3.0, 0.0]]))
    assert degeneracy(flat.vertices) == "points span only 2 of 3 dimensions"
    # 6-D simplex with six deltas, one of them zero: only 5 directions (6 distinct vertices)
    d6 = np.vstack([np.zeros(6), np.eye(6)[:5] * 4.0])
    assert degeneracy(np.vstack([np.zeros(6), d6])) == "points span only 5 of 6 dimensions"
    assert degeneracy(simplex_set(np.zeros(6), d6).vertices) == "needs at least 7 points for a 6-D set, got 6"
    assert degeneracy(simplex_set(np.zeros(6), np.eye(6) * 4.0).vertices) is None
    # a zero-height cone (max_push at the nominal's own axial force) is a flat disc plus its centre
    assert degeneracy(cone_set(NOMINAL, np.array([1.0, 0.0, 0.0]), 15.0, 5.0).vertices) == \
        "points span only 2 of 3 dimensions"


def test_degeneracy_is_relative_to_the_set_size():
    rng = np.random.default_rng(8)
    U = rng.normal(size=(10, 3))
    flat = U.copy()
    flat[:, 2] = 0.0
    for scale in (1e-4, 1.0, 1e4):
        assert degeneracy(scale * U) is None
        assert degeneracy(scale * flat + 7.0) == "points span only 2 of 3 dimensions"
    # a wrench set 1e-12 N thick on a 100 N scale is flat for all practical purposes
    thin = 100.0 * flat
    thin[:, 2] = 1e-12 * rng.normal(size=10)
    assert degeneracy(thin) == "points span only 2 of 3 dimensions"


def test_degeneracy_agrees_with_the_polytope_constructor():
    rng = np.random.default_rng(21)
    for k in range(30):
        d = 3 if k % 2 else 6
        rank = rng.integers(1, d + 1)
        V = rng.normal(size=(2 * d + 2, rank)) @ rng.normal(size=(rank, d)) * 10 + rng.normal(size=d)
        why = degeneracy(V)
        assert (why is None) == (rank == d)
        if why is None:
            assert polytope_from_vertices(V).volume > 0
        else:
            with pytest.raises(NumericalError):
                polytope_from_vertices(V)


def test_vertex_set_default_nominal_ignores_repeated_vertices():
    V = np.array([[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0, 4.0, 0.0], [0.0, 0.0, 4.0], [0.0, 0.0, 4.0]])
    s = vertex_set(V)
    assert s.vertices.shape == (4, 3)
    np.testing.assert_allclose(s.nominal, s.vertices.mean(axis=0))
