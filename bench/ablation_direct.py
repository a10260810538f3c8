"""Ablation of the thesis's central computational claim (Sec. 3.5.2, issue 3).

The active stiffness optimisation (3.34) in two formulations, same COBYLA
(:func:`wrenchplan.solve.cobyla.minimize_cobyla`), same start, same tolerances, same margins,
constraint scaling and ``BUFFER`` as :class:`wrenchplan.solve.stiffness_opt.StiffnessProblem`,
measured side by side in one run:

* **reduced** (wrenchplan): only ``K_a`` (diagonal) is a variable; every evaluation builds
  ``Kbar`` and maps the vertices of ``W_e^d`` through the affine maps ``B_tau``, ``B_c`` of
  :mod:`wrenchplan.statics.stiffness` (matrix inverses of ``Kbar``, ``J_c Kbar^-1 J_c^T``, ...).
* **direct** (this file only): ``K_a`` plus, per vertex ``i`` of ``W_e^d`` with
  ``df_e,i = f_e,i - f_e* != 0``, the deviations ``dq_i`` (n), ``df_c,i`` (n_c), ``tau'_i``
  (n_a) as variables, with the linear equations of the stiffness analysis as equality
  constraints and no matrix inverse anywhere in an evaluation::

      Kbar dq + J_c^T df_c - S_a tau' = -J_e^T df_e          (linearised (E), n rows)
      J_c dq = 0,  J_e dq = 0                                  (support held, tool held)

  ``tau'`` is the least ``D^-1``-weighted actuation (3.32) in the reduced maps. To make the
  direct formulation answer the *same* question, its optimality (KKT) conditions are also
  constraints, with the multipliers ``mu`` (n), ``nu_c`` (n_c), ``nu_e`` (n_e) as extra
  variables. Lagrangian ``1/2 tau'^T D^-1 tau' + mu^T(Kbar dq + J_c^T df_c - S_a tau' +
  J_e^T df_e) + nu_c^T J_c dq + nu_e^T J_e dq``; stationarity in ``tau'``, ``dq``, ``df_c``::

      tau' = D S_a^T mu,   Kbar^T mu + J_c^T nu_c + J_e^T nu_e = 0,   J_c mu = 0.

  Checked numerically against ``B_q``, ``B_tau``, ``B_c`` of the reduced maps by
  :func:`check_against_reduced_maps` (printed at start, tested in
  ``tests/test_ablation_direct.py``). ``K_geo`` is symmetric for point forces; the skew
  part that grip moments add lies in the span of the constrained Jacobian rows and drops
  out, so ``Kbar^T`` vs ``Kbar`` does not change the blocks in this problem. Per vertex: ``tau_a,i = tau_a* - K_a dq_a,i +
  tau'_i``, ``f_c,i = f_c* + df_c,i``, slacks exactly as
  :func:`wrenchplan.statics.feasibility.check_response` computes them.

  Two quantities of the reduced problem need more than the vertex responses, and get
  extra variable blocks instead of an inverse:

  - the cost ``sum sigma_i^2(K_e) = ||K_e||_F^2`` with ``K_e = Lambda^-1``: per task
    direction ``k`` a block ``(dq, df_c, F)`` with ``Kbar dq + J_c^T df_c + J_e^T F = 0``,
    ``J_c dq = 0``, ``J_e dq = -e_k``, so that ``F = K_e e_k`` (the ``K_e > 0`` constraint
    uses the same columns);
  - the wrench-ball margin ``eps |B_tau,j|`` (3.22/3.25) needs the rows of ``B_tau`` and
    ``B_c``: when ``margins.wrench_ball > 0``, ``n_e`` more KKT blocks with ``df_e = e_k``.

  Variables are scaled by their magnitude at the start (per block and group), equation
  rows by the sum of |coefficient| x variable scale (row equilibration), so ``eq_tol = 1e-6`` of
  ``minimize_cobyla`` is a relative residual. The deviations start at the exact solution
  of the linear equations for the starting ``K_a`` (one dense solve before the optimiser
  starts, the most favourable start the direct form can have). The cost is normalised by
  its value at the start, as in the reduced problem.

Usage::

    python bench/ablation_direct.py                      # tiny robot + dual Panda, ~35 min
    python bench/ablation_direct.py --cases tiny_1       # ~1 min
    python bench/ablation_direct.py --cap 120 --panda-vertices 2

Writes ``bench/results/ablation.json`` and prints a markdown summary.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from wrenchplan.api import load_task as load_task_and_model
from wrenchplan.solve.cobyla import minimize_cobyla
from wrenchplan.solve.stiffness_opt import BUFFER, StiffnessProblem, solve_stiffness
from wrenchplan.spec.task_spec import WrenchSet

from _common import RESULTS, ROOT, provenance  # noqa: E402


class WallClockCap(Exception):
    """Raised from the cost function when the wall-clock cap is reached."""


# ---------------------------------------------------------------------------- direct form
@dataclass
class Layout:
    """Sizes of one KKT block ``[dq, df_c, tau', mu, nu_c, nu_e]`` and one K_e block
    ``[dq, df_c, F]``."""

    n: int
    n_c: int
    n_a: int
    n_e: int

    @property
    def kkt(self) -> int:
        return 2 * self.n + 2 * self.n_c + self.n_a + self.n_e

    @property
    def ke(self) -> int:
        return self.n + self.n_c + self.n_e

    def kkt_slices(self):
        n, c, a, e = self.n, self.n_c, self.n_a, self.n_e
        cuts = np.cumsum([0, n, c, a, n, c, e])
        return [slice(cuts[i], cuts[i + 1]) for i in range(6)]

    def ke_slices(self):
        n, c, e = self.n, self.n_c, self.n_e
        cuts = np.cumsum([0, n, c, e])
        return [slice(cuts[i], cuts[i + 1]) for i in range(3)]


class DirectProblem:
    """The direct formulation of (3.34) at the nominal state of ``prob`` (a reduced
    :class:`StiffnessProblem`, used only for its fixed data: ``K_geo``, ``J_c``, ``J_e``,
    ``tau_a*``, ``f_c*``, bounds and the ``K_a`` parametrisation ``x = K_a / tau_lim``)."""

    def __init__(self, prob: StiffnessProblem, x0: np.ndarray) -> None:
        if prob.full:
            raise ValueError("the direct formulation is written for diagonal K_a")
        self.prob = prob
        self._key = None
        m, t, d = prob.model, prob.task, prob.data
        self.model, self.task = m, t
        self.J_e, self.J_c = d.J_e, d.J_c
        self.K0 = d.K_f_full + d.K_geo  # Kbar without S_a K_a S_a^T
        self.act = m.act_idx
        self.tau_lim = m.tau_lim
        self.L = Layout(m.nv, d.J_c.shape[0], m.n_a, d.J_e.shape[0])
        V = np.asarray(t.wrench_set.vertices, dtype=float)
        self.dF_all = V - t.wrench_set.nominal
        self.moving = np.flatnonzero(np.abs(self.dF_all).max(axis=1) > 0)
        self.eps = t.margins.wrench_ball
        loads = [self.dF_all[self.moving]]
        if self.eps > 0:
            loads.append(np.eye(self.L.n_e))  # unit loads: the columns of B_tau, B_c
        self.loads = np.vstack(loads)  # (B, n_e): df_e of every KKT block
        self.n_kkt = len(self.loads)
        self.n_vert_blocks = len(self.moving)
        self.n_ke = self.L.n_e
        self.n_a = self.L.n_a
        self.size = self.n_a + self.n_kkt * self.L.kkt + self.n_ke * self.L.ke
        self.force_scale = prob.force_scale
        self.lo_x, self.hi_x = prob.bounds()
        # ---- scaling from the exact solution at x0
        u0, w0 = self.exact_blocks(x0)
        self.var_scale = self._variable_scales(u0, w0)
        self.row_scale = np.ones(self.n_eq_raw())
        self.row_scale = self._row_scales(x0, u0, w0)
        self.x_start = self.pack(x0, u0, w0)
        # cost normalised by its value at the default gain, as StiffnessProblem does (computed
        # here from the exact K_e blocks at that gain, no reduced map involved)
        Wd = self.exact_blocks(prob.default_x())[1]
        self.ref_cost = max(float(np.sum(Wd[:, self.L.ke_slices()[2]] ** 2)), 1e-12)
        self.n_eq = self.n_eq_raw()
        self.n_ineq = len(self.inequalities(self.x_start))

    # ------------------------------------------------------------------ helpers
    def Kbar(self, xK: np.ndarray) -> np.ndarray:
        K = self.K0.copy()
        K[self.act, self.act] += xK * self.tau_lim
        return K

    def n_eq_raw(self) -> int:
        return self.n_kkt * self.L.kkt + self.n_ke * self.L.ke

    def kkt_matrix(self, Kbar: np.ndarray) -> np.ndarray:
        """The square matrix of one KKT block (rows: primal (E), J_c dq, J_e dq,
        stationarity in tau', dq, df_c). Used only for the exact start and the checks."""
        L = self.L
        n, c, a, e = L.n, L.n_c, L.n_a, L.n_e
        sdq, sfc, stp, smu, snc, sne = L.kkt_slices()
        M = np.zeros((L.kkt, L.kkt))
        Sa = np.zeros((n, a))
        Sa[self.act, np.arange(a)] = 1.0
        r = np.cumsum([0, n, c, e, a, n, c])
        R = [slice(r[i], r[i + 1]) for i in range(6)]
        M[R[0], sdq], M[R[0], sfc], M[R[0], stp] = Kbar, self.J_c.T, -Sa
        M[R[1], sdq] = self.J_c
        M[R[2], sdq] = self.J_e
        M[R[3], stp], M[R[3], smu] = np.eye(a), -np.diag(self.tau_lim) @ Sa.T
        M[R[4], smu], M[R[4], snc], M[R[4], sne] = Kbar.T, self.J_c.T, self.J_e.T
        M[R[5], smu] = self.J_c
        return M

    def kkt_rhs(self, loads: np.ndarray) -> np.ndarray:
        """Right-hand sides ``(L.kkt, B)`` for the loads ``(B, n_e)``."""
        rhs = np.zeros((self.L.kkt, len(loads)))
        rhs[: self.L.n] = -self.J_e.T @ loads.T
        return rhs

    def ke_matrix(self, Kbar: np.ndarray) -> np.ndarray:
        L = self.L
        n, c = L.n, L.n_c
        M = np.zeros((L.ke, L.ke))
        M[:n, :n], M[:n, n:n + c], M[:n, n + c:] = Kbar, self.J_c.T, self.J_e.T
        M[n:n + c, :n] = self.J_c
        M[n + c:, :n] = self.J_e
        return M

    def exact_blocks(self, xK: np.ndarray):
        """The exact block values at ``K_a(xK)`` (dense linear solves)."""
        Kbar = self.Kbar(xK)
        U = np.linalg.solve(self.kkt_matrix(Kbar), self.kkt_rhs(self.loads)).T  # (B, kkt)
        rhs = np.zeros((self.L.ke, self.n_ke))
        rhs[self.L.n + self.L.n_c:] = -np.eye(self.L.n_e)
        W = np.linalg.solve(self.ke_matrix(Kbar), rhs).T  # (n_e, ke)
        return U, W

    def _variable_scales(self, U, W) -> np.ndarray:
        """Per block and variable group: the largest magnitude at the start; a group that is
        zero in one block takes the largest magnitude of that group over the blocks (1.0
        when it vanishes everywhere)."""
        s = [np.ones(self.n_a)]
        for blocks, slices in ((U, self.L.kkt_slices()), (W, self.L.ke_slices())):
            mags = np.array([[np.abs(row[sl]).max(initial=0.0) for sl in slices] for row in blocks])
            top = mags.max(axis=0)
            for b in range(len(blocks)):
                for g, sl in enumerate(slices):
                    mag = mags[b, g] if mags[b, g] > 1e-9 * top[g] else (top[g] if top[g] > 0 else 1.0)
                    s.append(np.full(sl.stop - sl.start, mag))
        return np.concatenate(s)

    def pack(self, xK, U, W) -> np.ndarray:
        raw = np.concatenate([np.asarray(xK, float), np.ravel(U), np.ravel(W)])
        out = raw / self.var_scale
        out[: self.n_a] = xK
        return out

    def unpack(self, y: np.ndarray):
        v = np.asarray(y, float) * self.var_scale
        xK = np.asarray(y[: self.n_a], float)
        k = self.n_a + self.n_kkt * self.L.kkt
        U = v[self.n_a:k].reshape(self.n_kkt, self.L.kkt)
        W = v[k:].reshape(self.n_ke, self.L.ke)
        return xK, U, W

    # ----------------------------------------------------------- evaluation
    def _raw_residuals(self, Kbar, U, W, absolute: bool = False) -> np.ndarray:
        """All equality residuals (unscaled). With ``absolute`` the sum of |terms| per row."""
        L = self.L
        sdq, sfc, stp, smu, snc, sne = L.kkt_slices()
        dq, dfc, tp, mu, nuc, nue = (U[:, s] for s in (sdq, sfc, stp, smu, snc, sne))
        Je, Jc, act, D = self.J_e, self.J_c, self.act, self.tau_lim
        F = self.loads
        f = np.abs if absolute else (lambda a: a)
        sgn = 1.0 if absolute else -1.0
        r1 = f(dq) @ f(Kbar).T + f(dfc) @ f(Jc) + f(F) @ f(Je)
        r1[:, act] += sgn * f(tp)
        r2 = f(dq) @ f(Jc).T
        r3 = f(dq) @ f(Je).T
        r4 = f(tp) + sgn * f(mu[:, act]) * D
        r5 = f(mu) @ f(Kbar) + f(nuc) @ f(Jc) + f(nue) @ f(Je)
        r6 = f(mu) @ f(Jc).T
        kq, kc, kF = (W[:, s] for s in L.ke_slices())
        r7 = f(kq) @ f(Kbar).T + f(kc) @ f(Jc) + f(kF) @ f(Je)
        r8 = f(kq) @ f(Jc).T
        r9 = f(kq) @ f(Je).T + np.eye(L.n_e)
        return np.concatenate([np.hstack([r1, r2, r3, r4, r5, r6]).ravel(), np.hstack([r7, r8, r9]).ravel()])

    def _row_scales(self, xK, U, W) -> np.ndarray:
        """Row equilibration: per equation the sum of |coefficient| x variable scale."""
        S = self.var_scale[self.n_a:]
        k = self.n_kkt * self.L.kkt
        Us, Ws = S[:k].reshape(U.shape), S[k:].reshape(W.shape)
        mag = self._raw_residuals(self.Kbar(xK), Us, Ws, absolute=True)
        return np.maximum(mag, 1e-12 * mag.max(initial=1.0))

    def evaluate(self, y: np.ndarray):
        """``(cost_raw, equalities, inequalities)`` at ``y``; cached for the last ``y``."""
        key = np.asarray(y, float).tobytes()
        if key == self._key:
            return self._value
        xK, U, W = self.unpack(y)
        Kbar = self.Kbar(xK)
        eq = self._raw_residuals(Kbar, U, W) / self.row_scale
        kq, kc, kF = (W[:, s] for s in self.L.ke_slices())
        K_e_T = kF  # row k = K_e e_k
        cost_raw = float(np.sum(K_e_T ** 2))
        ineq = self._inequalities(xK, Kbar, U, K_e_T)
        self._key, self._value = key, (cost_raw, eq, ineq)
        return self._value

    def vertex_response(self, xK, U):
        """``tau_a`` ``(N, n_a)``, ``f_c`` ``(N, n_c)`` at every vertex of ``W_e^d`` and the
        maps ``B_tau``, ``B_c`` from the unit-load blocks (``None`` when ``eps = 0``)."""
        L = self.L
        sdq, sfc, stp = L.kkt_slices()[:3]
        d = self.prob.data
        K_a = xK * self.tau_lim
        dtau = -K_a * U[:, sdq][:, self.act] + U[:, stp]  # (B, n_a)
        dfc = U[:, sfc]
        N = len(self.dF_all)
        tau = np.tile(d.tau_a0, (N, 1))
        f_c = np.tile(d.f_c0, (N, 1))
        nv = self.n_vert_blocks
        tau[self.moving] += dtau[:nv]
        f_c[self.moving] += dfc[:nv]
        B_tau = B_c = None
        if self.eps > 0:
            B_tau, B_c = dtau[nv:].T, dfc[nv:].T
        return tau, f_c, B_tau, B_c

    def slacks(self, xK, U) -> np.ndarray:
        """Slacks ``(N, m)`` as :func:`wrenchplan.statics.feasibility.check_response` computes them."""
        m, t = self.model, self.task
        mg = t.margins
        tau, f_c, B_tau, B_c = self.vertex_response(xK, U)
        g_tau = 0.0 if B_tau is None else self.eps * np.linalg.norm(B_tau, axis=1)
        upper = m.tau_max - mg.torque - tau - g_tau
        lower = tau - (m.tau_min + mg.torque) - g_tau
        s = np.empty((len(tau), 2 * self.n_a))
        s[:, 0::2], s[:, 1::2] = upper, lower
        cs = t.contact.slacks(f_c, mg.contact)
        if B_c is not None:
            cs = cs - self.eps * t.contact.slack_gradient_norms(B_c)
        return np.hstack([s, cs])

    def _inequalities(self, xK, Kbar, U, K_e_T) -> np.ndarray:
        """As ``StiffnessProblem.inequalities``: one row per vertex, the largest of its scaled
        slack violations (with ``BUFFER``) and of its deflection bound
        ``|dq_i|_inf <= max_deflection`` (``dq_i`` a variable here); then the stability margin
        ``lambda_min(sym Kbar) >= kappa`` and ``K_e > 0``."""
        p = self.prob
        sl = self.slacks(xK, U)
        scales = np.array([self.tau_lim[k // 2] for k in range(2 * self.n_a)] + [self.force_scale] * (sl.shape[1] - 2 * self.n_a))
        s = BUFFER - sl / scales
        Kb = 0.5 * (Kbar + Kbar.T)
        Ke = 0.5 * (K_e_T + K_e_T.T)
        eig_b = (p.kappa - np.linalg.eigvalsh(Kb).min()) / p.kappa
        eig_e = 1e-6 - np.linalg.eigvalsh(Ke).min() / max(np.abs(Ke).max(), 1e-9)
        dq = np.zeros((len(self.dF_all), self.L.n))
        dq[self.moving] = U[: self.n_vert_blocks, self.L.kkt_slices()[0]]
        defl = (np.abs(dq) - p.max_deflection) / p.max_deflection
        return np.concatenate([np.maximum(s.max(axis=1), defl.max(axis=1)), [eig_b, eig_e]])

    # -------------------------------------------------------- COBYLA interface
    def _cost_raw(self, y) -> float:
        return self.evaluate(y)[0]

    def cost(self, y) -> float:
        return self._cost_raw(y) / self.ref_cost

    def equalities(self, y) -> np.ndarray:
        return self.evaluate(y)[1]

    def inequalities(self, y) -> np.ndarray:
        return self.evaluate(y)[2]

    def bounds(self):
        lo = np.full(self.size, -1e3)
        hi = np.full(self.size, 1e3)
        lo[: self.n_a], hi[: self.n_a] = self.lo_x, self.hi_x
        return lo, hi

    def initial_step(self, frac_K: float = 0.2, step_dev: float = 0.2) -> np.ndarray:
        step = np.full(self.size, step_dev)
        step[: self.n_a] = frac_K * (self.hi_x - self.lo_x)
        return step

    def K_a(self, y) -> np.ndarray:
        return np.diag(np.asarray(y[: self.n_a]) * self.tau_lim)


def check_against_reduced_maps(prob: StiffnessProblem, direct: DirectProblem, xK: np.ndarray) -> dict:
    """The KKT blocks solved exactly vs the reduced maps at ``K_a(xK)``: relative errors of
    ``dq``, ``tau_a``, ``f_c`` deviations, of ``K_e``, of the slacks, and the equality
    residual of the exact blocks (should be ~1e-12)."""
    K_a, mp = prob.maps(xK)
    U, W = direct.exact_blocks(xK)
    L = direct.L
    sdq, sfc, stp = L.kkt_slices()[:3]
    loads = direct.loads
    dq_red = loads @ mp.B_q.T
    dtau_red = loads @ mp.B_tau.T
    dfc_red = loads @ mp.B_c.T
    dtau_dir = -np.diag(K_a) * U[:, sdq][:, direct.act] + U[:, stp]
    rel = lambda a, b: float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))
    K_e_dir = W[:, L.ke_slices()[2]].T
    y = direct.pack(xK, U, W)
    _, chk = prob.check(xK)
    sl_dir = direct.slacks(xK, U)
    cost_red = prob._cost_raw(xK)
    return {
        "dq_rel_err": rel(U[:, sdq], dq_red),
        "tau_a_rel_err": rel(dtau_dir, dtau_red),
        "f_c_rel_err": rel(U[:, sfc], dfc_red),
        "K_e_rel_err": rel(K_e_dir, mp.K_e),
        "slack_abs_err": float(np.abs(sl_dir - chk.slacks).max()),
        "inequality_abs_err": float(np.abs(direct.inequalities(y) - prob.inequalities(xK)).max()),
        "cost_rel_err": abs(direct._cost_raw(y) - cost_red) / cost_red,
        "equality_residual": float(np.abs(direct.equalities(y)).max()),
    }


# ----------------------------------------------------------------------- runners
class Tracker:
    """Wraps a problem's cost: counts evaluations, keeps the best point by the rule of
    ``minimize_cobyla`` (feasible within the tolerances first, then lowest cost), records
    when the answer was first reached, and stops at the wall-clock cap."""

    def __init__(self, cost, violation, K_a_of, target_cost=None, cap=None, ineq_tol=1e-8, every=500, on_update=None):
        self.cost_fn, self.violation, self.K_a_of = cost, violation, K_a_of
        self.target_cost, self.cap, self.ineq_tol, self.every = target_cost, cap, ineq_tol, every
        self.on_update = on_update
        self.evals = 0
        self.best = None
        self.t0 = None
        self.t_last = None
        self.longest_gap = 0.0
        self.reached = None
        self.trace = []
        self.start_cost = None
        self.last = None
        self.best_improving = None  # least violation among points cheaper than the start

    def start(self):
        self.t0 = self.t_last = time.perf_counter()

    def __call__(self, y):
        now = time.perf_counter()
        if self.cap is not None and now - self.t0 > self.cap:
            raise WallClockCap()
        self.longest_gap = max(self.longest_gap, now - self.t_last)
        self.evals += 1
        c = float(self.cost_fn(y))
        v = self.violation(y)
        feas = v <= self.ineq_tol
        if self.start_cost is None:
            self.start_cost = c
        self.last = {"evaluation": self.evals, "cost": c, "violation": v}
        if c < self.start_cost - 1e-9 * abs(self.start_cost) and (self.best_improving is None or v < self.best_improving["violation"]):
            self.best_improving = {"evaluation": self.evals, "cost": c, "violation": v}
        key = (not feas, c if feas else v)
        improved = self.best is None or key < self.best[0]
        if improved:
            self.best = (key, np.array(y), c, v)
        if self.reached is None and self.target_cost is not None and feas and c <= self.target_cost:
            self.reached = {"seconds": time.perf_counter() - self.t0, "evaluations": self.evals}
        if self.evals % self.every == 0:
            self.trace.append({"evaluations": self.evals, "seconds": round(time.perf_counter() - self.t0, 3),
                               "best_cost": self.best[2], "best_violation": self.best[3], "cost": c, "violation": v})
        self.t_last = time.perf_counter()
        if self.on_update is not None:
            self.on_update(self, improved)
        return c

    def snapshot(self, **extra) -> dict:
        _, y, c, v = self.best
        return {"evaluations": self.evals, "seconds": time.perf_counter() - self.t0,
                "last_evaluation_s": self.t_last - self.t0, "longest_gap_s": self.longest_gap,
                "y": y, "cost": c, "violation": v, "reached": self.reached, "trace": list(self.trace),
                "start_cost": self.start_cost, "last_iterate": self.last, "least_violation_below_start_cost": self.best_improving,
                **extra}


def run_reduced(prob: StiffnessProblem, x0, solver, max_evals, target_cost=None):
    lo, hi = prob.bounds()

    def violation(x):
        return float(np.max(prob.inequalities(x), initial=0.0))

    tr = Tracker(prob.cost, violation, prob.K_a, target_cost)
    tr.start()
    res = minimize_cobyla(
        tr, x0, lo, hi, inequalities=prob.inequalities, n_ineq=prob.n_ineq,
        xtol_rel=solver.xtol_rel, ftol_rel=solver.ftol_rel, max_evals=max_evals,
        initial_step=0.2 * (hi - lo),
    )
    seconds = time.perf_counter() - tr.t0
    return {
        "seconds": seconds, "evaluations": res.evaluations, "status": res.status,
        "cost": res.cost, "max_violation": res.max_violation, "x": res.x,
        "K_a_diag": np.diag(prob.K_a(res.x)), "reached": tr.reached,
        "seconds_per_evaluation": seconds / max(res.evaluations, 1),
    }


def _direct_cobyla(direct: DirectProblem, solver, max_evals, cap, target_cost, eq_tol, step_dev, on_update=None):
    """One COBYLA run of the direct form; returns ``(tracker, status)``."""
    lo, hi = direct.bounds()

    def violation(y):
        v = float(np.max(direct.inequalities(y), initial=0.0))
        return max(v, float(np.max(np.abs(direct.equalities(y)) - eq_tol, initial=0.0)))

    tr = Tracker(direct.cost, violation, direct.K_a, target_cost, cap=cap, on_update=on_update)
    tr.start()
    try:
        res = minimize_cobyla(
            tr, direct.x_start, lo, hi, inequalities=direct.inequalities, equalities=direct.equalities,
            n_ineq=direct.n_ineq, n_eq=direct.n_eq, eq_tol=eq_tol,
            xtol_rel=solver.xtol_rel, ftol_rel=solver.ftol_rel, max_evals=max_evals,
            initial_step=direct.initial_step(step_dev=step_dev),
        )
        status = res.status
    except WallClockCap:
        status = f"wall-clock cap {cap:g} s reached"
    return tr, status


def _direct_child(conn, direct, solver, max_evals, cap, target_cost, eq_tol, step_dev):
    """Child process: run COBYLA, stream the best point (throttled) and the final state."""
    last = [0.0]

    def on_update(tr, improved):
        now = time.perf_counter()
        if now - last[0] > 0.5 or (improved and now - last[0] > 0.05):
            conn.send(tr.snapshot(final=False))
            last[0] = now

    tr, status = _direct_cobyla(direct, solver, max_evals, cap, target_cost, eq_tol, step_dev, on_update)
    conn.send(tr.snapshot(final=True, status=status))
    conn.close()


def run_direct(direct: DirectProblem, solver, max_evals, cap, target_cost=None, eq_tol=1e-6, step_dev=0.2,
               grace: float = 60.0):
    """The direct form under COBYLA. With a wall-clock ``cap`` it runs in a forked child:
    nlopt's COBYLA can spend minutes inside one iteration (its subproblem with hundreds of
    variables and constraints), where no Python callback can stop it, so the child is
    killed ``grace`` seconds after the cap and the last best point it reported is used."""
    t0 = time.perf_counter()
    if cap is None:
        tr, status = _direct_cobyla(direct, solver, max_evals, cap, target_cost, eq_tol, step_dev)
        snap = tr.snapshot(final=True, status=status)
    else:
        import multiprocessing as mp

        ctx = mp.get_context("fork")
        recv, send = ctx.Pipe(duplex=False)
        child = ctx.Process(target=_direct_child, args=(send, direct, solver, max_evals, cap, target_cost, eq_tol, step_dev))
        child.start()
        send.close()
        snap, status = None, None
        deadline = t0 + cap + grace
        while True:
            remaining = deadline - time.perf_counter()
            if remaining <= 0:
                child.terminate()
                since = time.perf_counter() - t0 - (snap["last_evaluation_s"] if snap else 0.0)
                status = (f"killed {grace:g} s after the {cap:g} s cap: COBYLA had returned no evaluation "
                          f"for {since:.0f} s (inside one iteration)")
                break
            if recv.poll(min(remaining, 1.0)):
                try:
                    snap = recv.recv()
                except EOFError:
                    break
                if snap.get("final"):
                    status = snap["status"]
                    break
            elif not child.is_alive() and not recv.poll():
                break
        child.join(timeout=10)
        if snap is None:
            raise RuntimeError("the direct COBYLA child reported nothing")
        status = status or "child ended without a final report"
    seconds = time.perf_counter() - t0
    y = snap["y"]
    eq = direct.equalities(y)
    return {
        "seconds": seconds, "evaluations": snap["evaluations"], "status": status,
        "cost": snap["cost"], "max_violation": snap["violation"],
        "equality_residual_max": float(np.abs(eq).max()),
        "inequality_max": float(np.max(direct.inequalities(y))),
        "y": y, "K_a_diag": np.diag(direct.K_a(y)), "reached": snap["reached"], "trace": snap["trace"],
        "last_evaluation_s": snap["last_evaluation_s"], "longest_gap_between_evaluations_s": snap["longest_gap_s"],
        "start_cost": snap["start_cost"], "last_iterate": snap["last_iterate"],
        "least_violation_below_start_cost": snap["least_violation_below_start_cost"],
        "seconds_per_evaluation": snap["last_evaluation_s"] / max(snap["evaluations"], 1),
    }


def sensitive_joints(prob: StiffnessProblem, x: np.ndarray, rel: float = 1e-6) -> np.ndarray:
    """Joints whose ``K_a`` changes the cost or any constraint at ``x`` (the others, e.g. a
    joint locked by the support contact, are not determined by (3.34))."""
    base_c = prob.cost(x)
    base_g = prob.inequalities(x)
    out = []
    for k in range(len(x)):
        xp = np.array(x)
        xp[k] *= 1.0 + 1e-3
        dc = abs(prob.cost(xp) - base_c)
        dg = np.abs(prob.inequalities(xp) - base_g).max()
        out.append(dc > rel * abs(base_c) or dg > rel)
    prob.maps(x)
    return np.array(out)


def compare(red: dict, dire: dict, mask: np.ndarray) -> dict:
    kr, kd = red["K_a_diag"], dire["K_a_diag"]
    d = np.abs(kd - kr) / np.maximum(np.abs(kr), 1e-12)
    return {
        "K_a_rel_diff_max": float(d.max()),
        "K_a_rel_diff_max_determined_joints": float(d[mask].max()) if mask.any() else 0.0,
        "K_a_rel_diff_norm": float(np.linalg.norm(kd - kr) / np.linalg.norm(kr)),
        "cost_rel_diff": float(abs(dire["cost"] - red["cost"]) / max(abs(red["cost"]), 1e-12)),
    }


def subset_task(task, keep: int):
    """The task with ``W_e^d`` cut to the nominal and the first ``keep`` moving vertices."""
    V = np.asarray(task.wrench_set.vertices)
    dF = V - task.wrench_set.nominal
    moving = np.flatnonzero(np.abs(dF).max(axis=1) > 0)
    fixed = np.flatnonzero(np.abs(dF).max(axis=1) == 0)
    idx = np.concatenate([fixed, moving[:keep]]).astype(int)
    ws = WrenchSet(V[idx], task.wrench_set.nominal, task.wrench_set.kind + f"[subset {keep}]")
    return replace(task, wrench_set=ws)


def nominal_state(task, model):
    """``(q*, tau_a*, f_c*)``: the configuration stage of ``solve`` (IK + (3.33) rounds)."""
    from wrenchplan.solve.algorithm import solve_task

    t0 = time.perf_counter()
    plan = solve_task(task, model)
    return plan, time.perf_counter() - t0


def run_case(name, task, model, state, cap, max_evals_direct, step_dev=0.2, tol_agree=1e-2):
    q, tau_a, f_c = state
    solver = task.solver
    print(f"\n== {name}: {model.spec.name}, task {task.name}, {len(task.wrench_set.vertices)} vertices", flush=True)
    t0 = time.perf_counter()
    prob = StiffnessProblem(model, task, q, tau_a, f_c, False)
    setup_reduced = time.perf_counter() - t0

    # the library's own path (several starts), for reference
    t0 = time.perf_counter()
    lib = solve_stiffness(model, task, q, tau_a, f_c)
    lib_seconds = time.perf_counter() - t0
    # the start for the side-by-side runs: the first of solve_stiffness's starts that is
    # feasible for the reduced form (the same start is then given to the direct form)
    lo, hi = prob.bounds()
    starts = [("default", prob.default_x()), ("upper bound", hi.copy()), ("lo + 0.25 (hi - lo)", lo + 0.25 * (hi - lo))]
    tried = []
    for start_name, x0 in starts:
        r = run_reduced(prob, x0, solver, solver.max_evals_stiffness)
        r["start"] = start_name
        tried.append(r)
        if r["max_violation"] <= 1e-8:  # feasible within minimize_cobyla's tolerance
            break
    red = min(tried, key=lambda r: (r["max_violation"] > 1e-8, r["max_violation"] if r["max_violation"] > 1e-8 else 0.0))
    x0 = dict(starts)[red["start"]]
    print(f"reduced: {red['evaluations']} evaluations, {red['seconds']:.3f} s, cost {red['cost']:.6g}, "
          f"violation {red['max_violation']:.2e} ({red['status']}, start {red['start']})", flush=True)

    t0 = time.perf_counter()
    direct = DirectProblem(prob, x0)
    setup_direct = time.perf_counter() - t0
    maps_check = check_against_reduced_maps(prob, direct, red["x"])
    print(f"direct: {direct.size} variables, {direct.n_eq} equalities, {direct.n_ineq} inequalities; "
          f"exact blocks vs reduced maps at the reduced optimum: "
          + ", ".join(f"{k} {v:.1e}" for k, v in maps_check.items()), flush=True)

    # the direct run is timed to the first point as good as the reduced answer (feasible,
    # cost within 0.1 %); the reduced run's time is its whole run (favours the direct form)
    target = red["cost"] * (1.0 + 1e-3) if red["max_violation"] <= 1e-8 else None
    dire = run_direct(direct, solver, max_evals_direct, cap, target_cost=target, step_dev=step_dev)
    print(f"direct: {dire['evaluations']} evaluations, {dire['seconds']:.1f} s, best cost {dire['cost']:.6g}, "
          f"violation {dire['max_violation']:.2e}, equality residual {dire['equality_residual_max']:.2e} "
          f"({dire['status']})", flush=True)
    mask = sensitive_joints(prob, red["x"])
    cmp = compare(red, dire, mask)
    direct_converged = dire["max_violation"] <= 1e-8 and cmp["K_a_rel_diff_max_determined_joints"] <= tol_agree
    t_dir = dire["reached"]["seconds"] if dire["reached"] is not None else dire["seconds"]
    # conservative: the reduced time counts every start it needed, the direct one only runs
    # from the start that worked for the reduced form
    red_total = sum(r["seconds"] for r in tried)
    ratio = t_dir / red_total
    out = {
        "case": name, "robot": model.spec.name, "task": task.name,
        "vertices": int(len(task.wrench_set.vertices)), "moving_vertices": int(direct.n_vert_blocks),
        "reduced": {
            "variables": int(len(x0)), "inequalities": int(prob.n_ineq), "equalities": 0,
            "setup_seconds": setup_reduced, **{k: v for k, v in red.items() if k != "x"},
        },
        "reduced_starts_tried": [{k: r[k] for k in ("start", "seconds", "evaluations", "cost", "max_violation", "status")} for r in tried],
        "reduced_library_solve_stiffness": {"seconds": lib_seconds, "evaluations": lib.evaluations,
                                             "max_violation": lib.max_violation, "K_a_diag": np.diag(lib.K_a)},
        "direct": {
            "variables": int(direct.size), "equalities": int(direct.n_eq), "inequalities": int(direct.n_ineq),
            "kkt_blocks": int(direct.n_kkt), "unit_load_blocks": int(direct.n_kkt - direct.n_vert_blocks),
            "K_e_blocks": int(direct.n_ke), "setup_seconds": setup_direct,
            "cap_seconds": cap, "max_evaluations": max_evals_direct, "deviation_initial_step": step_dev,
            **{k: v for k, v in dire.items() if k != "y"},
        },
        "maps_check_at_reduced_optimum": maps_check,
        "determined_joints": [j for j, s in zip(model.spec.actuated_joints, mask) if s],
        "agreement": cmp,
        "direct_reached_reduced_answer": bool(direct_converged),
        "reduced_seconds_all_starts_tried": red_total,
        "time_ratio_direct_over_reduced": ratio,
        "time_ratio_is_lower_bound": dire["reached"] is None,
        "evaluation_ratio_direct_over_reduced": dire["evaluations"] / max(red["evaluations"], 1),
    }
    return out


def _jsonable(o):
    if isinstance(o, dict):
        return {k: _jsonable(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_jsonable(v) for v in o]
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer, np.bool_)):
        return o.item()
    return o


def _improving(d: dict) -> str:
    b = d.get("least_violation_below_start_cost")
    return "none" if b is None else f"{b['violation']:.2e} ({b['cost']:.4g})"


def summary_markdown(res: dict) -> str:
    lines = [
        "### Ablation: reduced vs direct stiffness optimisation (thesis Sec. 3.5.2)",
        "",
        "Same COBYLA (`minimize_cobyla`), same start, tolerances (xtol_rel, ftol_rel, ineq 1e-8; "
        "direct equalities 1e-6 relative), margins, constraint scaling and BUFFER; one run, one machine. "
        "Reduced: evaluations and time over every start of `solve_stiffness` it needed until feasible; the direct form "
        "runs only from the start that worked (conservative). Direct time: to its first point as good as the reduced "
        "answer (feasible, cost within 0.1 %), else its whole run (then the ratio is a lower bound). "
        "Direct runs are capped by wall clock (and killed 60 s after the cap when COBYLA is stuck inside one iteration). "
        "Violations are scaled (torques / tau_lim, forces / force scale, equations relative to their row magnitude); "
        "the direct best point is the best evaluated point that is feasible within the tolerances, so a cost of 1 means "
        "COBYLA never found a feasible point better than its start.",
        "",
        "| case | vertices (moving) | reduced: vars / evals / time | direct: vars / eq / evals / time | direct status | "
        "direct best point: violation (eq residual) | cost reduced / direct best (1 = start) "
        "| direct iterates cheaper than the start: least violation (its cost) | K_a rel. diff (determined joints) | time ratio direct/reduced |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in res["cases"]:
        r, d, a = c["reduced"], c["direct"], c["agreement"]
        ratio = f"{c['time_ratio_direct_over_reduced']:.0f}x" + (" (lower bound: not converged)" if c["time_ratio_is_lower_bound"] else "")
        lines.append(
            f"| {c['case']} | {c['vertices']} ({c['moving_vertices']}) | {r['variables']} / {sum(t['evaluations'] for t in c['reduced_starts_tried'])} / "
            f"{c['reduced_seconds_all_starts_tried']:.3f} s ({len(c['reduced_starts_tried'])} start{'s' if len(c['reduced_starts_tried']) > 1 else ''}) "
            f"| {d['variables']} / {d['equalities']} / {d['evaluations']} / {d['seconds']:.1f} s | {d['status']} "
            f"| {d['max_violation']:.2e} ({d['equality_residual_max']:.1e}) | {r['cost']:.4g} / {d['cost']:.4g} "
            f"| {_improving(d)} "
            f"| {a['K_a_rel_diff_max_determined_joints']:.2e} | {ratio} |"
        )
    lines += ["", "Exact KKT blocks vs the reduced maps at the reduced optimum (max relative error): " + "; ".join(
        f"{c['case']}: tau_a {c['maps_check_at_reduced_optimum']['tau_a_rel_err']:.1e}, f_c {c['maps_check_at_reduced_optimum']['f_c_rel_err']:.1e}, "
        f"K_e {c['maps_check_at_reduced_optimum']['K_e_rel_err']:.1e}" for c in res["cases"])]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", default="tiny_1,tiny,panda_subset,panda_full",
                    help="comma list of: tiny_1 (tiny robot, one vertex), tiny (all 8 vertices), "
                         "panda_subset (dual Panda, --panda-vertices vertices), panda_full")
    ap.add_argument("--task", default="tasks/bilateral_I.yaml", help="dual-Panda task")
    ap.add_argument("--panda-vertices", type=int, default=2, help="moving vertices kept in panda_subset")
    ap.add_argument("--cap", type=float, default=600.0, help="wall-clock cap of each direct run [s]")
    ap.add_argument("--max-evals", type=int, default=1_000_000, help="evaluation budget of each direct run")
    ap.add_argument("--step", type=float, default=0.2, help="initial step of the scaled deviation variables")
    ap.add_argument("--out", default=str(RESULTS / "ablation.json"))
    args = ap.parse_args(argv)
    cases = [c.strip() for c in args.cases.split(",") if c.strip()]
    t_start = time.perf_counter()
    res = {"provenance": provenance(), "benchmark": "ablation_direct", "python": platform.python_version(), "machine": platform.machine(),
           "cpus": os.cpu_count(), "loadavg_start": os.getloadavg(), "cases": []}

    if "tiny" in cases or "tiny_1" in cases:
        task, model = load_task_and_model(ROOT / "tests/data/tiny_task.yaml")
        plan, s = nominal_state(task, model)
        print(f"tiny: nominal state from solve_task in {s:.2f} s", flush=True)
        st = (plan.config.q, plan.config.tau_a, plan.config.f_c)
        if "tiny_1" in cases:
            res["cases"].append(run_case("tiny 1 vertex", subset_task(task, 1), model, st, args.cap, args.max_evals, args.step))
        if "tiny" in cases:
            res["cases"].append(run_case("tiny all vertices", task, model, st, args.cap, args.max_evals, args.step))
    if any(c.startswith("panda") for c in cases):
        task, model = load_task_and_model(ROOT / args.task)
        plan, s = nominal_state(task, model)
        print(f"dual panda: nominal state from solve_task({task.name}) in {s:.1f} s", flush=True)
        st = (plan.config.q, plan.config.tau_a, plan.config.f_c)
        if "panda_subset" in cases:
            sub = subset_task(task, args.panda_vertices)
            res["cases"].append(run_case(f"dual_panda {args.panda_vertices} vertices", sub, model, st,
                                         args.cap, args.max_evals, args.step))
        if "panda_full" in cases:
            res["cases"].append(run_case("dual_panda all vertices", task, model, st, args.cap, args.max_evals, args.step))
    res["loadavg_end"] = os.getloadavg()
    res["total_seconds"] = time.perf_counter() - t_start
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(_jsonable(res), indent=1))
    md = summary_markdown(res)
    out.with_suffix(".md").write_text(md + "\n")
    print()
    print(md)
    print(f"\nwritten {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
