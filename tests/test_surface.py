"""Supporting surfaces (wrenchplan/surfaces/): closest point and surface error for planes
with and without u/v bounds and for bars, against hand computations and brute-force sampling
of the surface."""

from __future__ import annotations

import numpy as np
import pytest

from wrenchplan.surfaces import BarSurface, PlaneSurface, Surface, closest_point, surface_error

# the left support wall of the reference tasks: x = -0.7 m, inward normal -x (robot -> wall)
WALL_POINT = np.array([-0.7, 0.1, 1.5])
WALL_NORMAL = np.array([-1.0, 0.0, 0.0])
U = np.array([0.0, 1.0, 0.0])  # v = n x u = (0, 0, -1)


def _wall(u_bounds=None, v_bounds=None, u_axis=U):
    return PlaneSurface(WALL_POINT, WALL_NORMAL, u_axis, u_bounds, v_bounds)


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _tilted(u_bounds=None, v_bounds=None):
    """A plane with a normal along no axis and an in-plane u axis (as io/task_file builds it)."""
    n = _unit([0.3, -0.8, 0.5])
    u = np.array([1.0, 0.2, -0.4])
    u = _unit(u - (u @ n) * n)
    return PlaneSurface(np.array([0.2, -0.3, 1.1]), n, u, u_bounds, v_bounds)


def _rect_samples(s: Surface, k: int = 401, pad: float = 0.0):
    """Grid over the bounded rectangle (``pad`` [m] added to free directions)."""
    ub = s.u_bounds if s.u_bounds is not None else (-pad, pad)
    vb = s.v_bounds if s.v_bounds is not None else (-pad, pad)
    cu, cv = np.meshgrid(np.linspace(*ub, k), np.linspace(*vb, k))
    return s.point + cu.reshape(-1, 1) * s.u_axis + cv.reshape(-1, 1) * s.v_axis


def test_v_axis_is_normal_cross_u():
    s = _wall()
    np.testing.assert_allclose(s.v_axis, [0.0, 0.0, -1.0])
    t = _tilted()
    np.testing.assert_allclose(t.v_axis, np.cross(t.normal, t.u_axis))
    assert abs(t.v_axis @ t.normal) < 1e-15 and abs(t.v_axis @ t.u_axis) < 1e-15


@pytest.mark.parametrize("u_axis", [None, U])
def test_unbounded_plane_is_the_orthogonal_projection(u_axis):
    s = _wall(u_axis=u_axis)
    p = np.array([0.2, 0.3, 1.4])  # 0.9 m in front of the wall, on the robot side
    np.testing.assert_allclose(closest_point(s, p), [-0.7, 0.3, 1.4], atol=1e-15)
    assert surface_error(s, p) == pytest.approx(0.9, abs=1e-15)
    q = np.array([-1.0, -2.0, 0.0])  # behind the wall: the distance is unsigned
    np.testing.assert_allclose(closest_point(s, q), [-0.7, -2.0, 0.0], atol=1e-15)
    assert surface_error(s, q) == pytest.approx(0.3, abs=1e-15)


def test_tilted_unbounded_plane_properties():
    s = _tilted()
    rng = np.random.default_rng(3)
    for p in rng.uniform(-2, 2, size=(50, 3)):
        x = closest_point(s, p)
        assert abs((x - s.point) @ s.normal) < 1e-12  # on the plane
        np.testing.assert_allclose(np.cross(p - x, s.normal), 0.0, atol=1e-12)  # along the normal
        assert surface_error(s, p) == pytest.approx(abs((p - s.point) @ s.normal), abs=1e-12)


def test_bounded_rectangle_hand_computation():
    s = _wall(u_bounds=(-0.2, 0.2), v_bounds=(-0.1, 0.3))
    # p: u = 0.5 - 0.1 = 0.4 -> clipped to 0.2; v = -(z - 1.5) = 0.5 -> clipped to 0.3
    p = np.array([0.1, 0.5, 1.0])
    expected = WALL_POINT + 0.2 * U + 0.3 * np.array([0.0, 0.0, -1.0])  # (-0.7, 0.3, 1.2)
    np.testing.assert_allclose(closest_point(s, p), expected, atol=1e-15)
    np.testing.assert_allclose(expected, [-0.7, 0.3, 1.2], atol=1e-15)
    assert surface_error(s, p) == pytest.approx(np.sqrt(0.8**2 + 0.2**2 + 0.2**2), abs=1e-14)
    # inside the bounds: plain projection
    p_in = np.array([0.0, 0.15, 1.45])
    np.testing.assert_allclose(closest_point(s, p_in), [-0.7, 0.15, 1.45], atol=1e-15)
    assert surface_error(s, p_in) == pytest.approx(0.7, abs=1e-15)
    # below the lower v bound only
    p_low = np.array([-0.7, 0.0, 1.7])  # v = -0.2 < -0.1, u = -0.1 in bounds
    np.testing.assert_allclose(closest_point(s, p_low), [-0.7, 0.0, 1.6], atol=1e-15)
    assert surface_error(s, p_low) == pytest.approx(0.1, abs=1e-14)


