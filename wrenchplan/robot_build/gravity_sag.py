"""The gravity-loaded configuration of a robot on an elastic base, and its skeleton.

With the actuated joints held at ``q_a`` and no contact, the elastic joints settle where the
flexible rows of (E) vanish:  ``S_f^T g(q) + K_f q_f = 0``  [N m]. Newton's method with the
Jacobian ``K_f + S_f^T (dg/dq) S_f`` (``dg/dq`` = pinocchio's gravity derivatives, the
gravity part of ``K_geo``, thesis 3.16).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin


@dataclass(frozen=True)
class GravityLoaded:
    """``q`` [rad or m] with the base deflected by gravity; ``residual`` = max |flexible row|
    [N m]; ``success`` when it is below ``tol``."""

    q: np.ndarray
    residual: float
    iterations: int
    success: bool


def gravity_loaded(model, q0: np.ndarray, tol: float = 1e-9, max_iter: int = 50) -> GravityLoaded:
    """Solve ``S_f^T g(q) + K_f q_f = 0`` for ``q_f``, ``q_a = q0[act_idx]`` held."""
    q = np.array(q0, dtype=float)
    fi = model.flex_idx
    q[fi] = 0.0
    res = 0.0
    for it in range(max_iter + 1):
        r = model.gravity(q)[fi] + model.spec.K_f @ q[fi]
        res = float(np.abs(r).max()) if fi.size else 0.0
        if res < tol or it == max_iter:
            break
        dg = np.array(pin.computeGeneralizedGravityDerivatives(model.model, model.data, q))
        q[fi] -= np.linalg.solve(model.spec.K_f + dg[np.ix_(fi, fi)], r)
    q.setflags(write=False)
    return GravityLoaded(q, res, it, res < tol)


def skeleton(model, q: np.ndarray, frames=()) -> np.ndarray:
    """Line segments ``(N, 2, 3)`` [m]: parent joint to child joint origin for every joint,
    and parent joint to frame origin for each frame id of ``frames``."""
    m, d = model.model, model.data
    pin.framesForwardKinematics(m, d, q)
    segs = [(d.oMi[m.parents[i]].translation, d.oMi[i].translation) for i in range(1, m.njoints)]
    segs += [(d.oMi[m.frames[f].parentJoint].translation, d.oMf[f].translation) for f in frames]
    return np.array(segs, dtype=float).reshape(-1, 2, 3)


def joint_points(model, q: np.ndarray) -> np.ndarray:
    """World positions ``(njoints-1, 3)`` [m] of the joint origins at ``q``."""
    m, d = model.model, model.data
    pin.forwardKinematics(m, d, q)
    return np.array([d.oMi[i].translation for i in range(1, m.njoints)]).reshape(-1, 3)
