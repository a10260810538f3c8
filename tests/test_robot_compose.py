"""Composing the planned URDF: an elastic base from data, mounted robots, locked joints.

The dual Panda declared through ``base:`` must be the model of the generated
robots/dual_panda.urdf; locking must agree with pinocchio's ``buildReducedModel``; a one-joint
base must sag under gravity where the hand-derived scalar equation says.
"""

from __future__ import annotations

import textwrap
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest
from scipy.optimize import brentq

from wrenchplan.io.robot_file import example_robot_data_share, read_robot_spec
from wrenchplan.model import RobotModel
from wrenchplan.robot_build.gravity_sag import gravity_loaded
from wrenchplan.robot_build.locked import expand_patterns, lock_joints

from conftest import ROBOTS

BAXTER = example_robot_data_share() / "example-robot-data/robots/baxter_description/urdf/baxter.urdf"

ARM = """<?xml version="1.0"?>
<robot name="arm">
  <link name="root"/>
  <link name="upper"><inertial><origin xyz="0 0 0.2"/><mass value="1.5"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.001"/></inertial></link>
  <link name="finger"><inertial><origin xyz="0 0.01 0.05"/><mass value="0.2"/>
    <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <joint name="shoulder" type="revolute"><origin xyz="0 0 0.1" rpy="0.1 0 0"/><parent link="root"/>
    <child link="upper"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="40" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><origin xyz="0 0 0.4" rpy="0 0.2 0.3"/><parent link="upper"/>
    <child link="finger"/><axis xyz="0 0.6 0.8"/><limit lower="0" upper="0.05" effort="10" velocity="1"/></joint>
</robot>
"""


@pytest.fixture(scope="module")
def pandas():
    return RobotModel(read_robot_spec(ROBOTS / "dual_panda.yaml")), RobotModel(read_robot_spec(ROBOTS / "dual_panda_base.yaml"))


def test_dual_panda_base_is_the_generated_urdf(pandas):
    ref, new = pandas
    assert new.joint_names == ref.joint_names
    assert new.spec.flexible_joints == ref.spec.flexible_joints
    assert new.spec.actuated_joints == ref.spec.actuated_joints
    np.testing.assert_array_equal(new.spec.K_f, ref.spec.K_f)
    np.testing.assert_array_equal(new.spec.B_f, ref.spec.B_f)
    a, b = ref.model, new.model
    assert a.njoints == b.njoints
    for i in range(a.njoints):
        assert a.names[i] == b.names[i] and a.parents[i] == b.parents[i]
        assert abs(a.inertias[i].mass - b.inertias[i].mass) < 1e-9
        np.testing.assert_allclose(b.inertias[i].lever, a.inertias[i].lever, atol=1e-9)
        np.testing.assert_allclose(b.inertias[i].inertia, a.inertias[i].inertia, atol=1e-9)
        np.testing.assert_allclose(b.jointPlacements[i].homogeneous, a.jointPlacements[i].homogeneous, atol=1e-9)
    for name in ("q_lower", "q_upper", "tau_min", "tau_max"):
        np.testing.assert_array_equal(getattr(new, name), getattr(ref, name))
    rng = np.random.default_rng(7)
    for _ in range(10):
        q = rng.uniform(ref.q_lower, ref.q_upper)
        np.testing.assert_allclose(new.gravity(q), ref.gravity(q), atol=1e-9)
        for f in ("left_tool", "right_tool", "left_panda_link7", "base_link4"):
            np.testing.assert_allclose(new.placement(q, new.frame_id(f)).homogeneous,
                                       ref.placement(q, ref.frame_id(f)).homogeneous, atol=1e-9)


def test_composed_model_text_is_the_model(pandas):
    """``urdf_text`` and the cached ``urdf`` file rebuild exactly the model planned with."""
    _, new = pandas
    assert new.spec.urdf.read_text() == new.urdf_text == new.spec.urdf_text
    again = pin.buildModelFromXML(new.urdf_text)
    q = pin.randomConfiguration(again)
    np.testing.assert_allclose(pin.computeGeneralizedGravity(again, again.createData(), q), new.gravity(q), atol=1e-12)


def _locked_values():
    return {"head_pan": 0.4, "l_gripper_l_finger_joint": 0.013, "r_gripper_r_finger_joint": -0.007,
            "left_e1": 1.1}


