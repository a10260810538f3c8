"""The mast telerobot model (robots/mast_iiwa.*, wrenchplan.mast.robot)."""

import importlib.util
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from wrenchplan.io.robot_file import read_robot_spec
from wrenchplan.mast.robot import MastRobot, default_robot_path

ROBOTS = Path(__file__).resolve().parents[1] / "robots"


def _build_module():
    spec = importlib.util.spec_from_file_location("build_mast_iiwa", ROBOTS / "build_mast_iiwa.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def robot():
    return MastRobot(read_robot_spec(default_robot_path()))


def test_generated_urdf_and_spec_up_to_date():
    mod = _build_module()
    assert mod.main(["--check"]) == 0


def test_first_bending_modes_near_1_to_2_hz():
    (f_k, f_kg), _, total = _build_module().modes()
    assert 1.0 <= f_k[0] <= 2.0 and 1.0 <= f_k[1] <= 2.0
    assert f_k[2] > 5.0                       # a clear gap to the second bending pair
    assert np.all(f_kg <= f_k + 1e-9)         # gravity softens the inverted chain


def test_partition_and_limits(robot):
    rm = robot.rm
    assert (rm.nv, rm.n_f, rm.n_a) == (28, 12, 16)
    efforts = [320, 320, 176, 176, 110, 40, 40]
    np.testing.assert_allclose(robot.tau_max[robot.act_arms], efforts * 2)
    masses = [robot.model.inertias[robot.model.getJointId(f"right_iiwa_joint{i}")].mass for i in range(1, 8)]
    np.testing.assert_allclose(masses, [5.76, 6.35, 3.5, 3.5, 3.5, 1.8, 1.2])


def test_iiwa_kinematics_straight_up(robot):
    """At q = 0 each arm is a vertical stack of the drake link offsets + flange + tool."""
    q = np.zeros(robot.nv)
    pin.framesForwardKinematics(robot.model, robot.data, q)
    base = robot.data.oMf[robot.model.getFrameId("right_iiwa_link0")].translation
    tool = robot.data.oMf[robot.task_frame].translation
    length = 0.1575 + 0.2025 + 0.2045 + 0.2155 + 0.1845 + 0.2155 + 0.081 + 0.045 + 0.10
    np.testing.assert_allclose(tool - base, [0, 0, length], atol=1e-12)
    np.testing.assert_allclose(robot.x_s(q), [_build_module().STAGE_R, 0.0], atol=1e-12)
    assert robot.frame_position(q, robot.stage_end)[2] == pytest.approx(10.2)


def test_static_equilibrium_and_J_h(robot):
    q = robot.static_equilibrium(robot.configuration())
    f = robot.mast
    res = pin.computeGeneralizedGravity(robot.model, robot.data, q)[f] + robot.Kf[np.ix_(f, f)] @ q[f]
    assert np.linalg.norm(res) < 1e-8
    rng = np.random.default_rng(0)
    v = rng.normal(size=robot.nv)
    eps = 1e-6
    fd = (robot.x_s(pin.integrate(robot.model, q, eps * v)) - robot.x_s(pin.integrate(robot.model, q, -eps * v))) / (2 * eps)
    np.testing.assert_allclose(robot.J_h(q) @ v, fd, atol=1e-8)
