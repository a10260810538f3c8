"""README "Bring your own robot": its commands, run in-process on the shipped stock robot
(robots/stock/dual_ur5.yaml, tasks/stock/dual_ur5_wall.yaml and the corrected dual_ur5_tool*),
into tmp_path, checking what the section states. And every stock robot spec loads and every
stock task parses (the benchmark bench/bench_stock_robots.py solves them).

Kept fast (about 20 s in all: the walkthrough 11 s, the 39 mm floor 5 s): the verified plan is
solved with ``--verify`` (the full 13.5 s closed-loop simulation at the default 1 ms step, about
3 s here) but without ``--report`` (a plan's report takes 6-8 s and is tested in
tests/test_report.py); the report of the unreachable answer (one figure) is built.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner

from wrenchplan.cli.main import cli
from wrenchplan.io.robot_file import read_robot_spec
from wrenchplan.io.task_file import read_task
from wrenchplan.model import RobotModel

from conftest import ROOT

STOCK_ROBOTS = sorted((ROOT / "robots" / "stock").glob("*.yaml"))
STOCK_TASKS = sorted((ROOT / "tasks" / "stock").glob("*.yaml"))
SPEC = ROOT / "robots" / "stock" / "dual_ur5.yaml"
TOOL_SPEC = ROOT / "robots" / "stock" / "dual_ur5_tool.yaml"
BARE_TASK = ROOT / "tasks" / "stock" / "dual_ur5_wall.yaml"
TOOL_TASK = ROOT / "tasks" / "stock" / "dual_ur5_tool_wall.yaml"


def section() -> str:
    text = (ROOT / "README.md").read_text()
    return text[text.index("## Bring your own robot"):text.index("## The reference robot and tasks")]


def run(*args: str, code: int):
    res = CliRunner().invoke(cli, list(args))
    assert res.exit_code == code, res.output + (repr(res.exception) if res.exception else "")
    return res


def test_stock_files_are_there_and_named_consistently():
    assert len(STOCK_ROBOTS) >= 12 and len(STOCK_TASKS) >= 12
    for task in STOCK_TASKS:  # every task names a stock robot, every robot has its task
        data = yaml.safe_load(task.read_text())
        robot = (task.parent / data["robot"]).resolve()
        assert robot.parent == SPEC.parent and data["name"] == task.stem == f"{robot.stem}_wall"
    assert {t.stem for t in STOCK_TASKS} == {f"{r.stem}_wall" for r in STOCK_ROBOTS}


@pytest.mark.parametrize("path", STOCK_ROBOTS, ids=lambda p: p.stem)
def test_every_stock_robot_loads(path):
    spec = read_robot_spec(path)
    model = RobotModel(spec)
    assert model.spec.name == path.stem and model.n_f >= 3  # an elastic base of >= 3 joints
    data = yaml.safe_load(path.read_text())
    mounts = data["base"]["mounts"]
    assert len(mounts) == 2 and all(m["urdf"].startswith("example-robot-data:") for m in mounts)
    # no hand-written pairs: either nothing declared (automatic) or the mounts' stock SRDFs
    assert "disabled_pairs" not in (data.get("collision") or {})
    assert all(m.get("srdf", "example-robot-data:").startswith("example-robot-data:") for m in mounts)


@pytest.mark.parametrize("path", STOCK_TASKS, ids=lambda p: p.stem)
def test_every_stock_task_parses(path):
    task = read_task(path)
    assert task.name == path.stem and task.task_rows == 3 and Path(task.robot_file).resolve() in STOCK_ROBOTS


def test_readme_spec_is_the_shipped_one():
    """Step 1 shows robots/stock/dual_ur5.yaml (in flow style) and step 5 the corrected frames."""
    blocks = re.findall(r"```yaml\n(.*?)```", section(), re.S)
    assert yaml.safe_load(blocks[0]) == yaml.safe_load(SPEC.read_text())
    tool = yaml.safe_load(TOOL_SPEC.read_text())
    shown = yaml.safe_load(blocks[1])
    assert shown["frames"] == tool["frames"]
    assert (shown["support_frame"], shown["task_frame"]) == (tool["support_frame"], tool["task_frame"])
    bare = yaml.safe_load(SPEC.read_text())
    assert {k: v for k, v in tool.items() if k not in ("name", "frames", "support_frame", "task_frame")} == \
        {k: v for k, v in bare.items() if k not in ("name", "support_frame", "task_frame")}


def test_walkthrough(tmp_path):
    # step 2: wrenchplan robot SPEC (and --write-srdf)
    srdf = tmp_path / "dual_ur5.srdf"
    res = run("robot", str(SPEC), "--out", str(tmp_path / "robot"), "--write-srdf", str(srdf), code=0)
    out = res.output
    assert re.search(r"^base_u_x\s+flexible\s+revolute\s+-0.2\s+0.2\s+3000\s+60", out, re.M)
    assert re.search(r"^left_wrist_3_joint\s+actuated\s+revolute.*-28\s+28$", out, re.M)
    assert re.search(r"^left_shoulder_pan_joint\s+actuated.*-150\s+150$", out, re.M)
    frames = re.search(r"frames usable as support_frame / task_frame \((\d+)\): (.*)", out)
    assert frames and {"left_tool0", "right_tool0"} <= set(frames.group(2).split(", "))
    assert "support frame moves 0.00 mm, task frame 0.00 mm" in out
    assert "adjacent 17, designed overlaps (Always) 6, never within 20 mm (Never) 5, checked 92" in out
    assert "a solve disables: the automatic set-up's Always and Never pairs (no pairs declared)" in out
    assert re.search(r"Always left_base_link / left_upper_arm_link: in collision in 100.0 %", out)
    for side in ("support frame left_tool0", "task frame right_tool0"):
        assert re.search(rf"WARNING: {side} sits 19 mm inside \w+_wrist_3_link's collision body along its z: "
                         r"put the frame >= 39 mm further out", out)
    assert {p.name for p in (tmp_path / "robot").iterdir()} >= {"robot.png", "robot.urdf", "robot.json"}
    assert srdf.read_text().count('reason="Always"') == 6 and srdf.read_text().count('reason="Never"') == 5

    # step 4: the bare flanges are answered unreachable, the cause in the spec's frame keys
    res = run("solve", str(BARE_TASK), "--verify", "--report", "--out", str(tmp_path / "bare"), code=1)
    assert "UNREACHABLE" in res.output and "nothing to verify" in res.output
    un = json.loads((tmp_path / "bare" / "unreachable.json").read_text())
    assert un["status"] == "unreachable"
    causes = {c["key"]: c for c in un["diagnosis"]["causes"]}
    assert set(causes) == {"task_frame", "support_frame"}
    assert all(c["kind"] == "collision" and c["file"] == str(SPEC) for c in causes.values())
    assert "move the frame right_tool0 out along its z by >= 40 mm" in causes["task_frame"]["message"]
    assert "move the frame left_tool0 out along its z by >= 39 mm" in causes["support_frame"]["message"]
    assert (tmp_path / "bare" / "report.html").is_file() and (tmp_path / "bare" / "inputs").is_dir()

    # step 5: tool points 40 mm out: verified
    res = run("solve", str(TOOL_TASK), "--verify", "--out", str(tmp_path / "tool"), code=0)
    assert re.search(r"optimized\s+VERIFIED\s+min slack\s+0.3\d\d N\s+binding friction cone", res.output)
    assert re.search(r"unoptimized\s+INFEASIBLE", res.output)
    sol = json.loads((tmp_path / "tool" / "solution.json").read_text())
    verdict = sol["verdict"]
    assert verdict["accepted"] and verdict["binding"]["constraint"] == "friction cone"
    assert verdict["clearance"]["collision_free"] and verdict["clearance"]["min_distance"] > 0.030  # "34 mm clear"
    assert verdict["notes"][0].startswith("collision pairs set up automatically (no SRDF declared): "
                                          "6 designed overlaps, 5 never within 20 mm disabled")
    ver = json.loads((tmp_path / "tool" / "verify" / "verify.json").read_text())
    assert ver["verdict"]["status"] == "verified"
    assert ver["simulation"]["max_slip_mm"] < 0.1 and ver["simulation"]["peak_torque_utilization"] < 0.25

    # step 2's SRDF, declared in the spec: used as it is, no note, the same plan
    spec = yaml.safe_load(TOOL_SPEC.read_text())
    spec["collision"] = {"srdf": str(srdf)}
    run("-q", "solve", str(_task_on(tmp_path, spec, "declared")), "--out", str(tmp_path / "declared"), code=0)
    declared = json.loads((tmp_path / "declared" / "solution.json").read_text())
    assert declared["verdict"]["accepted"] and not declared["verdict"]["notes"]
    assert declared["min_slack"] == pytest.approx(sol["min_slack"], abs=1e-6)


def _task_on(tmp_path: Path, spec: dict, stem: str) -> Path:
    """The walkthrough's corrected task on robot ``spec`` (written to ``tmp_path/<stem>.yaml``)."""
    (tmp_path / f"{stem}.yaml").write_text(yaml.safe_dump(spec))
    task = yaml.safe_load(TOOL_TASK.read_text())
    task["robot"] = str(tmp_path / f"{stem}.yaml")
    (tmp_path / f"{stem}_task.yaml").write_text(yaml.safe_dump(task))
    return tmp_path / f"{stem}_task.yaml"


def test_the_named_offset_is_a_floor(tmp_path):
    """README step 4: with the tool points exactly 39 mm out (the `robot` warning's number) the IK
    stops short; 40 mm solves (test_walkthrough). If this fails, the library now leaves slack in
    its advice: update the walkthrough's text."""
    spec = yaml.safe_load(TOOL_SPEC.read_text())
    for f in spec["frames"]:
        f["xyz"] = [0, 0, 0.039]
    run("-q", "solve", str(_task_on(tmp_path, spec, "floor")), "--out", str(tmp_path / "o"), code=1)
    un = json.loads((tmp_path / "o" / "unreachable.json").read_text())
    assert un["diagnosis"]["error"] < 1e-3  # short by a fraction of a millimetre
    assert any(c["key"] in ("task_frame", "support_frame") for c in un["diagnosis"]["causes"])
