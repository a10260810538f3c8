"""Exact numbers of the task wrench space (issue 27; wrenchplan/statics/wrench_space.py): the
halfspaces of ``W_e^tau`` (thesis 3.21) with an active margin, the clip box, coordinate
sections and every member of :func:`wrench_polytopes` (``W_e^d``, ``W_e^tau``, ``W_e^c`` (3.24),
``W_e`` (3.26)) compared with hand computations: plain loops over the joints and a brute-force
vertex enumeration (every triple of planes, solved and kept when it satisfies all the others)
that shares no code with qhull. The names of the sets are asserted verbatim: they label the
meshes and the report (docs/method.md, "The task wrench space").
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from wrenchplan.contacts import BilateralContact
from wrenchplan.statics.polytope import box_halfspaces, polytope_from_halfspaces, polytope_from_vertices
from wrenchplan.statics.response import TorqueBox, VertexResponse
from wrenchplan.statics.wrench_space import clip_box, section, torque_halfspaces, wrench_polytopes

# a 3-joint, 3-row task with non-symmetric maps and a torque box not centred on tau_a*
F_E0 = np.array([10.0, -5.0, 3.0])                                   # f_e* [N]
TAU_A0 = np.array([1.0, -2.0, 0.5])                                  # tau_a* [N m]
B_TAU = np.array([[2.0, 0.5, 0.0], [0.0, 1.0, -0.3], [0.2, 0.0, 1.5]])  # [N m / N]
BOX = TorqueBox(np.array([-9.0, -6.0, -4.0]), np.array([7.0, 8.0, 5.0]), ("j1", "j2", "j3"), ("N m",) * 3)
F_C0 = np.array([2.0, -3.0, 4.0])                                    # f_c* [N]
B_C = np.array([[0.9, 0.3, 0.0], [0.0, -1.1, 0.4], [0.5, 0.0, 0.7]])  # [N / N]
ALPHA = 7.0
CONTACT = BilateralContact(3, np.array([0.0, 0.0, 1.0]), alpha=ALPHA)
# W_e^d: a box off-centre from f_e* (so its centre is not f_e*), half-widths differing per axis
D_CENTRE = F_E0 + np.array([1.0, -0.5, 0.5])
D_HALF = np.array([3.0, 2.0, 1.0])
DESIRED = np.array([D_CENTRE + np.array(s) * D_HALF for s in itertools.product((-1.0, 1.0), repeat=3)])
# a clip box that cuts W_e^tau, W_e^c and W_e (on the -x side and the +z side)
CLIP = (F_E0 - np.array([5.0, 20.0, 20.0]), F_E0 + np.array([20.0, 20.0, 3.0]))


def _response(with_contact=True):
    return VertexResponse(F_E0, TAU_A0, B_TAU, F_C0 if with_contact else None, B_C if with_contact else None)


def _hand_torque_rows(margin=0.0):
    """Rows ``(a, beta)`` of ``a . f_e <= beta`` for ``tau_min + m <= tau_a* + B_tau (f_e - f_e*) <= tau_max - m``
    (3.21), written out joint by joint."""
    rows = []
    for i in range(3):
        a = B_TAU[i]
        offset = TAU_A0[i] - float(a @ F_E0)            # tau_i = offset + a . f_e
        rows.append((a, BOX.tau_max[i] - margin - offset))
        rows.append((-a, offset - BOX.tau_min[i] - margin))
    return rows


def _hand_contact_rows():
    """Rows of ``|f_c*,j + B_c,j (f_e - f_e*)| <= alpha`` (3.24 for the bilateral box of 3.5)."""
    rows = []
    for j in range(3):
        a = B_C[j]
        offset = F_C0[j] - float(a @ F_E0)
        rows.append((a, ALPHA - offset))
        rows.append((-a, ALPHA + offset))
    return rows


def _hand_box_rows(lo, hi):
    rows = []
    for k in range(3):
        e = np.zeros(3)
        e[k] = 1.0
        rows += [(e, hi[k]), (-e, -lo[k])]
    return rows


def _hand_vertices(rows, tol=1e-9):
    """Vertices of ``{x : a . x <= beta for every row}`` by brute force: each triple of planes with
    a non-singular normal matrix is solved, and the point kept when it satisfies every row."""
    A = np.array([r[0] for r in rows])
    b = np.array([r[1] for r in rows])
    found = []
    for i, j, k in itertools.combinations(range(len(rows)), 3):
        M = A[[i, j, k]]
        if abs(np.linalg.det(M)) < 1e-10:
            continue
        x = np.linalg.solve(M, b[[i, j, k]])
        if np.all(A @ x <= b + tol * max(1.0, np.abs(b).max())):
            if not any(np.allclose(x, y, atol=1e-8) for y in found):
                found.append(x)
    return np.array(found)


def _assert_same_vertices(V, W, atol=1e-7):
    assert len(V) == len(W), (len(V), len(W))
    for w in W:
        assert np.min(np.linalg.norm(V - w, axis=1)) <= atol, w
    for v in V:
        assert np.min(np.linalg.norm(W - v, axis=1)) <= atol, v


# ---------------------------------------------------------------- torque_halfspaces (3.21)

@pytest.mark.parametrize("margin", [0.0, 0.5, 1.25])
def test_torque_halfspaces_equal_the_joint_by_joint_rows(margin):
    """``A, b`` of (3.21) with the margin ``m`` taken off both limits: the first ``n_a`` rows are
    the upper limits ``B_tau f_e <= tau_max - m - (tau_a* - B_tau f_e*)``, the next the lower ones."""
    A, b = torque_halfspaces(TAU_A0, B_TAU, F_E0, BOX.tau_min, BOX.tau_max, margin)
    rows = _hand_torque_rows(margin)
    upper, lower = rows[0::2], rows[1::2]
    np.testing.assert_allclose(A, np.array([r[0] for r in upper + lower]), rtol=0, atol=1e-14)
    np.testing.assert_allclose(b, np.array([r[1] for r in upper + lower]), rtol=0, atol=1e-12)
    # hand numbers of joint 1 (upper: 7 - m - (1 - (20 - 2.5)) = 23.5 - m; lower: -16.5 + 9 - m)
    assert b[0] == pytest.approx(23.5 - margin, abs=1e-12)
    assert b[3] == pytest.approx(-7.5 - margin, abs=1e-12)


def test_torque_halfspaces_classify_points_by_their_torques():
    """A point satisfies ``A f_e <= b`` exactly when its affine torque stays ``margin`` inside both
    limits; probe points at torques a hair inside and outside each shrunk limit."""
    m = 0.75
    A, b = torque_halfspaces(TAU_A0, B_TAU, F_E0, BOX.tau_min, BOX.tau_max, m)
    Binv = np.linalg.inv(B_TAU)
    mid = 0.5 * (BOX.tau_min + BOX.tau_max)
    for i in range(3):
        for limit, sign in ((BOX.tau_max[i] - m, 1.0), (BOX.tau_min[i] + m, -1.0)):
            for eps, inside in ((-1e-6, True), (1e-6, False)):
                tau = mid.copy()
                tau[i] = limit + sign * eps
                f = F_E0 + Binv @ (tau - TAU_A0)
                assert bool(np.all(A @ f <= b)) is inside, (i, limit, eps)


# ---------------------------------------------------------------- clip_box

def test_clip_box_half_width_is_four_times_the_largest_extent():
    """Default ``factor = 4``: per-axis extents (20, 3, 7) of ``W_e^d`` about ``f_e*`` give one
    half-width ``4 * 20 = 80`` on every axis (above the 50 N floor)."""
    nominal = np.array([1.0, -2.0, 3.0])
    V = nominal + np.array([[20.0, 0.0, -7.0], [-4.0, 3.0, 0.0], [0.0, -1.0, 2.0], [5.0, 0.0, 0.0]])
    lo, hi = clip_box(V, nominal)
    np.testing.assert_allclose(lo, nominal - 80.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(hi, nominal + 80.0, rtol=0, atol=1e-12)
    lo, hi = clip_box(V, nominal, factor=2.5, floor=10.0)
    np.testing.assert_allclose(hi - nominal, 50.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(nominal - lo, 50.0, rtol=0, atol=1e-12)


def test_clip_box_floor_applies_below_it():
    """Extents (5, 1, 2): ``4 * 5 = 20 < 50``, the half-width is the 50 N floor; with a floor of 12
    it is 20 again, and with a 30 N extent it is 120 (floor left behind)."""
    nominal = np.array([0.0, 10.0, -4.0])
    V = nominal + np.array([[5.0, 1.0, 0.0], [-2.0, 0.0, 2.0], [0.0, -1.0, -2.0]])
    lo, hi = clip_box(V, nominal)
    np.testing.assert_allclose(hi - nominal, 50.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(lo - nominal, -50.0, rtol=0, atol=1e-12)
    _, hi = clip_box(V, nominal, floor=12.0)
    np.testing.assert_allclose(hi - nominal, 20.0, rtol=0, atol=1e-12)
    _, hi = clip_box(nominal + np.array([[0.0, -30.0, 0.0], [1.0, 0.0, 1.0]]), nominal)
    np.testing.assert_allclose(hi - nominal, 120.0, rtol=0, atol=1e-12)


def test_default_clip_of_wrench_polytopes():
    """Without ``clip`` the box is :func:`clip_box` of ``W_e^d`` about ``f_e*``: the extents of
    ``DESIRED`` are (4, 2.5, 1.5), so the half-width is the 50 N floor."""
    P = wrench_polytopes(DESIRED, _response(), BOX, CONTACT)
    np.testing.assert_allclose(P.clip_lower, F_E0 - 50.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(P.clip_upper, F_E0 + 50.0, rtol=0, atol=1e-12)
    # a wider W_e^d (extent 15 on y): 4 * 15 = 60
    wide = DESIRED.copy()
    wide[0, 1] = F_E0[1] - 15.0
    P = wrench_polytopes(wide, _response(False), BOX)
    np.testing.assert_allclose(P.clip_upper, F_E0 + 60.0, rtol=0, atol=1e-12)


# ---------------------------------------------------------------- section

def test_section_of_a_simplex():
    """``{x, y, z >= 0, x + 2 y + z <= 4}`` at ``z = 1`` is the triangle (0,0), (3,0), (0,1.5)
    of area 2.25 in (x, y); at ``x = 1`` the triangle (0,0), (1.5,0), (0,3) in (y, z). The
    section keeps the name it is given (the report's labels)."""
    A = np.array([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 2.0, 1.0]])
    b = np.array([0.0, 0.0, 0.0, 4.0])
    P = polytope_from_halfspaces(A, b, "simplex")
    S = section(P, np.array([2]), np.array([1.0]), "W_e:force")
    assert S.name == "W_e:force"
    assert S.dim == 2
    _assert_same_vertices(S.vertices, np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 1.5]]), atol=1e-9)
    assert S.volume == pytest.approx(2.25, rel=1e-12)
    S = section(P, np.array([0]), np.array([1.0]), "x=1")
    assert S.name == "x=1"
    _assert_same_vertices(S.vertices, np.array([[0.0, 0.0], [1.5, 0.0], [0.0, 3.0]]), atol=1e-9)


