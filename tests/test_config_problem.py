"""The configuration problem (3.33) as functions: the analytic equality Jacobian against
central finite differences, the cost terms, the projection onto the equalities."""

from __future__ import annotations

import numpy as np
import pytest

from wrenchplan.config_opt import polish_equalities
from wrenchplan.config_problem import ConfigProblem, initial_contact_force
from wrenchplan.config_terms import CapacityPenalty, PostureTerm
from wrenchplan.io.task_file import read_task

from conftest import ROOT, random_q

TASKS = ROOT / "tasks"


def fd_jacobian(f, z, h=1e-6):
    cols = []
    for i in range(len(z)):
        e = np.zeros_like(z)
        e[i] = h
        cols.append((f(z + e) - f(z - e)) / (2 * h))
    return np.array(cols).T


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
    from wrenchplan.seeding import initial_guess

    ik = initial_guess(dual_panda, task)
    z0 = prob.pack(ik.q, initial_contact_force(prob, ik.q))
    z = polish_equalities(prob, z0)
    assert np.abs(prob.equalities(z)).max() < 1e-6
    lo, hi = prob.bounds()
    assert np.all(z >= lo) and np.all(z <= hi)
    # the friction start has the preload along the inward normal
    f_c = prob.unpack(z0)[1]
    assert f_c @ task.contact.normal >= task.margins.contact + 5.0 - 1e-9
