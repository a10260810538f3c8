"""Mast-state estimation from IMUs (thesis Sec. 2.3.4, eqs. 2.22-2.26).

Model (all linear-Gaussian, the POD of Sec. 2.2.2 as prior):

* ``q~ = U_1 xi_1 + U_2 xi_2`` (2.22), ``cov(q~) = C = U Sigma U^T`` (2.3), ``xi_1`` the
  ``r`` dominant mode coordinates, ``xi_2`` the rest, uncorrelated;
* ``y = H q~ + w``, ``w ~ N(0, C_w)`` (2.23): stacked IMU rows of the chosen segments;
* ``psi = S q~``: the linearised 2-D horizontal mast-end position [m].

Estimators, each a linear gain ``y -> psi^`` (``L``) and ``y -> q~^`` (``K_q``):

* ``"pinv"`` (2.25): ``xi_1^ = (H U_1)^+ y``, ``psi^ = S U_1 xi_1^``;
* ``"map"`` (2.25 then 2.26): ``psi^ = (C_e^-1 + C_psi^-1)^-1 C_e^-1 y_psi`` with ``y_psi``
  from (2.25), ``C_e`` its error covariance, ``C_psi = S C S^T`` the prior; the state
  estimate is the (2.25) one;
* ``"modal-map"``: the Gaussian posterior mean of ``xi_1`` with ``U_2 xi_2`` as extra noise,
  ``xi_1^ = (A^T R^-1 A + Sigma_1^-1)^-1 A^T R^-1 y``, ``A = H U_1``,
  ``R = C_w + H U_2 Sigma_2 U_2^T H^T``; implemented in the equivalent covariance form
  ``P_1 C H^T (H C H^T + C_w)^-1 y`` (``P_1`` the first ``r`` rows of ``U^-1``), which also
  accepts a non-diagonal prior (used for velocities). With ``r = n_f`` it is the best
  linear estimate of ``psi``.

The exact error covariance of any linear estimator ``psi^ = L y`` under the model is
``C_e = (L H - S) C (L H - S)^T + L C_w L^T``; its trace is the sensor-placement cost (2.24).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..errors import InputError

METHODS = ("pinv", "map", "modal-map")


def _psd_inv_solve(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``B A^+`` for a symmetric positive semi-definite ``A`` (pseudo-inverse where singular)."""
    return B @ np.linalg.pinv(0.5 * (A + A.T), hermitian=True)


def error_covariance(L: np.ndarray, H: np.ndarray, S: np.ndarray, C: np.ndarray, C_w: np.ndarray) -> np.ndarray:
    """``C_e = (L H - S) C (L H - S)^T + L C_w L^T`` of ``psi^ = L y`` (objective of 2.24) [m^2]."""
    D = L @ H - S
    return D @ C @ D.T + L @ C_w @ L.T


def reconstruction_gain(H: np.ndarray, U1: np.ndarray) -> np.ndarray:
    """``U_1 (H U_1)^+`` (2.25): measurement ``y`` -> reduced state ``U_1 xi_1^`` [rad per unit of y]."""
    return U1 @ np.linalg.pinv(H @ U1)


def thesis_map_matrix(C_e: np.ndarray, C_psi: np.ndarray) -> np.ndarray:
    """``(C_e^-1 + C_psi^-1)^-1 C_e^-1`` of (2.26), applied to ``y_psi``.

    Evaluated literally; when ``C_e`` is (near) singular (noise-free, exact reconstruction) the
    equal covariance form ``C_psi (C_psi + C_e)^-1`` is used.
    """
    if np.linalg.cond(C_e) > 1e10:
        return np.linalg.solve((C_psi + C_e).T, C_psi.T).T
    Ci = np.linalg.inv(C_e)
    return np.linalg.solve(Ci + np.linalg.inv(C_psi), Ci)


def modal_map_gain(H: np.ndarray, P1: np.ndarray, C: np.ndarray, C_w: np.ndarray) -> np.ndarray:
    """``E[xi_1 | y] = P_1 C H^T (H C H^T + C_w)^-1 y``: gain ``(r, m)`` [per unit of y]."""
    return _psd_inv_solve(H @ C @ H.T + C_w, P1 @ C @ H.T)