def test_one_sided_bounds_leave_the_other_axis_free():
    s = _wall(u_bounds=(-0.2, 0.2))
    p = np.array([0.0, 1.1, -3.0])
    np.testing.assert_allclose(closest_point(s, p), [-0.7, 0.3, -3.0], atol=1e-14)  # u = 1.0 -> 0.2
    s = _wall(v_bounds=(0.0, 0.5))
    np.testing.assert_allclose(closest_point(s, p), [-0.7, 1.1, 1.0], atol=1e-14)  # v = 4.5 -> 0.5


@pytest.mark.parametrize("make", [
    lambda: _wall(u_bounds=(-0.2, 0.2), v_bounds=(-0.1, 0.3)),
    lambda: _tilted(u_bounds=(-0.3, 0.1), v_bounds=(0.05, 0.25)),
    lambda: _tilted(u_bounds=(-0.3, 0.1)),
])
def test_bounded_plane_against_brute_force_sampling(make):
    s = make()
    k = 201
    pad = 3.0  # free directions sampled wide enough to contain every closest point below
    S = _rect_samples(s, k, pad)
    spans = [np.ptp(s.u_bounds if s.u_bounds else (-pad, pad)), np.ptp(s.v_bounds if s.v_bounds else (-pad, pad))]
    h = 0.5 * np.hypot(*spans) / (k - 1)  # half the grid diagonal: worst sampling gap
    rng = np.random.default_rng(11)
    P = s.point + rng.uniform(-1.0, 1.0, size=(25, 3))
    for p in P:
        x = closest_point(s, p)
        e = surface_error(s, p)
        d = np.linalg.norm(S - p, axis=1)
        # x is on the surface ...
        r = x - s.point
        assert abs(r @ s.normal) < 1e-12
        for axis, bounds in ((s.u_axis, s.u_bounds), (s.v_axis, s.v_bounds)):
            if bounds is not None:
                assert bounds[0] - 1e-12 <= r @ axis <= bounds[1] + 1e-12
        # ... and no sample of the surface is closer; the nearest sample is within the grid gap
        assert e <= d.min() + 1e-12
        assert d.min() - e <= h + 1e-12
        # projection on a convex set: |s - p|^2 >= e^2 + |s - x|^2 for every s, so the nearest
        # sample is within sqrt(2 e h + h^2) of x
        assert np.linalg.norm(S[np.argmin(d)] - x) <= np.sqrt(2 * e * h + h * h) + 1e-9
        assert np.all(d**2 >= e**2 + np.sum((S - x) ** 2, axis=1) - 1e-12)


def test_points_on_the_surface_have_zero_error():
    s = _tilted(u_bounds=(-0.3, 0.1), v_bounds=(0.05, 0.25))
    for cu, cv in [(-0.3, 0.05), (0.1, 0.25), (0.0, 0.1)]:
        p = s.point + cu * s.u_axis + cv * s.v_axis
        np.testing.assert_allclose(closest_point(s, p), p, atol=1e-15)
        assert surface_error(s, p) < 1e-15


BAR = BarSurface(np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 1.0]))


@pytest.mark.parametrize("p,expected,err", [
    ([0.3, 0.4, 1.0], [0.3, 0.0, 1.0], 0.4),            # beside the middle: perpendicular foot
    ([0.5, 0.0, 1.0], [0.5, 0.0, 1.0], 0.0),            # on the bar
    ([-1.0, 1.0, 1.0], [0.0, 0.0, 1.0], np.sqrt(2.0)),  # beyond the start: the start point
    ([2.0, 0.0, 2.0], [1.0, 0.0, 1.0], np.sqrt(2.0)),   # beyond the end: the end point
    ([1.0, -0.3, 0.6], [1.0, 0.0, 1.0], 0.5),           # exactly above the end
])
def test_bar_hand_computation(p, expected, err):
    p = np.array(p)
    np.testing.assert_allclose(closest_point(BAR, p), expected, atol=1e-15)
    assert surface_error(BAR, p) == pytest.approx(err, abs=1e-14)


def test_slanted_bar_against_brute_force_sampling():
    a, b = np.array([0.4, -0.2, 1.3]), np.array([0.9, 0.35, 1.05])  # a 0.78 m pipe
    bar = BarSurface(a, b)
    t = np.linspace(0.0, 1.0, 20001)
    S = a + t[:, None] * (b - a)
    h = 0.5 * np.linalg.norm(b - a) / (len(t) - 1)
    rng = np.random.default_rng(5)
    for p in rng.uniform(-0.5, 2.0, size=(60, 3)):
        x = closest_point(bar, p)
        e = surface_error(bar, p)
        d = np.linalg.norm(S - p, axis=1)
        assert e <= d.min() + 1e-12 and d.min() - e <= h + 1e-12
        s = (x - a) @ (b - a) / ((b - a) @ (b - a))
        assert -1e-12 <= s <= 1 + 1e-12
        np.testing.assert_allclose(np.cross(x - a, b - a), 0.0, atol=1e-12)  # on the segment's line
        if 1e-9 < s < 1 - 1e-9:  # interior foot: p - x perpendicular to the bar
            assert abs((p - x) @ (b - a)) < 1e-12


def test_non_unit_normal_gives_the_same_closest_point():
    p = np.array([0.2, 0.3, 1.4])
    s = PlaneSurface(WALL_POINT, 2.0 * WALL_NORMAL)
    np.testing.assert_allclose(closest_point(s, p), [-0.7, 0.3, 1.4], atol=1e-12)
