"""Numbers at the boundary (issue 27): the vertex check, the margins and the verdict compared
with independent hand computations where the margin or the ball is *active*, and with the
slack a hair on either side of zero. A verdict that accepted a slightly negative slack, a
margin added instead of subtracted or a wrench ball left out would pass every test whose
slacks sit far from zero; these fail.
"""

from __future__ import annotations

import numpy as np
import pytest

from wrenchplan.contacts import FrictionContact
from wrenchplan.spec.task_spec import Margins
from wrenchplan.statics.feasibility import check_response, vertex_slacks
from wrenchplan.statics.response import TorqueBox, VertexResponse
from wrenchplan.verdict import Verdict, judge

NORMAL = np.array([0.0, 0.0, 1.0])


def _setup(mu=0.5, margins=Margins()):
    """Two actuated joints, a 2-row task wrench, a 3-row frictional support."""
    box = TorqueBox(np.array([-10.0, -4.0]), np.array([10.0, 4.0]), ("j1", "j2"), ("N m", "N m"))
    B_tau = np.array([[2.0, 0.0], [1.0, 1.0]])                   # [N m / N]
    B_c = np.array([[0.5, 0.0], [0.0, 0.0], [0.0, -1.0]])        # [N / N]
    resp = VertexResponse(np.zeros(2), np.array([1.0, -1.0]), B_tau, np.array([0.0, 0.0, 20.0]), B_c)
    return box, resp, FrictionContact(3, NORMAL, mu=mu), margins


def _hand_slacks(v, box, resp, contact, m):
    """Independent arithmetic of (3.22)/(3.25) at one vertex ``v`` (no vectorisation)."""
    tau = resp.tau_a0 + resp.B_tau @ v
    rows = []
    for i in range(2):
        g = m.wrench_ball * float(np.sqrt(resp.B_tau[i] @ resp.B_tau[i]))
        rows += [box.tau_max[i] - m.torque - tau[i] - g, tau[i] - box.tau_min[i] - m.torque - g]
    f = resp.f_c0 + resp.B_c @ v
    fn, ft = f[2], float(np.hypot(f[0], f[1]))
    # cone slack and its gradient bound: mu |B_c^T n| + ||P B_c||_2 (tangential part)
    grad = contact.mu * float(np.linalg.norm(resp.B_c.T @ NORMAL)) + float(np.linalg.norm(resp.B_c[:2], 2))
    rows.append(contact.mu * fn - ft - m.contact - m.wrench_ball * grad)
    return np.array(rows)


@pytest.mark.parametrize("margins", [Margins(), Margins(torque=0.5), Margins(contact=1.5), Margins(wrench_ball=0.3),
                                     Margins(torque=0.25, contact=0.75, wrench_ball=0.2)])
def test_vertex_slacks_equal_the_hand_computation_with_active_margins(margins):
    box, resp, contact, _ = _setup(margins=margins)
    V = np.array([[1.0, 0.5], [-2.0, 1.0], [0.0, -3.0], [3.0, 2.0]])
    chk = check_response(V, resp, box, margins, contact)
    for k, v in enumerate(V):
        np.testing.assert_allclose(chk.slacks[k], _hand_slacks(v, box, resp, contact, margins), rtol=0, atol=1e-12)
    # the same numbers without the bookkeeping
    raw = vertex_slacks(V - resp.f_e0, resp.tau_a0, resp.B_tau, resp.f_c0, resp.B_c, box, margins, contact)
    np.testing.assert_array_equal(raw, chk.slacks)
    assert chk.names == ("tau[j1] upper", "tau[j1] lower", "tau[j2] upper", "tau[j2] lower", *contact.names())
    assert chk.kinds == ("torque",) * 4 + ("contact",)
    np.testing.assert_allclose(chk.tau_a, resp.tau_a0 + V @ resp.B_tau.T, atol=1e-12)
    np.testing.assert_allclose(chk.f_c, resp.f_c0 + V @ resp.B_c.T, atol=1e-12)
    np.testing.assert_array_equal(chk.vertices, V)


