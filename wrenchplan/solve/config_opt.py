"""Nominal configuration optimisation (thesis 3.33) with COBYLA on the equality manifold.

The equality constraints of (3.33) (tool pose, contact point on ``X_c``, flexible rows of
(E)) are not handed to COBYLA, which crawls on equalities (measured on bilateral_I: no
progress beyond the start). ``solver.coordinates`` says how COBYLA meets them instead:

* ``chart`` (default): COBYLA moves in the ``n - m`` coordinates of a chart of the manifold
  (:mod:`wrenchplan.solve.config_chart`), so every point it evaluates meets the equalities. About
  3.6x fewer (3.33) evaluations than the projection and one restoration round on every
  reference task. Alone, its lower-cost configurations (closer to the clearance limit, more
  load on the support wrist) failed ``verify --simulate`` on 3 of the 8 shipped reference
  tasks; with the restoration's posture term (``solver.weights.posture``) all 8 pass.
* ``projection`` (before issue 11): COBYLA moves in the full ``z = [q; f_c/s]`` and every
  point it proposes is projected onto the equalities by at most 8 minimum-norm Gauss-Newton
  chord steps; cost and inequalities are evaluated at the projection, and a projection left
  above a 1e-6 residual counts as a violated constraint. Measured (issue 11): 90-100 % of
  COBYLA's points end above that residual, so COBYLA mostly compares violations (and its
  plans stay near the IK start by accident).

The start and the result are polished by minimum-norm Gauss-Newton steps (:func:`polish_equalities`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable, Optional, Sequence, Union

import numpy as np

from .cobyla import CobylaResult, Stall, minimize_cobyla
from ..collision.clearance import collision_model
from .config_chart import RESIDUAL_LIMIT, Chart
from .config_problem import ConfigProblem, initial_contact_force
from .config_terms import fit_tests
from ..model import RobotModel
from ..spec.task_spec import TaskSpec

#: early stop of (3.33): the best cost improved by < 0.1 % over the last 100 evaluations
#: and, with a capacity penalty, every vertex fits at its gain at the best point; else over
#: the last 600. No early stop while no point is feasible: with the projection that is often
#: all of them (friction_I: 2470 evaluations, none feasible, the best found by evaluation
#: 278), but stopping such runs after 200 stalled evaluations turned friction_I moved 1 mm
#: along z infeasible (issue 11)
CONFIG_STALL = Stall(window=100, rtol=1e-3, window_unready=600)
#: with the chart, whose cost COBYLA sees without residual noise: 2 % over 100 evaluations
#: (1 % let friction_II creep from 2.34 to 2.23 over evaluations 200-614, its min slack
#: unchanged at 1.4-1.6 N), and also after 200 evaluations of stalled violation while no
#: point is feasible
CHART_STALL = Stall(window=100, rtol=2e-2, window_unready=600, window_infeasible=200)
#: ``solve_configuration``'s default ``stall``: the formulation's own (:data:`CHART_STALL` or :data:`CONFIG_STALL`)
FORMULATION_STALL = "formulation"
#: COBYLA's box on the chart coordinates (in initial steps; the bound row keeps z in bounds)
CHART_BOX = 1e3
#: the initial steps of (3.33) from a map point's warm start (its neighbour's plan) relative to
#: a cold start's, as the start is near the point's own optimum (not in the thesis). Chosen on
#: the 40-point grid of ``bench/bench_map.py`` solved one after the other with every start
#: scaled (issue 9): summed solve time warm / cold 1.15 with the cold steps, 0.95 at 0.5, 0.89
#: at 0.25, every verdict equal to the cold solve's; as built (round 0 of a warm start only),
#: interleaved with the cold solves: 0.95 of the time, 0.82 of the (3.33) evaluations
WARM_STEP_SCALE = 0.25


@dataclass(frozen=True)
class ConfigResult:
    """A nominal state from (3.33).

    Attributes:
        q, f_c, tau_a: the nominal configuration and wrenches.
        cobyla: the COBYLA run (with ``solver.coordinates: chart`` its ``x`` is in chart coordinates).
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


