"""``-q``/``-v`` after every subcommand, and stage progress for ``simulate`` and ``modes``
(issue 25, item 6: ``modes`` was silent for 70 s, ``simulate`` for 9 s)."""

from __future__ import annotations

import importlib
import logging
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from click.testing import CliRunner

from wrenchplan.cli.main import COMMANDS
from wrenchplan.progress import PROGRESS

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_every_subcommand_takes_q_and_v_after_its_name(name):
    module, attr, _ = COMMANDS[name]
    cmd = getattr(importlib.import_module(module), attr)
    res = CliRunner().invoke(cmd, ["--help"])
    assert res.exit_code == 0, res.output
    assert "-q, --quiet" in res.output and "-v, --verbose" in res.output, name


class _Lines(logging.Handler):
    """The progress lines of the ``wrenchplan`` logger (own handler: the CLI may stop propagation)."""

    def __init__(self):
        super().__init__(PROGRESS)
        self.lines = []

    def emit(self, record):
        if record.levelno == PROGRESS:
            self.lines.append(record.getMessage())


@pytest.fixture
def lines():
    h = _Lines()
    log = logging.getLogger("wrenchplan")
    old = log.level
    log.addHandler(h)
    log.setLevel(logging.DEBUG)
    yield h.lines
    log.removeHandler(h)
    log.setLevel(old)


def test_simulate_says_each_controller_and_its_real_time_factor(monkeypatch, lines):
    import wrenchplan.mast.scenarios as sc

    monkeypatch.setattr(sc, "initial_state", lambda robot, spec: None)
    monkeypatch.setattr(sc, "build_reference", lambda *a: None)
    clock = iter([10.0, 12.0, 20.0, 20.5])
    monkeypatch.setattr(sc.time, "perf_counter", lambda: next(clock))
    monkeypatch.setattr(sc, "run_controller", lambda robot, spec, name, q0, ref, wrap: name.upper())
    spec = SimpleNamespace(name="push_x", controllers=("proposed", "static"), duration=4.0, dt=0.001, estimator=None,
                           trajectory=None)
    runs = sc.run_scenario(None, spec)
    assert runs == {"proposed": "PROPOSED", "static": "STATIC"}
    assert lines == ["simulate push_x: controller 1 of 2, proposed, 4.0 s at 0.001 s steps ...",
                     "simulate push_x: proposed done in 2.0 s (2.00x real time)",
                     "simulate push_x: controller 2 of 2, static, 4.0 s at 0.001 s steps ...",
                     "simulate push_x: static done in 0.5 s (8.00x real time)"]


def test_modes_says_each_stage(lines):
    from wrenchplan.io.robot_file import read_robot_spec
    from wrenchplan.mast.modes_run import run_modes

    run_modes(read_robot_spec(ROOT / "robots" / "mast_iiwa.yaml"), imus=1, max_imus=1, duration=0.3,
              validation_duration=0.2, closed_loop_duration=0.2)
    assert [line.split(",")[0].split(" of ")[0] for line in lines] == [
        "modes: training excitation", "modes: validation excitation", "modes: closed-loop training run",
        "modes: POD"]
    assert lines[0] == "modes: training excitation, 0.3 s simulated ..."
    assert lines[-1].endswith("IMU placement for 1..1 IMUs")


def test_limit_use_counts_every_sample_beyond_a_limit():
    """Hand arrays: stage joints 0-1, arm joints 2-3; |v|/v_max peaks 1.5 (joint s2) on the stage
    and 1.9 (a1) on the arms; 3 samples beyond a velocity limit, 1 beyond a torque limit, a limit
    of 0 counts as none."""
    from wrenchplan.mast.scenarios import limit_use

    v = np.array([[0.1, 0.45, 1.0, 0.0], [-0.2, 0.3, -1.9, 5.0], [0.0, 0.0, 1.2, 0.0]])
    tau = np.array([[10.0, 0.0, 3.0, 1.0], [-31.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]])
    use = limit_use(v, tau, [0.5, 0.3, 1.0, 0.0], [30.0, 0.0, 5.0, 5.0], ("s1", "s2", "a1", "a2"), [0, 1], [2, 3])
    assert use == {"peak_velocity_use_stage": pytest.approx(1.5), "peak_velocity_use_arms": pytest.approx(1.9),
                   "peak_velocity_use_joint": "a1", "velocity_limit_violations": 3, "torque_limit_violations": 1}
