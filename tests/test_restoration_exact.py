"""The optimisation stages with feasibility restoration (issue 27), checked exactly:
``wrenchplan/solve/restoration.py`` (docs/method.md, Algorithm 1 steps 1 and 3-5; (3.33) and
(3.34) of the thesis, the restoration rounds are not in the thesis).

The round logic of :func:`optimize_with_restoration` runs on scripted stages (no real solve):
which start each round takes, which extra terms its (3.33) carries, which records it writes,
which times it adds and which lines it logs. The reasons of :func:`_search_reason` are shown
to users (``solution.json``, the CLI): their texts are compared verbatim, at the thresholds
(an overload of exactly 10 times the limit, a binding slack of exactly 0). The shortcut of a
bound-infeasible task (:func:`_bound_only`) is compared with independent evaluations of the
problems (3.33)/(3.34) at the tiny robot's hand-computable equilibrium (tests/conftest.py).
"""

from __future__ import annotations

import logging
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

import wrenchplan.solve.restoration as restoration
from wrenchplan.errors import NumericalError
from wrenchplan.io.task_file import read_task
from wrenchplan.solve.bounds import Infeasibility
from wrenchplan.solve.cobyla import CobylaResult
from wrenchplan.solve.config_opt import ConfigResult
from wrenchplan.solve.config_problem import ConfigProblem
from wrenchplan.solve.config_terms import CapacityPenalty, PostureTerm
from wrenchplan.solve.stiffness_opt import StiffnessProblem, StiffnessResult

from conftest import G_Z, TINY_STATE, TINY_TASK

SKIPPED = "skipped: infeasible by the tool-joint bound"


@pytest.fixture
def records():
    """Every record of the ``wrenchplan`` logger at INFO and above (own handler: independent
    of the propagation a CLI test may have switched off)."""
    logger = logging.getLogger("wrenchplan")
    got = []

    class Keep(logging.Handler):
        def emit(self, record):
            got.append(record)

    handler, level = Keep(logging.DEBUG), logger.level
    logger.addHandler(handler)
    logger.setLevel(logging.INFO)
    yield got
    logger.removeHandler(handler)
    logger.setLevel(level)


def _messages(got, level):
    return [r.getMessage() for r in got if r.levelno == level]


# -- scripted stages ----------------------------------------------------------------------------

class _Clock:
    """A ``perf_counter`` that only the scripted stages move (exact, binary-exact steps)."""

    def __init__(self):
        self.t = 1024.0

    def perf_counter(self):
        return self.t


CONFIG_S, STIFF_S, SEED_S, BOUND_S = 1.0, 8.0, 64.0, 0.5   # what each scripted stage "takes" [s]
MODEL = SimpleNamespace(K_a_bounds=(np.array([1.0, 4.0]), np.array([4.0, 9.0])))  # default K_a = diag(2, 6)


def _config_of(k, valid, cost):
    """Round ``k``'s (3.33) result: an invalid one has equality residual 0.25, inequality 0.75."""
    q, f_c, tau_a = np.array([float(k), 100.0 + k]), np.array([10.0 * k + 1.0, 0.0, -2.0]), np.array([k + 0.5, -k])
    eq, ineq = (0.0, 0.0) if valid else (0.25, 0.75)
    return ConfigResult(q, f_c, tau_a, CobylaResult(q.copy(), cost, ineq, 10 + k, f"status {k}"), eq, ineq, cost)


