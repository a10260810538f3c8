"""Proper orthogonal decomposition of mast snapshots (thesis Sec. 2.2.2, eq. 2.3).

``C_qf = 1/N sum_k q~_k q~_k^T = U Sigma U^T`` with ``q~_k`` the mast joint deflection at
sample ``k`` minus a reference (the snapshot mean by default; the thesis takes the
equilibrium ``q_f^0 = 0``). ``U`` holds the proper orthogonal modes (POMs) as columns,
``sigma_1 >= ... >= sigma_nf`` are the singular values (= eigenvalues of the covariance,
[rad^2]); the energy captured by the first ``r`` modes is ``sum_{i<=r} sigma_i / sum_i sigma_i``
(the ratio the thesis quotes: 0.943 for r = 2, 0.987 for r = 4).

With an inertia weight ``M`` (the mast block of the mass matrix) the decomposition is of
``M^1/2 C M^1/2 = V Sigma V^T`` and the modes ``U = M^-1/2 V`` are ``M``-orthonormal
(``U^T M U = I``), so ``sigma_i`` is twice the mean kinetic-energy-like norm of mode ``i``.
In both cases ``q~ = U xi`` with uncorrelated mode coordinates ``xi`` of variances ``sigma``
(eq. 2.22).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..errors import InputError


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class PODResult:
    """Result of :func:`compute_pod`.

    Attributes:
        modes: ``U``, shape ``(n_f, n_f)``, columns are the POMs (unit norm, or ``M``-orthonormal).
        singular_values: ``sigma``, shape ``(n_f,)``, descending [rad^2 or weight units].
        mean: reference ``q_ref`` removed from the snapshots, shape ``(n_f,)`` [rad].
        weight: ``M`` used for weighting, or ``None``.
        n_samples: number of snapshots ``N``.
    """

    modes: np.ndarray
    singular_values: np.ndarray
    mean: np.ndarray
    weight: Optional[np.ndarray]
    n_samples: int

    @property
    def n_f(self) -> int:
        return int(self.modes.shape[0])

    @property
    def energy_fractions(self) -> np.ndarray:
        """``sigma_i / sum_j sigma_j`` (sums to 1)."""
        s = self.singular_values
        total = s.sum()
        return s / total if total > 0 else np.full_like(s, 1.0 / len(s))

    def energy(self, r: int) -> float:
        """Energy captured by the first ``r`` modes, ``sum_{i<=r} sigma_i / sum sigma``."""
        return float(self.energy_fractions[:r].sum())

    def covariance(self) -> np.ndarray:
        """``C_qf = U Sigma U^T`` (eq. 2.3) reconstructed from the decomposition [rad^2]."""
        return (self.modes * self.singular_values) @ self.modes.T

    def projector(self) -> np.ndarray:
        """``P`` with ``xi = P (q - mean)``: ``U^T`` or ``U^T M`` (weighted)."""
        return self.modes.T if self.weight is None else self.modes.T @ self.weight

    def coordinates(self, q: np.ndarray) -> np.ndarray:
        """Mode coordinates ``xi`` of snapshots ``q`` (``(N, n_f)`` or ``(n_f,)``), eq. 2.22."""
        return (np.asarray(q, dtype=float) - self.mean) @ self.projector().T

    def reconstruct(self, xi: np.ndarray, r: Optional[int] = None) -> np.ndarray:
        """``mean + U_1 xi_1`` from the first ``r`` mode coordinates (default all)."""
        xi = np.asarray(xi, dtype=float)
        r = self.n_f if r is None else r
        return self.mean + xi[..., :r] @ self.modes[:, :r].T


def compute_pod(
    snapshots: np.ndarray,
    weight: Optional[np.ndarray] = None,
    reference: Optional[np.ndarray] = None,
) -> PODResult:
    """POD of mast joint snapshots (eq. 2.3).

    Args:
        snapshots: ``(N, n_f)`` mast joint angles [rad], one row per time sample.
        weight: optional symmetric positive definite ``(n_f, n_f)`` inertia weight ``M``.
        reference: ``q_ref`` subtracted from every snapshot; default their mean
            (the thesis uses the equilibrium ``q_f^0 = 0``: pass zeros).

    Returns:
        :class:`PODResult`; each mode's sign is fixed so that its largest-magnitude entry is
        positive (deterministic output).
    """
    X = np.asarray(snapshots, dtype=float)
    if X.ndim != 2 or X.shape[0] < 2 or X.shape[1] < 1:
        raise InputError(f"snapshots must be an (N >= 2, n_f >= 1) array, got shape {X.shape}", key="snapshots")
    if not np.all(np.isfinite(X)):
        raise InputError("snapshots contain NaN or inf", key="snapshots")
    n, n_f = X.shape
    mean = X.mean(axis=0) if reference is None else np.asarray(reference, dtype=float).reshape(n_f)
    Xt = (X - mean) / np.sqrt(n)
    if weight is None:
        W = None
        _, s, Vt = np.linalg.svd(Xt, full_matrices=True)
        U = Vt.T
    else:
        W = np.asarray(weight, dtype=float)
        if W.shape != (n_f, n_f) or not np.allclose(W, W.T, rtol=1e-9, atol=1e-12 * np.abs(W).max()):
            raise InputError(f"weight must be a symmetric {n_f}x{n_f} matrix", key="weight")
        lam, E = np.linalg.eigh(0.5 * (W + W.T))
        if lam.min() <= 0:
            raise InputError("weight must be positive definite", key="weight")
        half = (E * np.sqrt(lam)) @ E.T
        inv_half = (E / np.sqrt(lam)) @ E.T
        _, s, Vt = np.linalg.svd(Xt @ half, full_matrices=True)
        U = inv_half @ Vt.T
    sigma = np.zeros(n_f)
    sigma[: len(s)] = s**2
    idx = np.argmax(np.abs(U), axis=0)
    signs = np.sign(U[idx, np.arange(n_f)])
    signs[signs == 0] = 1.0
    U = U * signs
    return PODResult(_readonly(U), _readonly(sigma), _readonly(mean), None if W is None else _readonly(W), n)
