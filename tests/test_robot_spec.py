"""Robot spec keys of the composed model (``urdf: example-robot-data:...``, ``base:``,
``frames:``, ``locked_joints:``): what they build and every bad input an InputError naming
the file and the key."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml

from wrenchplan.errors import InputError
from wrenchplan.io.robot_file import read_robot_spec
from wrenchplan.model import RobotModel

from conftest import ROBOTS

ARM = """<?xml version="1.0"?>
<robot name="arm">
  <link name="root"/>
  <link name="upper"><inertial><origin xyz="0 0 0.2"/><mass value="1.5"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.001"/></inertial>
    <visual><geometry><mesh filename="package://armpkg/meshes/upper.stl"/></geometry></visual></link>
  <joint name="shoulder" type="revolute"><origin xyz="0 0 0.1"/><parent link="root"/><child link="upper"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="40" velocity="1"/></joint>
</robot>
"""

SPEC = {
    "name": "test_base",
    "package_dirs": ["pkgs"],
    "base": {
        "origin": {"xyz": [0, 0, 0.3]},
        "segments": [{
            "name": "mast",
            "joint": {"name": "tilt", "type": "universal", "stiffness": [800.0, 900.0], "damping": [8.0, 9.0]},
            "length": 0.5, "mass": 4.0, "com": [0, 0, 0.25],
            "inertia": [0.1, 0.1, 0.02, 0.0, 0.0, 0.0],
        }],
        "mounts": [
            {"urdf": "arm.urdf", "prefix": "l_", "parent": "mast", "pose": {"xyz": [0, 0.2, 0.5]}},
            {"urdf": "arm.urdf", "prefix": "r_", "parent": "mast", "pose": {"xyz": [0, -0.2, 0.5]}},
        ],
    },
    "frames": [{"name": "l_tool", "parent": "l_upper", "xyz": [0, 0, 0.4]},
               {"name": "r_tool", "parent": "r_upper", "xyz": [0, 0, 0.4]}],
    "support_frame": "l_tool",
    "task_frame": "r_tool",
}


def write(tmp_path, spec, arm=ARM):
    (tmp_path / "arm.urdf").write_text(arm)
    mesh = tmp_path / "pkgs" / "armpkg" / "meshes" / "upper.stl"
    mesh.parent.mkdir(parents=True, exist_ok=True)
    mesh.write_text("solid upper\nendsolid upper\n")
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


def load(tmp_path, spec):
    return RobotModel(read_robot_spec(write(tmp_path, spec)))


def test_two_mounts_on_one_base(tmp_path):
    model = load(tmp_path, SPEC)
    assert model.joint_names == ("tilt_x", "tilt_y", "l_shoulder", "r_shoulder")
    assert model.spec.flexible_joints == ("tilt_x", "tilt_y")
    assert model.spec.actuated_joints == ("l_shoulder", "r_shoulder")
    assert model.spec.base_joints == ("tilt_x", "tilt_y")
    np.testing.assert_allclose(model.spec.K_f, np.diag([800.0, 900.0]))
    np.testing.assert_allclose(model.spec.B_f, np.diag([8.0, 9.0]))
    q = np.zeros(4)
    np.testing.assert_allclose(model.placement(q, model.support_frame).translation, [0, 0.2, 0.3 + 0.5 + 0.1 + 0.4])
    assert model.urdf_text.count("package://armpkg/meshes/upper.stl") == 2


def test_stock_urdf_by_name_with_locked_joints():
    spec = read_robot_spec(ROBOTS / "baxter_elastic.yaml")
    assert spec.locked_joints == {"head_pan": 0.0, "l_gripper_l_finger_joint": 0.0, "l_gripper_r_finger_joint": 0.0,
                                  "r_gripper_l_finger_joint": 0.0, "r_gripper_r_finger_joint": 0.0}
    model = RobotModel(spec)
    assert model.nv == 16 and model.n_f == 2 and model.n_a == 14
    assert spec.urdf.is_file() and spec.urdf.read_text() == model.urdf_text
    assert spec.urdf_text.count("locked by wrenchplan") == 5


def edit(path, value):
    """A copy of SPEC with ``path`` (a tuple of keys/indices) set to ``value`` (KeyError: removed)."""
    spec = copy.deepcopy(SPEC)
    d = spec
    for k in path[:-1]:
        d = d[k]
    if value is KeyError:
        del d[path[-1]]
    else:
        d[path[-1]] = value
    return spec


def with_locked(locked, actuated=None):
    spec = copy.deepcopy(SPEC)
    spec["locked_joints"] = locked
    if actuated is not None:
        spec["actuated_joints"] = actuated
    return spec


TABLE31_LINK1 = [1.54e-4, 3e-3, 3e-3, 1.83e-3, -1.4e-5, 0.0]  # Table 3.1 with its Ixy: indefinite

SEG = ("base", "segments", 0)
CASES = [
    ("unknown_package_path_urdf", {**SPEC, "base": None, "urdf": "example-robot-data:nope_description/urdf/x.urdf"},
     "urdf", "nope_description"),
    ("unknown_package_path_file", {**SPEC, "base": None, "urdf": "example-robot-data:baxter_description/urdf/nope.urdf"},
     "urdf", "baxter_description/urdf/baxter.urdf"),
    ("unknown_package_path_mount", edit(("base", "mounts", 0, "urdf"), "example-robot-data:no/such.urdf"),
     "base.mounts[0].urdf", "example-robot-data"),
    ("mesh_package_not_found", edit(("package_dirs",), []), "package_dirs", "package://armpkg"),
    ("locked_joint_not_in_urdf", with_locked({"l_elbow": 0.0}), "locked_joints.l_elbow", "l_shoulder"),
    ("locked_pattern_matches_nothing", with_locked({"x_*": 0.0}), "locked_joints.x_*", "r_shoulder"),
    ("locked_value_outside_limits", with_locked({"r_*": 2.5}), "locked_joints.r_*", "outside its limits"),
    ("locked_flexible_joint", with_locked({"tilt_x": 0.0}), "locked_joints", "flexible_joints and locked"),
    ("locked_actuated_joint", with_locked({"l_shoulder": 0.0}, actuated=["l_shoulder", "r_shoulder"]), "locked_joints",
     "actuated_joints and locked"),
    ("locked_not_a_number", with_locked({"l_shoulder": "zero"}), "locked_joints.l_shoulder", "number"),
    ("negative_mass", edit(SEG + ("mass",), -4.0), "base.segments[0].mass", ">= 0"),
    ("inertia_not_positive_definite", edit(SEG + ("inertia",), TABLE31_LINK1), "base.segments[0].inertia",
     "positive definite"),
    ("inertia_triangle", edit(SEG + ("inertia",), [0.1, 0.02, 0.02, 0, 0, 0]), "base.segments[0].inertia",
     "triangle"),
    ("inertia_wrong_shape", edit(SEG + ("inertia",), [0.1, 0.1]), "base.segments[0].inertia", "3x3"),
    ("stiffness_not_positive", edit(SEG + ("joint", "stiffness"), [800.0, 0.0]),
     "base.segments[0].joint.stiffness", "> 0"),
    ("stiffness_missing", edit(SEG + ("joint", "stiffness"), KeyError), "base.segments[0].joint.stiffness",
     "missing"),
    ("stiffness_wrong_count", edit(SEG + ("joint", "stiffness"), [1.0, 2.0, 3.0]),
     "base.segments[0].joint.stiffness", "2 values"),
    ("unknown_joint_type", edit(SEG + ("joint", "type"), "spherical"), "base.segments[0].joint.type", "universal"),
    ("unknown_segment_key", edit(SEG + ("colour",), "red"), "base.segments[0].colour", "unknown key"),
    ("mount_frame_missing", edit(("base", "mounts", 1, "parent"), "torso"), "base.mounts[1].parent", "torso"),
    ("extra_frame_parent_missing", edit(("frames", 0, "parent"), "l_hand"), "frames[0].parent", "l_hand"),
    ("no_segments", edit(("base", "segments"), []), "base.segments", "non-empty"),
    ("urdf_and_base", {**SPEC, "urdf": "arm.urdf"}, "urdf", "base.mounts"),
    ("unknown_base_key", edit(("base", "gravity"), 9.81), "base.gravity", "unknown key"),
    ("duplicate_prefix", edit(("base", "mounts", 1, "prefix"), "l_"), "base.mounts[1].prefix", "duplicate"),
    ("remove_unknown_link", edit(("base", "mounts", 0, "remove_links"), ["hand"]), "base.mounts[0].remove_links",
     "hand"),
    ("support_frame_missing", edit(("support_frame",), "tool"), "support_frame", "l_tool"),
]


@pytest.mark.parametrize("case,spec,key,text", CASES, ids=[c[0] for c in CASES])
def test_bad_input_names_file_and_key(tmp_path, case, spec, key, text):
    spec = {k: v for k, v in spec.items() if v is not None}
    path = write(tmp_path, spec)
    with pytest.raises(InputError) as info:
        RobotModel(read_robot_spec(path))
    err = info.value
    assert err.file == str(path) and err.key == key, str(err)
    assert text in str(err), str(err)


def test_unassigned_joints_listed_with_the_three_keys(tmp_path):
    spec = with_locked({"r_shoulder": 0.0}, actuated=[])
    path = write(tmp_path, spec)
    with pytest.raises(InputError) as info:
        RobotModel(read_robot_spec(path))
    msg = str(info.value)
    assert info.value.key == "actuated_joints" and "['l_shoulder']" in msg
    for key in ("flexible_joints", "actuated_joints", "locked_joints"):
        assert key in msg
