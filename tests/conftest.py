"""Shared fixtures: the reference robots, an equilibrium-state builder, a stripped Panda URDF."""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

# the capsule-fit cache of the suite lives in a temporary folder, not in the user's ~/.cache
_CACHE = tempfile.mkdtemp(prefix="wrenchplan-test-cache-")
os.environ["WRENCHPLAN_CACHE"] = _CACHE
atexit.register(shutil.rmtree, _CACHE, True)

from wrenchplan.io.robot_file import example_robot_data_share, read_robot_spec
from wrenchplan.model import RobotModel
from wrenchplan.state import State

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "robots"
DATA = Path(__file__).resolve().parent / "data"
TINY_TASK = DATA / "tiny_task.yaml"

# an equilibrium state of the tiny robot for tests/data/tiny_task.yaml (q = 0, f_e* = 10 N
# along x balanced by the support, 0.5 kg above each z joint)
G_Z = 0.5 * 9.81
TINY_STATE = {
    "q": [0.0] * 7,
    "tau_a": [-10.0, 0.0, G_Z, 10.0, 0.0, G_Z],
    "f_c": [-10.0, 0.0, 0.0],
    "K_a": [300.0, 400.0, 500.0, 600.0, 700.0, 800.0],
}

# Panda "ready" pose of example-robot-data, well inside the joint limits.
PANDA_READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


@pytest.fixture(scope="session")
def dual_panda() -> RobotModel:
    return RobotModel(read_robot_spec(ROBOTS / "dual_panda.yaml"))


@pytest.fixture(scope="session")
def tiny() -> RobotModel:
    return RobotModel(read_robot_spec(ROBOTS / "tiny.yaml"))


def random_q(model: RobotModel, rng: np.random.Generator, shrink: float = 0.9) -> np.ndarray:
    """A configuration uniform in the (slightly shrunk) position limits."""
    mid = 0.5 * (model.q_lower + model.q_upper)
    half = 0.5 * (model.q_upper - model.q_lower) * shrink
    return rng.uniform(mid - half, mid + half)


def equilibrium_state(model: RobotModel, q: np.ndarray, f_c: np.ndarray, f_e: np.ndarray,
                      K_a: np.ndarray, iters: int = 50) -> State:
    """A state satisfying (E): ``q_f`` solved by Newton so that the flexible rows vanish,
    ``tau_a`` the actuated rows of ``static_torque``. ``q[act_idx]`` is kept."""
    q = np.array(q, dtype=float)
    fi = model.flex_idx
    wr = [(model.support_frame, np.asarray(f_c, float)), (model.task_frame, np.asarray(f_e, float))]
    for _ in range(iters):
        r = model.static_torque(q, wr)[fi]
        if fi.size == 0 or np.abs(r).max() < 1e-11:
            break
        Kg = model.geometric_stiffness(q, f_c, f_e).total
        Kff = (model.K_f_full() + Kg)[np.ix_(fi, fi)]
        q[fi] -= np.linalg.solve(Kff, r)
    else:  # pragma: no cover
        raise RuntimeError("equilibrium Newton did not converge")
    tau = model.static_torque(q, wr)
    assert fi.size == 0 or np.abs(tau[fi]).max() < 1e-9
    return State(q, tau[model.act_idx], f_c, K_a)


@pytest.fixture(scope="session")
def make_equilibrium_state():
    return equilibrium_state


def strip_panda_fingers(dest: Path) -> Path:
    """Copy example-robot-data's panda.urdf to ``dest`` without the finger links and joints
    (so every joint is a revolute arm joint); mesh URIs are left as they are (unused)."""
    src = example_robot_data_share() / "example-robot-data/robots/panda_description/urdf/panda.urdf"
    tree = ET.parse(src)
    robot = tree.getroot()
    for el in list(robot):
        if el.tag == "link" and "finger" in el.get("name", ""):
            robot.remove(el)
        elif el.tag == "joint" and "finger" in el.get("name", ""):
            robot.remove(el)
    tree.write(dest)
    return dest


@pytest.fixture(scope="session")
def panda_urdf(tmp_path_factory) -> Path:
    return strip_panda_fingers(tmp_path_factory.mktemp("panda") / "panda_nofingers.urdf")
