"""``wrenchplan map`` end to end on the tiny robot: local pool vs dask.distributed, warm vs
cold starts, a worker killed mid-map, Ctrl-C and resume, --keep-plans.

Grid: ``wrench_set.scale`` in {1, 9} x ``task.position.x`` in {0.2, 0.7}: at x = 0.2 the
set fits at scale 1 (feasible) and not at scale 9 (infeasible); x = 0.7 is out of reach of
the tool (unreachable), so the four points cover three statuses with two full solves.
"""

from __future__ import annotations

import json
import logging
import shutil

import numpy as np
import pytest
from click.testing import CliRunner

from wrenchplan.cli.map import map_cmd
from wrenchplan.errors import InputError
from wrenchplan.io.schema import load_mapping
from wrenchplan.io.task_file import task_from_mapping
from wrenchplan.map.dataset import CODES, NOT_COMPUTED, open_map
from wrenchplan.map.grid import apply_overrides
from wrenchplan.map.point import CRASH_AT_ENV, CRASH_ENV
from wrenchplan.map.run import prepare_map, run_map

import conftest
from conftest import TINY_TASK

GRID = ["wrench_set.scale=1:9:8", "task.position.x=0.2:0.7:0.5"]


@pytest.fixture(scope="module")
def local_map(tmp_path_factory):
    job = prepare_map(TINY_TASK, GRID, tmp_path_factory.mktemp("local") / "map")
    out = run_map(job, workers=2)
    return out, open_map(out.map_file)


def _same_map(a, b):
    np.testing.assert_array_equal(a["status"].values, b["status"].values)
    np.testing.assert_allclose(a["min_slack"].values, b["min_slack"].values, rtol=1e-9, atol=1e-9, equal_nan=True)
    np.testing.assert_array_equal(a["binding_constraint"].values, b["binding_constraint"].values)


def test_local_map_statuses_and_contents(local_map):
    out, ds = local_map
    assert out.done == out.total == 4 and not out.partial and ds.attrs["partial"] == 0
    s = ds["status"].values
    assert s[0, 0] == CODES["feasible"] and s[1, 0] == CODES["infeasible"]
    assert (s[:, 1] == CODES["unreachable"]).all()
    slack = ds["min_slack"].values
    assert slack[0, 0] >= 0 > slack[1, 0] and np.isnan(slack[:, 1]).all()
    assert "cannot reach" in str(ds["message"].values[0, 1])
    # the stored plan meets the task: tool x at the varied value, contact on the support plane x = -0.2
    assert ds["q"].sizes["joint"] == 7 and ds["K_a"].sizes["actuated_joint"] == 6
    np.testing.assert_allclose(ds["contact_point"].values[0, 0, 0], -0.2, atol=1e-4)
    assert "tiny_box" in ds.attrs["task_text"] and ds.attrs["robot_file"].endswith("tiny.yaml")
    assert out.figures[0].is_file()
    # an independent cold solve of point (0, 0) gives the map's verdict and slack
    from wrenchplan.api import load_robot
    from wrenchplan.solve.algorithm import solve_task

    m = load_mapping(TINY_TASK)
    task = task_from_mapping(apply_overrides(m, {"wrench_set.scale": 1.0, "task.position.x": 0.2}), TINY_TASK)
    plan = solve_task(task, load_robot(task.robot_file))
    assert plan.verdict.status == "feasible"
    assert abs(plan.verdict.min_slack - slack[0, 0]) < 1e-3 * max(1.0, abs(slack[0, 0]))


def test_dask_cluster_gives_the_same_map_and_survives_a_killed_worker(local_map, tmp_path, monkeypatch):
    distributed = pytest.importorskip("distributed")
    marker = tmp_path / "crashed"
    monkeypatch.setenv(CRASH_ENV, str(marker))  # the first point a dask worker runs kills it
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        job = prepare_map(TINY_TASK, GRID, tmp_path / "map")
        out = run_map(job, scheduler=cluster.scheduler_address)
    assert marker.exists(), "the fault hook did not fire"
    assert out.done == out.total == 4
    _same_map(open_map(out.map_file), local_map[1])


