"""NLopt COBYLA wrapper (wrenchplan/solve/cobyla.py): known optima of small constrained problems
(hand-computed KKT points, an independent SLSQP solve), infeasible problems reported by
their violation, the evaluation budget, the best-point bookkeeping, nlopt errors re-raised
as SolverError, and determinism."""

from __future__ import annotations

import nlopt
import numpy as np
import pytest
from scipy.optimize import minimize

from wrenchplan.solve.cobyla import CobylaResult, minimize_cobyla
from wrenchplan.errors import SolverError, WrenchplanError


def _quad(c):
    """``||x - c||^2`` and its gradient ``2 (x - c)``."""
    c = np.asarray(c, dtype=float)
    return (lambda x: float((x - c) @ (x - c))), (lambda x: 2.0 * (x - c))


def _linear(A, b):
    """``A x - b <= 0`` as a vector function."""
    A, b = np.atleast_2d(np.asarray(A, float)), np.asarray(b, float)
    return lambda x: A @ x - b


def _multipliers(grad_f, A_active):
    """Least-squares KKT multipliers: ``grad f + A_active^T lam = 0``; returns (lam, residual)."""
    lam, *_ = np.linalg.lstsq(A_active.T, -grad_f, rcond=None)
    return lam, float(np.linalg.norm(grad_f + A_active.T @ lam))


def test_quadratic_under_one_linear_inequality_hits_the_kkt_point():
    # min (x-2)^2 + (y-1)^2  s.t.  x + y <= 2: projection of (2, 1) on the line, x* = (1.5, 0.5),
    # grad f(x*) = (-1, -1) = -lam (1, 1) with lam = 1 > 0, f* = 0.5.
    f, grad = _quad([2.0, 1.0])
    A, b = np.array([[1.0, 1.0]]), np.array([2.0])
    r = minimize_cobyla(f, np.zeros(2), -10 * np.ones(2), 10 * np.ones(2), _linear(A, b), n_ineq=1,
                        xtol_rel=1e-10, max_evals=2000)
    assert isinstance(r, CobylaResult)
    np.testing.assert_allclose(r.x, [1.5, 0.5], atol=1e-6)
    assert r.cost == pytest.approx(0.5, abs=1e-6)
    assert r.cost == pytest.approx(f(r.x), rel=0, abs=0)  # the cost of the returned point
    assert 0.0 <= r.max_violation <= 1e-8
    lam, res = _multipliers(grad(r.x), A)
    assert lam[0] == pytest.approx(1.0, abs=1e-4) and res < 1e-4
    assert r.status in ("xtol reached", "ftol reached", "success")


def test_two_active_inequalities_in_3d_match_hand_kkt():
    # min ||x - (1,2,3)||^2 s.t. x1+x2+x3 <= 3, x3 - x1 <= 1. With only the first active the
    # point (0,1,2) violates the second; both active: x = c - a(1,1,1) - beta(-1,0,1) with
    # 6 - 3a = 3, 2 - 2 beta = 1 -> a = 1, beta = 1/2, x* = (0.5, 1, 1.5), lam = (2a, 2beta) = (2, 1).
    f, grad = _quad([1.0, 2.0, 3.0])
    A, b = np.array([[1.0, 1.0, 1.0], [-1.0, 0.0, 1.0]]), np.array([3.0, 1.0])
    r = minimize_cobyla(f, np.zeros(3), -5 * np.ones(3), 5 * np.ones(3), _linear(A, b), n_ineq=2,
                        xtol_rel=1e-10, max_evals=3000)
    np.testing.assert_allclose(r.x, [0.5, 1.0, 1.5], atol=1e-5)
    assert r.cost == pytest.approx(3.5, abs=1e-5)
    assert r.max_violation <= 1e-8
    lam, res = _multipliers(grad(r.x), A)
    np.testing.assert_allclose(lam, [2.0, 1.0], atol=1e-3)
    assert res < 1e-3