def _run(monkeypatch, rounds, *, stuck=None, n_seeds=3, restoration_rounds=None, capacity_in_round0=False,
         w_posture=0.0, warm=False, warm_step=None, timings=None, bound=None, bound_only=None):
    """:func:`optimize_with_restoration` on scripted stages: ``rounds`` lists one
    ``(config valid, K_a violation, config cost)`` per (3.33)/(3.34) call (violation 0: fits);
    ``stuck`` one :func:`_stuck` answer per round. Returns ``(result, calls, timings, ik, seeds)``."""
    clock = _Clock()
    calls = {"config": [], "stiffness": [], "stuck": [], "reason": [], "bound_only": []}
    stuck = [False] * len(rounds) if stuck is None else stuck
    seeds = [SimpleNamespace(q=np.array([50.0 + i, 60.0 + i]), warm=False) for i in range(n_seeds)]

    def config(model, task, q_start, terms, progress=None, f_c0=None, step_scale=1.0):
        k = len(calls["config"])
        calls["config"].append(SimpleNamespace(model=model, task=task, q_start=q_start, terms=terms, progress=progress,
                                               f_c0=f_c0, step_scale=step_scale))
        clock.t += CONFIG_S
        valid, _, cost = rounds[k]
        out = _config_of(k, valid, cost)
        calls["config"][-1].result = out
        return out

    def stiffness(model, task, q, tau_a, f_c, progress=None):
        k = len(calls["stiffness"])
        calls["stiffness"].append(SimpleNamespace(model=model, task=task, q=q, tau_a=tau_a, f_c=f_c, progress=progress))
        clock.t += STIFF_S
        violation = rounds[k][1]
        K_a = np.diag([k + 1.0, k + 2.0])
        out = StiffnessResult(K_a, CobylaResult(np.diag(K_a), 3.0, violation, 20 + k, "scripted"), violation, 20 + k)
        calls["stiffness"][-1].result = out
        return out

    def more():
        for s in seeds:
            clock.t += SEED_S
            yield s
        clock.t += SEED_S   # the exhausted seeding takes its time too

    def is_stuck(model, task, config, terms):
        calls["stuck"].append(SimpleNamespace(model=model, task=task, config=config, terms=terms))
        return stuck[len(calls["stuck"]) - 1]

    def reason(model, task, config, stiff):
        calls["reason"].append((model, task, config, stiff))
        return ("reason of", config)

    def tool_joint_bound(model, task):
        clock.t += BOUND_S
        return bound

    def fake_bound_only(model, task, ik, why):
        calls["bound_only"].append((model, task, ik, why))
        clock.t += 0.25
        return bound_only

    monkeypatch.setattr(restoration, "time", SimpleNamespace(perf_counter=clock.perf_counter))
    monkeypatch.setattr(restoration, "solve_configuration", config)
    monkeypatch.setattr(restoration, "solve_stiffness", stiffness)
    monkeypatch.setattr(restoration, "tool_joint_bound", tool_joint_bound)
    monkeypatch.setattr(restoration, "_bound_only", fake_bound_only)
    monkeypatch.setattr(restoration, "_stuck", is_stuck)
    monkeypatch.setattr(restoration, "_search_reason", reason)
    n_rounds = len(rounds) - 1 if restoration_rounds is None else restoration_rounds
    task = SimpleNamespace(solver=SimpleNamespace(restoration_rounds=n_rounds, capacity_in_round0=capacity_in_round0,
                                                  w_posture=w_posture))
    ik = SimpleNamespace(q=np.array([-1.0, -2.0]), warm=warm)
    timings = {"ik": 1.0, "config": 2.0, "stiffness": 3.0} if timings is None else timings
    kw = {} if warm_step is None else {"warm_step": warm_step}
    res = restoration.optimize_with_restoration(MODEL, task, ik, more(), timings, **kw)
    return res, calls, timings, ik, seeds, task


def _capacity(terms):
    return [t for t in terms if isinstance(t, CapacityPenalty)]


def _posture(terms):
    return [t for t in terms if isinstance(t, PostureTerm)]


def _record(k, evals_c, evals_s, valid, violation, stuck=None):
    r = {"round": k, "config_evaluations": evals_c, "stiffness_evaluations": evals_s, "config_valid": valid,
         "stiffness_violation": violation}
    if stuck is not None:
        r["config_stuck"] = stuck
    return r


def test_rounds_start_from_the_ik_then_the_best_round_then_the_next_seeds(monkeypatch):
    """Round 0: (3.33) from the IK ``q`` with the default-gain capacity penalty (geometric mean
    of the K_a bounds, here diag(2, 6)) and the posture term ``w |q - q_ik|^2`` (w = 0.5), its
    initial steps scaled by ``warm_step`` (warm start); round 1: from round 0's ``q`` *and*
    ``f_c`` with the penalty at round 0's K_a; rounds 2 and 3: from the next IK seeds with the
    penalty at the best K_a so far; each posture term pulls to its own round's start."""
    rounds = [(True, 5.0, 1.0), (True, 3.0, 1.0), (False, 2.0, 1.0), (True, 6.0, 1.0)]
    res, calls, timings, ik, seeds, task = _run(monkeypatch, rounds, capacity_in_round0=True, w_posture=0.5,
                                                warm=True, warm_step=0.25)
    c, s = calls["config"], calls["stiffness"]
    assert len(c) == 4 and len(s) == 4
    # round 0
    assert c[0].q_start is ik.q and c[0].f_c0 is None and c[0].step_scale == 0.25
    assert [type(t) for t in c[0].terms] == [CapacityPenalty, PostureTerm]
    np.testing.assert_array_equal(c[0].terms[0].K_a, np.diag([2.0, 6.0]))
    assert c[0].terms[0].weight == 1000.0
    # round 1: the best round so far (round 0), with its contact force
    assert c[1].q_start is c[0].result.q and c[1].f_c0 is c[0].result.f_c and c[1].step_scale == 1.0
    assert [type(t) for t in c[1].terms] == [CapacityPenalty, PostureTerm]
    np.testing.assert_array_equal(c[1].terms[0].K_a, np.diag([1.0, 2.0]))
    # rounds 2, 3: the next seeds; best K_a after round 1 is round 1's (violation 3 < 5) and stays
    # round 1's after round 2 (an invalid configuration loses to a valid one)
    for r, seed in ((2, seeds[0]), (3, seeds[1])):
        assert c[r].q_start is seed.q and c[r].f_c0 is None and c[r].step_scale == 1.0
        assert [type(t) for t in c[r].terms] == [CapacityPenalty, PostureTerm]
        np.testing.assert_array_equal(c[r].terms[0].K_a, np.diag([2.0, 3.0]))
    for r, start in enumerate([ik.q, c[0].result.q, seeds[0].q, seeds[1].q]):
        post = c[r].terms[1]
        np.testing.assert_array_equal(post.q_ref, start)
        assert post.weight == 0.5
    # (3.34) at each round's (3.33) result; _stuck asked with the round's own terms
    for r in range(4):
        assert s[r].q is c[r].result.q and s[r].tau_a is c[r].result.tau_a and s[r].f_c is c[r].result.f_c
        assert s[r].model is MODEL and s[r].task is task and c[r].model is MODEL and c[r].task is task
        assert calls["stuck"][r].config is c[r].result and calls["stuck"][r].terms is c[r].terms
    # the best round (valid, least violation) and the records of every round
    assert res.config is c[1].result and res.stiffness is s[1].result
    assert calls["reason"] == [(MODEL, task, c[1].result, s[1].result)] and res.infeasibility == ("reason of", c[1].result)
    assert res.rounds == (_record(0, 10, 20, True, 5.0, False), _record(1, 11, 21, True, 3.0, False),
                          _record(2, 12, 22, False, 2.0, False), _record(3, 13, 23, True, 6.0, False))
    assert isinstance(res, restoration.StagesResult)


