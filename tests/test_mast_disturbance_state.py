"""A push acts at the true state, whatever the controller does to ``robot.data`` (a controller
on the IMU estimate recomputes it at the estimated state)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from wrenchplan.io.robot_file import read_robot_spec
from wrenchplan.mast.robot import MastRobot
from wrenchplan.mast.simulation import simulate

ROOT = Path(__file__).resolve().parents[1]


def test_push_uses_the_true_state_jacobians():
    robot = MastRobot(read_robot_spec(ROOT / "robots" / "mast_iiwa.yaml"))
    q0 = robot.configuration()
    elsewhere = q0.copy()
    elsewhere[robot.act] += 0.4   # a different arm/stage posture: other Jacobians at the stage end
    zeros = np.zeros(len(robot.act))

    def still(t, q, v, M, nle, ready=False):
        return zeros

    def moves_data(t, q, v, M, nle, ready=False):
        pin.computeAllTerms(robot.model, robot.data, elsewhere, v)
        pin.updateFramePlacements(robot.model, robot.data)
        return zeros

    push = lambda t: [(robot.stage_end, np.array([0.0, 300.0, 0.0]))]
    a = simulate(robot, q0, np.zeros(robot.nv), still, 0.05, 1e-3, push, record_every=10)
    b = simulate(robot, q0, np.zeros(robot.nv), moves_data, 0.05, 1e-3, push, record_every=10)
    np.testing.assert_allclose(a.x_s, b.x_s, atol=1e-12)
    assert np.abs(a.x_s - a.x_s[0]).max() > 1e-6   # the push moved the mast
