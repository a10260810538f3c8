"""``wrenchplan robot SPEC``: the joint table, frames, mass, the picture; exit 2 on bad input.
And the shipped Baxter example (stock URDF on an elastic base, declared in YAML) solves and
verifies."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest
import yaml
from click.testing import CliRunner

from wrenchplan.cli.robot import robot
from wrenchplan.io.robot_file import example_robot_data_share

from conftest import ROBOTS

ROOT = ROBOTS.parent
BAXTER = example_robot_data_share() / "example-robot-data/robots/baxter_description/urdf/baxter.urdf"


@pytest.fixture(scope="module")
def baxter_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("robot") / "baxter"
    res = CliRunner().invoke(robot, [str(ROBOTS / "baxter_elastic.yaml"), "--out", str(out)])
    assert res.exit_code == 0, res.output
    return out, res.output


def test_joint_table_frames_mass(baxter_out):
    out, text = baxter_out
    lines = text.splitlines()
    row = next(ln for ln in lines if ln.startswith("base_u_x"))
    assert row.split()[1:3] == ["flexible", "revolute"] and "6000" in row
    assert next(ln for ln in lines if ln.startswith("right_w2")).split()[1] == "actuated"
    for name in ("head_pan", "l_gripper_l_finger_joint", "r_gripper_r_finger_joint"):
        assert next(ln for ln in lines if ln.startswith(name)).split()[1] == "locked"
    frames = next(ln for ln in lines if ln.startswith("frames usable"))
    assert "left_gripper" in frames and "right_gripper" in frames and "platform" in frames
    # total mass: every <mass> of the stock URDF plus the 40 kg platform, read independently
    urdf_mass = sum(float(m.get("value")) for m in ET.parse(BAXTER).getroot().iter("mass"))
    record = json.loads((out / "robot.json").read_text())
    assert abs(record["mass"] - (urdf_mass + 40.0)) < 1e-9
    assert f"total mass {urdf_mass + 40.0:.3f} kg" in lines[0]
    assert (out / "robot.png").stat().st_size > 10_000


def test_written_urdf_and_gravity_loaded_state(baxter_out):
    """robot.urdf loads alone; at the gravity-loaded q the flexible rows of (E) vanish:
    g(q)_f + K_f q_f = 0, with q_a at neutral."""
    out, _ = baxter_out
    record = json.loads((out / "robot.json").read_text())
    model = pin.buildModelFromUrdf(str(out / "robot.urdf"))
    assert model.nq == 16 and "head_pan" not in list(model.names)
    q = np.array(record["q_gravity_loaded"])
    np.testing.assert_array_equal(q[2:], np.array(record["q_neutral"])[2:])
    g = pin.computeGeneralizedGravity(model, model.createData(), q)
    np.testing.assert_allclose(g[:2] + 6000.0 * q[:2], 0.0, atol=1e-8)
    assert q[1] > 1e-3  # the arms reach forward (+x): the base pitches forward about y


def test_existing_output_needs_overwrite(baxter_out):
    out, _ = baxter_out
    res = CliRunner().invoke(robot, [str(ROBOTS / "baxter_elastic.yaml"), "--out", str(out)])
    assert res.exit_code == 2 and "--overwrite" in res.output


def test_bad_spec_is_one_line_exit_2(tmp_path):
    spec = yaml.safe_load((ROBOTS / "baxter_elastic.yaml").read_text())
    spec["locked_joints"] = {"head_tilt": 0.0}
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(spec))
    res = CliRunner().invoke(robot, [str(path), "--out", str(tmp_path / "out")])
    assert res.exit_code == 2
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and str(path) in lines[0] and "key 'locked_joints.head_tilt'" in lines[0], res.output
    assert "Traceback" not in res.output and not (tmp_path / "out").exists()


def test_baxter_example_solves_and_verifies(tmp_path):
    """tasks/extra/baxter_wall.yaml: feasible plan, verified by the nonlinear static check."""
    from wrenchplan.cli.main import cli

    out = tmp_path / "plan"
    res = CliRunner().invoke(cli, ["solve", str(ROOT / "tasks/extra/baxter_wall.yaml"), "--out", str(out), "-q",
                                   "--formats", "ply"])
    assert res.exit_code == 0, res.output
    sol = json.loads((out / "solution.json").read_text())
    assert sol["feasible"] and len(sol["q"]) == 16 and sol["flexible_joints"] == ["base_u_x", "base_u_y"]
    res = CliRunner().invoke(cli, ["-q", "verify", str(out)])
    assert res.exit_code == 0, res.output