def test_a_stuck_round_sends_the_next_one_to_a_new_seed(monkeypatch):
    """Round 0 stuck in its penalty's local minimum: round 1 starts from the first seed; round 1
    not stuck: round 2 restarts from the best round (round 1) with its ``f_c`` and K_a; then the
    second seed. The records carry each round's ``config_stuck``."""
    rounds = [(True, 5.0, 1.0), (True, 3.0, 1.0), (True, 4.0, 1.0), (True, 6.0, 1.0)]
    res, calls, _, ik, seeds, _ = _run(monkeypatch, rounds, stuck=[True, False, True, False])
    c = calls["config"]
    assert c[0].q_start is ik.q and c[0].terms == ()
    assert c[1].q_start is seeds[0].q and c[1].f_c0 is None
    np.testing.assert_array_equal(_capacity(c[1].terms)[0].K_a, np.diag([1.0, 2.0]))
    assert c[2].q_start is c[1].result.q and c[2].f_c0 is c[1].result.f_c
    np.testing.assert_array_equal(_capacity(c[2].terms)[0].K_a, np.diag([2.0, 3.0]))
    assert c[3].q_start is seeds[1].q and c[3].f_c0 is None
    np.testing.assert_array_equal(_capacity(c[3].terms)[0].K_a, np.diag([2.0, 3.0]))
    assert [r["config_stuck"] for r in res.rounds] == [True, False, True, False]
    assert res.config is c[1].result


def test_no_seed_left_ends_the_rounds_with_the_best_one(monkeypatch):
    """With one more seed only, round 3 finds none: the rounds stop and the best of rounds 0-2
    is returned with its reason; the seeding's time goes to ``ik``."""
    rounds = [(True, 5.0, 1.0), (True, 7.0, 1.0), (True, 4.0, 1.0)]
    res, calls, timings, _, seeds, _ = _run(monkeypatch, rounds, n_seeds=1, restoration_rounds=4)
    assert isinstance(res, restoration.StagesResult)
    assert len(calls["config"]) == 3 and calls["config"][2].q_start is seeds[0].q
    assert res.config is calls["config"][2].result and res.infeasibility == ("reason of", res.config)
    assert [r["round"] for r in res.rounds] == [0, 1, 2]
    assert timings["ik"] == 1.0 + 2 * SEED_S        # one seed and the exhausted call


def test_the_first_round_that_fits_ends_the_rounds_without_a_reason(monkeypatch):
    """A valid configuration whose K_a fits (violation 0 <= FEASIBLE_TOL) is a plan: no more
    rounds, no _stuck test for it, no reason; a fitting K_a of an invalid configuration is not."""
    rounds = [(False, 0.0, 1.0), (True, 0.0, 7.0), (True, 0.0, 0.0)]
    res, calls, _, _, _, _ = _run(monkeypatch, rounds)
    assert len(calls["config"]) == 2 and len(calls["stuck"]) == 1 and calls["reason"] == []
    assert res.config is calls["config"][1].result and res.infeasibility is None
    assert res.rounds == (_record(0, 10, 20, False, 0.0, False), _record(1, 11, 21, True, 0.0))


def test_a_tie_keeps_the_earlier_round(monkeypatch):
    """Equal keys (valid, fits, violation, cost): the earlier round stays the best (strict <),
    so the next seed's penalty uses round 0's K_a."""
    rounds = [(True, 3.0, 1.0), (True, 3.0, 1.0), (True, 3.0, 1.0)]
    res, calls, _, _, _, _ = _run(monkeypatch, rounds)
    assert res.config is calls["config"][0].result and res.stiffness is calls["stiffness"][0].result
    np.testing.assert_array_equal(_capacity(calls["config"][2].terms)[0].K_a, np.diag([1.0, 2.0]))