@dataclass(frozen=True)
class LinearMastEstimator:
    """A linear mast estimator for one sensor set (what a controller runs on).

    Attributes:
        method: one of :data:`METHODS`.
        r: number of dominant modes used.
        H: stacked measurement map ``(m, n_f)``.
        C_w: measurement noise covariance ``(m, m)``.
        K_q: gain ``(n_f, m)``: ``q_f^ = q_ref + K_q (y - H q_ref)`` [rad].
        L: gain ``(2, m)``: ``psi^ - psi(q_ref) = L (y - H q_ref)`` [m].
        q_ref: reference (POD mean) mast configuration ``(n_f,)`` [rad].
        psi_ref: mast-end position at ``q_ref`` ``(2,)`` [m].
        C_e: error covariance of ``psi^`` under the model ``(2, 2)`` [m^2].
    """

    method: str
    r: int
    H: np.ndarray
    C_w: np.ndarray
    K_q: np.ndarray
    L: np.ndarray
    q_ref: np.ndarray
    psi_ref: np.ndarray
    C_e: np.ndarray

    @property
    def cost(self) -> float:
        """``tr(C_e)`` [m^2] (2.24)."""
        return float(np.trace(self.C_e))

    def estimate_state(self, y: np.ndarray) -> np.ndarray:
        """Mast joint angles ``q_f^`` from readings ``y`` (``(m,)`` or ``(N, m)``) [rad]."""
        dy = np.asarray(y, dtype=float) - self.H @ self.q_ref
        return self.q_ref + dy @ self.K_q.T

    def estimate_output(self, y: np.ndarray) -> np.ndarray:
        """Horizontal mast-end position ``psi^`` (``(2,)`` or ``(N, 2)``) [m]."""
        dy = np.asarray(y, dtype=float) - self.H @ self.q_ref
        return self.psi_ref + dy @ self.L.T


def build_estimator(
    modes: np.ndarray,
    C: np.ndarray,
    H: np.ndarray,
    C_w: np.ndarray,
    S: np.ndarray,
    r: int,
    method: str = "map",
    q_ref: Optional[np.ndarray] = None,
    psi_ref: Optional[np.ndarray] = None,
) -> LinearMastEstimator:
    """Gains of the chosen estimator for the sensor map ``H`` and its error covariance.

    Args:
        modes: ``U`` ``(n_f, n_f)`` (POD modes, columns).
        C: prior covariance of ``q~`` ``(n_f, n_f)`` (``pod.covariance()``) [rad^2].
        H: ``(m, n_f)`` stacked IMU rows; C_w: ``(m, m)`` noise covariance.
        S: ``(2, n_f)`` linearised mast-end map [m/rad].
        r: number of dominant modes ``1 <= r <= n_f``.
        method: ``"pinv"`` (2.25), ``"map"`` (2.26) or ``"modal-map"``.
    """
    if method not in METHODS:
        raise InputError(f"unknown estimator '{method}'", key="method", choices=METHODS)
    U = np.asarray(modes, dtype=float)
    n_f = U.shape[0]
    if not 1 <= r <= n_f:
        raise InputError(f"number of modes r must be in 1..{n_f}, got {r}", key="modes")
    U1 = U[:, :r]
    if method == "modal-map":
        P1 = np.linalg.inv(U)[:r]
        K_q = U1 @ modal_map_gain(H, P1, C, C_w)
        L = S @ K_q
    else:
        K_q = reconstruction_gain(H, U1)
        L = S @ K_q
        if method == "map":
            A = thesis_map_matrix(error_covariance(L, H, S, C, C_w), S @ C @ S.T)
            L = A @ L
    q_ref = np.zeros(n_f) if q_ref is None else np.asarray(q_ref, dtype=float)
    psi_ref = np.zeros(S.shape[0]) if psi_ref is None else np.asarray(psi_ref, dtype=float)
    C_e = error_covariance(L, H, S, C, C_w)
    arrays = [np.array(a, dtype=float) for a in (H, C_w, K_q, L, q_ref, psi_ref, C_e)]
    for a in arrays:
        a.setflags(write=False)
    return LinearMastEstimator(method, int(r), *arrays)