def test_section_of_a_6d_box_keeps_the_free_coordinates():
    """The moment section of a 6-D box (forces fixed) is the moment box, named as asked."""
    lo = np.array([-1.0, -2.0, -3.0, -0.1, -0.2, -0.3])
    hi = np.array([1.0, 2.0, 3.0, 0.4, 0.5, 0.6])
    P = polytope_from_halfspaces(*box_halfspaces(lo, hi), "W_e")
    S = section(P, np.arange(3), np.array([0.5, 0.0, -1.0]), "W_e:moment")
    assert S.name == "W_e:moment"
    corners = np.array(list(itertools.product(*zip(lo[3:], hi[3:]))))
    _assert_same_vertices(S.vertices, corners, atol=1e-9)


# ---------------------------------------------------------------- wrench_polytopes

@pytest.mark.parametrize("clip", [None, CLIP], ids=["default-clip", "cutting-clip"])
def test_every_member_with_contact(clip):
    """``W_e^d`` is the hull of the desired vertices; ``W_e^tau`` = (3.21) and the clip box;
    ``W_e^c`` = (3.24) and the clip box; ``W_e`` = both and the clip box (3.26) -- each compared
    with the brute-force vertices of the hand rows, each with its reported name, and each
    built from the hint ``centre of W_e^d`` (its ``interior``, used again by ``coverage``)."""
    P = wrench_polytopes(DESIRED, _response(), BOX, CONTACT, clip)
    lo, hi = (P.clip_lower, P.clip_upper)
    if clip is not None:
        np.testing.assert_array_equal(lo, clip[0])
        np.testing.assert_array_equal(hi, clip[1])
    box_rows = _hand_box_rows(lo, hi)
    assert P.desired.name == "W_e_d"
    assert P.torque.name == "W_e_tau"
    assert P.contact is not None and P.contact.name == "W_e_c"
    assert P.feasible.name == "W_e"
    _assert_same_vertices(P.desired.vertices, DESIRED, atol=1e-12)
    assert P.desired.volume == pytest.approx(48.0, rel=1e-12)
    T = _hand_vertices(_hand_torque_rows() + box_rows)
    C = _hand_vertices(_hand_contact_rows() + box_rows)
    W = _hand_vertices(_hand_torque_rows() + _hand_contact_rows() + box_rows)
    _assert_same_vertices(P.torque.vertices, T)
    _assert_same_vertices(P.contact.vertices, C)
    _assert_same_vertices(P.feasible.vertices, W)
    # the sets differ (so a member swapped for another would be noticed)
    assert len({len(T), len(C), len(W)}) > 1 or not np.allclose(np.sort(T, axis=0), np.sort(W, axis=0))
    assert P.feasible.volume < min(P.torque.volume, P.contact.volume)
    # qhull was seeded with the centre of W_e^d (inside every set here), not a Chebyshev centre
    np.testing.assert_array_equal(P.desired.interior, D_CENTRE)
    for poly in (P.torque, P.contact, P.feasible):
        np.testing.assert_array_equal(poly.interior, D_CENTRE)
    assert P.touches_clip(P.feasible) is (clip is not None)


