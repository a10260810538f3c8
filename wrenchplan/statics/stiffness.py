"""Quasi-static stiffness analysis under the support contact (thesis 3.14-3.28, docs/method.md).

Pure linear algebra on arrays. With ``Kbar dq + J_c^T df_c + J_e^T df_e = S_a tau'``,
``J_c dq = 0`` (support held) and ``J_e dq = 0`` (tool held by the wrench feedback), the
least ``D^-1``-weighted ``tau'`` makes ``tau_a`` and ``f_c`` affine in ``f_e``::

    tau_a = tau_a* + B_tau (f_e - f_e*),     f_c = f_c* + B_c (f_e - f_e*).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..errors import NumericalError


def effective_stiffness(K_f_full: np.ndarray, K_a_full: np.ndarray, K_geo: np.ndarray) -> np.ndarray:
    """``Kbar = S_f K_f S_f^T + S_a K_a S_a^T + K_geo`` (3.15), ``(n, n)`` [N m/rad]."""
    return K_f_full + K_a_full + K_geo


@dataclass(frozen=True)
class StiffnessMaps:
    """The matrices of the stiffness analysis at one state.

    Attributes:
        Kbar: effective stiffness (3.15), ``(n, n)``.
        N_c: ``I - J_c^T (J_c Kbar^-1 J_c^T)^-1 J_c Kbar^-1`` (3.19), ``(n, n)``.
        Lambda: task compliance ``J_e Kbar^-1 N_c J_e^T``, ``(n_e, n_e)`` [rad/(N m)]-like.
        K_e: task-space stiffness ``Lambda^-1`` (3.28), ``(n_e, n_e)``.
        S: ``J_e Kbar^-1 N_c S_a``, ``(n_e, n_a)``.
        S_pinv: ``D S^T (S D S^T)^-1``, ``(n_a, n_e)`` (3.30).
        B_q: ``dq`` per unit ``df_e``, ``(n, n_e)``.
        B_tau: ``tau_a`` per unit ``df_e`` (3.21/3.36), ``(n_a, n_e)``.
        B_c: ``f_c`` per unit ``df_e`` (3.24/3.37), ``(n_c, n_e)``; ``None`` without contact.
    """

    Kbar: np.ndarray
    N_c: np.ndarray
    Lambda: np.ndarray
    K_e: np.ndarray
    S: np.ndarray
    S_pinv: np.ndarray
    B_q: np.ndarray
    B_tau: np.ndarray
    B_c: Optional[np.ndarray]

    def __post_init__(self) -> None:
        for value in self.__dict__.values():
            if isinstance(value, np.ndarray):
                value.setflags(write=False)


def _solve(A: np.ndarray, B: np.ndarray, what: str, check: bool = True) -> np.ndarray:
    """``A^-1 B``; singular (or, with ``check``, condition number > 1e13) raises."""
    if check:
        cond = np.linalg.cond(A)
        if not np.isfinite(cond) or cond > 1e13:
            raise NumericalError(f"{what} is singular (condition number {cond:.3g})")
    try:
        X = np.linalg.solve(A, B)
    except np.linalg.LinAlgError:
        raise NumericalError(f"{what} is singular") from None
    if not np.all(np.isfinite(X)):
        raise NumericalError(f"{what} is singular")
    return X


def compute_stiffness_maps(
    Kbar: np.ndarray,
    J_e: np.ndarray,
    act_idx: np.ndarray,
    K_a: np.ndarray,
    tau_lim: np.ndarray,
    J_c: Optional[np.ndarray] = None,
    check: bool = True,
) -> StiffnessMaps:
    """Stiffness maps (thesis 3.17-3.28, 3.32; docs/method.md, "The stiffness analysis under the
    support contact").

    Args:
        Kbar: effective stiffness ``(n, n)``.
        J_e: task Jacobian rows ``(n_e, n)``.
        act_idx: indices of the actuated joints in ``q`` (``S_a``).
        K_a: active stiffness ``(n_a, n_a)``.
        tau_lim: torque half ranges ``(n_a,)`` (the weight ``D``).
        J_c: support Jacobian rows ``(n_c, n)``, or ``None`` for no support contact.
        check: test condition numbers (off inside optimisers: only exact singularity raises).
    """
    n = Kbar.shape[0]
    eye = np.eye(n)
    Kinv = _solve(Kbar, eye, "Kbar", check)
    if J_c is None:
        N_c = eye
        G = None
        KN = Kinv
    else:
        JcK = J_c @ Kinv
        G = _solve(JcK @ J_c.T, JcK, "J_c Kbar^-1 J_c^T", check)  # (n_c, n)
        N_c = eye - J_c.T @ G
        KN = Kinv @ N_c
    JeKN = J_e @ KN
    Lam = JeKN @ J_e.T
    n_e = Lam.shape[0]
    K_e = _solve(Lam, np.eye(n_e), "J_e Kbar^-1 N_c J_e^T (task compliance)", check)
    S = JeKN[:, act_idx]  # J_e Kbar^-1 N_c S_a
    SD = S * tau_lim  # S D, D = diag(tau_lim)
    S_pinv = SD.T @ _solve(SD @ S.T, np.eye(n_e), "S D S^T (actuation cannot reach every task direction)", check)
    SL = S_pinv @ Lam
    drive = -J_e.T  # (n, n_e): S_a tau' - J_e^T df_e per unit df_e
    drive[act_idx] += SL
    B_q = KN @ drive
    B_tau = SL - K_a @ B_q[act_idx]
    B_c = None if G is None else G @ drive
    return StiffnessMaps(Kbar, N_c, Lam, K_e, S, S_pinv, B_q, B_tau, B_c)
