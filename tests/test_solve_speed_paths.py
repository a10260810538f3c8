"""The speed paths of the solve (issue 11): early stop of COBYLA, the lean vertex slacks, the
stiffness maps' factorised form, and the reason given when no plan is found."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from wrenchplan.statics.analysis import linearize
from wrenchplan.solve.cobyla import Stall, minimize_cobyla
from wrenchplan.solve.config_opt import polish_equalities
from wrenchplan.solve.config_problem import ConfigProblem, initial_contact_force
from wrenchplan.statics.feasibility import check_response
from wrenchplan.io.task_file import read_task, task_from_mapping
from wrenchplan.statics.response import TorqueBox, VertexResponse
from wrenchplan.solve.restoration import optimize_with_restoration
from wrenchplan.solve.seeding import ik_solutions
from wrenchplan.statics.feasibility import vertex_slacks
from wrenchplan.solve.stiffness_opt import StiffnessProblem, default_K_a

ROOT = Path(__file__).resolve().parents[1]


def bowl(x):
    """1 + a convex quadratic: the late improvements are small against the cost."""
    return float(1.0 + (x[0] - 0.3) ** 2 + 2.0 * (x[1] + 0.2) ** 2 + 0.5 * (x[2] - 0.5) ** 2 + 0.3 * x[0] * x[1])


def recorded(fun, log):
    def f(x):
        log.append(np.array(x))
        return fun(x)
    return f


def test_stalled_run_is_a_prefix_of_the_full_run():
    lo, hi = -2.0 * np.ones(3), 2.0 * np.ones(3)
    ineq = lambda x: np.array([x[0] + x[1] - 1.5])  # noqa: E731
    full_log, short_log = [], []
    full = minimize_cobyla(recorded(bowl, full_log), np.array([-1.0, 1.5, 0.0]), lo, hi, inequalities=ineq,
                           n_ineq=1, xtol_rel=1e-12, max_evals=3000)
    stall = Stall(window=10, rtol=1e-6)
    short = minimize_cobyla(recorded(bowl, short_log), np.array([-1.0, 1.5, 0.0]), lo, hi, inequalities=ineq,
                            n_ineq=1, xtol_rel=1e-12, max_evals=3000, stall=stall)
    assert short.status == "stalled" and short.evaluations < full.evaluations
    # the same points in the same order: only the stopping time differs
    np.testing.assert_array_equal(np.array(short_log), np.array(full_log[:len(short_log)]))
    # stopped where the best cost had improved by <= 1e-6 relative over the last 10 evaluations
    best = np.minimum.accumulate([bowl(x) if x[0] + x[1] - 1.5 <= 1e-8 else np.inf for x in short_log])
    assert best[-11] - best[-1] <= 1e-6 * abs(best[-1])
    assert short.cost == pytest.approx(best[-1])


def test_stall_rule_by_hand():
    s = Stall(window=2, rtol=0.1)
    assert not s.reached([(True, 10.0), (True, 9.5)], None)  # shorter than the window
    assert s.reached([(True, 10.0), (True, 9.8), (True, 9.5)], None)  # 0.5 <= 0.95
    assert not s.reached([(True, 10.0), (True, 9.8), (True, 8.0)], None)  # 2.0 > 0.8
    assert not s.reached([(False, 3.0), (True, 9.8), (True, 9.5)], None)  # no feasible point then
    gated = Stall(window=2, rtol=0.1, ready=lambda x: x > 0)
    assert not gated.reached([(True, 10.0), (True, 9.8), (True, 9.5)], -1.0)
    assert gated.reached([(True, 10.0), (True, 9.8), (True, 9.5)], 1.0)
    slow = [(True, 10.0), (True, 9.9), (True, 9.8), (True, 9.7)]
    assert not gated.reached(slow, -1.0)
    assert Stall(window=2, rtol=0.1, ready=lambda x: False, window_unready=3).reached(slow, -1.0)  # 0.3 <= 0.97
    # no feasible point yet: only with window_infeasible, on the violation
    stuck = [(False, 1.0), (False, 0.97), (False, 0.95)]
    assert not s.reached(stuck, None)
    assert Stall(window=5, rtol=0.1, window_infeasible=2).reached(stuck, None)  # 0.05 <= 0.095
    assert not Stall(window=5, rtol=0.01, window_infeasible=2).reached(stuck, None)


@pytest.mark.parametrize("name", ["bilateral_I", "friction_II"])
def test_vertex_slacks_equal_the_check(dual_panda, name):
    task = read_task(ROOT / "tasks" / f"{name}.yaml")
    ik = next(ik_solutions(dual_panda, task))
    pb = ConfigProblem(dual_panda, task)
    ev = pb.evaluate(polish_equalities(pb, pb.pack(ik.q, initial_contact_force(pb, ik.q))))
    K_a = 1.7 * default_K_a(dual_panda)
    _, maps = linearize(dual_panda, ev.q, ev.f_c, task.wrench_set.nominal, K_a, task.task_rows, task.contact.rows)
    box = TorqueBox.of(dual_panda)
    chk = check_response(task.wrench_set.vertices, VertexResponse.from_maps(maps, task.wrench_set.nominal, ev.tau_a, ev.f_c),
                         box, task.margins, task.contact)
    lean = vertex_slacks(task.wrench_set.vertices - task.wrench_set.nominal, ev.tau_a, maps.B_tau, ev.f_c, maps.B_c,
                         box, task.margins, task.contact)
    np.testing.assert_array_equal(lean, chk.slacks)
    # the stiffness problem's per-vertex rows: the largest scaled violation of each vertex
    sp = StiffnessProblem(dual_panda, task, ev.q, ev.tau_a, ev.f_c)
    g = sp.inequalities(sp.x_of(K_a))
    n_a = dual_panda.n_a
    scales = np.concatenate([np.repeat(dual_panda.tau_lim, 2), np.full(chk.slacks.shape[1] - 2 * n_a, task.contact.force_scale)])
    assert np.all(g[:-2] >= (1e-3 - chk.slacks / scales).max(axis=1) - 1e-12)


def test_stiffness_maps_against_the_textbook_formulas(dual_panda):
    """The factorised maps equal the formulas of docs/method.md written with explicit inverses."""
    task = read_task(ROOT / "tasks" / "friction_I.yaml")
    ik = next(ik_solutions(dual_panda, task))
    m = dual_panda
    K_a = np.diag(np.linspace(2.0, 9.0, m.n_a) * m.tau_lim)
    f_c = np.array([-40.0, 3.0, 5.0])
    _, mp = linearize(m, ik.q, f_c, task.wrench_set.nominal, K_a, 3, 3)
    Kinv = np.linalg.inv(mp.Kbar)
    Jc = m.jacobian(ik.q, m.support_frame, 3)
    Je = m.jacobian(ik.q, m.task_frame, 3)
    Sa = np.eye(m.nv)[:, m.act_idx]
    N_c = np.eye(m.nv) - Jc.T @ np.linalg.inv(Jc @ Kinv @ Jc.T) @ Jc @ Kinv
    Lam = Je @ Kinv @ N_c @ Je.T
    S = Je @ Kinv @ N_c @ Sa
    D = np.diag(m.tau_lim)
    S_pinv = D @ S.T @ np.linalg.inv(S @ D @ S.T)
    B_q = Kinv @ N_c @ (Sa @ S_pinv @ Lam - Je.T)
    B_tau = -K_a @ Sa.T @ B_q + S_pinv @ Lam
    for got, want in ((mp.N_c, N_c), (mp.Lambda, Lam), (mp.K_e, np.linalg.inv(Lam)), (mp.S_pinv, S_pinv),
                      (mp.B_q, B_q), (mp.B_tau, B_tau)):
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())


def test_no_plan_comes_with_the_binding_reason(tiny, tmp_path):
    """A box of +/-150 N overloads the tiny arm's 100 N joints: the search's reason names
    the binding constraint of the best state."""
    path = ROOT / "tests" / "data" / "tiny_task.yaml"
    doc = yaml.safe_load(path.read_text())
    doc["wrench_set"]["half_widths"] = [150.0, 150.0, 150.0]
    doc["solver"] = {"restoration_rounds": 1}
    task = task_from_mapping(doc, path)
    solutions = ik_solutions(tiny, task)
    stages = optimize_with_restoration(tiny, task, next(solutions), solutions, {"ik": 0.0, "config": 0.0, "stiffness": 0.0})
    reason = stages.infeasibility
    assert reason is not None and reason.kind == "search"
    assert reason.slack < 0 and reason.joint.startswith("tau[") and reason.unit in ("N", "N m")
    assert str(reason.vertex) in reason.message and reason.joint in reason.message


@pytest.mark.parametrize("name", ["bilateral_I", "friction_I"])
def test_both_coordinates_of_3_33_reach_a_valid_configuration(dual_panda, name):
    """``solver.coordinates``: from the IK start with round 0's terms, the projection and the chart both end on the equalities of
    (3.33) within the inequalities, and COBYLA's best chart point is feasible as COBYLA saw it
    (every chart point meets the equalities, so no residual row is violated)."""
    from wrenchplan.solve.config_opt import solve_configuration
    from wrenchplan.solve.config_terms import CapacityPenalty
    from wrenchplan.solve.seeding import initial_guess
    from wrenchplan.solve.stiffness_opt import default_K_a

    path = ROOT / "tasks" / f"{name}.yaml"
    doc = yaml.safe_load(path.read_text())
    results = {}
    for coords in ("projection", "chart"):
        doc.setdefault("solver", {})["coordinates"] = coords
        task = task_from_mapping(doc, path)
        round0 = (CapacityPenalty(default_K_a(dual_panda)),)  # as round 0 of the pipeline
        results[coords] = solve_configuration(dual_panda, task, initial_guess(dual_panda, task).q, round0)
        assert results[coords].success, (coords, results[coords].equality_residual, results[coords].inequality_violation)
    assert results["chart"].cobyla.max_violation == 0.0