def test_locking_matches_pinocchio_reduced_model():
    """Fixed-joint origins ``T_o * exp(a v)`` give the kinematics and dynamics of
    ``buildReducedModel`` (revolute and prismatic joints, non-zero values)."""
    text = BAXTER.read_text()
    values = _locked_values()
    ours = pin.buildModelFromXML(lock_joints(text, values))
    full = pin.buildModelFromXML(text)
    q_ref = pin.neutral(full)
    for name, v in values.items():
        q_ref[full.joints[full.getJointId(name)].idx_q] = v
    reduced = pin.buildReducedModel(full, [full.getJointId(n) for n in values], q_ref)
    assert list(ours.names) == list(reduced.names)
    d1, d2 = ours.createData(), reduced.createData()
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = rng.uniform(np.maximum(ours.lowerPositionLimit, -3), np.minimum(ours.upperPositionLimit, 3))
        np.testing.assert_allclose(pin.computeGeneralizedGravity(ours, d1, q),
                                   pin.computeGeneralizedGravity(reduced, d2, q), atol=1e-9)
        pin.framesForwardKinematics(ours, d1, q)
        pin.framesForwardKinematics(reduced, d2, q)
        for f in ("left_gripper", "l_gripper_l_finger_tip", "r_gripper_r_finger_tip", "head_camera_link"):
            np.testing.assert_allclose(d1.oMf[ours.getFrameId(f)].homogeneous,
                                       d2.oMf[reduced.getFrameId(f)].homogeneous, atol=1e-9)


def test_glob_patterns_expand_in_urdf_order():
    joints = [n for n in pin.buildModelFromUrdf(str(BAXTER)).names][1:]
    got, unmatched = expand_patterns({"?_gripper_*_finger_joint": 0.0, "head_pan": 0.1, "nothing_*": 1.0}, joints)
    assert list(got) == ["head_pan", "l_gripper_l_finger_joint", "l_gripper_r_finger_joint",
                         "r_gripper_l_finger_joint", "r_gripper_r_finger_joint"]
    assert got["head_pan"] == 0.1 and unmatched == ["nothing_*"]
    got, _ = expand_patterns({"l_gripper_*": 0.01, "l_gripper_r_finger_joint": -0.01}, joints)
    assert got == {"l_gripper_l_finger_joint": 0.01, "l_gripper_r_finger_joint": -0.01}  # exact name wins


def _write(tmp_path, body: str, arm: str = ARM):
    (tmp_path / "arm.urdf").write_text(arm)
    path = tmp_path / "robot.yaml"
    path.write_text(textwrap.dedent(body))
    return path


ONE_JOINT = """
name: pendulum
base:
  origin: {xyz: [0.1, -0.2, 0.5]}
  segments:
    - name: mast
      joint: {name: tilt, type: revolute, axis: x, stiffness: 300.0, damping: 3.0, limits: [-0.5, 0.5]}
      length: 0.7
      mass: 12.0
      com: [0.0, 0.05, 0.6]
      inertia: [0.3, 0.25, 0.1, 0.01, 0.0, 0.0]
      inertia_rpy: [0.0, 0.3, 0.0]
  mounts:
    - {urdf: arm.urdf, prefix: a_, parent: mast, pose: {xyz: [0.0, 0.0, 0.1], rpy: [0, 0, 0.5]}}
frames:
  - {name: tip, parent: a_finger, xyz: [0, 0, 0.02]}
locked_joints: {a_slide: 0.03, a_shoulder: 0.0}
support_frame: tip
task_frame: a_upper
"""


