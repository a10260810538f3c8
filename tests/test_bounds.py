"""The tool-joint bound (wrenchplan.solve.bounds): the same torque in every configuration and for
every K_a, and an impossible task answered infeasible with the binding joint."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from wrenchplan.statics.analysis import linearize
from wrenchplan.solve.bounds import tool_joint_bound
from wrenchplan.io.task_file import read_task
from wrenchplan.solve.config_opt import polish_equalities
from wrenchplan.solve.config_problem import ConfigProblem, initial_contact_force
from wrenchplan.io.task_file import task_from_mapping
from wrenchplan.solve.seeding import ik_solutions
from wrenchplan.solve.algorithm import solve_task
from wrenchplan.solve.restoration import optimize_with_restoration

ROOT = Path(__file__).resolve().parents[1]
IMPOSSIBLE = ROOT / "tasks" / "extra" / "impossible_wrist.yaml"


def possible_variant():
    """The impossible task with a 3 N m nominal moment about the tool axis (within 12 N m)."""
    doc = yaml.safe_load(IMPOSSIBLE.read_text())
    doc["wrench_set"]["nominal"][3] = 3.0
    return task_from_mapping(doc, IMPOSSIBLE)


def states(model, task, count=2):
    """Equilibrium states at the first ``count`` converged IK solutions (different seeds)."""
    problem = ConfigProblem(model, task)
    out = []
    for ik, _ in zip(ik_solutions(model, task), range(count)):
        z = polish_equalities(problem, problem.pack(ik.q, initial_contact_force(problem, ik.q)))
        assert np.abs(problem.equalities(z)).max() < 1e-6
        out.append(problem.evaluate(z))
    return out


def test_bound_is_the_torque_in_every_configuration_and_for_every_gain(dual_panda):
    task = possible_variant()
    bound = tool_joint_bound(dual_panda, task)
    assert bound is not None and bound.joint == "right_panda_joint7" and bound.all_vertices
    k = list(dual_panda.spec.actuated_joints).index(bound.joint)
    j = dual_panda.act_idx[k]
    evs = states(dual_panda, task)
    assert len(evs) == 2 and np.abs(evs[0].q - evs[1].q).max() > 1e-3  # two different configurations
    rng = np.random.default_rng(3)
    lo, hi = dual_panda.K_a_bounds
    for ev in evs:
        # pinocchio's g(q) + J_e^T w at every vertex: the bound's torque
        J = dual_panda.jacobian(ev.q, dual_panda.task_frame, 6)
        tau = dual_panda.gravity(ev.q)[j] + task.wrench_set.vertices @ J[:, j]
        np.testing.assert_allclose(tau, bound.tau, atol=1e-4)
        assert ev.tau_a[k] == pytest.approx(dual_panda.gravity(ev.q)[j] + task.wrench_set.nominal @ J[:, j], abs=1e-6)
        for _ in range(3):  # the vertex response of that joint does not depend on K_a
            K_a = np.diag(rng.uniform(lo, hi))
            _, maps = linearize(dual_panda, ev.q, ev.f_c, task.wrench_set.nominal, K_a, 6, 6, check=False)
            np.testing.assert_allclose(maps.B_tau[k], J[:, j], atol=1e-9)
    # the hand-computed slack: 12 N m limit, 0.5 N m margin, wrench ball 0.5 * |column|
    col = dual_panda.jacobian(evs[0].q, dual_panda.task_frame, 6)[:, j]
    upper = dual_panda.tau_max[k] - 0.5 - bound.tau - 0.5 * np.linalg.norm(col)
    np.testing.assert_allclose(bound.slacks[:, 0], upper, atol=1e-4)
    assert bound.infeasibility() is None


def test_bound_does_not_apply_without_a_prescribed_orientation(dual_panda):
    task = read_task(ROOT / "tasks" / "bilateral_I.yaml")
    assert tool_joint_bound(dual_panda, task) is None


def test_impossible_task_is_infeasible_with_the_wrist_named(dual_panda):
    task = read_task(IMPOSSIBLE)
    plan = solve_task(task, dual_panda)
    assert not plan.feasible and plan.verdict.status == "infeasible"
    # the optimised state's own check agrees with the bound at the joint
    k = list(dual_panda.spec.actuated_joints).index("right_panda_joint7")
    chk = plan.optimized.analysis.check
    assert chk.slacks[:, 2 * k].min() < -3.0
    solutions = ik_solutions(dual_panda, task)
    stages = optimize_with_restoration(dual_panda, task, next(solutions), solutions, {"ik": 0.0, "config": 0.0, "stiffness": 0.0})
    reason = stages.infeasibility
    assert reason.kind == "tool-joint bound" and reason.joint == "right_panda_joint7"
    assert reason.slack == pytest.approx(chk.slacks[:, 2 * k].min(), abs=1e-3)
    assert "right_panda_joint7" in reason.message and "every configuration" in reason.message
    assert stages.rounds[0]["config_evaluations"] == 0
