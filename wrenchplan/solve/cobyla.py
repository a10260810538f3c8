"""NLopt COBYLA behind one small function: the only module that imports nlopt.

nlopt's exceptions are re-raised as :class:`~wrenchplan.errors.SolverError`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

import nlopt
import numpy as np

from ..errors import SolverError

STATUS = {
    nlopt.SUCCESS: "success", nlopt.STOPVAL_REACHED: "stopval reached",
    nlopt.FTOL_REACHED: "ftol reached", nlopt.XTOL_REACHED: "xtol reached",
    nlopt.MAXEVAL_REACHED: "evaluation budget reached", nlopt.MAXTIME_REACHED: "time budget reached",
    nlopt.ROUNDOFF_LIMITED: "roundoff limited", nlopt.FORCED_STOP: "forced stop",
}


@dataclass(frozen=True)
class CobylaResult:
    """Outcome of a COBYLA run.

    Attributes:
        x: best point found.
        cost: cost at ``x``.
        max_violation: largest constraint violation at ``x`` (0 when feasible).
        evaluations: cost evaluations used.
        status: nlopt's stopping reason, in words.
    """

    x: np.ndarray
    cost: float
    max_violation: float
    evaluations: int
    status: str


def minimize_cobyla(
    cost: Callable[[np.ndarray], float],
    x0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    inequalities: Optional[Callable[[np.ndarray], np.ndarray]] = None,
    equalities: Optional[Callable[[np.ndarray], np.ndarray]] = None,
    n_ineq: int = 0,
    n_eq: int = 0,
    ineq_tol: float = 1e-8,
    eq_tol: float = 1e-6,
    xtol_rel: float = 1e-6,
    ftol_rel: float = 0.0,
    max_evals: int = 1000,
    initial_step: Optional[np.ndarray] = None,
    progress: Optional[Callable[[int, float, float], None]] = None,
    stall: Optional["Stall"] = None,
) -> CobylaResult:
    """Minimise ``cost(x)`` s.t. ``inequalities(x) <= 0``, ``equalities(x) = 0``, bounds.

    Constraint functions return vectors (``n_ineq``/``n_eq`` long); scale them so that a
    unit violation means the same everywhere. The returned point is the best one evaluated
    (feasible within the tolerances first, then lowest cost), not nlopt's last iterate.
    ``stall`` (a :class:`Stall`) ends the run early, with status ``"stalled"``, once the
    best point has stopped improving.
    """
    n = len(x0)
    if inequalities is not None:
        inequalities = _last_value_cache(inequalities)
    try:
        return _run(cost, x0, lower, upper, inequalities, equalities, n_ineq, n_eq, ineq_tol, eq_tol,
                    xtol_rel, ftol_rel, max_evals, initial_step, progress, n, stall)
    except (nlopt.ForcedStop, KeyboardInterrupt):
        raise
    except (nlopt.exception, ValueError, RuntimeError) as exc:  # bad arguments or an nlopt failure
        raise SolverError(f"COBYLA failed: {exc}") from None


def _run(cost, x0, lower, upper, inequalities, equalities, n_ineq, n_eq, ineq_tol, eq_tol,
         xtol_rel, ftol_rel, max_evals, initial_step, progress, n, stall=None) -> CobylaResult:
    if np.any(np.asarray(lower, dtype=float) > np.asarray(upper, dtype=float)):
        raise ValueError("lower bound above upper bound")
    if initial_step is not None and np.any(np.asarray(initial_step, dtype=float) <= 0):
        raise ValueError("initial step must be > 0 in every coordinate")
    opt = nlopt.opt(nlopt.LN_COBYLA, n)
    opt.set_lower_bounds(np.asarray(lower, dtype=float))
    opt.set_upper_bounds(np.asarray(upper, dtype=float))
    evals = [0]
    best = {"x": np.array(x0, dtype=float), "cost": np.inf, "viol": np.inf}
    history = []  # best (feasible?, cost or violation) after each evaluation
    stalled = [False]

    def violation(x):
        """Largest violation; a NaN constraint value counts as infinitely violated."""
        v = 0.0
        if inequalities is not None and n_ineq:
            g = inequalities(x)
            v = np.inf if np.isnan(g).any() else max(v, float(np.max(g, initial=0.0)))
        if equalities is not None and n_eq:
            h = np.asarray(equalities(x), dtype=float)
            v = np.inf if np.isnan(h).any() else max(v, float(np.max(np.abs(h) - eq_tol, initial=0.0)))
        return v

    def track(x, c):
        """Keep the best point seen: feasible first, then lowest cost."""
        viol = violation(x)
        if (viol > ineq_tol, c if viol <= ineq_tol else viol) < (best["viol"] > ineq_tol, best["cost"] if best["viol"] <= ineq_tol else best["viol"]):
            best.update(x=np.array(x), cost=c, viol=viol)

    def f(x, grad):
        evals[0] += 1
        c = float(cost(x))
        c = c if np.isfinite(c) else 1e30
        track(x, c)
        if progress is not None and evals[0] % 200 == 0:
            progress(evals[0], best["cost"], best["viol"])
        if stall is not None:
            feasible = best["viol"] <= ineq_tol
            history.append((feasible, best["cost"] if feasible else best["viol"]))
            if stall.reached(history, best["x"]):
                stalled[0] = True
                opt.force_stop()
        return c

    if inequalities is not None and n_ineq:
        def g(result, x, grad):
            result[:] = inequalities(x)
        opt.add_inequality_mconstraint(g, np.full(n_ineq, ineq_tol))
    if equalities is not None and n_eq:
        def h(result, x, grad):
            result[:] = equalities(x)
        opt.add_equality_mconstraint(h, np.full(n_eq, eq_tol))
    opt.set_min_objective(f)
    opt.set_xtol_rel(xtol_rel)
    if ftol_rel > 0:
        opt.set_ftol_rel(ftol_rel)
    opt.set_maxeval(int(max_evals))
    if initial_step is not None:
        opt.set_initial_step(np.asarray(initial_step, dtype=float))
    x_start = np.clip(np.asarray(x0, dtype=float), lower, upper)
    try:
        opt.optimize(x_start)
        status = STATUS.get(opt.last_optimize_result(), str(opt.last_optimize_result()))
    except nlopt.RoundoffLimited:
        status = "roundoff limited"
    except nlopt.ForcedStop:
        if not stalled[0]:
            raise
        status = "stalled"
    if stalled[0]:
        status = "stalled"
    if evals[0] == 0:
        track(x_start, float(cost(x_start)))
    return CobylaResult(best["x"], best["cost"], best["viol"], evals[0], status)


@dataclass(frozen=True)
class Stall:
    """Early stop of a COBYLA run (not in the thesis): after ``window`` evaluations in
    which the best feasible cost improved by at most ``rtol * |best| + atol``, once
    ``ready(best_x)`` holds (default: always; e.g. "every vertex fits there"); with
    ``window_infeasible > 0`` also after that many evaluations in which the least
    violation, no feasible point known, shrank by at most ``rtol`` of itself; with
    ``window_unready > 0`` also when not ``ready`` after that many evaluations of stalled cost.
    Only the stopping time changes: the evaluated points are those of the run without the
    rule, so a stalled run is a prefix of the full one."""

    window: int = 200
    rtol: float = 1e-3
    atol: float = 0.0
    ready: Optional[Callable[[np.ndarray], bool]] = None
    window_infeasible: int = 0
    window_unready: int = 0

    def reached(self, history, best_x: np.ndarray) -> bool:
        """``history``: the best ``(feasible, cost or violation)`` after each evaluation."""
        k = len(history)
        f_now, v_now = history[-1]
        if not f_now:
            w = self.window_infeasible
            if w <= 0 or k <= w:
                return False
            f_then, v_then = history[k - 1 - w]
            return not f_then and np.isfinite(v_then) and v_then - v_now <= self.rtol * abs(v_now)
        if k <= self.window:
            return False
        f_then, v_then = history[k - 1 - self.window]
        if not f_then or not np.isfinite(v_then):
            return False
        if v_then - v_now > self.rtol * abs(v_now) + self.atol:
            return False
        if self.ready is None or bool(self.ready(best_x)):
            return True
        w = self.window_unready
        if w <= 0 or k <= w:
            return False
        f_then, v_then = history[k - 1 - w]
        return bool(f_then) and v_then - v_now <= self.rtol * abs(v_now) + self.atol


def _last_value_cache(fun: Callable[[np.ndarray], np.ndarray]) -> Callable[[np.ndarray], np.ndarray]:
    """``fun`` remembering its last argument: COBYLA asks for the constraints at the point
    whose cost it just evaluated, and the best-point tracking needs them too."""
    last = {"key": None, "value": None}

    def cached(x: np.ndarray) -> np.ndarray:
        key = np.asarray(x, dtype=float).tobytes()
        if key != last["key"]:
            last["value"] = np.asarray(fun(x), dtype=float)
            last["key"] = key
        return last["value"]

    return cached