def test_optimum_on_the_bounds():
    # min (x+5)^2 + (y-5)^2 on [-1, 1]^2: the corner (-1, 1), f* = 32.
    f, _ = _quad([-5.0, 5.0])
    r = minimize_cobyla(f, np.zeros(2), -np.ones(2), np.ones(2), xtol_rel=1e-10)
    np.testing.assert_allclose(r.x, [-1.0, 1.0], atol=1e-8)
    assert r.cost == pytest.approx(32.0, abs=1e-6)
    assert r.max_violation == 0.0


def test_nonlinear_inequality_disc():
    # min -x - y s.t. x^2 + y^2 <= 1: x* = (1, 1)/sqrt(2), f* = -sqrt(2).
    r = minimize_cobyla(lambda x: -x[0] - x[1], np.zeros(2), -2 * np.ones(2), 2 * np.ones(2),
                        lambda x: np.array([x @ x - 1.0]), n_ineq=1, xtol_rel=1e-10, max_evals=2000)
    np.testing.assert_allclose(r.x, np.ones(2) / np.sqrt(2), atol=1e-5)
    assert r.cost == pytest.approx(-np.sqrt(2), abs=1e-6)
    assert r.max_violation <= 1e-8


def test_equality_constraint_within_its_tolerance():
    # min x^2 + y^2 s.t. x + y = 1: x* = (0.5, 0.5), f* = 0.5.
    eq_tol = 1e-6
    h = lambda x: np.array([x[0] + x[1] - 1.0])
    r = minimize_cobyla(lambda x: float(x @ x), np.array([0.9, 0.0]), -3 * np.ones(2), 3 * np.ones(2),
                        equalities=h, n_eq=1, eq_tol=eq_tol, xtol_rel=1e-10, max_evals=2000)
    np.testing.assert_allclose(r.x, [0.5, 0.5], atol=1e-5)
    assert abs(h(r.x)[0]) <= eq_tol * (1 + 1e-9)
    assert r.cost == pytest.approx(0.5, abs=1e-5)
    assert r.max_violation == 0.0  # |h| - eq_tol clipped at 0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_convex_qp_agrees_with_an_independent_slsqp_solve(seed):
    rng = np.random.default_rng(seed)
    n, m = 3, 4
    L = rng.normal(size=(n, n))
    H = L @ L.T + n * np.eye(n)
    g = rng.normal(size=n) * 3
    A = rng.normal(size=(m, n))
    b = rng.uniform(0.1, 1.0, m)  # x = 0 strictly feasible
    f = lambda x: float(0.5 * x @ H @ x + g @ x)
    lo, hi = -4 * np.ones(n), 4 * np.ones(n)
    r = minimize_cobyla(f, np.zeros(n), lo, hi, _linear(A, b), n_ineq=m, xtol_rel=1e-12, max_evals=5000)
    ref = minimize(f, np.zeros(n), jac=lambda x: H @ x + g, method="SLSQP", bounds=list(zip(lo, hi)),
                   constraints=[{"type": "ineq", "fun": lambda x: b - A @ x, "jac": lambda x: -A}],
                   options={"ftol": 1e-14, "maxiter": 500})
    assert ref.success
    # strictly convex: the minimiser is unique, so both solvers must find the same point
    np.testing.assert_allclose(r.x, ref.x, atol=1e-5)
    assert r.cost == pytest.approx(ref.fun, abs=1e-7 * max(1.0, abs(ref.fun)))
    assert r.max_violation <= 1e-8


def test_contradictory_inequalities_are_reported_infeasible():
    # x <= -1 and x >= 1: every x violates by max(x + 1, 1 - x) = 1 + |x| >= 1.
    g = lambda x: np.array([x[0] + 1.0, 1.0 - x[0]])
    r = minimize_cobyla(lambda x: x[0] ** 2, np.array([0.3]), [-10.0], [10.0], g, n_ineq=2)
    assert r.max_violation >= 1.0 - 1e-12
    assert r.max_violation == pytest.approx(float(np.max(g(r.x))), abs=0)
    # the least-violating point evaluated is returned
    assert r.max_violation <= 1.01 and abs(r.x[0]) <= 0.01


