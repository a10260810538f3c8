"""The library calls of the public API: load, solve, check, verify, write (see :mod:`wrenchplan.api`)."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Iterable, Optional, Tuple

from ..solve.check import PolytopeCheck, check_state
from ..errors import InputError, NumericalError
from ..io.atomic import atomic_output_dir, check_writable
from ..io.plan_file import StoredPlan, load_plan  # noqa: F401 (re-exported)
from ..io.robot_file import read_robot_spec
from ..io.state_file import read_state
from ..io.task_file import read_task
from ..model import RobotModel
from ..solve.algorithm import Plan, solve_task
from ..state import State
from ..solve.task_sanity import check_task
from ..spec.task_spec import TaskSpec

log = logging.getLogger("wrenchplan")
MESH_FORMATS = ("ply", "stl", "glb")


def load_task(path) -> Tuple[TaskSpec, RobotModel]:
    """Read a task file and build the robot model it names (``robot:`` key); the task is
    checked against the robot (plane side, contact point on ``X_c``) before anything is solved."""
    task = read_task(Path(path))
    model = RobotModel(read_robot_spec(task.robot_file))
    check_task(task, model)
    return task, model


def load_robot(path) -> RobotModel:
    """Read a robot spec file and build its model."""
    return RobotModel(read_robot_spec(Path(path)))


def solve(task, model: Optional[RobotModel] = None, warm_start=None) -> Plan:
    """Run Algorithm 1 on a task (a :class:`TaskSpec` with its model, or a task file path).

    Returns a :class:`~wrenchplan.solve.algorithm.Plan`; ``plan.verdict`` is the one verdict."""
    if not isinstance(task, TaskSpec):
        task, model = load_task(task)
    elif model is None:
        model = load_robot(task.robot_file)
    return solve_task(task, model, warm_start)


def solve_file(task_path) -> Plan:
    """``wrenchplan solve TASK``: read and solve (the evaluation budget checked first)."""
    task, model = load_task(task_path)
    if task.solver.max_evals_config <= 0 or task.solver.max_evals_stiffness <= 0:
        raise InputError("evaluation budget must be > 0", task.source, "solver.max_evals")
    return solve_task(task, model)


def check_stored(folder, state_name: str = "optimized", with_contact: bool = True):
    """``wrenchplan check-polytope DIR``: a stored plan's state re-checked with the task and
    robot it was planned with; returns the check and the plan's input changes."""
    stored = load_plan(Path(folder))
    try:
        return check_state(stored.model, stored.task, stored.state(state_name), with_contact), stored.input_changes
    except NumericalError as exc:
        raise InputError(f"{exc} at this state", Path(folder) / "solution.json", "K_a") from None


def check_files(task_path, state_path, with_contact: bool = True) -> PolytopeCheck:
    """``wrenchplan check-polytope TASK STATE``."""
    task, model = load_task(task_path)
    state = read_state(Path(state_path), model, task.contact.rows)
    try:
        return check_state(model, task, state, with_contact)
    except NumericalError as exc:
        raise InputError(f"{exc} at this state", state_path, "K_a") from None


def check(task: TaskSpec, model: RobotModel, state: State, with_contact: bool = True) -> PolytopeCheck:
    """Analyse one state: (E), stiffness maps, the vertex check, the wrench polytopes and
    the verdict (``result.verdict``)."""
    return check_state(model, task, state, with_contact)


def write_solution(plan: Plan, out_dir, overwrite: bool = False, formats: Iterable[str] = ("ply", "stl", "glb"),
                   report: bool = False) -> dict:
    """Write a results folder atomically (``solution.json``, ``inputs/``, meshes and, with
    ``report``, the report); returns the ``solution.json`` record. The plan must carry its
    unoptimised state (``solve_task(..., unoptimized=True)``, the default)."""
    from ..io.solution_file import write_solution_folder

    def add_report(tmp: Path, final: Path) -> None:
        from ..report.build import build_report

        build_report(tmp, display_folder=final)

    return write_solution_folder(plan, out_dir, overwrite, formats, then=add_report if report else None)


def write_unreachable(error, out_dir, overwrite: bool = False) -> dict:
    """Write the results folder of an unreachable task (``unreachable.json``, ``inputs/``)
    atomically; ``error``: the :class:`~wrenchplan.errors.UnreachableError` of the solve
    (with its ``diagnosis``, ``task`` and ``model``)."""
    from ..io.unreachable_file import write_unreachable as _write

    out_dir = Path(out_dir)
    with atomic_output_dir(out_dir, overwrite, kind="unreachable") as tmp:
        return _write(error.task, error.model, error.diagnosis, tmp, final_folder=out_dir)


def verify(folder, samples: int = 0, simulate: bool = False, state: str = "optimized", seed: int = 0, options=None):
    """Check a stored plan beyond its linearization (nonlinear statics, with ``simulate``
    the closed loop); the result carries the joined verdict."""
    from ..verification.plan import STATES, VerifyPlan
    from ..verification.run import SimulationOptions, verify_plan

    if samples < 0:
        raise InputError(f"the number of surface samples must be >= 0, got {samples}", key="samples")
    if state not in STATES:
        raise InputError(f"unknown state '{state}'", key="state", choices=STATES)
    plan = VerifyPlan.from_stored(load_plan(Path(folder)), state)
    return verify_plan(plan, samples, simulate, seed, options if options is not None else SimulationOptions())


def write_verification(result, out_dir, overwrite: bool = False, figures: bool = True) -> dict:
    """Write a verification (``verify.json``, time series, figures) atomically into
    ``out_dir`` (``wrenchplan verify`` writes ``DIR/verify``); returns the summary."""
    from ..io.verify_output import write_verify_output
    from ..report.figures_verify import verify_figures

    out_dir = Path(out_dir)
    check_writable(out_dir, overwrite)  # before drawing the figures
    figs = verify_figures(result) if figures else {}
    with atomic_output_dir(out_dir, overwrite) as tmp:
        return write_verify_output(tmp, result, figs)


def build_report(folder, out=None, overwrite: bool = False):
    """``report.html``, ``report.md``, ``figures/``, ``scene.glb`` of a results folder (or a map folder)."""
    from ..report.build import build_report as _build

    return _build(Path(folder), None if out is None else Path(out), overwrite)
