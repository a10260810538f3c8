"""``wrenchplan solve TASK``: Algorithm 1 from a task file to a checked plan."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from .options import formats_option, json_option, library_errors, out_option, overwrite_option, verbosity_options


@click.command("solve")
@click.argument("task", type=click.Path(dir_okay=False))
@out_option
@overwrite_option
@json_option
@click.option("--report", "with_report", is_flag=True, help="Build the HTML/Markdown report after the solve.")
@formats_option
@verbosity_options
@library_errors
def solve(task, out, overwrite, as_json, with_report, formats):
    """Find q*, tau_a*, f_c* (3.33) and K_a* (3.34) for TASK and check the plan.

    Writes solution.json, inputs/ (copies of the task, robot spec and URDF) and the meshes
    of W_e^d, W_e^tau, W_e^c, W_e to --out (default reports/<task name>/), atomically.
    Exit code 0: feasible plan, 1: no feasible plan found (the plan is still written, with
    its binding constraints), 2: bad input, 3: numerical or internal failure.
    """
    from ..api import load_task, write_solution
    from ..io.atomic import check_writable
    from ..io.results import dumps
    from ..solve import solve_task
    from .format import plan_table

    task_spec, model = load_task(Path(task))
    out_dir = Path(out) if out is not None else Path("reports") / task_spec.name
    check_writable(out_dir, overwrite)
    plan = solve_task(task_spec, model)
    record = write_solution(plan, out_dir, overwrite=overwrite, formats=formats, report=with_report)
    summary = {k: record[k] for k in ("task_name", "verdict", "feasible", "min_slack", "binding", "timings", "evaluations")}
    summary["out"] = str(out_dir)
    summary["unoptimized"] = {k: record["unoptimized"][k] for k in ("verdict", "min_slack", "binding")}
    click.echo(dumps(summary) if as_json else plan_table(record, out_dir))
    sys.exit(0 if plan.verdict.accepted else 1)
