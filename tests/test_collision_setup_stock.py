"""The automatic collision set-up and the tool-frame check on stock robots (issue 21's reference
case): two UR5s of example-robot-data on an elastic base, no SRDF, bare flanges; and the dual
Panda, whose spec declares the Panda SRDF (used as declared, compared with the classification).
"""

from __future__ import annotations

import json
import logging
import time
from math import pi

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from wrenchplan.collision.geometry import load_collision_geometry
from wrenchplan.collision.model import CollisionModel
from wrenchplan.collision.setup import ALWAYS
from wrenchplan.collision.spec_model import collision_model_for_spec, collision_summary
from wrenchplan.collision.tool_frames import check_tool_frames
from wrenchplan.environment import Environment

from conftest import ROBOTS
from test_collision_setup import UR5, classes, load


@pytest.fixture(scope="module")
def dual_ur5(tmp_path_factory):
    folder = tmp_path_factory.mktemp("ur5")
    segment = {"name": "torso", "joint": {"name": "base_j1", "type": "revolute", "axis": "y", "stiffness": 2000.0},
               "length": 0.5, "mass": 20.0, "com": [0, 0, 0.25], "inertia": [0.5, 0.5, 0.5, 0, 0, 0]}
    spec = {"name": "dual_ur5", "base": {"origin": {"xyz": [0, 0, 0.3]}, "segments": [segment], "mounts": [
        {"urdf": UR5, "prefix": "left_", "parent": "torso", "pose": {"xyz": [-0.25, 0, 0], "rpy": [0, 0, pi]}},
        {"urdf": UR5, "prefix": "right_", "parent": "torso", "pose": {"xyz": [0.25, 0, 0]}}]},
        "support_frame": "left_tool0", "task_frame": "right_tool0"}
    (folder / "dual_ur5.yaml").write_text(yaml.safe_dump(spec))
    return folder / "dual_ur5.yaml", spec


def test_dual_ur5_designed_overlaps_and_bare_flange(dual_ur5):
    path, spec = dual_ur5
    model = load(path)
    t0 = time.perf_counter()
    summary = collision_summary(model)
    assert time.perf_counter() - t0 < 10.0 and summary.in_use == "automatic"
    assert summary.setup.cached or summary.seconds < 3.0  # the classification itself: 0.2 s here
    c = classes(summary.setup)
    for side in ("left_", "right_"):
        p = c[frozenset((side + "base_link", side + "upper_arm_link"))]
        assert p.reason == ALWAYS and p.in_collision == 1.0 and p.at_neutral < 0  # the meshes overlap by design
        assert c[frozenset((side + "shoulder_link", side + "upper_arm_link"))].reason == "Adjacent"
        assert c[frozenset((side + "wrist_1_link", side + "wrist_3_link"))].reason == ALWAYS
    assert c[frozenset(("left_wrist_3_link", "right_wrist_3_link"))].reason == "checked"
    frames = {w.frame: w for w in summary.tool_frames}
    assert set(frames) == {"left_tool0", "right_tool0"}
    w = frames["left_tool0"]
    assert w.link == "left_wrist_3_link" and 0 < w.reach < 0.03 and w.offset_mm == int(np.ceil(1e3 * w.offset - 1e-9))
    assert f"put the frame >= {w.offset_mm} mm further out along z" in w.message()
    # the frame moved out by the offset named clears it
    spec = dict(spec, frames=[{"name": "left_tool", "parent": "left_tool0", "xyz": [0, 0, w.offset_mm / 1e3]}],
                support_frame="left_tool")
    path.with_name("moved.yaml").write_text(yaml.safe_dump(spec))
    moved = load(path.with_name("moved.yaml"))
    geoms, _ = load_collision_geometry(moved)
    assert [x.frame for x in check_tool_frames(moved, geoms, CollisionModel(moved.model, geoms).fits, 0.02)] == \
        ["right_tool0"]


def test_declared_panda_pairs_are_used_and_compared(caplog, monkeypatch):
    monkeypatch.setattr(logging.getLogger("wrenchplan"), "propagate", True)
    model = load(ROBOTS / "dual_panda_base.yaml")
    assert model.spec.pairs_declared and not model.spec.uses_auto_pairs
    with caplog.at_level("WARNING", logger="wrenchplan"):
        cm = collision_model_for_spec(model, Environment())
    declared = {frozenset(p) for p in model.spec.disabled_pairs}
    assert cm.setup is None
    assert not any(frozenset((p.name_a, p.name_b)) in declared for p in cm.pairs)
    assert ("left_panda_link5", "left_panda_link7") not in {(p.name_a, p.name_b) for p in cm.pairs}
    assert not [r for r in caplog.records if "further out" in r.getMessage()]  # the tcp frames are clear
    a = collision_summary(model).agreement
    assert a["agree"] > 0.85 and ["left_panda_link5", "left_panda_link7", ALWAYS] in a["both"]


def test_solve_dual_ur5_with_its_pairs_set_up(dual_ur5, tmp_path):
    """The reference case of issue 21: two UR5s, no SRDF, tool points 5 cm beyond the flanges."""
    path, spec = dual_ur5
    spec = dict(spec, support_frame="left_tool", task_frame="right_tool",
                frames=[{"name": "left_tool", "parent": "left_tool0", "xyz": [0, 0, 0.05]},
                        {"name": "right_tool", "parent": "right_tool0", "xyz": [0, 0, 0.05]}])
    (tmp_path / "ur5.yaml").write_text(yaml.safe_dump(spec))
    task = {"name": "ur5_push", "robot": "ur5.yaml",
            "task": {"position": [0.75, 0.0, 1.0], "space": "force", "surface": {"normal": [1, 0, 0]}},
            "wrench_set": {"type": "simplex", "nominal": [0, 0, 0],
                           "deltas": [[-10, -10, -8], [-10, 10, 8], [10, -10, 8], [10, 10, -8]]},
            "support": {"surface": "plane", "point": [-0.75, 0, 1.0], "normal": [-1, 0, 0],
                        "contact_point": [-0.75, 0, 1.0]},
            "contact": {"type": "bilateral", "rows": 3, "alpha": 70.0},
            "margins": {"torque": 0.5, "contact": 2.0, "wrench_ball": 1.0}, "solver": {"seed": 0}}
    (tmp_path / "task.yaml").write_text(yaml.safe_dump(task))
    from wrenchplan.cli.main import cli

    res = CliRunner().invoke(cli, ["-q", "solve", str(tmp_path / "task.yaml"), "--out", str(tmp_path / "o")])
    assert res.exit_code == 0, res.output
    verdict = json.loads((tmp_path / "o" / "solution.json").read_text())["verdict"]
    assert verdict["status"] == "feasible" and verdict["clearance"]["collision_free"]
    assert verdict["notes"] == [f"collision pairs set up automatically (no SRDF declared): 6 designed overlaps, 5 never "
                                f"within 20 mm disabled; `wrenchplan robot {tmp_path / 'ur5.yaml'} --write-srdf FILE` "
                                "writes them"]
    disabled = {frozenset(d["pair"]): d for d in verdict["clearance"]["auto_pairs"]["disabled"]}
    assert disabled[frozenset(("left_base_link", "left_upper_arm_link"))]["in_collision"] == 1.0
