"""`wrenchplan solve` on the tiny robot: determinism, infeasible results, bad input, Ctrl-C."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from wrenchplan.cli.main import cli
from wrenchplan.solve.ik import IKTarget, solve_pmi_ik

ROOT = Path(__file__).resolve().parents[1]
TINY_TASK = ROOT / "tests" / "data" / "tiny_task.yaml"


def write_task(tmp_path: Path, edit, name="task.yaml") -> Path:
    doc = yaml.safe_load(TINY_TASK.read_text())
    doc["robot"] = str(ROOT / "robots" / "tiny.yaml")
    edit(doc)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc))
    return path


def run(*args):
    return CliRunner().invoke(cli, ["-q", *map(str, args)])


def strip_volatile(sol: dict) -> dict:
    sol = dict(sol)
    sol.pop("timings")
    sol["unoptimized"] = dict(sol["unoptimized"])
    return sol


def test_solve_is_deterministic(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    assert run("solve", TINY_TASK, "--out", a).exit_code == 0
    assert run("solve", TINY_TASK, "--out", b).exit_code == 0
    sa = json.loads((a / "solution.json").read_text())
    sb = json.loads((b / "solution.json").read_text())
    assert strip_volatile(sa) == strip_volatile(sb)


def test_solve_json_summary_and_equilibrium(tmp_path):
    res = run("solve", TINY_TASK, "--out", tmp_path / "o", "--json")
    assert res.exit_code == 0, res.output
    summary = json.loads(res.output)
    assert summary["feasible"] and summary["min_slack"] >= 0
    sol = json.loads((tmp_path / "o" / "solution.json").read_text())
    # tiny robot: the flexible row of (E) says k_f q_f + f_c,x + f_e,x = 0 (no gravity along x)
    assert abs(2000.0 * sol["q_f"][0] + sol["f_c"][0] + sol["f_e_nominal"][0]) < 1e-6


def test_infeasible_task_is_a_result_not_a_crash(tmp_path):
    # a box of +/-150 N cannot fit inside the 100 N joint force limits of the tiny arm
    task = write_task(tmp_path, lambda d: d["wrench_set"].update(half_widths=[150.0, 150.0, 150.0]))
    res = run("solve", task, "--out", tmp_path / "o")
    assert res.exit_code == 1, res.output
    sol = json.loads((tmp_path / "o" / "solution.json").read_text())
    assert sol["verdict"]["status"] == "infeasible" and sol["min_slack"] < 0
    assert sol["binding"]["kind"] == "torque" and "INFEASIBLE" in res.output


def test_pmi_ik_reaches_reachable_targets(tiny):
    """The PMI simulation comes to rest on both targets (3.38), within the tolerance."""
    targets = [IKTarget(tiny.task_frame, np.array([0.3, 0.1, 0.6]), name="task"),
               IKTarget(tiny.support_frame, np.array([-0.25, -0.1, 0.4]), name="support")]
    res = solve_pmi_ik(tiny, targets, tiny.neutral(), tol=1e-7)
    assert res.success and res.residual < 1e-7
    from wrenchplan.model import RobotModel  # noqa: F401  (fixture type)
    assert np.allclose(tiny.placement(res.q, tiny.task_frame).translation, [0.3, 0.1, 0.6], atol=1e-6)
    # the base is not deflected when the arms alone can reach (minimum of q_f^T K_f q_f)
    assert abs(res.q[tiny.flex_idx][0]) < 1e-5


def test_pmi_ik_reports_out_of_reach(tiny):
    targets = [IKTarget(tiny.task_frame, np.array([3.0, 0.0, 0.5]), name="task")]
    res = solve_pmi_ik(tiny, targets, tiny.neutral(), max_steps=500)
    assert not res.success and res.errors["task"] > 2.0


@pytest.mark.parametrize(
    "edit, key, joint",
    [
        (lambda d: d["task"].update(position=[3.0, 0.0, 0.5]), "task.position", "r_x"),
        (lambda d: d["support"].update(point=[-3.0, 0.0, 0.5]), "support.point", "l_x"),
    ],
)
def test_an_unreachable_target_is_a_diagnosed_verdict_not_bad_input(tmp_path, edit, key, joint):
    task = write_task(tmp_path, edit)
    out = tmp_path / "o"
    res = run("solve", task, "--out", out)
    assert res.exit_code == 1 and "UNREACHABLE" in res.output and f"key '{key}'" in res.output, res.output
    assert f"needs {joint} at" in res.output  # the tiny robot's prismatic range is what stops it
    assert "Traceback" not in res.output and (out / "unreachable.json").is_file()


@pytest.mark.parametrize(
    "edit, key",
    [
        (lambda d: d["wrench_set"].update(nominal=[float("nan"), 0.0, 0.0]), "wrench_set.nominal"),
        (lambda d: d["wrench_set"].update(half_widths=[1.0, 1.0]), "wrench_set.half_widths"),
        (lambda d: d.update(solver={"max_evals": {"config": 0}}), "solver.max_evals.config"),
        (lambda d: d.update(solver={"max_evals": {"stiffness": -3}}), "solver.max_evals.stiffness"),
        (lambda d: d["task"].update(space="wrench"), "wrench_set.half_widths"),
        (lambda d: d.update(robot="nope.yaml"), "robot"),
    ],
)
def test_bad_task_input(tmp_path, edit, key):
    task = write_task(tmp_path, edit)
    out = tmp_path / "o"
    res = run("solve", task, "--out", out)
    assert res.exit_code == 2, res.output
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error:")
    assert str(task) in lines[0] or "nope.yaml" in lines[0]
    assert key in lines[0]
    assert "Traceback" not in res.output
    assert not out.exists()


def test_robot_spec_with_unknown_frame(tmp_path):
    spec = yaml.safe_load((ROOT / "robots" / "tiny.yaml").read_text())
    spec["urdf"] = str(ROOT / "robots" / "tiny.urdf")
    spec["task_frame"] = "no_such_tool"
    robot = tmp_path / "robot.yaml"
    robot.write_text(yaml.safe_dump(spec))
    task = write_task(tmp_path, lambda d: d.update(robot=str(robot)))
    res = run("solve", task, "--out", tmp_path / "o")
    assert res.exit_code == 2
    assert "task_frame" in res.output and "no_such_tool" in res.output and "r_tool" in res.output
    assert not (tmp_path / "o").exists()


def test_ctrl_c_leaves_no_output(tmp_path, monkeypatch):
    import wrenchplan.io.solution_file as sf

    def interrupted(*args, **kwargs):
        (args[1] / "partial.txt").write_text("half")
        raise KeyboardInterrupt

    monkeypatch.setattr(sf, "write_plan", interrupted)  # the API's write_solution calls it inside the atomic folder
    out = tmp_path / "o"
    res = run("solve", TINY_TASK, "--out", out)
    assert res.exit_code == 130
    assert not out.exists()
    assert not any(p.name.startswith(".o.tmp") for p in tmp_path.iterdir())


def test_refuses_to_overwrite(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    res = run("solve", TINY_TASK, "--out", out)
    assert res.exit_code == 2 and "--overwrite" in res.output
    assert (out / "keep.txt").read_text() == "mine"
