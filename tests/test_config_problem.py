"""The configuration problem (3.33) as functions: the analytic equality Jacobian against
central finite differences, the cost terms, the projection onto the equalities."""

from __future__ import annotations

import numpy as np
import pytest

from wrenchplan.solve.config_opt import polish_equalities
from wrenchplan.solve.config_problem import ConfigProblem, initial_contact_force
from wrenchplan.solve.config_terms import CapacityPenalty, PostureTerm
from wrenchplan.io.task_file import read_task

from conftest import ROOT, random_q
from finite_differences import central_jacobian as fd_jacobian

TASKS = ROOT / "tasks"


@pytest.mark.parametrize("name", ["bilateral_II", "friction_I", "extra/pipe_grasp_6d"])
def test_equality_jacobian_matches_finite_differences(dual_panda, name):
    task = read_task(TASKS / f"{name}.yaml")
    prob = ConfigProblem(dual_panda, task)
    rng = np.random.default_rng(3)
    for _ in range(2):
        q = random_q(dual_panda, rng, 0.6)
        z = prob.pack(q, rng.normal(0, 20, prob.n_c))
        J = prob.equality_jacobian(z)
        J_fd = fd_jacobian(prob.equalities, z)
        scale = np.abs(J_fd).max(axis=1, keepdims=True) + 1e-9
        assert J.shape == (prob.n_eq, len(z))
        np.testing.assert_allclose(J / scale, J_fd / scale, atol=2e-6)


def test_cost_terms_add_their_values(dual_panda):
    task = read_task(TASKS / "bilateral_I.yaml")
    q = random_q(dual_panda, np.random.default_rng(0), 0.5)
    base = ConfigProblem(dual_panda, task)
    z = base.pack(q, initial_contact_force(base, q))
    q_ref = q + 0.1
    post = ConfigProblem(dual_panda, task, (PostureTerm(q_ref, 2.0),))
    assert post.cost(z) - base.cost(z) == pytest.approx(2.0 * dual_panda.nv * 0.01, rel=1e-9)
    K_a = np.diag(dual_panda.K_a_bounds[0])
    cap = CapacityPenalty(K_a, 1000.0)
    both = ConfigProblem(dual_panda, task, (PostureTerm(q_ref, 2.0), cap))
    v = cap.inequalities(both, both.evaluate(z))
    assert v.shape == (len(task.wrench_set.vertices) * (2 * dual_panda.n_a + 2 * task.contact.rows),)
    expected = base.cost(z) + 2.0 * dual_panda.nv * 0.01 + 1000.0 * np.sum(np.maximum(v, 0) ** 2)
    assert both.cost(z) == pytest.approx(expected, rel=1e-12)


def test_projection_reaches_the_equalities(dual_panda):
    task = read_task(TASKS / "friction_II.yaml")
    prob = ConfigProblem(dual_panda, task)
    from wrenchplan.solve.seeding import initial_guess

    ik = initial_guess(dual_panda, task)
    z0 = prob.pack(ik.q, initial_contact_force(prob, ik.q))
    z = polish_equalities(prob, z0)
    assert np.abs(prob.equalities(z)).max() < 1e-6
    lo, hi = prob.bounds()
    assert np.all(z >= lo) and np.all(z <= hi)
    # the friction start has the preload along the inward normal
    f_c = prob.unpack(z0)[1]
    assert f_c @ task.contact.normal >= task.margins.contact + 5.0 - 1e-9


@pytest.mark.parametrize("name", ["bilateral_I", "friction_II", "extra/pipe_grasp_6d"])
def test_chart_points_lie_on_the_equalities_and_start_tangent(dual_panda, name):
    from wrenchplan.solve.config_chart import Chart

    task = read_task(TASKS / f"{name}.yaml")
    prob = ConfigProblem(dual_panda, task)
    from wrenchplan.solve.seeding import initial_guess

    ik = initial_guess(dual_panda, task)
    z0 = polish_equalities(prob, prob.pack(ik.q, initial_contact_force(prob, ik.q)))
    D = np.concatenate([np.full(dual_panda.nv, 0.5), np.full(prob.n_c, 0.3)])
    chart = Chart(prob, z0, D)
    assert chart.dim == len(z0) - prob.n_eq  # a full-rank equality Jacobian: n - m coordinates
    np.testing.assert_allclose(chart(np.zeros(chart.dim))[0], z0)
    rng = np.random.default_rng(5)
    ys = [0.3 * rng.standard_normal(chart.dim) for _ in range(3)]
    ys += [0.5 * y / np.abs(y).max() for y in rng.standard_normal((3, chart.dim))]  # half a step: 0.25 rad
    points = [chart(y) for y in ys]
    for z, residual in points:
        assert residual < 1e-6 and np.abs(prob.equalities(z)).max() < 1e-6
    # z(y) is a function of y alone: a fresh chart queried in the other order gives the same points
    again = Chart(prob, z0, D)
    for y, (z, _) in reversed(list(zip(ys, points))):
        np.testing.assert_array_equal(again(y)[0], z)
    # the chart starts along the tangent plane: dz/dy(0) = D T, and J(z0) D T = 0
    h = 1e-5
    for k in range(3):
        e = np.zeros(chart.dim)
        e[k] = h
        dz = (chart(e)[0] - chart(-e)[0]) / (2 * h)
        np.testing.assert_allclose(dz, D * chart.T[:, k], atol=1e-5)
    J = prob.equality_jacobian(z0)
    assert np.abs(J @ (D[:, None] * chart.T)).max() < 1e-8 * np.abs(J).max()


def test_broyden_inverse_update_meets_the_secant_equation_and_solves_a_linear_system():
    from wrenchplan.solve.config_chart import broyden_inverse_update

    rng = np.random.default_rng(2)
    A = rng.normal(size=(5, 5)) + 5 * np.eye(5)  # F(w) = A w - b
    b = rng.normal(size=5)
    H = np.eye(5) / 5.0  # a poor start for A^-1
    s, y = rng.normal(size=5), rng.normal(size=5)
    np.testing.assert_allclose(broyden_inverse_update(H, s, y) @ y, s, atol=1e-12)
    assert broyden_inverse_update(H, s, np.zeros(5)) is H  # no information: unchanged
    w = np.zeros(5)
    for _ in range(25):  # Broyden's method converges on a linear system in at most 2n steps
        e = A @ w - b
        if np.abs(e).max() < 1e-12:
            break
        step = -H @ e
        w = w + step
        H = broyden_inverse_update(H, step, A @ w - b - e)
    np.testing.assert_allclose(A @ w, b, atol=1e-10)


@pytest.mark.parametrize("name", ["friction_II", "extra/pipe_grasp_6d"])
def test_equality_residual_is_the_equalities_to_the_bit(dual_panda, name):
    # the chart's Newton steps use the lean residual; the polish and the checks use equalities
    task = read_task(TASKS / f"{name}.yaml")
    prob = ConfigProblem(dual_panda, task)
    rng = np.random.default_rng(4)
    for _ in range(5):
        z = prob.pack(random_q(dual_panda, rng, 0.6), rng.normal(0, 20, prob.n_c))
        assert prob.equality_residual(z).tobytes() == prob.equalities(z).tobytes()
