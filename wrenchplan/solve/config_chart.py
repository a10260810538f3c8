"""Local coordinates of the equality manifold of (3.33), for COBYLA (not in the thesis).

The equalities of (3.33) (tool pose, contact point on ``X_c``, flexible rows of (E)) define
a manifold of dimension ``n - m`` in ``z = [q; f_c/s]``. COBYLA works in coordinates ``y``
of its tangent plane at the start ``z0``, in the scaled variables ``u = D^-1 (z - z0)``
(``D``: COBYLA's initial step per variable, 0.5 rad per joint, 0.3 per scaled ``f_c``)::

    J(z0) D = U S V^T,   T = V[:, m:] (tangent),   N = V[:, :m] (normal)
    z(y) = z0 + D (T y + N w(y)),   e(z(y)) = 0   (Newton in the m unknowns w)

so a trial point is only ``O(|y|^2)`` off the manifold and its projection converges in a
few quasi-Newton steps: the inverse of ``J(z0) D N = U S`` refined by Broyden updates after
each step (a fresh ``J(z) D N`` when a step does not halve the residual; the plain chord
needed one on most points). ``z(y)`` is a function of ``y`` alone (``w`` starts
from 0), so the cost COBYLA sees does not depend on the order of its calls. Compared with
a projection of every full-space trial point (the previous formulation, measured on the six
reference tasks): COBYLA sees ``n - m`` instead of ``n`` variables and no trial point starts
hundreds of N m away from (E).

The joint limits and ``f_c`` bounds become one inequality row (the largest bound violation,
in step units); a chart point whose Newton solve does not converge counts as violated.
"""

from __future__ import annotations

import numpy as np

from .config_problem import ConfigProblem

#: residual [mm or N m] below which a chart point is on the manifold
TOL = 1e-8
#: a residual above this after the Newton solve makes the point infeasible (residual row)
RESIDUAL_LIMIT = 1e-6


def broyden_inverse_update(H: np.ndarray, s: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Broyden's ("good") update of an inverse Jacobian ``H`` after the step ``s`` changed the
    residual by ``y``: ``H + (s - H y) s^T H / (s^T H y)``, which meets the secant equation
    ``H_new y = s``; ``H`` unchanged when ``s^T H y`` is not finite or vanishes against
    ``|s| |H y|`` (the next step then fails its test and gets a fresh Jacobian)."""
    Hy = H @ y
    denom = s @ Hy
    if not np.isfinite(denom) or abs(denom) <= 1e-14 * np.linalg.norm(s) * np.linalg.norm(Hy):
        return H
    return H + np.outer(s - Hy, s @ H) / denom


class Chart:
    """``y -> z(y)`` on the equalities of ``problem`` around ``z0`` (see the module text).

    Args:
        problem: the configuration problem (its ``equality_residual`` and ``equality_jacobian``).
        z0: a point on (or near) the manifold; the chart's origin.
        scale: ``D``, the variable scales (COBYLA's initial step), ``(n,)``.
    """

    def __init__(self, problem: ConfigProblem, z0: np.ndarray, scale: np.ndarray, max_iter: int = 12) -> None:
        self.problem, self.max_iter = problem, max_iter
        self.z0, self.D = np.array(z0, dtype=float), np.asarray(scale, dtype=float)
        J = problem.equality_jacobian(self.z0) * self.D
        U, S, Vt = np.linalg.svd(J)
        m = int(np.sum(S > 1e-10 * S[0])) if len(S) else 0
        self.m = m
        self.N, self.T = Vt[:m].T, Vt[m:].T
        self._A0_inv = (U[:, :m] / S[:m]).T  # (J(z0) D N)^-1 = S^-1 U^T (rank m)
        self.lo, self.hi = problem.bounds()
        self._seen: dict = {}

    @property
    def dim(self) -> int:
        """``n - m``: COBYLA's number of variables."""
        return self.T.shape[1]

    def __call__(self, y: np.ndarray):
        """``(z(y), residual)`` [residual: max |equality| in the problem's units]; remembered."""
        key = np.asarray(y, dtype=float).tobytes()
        hit = self._seen.get(key)
        if hit is None:
            hit = self._seen[key] = self._solve(np.asarray(y, dtype=float))
        return hit

    def _solve(self, y: np.ndarray):
        p = self.problem
        base = self.z0 + self.D * (self.T @ y)
        w = np.zeros(self.m)
        z = base
        e = p.equality_residual(z)
        err = np.abs(e).max() if len(e) else 0.0
        H, fresh = self._A0_inv, False
        for _ in range(self.max_iter):
            if err < TOL:
                break
            s = -H @ e
            w_new = w + s
            z_new = base + self.D * (self.N @ w_new)
            e_new = p.equality_residual(z_new)
            err_new = np.abs(e_new).max()
            if not err_new < 0.5 * err and not fresh:
                H, fresh = self._inverse_at(z), True  # a fresh J(z) D N, then retry the step
                continue
            H = broyden_inverse_update(H, s, e_new - e)
            w, z, e, err, fresh = w_new, z_new, e_new, err_new, False
        return z, float(err)

    def _inverse_at(self, z: np.ndarray) -> np.ndarray:
        A = (self.problem.equality_jacobian(z) * self.D) @ self.N
        try:
            return np.linalg.inv(A)
        except np.linalg.LinAlgError:
            return np.linalg.pinv(A)

    def bound_violation(self, z: np.ndarray) -> float:
        """The largest bound violation of ``z`` in step units (``<= 0`` inside the bounds)."""
        return float(np.max(np.maximum(z - self.hi, self.lo - z) / self.D))

    def cost(self, y: np.ndarray) -> float:
        return self.problem.cost(self(y)[0])

    def inequalities(self, y: np.ndarray) -> np.ndarray:
        """The problem's inequalities at ``z(y)``, the bound row and the residual row, ``<= 0``."""
        z, residual = self(y)
        return np.concatenate([self.problem.inequalities(z), [self.bound_violation(z), residual - RESIDUAL_LIMIT]])

    @property
    def n_ineq(self) -> int:
        return self.problem.n_ineq + 2