@pytest.mark.parametrize("contact,with_contact", [(None, True), (CONTACT, False), (None, False)],
                         ids=["no-model", "no-contact-part", "neither"])
def test_without_contact_W_e_is_the_torque_set(contact, with_contact):
    """No contact model, or a response without a contact part (``f_c0 = None``): ``contact`` is
    None and ``W_e`` = ``W_e^tau`` (3.21 and the clip box), named ``W_e``, seeded with the
    centre of ``W_e^d``."""
    P = wrench_polytopes(DESIRED, _response(with_contact), BOX, contact, CLIP)
    assert P.contact is None
    assert P.desired.name == "W_e_d" and P.torque.name == "W_e_tau" and P.feasible.name == "W_e"
    T = _hand_vertices(_hand_torque_rows() + _hand_box_rows(*CLIP))
    _assert_same_vertices(P.torque.vertices, T)
    _assert_same_vertices(P.feasible.vertices, T)
    np.testing.assert_allclose(P.feasible.A, P.torque.A, rtol=0, atol=1e-14)
    np.testing.assert_allclose(P.feasible.b, P.torque.b, rtol=0, atol=1e-12)
    _assert_same_vertices(P.desired.vertices, DESIRED, atol=1e-12)
    np.testing.assert_array_equal(P.torque.interior, D_CENTRE)
    np.testing.assert_array_equal(P.feasible.interior, D_CENTRE)
    np.testing.assert_array_equal(P.clip_lower, CLIP[0])
    np.testing.assert_array_equal(P.clip_upper, CLIP[1])


def test_desired_member_is_the_vertex_polytope():
    """``desired`` equals ``polytope_from_vertices(V, "W_e_d")`` field by field (H-rep, vertices)."""
    P = wrench_polytopes(DESIRED, _response(), BOX, CONTACT)
    ref = polytope_from_vertices(DESIRED, "W_e_d")
    assert P.desired.name == ref.name == "W_e_d"
    np.testing.assert_array_equal(P.desired.A, ref.A)
    np.testing.assert_array_equal(P.desired.b, ref.b)
    np.testing.assert_array_equal(P.desired.vertices, ref.vertices)