@pytest.mark.parametrize("w_posture", [0.0, 0.5, 3.0])
def test_the_posture_term_only_with_a_positive_weight(monkeypatch, w_posture):
    """``solver.weights.posture = 0`` adds no posture term; any positive weight (also < 1)
    adds ``w |q - q_start|^2`` with exactly that weight; without ``capacity_in_round0`` round
    0 carries no capacity penalty."""
    _, calls, _, ik, _, _ = _run(monkeypatch, [(True, 5.0, 1.0), (True, 6.0, 1.0)], w_posture=w_posture)
    c = calls["config"]
    if w_posture == 0.0:
        assert c[0].terms == () and [type(t) for t in c[1].terms] == [CapacityPenalty]
    else:
        assert [type(t) for t in c[0].terms] == [PostureTerm]
        np.testing.assert_array_equal(c[0].terms[0].q_ref, ik.q)
        assert c[0].terms[0].weight == w_posture and c[1].terms[1].weight == w_posture


@pytest.mark.parametrize("warm, warm_step, scale", [(True, None, 1.0), (False, 0.25, 1.0), (True, 0.5, 0.5)])
def test_the_warm_step_scales_round_0_of_a_warm_start_only(monkeypatch, warm, warm_step, scale):
    """``warm_step`` (default 1: the cold steps) scales round 0's initial steps only when the
    IK ran from a warm start; later rounds always take the cold steps."""
    _, calls, _, _, _, _ = _run(monkeypatch, [(True, 5.0, 1.0), (True, 6.0, 1.0)], warm=warm, warm_step=warm_step)
    assert [c.step_scale for c in calls["config"]] == [scale, 1.0]


def test_each_stage_adds_its_own_time_to_the_timings(monkeypatch):
    """``timings`` is updated in place: ``config`` += the (3.33) times, ``stiffness`` += the
    (3.34) times, ``ik`` += the time of asking for the next seeds (clock moved only by them)."""
    rounds = [(True, 5.0, 1.0), (True, 6.0, 1.0), (True, 7.0, 1.0), (True, 8.0, 1.0)]
    timings = {"ik": 1.0, "config": 2.0, "stiffness": 3.0}
    _, _, out, _, _, _ = _run(monkeypatch, rounds, timings=timings)
    assert out is timings
    assert timings == {"ik": 1.0 + 2 * SEED_S, "config": 2.0 + 4 * CONFIG_S, "stiffness": 3.0 + 4 * STIFF_S}


def test_the_progress_lines_and_the_evaluation_log_of_each_round(monkeypatch, records):
    """The stage lines shown by default (level PROGRESS = 25) and the per-evaluation lines of
    ``-v`` (INFO) that the stages' progress callbacks write, verbatim."""
    rounds = [(False, 5.0, 2.5), (True, 0.0, 1234.5678)]
    _, calls, _, _, _, _ = _run(monkeypatch, rounds)
    assert _messages(records, 25) == [
        "config (round 0): status 0, 10 evaluations, cost 2.5, equality residual 2.5e-01, inequality 7.5e-01",
        "stiffness (round 0): 20 evaluations, violation 5.00e+00",
        "config (round 1): status 1, 11 evaluations, cost 1235, equality residual 0.0e+00, inequality 0.0e+00",
        "stiffness (round 1): 21 evaluations, violation 0.00e+00",
    ]
    records.clear()
    for k in range(2):
        calls["config"][k].progress(7, 0.123456, 0.00125)
        calls["stiffness"][k].progress(12, 3.0, 0.0)
    assert _messages(records, logging.INFO) == [
        "config: 7 evaluations, cost 0.1235, constraint violation 1.25e-03",
        "stiffness: 12 evaluations, cost 3, constraint violation 0.00e+00",
    ] * 2


def test_log_evaluations_writes_one_info_line():
    """:func:`_log_evaluations` of a stage: one INFO line ``<stage>: <n> evaluations, cost
    <%.4g>, constraint violation <%.2e>``."""
    logger = logging.getLogger("wrenchplan")
    got = []

    class Keep(logging.Handler):
        def emit(self, record):
            got.append(record)

    h, level = Keep(), logger.level
    logger.addHandler(h)
    logger.setLevel(logging.INFO)
    try:
        restoration._log_evaluations("stiffness")(1500, 98765.4321, 2.5e-9)
    finally:
        logger.removeHandler(h)
        logger.setLevel(level)
    assert [(r.levelno, r.getMessage()) for r in got] == [
        (logging.INFO, "stiffness: 1500 evaluations, cost 9.877e+04, constraint violation 2.50e-09")]


def test_a_bound_infeasible_task_skips_the_rounds(monkeypatch, records):
    """When the tool-joint bound proves the task infeasible, no (3.33)/(3.34) runs: the result
    is :func:`_bound_only`'s for the IK state and the bound's reason, the progress line names
    the reason, and ``timings['config']`` gets the time of the bound and the shortcut."""
    why = Infeasibility("tool-joint bound", "wrist must hold 14 N m", "j7", 3, -2.0, "N m")
    bound = SimpleNamespace(infeasibility=lambda: why)
    sentinel = object()
    res, calls, timings, ik, _, task = _run(monkeypatch, [(True, 5.0, 1.0)], bound=bound, bound_only=sentinel)
    assert res is sentinel and calls["config"] == [] and calls["stiffness"] == []
    assert calls["bound_only"] == [(MODEL, task, ik, why)]
    assert timings == {"ik": 1.0, "config": 2.0 + BOUND_S + 0.25, "stiffness": 3.0}
    assert _messages(records, 25) == ["infeasible by the tool-joint bound: wrist must hold 14 N m"]