def test_warm_started_verdicts_equal_cold(local_map, tmp_path):
    out = run_map(prepare_map(TINY_TASK, GRID, tmp_path / "cold", warm_start=False), workers=2)
    cold, warm = open_map(out.map_file), local_map[1]
    np.testing.assert_array_equal(warm["status"].values, cold["status"].values)
    assert "warm" in set(warm["warm"].values.ravel())  # the infeasible point started from its neighbour
    assert set(cold["warm"].values.ravel()) == {"cold"}
    ok = np.isfinite(cold["min_slack"].values)
    np.testing.assert_allclose(warm["min_slack"].values[ok], cold["min_slack"].values[ok], rtol=1e-2, atol=1e-2)


def test_killed_local_worker_is_resubmitted(tmp_path, monkeypatch):
    marker = tmp_path / "crashed"
    monkeypatch.setenv(CRASH_ENV, str(marker))
    monkeypatch.setenv(CRASH_AT_ENV, "1")
    job = prepare_map(TINY_TASK, ["task.position.x=0.2:1.2:0.5"], tmp_path / "map", warm_start=False)
    out = run_map(job, workers=2)
    assert marker.exists() and out.restarts >= 1
    ds = open_map(out.map_file)
    assert out.done == 3 and NOT_COMPUTED not in ds["status"].values and CODES["error"] not in ds["status"].values
    np.testing.assert_array_equal(ds["status"].values, [CODES["feasible"], CODES["unreachable"], CODES["unreachable"]])


def test_interrupt_keeps_a_partial_map_and_rerun_skips_finished_points(tmp_path):
    grid = ["task.position.x=0.2:1.2:0.5"]
    job = prepare_map(TINY_TASK, grid, tmp_path / "map", warm_start=False)

    def ctrl_c_after_first(record, done, total, counts):
        raise KeyboardInterrupt

    first = run_map(job, workers=1, on_progress=ctrl_c_after_first)
    assert first.interrupted and first.done == 1 and first.partial
    ds = open_map(first.map_file)
    assert ds.attrs["partial"] == 1 and ds.attrs["points_done"] == 1
    assert (ds["status"].values == NOT_COMPUTED).sum() == 2
    done_file = next((tmp_path / "map" / "points").glob("*.json"))
    before = done_file.read_text()

    again = run_map(prepare_map(TINY_TASK, grid, tmp_path / "map", warm_start=False), workers=1)
    assert not again.interrupted and again.done == 3 and again.solved_now == 2
    assert done_file.read_text() == before  # the finished point was not recomputed
    runs = {json.loads(p.read_text())["run"] for p in (tmp_path / "map" / "points").glob("*.json")}
    assert len(runs) == 2 and open_map(again.map_file).attrs["partial"] == 0


def test_cli_keep_plans_resume_and_refuse_another_grid(tmp_path):
    out = tmp_path / "m"
    args = [str(TINY_TASK), "--vary", "task.position.x=0.2:0.7:0.5", "--out", str(out), "--keep-plans",
            "--workers", "1", "-q"]
    res = CliRunner().invoke(map_cmd, args)
    assert res.exit_code == 0, res.output
    assert "2/2 points (1 feasible, 0 infeasible, 1 unreachable" in res.output
    sol = json.loads((out / "plans" / "0" / "solution.json").read_text())
    ds = open_map(out / "map.nc")
    assert abs(sol["min_slack"] - float(ds["min_slack"].values[0])) < 1e-9
    res = CliRunner().invoke(map_cmd, args)
    assert res.exit_code == 0 and "0 solved" in res.output
    res = CliRunner().invoke(map_cmd, [str(TINY_TASK), "--vary", "task.position.x=0.2:0.8:0.3", "--out", str(out)])
    assert res.exit_code == 2 and "different grid" in res.output


def test_report_section_of_a_map_folder(local_map):
    from wrenchplan.report import Document, Figure, Table
    from wrenchplan.report.map_section import is_map_folder, map_blocks

    folder = local_map[0].map_file.parent
    assert is_map_folder(folder)
    blocks = map_blocks(folder)
    counts = {r[0]: r[1] for b in blocks if isinstance(b, Table) and b.key == "map_counts" for r in b.rows}
    assert counts["feasible"] == "1" and counts["infeasible"] == "1" and counts["unreachable"] == "2"
    # the statistics say what they cover: the two solved points, not the unreachable ones
    assert counts["solve time per point"].endswith("over the 2 solved points; 2 unreachable points have no solve time")
    assert counts["min slack range"].endswith("over the 2 solved points; 2 unreachable points have no min slack")
    assert any(isinstance(b, Figure) and b.png[:4] == b"\x89PNG" for b in blocks)
    assert Document("t", blocks).figures


