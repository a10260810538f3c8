"""The full nonlinear equilibrium (E) at a task wrench, with both contacts held.

Unknowns ``x = (q, f_c, tau')`` (``n + n_c + n_a``); equations ``F(x) = 0``::

    g(q) + S_f K_f q_f + J_c(q)^T f_c + J_e(q)^T f_e
        - S_a (tau_a* - K_a (q_a - q_a*) + tau')            = 0     (E), n rows [N m]
    p_e(q) - p_e^hold - C_e f_e                             = 0     n_e rows [m] ([rad])
    p_c(q) - p_c^hold - C_c f_c                             = 0     n_c rows [m] ([rad])

(with 6 rows, the orientation error ``log3(R R_hold^T)`` in the world frame). ``C_e``, ``C_c``
are contact compliances [m/N]: zero holds the contacts rigidly (the nonlinear check), the
spring stiffness inverse reproduces a simulated rest state. Two closures fix the
``n_a - n_e`` redundant directions of ``tau'``:

* ``"least-norm"`` (docs/method.md, thesis 3.32): ``min 1/2 tau'^T D^-1 tau'`` s.t. ``F = 0``,
  solved by Newton on the KKT system ``[grad f + A^T lam; F] = 0`` (``A = dF/dx`` analytic,
  the Lagrangian Hessian ``d(A^T lam)/dx`` by central differences);
* ``"controller"``: ``tau' = P z`` with ``P = S_e^dagger(q*)`` fixed, ``z in R^n_e`` — what the
  PI feedback (3.30) produces at rest; a square Newton solve.

Both linearise at ``f_e = f_e*`` to the maps ``B_tau``, ``B_c`` of the stiffness analysis.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
import pinocchio as pin

from ..arrays import readonly
from ..errors import InputError
from ..model import RobotModel
from ..state import State

CLOSURES = ("least-norm", "controller")


@dataclass(frozen=True)
class Hold:
    """Where the support frame ``c`` and the tool frame ``e`` are held (world frame).

    Attributes:
        p_c, p_e: held positions [m].
        R_c, R_e: held rotations (used only with 6 contact / task rows).
        C_c, C_e: compliances ``(rows, rows)`` [m/N] (zero: rigid).
    """

    p_c: np.ndarray
    p_e: np.ndarray
    R_c: np.ndarray
    R_e: np.ndarray
    C_c: np.ndarray
    C_e: np.ndarray


def hold_at(model: RobotModel, q: np.ndarray, n_c: int, n_e: int,
            C_c: Optional[np.ndarray] = None, C_e: Optional[np.ndarray] = None) -> Hold:
    """Hold both frames where they are at ``q`` (rigidly unless compliances are given)."""
    oMc = model.placement(q, model.support_frame)
    oMe = model.placement(q, model.task_frame)
    C_c = np.zeros((n_c, n_c)) if C_c is None else C_c
    C_e = np.zeros((n_e, n_e)) if C_e is None else C_e
    return Hold(readonly(oMc.translation), readonly(oMe.translation), readonly(oMc.rotation), readonly(oMe.rotation),
                readonly(C_c), readonly(C_e))


@dataclass(frozen=True)
class Equilibrium:
    """A solution of the nonlinear equilibrium.

    Attributes:
        q: configuration [rad]/[m]; f_c: support wrench by the hand [N];
        tau_prime: ``tau'`` [N m]; tau_a: ``tau_a* - K_a (q_a - q_a*) + tau'`` [N m].
        converged: all residuals below tolerance; iterations: Newton steps.
        residual: max ``|(E)|`` [N m]; pose_residual: max pose residual [m];
        stationarity: max KKT stationarity residual, scaled by ``D`` [N m] (0 for ``controller``).
    """

    q: np.ndarray
    f_c: np.ndarray
    tau_prime: np.ndarray
    tau_a: np.ndarray
    converged: bool
    iterations: int
    residual: float
    pose_residual: float
    stationarity: float


class StaticProblem:
    """``F(x)`` and ``A(x) = dF/dx`` for one task wrench ``f_e`` (built by :func:`build_static_problem`)."""

    def __init__(self, model: RobotModel, state: State, f_e: np.ndarray, hold: Hold,
                 closure: str = "least-norm", P: Optional[np.ndarray] = None) -> None:
        if closure not in CLOSURES:
            raise InputError(f"unknown closure '{closure}'", key="closure", choices=CLOSURES)
        if closure == "controller" and P is None:
            raise InputError("the controller closure needs P = S_e^dagger", key="P")
        self.model, self.state, self.hold, self.closure = model, state, hold, closure
        self.f_e = np.asarray(f_e, dtype=float)
        self.n, self.n_c, self.n_e, self.n_a = model.nv, len(state.f_c), len(self.f_e), model.n_a
        self.P = None if P is None else np.asarray(P, dtype=float)
        self.n_t = self.n_a if closure == "least-norm" else self.n_e  # size of the tau' unknown
        self.D = model.tau_lim
        self.K_fa = model.K_f_full() + model.embed_actuated(state.K_a)

    # ------------------------------------------------------------ unpacking
    def split(self, x: np.ndarray):
        n, nc = self.n, self.n_c
        q, f_c, t = x[:n], x[n:n + nc], x[n + nc:]
        tau_p = t if self.P is None or self.closure == "least-norm" else self.P @ t
        return q, f_c, tau_p

    def tau_a(self, q: np.ndarray, tau_p: np.ndarray) -> np.ndarray:
        """Control law (3.9) at rest: ``tau_a* - K_a (q_a - q_a*) + tau'`` [N m]."""
        a = self.model.act_idx
        return self.state.tau_a - self.state.K_a @ (q[a] - self.state.q[a]) + tau_p

    def _pose(self, q, frame, rows, p_hold, R_hold, shift):
        oMf = self.model.placement(q, frame)
        r = oMf.translation - p_hold - shift[:3]
        J = self.model.jacobian(q, frame, 6)
        if rows == 3:
            return r, J[:3]
        E = oMf.rotation @ R_hold.T
        w = pin.log3(E)
        Jr = pin.Jlog3(E) @ E.T @ J[3:]
        return np.concatenate([r, w - shift[3:]]), np.vstack([J[:3], Jr])

    # ------------------------------------------------------------ F and A
    def residual(self, x: np.ndarray) -> np.ndarray:
        return self.evaluate(x, jacobian=False)[0]

    def evaluate(self, x: np.ndarray, jacobian: bool = True):
        """``F(x)`` ``(m,)`` and, with ``jacobian``, ``A(x)`` ``(m, N)``."""
        m, h = self.model, self.hold
        q, f_c, tau_p = self.split(x)
        wr = [(m.support_frame, f_c), (m.task_frame, self.f_e)]
        E = m.static_torque(q, wr)
        E[m.act_idx] -= self.tau_a(q, tau_p)
        r_e, J_e = self._pose(q, m.task_frame, self.n_e, h.p_e, h.R_e, h.C_e @ self.f_e)
        r_c, J_c = self._pose(q, m.support_frame, self.n_c, h.p_c, h.R_c, h.C_c @ f_c)
        F = np.concatenate([E, r_e, r_c])
        if not jacobian:
            return F, None
        n, nc, ne = self.n, self.n_c, self.n_e
        A = np.zeros((n + ne + nc, n + nc + self.n_t))
        A[:n, :n] = m.geometric_stiffness_total(q, f_c, self.f_e) + self.K_fa
        A[:n, n:n + nc] = m.jacobian(q, m.support_frame, nc).T
        Sa = np.zeros((n, self.n_a))
        Sa[m.act_idx, np.arange(self.n_a)] = 1.0
        A[:n, n + nc:] = -Sa if self.closure == "least-norm" else -Sa @ self.P
        A[n:n + ne, :n] = J_e
        A[n + ne:, :n] = J_c
        A[n + ne:, n:n + nc] = -h.C_c
        return F, A