def test_a_bound_that_holds_lets_the_rounds_run(monkeypatch):
    """A bound without a negative slack (``infeasibility() is None``) changes nothing."""
    bound = SimpleNamespace(infeasibility=lambda: None)
    res, calls, timings, _, _, _ = _run(monkeypatch, [(True, 0.0, 1.0)], bound=bound)
    assert calls["bound_only"] == [] and res.config is calls["config"][0].result and res.infeasibility is None
    assert timings["config"] == 2.0 + CONFIG_S


# -- _stuck -------------------------------------------------------------------------------------

class _FitTest:
    """A term with a scripted fit test that records what it was asked about."""

    has_fit_test = True

    def __init__(self, fits):
        self.answer, self.asked = fits, []

    def value(self, problem, ev):
        return 0.0

    def fits(self, problem, ev):
        self.asked.append((problem, ev.q.copy(), ev.f_c.copy()))
        return self.answer


@pytest.fixture(scope="module")
def tiny_task():
    return read_task(TINY_TASK)


def _tiny_config(q=None, f_c=None, tau_a=None, eq=0.0, ineq=-0.5, cost=1.0):
    q = np.array(TINY_STATE["q"]) if q is None else q
    f_c = np.array(TINY_STATE["f_c"]) if f_c is None else f_c
    tau_a = np.array(TINY_STATE["tau_a"]) if tau_a is None else tau_a
    return ConfigResult(q, f_c, tau_a, CobylaResult(q, cost, max(ineq, 0.0), 5, "done"), eq, ineq, cost)


@pytest.mark.parametrize("answers, stuck", [((True,), False), ((False,), True), ((True, False), True),
                                            ((True, True), False)])
def test_stuck_means_a_vertex_misfits_at_the_penalty_s_own_gain(tiny, tiny_task, answers, stuck):
    """:func:`_stuck` asks every fit test (capacity penalty) at the round's end state ``(q, f_c)``:
    stuck when any of them fails."""
    tests = [_FitTest(a) for a in answers]
    config = _tiny_config(q=np.array([0.01, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]), f_c=np.array([-12.0, 1.0, 0.5]))
    terms = (PostureTerm(np.zeros(7)),) + tuple(tests)
    assert restoration._stuck(tiny, tiny_task, config, terms) is stuck
    asked = [a for t in tests for a in t.asked]
    assert asked, "the fit test was not asked"
    for problem, q, f_c in asked:
        assert isinstance(problem, ConfigProblem) and problem.task is tiny_task
        np.testing.assert_allclose(q, config.q, atol=1e-15)
        np.testing.assert_allclose(f_c, config.f_c, atol=1e-13)


def test_without_a_fit_test_a_round_is_never_stuck(tiny, tiny_task):
    """No capacity penalty among the terms (round 0 of the thesis's plain (3.33), or the
    posture term only): nothing to be stuck on."""
    config = _tiny_config()
    assert restoration._stuck(tiny, tiny_task, config, ()) is False
    assert restoration._stuck(tiny, tiny_task, config, (PostureTerm(np.zeros(7), 2.0),)) is False


def test_stuck_with_the_real_capacity_penalty(tiny, tiny_task):
    """The real penalty at the tiny equilibrium: every vertex fits at the default gain (slack
    about 37 N on the contact), so not stuck; a contact force near the bilateral limit makes the
    vertices misfit, so stuck. Cross-checked with the penalty's own fit test."""
    K = np.eye(6) * 707.0
    assert restoration._stuck(tiny, tiny_task, _tiny_config(), (CapacityPenalty(K),)) is False
    far = _tiny_config(f_c=np.array([-49.0, 0.0, 0.0]))
    problem = ConfigProblem(tiny, tiny_task)
    ev = problem.evaluate(problem.pack(far.q, far.f_c))
    assert CapacityPenalty(K).fits(problem, ev) is False
    assert restoration._stuck(tiny, tiny_task, far, (CapacityPenalty(K),)) is True


# -- _search_reason ----------------------------------------------------------------------------

def _tau_with(k, value):
    tau = np.array(TINY_STATE["tau_a"])
    tau[k] = value
    return tau


def test_the_reason_of_an_invalid_configuration_at_exactly_10_times_the_limit(tiny, tiny_task):
    """No valid configuration, its worst nominal torque exactly 10 times its limit (r_x: 1000 N
    against +/- 100 N): the reason names the joint and the ratio; its slack is minus the larger
    of the two residuals."""
    config = _tiny_config(tau_a=_tau_with(3, 1000.0), eq=0.002, ineq=9.5)
    stiff = StiffnessResult(np.eye(6), CobylaResult(np.ones(6), 1.0, 0.0, 1, "x"), 0.0, 1)
    why = restoration._search_reason(tiny, tiny_task, config, stiff)
    assert why == Infeasibility(
        "search", "no configuration meets the pose, contact and nominal torque limits (equality residual 0.002, "
        "inequality 9.5); the best one needs 1e+03 at r_x, 10 times its torque limit", "r_x", None, -9.5, "")