def _own_tiny(tmp_path):
    """The tiny task with its own copy of the robot (spec and URDF), to edit."""
    root = conftest.ROOT
    (tmp_path / "robots").mkdir()
    for name in ("tiny.yaml", "tiny.urdf"):
        shutil.copy(root / "robots" / name, tmp_path / "robots" / name)
    (tmp_path / "tasks" / "t").mkdir(parents=True)
    task = tmp_path / "tasks" / "t" / "tiny_task.yaml"
    shutil.copy(TINY_TASK, task)
    return task, tmp_path / "robots" / "tiny.urdf"


def test_resume_refuses_a_changed_urdf_under_the_same_spec(tmp_path):
    task, urdf = _own_tiny(tmp_path)
    args = [str(task), "--vary", "task.position.x=0.2:0.3:0.1", "--out", str(tmp_path / "m"), "--workers", "1", "-q"]
    assert CliRunner().invoke(map_cmd, args).exit_code == 0
    urdf.write_text(urdf.read_text().replace('effort="100"', 'effort="90"', 1))
    res = CliRunner().invoke(map_cmd, args)
    assert res.exit_code == 2 and "different robot model (URDF)" in res.output, res.output


def test_a_workers_cached_model_follows_the_urdf(tmp_path, monkeypatch):
    import wrenchplan.map.point as point
    from wrenchplan.io.robot_file import read_robot_spec
    from wrenchplan.model import RobotModel
    from wrenchplan.map.store import model_sha256

    monkeypatch.setattr(point, "_MODELS", {})
    task, urdf = _own_tiny(tmp_path)
    spec = urdf.with_name("tiny.yaml")
    before = point.cached_model(spec)
    old = model_sha256(before)
    urdf.write_text(urdf.read_text().replace('effort="100"', 'effort="90"', 1))  # the spec file is unchanged
    new = model_sha256(RobotModel(read_robot_spec(spec)))
    assert new != old
    assert point.cached_model(spec, old) is before  # the map that began before the edit
    after = point.cached_model(spec, new)  # a later map on the same (Dask) worker
    assert after is not before and after.tau_max.min() == pytest.approx(90.0)
    monkeypatch.setattr(point, "_MODELS", {})  # a fresh worker joining the first map
    with pytest.raises(point.ModelMismatch, match="not the one the map started with"):
        point.cached_model(spec, old)


def test_a_urdf_edited_after_the_map_started_stops_it_and_keeps_nothing_wrong(tmp_path):
    task, urdf = _own_tiny(tmp_path)
    job = prepare_map(task, ["task.position.x=0.2:0.3:0.1"], tmp_path / "m")
    text = urdf.read_text()
    urdf.write_text(text.replace('effort="100"', 'effort="90"', 1))
    with pytest.raises(InputError, match="map stopped.*not the one the map started with"):
        run_map(job, workers=1)
    assert not list((tmp_path / "m" / "points").glob("*.json"))  # no point recorded as an error
    urdf.write_text(text)  # the files restored: the same command resumes and completes
    out = run_map(prepare_map(task, ["task.position.x=0.2:0.3:0.1"], tmp_path / "m"), workers=1)
    assert out.done == 2 and out.counts["error"] == 0


def test_a_map_folder_of_an_earlier_version_resumes_with_a_warning(tmp_path, caplog, monkeypatch):
    task, _ = _own_tiny(tmp_path)
    grid = ["task.position.x=0.2:0.3:0.1"]
    prepare_map(task, grid, tmp_path / "m")
    man = tmp_path / "m" / "grid.json"
    meta = json.loads(man.read_text())
    del meta["model_sha256"]  # as wrenchplan wrote it before the URDF hash
    man.write_text(json.dumps(meta))
    monkeypatch.setattr(logging.getLogger("wrenchplan"), "propagate", True)  # an earlier CLI test may have cut it
    with caplog.at_level("WARNING", logger="wrenchplan"):
        prepare_map(task, grid, tmp_path / "m")
    assert "earlier wrenchplan" in caplog.text
    meta["robot_sha256"] = "0" * 64  # what it does record is still compared
    man.write_text(json.dumps(meta))
    with pytest.raises(InputError, match="different robot spec"):
        prepare_map(task, grid, tmp_path / "m")
