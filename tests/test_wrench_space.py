"""Wrench polytopes (wrenchplan/statics/wrench_space.py, polytope.py, contacts/): the sets agree
with the constraints evaluated directly from B_tau and B_c, the friction pyramid is inscribed
in the exact cone, and Polytope basics."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from wrenchplan.contacts import BilateralContact, FrictionContact, tangent_basis
from wrenchplan.statics.polytope import box_halfspaces, polytope_from_halfspaces, polytope_from_vertices
from wrenchplan.statics.stiffness import compute_stiffness_maps, effective_stiffness
from wrenchplan.statics.wrench_set import box_set
from wrenchplan.statics.response import TorqueBox, VertexResponse
from wrenchplan.statics.wrench_space import section, wrench_polytopes

from conftest import PANDA_READY, equilibrium_state

NORMAL = np.array([-1.0, 0.0, 0.0])  # support wall on the left, inward normal robot -> wall
CONTACTS = {
    "friction": FrictionContact(3, NORMAL, mu=0.5, pyramid_facets=8),
    "friction16": FrictionContact(3, NORMAL, mu=0.8, pyramid_facets=16),
    "box": BilateralContact(3, NORMAL, alpha=40.0),
    "box6": BilateralContact(6, NORMAL, alpha=40.0, alpha_moment=6.0),
}


def _pyramid_edges(contact):
    """Edge rays of the inscribed pyramid: n + mu (cos t_j t1 + sin t_j t2), t_j = 2 pi j / k
    (the library's facets are centred at t = 2 pi (j + 1/2) / k)."""
    T = tangent_basis(contact.normal)
    k = contact.pyramid_facets
    t = 2 * np.pi * np.arange(k) / k
    return contact.normal + contact.mu * (np.cos(t)[:, None] * T[0] + np.sin(t)[:, None] * T[1])


def _pyramid_normals(contact):
    """Outward facet normals of the cone spanned by consecutive edge rays."""
    R = _pyramid_edges(contact)
    N = np.cross(R, np.roll(R, -1, axis=0))
    # orient outward: the axis n must be inside (N . n <= 0)
    N *= -np.sign(N @ contact.normal)[:, None]
    return N / np.linalg.norm(N, axis=1, keepdims=True)


class Direct:
    """The constraints of W_e evaluated from the maps, as violations (> 0 means violated)."""

    def __init__(self, model, state, maps, f_e0, contact, clip):
        self.m, self.s, self.maps, self.f_e0, self.c, self.clip = model, state, maps, f_e0, contact, clip

    def tau(self, F):
        return self.s.tau_a + (F - self.f_e0) @ self.maps.B_tau.T

    def f_c(self, F):
        return self.s.f_c + (F - self.f_e0) @ self.maps.B_c.T

    def violations(self, F, cone="pyramid"):
        """(N, m) violations: torque upper/lower, contact, clip box."""
        F = np.atleast_2d(F)
        tau = self.tau(F)
        out = [tau - self.m.tau_max, self.m.tau_min - tau]
        fc = self.f_c(F)
        if self.c.type == "friction":
            fn = fc @ self.c.normal
            if cone == "exact":
                ft = np.linalg.norm(fc - np.outer(fn, self.c.normal), axis=1)
                out.append((ft - self.c.mu * fn)[:, None])
            else:
                out.append(fc @ _pyramid_normals(self.c).T)
        else:
            bound = np.array([self.c.alpha] * 3 + [self.c.alpha_moment] * (self.c.rows - 3))
            out += [fc - bound, -bound - fc]
        out += [F - self.clip[1], self.clip[0] - F]
        return np.hstack(out)


def _setup(model, contact, perturb_seed):
    q = np.concatenate([np.zeros(4), PANDA_READY, PANDA_READY])
    if perturb_seed is not None:
        q[4:] += np.random.default_rng(perturb_seed).uniform(-0.25, 0.25, 14)
    f_c = np.array([-20.0, 3.0, -2.0])  # inside both cones (mu 0.5 and 0.8) and the box
    if contact.rows == 6:
        f_c = np.concatenate([f_c, [0.5, -0.3, 0.2]])
    f_e = np.array([15.0, 0.0, -5.0])
    K_a = np.diag(6.0 * model.tau_lim)
    state = equilibrium_state(model, q, f_c, f_e, K_a)
    K_geo = model.geometric_stiffness(state.q, f_c, f_e).total
    Kbar = effective_stiffness(model.K_f_full(), model.embed_actuated(K_a), K_geo)
    maps = compute_stiffness_maps(
        Kbar, model.jacobian(state.q, model.task_frame, 3), model.act_idx, K_a, model.tau_lim,
        model.jacobian(state.q, model.support_frame, contact.rows),
    )
    desired = box_set(f_e, np.array([5.0, 5.0, 5.0]))
    polys = wrench_polytopes(desired.vertices, VertexResponse.from_maps(maps, f_e, state.tau_a, state.f_c),
                             TorqueBox.of(model), contact)
    direct = Direct(model, state, maps, f_e, contact, (polys.clip_lower, polys.clip_upper))
    return polys, direct


SETUPS = [(c, s) for c in CONTACTS for s in (None, 4)]


@pytest.fixture(scope="module")
def setups(dual_panda):
    return {(c, s): _setup(dual_panda, CONTACTS[c], s) for c, s in SETUPS}


@pytest.mark.parametrize("cname,seed", SETUPS)
def test_points_of_W_e_satisfy_every_constraint(setups, cname, seed):
    polys, direct = setups[(cname, seed)]
    W = polys.feasible
    assert not W.is_empty and W.volume > 0
    V = W.vertices
    tol = 1e-7 * np.abs(V).max()
    rng = np.random.default_rng(100)
    # vertices and random convex combinations of them
    lam = rng.dirichlet(np.ones(len(V)) * 0.3, size=400)
    P = np.vstack([V, lam @ V])
    for cone in ("pyramid", "exact"):
        if cone == "exact" and CONTACTS[cname].type != "friction":
            continue
        assert direct.violations(P, cone).max() <= tol
    # every vertex is tight on at least 3 constraints
    viol = direct.violations(V)
    assert np.all((np.abs(viol) <= tol).sum(axis=1) >= 3)
    # uniform in the bounding box, classified by contains()
    lo, hi = W.extent()
    Q = rng.uniform(lo, hi, size=(4000, 3))
    inside = W.contains(Q, tol=0.0)
    clearly_out = ~W.contains(Q, tol=1e-6 * np.abs(hi - lo).max())
    assert inside.sum() > 50 and clearly_out.sum() > 50
    assert direct.violations(Q[inside]).max() <= tol
    assert np.all(direct.violations(Q[clearly_out]).max(axis=1) > 0)


@pytest.mark.parametrize("cname,seed", SETUPS)
def test_points_just_outside_a_facet_violate_a_constraint(setups, cname, seed):
    polys, direct = setups[(cname, seed)]
    W = polys.feasible
    hull = ConvexHull(W.vertices)
    size = np.ptp(W.vertices, axis=0).max()
    step = 1e-4 * size
    centroids = W.vertices[hull.simplices].mean(axis=1)
    normals = hull.equations[:, :3]
    out = centroids + step * normals
    back = centroids - step * normals
    viol_out = direct.violations(out).max(axis=1)
    assert np.all(viol_out > 1e-9 * size), viol_out.min()
    assert direct.violations(back).max() <= 1e-9 * size
    # the same with the torque / contact sets separately
    for poly in (polys.torque, polys.contact):
        h = ConvexHull(poly.vertices)
        c = poly.vertices[h.simplices].mean(axis=1)
        assert not np.any(poly.contains(c + step * h.equations[:, :3], tol=0.0))
        assert np.all(poly.contains(c - step * h.equations[:, :3], tol=0.0))


def test_W_e_is_the_intersection(setups):
    polys, _ = setups[("friction", None)]
    inter = polys.torque.intersect(polys.contact)
    assert inter.volume == pytest.approx(polys.feasible.volume, rel=1e-9)
    assert polys.feasible.volume < min(polys.torque.volume, polys.contact.volume)


@pytest.mark.parametrize("k", (3, 4, 8, 16))
@pytest.mark.parametrize("normal", ([-1.0, 0.0, 0.0], [0.3, -0.8, 0.5], [0.0, 0.0, 1.0]))
def test_friction_pyramid_is_inscribed_in_the_cone(k, normal):
    n = np.array(normal) / np.linalg.norm(normal)
    mu = 0.6
    c = FrictionContact(3, n, mu=mu, pyramid_facets=k)
    A, b = c.halfspaces()
    np.testing.assert_array_equal(b, 0.0)
    # cut at f_n = 1
    P = polytope_from_halfspaces(np.vstack([A, n]), np.concatenate([b, [1.0]]))
    V = P.vertices
    assert len(V) == k + 1
    fn = V @ n
    ft = np.linalg.norm(V - np.outer(fn, n), axis=1)
    assert np.all(mu * fn - ft >= -1e-9)  # inside the exact cone
    base = V[fn > 0.5]
    assert len(base) == k
    np.testing.assert_allclose(mu * (base @ n), np.linalg.norm(base - np.outer(base @ n, n), axis=1), atol=1e-9)
    np.testing.assert_allclose(c.slacks(base), 0.0, atol=1e-9)  # touches along edges
    # the library's edges are the rays of _pyramid_edges
    E = _pyramid_edges(c)
    assert max(np.linalg.norm(base - e, axis=1).min() for e in E) < 1e-9
    # volume of a pyramid over the inscribed regular k-gon of radius mu
    assert P.volume == pytest.approx(k / 2 * mu ** 2 * np.sin(2 * np.pi / k) / 3, rel=1e-9)
    # a margin shrinks the pyramid: every point keeps at least `margin` of exact slack
    Am, bm = c.halfspaces(margin=0.1)
    Pm = polytope_from_halfspaces(np.vstack([Am, n]), np.concatenate([bm, [1.0]]))
    assert np.all(c.slacks(Pm.vertices) >= 0.1 - 1e-9)


def test_pyramid_facets_point_outward():
    c = CONTACTS["friction"]
    A, _ = c.halfspaces()
    assert np.all(A @ c.normal < 0)  # the axis is strictly inside
    assert np.all(A @ (-c.normal) > 0)  # the opposite ray is outside


def test_unit_cube():
    A, b = box_halfspaces(np.zeros(3), np.ones(3))
    P = polytope_from_halfspaces(A, b, "cube")
    assert P.volume == pytest.approx(1.0, rel=1e-12)
    corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    assert len(P.vertices) == 8
    np.testing.assert_allclose(np.unique(P.vertices, axis=0), corners, atol=1e-12)
    F = P.faces
    assert F.shape == (12, 3)
    V = P.vertices
    centre = V.mean(axis=0)
    for i, j, l in F:
        normal = np.cross(V[j] - V[i], V[l] - V[i])
        assert normal @ ((V[i] + V[j] + V[l]) / 3 - centre) > 0
    assert P.contains(np.array([[0.5, 0.5, 0.5], [1.0, 1.0, 1.0]])).all()
    assert not P.contains(np.array([[1.01, 0.5, 0.5]])).any()
    np.testing.assert_allclose(P.extent(), [[0, 0, 0], [1, 1, 1]], atol=1e-12)
    # intersection with a shifted copy
    A2, b2 = box_halfspaces(np.full(3, 0.5), np.full(3, 1.5))
    assert P.intersect(polytope_from_halfspaces(A2, b2)).volume == pytest.approx(0.125, rel=1e-9)
    # disjoint: empty
    A3, b3 = box_halfspaces(np.full(3, 2.0), np.full(3, 3.0))
    E = P.intersect(polytope_from_halfspaces(A3, b3))
    assert E.is_empty and E.volume == 0.0 and len(E.faces) == 0
    # V-representation round trip
    Q = polytope_from_vertices(corners)
    assert Q.volume == pytest.approx(1.0, rel=1e-12)
    assert Q.contains(np.array([[0.2, 0.9, 0.5]])).all() and not Q.contains(np.array([[0.2, 1.1, 0.5]])).any()


def test_faces_outward_on_an_irregular_polytope():
    rng = np.random.default_rng(8)
    pts = rng.normal(size=(30, 3)) * [3.0, 1.0, 0.3] + [5.0, -2.0, 1.0]
    P = polytope_from_vertices(pts)
    hull = ConvexHull(pts)
    assert P.volume == pytest.approx(hull.volume, rel=1e-12)
    V, F = P.vertices, P.faces
    # signed volume from the oriented faces equals the hull volume (outward orientation)
    signed = sum(np.dot(V[i], np.cross(V[j], V[l])) for i, j, l in F) / 6.0
    assert signed == pytest.approx(hull.volume, rel=1e-9)


def test_section_of_a_box():
    A, b = box_halfspaces(np.array([0.0, -1.0, 2.0, 0.0]), np.array([2.0, 1.0, 5.0, 1.0]))
    P = polytope_from_halfspaces(A, b)
    S = section(P, np.array([1]), np.array([0.3]), "s")
    assert S.dim == 3
    assert S.volume == pytest.approx(2.0 * 3.0 * 1.0, rel=1e-9)
    assert section(P, np.array([1]), np.array([1.5]), "s").is_empty
