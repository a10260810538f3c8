"""``wrenchplan map``: from a task file and ``--vary`` axes to a map folder.

:func:`prepare_map` validates everything before any solve (bad input: one
:class:`~wrenchplan.errors.InputError`); :func:`run_map` solves the missing points on the
chosen engine, stores each as it completes, and writes ``map.nc`` and the figures, also
after a Ctrl-C (then ``partial = 1``).
"""

from __future__ import annotations

import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional, Sequence

from ..errors import InputError
from .dataset import build_dataset, write_netcdf
from .engines import make_engine, run_points
from .grid import DEFAULT_MAX_POINTS, Grid, apply_overrides, build_grid
from .point import warm_start_of
from .store import MapStore, manifest, model_sha256


@dataclass(frozen=True)
class MapJob:
    """A validated map request (everything :func:`run_map` needs)."""

    task_path: Path
    mapping: dict
    grid: Grid
    store: MapStore
    meta: dict
    joints: tuple
    actuated: tuple
    contact_rows: int
    attrs: dict = field(default_factory=dict)
    warm_start: bool = True
    keep_plans: bool = False


@dataclass(frozen=True)
class MapOutcome:
    """What a run did: counts per status, the points solved in this run, the files."""

    map_file: Path
    figures: tuple
    total: int
    done: int
    solved_now: int
    counts: dict
    interrupted: bool
    elapsed: float
    restarts: int = 0

    @property
    def partial(self) -> bool:
        return self.done < self.total


def prepare_map(task_path, varies: Sequence[str], out, overwrite: bool = False, warm_start: bool = True,
                keep_plans: bool = False, max_points: int = DEFAULT_MAX_POINTS, command: str = "") -> MapJob:
    """Read the task, build and check the grid (its first point must parse as a task),
    open the map folder (new, or the same map to resume)."""
    from .._version import __version__
    from ..io.robot_file import read_robot_spec
    from ..io.schema import load_mapping
    from ..io.task_file import task_from_mapping
    from ..model import RobotModel

    task_path = Path(task_path).resolve()
    mapping = load_mapping(task_path)
    grid = build_grid(mapping, varies, task_path, max_points)
    try:
        task = task_from_mapping(apply_overrides(mapping, grid.overrides(0)), task_path)
    except InputError as exc:  # the file may be fine: say which varied values made it bad
        at = ", ".join(f"{k}={v:g}" for k, v in grid.overrides(0).items())
        raise InputError(f"{exc.reason} (at the first grid point, {at})", exc.file, exc.key, exc.choices) from None
    model = RobotModel(read_robot_spec(task.robot_file))
    task_text = task_path.read_text(encoding="utf-8")
    robot_text = Path(task.robot_file).read_text(encoding="utf-8")
    meta = manifest(task_path, task_text, task.robot_file, robot_text, model_sha256(model), grid, warm_start)
    store = MapStore.open(Path(out), meta, overwrite)
    attrs = {"title": f"wrenchplan feasibility map of {task.name}", "task_file": str(task_path),
             "task_text": task_text, "robot_file": str(task.robot_file), "robot_text": robot_text,
             "wrenchplan_version": __version__, "command": command, "warm_start": int(warm_start),
             "varied_keys": " ".join(a.key for a in grid.axes),
             "conventions": "wrenches applied by the robot on the environment, world frame, SI units"}
    joints = tuple(model.joint_names)
    actuated = tuple(joints[i] for i in model.act_idx)
    return MapJob(task_path, mapping, grid, store, meta, joints, actuated, task.contact.rows,
                  attrs, warm_start, keep_plans)


def _counts(records: dict) -> dict:
    out = {"feasible": 0, "infeasible": 0, "unreachable": 0, "error": 0}
    for rec in records.values():
        out[rec.get("status", "error")] = out.get(rec.get("status", "error"), 0) + 1
    return out


def write_outputs(job: MapJob, records: dict) -> tuple:
    """``map.nc`` (atomically) and the figures; returns ``(map_file, figures)``."""
    ds = build_dataset(job.grid, records, job.joints, job.actuated, job.contact_rows, job.attrs)
    ds.attrs["updated"] = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    path = job.store.folder / "map.nc"
    write_netcdf(ds, path)
    from .figures import write_figures

    figures = write_figures(ds, job.store.folder)
    return path, tuple(figures)


def run_map(job: MapJob, workers: Optional[int] = None, scheduler: Optional[str] = None,
            on_progress: Optional[Callable[[dict, int, int, dict], None]] = None) -> MapOutcome:
    """Solve the points not yet in the folder, then write ``map.nc`` and the figures.

    ``on_progress(record, done, total, counts)`` is called after each point. Ctrl-C stops
    the workers, keeps the finished points and writes a partial map. A worker whose robot
    model is not the map's (:class:`~wrenchplan.map.point.ModelMismatch`) stops the map with an
    :class:`InputError`; the finished points stay in the folder for a rerun."""
    t0 = time.perf_counter()
    grid = job.grid
    records = job.store.done(grid)
    todo = [i for i in grid.points() if i not in records]
    run_id = uuid.uuid4().hex[:12]
    plans = str(job.store.plans_dir) if job.keep_plans else None
    solved = [0]

    def make_job(i: int) -> dict:
        warm = warm_start_of(records.get(grid.parent(i))) if job.warm_start else None
        return {"index": i, "task_path": str(job.task_path), "mapping": apply_overrides(job.mapping, grid.overrides(i)),
                "warm_start": warm, "plans_dir": plans, "model_sha256": job.meta["model_sha256"]}

    def on_result(rec: dict) -> None:
        if rec.get("fatal"):  # not written: the point is solved again once the files are right
            raise InputError(f"map stopped, the finished points kept: {rec['message']}")
        rec = dict(rec, run=run_id, point=grid.overrides(int(rec["index"])))
        job.store.write(rec)
        records[int(rec["index"])] = rec
        solved[0] += 1
        if on_progress is not None:
            on_progress(rec, len(records), grid.size, _counts(records))

    interrupted, restarts = False, 0
    try:
        engine = make_engine(workers, scheduler) if todo else None
    except BaseException:
        job.store.discard_if_new()
        raise
    try:
        if todo:
            run_points(engine, todo, make_job, on_result, grid.parent if job.warm_start else None)
    except KeyboardInterrupt:
        interrupted = True
        restarts = engine.restarts
        engine.close(cancel=True)
        engine = None
    finally:
        if engine is not None:
            restarts = engine.restarts
            engine.close()
    map_file, figures = write_outputs(job, records)
    return MapOutcome(map_file, figures, grid.size, len(records), solved[0], _counts(records), interrupted,
                      time.perf_counter() - t0, restarts)
