"""W_e^tau on fixed-base arms (no flexible joints, no support contact) against pycapacity's
force polytope, an independent vertex enumeration (Skuric, Padois, Daney).

pycapacity's ``force_polytope(J, t_max, t_min, t_bias)`` is
``{f : J^T f = tau - t_bias, t_min <= tau <= t_max}`` (see ``vertex_enumeration_vepoli2``),
i.e. ``t_min <= t_bias + J^T f <= t_max``. With (E) ``tau_a = g(q) + J^T f_e`` (no base, no
contact) the bias is the gravity torque ``g(q)``.

Non-redundant arm: J_e dq = 0 forces dq = 0, so B_tau = J^T exactly and the sets coincide for
any K_a. Redundant arm: tau_a - tau_a* = J^T df_e + K_geo dq with dq = O(1/k) for K_a = k I,
so the sets converge as k grows.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

with warnings.catch_warnings():  # pycapacity imports numpy.matlib
    warnings.simplefilter("ignore", PendingDeprecationWarning)
    from pycapacity.robot import force_polytope
from scipy.spatial import ConvexHull

from wrenchplan.io.robot_file import read_robot_spec
from wrenchplan.model import RobotModel
from wrenchplan.statics.polytope import polytope_from_halfspaces
from wrenchplan.spec.robot_spec import RobotSpec
from wrenchplan.statics.stiffness import compute_stiffness_maps, effective_stiffness
from wrenchplan.statics.wrench_space import torque_halfspaces

from conftest import DATA, PANDA_READY


def _point_segment(p, a, b):
    d = b - a
    t = np.clip((p - a) @ d / (d @ d), 0.0, 1.0)
    return np.linalg.norm(p - (a + t * d))


def _point_triangle(p, a, b, c):
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n)
    x = p - ((p - a) @ n) * n
    # barycentric coordinates of the projection
    v0, v1, v2 = b - a, c - a, x - a
    d00, d01, d11, d20, d21 = v0 @ v0, v0 @ v1, v1 @ v1, v2 @ v0, v2 @ v1
    den = d00 * d11 - d01 * d01
    v = (d11 * d20 - d01 * d21) / den
    w = (d00 * d21 - d01 * d20) / den
    if v >= 0 and w >= 0 and v + w <= 1:
        return abs((p - a) @ n)
    return min(_point_segment(p, a, b), _point_segment(p, b, c), _point_segment(p, c, a))


def _dist_to_hull(p, hull, tol):
    """Exact Euclidean distance of ``p`` to a 3-D convex hull (0 inside)."""
    if np.all(hull.equations[:, :3] @ p + hull.equations[:, 3] <= tol):
        return 0.0
    P = hull.points
    return min(_point_triangle(p, *P[s]) for s in hull.simplices)


def hausdorff(V, W):
    """Symmetric Hausdorff distance of conv(V) and conv(W) (attained at vertices)."""
    hv, hw = ConvexHull(V), ConvexHull(W)
    tol = 1e-12 * np.abs(np.vstack([V, W])).max()
    return max(max(_dist_to_hull(v, hw, tol) for v in V), max(_dist_to_hull(w, hv, tol) for w in W))


def diameter(V):
    return np.linalg.norm(V[:, None] - V[None], axis=2).max()


def test_hausdorff_helper():
    cube = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    assert hausdorff(cube, cube) == 0.0
    assert hausdorff(cube, cube * 1.5) == pytest.approx(np.sqrt(3) * 0.5, rel=1e-12)
    assert hausdorff(cube, cube + [0.3, 0.0, 0.0]) == pytest.approx(0.3, rel=1e-12)


def _W_e_tau(model, q, f_e0, K_a):
    """Vertices of W_e^tau at the equilibrium of (E) with the tool force f_e0."""
    J = model.jacobian(q, model.task_frame, 3)
    tau_a0 = (model.gravity(q) + J.T @ f_e0)[model.act_idx]
    K_geo = model.geometric_stiffness(q, None, f_e0).total
    Kbar = effective_stiffness(model.K_f_full(), model.embed_actuated(K_a), K_geo)
    maps = compute_stiffness_maps(Kbar, J, model.act_idx, K_a, model.tau_lim, None)
    A, b = torque_halfspaces(tau_a0, maps.B_tau, f_e0, model.tau_min, model.tau_max)
    return polytope_from_halfspaces(A, b, "W_e_tau"), maps, J


def _pycapacity_vertices(model, q, J):
    poly = force_polytope(J, model.tau_max, model.tau_min, model.gravity(q)[model.act_idx])
    return np.asarray(poly.vertices).T


@pytest.fixture(scope="module")
def arm3():
    return RobotModel(read_robot_spec(DATA / "arm3.yaml"))


@pytest.mark.parametrize("q", ([0.3, -0.5, 1.0], [-1.2, 0.4, -1.6], [2.0, -1.1, 0.7]))
def test_non_redundant_arm_matches_pycapacity(arm3, q):
    m = arm3
    assert m.n_f == 0 and m.n_a == 3
    q = np.array(q)
    f_e0 = np.array([5.0, -3.0, 8.0])
    K_a = np.diag([500.0, 500.0, 500.0])
    poly, maps, J = _W_e_tau(m, q, f_e0, K_a)
    np.testing.assert_allclose(maps.B_tau, J.T, atol=1e-10)
    np.testing.assert_allclose(maps.B_q, 0.0, atol=1e-12)
    V_pc = _pycapacity_vertices(m, q, J)
    assert len(poly.vertices) == 8 and len(V_pc) == 8  # a parallelepiped
    size = diameter(V_pc)
    assert hausdorff(poly.vertices, V_pc) < 1e-6 * size
    assert poly.volume == pytest.approx(ConvexHull(V_pc).volume, rel=1e-9)


def test_redundant_panda_converges_to_pycapacity_as_K_a_stiffens(panda_urdf):
    spec = RobotSpec(
        name="panda", urdf=panda_urdf, package_dirs=(), flexible_joints=(), K_f=np.zeros((0, 0)),
        B_f=np.zeros((0, 0)), actuated_joints=tuple(f"panda_joint{i}" for i in range(1, 8)),
        support_frame="panda_link0", task_frame="panda_hand_tcp",
    )
    m = RobotModel(spec)
    assert m.nv == 7 and m.n_f == 0
    q = PANDA_READY + np.array([0.2, 0.1, -0.3, 0.2, 0.4, -0.2, 0.1])
    f_e0 = np.array([10.0, -5.0, -15.0])
    J = m.jacobian(q, m.task_frame, 3)
    V_pc = _pycapacity_vertices(m, q, J)
    size = diameter(V_pc)
    dists = []
    for k in (1e3, 1e5, 1e7):
        poly, maps, _ = _W_e_tau(m, q, f_e0, k * np.eye(7))
        dists.append(hausdorff(poly.vertices, V_pc) / size)
    assert dists[0] > dists[1] > dists[2], dists
    assert dists[0] > 1e-4, dists  # the finite stiffness matters at k = 1e3
    # the gap is O(1/k): each factor 100 in k shrinks it by about 100
    assert dists[1] < 0.05 * dists[0] and dists[2] < 0.05 * dists[1], dists
    assert dists[2] < 1e-2, dists