# ------------------------------------------------------------------ sensor placement (2.24)
@dataclass(frozen=True)
class Placement:
    """Result of :func:`place_imus`.

    Attributes:
        segments: chosen candidate indices, sorted.
        cost: ``tr(C_e)`` of the chosen set [m^2].
        search: ``"exhaustive"`` or ``"greedy"``.
        evaluated: number of sets whose cost was computed.
    """

    segments: tuple
    cost: float
    search: str
    evaluated: int


def stack_sensors(H_list, noise_cov_list, segments) -> tuple:
    """``(H, C_w)`` of a sensor set: rows stacked, block-diagonal noise."""
    H = np.vstack([H_list[k] for k in segments])
    blocks = [np.atleast_2d(noise_cov_list[k]) for k in segments]
    m = sum(b.shape[0] for b in blocks)
    C_w = np.zeros((m, m))
    i = 0
    for b in blocks:
        C_w[i:i + b.shape[0], i:i + b.shape[0]] = b
        i += b.shape[0]
    return H, C_w


def place_imus(
    H_list,
    noise_cov_list,
    n_imus: int,
    modes: np.ndarray,
    C: np.ndarray,
    S: np.ndarray,
    r: int,
    method: str = "map",
    max_exhaustive: int = 5000,
) -> Placement:
    """Choose ``n_imus`` of the candidate sensors minimising ``tr(C_e)`` (2.24).

    Exhaustive over all ``C(n, n_imus)`` sets when there are at most ``max_exhaustive`` of
    them, otherwise greedy (add the sensor that lowers the cost most, one at a time).

    Args:
        H_list: per candidate (segment) its measurement rows ``(m_k, n_f)``.
        noise_cov_list: per candidate its noise covariance ``(m_k, m_k)``.
        n_imus: number of sensors, ``1 <= n_imus <= len(H_list)``.
        modes, C, S, r, method: as in :func:`build_estimator`.
    """
    from itertools import combinations
    from math import comb

    n = len(H_list)
    if not 1 <= n_imus <= n:
        raise InputError(f"number of IMUs must be in 1..{n}, got {n_imus}", key="imus")

    def cost(seg):
        H, C_w = stack_sensors(H_list, noise_cov_list, seg)
        return build_estimator(modes, C, H, C_w, S, r, method).cost

    if comb(n, n_imus) <= max_exhaustive:
        best, best_cost, count = None, np.inf, 0
        for seg in combinations(range(n), n_imus):
            c = cost(seg)
            count += 1
            if best is None or c < best_cost * (1 - 1e-12):
                best, best_cost = seg, c
        return Placement(tuple(best), float(best_cost), "exhaustive", count)
    chosen: list = []
    count = 0
    for _ in range(n_imus):
        trial = [(cost(tuple(sorted(chosen + [k]))), k) for k in range(n) if k not in chosen]
        count += len(trial)
        c, k = min(trial)
        chosen.append(k)
    seg = tuple(sorted(chosen))
    return Placement(seg, float(cost(seg)), "greedy", count)


# ------------------------------------------------------------------ the observer a controller runs on
@dataclass(frozen=True)
class MastObserver:
    """Mast angles, rates and mast-end position from IMU tilts and gyro rates.

    ``position`` maps tilts ``(2m,)`` [rad] to ``q_f^`` and ``psi^``; ``velocity`` (same modes,
    prior = covariance of the mast rates) maps gyro rates [rad/s] to ``qdot_f^`` and the
    mast-end velocity. ``flex_idx`` places the mast entries in a full ``q``/``v``.
    """

    position: LinearMastEstimator
    velocity: LinearMastEstimator
    flex_idx: np.ndarray
    segments: tuple

    def estimate(self, tilt: np.ndarray, rate: np.ndarray) -> tuple:
        """``(q_f^, qdot_f^, psi^)`` [rad, rad/s, m]."""
        return (self.position.estimate_state(tilt), self.velocity.estimate_state(rate),
                self.position.estimate_output(tilt))

    def fill_state(self, q: np.ndarray, v: np.ndarray, tilt: np.ndarray, rate: np.ndarray) -> tuple:
        """Copies of ``q``, ``v`` (encoders for the actuated joints) with the mast part estimated."""
        q, v = np.array(q, dtype=float), np.array(v, dtype=float)
        q[self.flex_idx] = self.position.estimate_state(tilt)
        v[self.flex_idx] = self.velocity.estimate_state(rate)
        return q, v
