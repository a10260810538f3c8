"""Active stiffness optimisation (thesis 3.34) with COBYLA, in the reduced formulation.

At a fixed nominal state only ``K_a`` varies: ``K_geo``, ``J_c``, ``J_e`` are computed once,
and every evaluation maps the vertices of ``W_e^d`` through the affine maps of
:mod:`wrenchplan.statics.stiffness` (the thesis's central computational point, Sec. 3.5.2).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from .cobyla import CobylaResult, Stall, minimize_cobyla
from ..errors import NumericalError
from ..statics.feasibility import check_response, vertex_slacks
from ..model import RobotModel
from ..statics.response import TorqueBox, VertexResponse
from ..statics.stiffness import compute_stiffness_maps, effective_stiffness
from ..spec.task_spec import TaskSpec


# required scaled slack inside the optimisers (a fraction of tau_lim or of the force scale),
# so that COBYLA's constraint tolerance cannot leave a vertex a hair outside W_e
BUFFER = 1e-3
# constraint tolerance of minimize_cobyla: a point within it counts as feasible (BUFFER >> it)
FEASIBLE_TOL = 1e-8
#: early stop of (3.34): the best normalised cost improved by < 1 % over 100 evaluations,
#: or, with no fitting K_a yet, the least violation by < 1 % over 300 (issue 11: was 0.5 % over
#: 150; 40 % fewer stiffness evaluations on the reference tasks, every verdict kept)
STIFFNESS_STALL = Stall(window=100, rtol=1e-2, window_infeasible=300)


@dataclass(frozen=True)
class StiffnessProblemData:
    """What stays fixed while ``K_a`` varies."""

    K_f_full: np.ndarray
    K_geo: np.ndarray
    J_e: np.ndarray
    J_c: np.ndarray
    tau_a0: np.ndarray
    f_c0: np.ndarray


class StiffnessProblem:
    """Cost and constraints of (3.34) as functions of ``x = K_a / tau_lim`` (diagonal) or of
    the upper triangle of ``K_a / sqrt(tau_lim_i tau_lim_j)`` (full symmetric)."""

    def __init__(self, model: RobotModel, task: TaskSpec, q, tau_a, f_c, full: bool = False) -> None:
        self.model, self.task, self.full = model, task, full
        Kg = model.geometric_stiffness_total(q, f_c, task.wrench_set.nominal)
        self.data = StiffnessProblemData(
            model.K_f_full(), Kg, model.jacobian(q, model.task_frame, task.task_rows),
            model.jacobian(q, model.support_frame, task.contact.rows), np.asarray(tau_a), np.asarray(f_c),
        )
        self.scale = model.tau_lim
        self.box = TorqueBox.of(model)
        n_a = model.n_a
        self.iu = np.triu_indices(n_a)
        self.force_scale = task.contact.force_scale
        self.dF = task.wrench_set.vertices - task.wrench_set.nominal
        self.kappa = stability_margin(model, task)
        self.max_deflection = task.solver.max_deflection
        self.ref_cost = 1.0
        self._scales = None
        x0 = self.default_x()
        self.n_ineq = len(self.inequalities(x0))
        self.ref_cost = max(self._cost_raw(x0), 1e-12)

    # ----------------------------------------------------------- variables
    def K_a(self, x: np.ndarray) -> np.ndarray:
        if not self.full:
            return np.diag(x * self.scale)
        n = self.model.n_a
        U = np.zeros((n, n))
        U[self.iu] = x
        K = U + U.T - np.diag(np.diag(U))
        s = np.sqrt(self.scale)
        return K * np.outer(s, s)

    def x_of(self, K_a: np.ndarray) -> np.ndarray:
        if not self.full:
            return np.diag(K_a) / self.scale
        s = np.sqrt(self.scale)
        return (K_a / np.outer(s, s))[self.iu]

    def bounds(self):
        lo_d, hi_d = self.model.spec.K_a_min_per_tau_lim, self.model.spec.K_a_max_per_tau_lim
        n = self.model.n_a
        if not self.full:
            return np.full(n, lo_d), np.full(n, hi_d)
        diag = self.iu[0] == self.iu[1]
        lo = np.where(diag, lo_d, -hi_d)
        hi = np.full(len(diag), hi_d)
        return lo, hi

    def default_x(self) -> np.ndarray:
        """The default gain: geometric mean of the bounds (also the unoptimised ``K_a``)."""
        return self.x_of(default_K_a(self.model))

    # ----------------------------------------------------------- functions
    def maps(self, x: np.ndarray):
        """``(K_a, maps)`` at ``x``; the last result is cached (cost and constraints share it)."""
        key = np.asarray(x, dtype=float).tobytes()
        cached = getattr(self, "_cache", None)
        if cached is not None and cached[0] == key:
            if isinstance(cached[1], Exception):
                raise cached[1]
            return cached[1]
        d, m = self.data, self.model
        K_a = self.K_a(x)
        Kbar = effective_stiffness(d.K_f_full, m.embed_actuated(K_a), d.K_geo)
        try:
            out = K_a, compute_stiffness_maps(Kbar, d.J_e, m.act_idx, K_a, m.tau_lim, d.J_c, check=False)
        except NumericalError as exc:
            self._cache = (key, exc)
            raise
        self._cache = (key, out)
        return out

    def _cost_raw(self, x: np.ndarray) -> float:
        try:
            _, mp = self.maps(x)
        except NumericalError:
            return np.inf
        return float(np.sum(mp.K_e ** 2))

    def cost(self, x: np.ndarray) -> float:
        """``sum sigma_i^2(K_e)`` (3.34a), normalised by its value at the default gain."""
        return self._cost_raw(x) / self.ref_cost

    def check(self, x: np.ndarray):
        _, mp = self.maps(x)
        t = self.task
        return mp, check_response(t.wrench_set.vertices, VertexResponse.from_maps(mp, t.wrench_set.nominal,
                                  self.data.tau_a0, self.data.f_c0), self.box, t.margins, t.contact)

    def inequalities(self, x: np.ndarray) -> np.ndarray:
        """``<= 0``, one row per vertex of ``W_e^d`` plus two: at each vertex the largest of
        its scaled slack violations (3.34c/d) and of its deflection bound
        ``|dq|_inf <= max_deflection`` (which keeps the plan where the linearisation holds);
        then ``Kbar > 0`` (3.34b) with the stability margin ``lambda_min(Kbar) >= kappa``,
        and ``K_e > 0``. The deflection and stability margins are wrenchplan's, not the
        thesis's; the per-vertex aggregation keeps COBYLA's bookkeeping small (it grows with
        the number of constraints) while every vertex keeps a row of its own."""
        try:
            _, mp = self.maps(x)
        except NumericalError:
            return np.full(getattr(self, "n_ineq", 1), 1e3)
        t, d = self.task, self.data
        slacks = vertex_slacks(self.dF, d.tau_a0, mp.B_tau, d.f_c0, mp.B_c, self.box, t.margins, t.contact)
        if self._scales is None:
            n_a = self.model.n_a
            self._scales = np.concatenate([np.repeat(self.scale, 2), np.full(slacks.shape[1] - 2 * n_a, self.force_scale)])
        s = BUFFER - slacks / self._scales
        dq = self.dF @ mp.B_q.T
        defl = (np.abs(dq) - self.max_deflection) / self.max_deflection
        per_vertex = np.maximum(s.max(axis=1), defl.max(axis=1))
        Kb = 0.5 * (mp.Kbar + mp.Kbar.T)
        Ke = 0.5 * (mp.K_e + mp.K_e.T)
        eig_b = (self.kappa - np.linalg.eigvalsh(Kb).min()) / self.kappa
        eig_e = 1e-6 - np.linalg.eigvalsh(Ke).min() / max(np.abs(Ke).max(), 1e-9)
        return np.concatenate([per_vertex, [eig_b, eig_e]])


def stability_margin(model: RobotModel, task: TaskSpec) -> float:
    """Required ``lambda_min(sym Kbar)`` [N m/rad]: the task's ``solver.min_stiffness_eig``
    or, by default, half the smallest lower bound of ``K_a``."""
    if task.solver.min_stiffness_eig is not None:
        return task.solver.min_stiffness_eig
    return 0.5 * float(model.K_a_bounds[0].min())


def default_K_a(model: RobotModel) -> np.ndarray:
    """Default diagonal ``K_a``: the geometric mean of its bounds [N m/rad]."""
    lo, hi = model.K_a_bounds
    return np.diag(np.sqrt(lo * hi))


@dataclass(frozen=True)
class StiffnessResult:
    """``K_a*`` from (3.34) with its COBYLA run(s)."""

    K_a: np.ndarray
    cobyla: CobylaResult
    max_violation: float
    evaluations: int

    @property
    def success(self) -> bool:
        """Every constraint within COBYLA's tolerance (``BUFFER`` keeps that a true fit)."""
        return self.max_violation <= FEASIBLE_TOL