def test_constraint_incompatible_with_bounds_is_reported_infeasible():
    # x >= 5 on [-1, 1]: the best attainable violation is 5 - 1 = 4, at the bound.
    g = lambda x: np.array([5.0 - x[0]])
    r = minimize_cobyla(lambda x: x[0] ** 2, np.array([0.0]), [-1.0], [1.0], g, n_ineq=1)
    assert r.max_violation > 1e-8
    assert r.max_violation == pytest.approx(4.0, abs=1e-6)
    assert r.x[0] == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("budget", [1, 2, 5, 17])
def test_evaluation_budget_is_respected_and_counted(budget):
    calls = []
    f0, _ = _quad([0.7, -0.2, 0.4])

    def f(x):
        calls.append(np.array(x))
        return f0(x)

    r = minimize_cobyla(f, np.zeros(3), -np.ones(3), np.ones(3), max_evals=budget, xtol_rel=1e-14)
    assert r.evaluations == len(calls) <= budget
    assert r.status == "evaluation budget reached"
    # the returned point is the best of the evaluated ones
    costs = [f0(x) for x in calls]
    assert r.cost == min(costs)
    np.testing.assert_array_equal(r.x, calls[int(np.argmin(costs))])


def test_returned_point_is_the_best_feasible_evaluated_not_the_last_iterate():
    log = []
    A, b = np.array([[1.0, 2.0], [-1.0, 0.5]]), np.array([1.0, 0.5])
    f0, _ = _quad([2.0, 2.0])

    def f(x):
        log.append(np.array(x))
        return f0(x)

    g = _linear(A, b)
    tol = 1e-8
    r = minimize_cobyla(f, np.array([-0.5, -0.5]), -3 * np.ones(2), 3 * np.ones(2), g, n_ineq=2,
                        ineq_tol=tol, max_evals=60)
    feasible = [x for x in log if np.max(g(x)) <= tol]
    assert feasible
    best = min(feasible, key=f0)
    np.testing.assert_array_equal(r.x, best)
    assert r.cost == f0(best)
    assert r.max_violation == pytest.approx(max(0.0, float(np.max(g(best)))), abs=0)


def test_inequalities_are_evaluated_once_per_point():
    calls = [0]

    def g(x):
        calls[0] += 1
        return np.array([x @ x - 1.0, x[0] - x[1]])

    r = minimize_cobyla(lambda x: -float(np.sum(x)), np.zeros(3), -2 * np.ones(3), 2 * np.ones(3), g, n_ineq=2,
                        max_evals=300)
    assert calls[0] == r.evaluations  # nlopt's constraint call and the best-point tracking share one value


def test_start_outside_the_bounds_is_clipped_and_result_within_bounds():
    seen = []
    f0, _ = _quad([2.0, 2.0])

    def f(x):
        seen.append(np.array(x))
        return f0(x)

    r = minimize_cobyla(f, np.array([5.0, -7.0]), -np.ones(2), np.ones(2))
    np.testing.assert_array_equal(seen[0], [1.0, -1.0])  # nlopt starts at the clipped x0
    assert all(np.all(np.abs(x) <= 1.0) for x in seen)
    np.testing.assert_allclose(r.x, [1.0, 1.0], atol=1e-8)


def test_non_finite_cost_is_treated_as_very_large():
    # NaN for x < 0 (as a failed model evaluation would give): the optimum x = 0.5 is found from x0 < 0.
    r = minimize_cobyla(lambda x: np.nan if x[0] < 0 else (x[0] - 0.5) ** 2, np.array([-0.5]), [-1.0], [1.0],
                        xtol_rel=1e-10)
    assert r.x[0] == pytest.approx(0.5, abs=1e-6)
    assert np.isfinite(r.cost) and r.cost < 1e-10