def build_static_problem(model: RobotModel, state: State, f_e: np.ndarray, hold: Optional[Hold] = None,
                         closure: str = "least-norm", P: Optional[np.ndarray] = None) -> StaticProblem:
    """The problem at task wrench ``f_e`` (absolute); ``hold`` defaults to rigid at ``q*``."""
    if hold is None:
        hold = hold_at(model, state.q, len(state.f_c), len(f_e))
    return StaticProblem(model, state, f_e, hold, closure, P)


def _kkt_residual(prob: StaticProblem, x, lam):
    F, A = prob.evaluate(x)
    grad = np.zeros(len(x))
    _, _, tau_p = prob.split(x)
    if prob.closure == "least-norm":
        grad[prob.n + prob.n_c:] = tau_p / prob.D
        return F, A, grad + A.T @ lam
    return F, A, np.zeros(0)


def _lagrangian_hessian(prob: StaticProblem, x, lam, A) -> np.ndarray:
    """``d(A(x)^T lam)/dx`` by central differences in ``q`` and ``f_c`` (``A`` is constant in ``tau'``)."""
    N = len(x)
    H = np.zeros((N, N))
    H[prob.n + prob.n_c:, prob.n + prob.n_c:] = np.diag(1.0 / prob.D)
    for j in range(prob.n + prob.n_c):
        h = 1e-6 if j < prob.n else 1e-3
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        xm[j] -= h
        H[:, j] += (prob.evaluate(xp)[1].T @ lam - prob.evaluate(xm)[1].T @ lam) / (2 * h)
    return 0.5 * (H + H.T)