def test_each_margin_moves_the_slacks_by_exactly_its_size():
    box, resp, contact, _ = _setup()
    V = np.array([[1.0, 0.5], [-2.0, 1.0]])
    base = check_response(V, resp, box, Margins(), contact).slacks
    t = check_response(V, resp, box, Margins(torque=0.7), contact).slacks
    c = check_response(V, resp, box, Margins(contact=0.9), contact).slacks
    np.testing.assert_allclose(base[:, :4] - t[:, :4], 0.7, atol=1e-12)
    np.testing.assert_array_equal(base[:, 4:], t[:, 4:])
    np.testing.assert_allclose(base[:, 4:] - c[:, 4:], 0.9, atol=1e-12)
    np.testing.assert_array_equal(base[:, :4], c[:, :4])
    eps = 0.1
    b = check_response(V, resp, box, Margins(wrench_ball=eps), contact).slacks
    np.testing.assert_allclose(base[:, 0] - b[:, 0], eps * 2.0, atol=1e-12)              # |B_tau row 1| = 2
    np.testing.assert_allclose(base[:, 2] - b[:, 2], eps * np.sqrt(2.0), atol=1e-12)     # |B_tau row 2| = sqrt 2
    np.testing.assert_allclose(base[:, 4] - b[:, 4], eps * (0.5 * 1.0 + 0.5), atol=1e-12)  # mu |B_c^T n| + ||P B_c||


def test_without_contact_only_the_torque_columns():
    box, resp, contact, _ = _setup()
    bare = VertexResponse(resp.f_e0, resp.tau_a0, resp.B_tau)
    chk = check_response(np.array([[1.0, 0.5]]), bare, box, Margins(), contact)
    assert chk.slacks.shape == (1, 4) and chk.f_c is None and chk.kinds == ("torque",) * 4
    # a response with a contact part but no contact model: torque columns only too
    chk = check_response(np.array([[1.0, 0.5]]), resp, box, Margins(), None)
    assert chk.slacks.shape == (1, 4) and chk.f_c is None


def _at_the_limit(offset):
    """A vertex that puts j1's upper torque slack at exactly ``offset`` [N m]."""
    box, resp, contact, m = _setup()
    # tau_1 = 1 + 2 v_0 = 10 - offset  ->  v_0 = (9 - offset) / 2
    v = np.array([[(9.0 - offset) / 2.0, 0.0]])
    return check_response(v, resp, box, m, contact)


@pytest.mark.parametrize("offset, fits", [(0.0, True), (1e-12, True), (-1e-12, False), (-1e-9, False)])
def test_a_slack_a_hair_below_zero_is_infeasible(offset, fits):
    chk = _at_the_limit(offset)
    assert chk.min_slack == pytest.approx(offset, abs=1e-15)
    assert chk.fits is fits
    b = chk.binding
    assert (b["vertex"], b["constraint"], b["kind"], b["unit"]) == (0, "tau[j1] upper", "torque", "N m")
    v = judge(chk, ())
    assert v.wrench_set_fits is fits and v.status == ("feasible" if fits else "infeasible")
    assert v.accepted is fits
    assert [r["constraint"] for r in chk.violations()] == ([] if fits else ["tau[j1] upper"])


def test_min_slack_by_kind_and_the_violations_order():
    box, resp, contact, _ = _setup()
    V = np.array([[6.0, 0.0], [0.0, 30.0], [5.5, 0.0]])   # v0: j1 over by 3 N m; v1: the cone fails; v2: j1 over by 2
    chk = check_response(V, resp, box, Margins(), contact)
    s = chk.slacks
    by = chk.min_slack_by_kind()
    assert by == {"torque": pytest.approx(s[:, :4].min()), "contact": pytest.approx(s[:, 4].min())}
    assert by["contact"] < 0 and by["torque"] < 0
    viol = chk.violations()
    assert [r["slack"] for r in viol] == sorted(r["slack"] for r in viol)
    assert {(r["vertex"], r["constraint"]) for r in viol} == {(int(i), chk.names[j]) for i, j in zip(*np.nonzero(s < 0))}
    assert chk.min_slack == pytest.approx(s.min()) and chk.binding["slack"] == pytest.approx(s.min())


def test_a_state_problem_makes_a_fitting_set_infeasible():
    chk = _at_the_limit(0.5)
    assert chk.fits
    v = judge(chk, ("contact point 3 mm off X_c",))
    assert v.wrench_set_fits and not v.plan_valid and v.status == "infeasible" and not v.accepted
    assert Verdict(True, 0.0, chk.binding).status == "feasible"    # zero slack, no problem: a plan


# -- the restoration returns its best round, not its last ------------------------------------------

