"""What the support buys on the mast telerobot (thesis Sec. 3.6.1, Fig. 3.8): W_e^tau without feedback.

Quasi-static stiffness equation (3.14) in the project convention (docs/method.md), *without* the
feedback term (``tau' = 0``), around an equilibrium ``(q*, f_c*, f_e*, tau_a*)``:

    Kbar dq + J_c^T df_c + J_e^T df_e = 0,   J_c dq = 0 (support held; dropped without support)
    dq = -Kbar^-1 N_c J_e^T df_e,            N_c = I - J_c^T (J_c Kbar^-1 J_c^T)^-1 J_c Kbar^-1  (3.19)
    tau_a = tau_a* - K_a dq_a = tau_a* + B_tau df_e,   B_tau = K_a S_a^T Kbar^-1 N_c J_e^T      (3.20)
    W_e^tau = { f_e : tau_min <= tau_a* + B_tau (f_e - f_e*) <= tau_max }                        (3.21)

Without support ``N_c = I`` and ``Kbar`` is the same (``K_geo`` of the support force dropped with
it only when ``f_c* = 0``). Extents along a direction ``d`` are the chord through ``f_e*``
(largest ``t`` with ``f_e* + t d`` inside) and the support function (LP over the whole polytope).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np
from scipy.optimize import linprog

from ..model import RobotModel
from ..statics.wrench_space import torque_halfspaces


@dataclass(frozen=True)
class TorqueMap:
    """``B_tau`` (n_a, 3) [N m/N], ``dq`` per unit force ``B_q`` (n, 3) [rad/N] at one state."""

    B_tau: np.ndarray
    B_q: np.ndarray
    with_support: bool


@dataclass(frozen=True)
class Extent:
    """Along ``direction``: chord ``[t_minus, t_plus]`` through ``f_e*`` [N] with the binding
    actuated joint at each end, and the polytope's support-function extent ``[lo, hi]`` [N]."""

    direction: Tuple[float, float, float]
    t_minus: float
    t_plus: float
    binding_minus: str
    binding_plus: str
    lo: float
    hi: float

    @property
    def chord(self) -> float:
        return self.t_plus - self.t_minus


def no_feedback_torque_map(rm: RobotModel, q: np.ndarray, f_c: np.ndarray, f_e: np.ndarray, K_a: np.ndarray,
                           with_support: bool = True, K_geo: Optional[np.ndarray] = None) -> TorqueMap:
    """``B_tau`` of (3.20) with ``tau' = 0`` (eq. 3.14 without the feedback term)."""
    n = rm.nv
    if K_geo is None:
        K_geo = rm.geometric_stiffness(q, f_c if with_support else None, f_e).total
    Kbar = rm.K_f_full() + rm.embed_actuated(K_a) + K_geo
    J_e = rm.jacobian(q, rm.task_frame, 3)
    Kinv = np.linalg.inv(Kbar)
    N_c = np.eye(n)
    if with_support:
        J_c = rm.jacobian(q, rm.support_frame, len(f_c))
        N_c = N_c - J_c.T @ np.linalg.solve(J_c @ Kinv @ J_c.T, J_c @ Kinv)
    B_q = -Kinv @ N_c @ J_e.T
    return TorqueMap(B_tau=-K_a @ B_q[rm.act_idx], B_q=B_q, with_support=with_support)


def extent(rm: RobotModel, tmap: TorqueMap, tau_a0: np.ndarray, f_e0: np.ndarray, direction) -> Extent:
    """Chord and support-function extent of ``W_e^tau`` (3.21) along ``direction`` [N]."""
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    A, b = torque_halfspaces(tau_a0, tmap.B_tau, f_e0, rm.tau_min, rm.tau_max)
    slack, rate = b - A @ f_e0, A @ d
    names = list(rm.spec.actuated_joints) * 2
    pos, neg = rate > 1e-12, rate < -1e-12
    tp = slack[pos] / rate[pos]
    tm = slack[neg] / rate[neg]
    ip = np.flatnonzero(pos)[np.argmin(tp)] if tp.size else None
    im = np.flatnonzero(neg)[np.argmax(tm)] if tm.size else None
    side = lambda i: "" if i is None else f"{names[i]} {'upper' if i < len(names) // 2 else 'lower'}"
    lohi = []
    for sign in (1.0, -1.0):
        lp = linprog(sign * d, A_ub=A, b_ub=b, bounds=[(None, None)] * len(d), method="highs")
        lohi.append(float(sign * lp.fun) if lp.status == 0 else (-np.inf if sign > 0 else np.inf))
    return Extent(tuple(float(x) for x in d), float(tm.max()) if tm.size else -np.inf,
                  float(tp.min()) if tp.size else np.inf, side(im), side(ip), lohi[0], lohi[1])
