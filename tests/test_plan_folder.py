"""Results folders: one verdict everywhere, relocatable, changed inputs reported, umask."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner

from wrenchplan.cli.main import cli
from wrenchplan.io.plan_file import load_plan
from wrenchplan.verdict import Verdict

ROOT = Path(__file__).resolve().parents[1]
TINY_TASK = ROOT / "tests" / "data" / "tiny_task.yaml"


def run(*args):
    return CliRunner().invoke(cli, [*map(str, args)])


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    """The tiny task copied next to a copy of its robot, solved into ``work/out``."""
    work = tmp_path_factory.mktemp("work")
    shutil.copy(ROOT / "robots" / "tiny.yaml", work / "tiny.yaml")
    shutil.copy(ROOT / "robots" / "tiny.urdf", work / "tiny.urdf")
    doc = yaml.safe_load(TINY_TASK.read_text())
    doc["robot"] = "tiny.yaml"
    (work / "task.yaml").write_text(yaml.safe_dump(doc))
    res = run("-q", "solve", work / "task.yaml", "--out", work / "out")
    assert res.exit_code == 0, res.output
    return work


def test_solution_paths_are_relative_and_inputs_copied(solved):
    rec = json.loads((solved / "out" / "solution.json").read_text())
    assert rec["format_version"] == 2
    for key in ("task_file", "robot_file", "urdf"):
        assert not Path(rec[key]).is_absolute(), key
    assert rec["task_file"] == "../task.yaml" and rec["urdf"] == "inputs/robot.urdf"
    for key in ("task", "robot", "urdf"):
        assert (solved / "out" / rec["inputs"][key]["copy"]).is_file()
    assert rec["inputs"]["task"]["sha256"] and rec["inputs"]["robot"]["sha256"]


def test_one_verdict_in_file_exit_code_and_loader(solved):
    rec = json.loads((solved / "out" / "solution.json").read_text())
    v = Verdict.from_dict(rec["verdict"])
    assert v.to_dict() == rec["verdict"]
    assert rec["feasible"] is v.accepted is True
    stored = load_plan(solved / "out")
    assert stored.verdict().status == rec["verdict"]["status"] == "feasible"
    res = run("check-polytope", solved / "out", "--json")
    assert res.exit_code == 0, res.output
    assert json.loads(res.output)["verdict"] == rec["verdict"]


def test_moved_folder_still_checks_and_verifies(solved, tmp_path):
    moved = tmp_path / "elsewhere" / "plan"
    moved.parent.mkdir()
    shutil.copytree(solved / "out", moved)
    # the originals are gone for the moved folder: only its own inputs/ remain usable
    stored = load_plan(moved)
    assert stored.input_changes == ()
    assert stored.model.spec.urdf.resolve().parent == (moved / "inputs").resolve()
    res = run("check-polytope", moved, "--json")
    assert res.exit_code == 0, res.output
    res = run("-q", "verify", moved)
    assert res.exit_code == 0, res.output
    assert (moved / "verify" / "verify.json").is_file()


def test_edited_task_is_reported_as_changed_input(solved, tmp_path):
    work = tmp_path / "w"
    shutil.copytree(solved, work)
    task = work / "task.yaml"
    doc = yaml.safe_load(task.read_text())
    doc["wrench_set"]["half_widths"] = [6.0, 5.0, 5.0]
    task.write_text(yaml.safe_dump(doc))
    stored = load_plan(work / "out")
    assert len(stored.input_changes) == 1 and "task file" in stored.input_changes[0]
    # the plan is still analysed with the task it was made for
    assert stored.task.wrench_set.vertices[:, 0].max() == pytest.approx(15.0)
    res = run("check-polytope", work / "out")
    assert res.exit_code == 0 and "CHANGED INPUT" in res.output


def test_edited_copy_is_reported(solved, tmp_path):
    out = tmp_path / "o"
    shutil.copytree(solved / "out", out)
    robot = out / "inputs" / "robot.yaml"
    robot.write_text(robot.read_text() + "\n# edited\n")
    assert any("robot spec copy" in c for c in load_plan(out).input_changes)


@pytest.mark.parametrize("mask, mode", [(0o022, 0o755), (0o077, 0o700), (0o002, 0o775)])
def test_output_folder_respects_umask(tmp_path, mask, mode):
    old = os.umask(mask)
    try:
        res = run("-q", "solve", TINY_TASK, "--out", tmp_path / "o")
    finally:
        os.umask(old)
    assert res.exit_code == 0, res.output
    assert (tmp_path / "o").stat().st_mode & 0o777 == mode


def test_old_format_is_refused_with_the_key(solved, tmp_path):
    out = tmp_path / "o"
    shutil.copytree(solved / "out", out)
    rec = json.loads((out / "solution.json").read_text())
    rec["format_version"] = 1
    (out / "solution.json").write_text(json.dumps(rec))
    res = run("check-polytope", out)
    assert res.exit_code == 2 and "format_version" in res.output and "Traceback" not in res.output


def test_missing_copy_is_an_input_error(solved, tmp_path):
    out = tmp_path / "o"
    shutil.copytree(solved / "out", out)
    (out / "inputs" / "robot.urdf").unlink()
    res = run("check-polytope", out)
    assert res.exit_code == 2 and "inputs.urdf" in res.output


def test_solve_verify_joins_the_verdict_everywhere(tmp_path):
    """`solve --verify`: the exit code, verify.json, the loaded plan and the report banner agree."""
    out = tmp_path / "o"
    res = run("-q", "solve", TINY_TASK, "--out", out, "--verify", "--report", "--json")
    assert res.exit_code == 0, res.output
    summary = json.loads(res.output)
    ver = json.loads((out / "verify" / "verify.json").read_text())
    assert summary["verdict"]["status"] == ver["verdict"]["status"] == "verified"
    assert ver["verdict"]["dynamic"]["passed"] and ver["verdict"]["nonlinear"]["passed"]
    assert load_plan(out).verdict().status == "verified"
    assert "VERDICT: VERIFIED" in (out / "report.md").read_text()


def test_plan_of_a_parsed_mapping_stores_that_task(tmp_path):
    """A task parsed from a modified mapping (as a map point is) is stored as solved, not as
    its file on disk: the copy holds the varied value and the re-check agrees with the solve."""
    import wrenchplan.api as wp
    from wrenchplan.io.task_file import task_from_mapping

    doc = yaml.safe_load(TINY_TASK.read_text())
    doc["task"]["position"] = [0.2, 0.15, 0.5]
    task = task_from_mapping(doc, TINY_TASK)
    _, model = wp.load_task(TINY_TASK)
    plan = wp.solve(task, model)
    wp.write_solution(plan, tmp_path / "p")
    stored = load_plan(tmp_path / "p")
    assert list(stored.task.position) == [0.2, 0.15, 0.5]
    assert stored.input_changes == ()
    again = wp.check(stored.task, stored.model, stored.state())
    assert again.verdict.status == plan.verdict.status
    assert again.verdict.min_slack == pytest.approx(plan.verdict.min_slack, abs=1e-9)
