"""The repulsive potential of the PMI IK (3.38 with issue 12's collision term).

``U(q) = gain/2 sum_k (d0_k - d_k(q))_+^2`` over the checked pairs, ``d_k`` the signed
distance (capsules), ``d0_k`` the clearance (tool contacts: minus their allowed depth).
``f = -dU/dq = gain sum_k (d0_k - d_k)_+ J_d,k^T`` with the distance gradient
``J_d = n^T (J_b(p_b) - J_a(p_a))`` from coal's witness points ``p_a, p_b`` and unit normal
``n`` (a -> b); ``J(p) = J_v - [p - o_i]x J_w`` the world-aligned point Jacobian of the body's
joint ``i``. The stiffness ``gain sum_k J_d^T J_d`` (Gauss-Newton) goes into the implicit
step's ``K``. Units: gain [N/m], distances [m], ``f`` [N m] (revolute) or [N] (prismatic).
"""

from __future__ import annotations

from typing import Sequence, Tuple

import numpy as np
import pinocchio as pin


def distance_gradient(model: pin.Model, data: pin.Data, geometry: pin.GeometryModel, pair, result) -> np.ndarray:
    """``dd/dq`` (nv,) of one pair from its coal ``DistanceResult`` (joint Jacobians computed)."""
    n = np.array(result.normal)
    g = np.zeros(model.nv)
    for idx, point, sign in ((pair.a, result.getNearestPoint1(), -1.0), (pair.b, result.getNearestPoint2(), 1.0)):
        joint = geometry.geometryObjects[idx].parentJoint
        if joint == 0:
            continue  # fixed in the world
        J = pin.getJointJacobian(model, data, joint, pin.LOCAL_WORLD_ALIGNED)
        r = np.asarray(point) - data.oMi[joint].translation
        g += sign * (n @ (J[:3] - np.cross(r, J[3:].T).T))  # v_p = v + w x r
    return g


def repulsion_terms(model: pin.Model, data: pin.Data, geometry: pin.GeometryModel, results, pairs: Sequence,
                    d: np.ndarray, d0: np.ndarray, q: np.ndarray, gain: float) -> Tuple[np.ndarray, np.ndarray]:
    """``(f, K)`` of the potential at ``q``, given the distances ``d`` just computed at ``q``
    (``results`` their coal results, in the order of ``pairs``)."""
    nv = model.nv
    f, K = np.zeros(nv), np.zeros((nv, nv))
    active = np.flatnonzero(d < d0)
    if active.size == 0:
        return f, K
    pin.computeJointJacobians(model, data, q)
    for k in active:
        g = distance_gradient(model, data, geometry, pairs[k], results[int(k)])
        f += gain * (d0[k] - d[k]) * g
        K += gain * np.outer(g, g)
    return f, K
