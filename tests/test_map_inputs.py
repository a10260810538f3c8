"""Bad input around ``wrenchplan map`` and its folders (found by a sweep of the CLI): one line,
exit 2, nothing removed or half-written; damaged point records are solved again."""

from __future__ import annotations

import json
import shutil
import time

import pytest
from click.testing import CliRunner

from wrenchplan.cli.main import cli
from conftest import ROOT, TINY_TASK

VARY = ["--vary", "task.position.z=0.5:0.6:0.1"]


def run(*args):
    return CliRunner().invoke(cli, ["-q", *map(str, args)])


@pytest.fixture()
def own_task(tmp_path, monkeypatch):
    """The tiny task in a folder of its own, which is also the current folder."""
    shutil.copy(TINY_TASK, tmp_path / "t.yaml")
    text = (tmp_path / "t.yaml").read_text().replace("../../robots/tiny.yaml", str(ROOT / "robots" / "tiny.yaml"))
    (tmp_path / "t.yaml").write_text(text)
    (tmp_path / "precious.txt").write_text("keep")
    monkeypatch.chdir(tmp_path)
    return tmp_path / "t.yaml"


@pytest.mark.parametrize("out", ["", ".", ".."])
def test_an_output_that_would_remove_the_current_folder_is_refused(own_task, out):
    for args in (["map", own_task, *VARY, "--workers", "1"], ["solve", own_task]):
        res = run(*args, "--out", out, "--overwrite")
        assert res.exit_code == 2 and "--out" in res.output and "Traceback" not in res.output, res.output
    assert (own_task.parent / "precious.txt").read_text() == "keep" and own_task.is_file()


def test_a_tiny_step_or_an_overflowing_range_is_refused_at_once(own_task):
    for spec in ("task.position.z=0:1:1e-12", "task.position.z=0:1e308:1e-308"):
        t0 = time.perf_counter()
        res = run("map", own_task, "--vary", spec, "--out", "m")
        assert res.exit_code == 2 and "over --max-points" in res.output, res.output
        assert time.perf_counter() - t0 < 10.0
    assert not (own_task.parent / "m").exists()


@pytest.mark.parametrize("alias", ["task.position.2", "task.position.-1", "task.position.+2"])
def test_one_element_varied_under_two_names_is_refused(own_task, alias):
    res = run("map", own_task, *VARY, "--vary", f"{alias}=0.5:0.6:0.1", "--out", "m")
    assert res.exit_code == 2 and "varied twice (as 'task.position.z')" in res.output, res.output


def test_a_scheduler_that_is_no_address_fails_at_once_and_leaves_no_folder(own_task):
    for address in ("notaurl", ""):
        res = run("map", own_task, *VARY, "--scheduler", address, "--out", "m")
        assert res.exit_code == 2 and "scheduler address" in res.output, res.output
    assert not (own_task.parent / "m").exists()


def test_damaged_map_folders(own_task):
    assert run("map", own_task, *VARY, "--workers", "1", "--out", "m").exit_code == 0
    points = own_task.parent / "m" / "points"
    good = json.loads((points / "1.json").read_text())
    (points / "0.json").write_text("[]")  # not a record
    (points / "1.json").write_text(json.dumps(dict(good, min_slack="abc")))  # a field of the wrong type
    (points / "7.json").write_text(json.dumps(dict(good, index=7)))  # outside the grid
    res = CliRunner().invoke(cli, ["map", str(own_task), *VARY, "--workers", "1", "--out", "m"])
    assert res.exit_code == 0, res.output
    assert "2/2 points (2 feasible" in res.stdout and "2 solved" in res.stdout
    assert res.stderr.count("the point is solved again") == 3
    manifest = own_task.parent / "m" / "grid.json"
    manifest.write_text("[]")
    res = run("map", own_task, *VARY, "--workers", "1", "--out", "m")
    assert res.exit_code == 2 and "grid.json: unreadable map manifest" in res.output
    (own_task.parent / "m" / "map.nc").write_bytes(b"not a NetCDF file")
    res = run("report", own_task.parent / "m")
    assert res.exit_code == 2 and "map.nc" in res.output and "internal error" not in res.output, res.output
    (own_task.parent / "m" / "map.nc").unlink()
    res = run("report", own_task.parent / "m")
    assert res.exit_code == 2 and "without its map.nc" in res.output, res.output


def test_an_unwritable_output_is_bad_input(own_task):
    (own_task.parent / "afile").write_text("x")
    res = run("solve", own_task, "--out", "afile/sub")
    assert res.exit_code == 2 and "afile" in res.output and "internal error" not in res.output, res.output
    assert (own_task.parent / "afile").read_text() == "x"


def test_a_cone_whose_ring_is_not_beyond_the_nominal_force_is_refused(own_task, tmp_path):
    text = own_task.read_text()
    start = text.index("wrench_set:")
    end = text.index("support:")
    cone = ("wrench_set:\n  type: cone\n  nominal: [10.0, 0.0, 0.0]\n  axis: [1.0, 0.0, 0.0]\n"
            "  max_push: 10.0\n  tangential: 1.0\n")
    own_task.write_text(text[:start] + cone + text[end:])
    res = run("solve", own_task, "--out", "s")
    assert res.exit_code == 2 and "max_push" in res.output and "must exceed the nominal force" in res.output, res.output


def test_a_first_point_made_bad_by_the_grid_names_the_varied_value(own_task):
    res = run("map", own_task, "--vary", "wrench_set.scale=0:1:1", "--workers", "1", "--out", "m")
    assert res.exit_code == 2 and "(at the first grid point, wrench_set.scale=0)" in res.output, res.output


def test_quiet_before_the_command_silences_the_map_progress(own_task):
    """The subcommand's own -q/-v options (absent) used to reset the root's -q."""
    res = CliRunner().invoke(cli, ["-q", "map", str(own_task), *VARY, "--workers", "1", "--out", "m"])
    assert res.exit_code == 0 and "map: 1/2 points" not in res.stderr, res.stderr
    res = CliRunner().invoke(cli, ["map", str(own_task), *VARY, "--workers", "1", "--out", "m2"])
    assert "map: 1/2 points" in res.stderr  # and without -q it shows
