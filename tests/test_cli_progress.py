"""``-q``/``-v`` after every subcommand, and stage progress for ``simulate`` and ``modes``
(issue 25, item 6: ``modes`` was silent for 70 s, ``simulate`` for 9 s)."""

from __future__ import annotations

import importlib
import logging
from pathlib import Path
from types import SimpleNamespace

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
    done = {"proposed": SimpleNamespace(sim=SimpleNamespace(wall_time=2.0), metrics={"real_time_factor": 2.0}),
            "static": SimpleNamespace(sim=SimpleNamespace(wall_time=0.5), metrics={"real_time_factor": 8.0})}
    monkeypatch.setattr(sc, "run_controller", lambda robot, spec, name, q0, ref, wrap: done[name])
    spec = SimpleNamespace(name="push_x", controllers=("proposed", "static"), duration=4.0, dt=0.001, estimator=None,
                           trajectory=None)
    runs = sc.run_scenario(None, spec)
    assert runs == done and all(runs[n] is done[n] for n in done)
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