def test_progress_reports_every_200_evaluations_with_the_best_so_far():
    reports = []
    rosen = lambda x: float(np.sum(100.0 * (x[1:] - x[:-1] ** 2) ** 2 + (1 - x[:-1]) ** 2))
    r = minimize_cobyla(rosen, np.zeros(4), -2 * np.ones(4), 2 * np.ones(4), xtol_rel=1e-14, max_evals=650,
                        progress=lambda k, c, v: reports.append((k, c, v)))
    assert r.evaluations == 650
    assert [k for k, _, _ in reports] == [200, 400, 600]
    costs = [c for _, c, _ in reports]
    assert all(a >= b for a, b in zip(costs, costs[1:]))  # the best cost never increases
    assert costs[-1] >= r.cost
    assert all(v == 0.0 for _, _, v in reports)


def test_same_input_same_result():
    f0, _ = _quad([0.3, -1.2, 2.0])
    g = lambda x: np.array([x @ x - 2.0, x[0] - x[2]])
    runs = [minimize_cobyla(f0, np.array([0.1, 0.2, 0.3]), -3 * np.ones(3), 3 * np.ones(3), g, n_ineq=2,
                            max_evals=300) for _ in range(2)]
    np.testing.assert_array_equal(runs[0].x, runs[1].x)
    assert runs[0].cost == runs[1].cost and runs[0].evaluations == runs[1].evaluations
    assert runs[0].status == runs[1].status and runs[0].max_violation == runs[1].max_violation


def test_exception_in_the_cost_is_reraised_as_solver_error():
    def boom(x):
        raise RuntimeError("model evaluation exploded")

    with pytest.raises(SolverError, match="COBYLA failed: model evaluation exploded") as info:
        minimize_cobyla(boom, np.zeros(2), -np.ones(2), np.ones(2))
    assert isinstance(info.value, WrenchplanError)


def test_interrupts_are_not_swallowed():
    def interrupt(x):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        minimize_cobyla(interrupt, np.zeros(2), -np.ones(2), np.ones(2))

    def stop(x):
        raise nlopt.ForcedStop

    with pytest.raises(nlopt.ForcedStop):
        minimize_cobyla(stop, np.zeros(2), -np.ones(2), np.ones(2))


# nlopt 2.11 raises nlopt.invalid_argument (a subclass of nlopt.exception, not of ValueError), partly
# from set_lower_bounds/set_initial_step: these escaped as raw nlopt exceptions before the fix
@pytest.mark.parametrize("case", ["lower_above_upper", "zero_initial_step", "bounds_wrong_length"])
def test_nlopt_invalid_arguments_are_reraised_as_solver_error(case):
    f, _ = _quad([0.2, 0.1])
    kw = dict(lower=-np.ones(2), upper=np.ones(2))
    if case == "lower_above_upper":
        kw = dict(lower=np.ones(2), upper=np.zeros(2))
    elif case == "zero_initial_step":
        kw["initial_step"] = np.zeros(2)
    else:
        kw = dict(lower=np.zeros(1), upper=np.ones(1))
    with pytest.raises(SolverError, match="COBYLA failed"):
        minimize_cobyla(f, np.zeros(2), **kw)


def test_nan_constraint_value_is_not_reported_feasible():
    # Python's max(0.0, nan) is 0.0: before the fix a NaN constraint counted as satisfied and hid
    # the real violation of the other one (x <= -2 is violated by >= 1 on [-1, 1])
    g = lambda x: np.array([np.nan, x[0] + 2.0])
    r = minimize_cobyla(lambda x: x[0], np.array([0.0]), [-1.0], [1.0], g, n_ineq=2)
    assert not r.max_violation <= 1e-8
    h = lambda x: np.array([np.nan])
    r = minimize_cobyla(lambda x: x[0], np.array([0.0]), [-1.0], [1.0], equalities=h, n_eq=1)
    assert not r.max_violation <= 1e-8