def test_the_reason_of_an_invalid_configuration_below_the_overload(tiny, tiny_task):
    """Just below 10 times the limit (l_y: -999 N, ratio 9.99) the reason names no joint; the
    equality residual (0.75) larger than the inequality (0.5) gives the slack."""
    config = _tiny_config(tau_a=_tau_with(1, -999.0), eq=0.75, ineq=0.5)
    stiff = StiffnessResult(np.eye(6), CobylaResult(np.ones(6), 1.0, 0.0, 1, "x"), 0.0, 1)
    why = restoration._search_reason(tiny, tiny_task, config, stiff)
    assert why == Infeasibility(
        "search", "no configuration meets the pose, contact and nominal torque limits (equality residual 0.75, "
        "inequality 0.5)", None, None, -0.75, "")
    # a prismatic robot over its limits by 20 times (l_z: -2000 N): the force is named
    config = _tiny_config(tau_a=_tau_with(2, -2000.0), eq=0.0, ineq=0.125)
    why = restoration._search_reason(tiny, tiny_task, config, stiff)
    assert why.message.endswith("; the best one needs -2e+03 at l_z, 20 times its torque limit")
    assert why.joint == "l_z" and why.slack == -0.125


class _FakeStiffnessProblem:
    """Records its arguments; ``check`` returns the scripted binding (vertex, constraint)."""

    made = []

    def __init__(self, model, task, q, tau_a, f_c, full=False):
        self.args = (model, task, q, tau_a, f_c, full)
        _FakeStiffnessProblem.made.append(self)

    def x_of(self, K_a):
        self.K_a = K_a
        return np.diag(K_a) * 0.5

    def check(self, x):
        self.x = x
        return None, SimpleNamespace(binding=self.binding)


def _fake(monkeypatch, binding=None, error=None):
    _FakeStiffnessProblem.made = []

    def make(*args, **kw):
        if error is not None:
            raise NumericalError(error)
        p = _FakeStiffnessProblem(*args, **kw)
        p.binding = binding
        return p

    monkeypatch.setattr(restoration, "StiffnessProblem", make)


def test_every_vertex_fits_at_a_zero_binding_slack(monkeypatch, tiny, tiny_task):
    """A binding slack of exactly 0 counts as a fit (slack >= 0): the reason is the stiffness
    constraints (deflection, stability margin); the problem is built at the best state with the
    task's K_a form (full here) and checked at the best K_a."""
    _fake(monkeypatch, {"slack": 0.0, "unit": "N", "constraint": "f_c[fx] lower", "vertex": 4})
    task = replace(tiny_task, solver=replace(tiny_task.solver, K_a_full=True))
    config = _tiny_config()
    K_a = np.diag([4.0, 2.0, 2.0, 2.0, 2.0, 2.0])
    stiff = StiffnessResult(K_a, CobylaResult(np.ones(6), 1.0, 0.03125, 1, "x"), 0.03125, 1)
    why = restoration._search_reason(tiny, task, config, stiff)
    assert why == Infeasibility(
        "search", "every vertex fits at the best K_a (min slack 0 N), but the stiffness constraints (deflection, "
        "stability margin) stay violated by 0.0312 (scaled)", "f_c[fx] lower", 4, 0.0, "N")
    (p,) = _FakeStiffnessProblem.made
    assert p.args[0] is tiny and p.args[1] is task and p.args[5] is True
    assert p.args[2] is config.q and p.args[3] is config.tau_a and p.args[4] is config.f_c
    assert p.K_a is K_a
    np.testing.assert_array_equal(p.x, [2.0, 1.0, 1.0, 1.0, 1.0, 1.0])


def test_a_positive_binding_slack_below_one_still_fits(monkeypatch, tiny, tiny_task):
    """Slack 0.5 N m >= 0: every vertex fits (the threshold is 0, not 1)."""
    _fake(monkeypatch, {"slack": 0.5, "unit": "N m", "constraint": "j2 upper", "vertex": 1})
    stiff = StiffnessResult(np.eye(6), CobylaResult(np.ones(6), 1.0, 2.0, 1, "x"), 2.0, 1)
    why = restoration._search_reason(tiny, tiny_task, _tiny_config(), stiff)
    assert why.message == ("every vertex fits at the best K_a (min slack 0.5 N m), but the stiffness constraints "
                           "(deflection, stability margin) stay violated by 2 (scaled)")
    assert (why.joint, why.vertex, why.slack, why.unit) == ("j2 upper", 1, 0.5, "N m")
    assert _FakeStiffnessProblem.made[0].args[5] is False