def solve_stiffness(
    model: RobotModel, task: TaskSpec, q, tau_a, f_c,
    progress: Optional[Callable[[int, float, float], None]] = None,
    hopeless: float = 0.05,
) -> StiffnessResult:
    """Solve (3.34) from the default gain, then from the other starts if still infeasible.

    The starts are tried in a fixed order and the first feasible result is kept
    (deterministic); if none is feasible, the least violating one. When the first run ends
    far from feasible (scaled violation > ``hopeless``), the configuration itself is the
    problem and the other starts are skipped (the caller restores the configuration).
    """
    prob = StiffnessProblem(model, task, q, tau_a, f_c, task.solver.K_a_full)
    lo, hi = prob.bounds()
    starts = [prob.default_x(), hi.copy(), lo + 0.25 * (hi - lo)]
    if prob.full:
        starts = starts[:1]
    best, total = None, 0
    for x0 in starts:
        res = minimize_cobyla(
            prob.cost, x0, lo, hi, inequalities=prob.inequalities, n_ineq=prob.n_ineq,
            xtol_rel=task.solver.xtol_rel, ftol_rel=task.solver.ftol_rel, max_evals=task.solver.max_evals_stiffness,
            initial_step=0.2 * (hi - lo), progress=progress, stall=STIFFNESS_STALL,
        )
        total += res.evaluations
        if best is None or (res.max_violation, res.cost) < (best.max_violation, best.cost):
            best = res
        if res.max_violation <= FEASIBLE_TOL or res.max_violation > hopeless:
            break
    return StiffnessResult(prob.K_a(best.x), best, best.max_violation, total)
