"""`wrenchplan modes` settings checked by the library (:mod:`wrenchplan.mast.modes_run`) and
reported by the CLI against its options."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from click.testing import CliRunner

from wrenchplan.errors import InputError
from wrenchplan.io.robot_file import read_robot_spec
from wrenchplan.mast.modes_run import study_spec
from wrenchplan.mast.robot import MAST_SEGMENT_FRAMES, MastRobot

ROOT = Path(__file__).resolve().parents[1]
MAST_SPEC = ROOT / "robots" / "mast_iiwa.yaml"


@pytest.fixture(scope="module")
def robot():
    return MastRobot(read_robot_spec(MAST_SPEC))


def test_study_spec_checks_against_the_robot(robot):
    n_seg = len(MAST_SEGMENT_FRAMES) - 1
    with pytest.raises(InputError) as e:
        study_spec(robot, imus=n_seg + 1)
    assert e.value.key == "imus" and e.value.file is None and f"1..{n_seg}" in e.value.reason
    with pytest.raises(InputError) as e:
        study_spec(robot, n_modes=len(robot.mast) + 1)
    assert e.value.key == "modes" and f"1..{len(robot.mast)}" in e.value.reason
    s = study_spec(robot, imus=3, max_imus=1, tilt_noise_deg=1.0, rate_noise_deg=2.0, n_modes=len(robot.mast))
    assert s.n_imus == 3 and s.max_imus == 3 and s.r == len(robot.mast)   # the headline count is always run
    assert s.tilt_std == pytest.approx(math.radians(1.0)) and s.rate_std == pytest.approx(math.radians(2.0))
    assert study_spec(robot, max_imus=99).max_imus == len(robot.mast) // 2


def test_cli_names_the_option_of_a_library_key(tmp_path):
    from wrenchplan.cli.modes import modes

    for args, hint in ((["--imus", "9"], "'--imus'"), (["--modes", "99"], "'--modes'")):
        res = CliRunner().invoke(modes, [str(MAST_SPEC), "--out", str(tmp_path / "x"), *args])
        assert res.exit_code == 2 and f"Invalid value for {hint}" in res.output, res.output
    assert not (tmp_path / "x").exists()