def test_one_joint_base_by_hand(tmp_path):
    """Placements, inertia rotation and the gravity sag of a one-segment base, by hand."""
    model = RobotModel(read_robot_spec(_write(tmp_path, ONE_JOINT)))
    m = model.model
    assert model.joint_names == ("tilt",) and model.spec.flexible_joints == ("tilt",)
    assert model.spec.locked_joints == {"a_shoulder": 0.0, "a_slide": 0.03}
    np.testing.assert_allclose(model.spec.K_f, [[300.0]])
    np.testing.assert_allclose(m.jointPlacements[1].translation, [0.1, -0.2, 0.5])
    # arm locked at shoulder 0: its masses are rigidly attached; total mass is the sum
    assert abs(pin.computeTotalMass(m) - (12.0 + 1.5 + 0.2)) < 1e-12
    # the segment's inertia is R I R^T with R = Ry(0.3)
    I = np.array([[0.3, 0.01, 0.0], [0.01, 0.25, 0.0], [0.0, 0.0, 0.1]])
    R = pin.rpy.rpyToMatrix(0.0, 0.3, 0.0)
    robot = ET.fromstring(model.urdf_text)
    for lk in robot.findall("link"):
        if lk.get("name").startswith("a_") and lk.find("inertial") is not None:
            lk.remove(lk.find("inertial"))
    alone = pin.buildModelFromXML(ET.tostring(robot, encoding="unicode"))
    assert abs(alone.inertias[1].mass - 12.0) < 1e-12
    np.testing.assert_allclose(alone.inertias[1].lever, [0.0, 0.05, 0.6], atol=1e-12)
    np.testing.assert_allclose(alone.inertias[1].inertia, R @ I @ R.T, atol=1e-12)
    # gravity sag: rotation about x by t moves a point (y, z) to (y c - z s, y s + z c); the
    # potential m g z of all bodies gives g(t) = sum m g (y_i cos t - z_i sin t)
    pin.framesForwardKinematics(m, model.data, np.zeros(1))
    com = pin.centerOfMass(m, model.data, np.zeros(1)) - m.jointPlacements[1].translation
    M, gz = pin.computeTotalMass(m), 9.81
    t_hand = brentq(lambda t: 300.0 * t + M * gz * (com[1] * np.cos(t) - com[2] * np.sin(t)), -0.5, 0.5, xtol=1e-14)
    res = gravity_loaded(model, model.neutral())
    assert res.success
    assert abs(res.q[0] - t_hand) < 1e-9


def test_universal_joint_and_chain_offsets(tmp_path):
    body = """
    name: twostage
    base:
      origin: {xyz: [0, 0, 0.2], rpy: [0, 0, 0.3]}
      origin_link: floor_plate
      segments:
        - name: s1
          joint: {name: u, type: universal, stiffness: [500.0, 700.0], damping: 5.0, limits: [-0.2, 0.2]}
          length: 0.4
          mass: 3.0
          com: [0, 0, 0.2]
          inertia: [0.05, 0.05, 0.01, 0, 0, 0]
        - name: s2
          joint: {name: lift, type: prismatic, axis: [0, 0, 1], actuated: true, effort: 200.0, limits: [0.0, 0.3]}
          offset: [0.05, 0.0, 0.0]
          length: 0.1
          mass: 1.0
          com: [0, 0, 0.05]
          inertia: [0.01, 0.01, 0.01, 0, 0, 0]
      mounts:
        - {urdf: arm.urdf, prefix: "", parent: s2, pose: {xyz: [0, 0, 0.1]}}
    locked_joints: {slide: 0.0}
    support_frame: finger
    task_frame: upper
    """
    model = RobotModel(read_robot_spec(_write(tmp_path, body)))
    m = model.model
    assert model.joint_names == ("u_x", "u_y", "lift", "shoulder")
    assert model.spec.flexible_joints == ("u_x", "u_y") and model.spec.actuated_joints == ("lift", "shoulder")
    np.testing.assert_allclose(model.spec.K_f, np.diag([500.0, 700.0]))
    np.testing.assert_allclose(model.spec.B_f, np.diag([5.0, 5.0]))
    assert [m.joints[i].shortname() for i in range(1, 4)] == ["JointModelRX", "JointModelRY", "JointModelPZ"]
    np.testing.assert_allclose(m.jointPlacements[1].translation, [0, 0, 0.2])
    np.testing.assert_allclose(m.jointPlacements[1].rotation, pin.rpy.rpyToMatrix(0, 0, 0.3), atol=1e-15)
    np.testing.assert_allclose(m.jointPlacements[2].homogeneous, np.eye(4))
    np.testing.assert_allclose(m.jointPlacements[3].translation, [0.05, 0.0, 0.4])
    np.testing.assert_allclose(model.tau_max[:1], [200.0])
    assert model.torque_units[0] == "N"
