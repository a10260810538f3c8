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

The calls live in :mod:`.library` (load, solve, check, verify, write) and :mod:`.commands`
(one call per CLI command: parse, call, print); both are importable from here.
"""

from .commands import (SolveRun, check_and_write, describe_robot, feasibility_map, modes, modes_to,
                       simulate_scenario, simulation_options, solve_and_write, verify_and_write, write_modes)
from .library import (MESH_FORMATS, Plan, PolytopeCheck, RobotModel, State, StoredPlan, TaskSpec, build_report,
                      check, check_files, check_stored, load_plan, load_robot, load_task, solve, solve_file,
                      verify, write_solution, write_unreachable, write_verification)

__all__ = ["MESH_FORMATS", "load_task", "load_robot", "solve", "solve_file", "check", "check_files", "check_stored",
           "write_solution", "write_unreachable", "load_plan", "verify", "write_verification", "build_report",
           "solve_and_write", "check_and_write", "simulation_options", "verify_and_write", "simulate_scenario",
           "modes", "write_modes", "modes_to", "describe_robot", "feasibility_map",
           "Plan", "PolytopeCheck", "SolveRun", "StoredPlan", "State", "TaskSpec", "RobotModel"]
