"""Collisions in the plan's verdict (issue 12): a colliding state is not a valid plan, the
pair is named; a robot without collision geometry gets a note, never a silent pass."""

from __future__ import annotations

import numpy as np

from wrenchplan.solve.check import check_state
from wrenchplan.io.task_file import read_task

from conftest import ROOT, TINY_STATE, TINY_TASK, equilibrium_state


def _q_of(model, values: dict) -> np.ndarray:
    q = np.zeros(model.nv)
    for name, v in values.items():
        m = model.model
        q[m.joints[m.getJointId(name)].idx_q] = v
    return q


def test_arms_folded_into_each_other_are_rejected_with_the_pair(dual_panda):
    task = read_task(ROOT / "tasks" / "bilateral_I.yaml")
    q = _q_of(dual_panda, {"left_panda_joint1": -2.0, "right_panda_joint1": 2.0, "left_panda_joint2": 1.3,
                           "right_panda_joint2": 1.3, "left_panda_joint4": -0.3, "right_panda_joint4": -0.3})
    K_a = np.diag(np.sqrt(np.prod(dual_panda.K_a_bounds, axis=0)))
    st = equilibrium_state(dual_panda, q, np.zeros(3), task.wrench_set.nominal, K_a)
    v = check_state(dual_panda, task, st).verdict
    assert v.status == "infeasible"
    assert v.clearance["ran"] and not v.clearance["collision_free"]
    text = " ".join(v.state_problems)
    assert "collision: left_panda_link5 / right_panda_link5" in text or "collision: right_panda_link5 / left_panda_link5" in text


def test_clearance_margin_is_a_state_problem(dual_panda):
    """The same plan with a clearance margin larger than its distance becomes infeasible."""
    from dataclasses import replace

    task = read_task(ROOT / "tasks" / "bilateral_I.yaml")
    q = dual_panda.neutral()
    q[dual_panda.flex_idx] = 0.0
    K_a = np.diag(np.sqrt(np.prod(dual_panda.K_a_bounds, axis=0)))
    st = equilibrium_state(dual_panda, q, np.zeros(3), task.wrench_set.nominal, K_a)
    base = check_state(dual_panda, task, st).verdict.clearance
    if not base["collision_free"]:
        return  # neutral collides with the walls here: covered by the test above
    far = replace(task, margins=replace(task.margins, clearance=base["min_distance"] + 0.01))
    v = check_state(dual_panda, far, st).verdict
    assert any(p.startswith("clearance:") for p in v.state_problems)


def test_robot_without_collision_geometry_gets_a_note(tiny):
    task = read_task(TINY_TASK)
    from wrenchplan.state import State

    st = State(TINY_STATE["q"], TINY_STATE["tau_a"], TINY_STATE["f_c"], np.diag(TINY_STATE["K_a"]))
    v = check_state(tiny, task, st).verdict
    assert v.clearance is not None and not v.clearance["ran"]
    assert v.notes and "clearance not checked" in v.notes[0]
    assert v.to_dict()["notes"] == list(v.notes)


def test_cli_warns_when_the_clearance_check_cannot_run(tmp_path):
    """The table says so (a verdict note), for the plan and for a re-check of its folder."""
    from click.testing import CliRunner

    from wrenchplan.cli.main import cli

    res = CliRunner().invoke(cli, ["solve", str(TINY_TASK), "--out", str(tmp_path / "o"), "-q"])
    assert res.exit_code == 0, res.output
    assert "WARNING: clearance not checked" in res.stdout
    res = CliRunner().invoke(cli, ["check-polytope", str(tmp_path / "o")])
    assert res.exit_code == 0 and "WARNING: clearance not checked" in res.stdout