def _scripted_rounds(monkeypatch, rounds, stuck=False, starts=None, timings=None):
    """Run :func:`optimize_with_restoration` on scripted stage results: ``rounds`` is a list of
    ``(config valid, K_a fits, stiffness violation, config cost)``, one per round; ``starts``
    (a list) receives each round's ``(q_start[0], f_c0 given, capacity K_a[0, 0])``."""
    from types import SimpleNamespace

    import wrenchplan.solve.restoration as restoration

    script = iter(range(len(rounds)))
    made = {}

    def config(model, task, q_start, terms, progress=None, f_c0=None, step_scale=1.0):
        k = next(script)
        if starts is not None:
            caps = [t for t in terms if isinstance(t, restoration.CapacityPenalty)]
            starts.append((float(q_start[0]), f_c0 is not None, float(caps[0].K_a[0, 0]) if caps else None))
        valid, _, _, cost = rounds[k]
        made[k] = SimpleNamespace(q=np.full(2, float(k)), f_c=np.zeros(3), tau_a=np.zeros(2), success=valid, cost=cost,
                                  cobyla=SimpleNamespace(status="scripted", evaluations=10 + k),
                                  equality_residual=0.0, inequality_violation=0.0, round=k)
        return made[k]

    def stiffness(model, task, q, tau_a, f_c, progress=None):
        k = int(q[0])
        _, fits, violation, _ = rounds[k]
        return SimpleNamespace(success=fits, max_violation=violation, evaluations=20 + k, K_a=np.eye(2) * (k + 1),
                               round=k)

    monkeypatch.setattr(restoration, "solve_configuration", config)
    monkeypatch.setattr(restoration, "solve_stiffness", stiffness)
    monkeypatch.setattr(restoration, "tool_joint_bound", lambda model, task: None)
    monkeypatch.setattr(restoration, "_stuck", lambda model, task, config, terms: stuck)
    monkeypatch.setattr(restoration, "_search_reason", lambda model, task, config, stiff: ("reason of", config.round))
    task = SimpleNamespace(solver=SimpleNamespace(restoration_rounds=len(rounds) - 1, capacity_in_round0=False,
                                                  w_posture=0.0))
    ik = SimpleNamespace(q=np.zeros(2), warm=False)
    seeds = iter([SimpleNamespace(q=np.full(2, 10.0 + i)) for i in range(len(rounds))])
    timings = {"ik": 0.0, "config": 0.0, "stiffness": 0.0} if timings is None else timings
    return restoration.optimize_with_restoration(None, task, ik, seeds, timings)


def test_restoration_keeps_its_best_round_when_a_later_one_is_worse(monkeypatch):
    # round 1 has the smallest K_a violation; rounds 2 and 3 are worse: round 1 is the answer
    res = _scripted_rounds(monkeypatch, [(True, False, 5.0, 1.0), (True, False, 2.0, 3.0), (True, False, 3.0, 0.5),
                                         (True, False, 4.0, 0.1)])
    assert (res.config.round, res.stiffness.round) == (1, 1)
    assert [r["stiffness_violation"] for r in res.rounds] == [5.0, 2.0, 3.0, 4.0]
    assert res.infeasibility == ("reason of", 1)


def test_restoration_prefers_a_valid_configuration_then_a_fitting_K_a_then_cost(monkeypatch):
    # an invalid configuration loses to a valid one whatever its K_a violation
    res = _scripted_rounds(monkeypatch, [(False, False, 0.1, 0.0), (True, False, 9.0, 5.0), (False, False, 0.0, 0.0)])
    assert res.config.round == 1
    # equal violations: the lower configuration cost wins
    res = _scripted_rounds(monkeypatch, [(True, False, 1.0, 2.0), (True, False, 1.0, 1.0), (True, False, 1.0, 1.5)])
    assert res.config.round == 1


def test_restoration_rounds_start_from_the_best_round_then_from_new_seeds(monkeypatch):
    starts = []
    _scripted_rounds(monkeypatch, [(True, False, 5.0, 1.0), (True, False, 6.0, 1.0), (True, False, 7.0, 1.0),
                                   (True, False, 8.0, 1.0)], starts=starts)
    # round 0 from the IK (q = 0, no capacity term), round 1 from round 0's configuration and its
    # contact force with round 0's K_a as capacity, rounds 2 and 3 from the next seeds (10, 11)
    # with the best round's K_a (round 0: K_a = 1 I)
    assert starts == [(0.0, False, None), (0.0, True, 1.0), (10.0, False, 1.0), (11.0, False, 1.0)]
    starts.clear()
    _scripted_rounds(monkeypatch, [(True, False, 5.0, 1.0), (True, False, 6.0, 1.0)], stuck=True, starts=starts)
    # stuck at its start: round 1 goes to the next seed directly
    assert starts == [(0.0, False, None), (10.0, False, 1.0)]


