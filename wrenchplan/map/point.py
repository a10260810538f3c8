"""Solve one grid point of a map inside a worker process.

A job is a small picklable dict (the point's index, the task file path, the task mapping
with the point's overrides applied, an optional warm start); the robot model is built once
per worker process from the robot spec path and cached (a pinocchio ``Data`` does not
travel; RESEARCH.md "Parallel and distributed execution"). The result is a plain dict of
numbers and strings (:func:`point_record`, the map's columns of a Plan; a kept plan is
written whole by :func:`wrenchplan.io.solution_file.plan_record`, the one plan record), so
it pickles cheaply and is written as JSON by the driver.

Statuses (:data:`wrenchplan.verdict.POINT_STATUSES`): ``feasible`` / ``infeasible`` (the
plan's verdict, :attr:`~wrenchplan.verdict.Verdict.point_status`), ``unreachable`` (the IK
found no pose, :class:`~wrenchplan.errors.UnreachableError`), ``error`` (any other
exception; the message is kept).
"""

from __future__ import annotations

import logging
import os
import threading
import time
from pathlib import Path
from typing import Optional

from ..errors import InputError
from ..verdict import ERROR, FEASIBLE, INFEASIBLE, UNREACHABLE
# Test-only fault hook: when CRASH_ENV is a file path that does not exist yet, the point
# with index CRASH_AT_ENV (default: any) creates the file and kills its worker (os._exit):
# one lost worker per map.
CRASH_ENV = "WRENCHPLAN_MAP_TEST_CRASH"
CRASH_AT_ENV = "WRENCHPLAN_MAP_TEST_CRASH_AT"
THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")

_MODELS: dict = {}


class ModelMismatch(InputError):
    """A worker's robot model differs from the one the map started with (fatal for the map)."""


def pin_threads() -> None:
    """One BLAS/OpenMP thread per worker (effective when set before numpy loads)."""
    for var in THREAD_VARS:
        os.environ.setdefault(var, "1")


def _watch_parent(parent: int, period: float) -> None:
    while os.getppid() == parent:
        time.sleep(period)
    os._exit(1)  # the map's process is gone (SIGKILL, OOM): nobody will collect this worker's results


def init_worker(parent: Optional[int] = None, period: float = 0.5) -> None:
    """Process-pool initializer: one thread, no per-stage progress lines from workers; given
    the map's pid ``parent``, the worker ends itself within ``period`` seconds of the map's
    process dying (a watchdog thread: a parent-death signal would follow the pool's thread)."""
    pin_threads()
    logging.getLogger("wrenchplan").setLevel(logging.WARNING)
    if parent is not None:
        threading.Thread(target=_watch_parent, args=(parent, period), daemon=True,
                         name="wrenchplan-parent-watch").start()


def cached_model(robot_file: Path, digest: Optional[str] = None):
    """The :class:`~wrenchplan.model.RobotModel` of a robot spec, built once per process
    (a Dask worker outlives a map). Rebuilt when the spec file's mtime changes or, given the
    map's ``digest`` (:func:`~wrenchplan.map.store.model_sha256`), when the cached model's
    differs (a URDF edited under an unchanged spec); a rebuilt model that still differs
    means the robot's files changed since the map started, or differ on this worker:
    :class:`ModelMismatch` (the map stops: :func:`~wrenchplan.map.run.run_map`)."""
    from ..io.robot_file import read_robot_spec
    from ..model import RobotModel
    from .store import model_sha256

    key = str(Path(robot_file).resolve())
    stamp = os.stat(key).st_mtime_ns
    hit = _MODELS.get(key)
    if hit is None or hit[0] != stamp or (digest is not None and hit[2] != digest):
        model = RobotModel(read_robot_spec(Path(key)))
        hit = _MODELS[key] = (stamp, model, model_sha256(model))
    if digest is not None and hit[2] != digest:
        raise ModelMismatch("this worker's robot model is not the one the map started with: robot files "
                            "(a URDF, a mounted robot, a package) edited since, or other files on this worker", key)
    return hit[1]


def _floats(values) -> list:
    return [float(v) for v in values]


