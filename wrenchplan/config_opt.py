"""Nominal configuration optimisation (thesis 3.33) with COBYLA on the equality manifold.

The equality constraints of (3.33) (tool pose, contact point on ``X_c``, flexible rows of
(E)) are not handed to COBYLA, which crawls on equalities (measured on bilateral_I: no
progress beyond the start). COBYLA instead moves in the coordinates of a chart of the
manifold (:mod:`wrenchplan.config_chart`): every point it proposes is a point on the
equalities, where cost and inequalities (torque limits, ``f_c in W_c``, surface bounds,
clearance) are evaluated; a chart point whose Newton solve does not converge counts as a
violated constraint. The start and the result are polished by minimum-norm Gauss-Newton
steps (:func:`polish_equalities`).

Before the chart (issue 11), every full-space trial point was projected with at most 8
chord steps: 90-100 % of the trial points ended above the 1e-6 residual that marks a
point infeasible, so COBYLA mostly saw violated constraints; with the chart none does.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable, Optional, Sequence

import numpy as np

from .cobyla import CobylaResult, Stall, minimize_cobyla
from .clearance import collision_model
from .config_chart import Chart
from .config_problem import ConfigProblem, initial_contact_force
from .config_terms import CapacityPenalty
from .model import RobotModel
from .task_spec import TaskSpec

#: early stop of (3.33): the best cost improved by < 1 % over the last 100 evaluations
#: and, with a capacity penalty, every vertex fits at its gain at the best point; else over
#: the last 600
CONFIG_STALL = Stall(window=100, rtol=1e-2, window_unready=600)
#: COBYLA's box on the chart coordinates (in initial steps; the bound row keeps z in bounds)
CHART_BOX = 1e3


@dataclass(frozen=True)
class ConfigResult:
    """A nominal state from (3.33).

    Attributes:
        q, f_c, tau_a: the nominal configuration and wrenches.
        cobyla: the COBYLA run (its ``x`` in the coordinates of the chart, :mod:`.config_chart`).
        equality_residual: max |equality| after the polish (pose [mm], surface [mm], (E) [N m]).
        inequality_violation: max inequality value after the polish (<= 0 when feasible).
        cost: final cost.
    """

    q: np.ndarray
    f_c: np.ndarray
    tau_a: np.ndarray
    cobyla: CobylaResult
    equality_residual: float
    inequality_violation: float
    cost: float

    @property
    def success(self) -> bool:
        return self.equality_residual < 1e-3 and self.inequality_violation <= 1e-6


def polish_equalities(problem: ConfigProblem, z: np.ndarray, tol: float = 1e-7, max_iter: int = 30) -> np.ndarray:
    """Minimum-norm Gauss-Newton projection of ``z`` onto ``equalities(z) = 0``, in bounds.

    Chord variant: the Jacobian is reused while the residual at least halves per step and
    recomputed otherwise (the Jacobian of the flexible rows needs ``K_geo``, the costly part).
    """
    lo, hi = problem.bounds()
    e = problem.equalities(z)
    J, fresh = None, False
    for _ in range(max_iter):
        err = np.abs(e).max()
        if err < tol:
            break
        if J is None:
            J, fresh = problem.equality_jacobian(z), True
            pinv = _min_norm_inverse(J)
        z_new = np.clip(z - pinv @ e, lo, hi)
        e_new = problem.equalities(z_new)
        if np.abs(e_new).max() > 0.5 * err and not fresh:
            J = None  # stale Jacobian: recompute it here and retry the step
            continue
        z, e, fresh = z_new, e_new, False
    return z


def _min_norm_inverse(J: np.ndarray) -> np.ndarray:
    """``J^T (J J^T)^-1`` for a wide full-rank ``J``; the pseudo-inverse otherwise."""
    try:
        return J.T @ np.linalg.inv(J @ J.T)
    except np.linalg.LinAlgError:
        return np.linalg.pinv(J)


def _penalty_free(problem: ConfigProblem, chart: Chart):
    """``y -> True`` when every vertex fits at the capacity penalties' gains at ``z(y)``
    (:class:`~wrenchplan.config_terms.CapacityPenalty` slacks >= 0, their buffer not
    required); remembered per ``z`` (the best point changes rarely)."""
    capacity = [t for t in problem.terms if isinstance(t, CapacityPenalty)]
    seen = {}

    def ready(y: np.ndarray) -> bool:
        key = np.asarray(y, dtype=float).tobytes()
        if key not in seen:
            ev = problem.evaluate(chart(y)[0])
            seen[key] = all(t.fits(problem, ev) for t in capacity)
        return seen[key]

    return ready


def solve_configuration(
    model: RobotModel,
    task: TaskSpec,
    q0: np.ndarray,
    terms: Sequence = (),
    progress: Optional[Callable[[int, float, float], None]] = None,
    f_c0: Optional[np.ndarray] = None,
    stall: Optional[Stall] = CONFIG_STALL,
) -> ConfigResult:
    """Solve (3.33) from the configuration ``q0`` (and ``f_c0``, default: the least-squares
    balance of the flexible rows of (E) with the contact's preload).

    ``terms`` are extra cost terms (:mod:`wrenchplan.config_terms`); ``stall`` ends COBYLA
    early once the best cost stalls (``None``: run to ``xtol_rel`` or the budget). COBYLA
    works in the coordinates of a :class:`~wrenchplan.config_chart.Chart` of the equality
    manifold at the polished start, with initial steps of 0.5 rad per joint and 0.3 per
    scaled ``f_c`` component.
    """
    problem = ConfigProblem(model, task, terms, collision_model(model, task))
    z0 = problem.pack(q0, initial_contact_force(problem, q0) if f_c0 is None else f_c0)
    z0 = polish_equalities(problem, z0)
    lo, hi = problem.bounds()
    step = np.concatenate([np.full(model.nv, 0.5), np.full(problem.n_c, 0.3)])
    chart = Chart(problem, z0, step)
    if stall is not None:
        stall = replace(stall, ready=_penalty_free(problem, chart))
    box = np.full(chart.dim, CHART_BOX)
    res = minimize_cobyla(
        chart.cost, np.zeros(chart.dim), -box, box, inequalities=chart.inequalities, n_ineq=chart.n_ineq,
        ineq_tol=1e-9, xtol_rel=task.solver.xtol_rel, ftol_rel=task.solver.ftol_rel,
        max_evals=task.solver.max_evals_config, initial_step=np.ones(chart.dim), progress=progress, stall=stall,
    )
    z = polish_equalities(problem, np.clip(chart(res.x)[0], lo, hi))
    ev = problem.evaluate(z)
    eq = float(np.abs(problem.equalities(z)).max())
    ineq = float(np.max(problem.inequalities(z), initial=-np.inf))
    return ConfigResult(ev.q, ev.f_c, ev.tau_a, res, eq, ineq, problem.cost(z))