def test_restoration_adds_its_stage_times_to_the_given_timings(monkeypatch):
    timings = {"ik": 1.0, "config": 2.0, "stiffness": 3.0}
    _scripted_rounds(monkeypatch, [(True, False, 5.0, 1.0), (True, False, 6.0, 1.0), (True, False, 7.0, 1.0)],
                     timings=timings)
    for key, before in (("ik", 1.0), ("config", 2.0), ("stiffness", 3.0)):
        assert before < timings[key] < before + 5.0, (key, timings[key])


def test_restoration_stops_at_the_first_round_that_fits(monkeypatch):
    res = _scripted_rounds(monkeypatch, [(True, False, 2.0, 1.0), (True, True, 0.0, 7.0), (True, False, 0.0, 0.0)])
    assert res.config.round == 1 and len(res.rounds) == 2 and res.infeasibility is None


# -- the records of a verdict: what they refuse and what they write ---------------------------------

def test_a_record_writes_its_maps_and_refuses_what_it_cannot_read():
    from wrenchplan.verdict.records import DynamicSummary, NonlinearSummary

    stored = {"passed": True, "min_slack": 1.0, "unit": "N m", "min_slack_by_kind": {"torque": 1.0, "contact": 2.5}}
    n = NonlinearSummary.from_dict(stored)
    assert n.to_dict() == stored and n["min_slack_by_kind"] == {"torque": 1.0, "contact": 2.5}
    with pytest.raises(KeyError) as info:
        n["min_distance"]
    assert info.value.args == ("min_distance",)
    with pytest.raises(ValueError, match="not a number: 'abc'"):
        DynamicSummary.from_dict({"passed": True, "ran": True, "max_base_deflection": "abc"})


def test_integer_vertices_are_checked_as_floats():
    box, resp, contact, m = _setup()
    chk = check_response([[1, 0], [0, 2]], resp, box, m, contact)
    assert chk.vertices.dtype == np.float64 and chk.vertices.shape == (2, 2)
    ref = check_response(np.array([[1.0, 0.0], [0.0, 2.0]]), resp, box, m, contact)
    np.testing.assert_array_equal(chk.slacks, ref.slacks)


def test_the_skipped_stages_of_a_bound_infeasible_task_report_their_own_numbers(dual_panda):
    """Infeasible by the tool-joint bound, no optimisation runs: the stages report the IK state
    on the equality manifold and the default gain; each number they write equals the problem's
    own value there."""
    from pathlib import Path

    from wrenchplan.io.task_file import read_task
    from wrenchplan.solve.config_problem import ConfigProblem
    from wrenchplan.solve.restoration import optimize_with_restoration
    from wrenchplan.solve.seeding import ik_solutions
    from wrenchplan.solve.stiffness_opt import StiffnessProblem, default_K_a

    task = read_task(Path(__file__).resolve().parents[1] / "tasks" / "extra" / "impossible_wrist.yaml")
    seeds = ik_solutions(dual_panda, task)
    st = optimize_with_restoration(dual_panda, task, next(seeds), seeds, {"ik": 0.0, "config": 0.0, "stiffness": 0.0})
    assert st.infeasibility.kind == "tool-joint bound"
    c, s = st.config, st.stiffness
    problem = ConfigProblem(dual_panda, task)
    z = problem.pack(c.q, c.f_c)
    np.testing.assert_allclose(c.cobyla.x, z, atol=1e-12)
    ineq = problem.inequalities(z)
    assert c.cost == pytest.approx(problem.cost(z), rel=1e-12) and c.cobyla.cost == pytest.approx(c.cost, rel=1e-12)
    assert c.inequality_violation == pytest.approx(ineq.max(), abs=1e-12)
    assert c.cobyla.max_violation == pytest.approx(max(ineq.max(), 0.0), abs=1e-12)
    assert c.equality_residual == pytest.approx(np.abs(problem.equalities(z)).max(), abs=1e-12)
    assert c.cobyla.evaluations == 0 and c.cobyla.status == "skipped: infeasible by the tool-joint bound"
    np.testing.assert_array_equal(s.K_a, default_K_a(dual_panda))
    sp = StiffnessProblem(dual_panda, task, c.q, c.tau_a, c.f_c, task.solver.K_a_full)
    x = sp.default_x()
    np.testing.assert_allclose(s.cobyla.x, x, atol=1e-12)
    assert s.max_violation == pytest.approx(max(float(np.max(sp.inequalities(x))), 0.0), rel=1e-12)
    assert s.cobyla.cost == pytest.approx(sp.cost(x), rel=1e-12) and s.evaluations == 0
    assert st.rounds == ({"round": 0, "config_evaluations": 0, "stiffness_evaluations": 0,
                          "config_valid": c.success, "stiffness_violation": s.max_violation,
                          "skipped": "tool-joint bound"},)
