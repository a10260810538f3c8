"""The grid of ``wrenchplan map``: --vary parsing, dotted keys, overrides, bad input (no solves)."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

from wrenchplan.cli.map import map_cmd
from wrenchplan.errors import InputError
from wrenchplan.io.schema import load_mapping
from wrenchplan.io.task_file import task_from_mapping
from wrenchplan.map.grid import apply_overrides, axis_values, build_grid, parse_vary

from conftest import ROOT, TINY_TASK

FRICTION = ROOT / "tasks" / "friction_II.yaml"


def test_values_inclusive_of_stop_and_robust_to_rounding():
    assert axis_values(0.0, 1.0, 0.25) == (0.0, 0.25, 0.5, 0.75, 1.0)
    assert axis_values(-0.3, 0.3, 0.1) == (-0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3)  # 0.6/0.1 = 5.999...
    assert axis_values(0.0, 1.0, 0.4) == (0.0, 0.4, 0.8)  # STOP not on the step: last value below it
    assert parse_vary(" contact.mu=0.2:0.5:0.1") == ("contact.mu", 0.2, 0.5, 0.1)


def test_dotted_keys_set_the_right_numbers():
    m = load_mapping(FRICTION)
    new = apply_overrides(m, {"task.position.y": 0.25, "task.position.2": 1.2, "support.point.x": -0.6,
                              "contact.mu": 0.5, "wrench_set.deltas.1.0": 20.0})
    assert new["task"]["position"] == [0.85, 0.25, 1.2]
    assert new["support"]["point"] == [-0.6, 0.0, 1.5]
    assert new["contact"]["mu"] == 0.5 and new["wrench_set"]["deltas"][1][0] == 20.0
    assert m["task"]["position"] == [0.85, -0.05, 1.55]  # the loaded mapping is untouched
    task = task_from_mapping(new, FRICTION)
    np.testing.assert_allclose(task.position, [0.85, 0.25, 1.2])
    assert task.contact.mu == 0.5


def test_wrench_set_scale_scales_the_parsed_set():
    """W_e^d -> s W_e^d: every vertex of the parsed set times s (nominal and deltas scaled)."""
    for path in (FRICTION, TINY_TASK):  # a simplex and a box set
        m = load_mapping(path)
        base = task_from_mapping(m, path).wrench_set
        scaled = task_from_mapping(apply_overrides(m, {"wrench_set.scale": 2.5}), path).wrench_set
        np.testing.assert_allclose(scaled.vertices, 2.5 * np.asarray(base.vertices), atol=1e-12)
        np.testing.assert_allclose(scaled.nominal, 2.5 * np.asarray(base.nominal), atol=1e-12)


def test_grid_order_and_warm_start_parents():
    grid = build_grid(load_mapping(TINY_TASK), ["task.position.y=-0.1:0.1:0.1", "task.position.z=0.4:0.7:0.1"], TINY_TASK)
    assert grid.shape == (3, 4) and grid.size == 12
    assert grid.overrides(5) == {"task.position.y": 0.0, "task.position.z": 0.5}
    assert grid.parent(0) is None
    for i in range(1, grid.size):  # each parent is a grid neighbour, and every chain ends at point 0
        a, b = np.array(grid.index(i)), np.array(grid.index(grid.parent(i)))
        assert np.abs(a - b).sum() == 1
        j, steps = i, 0
        while j is not None and steps < grid.size:
            j, steps = grid.parent(j), steps + 1
        assert j is None


@pytest.mark.parametrize("vary, words", [
    ("task.positon.y=0:1:0.5", ["task.positon", "unknown key"]),
    ("task.position.w=0:1:0.5", ["task.position.w", "not a list index"]),
    ("task.space=0:1:0.5", ["task.space", "not a numeric key"]),
    ("contact.mu=0.5:0.2:0.1", ["contact.mu", "reversed range"]),
    ("contact.mu=0.5:0.5:0.1", ["contact.mu", "empty range"]),
    ("contact.mu=0.2:0.5:0", ["contact.mu", "STEP must be > 0"]),
    ("contact.mu=a:0.5:0.1", ["contact.mu", "three numbers"]),
    ("contact.mu", ["KEY=START:STOP:STEP"]),
])
def test_bad_vary_is_one_line_exit_2(tmp_path, vary, words):
    res = CliRunner().invoke(map_cmd, [str(TINY_TASK) if "mu" not in vary else str(FRICTION), "--vary", vary,
                                       "--out", str(tmp_path / "m")])
    assert res.exit_code == 2, res.output
    line = res.output.strip()
    assert "\n" not in line and "Traceback" not in res.output
    for w in words:
        assert w in line
    assert not (tmp_path / "m").exists()  # nothing written before the input is valid


def test_too_many_points_names_the_key(tmp_path):
    res = CliRunner().invoke(map_cmd, [str(FRICTION), "--vary", "task.position.y=-0.5:0.5:0.01",
                                       "--vary", "task.position.z=1.0:2.0:0.01", "--out", str(tmp_path / "m")])
    assert res.exit_code == 2 and "over --max-points 2000" in res.output and "task.position" in res.output
    with pytest.raises(InputError, match="over --max-points 10"):
        build_grid(load_mapping(TINY_TASK), ["task.position.y=0:1:0.1"], TINY_TASK, max_points=10)


def test_refuses_a_folder_that_is_not_a_map(tmp_path):
    (tmp_path / "m").mkdir()
    (tmp_path / "m" / "notes.txt").write_text("mine")
    res = CliRunner().invoke(map_cmd, [str(TINY_TASK), "--vary", "task.position.y=0:0.1:0.1", "--out", str(tmp_path / "m")])
    assert res.exit_code == 2 and "not a map folder" in res.output
    assert (tmp_path / "m" / "notes.txt").read_text() == "mine"