def point_record(plan) -> dict:
    """The map's columns of a solved Plan: verdict (its point status), slack, binding constraint,
    ``q*``, ``diag K_a*``, ``f_c*``, contact point, the solve's time and evaluation counts. Units:
    slack in ``slack_unit`` (N or N m), ``q`` [m or rad], ``K_a`` [N/m or N m/rad], ``f_c`` [N (, N m)],
    point [m], time [s]."""
    import numpy as np

    v = plan.verdict
    b = v.binding
    return {
        "status": v.point_status,
        "min_slack": float(v.min_slack),
        "slack_unit": b.unit,
        "binding_constraint": b.constraint,
        "binding_kind": b.kind,
        "binding_vertex": b.vertex,
        "min_slack_by_kind": {str(k): float(x) for k, x in v.min_slack_by_kind.items()},
        "q": _floats(plan.config.q),
        "K_a_diag": _floats(np.diag(np.atleast_2d(plan.stiffness.K_a))),
        "f_c": _floats(plan.config.f_c),
        "contact_point": _floats(plan.optimized.analysis.contact_point),
        "solve_time": float(plan.timings["total"]),
        "evaluations": {str(k): int(n) for k, n in plan.evaluations.items()},
    }


def _better(a, b) -> bool:
    """Is plan ``a`` better than plan ``b``: accepted first, then the larger min slack."""
    return (a.verdict.accepted, a.verdict.min_slack) > (b.verdict.accepted, b.verdict.min_slack)


def _crash_hook(index: int) -> None:
    marker = os.environ.get(CRASH_ENV)
    at = os.environ.get(CRASH_AT_ENV)
    if marker and (at is None or int(at) == index):
        try:
            fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            return
        os.close(fd)
        os._exit(1)


def solve_point(job: dict) -> dict:
    """Solve one point: ``job`` = ``{index, task_path, mapping, warm_start, plans_dir[, model_sha256]}``.

    With a warm start (a neighbour's ``q*``) the solve starts there, its (3.33) with
    :data:`~wrenchplan.solve.config_opt.WARM_STEP_SCALE` times the cold steps; if that plan is not
    accepted, a cold solve is run too and the better plan is kept (so a warm start never
    turns a feasible point infeasible). ``evaluations_spent`` sums the evaluations of both.
    A :class:`ModelMismatch` is returned as ``fatal`` (the driver stops the map)."""
    pin_threads()
    logging.getLogger("wrenchplan").setLevel(logging.WARNING)
    _crash_hook(int(job["index"]))
    from ..errors import UnreachableError
    from ..io.task_file import task_from_mapping
    from ..solve.algorithm import solve_task
    from ..solve.config_opt import WARM_STEP_SCALE

    t0 = time.perf_counter()
    out = {"index": int(job["index"]), "pid": os.getpid(), "warm": "cold", "message": ""}
    spent: dict = {}  # evaluations of every solve run for the point (a fallback's too)

    def count(plan):
        for k, n in plan.evaluations.items():
            spent[k] = spent.get(k, 0) + int(n)
        return plan

    try:
        task = task_from_mapping(job["mapping"], Path(job["task_path"]))
        model = cached_model(task.robot_file, job.get("model_sha256"))
        warm = job.get("warm_start")
        keep = bool(job.get("plans_dir"))  # the unoptimised state only goes into a kept plan
        plan = None
        if warm is not None:
            import numpy as np

            try:
                plan = count(solve_task(task, model, warm_start=np.asarray(warm, dtype=float), fork=False,
                                        unoptimized=keep, warm_step=WARM_STEP_SCALE))
                out["warm"] = "warm" if plan.ik.warm else "cold"  # "cold": the warm seed's IK did not converge
            except UnreachableError:
                raise
            except Exception:  # a failed warm start falls back to the cold solve below
                plan = None
        if plan is None or not plan.verdict.accepted:
            cold = count(solve_task(task, model, fork=False, unoptimized=keep))  # the workers use the cores
            if plan is None or _better(cold, plan):
                plan, out["warm"] = cold, ("cold" if plan is None and warm is None else "cold-fallback")
        out.update(point_record(plan), evaluations_spent=spent)
        if keep:
            from ..io.solution_file import write_solution_folder  # through io, not the api (no cycle)

            write_solution_folder(plan, Path(job["plans_dir"]) / str(job["index"]), overwrite=True)
    except ModelMismatch as exc:
        out.update(status=ERROR, message=str(exc), fatal=True)
    except UnreachableError as exc:  # the diagnosed cause: its kind and the key at fault
        cause = exc.diagnosis.causes[0] if exc.diagnosis is not None and exc.diagnosis.causes else None
        out.update(status=UNREACHABLE, message=str(exc), cause_kind=cause.kind if cause else None,
                   cause_key=cause.key if cause else exc.key)
    except Exception as exc:  # a point's failure is its status, not the map's
        out.update(status=ERROR, message=f"{type(exc).__name__}: {exc}")
    out["wall_time"] = time.perf_counter() - t0
    return out


def warm_start_of(record: Optional[dict]):
    """The warm start a finished point offers its neighbours (its ``q*``), or ``None``."""
    if record is None or record.get("status") not in (FEASIBLE, INFEASIBLE):
        return None
    return record.get("q")