class _Projection:
    """``z -> (P(z), residual)``, cached for the last ``z``; cost and inequalities at ``P(z)``."""

    def __init__(self, problem: ConfigProblem, tol: float = 1e-8, max_iter: int = 8) -> None:
        self.problem, self.tol, self.max_iter = problem, tol, max_iter
        self._key = None

    def __call__(self, z: np.ndarray):
        key = z.tobytes()
        if key != self._key:
            zp = polish_equalities(self.problem, np.array(z), self.tol, self.max_iter)
            self._value = (zp, float(np.abs(self.problem.equalities(zp)).max()))
            self._key = key
        return self._value

    def cost(self, z: np.ndarray) -> float:
        return self.problem.cost(self(z)[0])

    def inequalities(self, z: np.ndarray) -> np.ndarray:
        zp, residual = self(z)
        return np.concatenate([self.problem.inequalities(zp), [residual - RESIDUAL_LIMIT]])


def _penalty_free(problem: ConfigProblem, chart):
    """``x -> True`` when the fit test of every term that has one holds at the state
    ``chart(x)[0]`` of COBYLA's point ``x`` (a :class:`_Projection` or a :class:`Chart`)
    (:func:`~wrenchplan.solve.config_terms.fit_tests`; a capacity penalty: every vertex fits
    at its gain, slacks >= 0, its buffer not required); remembered per ``z`` (the best point
    changes rarely)."""
    capacity = fit_tests(problem.terms)
    seen = {}

    def ready(x: np.ndarray) -> bool:
        key = np.asarray(x, dtype=float).tobytes()
        if key not in seen:
            ev = problem.evaluate(chart(x)[0])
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
    stall: Union[Stall, None, str] = FORMULATION_STALL,
    step_scale: float = 1.0,
) -> ConfigResult:
    """Solve (3.33) from the configuration ``q0`` (and ``f_c0``, default: the least-squares
    balance of the flexible rows of (E) with the contact's preload).

    ``terms`` are extra cost terms (:mod:`wrenchplan.solve.config_terms`); ``stall`` ends COBYLA
    early once the best cost stalls (``None``: run to ``xtol_rel`` or the budget; the default
    :data:`FORMULATION_STALL`: :data:`CHART_STALL` with ``solver.coordinates: chart``, else
    :data:`CONFIG_STALL`). Initial steps: 0.5 rad per
    joint and 0.3 per scaled ``f_c`` component (the chart's variable scales), times
    ``step_scale`` (:data:`WARM_STEP_SCALE` from a warm start).
    """
    problem = ConfigProblem(model, task, terms, collision_model(model, task))
    z0 = problem.pack(q0, initial_contact_force(problem, q0) if f_c0 is None else f_c0)
    z0 = polish_equalities(problem, z0)
    lo, hi = problem.bounds()
    step = step_scale * np.concatenate([np.full(model.nv, 0.5), np.full(problem.n_c, 0.3)])
    common = dict(ineq_tol=1e-9, xtol_rel=task.solver.xtol_rel, ftol_rel=task.solver.ftol_rel,
                  max_evals=task.solver.max_evals_config, progress=progress)
    on_chart = task.solver.coordinates == "chart"
    space = Chart(problem, z0, step) if on_chart else _Projection(problem)
    if stall == FORMULATION_STALL:
        stall = CHART_STALL if on_chart else CONFIG_STALL
    stall = None if stall is None else replace(stall, ready=_penalty_free(problem, space))
    if on_chart:
        box = np.full(space.dim, CHART_BOX)
        res = minimize_cobyla(space.cost, np.zeros(space.dim), -box, box, inequalities=space.inequalities,
                              n_ineq=space.n_ineq, initial_step=np.ones(space.dim), stall=stall, **common)
        z = polish_equalities(problem, np.clip(space(res.x)[0], lo, hi))
    else:
        res = minimize_cobyla(space.cost, z0, lo, hi, inequalities=space.inequalities, n_ineq=problem.n_ineq + 1,
                              initial_step=step, stall=stall, **common)
        z = polish_equalities(problem, space(res.x)[0])
    ev = problem.evaluate(z)
    eq = float(np.abs(problem.equalities(z)).max())
    ineq = float(np.max(problem.inequalities(z), initial=-np.inf))
    return ConfigResult(ev.q, ev.f_c, ev.tau_a, res, eq, ineq, problem.cost(z))
