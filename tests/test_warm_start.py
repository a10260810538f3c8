"""A map point's solve: the warm start (a neighbour's ``q*``) begins (3.33) with the smaller
initial steps of :data:`~wrenchplan.solve.config_opt.WARM_STEP_SCALE` (``warm_step``) in round 0
only, a cold solve is untouched (the same as before the change), and ``unoptimized=False`` (a point that keeps no plan) gives the same
optimised plan without the unoptimised state."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import wrenchplan.solve.restoration as restoration
import wrenchplan.solve.seeding as seeding
from wrenchplan.solve.algorithm import solve_task
from wrenchplan.api import write_solution
from wrenchplan.solve.config_opt import WARM_STEP_SCALE
from wrenchplan.io.task_file import read_task
from wrenchplan.solve.seeding import ik_solutions
from conftest import TINY_TASK


@pytest.fixture(scope="module")
def cold(tiny):
    task = read_task(TINY_TASK)
    return task, solve_task(task, tiny, fork=False)


def _same_plan(a, b):
    for field in ("q", "tau_a", "f_c", "K_a"):
        assert np.array_equal(getattr(a.optimized.state, field), getattr(b.optimized.state, field))
    assert a.verdict.to_dict() == b.verdict.to_dict()


def test_only_a_converged_warm_seed_is_marked_warm(tiny, cold, monkeypatch):
    task, plan = cold
    first, second = list(ik_solutions(tiny, task, warm_start=plan.config.q))[:2]
    assert first.warm and not second.warm
    assert not next(ik_solutions(tiny, task)).warm
    real, calls = seeding.solve_pmi_ik, []

    def warm_seed_fails(*args, **kwargs):
        res = real(*args, **kwargs)
        calls.append(res)
        return replace(res, success=False) if len(calls) == 1 else res

    monkeypatch.setattr(seeding, "solve_pmi_ik", warm_seed_fails)
    got = next(ik_solutions(tiny, task, warm_start=plan.config.q))
    assert len(calls) == 2 and not got.warm  # the mid-range seed's run, a cold start


def test_the_cold_path_is_that_of_before_the_warm_steps(cold):
    """The tiny task's cold plan as commit e3e03e1 (before this change) solved it
    (tests/data/tiny_cold_plan.json): the same evaluation counts, the same plan."""
    ref = json.loads((Path(__file__).parent / "data" / "tiny_cold_plan.json").read_text())
    _, plan = cold
    assert plan.evaluations == ref["evaluations"]
    for got, key in ((plan.config.q, "q"), (plan.config.tau_a, "tau_a"), (plan.config.f_c, "f_c"),
                     (np.diag(plan.stiffness.K_a), "K_a_diag")):
        np.testing.assert_allclose(got, [float.fromhex(x) for x in ref[key]], rtol=1e-9, atol=1e-12)
    assert plan.verdict.min_slack == pytest.approx(float.fromhex(ref["min_slack"]), rel=1e-9)


def test_warm_step_scales_round_0_of_a_warm_start_only(tiny, cold, monkeypatch):
    task, plan = cold
    calls = []
    real_config, real_stiffness = restoration.solve_configuration, restoration.solve_stiffness

    def spy(*args, step_scale=1.0, **kwargs):
        calls.append(step_scale)
        return real_config(*args, step_scale=step_scale, **kwargs)

    def round_0_fails(*args, **kwargs):  # so that a restoration round follows
        res = real_stiffness(*args, **kwargs)
        return replace(res, max_violation=1.0) if len(calls) == 1 else res

    monkeypatch.setattr(restoration, "solve_configuration", spy)
    again = solve_task(task, tiny, fork=False, unoptimized=False, warm_step=WARM_STEP_SCALE)
    assert calls and set(calls) == {1.0}  # a cold start: the scale does not apply
    _same_plan(again, plan)
    calls.clear()
    solve_task(task, tiny, warm_start=plan.config.q, fork=False, unoptimized=False)
    assert calls == [1.0]  # a warm start with the default warm_step (api.solve's)
    calls.clear()
    monkeypatch.setattr(restoration, "solve_stiffness", round_0_fails)
    warm = solve_task(task, tiny, warm_start=plan.config.q, fork=False, unoptimized=False, warm_step=WARM_STEP_SCALE)
    assert len(calls) >= 2 and calls[0] == WARM_STEP_SCALE and set(calls[1:]) == {1.0}
    assert warm.ik.warm and len(warm.rounds) == len(calls)


def test_step_scale_shrinks_cobylas_first_moves(tiny, cold, monkeypatch):
    """COBYLA's first simplex steps are the initial steps: every point of its first
    ``dim + 1`` evaluations lies within ``step_scale`` times the cold steps of the start."""
    import wrenchplan.solve.config_opt as config_opt
    from wrenchplan.solve.config_problem import ConfigProblem

    task, plan = cold
    seen = []
    real = ConfigProblem.evaluate

    def record(self, z):
        seen.append(np.array(z, dtype=float))
        return real(self, z)

    monkeypatch.setattr(ConfigProblem, "evaluate", record)
    spans = {}
    for scale in (1.0, WARM_STEP_SCALE):
        seen.clear()
        config_opt.solve_configuration(tiny, task, plan.config.q, step_scale=scale)
        z0 = seen[0]
        first = np.array(seen[1:2 + len(z0)])
        spans[scale] = np.abs(first - z0).max()
    assert spans[WARM_STEP_SCALE] < 0.5 * spans[1.0]


def test_without_the_unoptimized_state_the_plan_is_the_same(tiny, cold, tmp_path):
    task, plan = cold
    lean = solve_task(task, tiny, fork=False, unoptimized=False)
    _same_plan(lean, plan)
    assert lean.unoptimized is None and "unoptimized" not in lean.timings
    assert plan.unoptimized is not None and plan.timings["unoptimized"] > 0.0
    with pytest.raises(ValueError, match="unoptimized=False"):
        write_solution(lean, tmp_path / "out")
    assert not (tmp_path / "out").exists()
