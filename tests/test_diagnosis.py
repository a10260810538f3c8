"""Every "no" names its cause (issue 21): an unreachable task is a diagnosed verdict (exit 1, a
results folder, a report), each cause class is told apart and names the key really at fault,
and a task that contradicts its robot is refused before the solve."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from wrenchplan.cli.main import cli
from wrenchplan.collision.pairs import ROBOT_ROBOT, Pair
from wrenchplan.solve.diagnosis import collision_causes
from conftest import ROOT, TINY_TASK

PANDA = ROOT / "robots" / "dual_panda.yaml"


def run(*args):
    return CliRunner().invoke(cli, ["-q", *map(str, args)])


def task_file(tmp_path: Path, base: Path, name: str, robot: Path, **changes) -> Path:
    """``base`` with ``robot`` and the dotted ``changes`` (``task__position=[...]``)."""
    data = yaml.safe_load(base.read_text())
    data["robot"], data["name"] = str(robot), name
    for dotted, value in changes.items():
        *path, last = dotted.split("__")
        d = data
        for k in path:
            d = d.setdefault(k, {})
        d[last] = value
    out = tmp_path / f"{name}.yaml"
    out.write_text(yaml.safe_dump(data))
    return out


def unreachable(tmp_path, task) -> dict:
    res = run("solve", task, "--out", tmp_path / "out", "--json")
    assert res.exit_code == 1, res.output
    summary = json.loads(res.stdout)
    assert summary["status"] == "unreachable" and summary["verdict"]["status"] == "unreachable"
    record = json.loads((tmp_path / "out" / "unreachable.json").read_text())
    assert record["message"] == summary["message"] and (tmp_path / "out" / "inputs" / "task.yaml").is_file()
    return record


BILATERAL_I = ROOT / "tasks" / "bilateral_I.yaml"


def test_a_target_in_millimetres_is_called_so_and_the_folder_holds_no_plan(tmp_path):
    task = task_file(tmp_path, BILATERAL_I, "mm", PANDA, task__position=[800.0, 0.0, 1600.0])
    rec = unreachable(tmp_path, task)
    first = rec["diagnosis"]["causes"][0]
    assert first["kind"] == "units" and first["key"] == "task.position" and first["file"] == str(task)
    assert "mm" in first["message"] and "[0.8, 0.0, 1.6] m would be within reach" in first["message"]
    assert len(rec["diagnosis"]["q_best"]) == len(rec["joint_names"])
    for args in (["check-polytope", tmp_path / "out"], ["verify", tmp_path / "out"]):
        res = run(*args)
        assert res.exit_code == 2 and "no plan here: the task is unreachable" in res.output, res.output
    res = run("report", tmp_path / "out")
    assert res.exit_code == 0, res.output
    html = (tmp_path / "out" / "report.html").read_text()
    assert "VERDICT: UNREACHABLE" in html and "mm" in html
    assert (tmp_path / "out" / "figures" / "unreachable_configuration.png").stat().st_size > 10_000


def test_a_target_out_of_reach_reports_the_gap_the_arm_cannot_close(tmp_path):
    task = task_file(tmp_path, BILATERAL_I, "far", PANDA, task__position=[1.6, 0.0, 1.6],
                     task__surface={"normal": [1, 0, 0]})
    rec = unreachable(tmp_path, task)
    (cause,) = rec["diagnosis"]["causes"]
    n = cause["numbers"]
    assert cause["kind"] == "reach" and cause["key"] == "task.position" and n["arm_root"] == "right_panda_joint1"
    assert n["distance"] > n["reach"] > 0.8  # a Panda reaches about 0.85 m from joint 1, plus the tool
    # stretched towards the target, the arm falls short by its distance less its reach
    assert n["error_without_limits"] == pytest.approx(n["distance"] - n["reach"], abs=0.05)
    assert f"{n['reach']:.2f} m" in cause["message"]


def test_a_joint_limit_is_named_with_the_excess(tmp_path):
    task = task_file(tmp_path, TINY_TASK, "limit", ROOT / "robots" / "tiny.yaml", task__position=[0.2, 0.9, 0.5])
    rec = unreachable(tmp_path, task)
    cause = rec["diagnosis"]["causes"][0]
    n = cause["numbers"]
    assert cause["kind"] == "joint-limit" and cause["key"] == "task.position" and n["joint"] == "r_y"
    # the tiny robot's r_tool sits at y = 0 for q = 0 and r_y moves it along y one for one:
    # reaching y = 0.9 needs r_y = 0.9, 0.4 m past its 0.5 m limit
    assert n["value"] == pytest.approx(0.9, abs=0.01) and n["excess"] == pytest.approx(0.4, abs=0.01)
    assert n["side"] == "upper" and "0.400 m beyond its upper limit 0.500 m" in cause["message"]


def test_an_obstacle_in_front_of_the_tool_is_named(tmp_path):
    task = task_file(tmp_path, BILATERAL_I, "pillar", PANDA, environment=[
        {"type": "box", "name": "pillar", "center": [0.62, 0.0, 1.6], "half_extents": [0.05, 0.3, 0.3]}])
    rec = unreachable(tmp_path, task)
    cause = rec["diagnosis"]["causes"][0]
    assert cause["kind"] == "collision" and cause["key"] == "environment[0]" and "'pillar' blocks" in cause["message"]
    assert all(link.startswith("right_panda") for link in cause["numbers"]["links"])  # the tool arm
    assert min(cause["numbers"]["distances"]) < 0.0  # overlapping in the pose that reaches the target
    assert rec["diagnosis"]["q_unblocked"] is not None


def test_a_tool_frame_inside_its_own_hand_is_blamed_with_the_offset(tmp_path):
    spec = yaml.safe_load(PANDA.read_text())
    spec.update(name="flange", urdf=str(ROOT / "robots" / "dual_panda.urdf"), support_frame="left_flange",
                frames=[{"name": "left_flange", "parent": "left_panda_link8"}])  # the bare flange
    robot = tmp_path / "flange_robot.yaml"
    robot.write_text(yaml.safe_dump(spec))
    rec = unreachable(tmp_path, task_file(tmp_path, BILATERAL_I, "flange", robot))
    cause = rec["diagnosis"]["causes"][0]
    assert cause["kind"] == "collision" and cause["key"] == "support_frame" and cause["file"] == str(robot)
    assert cause["numbers"]["links"][0] == "left_panda_hand"  # 10 cm of hand beyond the flange
    n = cause["numbers"]
    assert n["offset"] == pytest.approx(-n["allowed"] - n["distances"][0]) and 0.03 < n["offset"] < 0.12
    assert "move left_flange out along its z by >=" in cause["message"]


def test_a_designed_self_overlap_points_at_the_disabled_pairs():
    """collision_causes on a stand-in collision model: a robot-robot pair overlapping here and
    at the neutral configuration is a designed overlap (key collision.disabled_pairs); one that
    only overlaps here blames the target."""
    pairs = (Pair(0, 1, "base_link", "upper_arm_link", ROBOT_ROBOT), Pair(2, 3, "wrist_1", "forearm", ROBOT_ROBOT))
    here, neutral = np.array([-0.01, -0.004]), np.array([-0.012, 0.2])
    cm = SimpleNamespace(pairs=pairs, depth={}, capsule_distances=lambda q: here if q[0] else neutral)
    model = SimpleNamespace(spec=SimpleNamespace(source="r.yaml"), neutral=lambda: np.zeros(1))
    task = SimpleNamespace(source="t.yaml", margins=SimpleNamespace(clearance=0.02), contact_point=None)
    by_pair = {c.numbers["body"]: c for c in collision_causes(model, task, cm, np.ones(1), "task")}
    design, hit = by_pair["base_link/upper_arm_link"], by_pair["wrist_1/forearm"]
    assert design.key == "collision.disabled_pairs" and design.file == "r.yaml" and "12 mm" in design.message
    assert hit.key == "task.position" and hit.file == "t.yaml" and "4 mm into" in hit.message


@pytest.mark.parametrize("changes, key, words", [
    ({"support__normal": [1.0, 0.0, 0.0]}, "support.normal", "flip it to [-1.0, 0.0, 0.0]"),
    ({"support__contact_point": [-0.6, 0.0, 1.5]}, "support.contact_point", "0.1000 m off the support surface"),
    ({"task__position": [0.1, 0.0, 1.6], "task__surface": {"normal": [1, 0, 0]}}, "task.surface.normal",
     "inside the task object"),
])
def test_a_task_that_contradicts_its_robot_is_refused_before_the_solve(tmp_path, changes, key, words):
    task = task_file(tmp_path, BILATERAL_I, "bad", PANDA, **changes)
    res = run("solve", task, "--out", tmp_path / "out")
    assert res.exit_code == 2 and f"key '{key}'" in res.output and words in res.output, res.output
    assert not (tmp_path / "out").exists()


def test_the_mast_ik_stops_once_on_target_and_at_rest():
    from wrenchplan.collision.clearance import collision_model
    from wrenchplan.solve.ik import solve_pmi_ik
    from wrenchplan.solve.seeding import ik_seeds, ik_targets
    from wrenchplan.api import load_task as load_task_and_model

    task, model = load_task_and_model(ROOT / "tasks" / "mast" / "friction_wall.yaml")
    cm = collision_model(model, task)
    tol = task.solver.pose_tol * 0.1
    res = solve_pmi_ik(model, ik_targets(model, task), next(ik_seeds(model, 1, 0)), tol=tol, max_steps=4000,
                       collision=cm if cm is not None and cm.ran else None, clearance=task.margins.clearance)
    assert res.success and res.residual < tol and res.iterations < 1500  # was all 4000 steps
    # at rest: restarted from its result with zero speed, the run stays within the tolerance
    again = solve_pmi_ik(model, ik_targets(model, task), res.q, tol=tol, max_steps=50,
                         collision=cm if cm is not None and cm.ran else None, clearance=task.margins.clearance)
    assert np.linalg.norm(again.q - res.q) < 1e-3 and again.residual < 10 * tol