def test_a_negative_binding_slack_names_the_vertex_and_constraint(monkeypatch, tiny, tiny_task):
    """Slack < 0: no K_a found; the reason names the binding constraint, vertex, slack and the
    scaled violation against FEASIBLE_TOL = 1e-8."""
    _fake(monkeypatch, {"slack": -1.25, "unit": "N m", "constraint": "r_x lower", "vertex": 6})
    stiff = StiffnessResult(np.eye(6), CobylaResult(np.ones(6), 1.0, 0.0125, 1, "x"), 0.0125, 1)
    why = restoration._search_reason(tiny, tiny_task, _tiny_config(), stiff)
    assert why == Infeasibility(
        "search", "no K_a found: at the best configuration and K_a, r_x lower at vertex 6 has slack -1.25 N m "
        "(scaled violation 0.0125 > 1e-08)", "r_x lower", 6, -1.25, "N m")


def test_a_singular_stiffness_is_its_own_reason(monkeypatch, tiny, tiny_task):
    """The best state's (3.34) cannot even be built (singular ``Kbar``): the reason says so,
    with no joint, no vertex, slack -inf and no unit."""
    _fake(monkeypatch, error="Kbar is singular")
    stiff = StiffnessResult(np.eye(6), CobylaResult(np.ones(6), 1.0, 1.0, 1, "x"), 1.0, 1)
    why = restoration._search_reason(tiny, tiny_task, _tiny_config(), stiff)
    assert why == Infeasibility("search", "the best state's stiffness is singular: Kbar is singular", None, None,
                                -np.inf, "")


def test_the_reason_at_a_real_state(tiny, tiny_task):
    """Unfaked, at the tiny equilibrium with a valid configuration: the reason's binding is the
    one of (3.34)'s own check at the given K_a (every vertex fits there, slack > 0)."""
    K_a = np.diag(TINY_STATE["K_a"])
    config = _tiny_config()
    stiff = StiffnessResult(K_a, CobylaResult(np.ones(6), 1.0, 0.5, 1, "x"), 0.5, 1)
    why = restoration._search_reason(tiny, tiny_task, config, stiff)
    sp = StiffnessProblem(tiny, tiny_task, config.q, config.tau_a, config.f_c)
    _, chk = sp.check(np.diag(K_a) / tiny.tau_lim)
    b = chk.binding
    assert b["slack"] > 0 and why.kind == "search"
    assert (why.joint, why.vertex, why.slack, why.unit) == (b["constraint"], b["vertex"], b["slack"], b["unit"])
    assert why.message == (f"every vertex fits at the best K_a (min slack {b['slack']:.3g} {b['unit']}), but the "
                           "stiffness constraints (deflection, stability margin) stay violated by 0.5 (scaled)")


# -- _bound_only --------------------------------------------------------------------------------

WHY = Infeasibility("tool-joint bound", "r_z must hold 200 N", "r_z", 2, -100.0, "N")


def _hand_cost(tau_a, f_c, force_scale):
    """(3.33a) by hand for the tiny robot (prismatic: K_geo = 0): w_tau = w_fc = 1, limits 100 N."""
    return sum((t / 100.0) ** 2 for t in tau_a) + sum((f / force_scale) ** 2 for f in f_c)


