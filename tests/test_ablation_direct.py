"""Correctness of the direct formulation of the stiffness optimisation (bench/ablation_direct.py).

The ablation compares wrenchplan's reduced formulation of (3.34) (only ``K_a`` varies) with
the direct one (per-vertex ``dq``, ``df_c``, ``tau'`` and KKT multipliers as variables,
the linear equations as equality constraints). For the comparison to mean anything, both
must be the same problem: on the equality manifold of the direct form, its cost and every
constraint must equal the reduced ones. These tests check that at small size (the tiny
robot), with no timing assertion.
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from wrenchplan.api import load_task as load_task_and_model
from wrenchplan.solve.algorithm import solve_task
from wrenchplan.solve.stiffness_opt import StiffnessProblem
from wrenchplan.contacts import BilateralContact, FrictionContact
from wrenchplan.spec.task_spec import Margins

from conftest import TINY_TASK

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
import ablation_direct as ad  # noqa: E402


@pytest.fixture(scope="module")
def tiny_setup():
    task, model = load_task_and_model(TINY_TASK)
    plan = solve_task(task, model)
    return task, model, (plan.config.q, plan.config.tau_a, plan.config.f_c)


def _random_x(prob, rng):
    lo, hi = prob.bounds()
    return np.exp(rng.uniform(np.log(lo), np.log(hi)))


def _variants(task):
    """The tiny task as shipped, with a wrench ball (unit-load blocks), and with a friction
    cone (exact cone slack, its gradient-norm ball term)."""
    ball = replace(task, margins=Margins(torque=0.5, contact=1.0, wrench_ball=1.0))
    cone = replace(ball, contact=FrictionContact(3, np.array([-1.0, 0.0, 0.0]), mu=0.5))
    return {"shipped": task, "ball": ball, "friction": cone}


@pytest.mark.parametrize("variant", ["shipped", "ball", "friction"])
def test_exact_kkt_blocks_equal_the_reduced_maps(tiny_setup, variant):
    task, model, st = tiny_setup
    task = _variants(task)[variant]
    prob = StiffnessProblem(model, task, *st)
    direct = ad.DirectProblem(prob, prob.default_x())
    assert direct.n_kkt == direct.n_vert_blocks + (3 if task.margins.wrench_ball > 0 else 0)
    rng = np.random.default_rng(7)
    for _ in range(4):
        x = _random_x(prob, rng)
        M = direct.kkt_matrix(direct.Kbar(x))
        assert np.linalg.cond(M) < 1e12  # the direct equalities fix the deviations uniquely
        err = ad.check_against_reduced_maps(prob, direct, x)
        for key in ("dq_rel_err", "tau_a_rel_err", "f_c_rel_err", "K_e_rel_err", "cost_rel_err"):
            assert err[key] < 1e-9, (key, err)
        assert err["slack_abs_err"] < 1e-9, err
        assert err["inequality_abs_err"] < 1e-10, err
        assert err["equality_residual"] < 1e-10, err


def test_direct_form_feasible_at_reduced_optimum_and_same_answer(tiny_setup):
    """At the reduced optimum the direct variables solved from the linear equations satisfy
    every equality (~0) and give the reduced inequalities and cost; started there, the
    direct COBYLA stays at the same K_a (joints the problem determines) and cost."""
    task, model, st = tiny_setup
    task = ad.subset_task(task, 1)  # one vertex: 74 direct variables, quick
    prob = StiffnessProblem(model, task, *st)
    red = ad.run_reduced(prob, prob.default_x(), task.solver, task.solver.max_evals_stiffness)
    assert red["max_violation"] <= 0.0
    x_star = red["x"]
    direct = ad.DirectProblem(prob, x_star)
    y = direct.x_start
    assert np.abs(direct.equalities(y)).max() < 1e-10
    np.testing.assert_allclose(direct.inequalities(y), prob.inequalities(x_star), atol=1e-10)
    assert direct.cost(y) == pytest.approx(prob.cost(x_star), rel=1e-9)
    assert np.max(direct.inequalities(y)) <= 0.0
    # the direct form's cost also rises off the optimum along the determined joints
    mask = ad.sensitive_joints(prob, x_star)
    assert mask.any()
    dire = ad.run_direct(direct, task.solver, max_evals=300, cap=None)
    assert dire["max_violation"] <= 1e-8
    cmp = ad.compare(red, dire, mask)
    assert cmp["K_a_rel_diff_max_determined_joints"] < 1e-2, cmp
    assert dire["cost"] <= red["cost"] * (1 + 1e-6) and dire["cost"] >= red["cost"] * (1 - 1e-2), (dire["cost"], red["cost"])


def test_direct_slacks_match_check_response_off_the_optimum(tiny_setup):
    """Away from any optimum (a random gain, a task whose vertices do not all fit), the
    per-vertex slacks of the direct form are the ones check_response reports."""
    task, model, st = tiny_setup
    big = replace(task, wrench_set=replace(task.wrench_set, vertices=task.wrench_set.nominal
                                           + 30.0 * (task.wrench_set.vertices - task.wrench_set.nominal)))
    big = replace(big, margins=Margins(torque=0.5, contact=1.0, wrench_ball=2.0))
    prob = StiffnessProblem(model, big, *st)
    direct = ad.DirectProblem(prob, prob.default_x())
    x = _random_x(prob, np.random.default_rng(3))
    U, _ = direct.exact_blocks(x)
    _, chk = prob.check(x)
    assert not chk.fits  # the scaled set does not fit: negative slacks are compared too
    np.testing.assert_allclose(direct.slacks(x, U), chk.slacks, atol=1e-9)


def test_kkt_blocks_equal_the_reduced_maps_with_nonsymmetric_K_geo(make_equilibrium_state):
    """6-row support grip with moments on the dual Panda, wrench ball: the direct form
    still equals the reduced maps. (Point forces fixed in the world give a symmetric K_geo,
    a potential's Hessian; grip moments do not. Its skew part lies in the span of the grip
    Jacobian rows, which J_c dq = 0 and J_c mu = 0 annihilate, so Kbar and Kbar^T give the
    same blocks here; the direct form uses Kbar^T as the derivation says.)"""
    task, model = load_task_and_model(Path(__file__).resolve().parents[1] / "tasks" / "bilateral_I.yaml")
    task = replace(task, contact=BilateralContact(6, np.array([-1.0, 0.0, 0.0]), alpha=70.0, alpha_moment=10.0),
                   margins=Margins(torque=0.5, contact=2.0, wrench_ball=1.0))
    rng = np.random.default_rng(11)
    mid = 0.5 * (model.q_lower + model.q_upper)
    q = mid + 0.2 * (model.q_upper - model.q_lower) * rng.uniform(-1, 1, model.nv)
    q[model.flex_idx] = 0.0
    f_c = np.array([-20.0, 5.0, -10.0, 2.0, -1.5, 3.0])
    st = make_equilibrium_state(model, q, f_c, task.wrench_set.nominal, np.eye(model.n_a))
    prob = StiffnessProblem(model, task, st.q, st.tau_a, st.f_c)
    K_geo = prob.data.K_geo
    assert np.abs(K_geo - K_geo.T).max() > 1e-3 * np.abs(K_geo).max()
    direct = ad.DirectProblem(prob, prob.default_x())
    for x in (prob.default_x(), _random_x(prob, rng)):
        err = ad.check_against_reduced_maps(prob, direct, x)
        for key in ("dq_rel_err", "tau_a_rel_err", "f_c_rel_err", "K_e_rel_err", "cost_rel_err"):
            assert err[key] < 1e-8, (key, err)
        assert err["inequality_abs_err"] < 1e-8, err
        assert err["equality_residual"] < 1e-10, err
