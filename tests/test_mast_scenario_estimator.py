"""`estimator:` in a Chapter 2 scenario: the controllers run on the IMU estimate of the mast."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from wrenchplan.errors import InputError
from wrenchplan.io.scenario_file import read_scenario

ROOT = Path(__file__).resolve().parents[1]


def write(tmp_path, **extra) -> Path:
    doc = {"name": "t", "robot": str(ROOT / "robots" / "mast_iiwa.yaml"), "duration": 0.4, "controllers": ["proposed"],
           "trajectory": {"type": "hold"},
           "disturbance": [{"frame": "stage_end", "force": [300, 0, 0], "start": 0.05, "duration": 0.2}]}
    doc.update(extra)
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def test_shipped_estimated_scenario_parses():
    spec = read_scenario(ROOT / "scenarios" / "push_x_estimated.yaml")
    assert spec.estimator is not None and spec.estimator.imus == 4 and spec.estimator.method == "modal-map"


@pytest.mark.parametrize("est, key", [({"imus": 9}, "estimator.imus"), ({"modes": 0}, "estimator.modes"),
                                      ({"method": "kalman"}, "estimator.method"), ({"sensors": 2}, "estimator.sensors")])
def test_bad_estimator_keys(tmp_path, est, key):
    with pytest.raises(InputError) as err:
        read_scenario(write(tmp_path, estimator=est))
    assert key in str(err.value)


def test_controller_runs_on_the_estimate(tmp_path):
    """With the estimator the proposed controller sees estimated states: its x_s error differs
    from the true-state run, and the run reports the estimator it used."""
    from wrenchplan.mast.robot import MastRobot
    from wrenchplan.mast.scenarios import run_scenario

    true_spec = read_scenario(write(tmp_path))
    est_spec = read_scenario(write(tmp_path, estimator={"imus": 2, "modes": 12, "method": "modal-map",
                                                         "training_duration": 2.0}))
    from wrenchplan.io.robot_file import read_robot_spec

    robot = MastRobot(read_robot_spec(ROOT / "robots" / "mast_iiwa.yaml"))
    a = run_scenario(robot, true_spec)["proposed"].metrics
    b = run_scenario(robot, est_spec)["proposed"].metrics
    assert b["estimator_imus"] == 2 and b["estimator_method"] == "modal-map"
    assert b["estimator_validation_rms_mm"] > 0
    assert abs(a["x_s_error_rms_mm"] - b["x_s_error_rms_mm"]) > 1e-6
