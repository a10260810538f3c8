"""The public Python API of wrenchplan (the CLI is a thin layer over exactly these calls).

Typical use from a notebook or a script (see ``examples/solve_and_check.py``)::

    import wrenchplan as wp

    task, model = wp.load_task("tasks/bilateral_III.yaml")
    plan = wp.solve(task, model)                 # Algorithm 1: IK, (3.33), (3.34), check
    print(plan.verdict.status, plan.verdict.min_slack, plan.verdict.binding)
    wp.write_solution(plan, "reports/bilateral_III", overwrite=True)

    stored = wp.load_plan("reports/bilateral_III")   # a results folder, moved or not
    result = wp.check(stored.task, stored.model, stored.state())   # re-analyse a state
    ver = wp.verify("reports/bilateral_III", simulate=True)         # beyond the linearization

Units and conventions: README "Conventions" (wrenches applied by the robot on the
environment, world frame, SI units).
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, Optional, Tuple

from .state_check import PolytopeCheck, check_state, load_task_and_model
from .io.atomic import atomic_output_dir, check_writable
from .io.plan_file import StoredPlan, load_plan
from .io.robot_file import read_robot_spec
from .model import RobotModel
from .algorithm import Plan, solve_task
from .state import State
from .task_spec import TaskSpec


def load_task(path) -> Tuple[TaskSpec, RobotModel]:
    """Read a task file and build the robot model it names (``robot:`` key)."""
    return load_task_and_model(Path(path))


def load_robot(path) -> RobotModel:
    """Read a robot spec file and build its model."""
    return RobotModel(read_robot_spec(Path(path)))


def solve(task, model: Optional[RobotModel] = None, warm_start=None) -> Plan:
    """Run Algorithm 1 on a task (a :class:`TaskSpec` with its model, or a task file path).

    Returns a :class:`~wrenchplan.algorithm.Plan`; ``plan.verdict`` is the one verdict."""
    if not isinstance(task, TaskSpec):
        task, model = load_task(task)
    elif model is None:
        model = load_robot(task.robot_file)
    return solve_task(task, model, warm_start)


def check(task: TaskSpec, model: RobotModel, state: State, with_contact: bool = True) -> PolytopeCheck:
    """Analyse one state: (E), stiffness maps, the vertex check, the wrench polytopes and
    the verdict (``result.verdict``)."""
    return check_state(model, task, state, with_contact)


def write_solution(plan: Plan, out_dir, overwrite: bool = False, formats: Iterable[str] = ("ply", "stl", "glb"),
                   report: bool = False) -> dict:
    """Write a results folder atomically (``solution.json``, ``inputs/``, meshes and, with
    ``report``, the report); returns the ``solution.json`` record. The plan must carry its
    unoptimised state (``solve_task(..., unoptimized=True)``, the default)."""
    from .io.solution_file import write_solution_folder

    def add_report(tmp: Path, final: Path) -> None:
        from .report.build import build_report

        build_report(tmp, display_folder=final)

    return write_solution_folder(plan, out_dir, overwrite, formats, then=add_report if report else None)


def write_unreachable(error, out_dir, overwrite: bool = False) -> dict:
    """Write the results folder of an unreachable task (``unreachable.json``, ``inputs/``)
    atomically; ``error``: the :class:`~wrenchplan.errors.UnreachableError` of the solve
    (with its ``diagnosis``, ``task`` and ``model``)."""
    from .io.unreachable_file import write_unreachable as _write

    out_dir = Path(out_dir)
    with atomic_output_dir(out_dir, overwrite, kind="unreachable") as tmp:
        return _write(error.task, error.model, error.diagnosis, tmp, final_folder=out_dir)


def verify(folder, samples: int = 0, simulate: bool = False, state: str = "optimized", seed: int = 0, options=None):
    """Check a stored plan beyond its linearization (nonlinear statics, with ``simulate``
    the closed loop); the result carries the joined verdict."""
    from .verification.run import SimulationOptions, verify_solution

    return verify_solution(Path(folder), samples=samples, simulate=simulate, state=state, seed=seed,
                           options=options if options is not None else SimulationOptions())


def write_verification(result, out_dir, overwrite: bool = False, figures: bool = True) -> dict:
    """Write a verification (``verify.json``, time series, figures) atomically into
    ``out_dir`` (``wrenchplan verify`` writes ``DIR/verify``); returns the summary."""
    from .io.verify_output import write_verify_output
    from .report.figures_verify import verify_figures

    out_dir = Path(out_dir)
    check_writable(out_dir, overwrite)  # before drawing the figures
    figs = verify_figures(result) if figures else {}
    with atomic_output_dir(out_dir, overwrite) as tmp:
        return write_verify_output(tmp, result, figs)


def build_report(folder, out=None, overwrite: bool = False):
    """``report.html``, ``report.md``, ``figures/``, ``scene.glb`` of a results folder (or a map folder)."""
    from .report.build import build_report as _build

    return _build(Path(folder), None if out is None else Path(out), overwrite)


__all__ = ["load_task", "load_robot", "solve", "check", "write_solution", "write_unreachable", "load_plan", "verify",
           "write_verification",
           "build_report",
           "Plan", "PolytopeCheck", "StoredPlan", "State", "TaskSpec", "RobotModel"]