def test_bound_only_reports_the_ik_state_on_the_manifold_with_the_default_gain(tiny, tiny_task):
    """At the tiny equilibrium (q = 0 meets the equalities already) the shortcut returns that
    state unchanged: f_c = (-10, 0, 0), tau_a = (-10, 0, m g, 10, 0, m g); the skipped (3.33)
    run carries z = (q, f_c/s), the hand cost, and the violation max(ineq, 0) = 0 for the
    problem's own max inequality -0.8; the skipped (3.34) run the default gain sqrt(100 * 5000)
    per joint (x = K_a/tau_lim = 7.07), cost 1 (the reference cost), violation 0; no evaluations."""
    ik = SimpleNamespace(q=np.zeros(7))
    st = restoration._bound_only(tiny, tiny_task, ik, WHY)
    c, s = st.config, st.stiffness
    assert st.infeasibility is WHY
    s_f = tiny_task.contact.force_scale
    np.testing.assert_allclose(c.q, np.zeros(7), atol=1e-12)
    np.testing.assert_allclose(c.f_c, [-10.0, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(c.tau_a, [-10.0, 0.0, G_Z, 10.0, 0.0, G_Z], atol=1e-9)
    assert c.cost == pytest.approx(_hand_cost(c.tau_a, c.f_c, s_f), rel=1e-12)
    assert c.cost == pytest.approx(0.064811805, rel=1e-9)
    problem = ConfigProblem(tiny, tiny_task)
    z = problem.pack(c.q, c.f_c)
    ineq = problem.inequalities(z)
    assert c.inequality_violation == pytest.approx(float(ineq.max()), abs=1e-12)
    assert c.inequality_violation == pytest.approx(-0.8, abs=1e-12)
    assert c.equality_residual == pytest.approx(float(np.abs(problem.equalities(z)).max()), abs=1e-12)
    assert c.equality_residual < 1e-9 and c.success
    assert isinstance(c.cobyla, CobylaResult)
    np.testing.assert_allclose(c.cobyla.x, np.concatenate([np.zeros(7), [-10.0 / s_f, 0.0, 0.0]]), atol=1e-12)
    assert c.cobyla.cost == c.cost and c.cobyla.max_violation == 0.0
    assert c.cobyla.evaluations == 0 and c.cobyla.status == SKIPPED
    K0 = np.sqrt(100.0 * 5000.0)
    np.testing.assert_allclose(s.K_a, np.eye(6) * K0, rtol=1e-15)
    np.testing.assert_allclose(s.cobyla.x, np.full(6, K0 / 100.0), rtol=1e-15)
    sp = StiffnessProblem(tiny, tiny_task, c.q, c.tau_a, c.f_c)
    assert float(np.max(sp.inequalities(sp.default_x()))) < 0.0
    assert s.max_violation == 0.0 and s.cobyla.max_violation == 0.0 and s.success
    assert s.cobyla.cost == pytest.approx(1.0, rel=1e-12)
    assert s.evaluations == 0 and s.cobyla.evaluations == 0 and s.cobyla.status == SKIPPED
    assert st.rounds == ({"round": 0, "config_evaluations": 0, "stiffness_evaluations": 0, "config_valid": True,
                          "stiffness_violation": 0.0, "skipped": "tool-joint bound"},)


def test_bound_only_off_the_manifold_is_polished_and_reports_its_violations(tiny, tiny_task):
    """From q off the equalities the state is first projected onto them (equality residual
    below the polish's 1e-7); there the contact force exceeds W_c, so (3.33)'s violation is
    the positive max inequality itself and the configuration is not valid; (3.34) at the
    default gain is violated by exactly its own max inequality."""
    st = restoration._bound_only(tiny, tiny_task, SimpleNamespace(q=np.full(7, 0.05)), WHY)
    c, s = st.config, st.stiffness
    problem = ConfigProblem(tiny, tiny_task)
    z = problem.pack(c.q, c.f_c)
    assert float(np.abs(problem.equalities(z)).max()) < 1e-7
    np.testing.assert_allclose(c.cobyla.x, z, atol=1e-12)
    ineq = float(problem.inequalities(z).max())
    assert ineq > 1e-6 and c.inequality_violation == pytest.approx(ineq, abs=1e-12)
    assert c.cobyla.max_violation == pytest.approx(ineq, abs=1e-12) and not c.success
    assert c.cost == pytest.approx(problem.cost(z), rel=1e-12)
    assert c.cost == pytest.approx(_hand_cost(c.tau_a, c.f_c, tiny_task.contact.force_scale), rel=1e-9)
    sp = StiffnessProblem(tiny, tiny_task, c.q, c.tau_a, c.f_c)
    v = float(np.max(sp.inequalities(sp.default_x())))
    assert v > 0 and s.max_violation == pytest.approx(v, rel=1e-12) and s.cobyla.max_violation == s.max_violation
    assert st.rounds[0]["config_valid"] is False and st.rounds[0]["stiffness_violation"] == s.max_violation


def test_bound_only_with_a_full_K_a_reports_the_upper_triangle(tiny, tiny_task):
    """``solver.K_a_full``: (3.34)'s variable is the upper triangle of K_a / sqrt(tau_lim_i
    tau_lim_j), 21 entries for 6 joints, the default gain on its diagonal positions."""
    task = replace(tiny_task, solver=replace(tiny_task.solver, K_a_full=True))
    st = restoration._bound_only(tiny, task, SimpleNamespace(q=np.zeros(7)), WHY)
    expect = []
    for i in range(6):
        for j in range(i, 6):
            expect.append(np.sqrt(100.0 * 5000.0) / 100.0 if i == j else 0.0)
    np.testing.assert_allclose(st.stiffness.cobyla.x, expect, rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(st.stiffness.K_a, np.eye(6) * np.sqrt(100.0 * 5000.0), rtol=1e-15)


def test_bound_only_with_a_singular_stiffness(monkeypatch, tiny, tiny_task):
    """When (3.34) cannot be built at the state (NumericalError), the skipped run carries the
    default gain's diagonal, an infinite cost and an infinite violation."""
    def singular(*args, **kw):
        raise NumericalError("Kbar singular")

    monkeypatch.setattr(restoration, "StiffnessProblem", singular)
    st = restoration._bound_only(tiny, tiny_task, SimpleNamespace(q=np.zeros(7)), WHY)
    s = st.stiffness
    K0 = np.sqrt(100.0 * 5000.0)
    np.testing.assert_array_equal(s.cobyla.x, np.full(6, K0))
    assert s.cobyla.cost == np.inf and s.cobyla.max_violation == np.inf and s.max_violation == np.inf
    assert s.evaluations == 0 and s.cobyla.status == SKIPPED and not s.success
    assert st.rounds[0]["stiffness_violation"] == np.inf and st.config.success


def test_skipped_is_a_cobyla_record_of_no_evaluation():
    """:func:`_skipped`: the given point, cost and violation as floats, 0 evaluations and the
    status that names the bound."""
    r = restoration._skipped([1, 2], np.float32(0.5), 2)
    assert isinstance(r, CobylaResult)
    np.testing.assert_array_equal(r.x, [1, 2])
    assert isinstance(r.x, np.ndarray) and type(r.cost) is float and type(r.max_violation) is float
    assert (r.cost, r.max_violation, r.evaluations, r.status) == (0.5, 2.0, 0, SKIPPED)
