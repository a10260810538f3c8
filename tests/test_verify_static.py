"""Nonlinear static check (wrenchplan/verify/nonlinear_static.py, verify/run.py statics,
verify/trajectory.py surface samples)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from wrenchplan.statics.stiffness import compute_stiffness_maps, effective_stiffness
from wrenchplan.verification.controller import feedback_map
from wrenchplan.verification.nonlinear_static import (build_static_problem, hold_at, solve_static,
                                                solve_with_continuation)
from wrenchplan.verification.trajectory import surface_samples

from conftest import PANDA_READY

F_C = np.array([-10.0, 1.0, -2.0])
F_E = np.array([10.0, 0.0, 0.0])


def panda_plan(model, make_state):
    """A dual-Panda state satisfying (E) exactly, with its stiffness maps."""
    q = np.zeros(model.nv)
    q[model.act_idx[:7]] = PANDA_READY
    q[model.act_idx[7:]] = PANDA_READY + np.array([0.2, 0.1, -0.1, 0.2, 0.0, -0.1, 0.0])
    K_a = np.diag(np.r_[[87.0] * 4, [12.0] * 3, [87.0] * 4, [12.0] * 3] * 2)
    st = make_state(model, q, F_C, F_E, K_a)
    return st, maps_of(model, st, F_E)


def maps_of(model, st, f_e):
    Kg = model.geometric_stiffness(st.q, st.f_c, f_e).total
    Kbar = effective_stiffness(model.K_f_full(), model.embed_actuated(st.K_a), Kg)
    return compute_stiffness_maps(Kbar, model.jacobian(st.q, model.task_frame, 3), model.act_idx, st.K_a,
                                  model.tau_lim, model.jacobian(st.q, model.support_frame, 3))


@pytest.fixture(scope="module")
def panda(dual_panda, make_equilibrium_state):
    return (dual_panda,) + panda_plan(dual_panda, make_equilibrium_state)


def test_zero_wrench_change_returns_the_nominal_state(panda):
    model, st, _ = panda
    rng = np.random.default_rng(3)
    x0 = np.concatenate([st.q + 1e-3 * rng.standard_normal(model.nv), st.f_c + 1.0, 0.5 * np.ones(model.n_a)])
    sol = solve_static(build_static_problem(model, st, F_E), x0)
    assert sol.converged and sol.iterations > 0
    np.testing.assert_allclose(sol.q, st.q, atol=1e-10)
    np.testing.assert_allclose(sol.f_c, st.f_c, atol=1e-7)
    np.testing.assert_allclose(sol.tau_prime, 0.0, atol=1e-7)
    np.testing.assert_allclose(sol.tau_a, st.tau_a, atol=1e-7)


def test_nonlinear_matches_linear_maps_to_second_order(panda):
    model, st, maps = panda
    d = np.array([0.8, -0.36, 0.48])
    errs = {}
    for s in (4.0, 2.0):
        sol = solve_with_continuation(model, st, F_E, F_E + s * d)
        assert sol.converged and sol.residual < 1e-8 and sol.pose_residual < 1e-10
        e_tau = np.abs(sol.tau_a - (st.tau_a + maps.B_tau @ (s * d))).max()
        e_fc = np.abs(sol.f_c - (st.f_c + maps.B_c @ (s * d))).max()
        e_q = np.abs(sol.q - (st.q + maps.B_q @ (s * d))).max()
        errs[s] = (e_tau, e_fc, e_q)
        # the first-order term is right: the remainder is much smaller than the change itself
        assert e_tau < 0.02 * np.abs(maps.B_tau @ (s * d)).max()
    for k in range(3):
        ratio = errs[4.0][k] / errs[2.0][k]
        assert 3.3 < ratio < 4.7, (k, errs)


def test_holds_contacts_and_equilibrium(panda):
    model, st, _ = panda
    f = F_E + np.array([25.0, -8.0, 6.0])
    sol = solve_with_continuation(model, st, F_E, f)
    hold = hold_at(model, st.q, 3, 3)
    assert sol.converged
    np.testing.assert_allclose(model.placement(sol.q, model.support_frame).translation, hold.p_c, atol=1e-10)
    np.testing.assert_allclose(model.placement(sol.q, model.task_frame).translation, hold.p_e, atol=1e-10)
    lhs = model.static_torque(sol.q, [(model.support_frame, sol.f_c), (model.task_frame, f)])
    np.testing.assert_allclose(lhs[model.flex_idx], 0.0, atol=1e-8)
    np.testing.assert_allclose(lhs[model.act_idx], sol.tau_a, atol=1e-8)
    dq_a = sol.q[model.act_idx] - st.q[model.act_idx]
    np.testing.assert_allclose(sol.tau_a, st.tau_a - st.K_a @ dq_a + sol.tau_prime, atol=1e-9)


def test_least_norm_beats_every_other_feasible_actuation(panda):
    """The KKT solution has the smallest D^-1 norm among equilibria holding the contacts: the
    controller closure (tau' in range S_e^dagger(q*)) is feasible too, and no better."""
    model, st, maps = panda
    f = F_E + np.array([30.0, 10.0, -10.0])
    ln = solve_with_continuation(model, st, F_E, f)
    ctl = solve_with_continuation(model, st, F_E, f, closure="controller", P=feedback_map(maps))
    assert ln.converged and ctl.converged
    cost = lambda t: float(t @ (t / model.tau_lim))  # noqa: E731
    assert cost(ln.tau_prime) < cost(ctl.tau_prime)
    # both realise the same wrench; they differ only at second order
    gap, size = np.abs(ln.tau_prime - ctl.tau_prime).max(), np.abs(ln.tau_prime).max()
    assert 1e-6 * size < gap < 0.1 * size
    # perturbing tau' along the feasible manifold raises the cost: stationarity
    assert ln.stationarity < 1e-8


def test_tiny_robot_is_linear_at_any_wrench(tiny, make_equilibrium_state):
    """All-prismatic robot: (E) is linear, so the nonlinear solve equals the maps exactly."""
    K_a = np.diag([300.0, 400.0, 500.0, 600.0, 700.0, 800.0])
    st = make_equilibrium_state(tiny, np.zeros(tiny.nv), F_C, F_E, K_a)
    maps = maps_of(tiny, st, F_E)
    df = np.array([40.0, -25.0, 30.0])
    sol = solve_with_continuation(tiny, st, F_E, F_E + df)
    assert sol.converged
    np.testing.assert_allclose(sol.tau_a, st.tau_a + maps.B_tau @ df, atol=1e-8)
    np.testing.assert_allclose(sol.f_c, st.f_c + maps.B_c @ df, atol=1e-8)
    # by hand (x rows; equal D): with u = dq_f both hands pinned give dq_lx = dq_rx = -u,
    # the flex row gives df_cx = -K_f u - df_ex, and min tau'_lx^2 + tau'_rx^2 over u gives
    # u = df_ex (K_rx - K_lx - K_f) / ((K_lx + K_f)^2 + K_rx^2); y and z: df_c = 0.
    K_f, K_lx, K_rx = 2000.0, 300.0, 600.0
    u = df[0] * (K_rx - K_lx - K_f) / ((K_lx + K_f) ** 2 + K_rx ** 2)
    assert sol.q[tiny.flex_idx[0]] - st.q[tiny.flex_idx[0]] == pytest.approx(u, rel=1e-9)
    np.testing.assert_allclose(sol.f_c - st.f_c, [-K_f * u - df[0], 0.0, 0.0], atol=1e-9)


def test_surface_samples_lie_on_the_boundary():
    rng = np.random.default_rng(0)
    V = rng.uniform(-10, 10, (12, 3))
    P = surface_samples(V, 200, seed=5)
    hull = ConvexHull(V)
    g = P @ hull.equations[:, :-1].T + hull.equations[:, -1]
    assert np.all(g <= 1e-9) and np.allclose(g.max(axis=1), 0.0, atol=1e-9)
    np.testing.assert_array_equal(P, surface_samples(V, 200, seed=5))
    assert not np.array_equal(P, surface_samples(V, 200, seed=6))
    assert surface_samples(V, 0).shape == (0, 3)