def _measures(prob: StaticProblem, F, S):
    n = prob.n
    stat = float(np.abs(S).max() * prob.D.max()) if S.size else 0.0
    return float(np.abs(F[:n]).max()), float(np.abs(F[n:]).max()), stat


def solve_static(prob: StaticProblem, x0: Optional[np.ndarray] = None, tol: float = 1e-8,
                 pose_tol: float = 1e-10, max_iter: int = 30) -> Equilibrium:
    """Newton (KKT Newton for ``least-norm``) with a backtracking line search on ``|KKT|``.

    Converged when max ``|(E)|`` <= ``tol`` [N m], the pose residual <= ``pose_tol`` [m] and
    the scaled stationarity <= ``tol``. Start: ``x0`` or the nominal ``(q*, f_c*, 0)``.
    """
    s = prob.state
    x = np.concatenate([s.q, s.f_c, np.zeros(prob.n_t)]) if x0 is None else np.array(x0, dtype=float)
    lam = np.zeros(prob.n + prob.n_e + prob.n_c)
    F, A, S = _kkt_residual(prob, x, lam)
    if prob.closure == "least-norm":  # multipliers that best satisfy stationarity at x
        lam = np.linalg.lstsq(A.T, -S, rcond=None)[0]
        F, A, S = _kkt_residual(prob, x, lam)
    it = 0
    for it in range(max_iter + 1):
        r, rp, st = _measures(prob, F, S)
        if r <= tol and rp <= pose_tol and st <= tol:
            break
        if it == max_iter:
            break
        merit = np.linalg.norm(np.concatenate([F, S]))
        try:
            if prob.closure == "least-norm":
                H = _lagrangian_hessian(prob, x, lam, A)
                m, N = A.shape
                K = np.block([[H, A.T], [A, np.zeros((m, m))]])
                step = np.linalg.solve(K, -np.concatenate([S, F]))
                dx, dlam = step[:N], step[N:]
            else:
                dx, dlam = np.linalg.solve(A, -F), np.zeros_like(lam)
        except np.linalg.LinAlgError:
            break
        alpha = 1.0
        for _ in range(12):
            xn, ln = x + alpha * dx, lam + alpha * dlam
            Fn, An, Sn = _kkt_residual(prob, xn, ln)
            if np.linalg.norm(np.concatenate([Fn, Sn])) < merit or alpha < 1e-3:
                break
            alpha *= 0.5
        x, lam, F, A, S = xn, ln, Fn, An, Sn
    r, rp, st = _measures(prob, F, S)
    ok = bool(np.all(np.isfinite(x)) and r <= tol and rp <= pose_tol and st <= tol)
    q, f_c, tau_p = prob.split(x)
    return Equilibrium(readonly(q), readonly(f_c), readonly(tau_p), readonly(prob.tau_a(q, tau_p)), ok, it, r, rp, st)


def solve_with_continuation(model: RobotModel, state: State, f_e0: np.ndarray, f_e: np.ndarray,
                            x0: Optional[np.ndarray] = None, hold: Optional[Hold] = None,
                            closure: str = "least-norm", P: Optional[np.ndarray] = None,
                            max_halvings: int = 4) -> Equilibrium:
    """Solve at ``f_e`` from ``x0``; if Newton fails, walk from ``f_e0`` in 2, 4, ... equal steps."""
    prob = build_static_problem(model, state, f_e, hold, closure, P)
    sol = solve_static(prob, x0)
    k = 1
    while not sol.converged and k < 2 ** max_halvings:
        k *= 2
        x = None
        for i in range(1, k + 1):
            sub = build_static_problem(model, state, f_e0 + (f_e - f_e0) * i / k, hold, closure, P)
            sol = solve_static(sub, x)
            if not sol.converged:
                break
            t = sol.tau_prime if closure == "least-norm" else np.linalg.lstsq(P, sol.tau_prime, rcond=None)[0]
            x = np.concatenate([sol.q, sol.f_c, t])
    return sol
