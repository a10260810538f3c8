"""A map point's solve: the warm start (a neighbour's ``q*``) begins (3.33) with the smaller
initial steps of :data:`~wrenchplan.config_opt.WARM_STEP_SCALE` in round 0 only, a cold solve
is untouched, and ``unoptimized=False`` (a point that keeps no plan) gives the same
optimised plan without the unoptimised state."""

from __future__ import annotations

import numpy as np
import pytest

import wrenchplan.restoration as restoration
from wrenchplan.algorithm import solve_task
from wrenchplan.api import write_solution
from wrenchplan.config_opt import WARM_STEP_SCALE
from wrenchplan.io.task_file import read_task
from wrenchplan.seeding import ik_solutions
from conftest import TINY_TASK


@pytest.fixture(scope="module")
def cold(tiny):
    task = read_task(TINY_TASK)
    return task, solve_task(task, tiny, fork=False)


def _same_plan(a, b):
    for field in ("q", "tau_a", "f_c", "K_a"):
        assert np.array_equal(getattr(a.optimized.state, field), getattr(b.optimized.state, field))
    assert a.verdict.to_dict() == b.verdict.to_dict()


def test_only_a_converged_warm_seed_is_marked_warm(tiny, cold):
    task, plan = cold
    first, second = list(ik_solutions(tiny, task, warm_start=plan.config.q))[:2]
    assert first.warm and not second.warm
    assert not next(ik_solutions(tiny, task)).warm


def test_warm_start_scales_the_first_rounds_steps_only(tiny, cold, monkeypatch):
    task, plan = cold
    calls = []
    real = restoration.solve_configuration

    def spy(*args, step_scale=1.0, **kwargs):
        calls.append(step_scale)
        return real(*args, step_scale=step_scale, **kwargs)

    monkeypatch.setattr(restoration, "solve_configuration", spy)
    again = solve_task(task, tiny, fork=False, unoptimized=False)
    assert calls and set(calls) == {1.0}
    _same_plan(again, plan)  # the cold path is the same to the bit
    calls.clear()
    warm = solve_task(task, tiny, warm_start=plan.config.q, fork=False, unoptimized=False)
    assert calls[0] == WARM_STEP_SCALE and set(calls[1:]) <= {1.0}
    assert warm.ik.warm and warm.verdict.accepted == plan.verdict.accepted


def test_step_scale_shrinks_cobylas_first_moves(tiny, cold, monkeypatch):
    """COBYLA's first simplex steps are the initial steps: every point of its first
    ``dim + 1`` evaluations lies within ``step_scale`` times the cold steps of the start."""
    import wrenchplan.config_opt as config_opt
    from wrenchplan.config_problem import ConfigProblem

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
